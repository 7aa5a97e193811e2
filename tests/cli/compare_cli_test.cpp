#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "render/image_output.h"
#include "test_support.h"

namespace photic {
namespace {

// A white image with a black vertical line at column x (or none when x < 0).
std::string lineImage(const std::string& dir, const std::string& name, int x, int w = 32, int h = 24) {
  std::vector<glm::vec4> px(size_t(w) * h, glm::vec4(1.0f));
  if (x >= 0)
    for (int y = 4; y < h - 4; ++y) px[size_t(y) * w + size_t(x)] = glm::vec4(0, 0, 0, 1);
  std::string path = dir + "/" + name;
  writeFrame(path, colorFrame(w, h, std::move(px)), {});
  return path;
}

TEST(CompareCli, ScoresLinesAndGatesOnThresholds) {
  std::string dir = test::tempDir("compare_cli");
  std::string a = lineImage(dir, "a.png", 10), b = lineImage(dir, "b.png", 11), c = lineImage(dir, "c.png", 14);
  auto r = test::runPhotic("compare " + a + " " + b + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["lines"]["f1"][0].get<double>(), 1.0);
  EXPECT_EQ(j["lines"]["pixels_a"].get<int>(), 16);
  EXPECT_DOUBLE_EQ(j["lines"]["chamfer"].get<double>(), 1.0);
  EXPECT_GT(j["colors"]["rmse"].get<double>(), 0.0);
  EXPECT_TRUE(j["pass"].get<bool>());
  // Shifted by 4 px: F1 at 2 px is 0, so --min-f1 fails (exit 1) and --tolerance 4 passes.
  r = test::runPhotic("compare " + a + " " + c + " --min-f1 0.8");
  EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("--min-f1"), std::string::npos) << r.err;
  EXPECT_EQ(test::runPhotic("compare " + a + " " + c + " --min-f1 0.8 --tolerance 4").exitCode, 0);
  // RMSE gate, and the difference image.
  r = test::runPhotic("compare " + a + " " + b + " --max-rmse 0.01 --diff " + dir + "/diff.png");
  EXPECT_EQ(r.exitCode, 1);
  ImageData diff = readImage(dir + "/diff.png");
  EXPECT_EQ(diff.width, 32);
  EXPECT_FLOAT_EQ(diff.pixels[(size_t(10) * 32 + 10) * size_t(diff.channels)], 1.0f);
  EXPECT_FLOAT_EQ(diff.pixels[(size_t(10) * 32 + 20) * size_t(diff.channels)], 0.0f);
  EXPECT_EQ(test::runPhotic("compare " + a + " " + a + " --max-rmse 0 --min-f1 1").exitCode, 0);
  // Both empty: perfect; one empty: F1 0.
  std::string e = lineImage(dir, "e.png", -1);
  EXPECT_EQ(test::runPhotic("compare " + e + " " + e + " --min-f1 1").exitCode, 0);
  EXPECT_EQ(test::runPhotic("compare " + a + " " + e + " --min-f1 0.01").exitCode, 1);
}

TEST(CompareCli, BadInputExitsTwoNamingTheFile) {
  std::string dir = test::tempDir("compare_cli_bad");
  std::string a = lineImage(dir, "a.png", 10), small = lineImage(dir, "small.png", 3, 16, 16);
  auto r = test::runPhotic("compare " + a + " " + small);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("small.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("differs"), std::string::npos) << r.err;
  r = test::runPhotic("compare " + a + " " + dir + "/missing.png");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  std::ofstream(dir + "/junk.png") << "not an image";
  r = test::runPhotic("compare " + dir + "/junk.png " + a);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("junk.png"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = test::runPhotic("compare " + a + " " + a + " --channel nope");
  EXPECT_EQ(r.exitCode, 2);
}

}  // namespace
}  // namespace photic
