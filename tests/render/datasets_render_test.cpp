// The walk against Embree on every shared data set: for each ray, the length the walk
// spends inside the mesh equals the total length of the ray's chords between Embree's entry
// and exit faces, and no ray is lost (step cap) or leaks through a crack.
#include <gtest/gtest.h>

#include <random>

#include "mesh/load.h"
#include "render_test_support.h"
#include "test_support.h"

namespace photic {
namespace {

class DatasetChords : public ::testing::TestWithParam<const char*> {};

TEST_P(DatasetChords, WalkLengthEqualsEmbreeChords) {
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/" + GetParam());
  TransferFunction tf({TfPoint{0.0f, glm::vec3(1.0f), 1.0f}});
  test::RenderFixture fx(std::move(mesh), tf);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int inMesh = 0, mismatched = 0;
  double worst = 0;
  for (int i = 0; i < 4000; ++i) {
    glm::vec3 target(0.5f * u(rng), 0.5f * u(rng), 0.5f * u(rng));
    glm::vec3 origin = 2.0f * glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f));
    Ray ray{origin, glm::normalize(target - origin)};
    Renderer::ChordCheck c = fx.renderer->checkChords(ray);
    ASSERT_FALSE(c.stepCap) << "ray " << i;
    if (c.embreeChords == 0 && c.walkSegments == 0) continue;
    ++inMesh;
    // 1e-5 relative to the chord; chords under 5 % of the mesh's size are held to 5e-7
    // unit-cube lengths instead, two float ulps of the ray parameter (t ~ 2.5 here), which
    // is the resolution of both Embree's t and the walk's.
    double err = std::abs(c.walkLength - c.embreeLength) / std::max(c.embreeLength, 0.05);
    worst = std::max(worst, err);
    if (err > 1e-5) ++mismatched;
    // Beyond 1e-5 only rays grazing a boundary edge, where Embree's test and the walk's pick
    // the two faces of the edge differently; never beyond 1e-4.
    EXPECT_LT(err, 1e-4) << "ray " << i << ": walk " << c.walkLength << " in " << c.walkSegments
                         << " cells, Embree " << c.embreeLength << " in " << c.embreeChords << " chords";
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("[ chords ] %s: %d rays in the mesh, %d beyond 1e-5, worst %.3g\n", GetParam(), inMesh, mismatched, worst);
  EXPECT_GT(inMesh, 300);
  EXPECT_LE(mismatched, inMesh / 200) << "worst relative error " << worst;
}

INSTANTIATE_TEST_SUITE_P(Shared, DatasetChords,
                         ::testing::Values("bluntfin/bluntfin.off", "oxygen_post/post.off", "combustor/comb.off",
                                           "rectgrid2/RectGrid2.off", "carotid/carotid.off",
                                           "disk_out_ref/disk_out_ref.off", "torso/torso_laplace.off",
                                           "torso/heart_tmp.off", "vtk_post/post.vtk", "vtk_small/tetraMesh.vtk",
                                           "vtk_small/Tetrahedron.vtu"),
                         [](const auto& info) { return test::testName(info.param); });

}  // namespace
}  // namespace photic
