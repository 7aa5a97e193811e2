#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/file_io.h"
#include "render/image_output.h"
#include "test_support.h"

namespace photic {
namespace {

const char* kTorusScene = R"({
  "mesh": {"grid": {"points": [24, 24, 24], "fields": ["torus", "ramp"]}},
  "isosurfaces": [{"value": 0.0}],
  "camera": {"position": [2.2, -3.3, 2.2], "target": [0, 0, 0], "fov": 30},
  "image": {"width": 96, "height": 64}
})";

std::string writeScene(const std::string& dir) { return test::writeTextFile(dir + "/torus.json", kTorusScene); }

TEST(ExtractCli, WritesSurfaceLinesSvgAndLineImage) {
  std::string dir = test::tempDir("extract_cli");
  std::string scene = writeScene(dir);
  auto r = test::runPhotic("extract --scene " + scene + " -o " + dir + "/t.ply --lines " + dir + "/t.obj --svg " +
                           dir + "/t.svg --line-image " + dir + "/t.png --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["closed_manifold"].get<bool>());
  EXPECT_EQ(j["euler"].get<int>(), 0);
  EXPECT_GT(j["pel_lines"].get<int>(), 0);
  EXPECT_GT(j["line_pixels"].get<int>(), 20);
  EXPECT_EQ(readFileBytes(dir + "/t.ply").rfind("ply\nformat binary_little_endian", 0), 0u);
  const std::string obj = readFileBytes(dir + "/t.obj");
  EXPECT_NE(obj.find("\nl "), std::string::npos);
  EXPECT_NE(readFileBytes(dir + "/t.svg").find("<polyline points="), std::string::npos);
  ImageData png = readImage(dir + "/t.png");
  EXPECT_EQ(png.width, 96);
  EXPECT_EQ(png.height, 64);
  // The EXR line image carries the same lines as a pel.mask layer, which compare picks.
  r = test::runPhotic("extract --scene " + scene + " --line-image " + dir + "/t.exr -q");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  ImageData exr = readImage(dir + "/t.exr");
  EXPECT_NE(std::find(exr.channelNames.begin(), exr.channelNames.end(), "pel.mask"), exr.channelNames.end());
  r = test::runPhotic("compare " + dir + "/t.png " + dir + "/t.exr --min-f1 1 --max-rmse 0 --json");
  EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["lines"]["pixels_b"].get<int>(), j["line_pixels"].get<int>());
  // The CLI's field and iso override the scene's; ASCII PLY and OBJ surfaces.
  r = test::runPhotic("extract --scene " + scene + " --field ramp --iso 0.25 -o " + dir + "/ramp.ply --ascii -q");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readFileBytes(dir + "/ramp.ply").rfind("ply\nformat ascii 1.0", 0), 0u);
  r = test::runPhotic("extract --scene " + scene + " --normals mesh -o " + dir + "/t2.obj -q");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readFileBytes(dir + "/t2.obj").find("# photic isosurface"), 0u);
}

TEST(ExtractCli, BadInputExitsTwoAndWritesNothing) {
  std::string dir = test::tempDir("extract_cli_bad");
  std::string scene = writeScene(dir);
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"--field nope -o " + dir + "/a.ply", "nope"},
      {"--iso 7 -o " + dir + "/a.ply", "outside the range"},
      {"-o " + dir + "/missing/a.ply", "does not exist"},
      {"-o " + dir + "/a.stl", "expects .ply, .obj"},
      {"--lines " + dir + "/a.txt", "--lines expects .obj"},
      {"--normals bent -o " + dir + "/a.ply", "--normals"},
  };
  for (const Case& c : cases) {
    auto r = test::runPhotic("extract --scene " + scene + " " + c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  auto r = test::runPhotic("extract " + dir + "/no_such_mesh.off --iso 0 -o " + dir + "/a.ply");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("no_such_mesh.off"), std::string::npos) << r.err;
  r = test::runPhotic("extract --scene " + scene + " --iso 0");
  EXPECT_EQ(r.exitCode, 0) << r.err;  // nothing asked to be written: statistics only
  // Nothing but the scene was written (no temporary files either).
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

}  // namespace
}  // namespace photic
