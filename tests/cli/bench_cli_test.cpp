#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace photic {
namespace {

const char* kBenchScene = R"({
  "mesh": {"grid": {"points": [10, 10, 10], "fields": ["sphere", "ramp"]}},
  "transfer_function": {"colormap": "viridis", "opacity": [[-0.6, 0.0], [1.0, 3.0]]},
  "isosurfaces": [{"value": 0.0, "color": [0.9, 0.5, 0.3]}],
  "image": {"width": 32, "height": 24}
})";

std::string writeBenchScene(const std::string& dir) { return test::writeTextFile(dir + "/scene.json", kBenchScene); }

TEST(BenchCli, JsonHasEveryFieldAndCountsMatchRender) {
  std::string dir = test::tempDir("bench_cli");
  std::string scene = writeBenchScene(dir);
  auto r = test::runPhotic("bench " + scene + " --json --runs 3 --warmup 1 --threads 2 --variant \"plain: \"" +
                           " --variant \"noiso: render.volume=true; isosurfaces=[]\"" +
                           " --variant \"small: image.width=16; image.height=12\"");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"scene", "width", "height", "threads", "runs", "warmup", "tets", "rss_bytes_per_tet"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["runs"].get<int>(), 3);
  EXPECT_EQ(j["threads"].get<int>(), 2);
  ASSERT_EQ(j["variants"].size(), 3u);
  for (const auto& v : j["variants"]) {
    for (const char* key : {"name", "rays", "cell_steps", "iso_hits", "render", "cell_steps_per_second_per_thread",
                            "stages", "bytes_per_tet", "ratio", "counts_equal_across_runs", "cpu",
                            "cell_steps_per_cpu_second"})
      EXPECT_TRUE(v.contains(key)) << key;
    for (const char* key : {"median", "min", "max", "runs"}) EXPECT_TRUE(v["render"].contains(key)) << key;
    for (const char* key : {"load", "gradients", "table", "embree", "first_ray"})
      EXPECT_TRUE(v["stages"].contains(key)) << key;
    EXPECT_EQ(v["render"]["runs"].size(), 3u);
    EXPECT_TRUE(v["counts_equal_across_runs"].get<bool>());
    EXPECT_EQ(v["step_cap_rays"].get<int>(), 0);
    EXPECT_GT(v["bytes_per_tet"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["variants"][0]["name"], "plain");
  EXPECT_DOUBLE_EQ(j["variants"][0]["ratio"].get<double>(), 1.0);
  EXPECT_EQ(j["variants"][0]["rays"].get<int>(), 32 * 24);
  EXPECT_GT(j["variants"][0]["iso_hits"].get<int>(), 0);
  EXPECT_EQ(j["variants"][1]["iso_hits"].get<int>(), 0);
  EXPECT_EQ(j["variants"][2]["rays"].get<int>(), 16 * 12);

  // The same counts as one frame of photic render.
  auto one = test::runPhotic("render " + scene + " -o " + dir + "/a.png --json");
  ASSERT_EQ(one.exitCode, 0) << one.err;
  auto rj = nlohmann::json::parse(one.out);
  for (const char* key : {"rays", "cell_steps", "iso_hits", "entry_queries", "reentries"})
    EXPECT_EQ(rj[key].get<long long>(), j["variants"][0][key].get<long long>()) << key;
}

TEST(BenchCli, TextOutputAndSizeFlag) {
  std::string dir = test::tempDir("bench_cli2");
  std::string scene = writeBenchScene(dir);
  auto r = test::runPhotic("bench " + scene + " --runs 1 --warmup 0 --size 8x6");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* word : {"cell steps", "median", "M steps/s/thr", "first ray", "bytes/tet"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;
}

// prepareScene releases the mesh's tets and neighbours and the per-tet gradients once the
// renderer holds its walk records: a variant with another transfer function builds its walk
// region (empty-space skipping, its own Embree scene) after that, from the records, and must
// walk exactly what a render that built the region before the release walks.
TEST(BenchCli, RegionBuiltAfterTheReleaseWalksTheSame) {
  std::string dir = test::tempDir("bench_cli_release");
  const std::string scene = test::writeTextFile(dir + "/scene.json", R"({
    "mesh": {"grid": {"points": [20, 20, 20], "fields": ["sphere"]}},
    "transfer_function": {"colormap": "viridis", "opacity": [[0.3, 0.0], [0.31, 2.0], [1.0, 2.0]]},
    "image": {"width": 40, "height": 40}
  })");
  const std::string other = "transfer_function.opacity=[[-0.6, 2.0], [-0.2, 2.0], [-0.19, 0.0]]";
  auto r = test::runPhotic("bench " + scene + " --json --runs 1 --warmup 0 --variant \"a: \" --variant \"b: " + other +
                           "\"");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["variants"].size(), 2u);
  const auto& b = j["variants"][1];
  EXPECT_LE(b["bytes_per_tet"].get<double>(), 100.0);
  EXPECT_EQ(b["step_cap_rays"].get<int>(), 0);
  auto one = test::runPhotic("render " + scene + " -o " + dir + "/b.png --json --set \"" + other + "\"");
  ASSERT_EQ(one.exitCode, 0) << one.err;
  auto rj = nlohmann::json::parse(one.out);
  for (const char* key : {"rays", "cell_steps", "entry_queries", "reentries"})
    EXPECT_EQ(rj[key].get<long long>(), b[key].get<long long>()) << key;
  // The region skips something (else the test would not reach the rebuilt region's scene).
  auto all = test::runPhotic("render " + scene + " -o " + dir + "/c.png --json --set \"" + other +
                             "\" --set render.skip_empty=false");
  ASSERT_EQ(all.exitCode, 0) << all.err;
  EXPECT_GT(nlohmann::json::parse(all.out)["cell_steps"].get<long long>(), b["cell_steps"].get<long long>());
}

TEST(BenchCli, BadVariantExits2BeforeAnyFrame) {
  std::string dir = test::tempDir("bench_cli3");
  std::string scene = writeBenchScene(dir);
  auto r = test::runPhotic("bench " + scene + " --json --variant \"ok: camera.fov=40\" --variant \"bad: camera.fvo=3\"");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("--variant bad"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("camera.fvo"), std::string::npos) << r.err;
  r = test::runPhotic("bench " + scene + " --variant \"no colon here\"");
  EXPECT_EQ(r.exitCode, 2);
  r = test::runPhotic("bench " + scene + " --runs 0");
  EXPECT_EQ(r.exitCode, 2);
  r = test::runPhotic("bench " + scene + " --set camera.fvo=3");
  EXPECT_EQ(r.exitCode, 2);
}

}  // namespace
}  // namespace photic
