// Golden images of shipped scenes: rendered small, compared with the reference PNG beside
// the test by RMSE and maximum difference. PHOTIC_UPDATE_GOLDEN=1 rewrites the references
// (look at them before committing).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "render/image_output.h"
#include "test_support.h"

namespace photic {
namespace {

struct GoldenCase {
  const char* scene;      // under datasets/scenes
  const char* reference;  // under tests/golden
  bool needsDatasets;
  double maxRmse, maxDiff;
};

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, MatchesReference) {
  const GoldenCase& g = GetParam();
  if (g.needsDatasets) {
    PHOTIC_REQUIRE_DATASETS(dir);
  }
  const std::string scene = test::sourceDir() + "/datasets/scenes/" + g.scene;
  const std::string reference = test::sourceDir() + "/tests/golden/" + g.reference;
  const std::string out = test::tempDir("golden") + "/" + g.reference;
  test::RunResult r = test::runPhotic("render -q '" + scene + "' --size 128x128 -o '" + out + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const char* update = std::getenv("PHOTIC_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::filesystem::copy_file(out, reference, std::filesystem::copy_options::overwrite_existing);
    GTEST_SKIP() << "rewrote " << reference;
  }
  ImageData a = readImage(out), b = readImage(reference);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.channels, b.channels);
  double sum = 0, maxDiff = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    double d = double(a.pixels[i]) - double(b.pixels[i]);
    sum += d * d;
    maxDiff = std::max(maxDiff, std::abs(d));
  }
  double rmse = std::sqrt(sum / double(a.pixels.size()));
  RecordProperty("rmse", std::to_string(rmse));
  EXPECT_LE(rmse, g.maxRmse);
  EXPECT_LE(maxDiff, g.maxDiff);
  EXPECT_FALSE(a.sceneJson.empty()) << "the scene is missing from the image metadata";
}

INSTANTIATE_TEST_SUITE_P(Scenes, Golden,
                         ::testing::Values(GoldenCase{"torus.json", "torus_128.png", false, 2e-3, 0.05},
                                           GoldenCase{"vtk_post.json", "vtk_post_128.png", true, 2e-3, 0.05}),
                         [](const auto& info) { return test::testName(info.param.reference); });

}  // namespace
}  // namespace photic
