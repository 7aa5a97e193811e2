// photic build: an open and a self-intersecting surface are refused with one clear line and
// exit code 2, writing nothing; the same input gives the same output bytes. (The whole
// corpus of bad surfaces and samples is checked in-process: tests/mesh/build/builders_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/file_io.h"
#include "test_support.h"

namespace photic {
namespace {

namespace fs = std::filesystem;

TEST(BuildCli, OpenAndSelfIntersectingSurfacesNameTheProblem) {
  std::string bad = test::testDataDir() + "/bad_surfaces/";
  std::string out = test::tempDir("build_bad2") + "/out.vtu";
  for (auto [file, problem] : {std::pair<const char*, const char*>{"open_box.off", "open surface"},
                                {"self_intersecting.off", "self-intersecting surface"}}) {
    test::RunResult r = test::runPhotic("build tetgen '" + bad + file + "' -o '" + out + "'");
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(std::string(file) + ": " + problem), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(BuildCli, SameInputGivesTheSameBytes) {
  std::string dir = test::tempDir("build_determinism");
  std::string surfaces = test::sourceDir() + "/datasets/surfaces/";
  {
    std::ofstream csv(dir + "/s.csv");
    for (int i = 0; i < 200; ++i) csv << (i * 37 % 101) / 101.0 << "," << (i * 53 % 97) / 97.0 << "," << (i * 71 % 89) / 89.0 << "," << i << "\n";
  }
  const std::string builds[] = {
      "build tetgen '" + surfaces + "torus.off' -a 0.002 --refine-center 0.6,0,0 --refine-radius 0.2 "
      "--refine-max-volume 0.0002 --field signed_distance --field torus",
      "build implicit --function bumpy_sphere --facet-size 0.1 --facet-distance 0.01 --cell-size 0.15",
      "build points '" + dir + "/s.csv'"};
  for (const std::string& b : builds) {
    std::string a = dir + "/a.vtu", c = dir + "/b.vtu";
    test::RunResult r1 = test::runPhotic(b + " -o '" + a + "'");
    test::RunResult r2 = test::runPhotic(b + " --quiet -o '" + c + "'");
    ASSERT_EQ(r1.exitCode, 0) << b << ": " << r1.err;
    ASSERT_EQ(r2.exitCode, 0) << b << ": " << r2.err;
    EXPECT_NE(r1.out.find("0 flipped, 0 dropped"), std::string::npos) << r1.out;
    EXPECT_TRUE(r2.out.empty());
    EXPECT_EQ(readFileBytes(a), readFileBytes(c)) << b;
  }
}

}  // namespace
}  // namespace photic
