#include "mesh/build/tetgen_builder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "build_checks.h"
#include "mesh/build/builders.h"
#include "mesh/build/closed_surface.h"
#include "mesh/io/surface_read.h"

namespace photic {
namespace {

const double kRadius = 0.6;  // datasets/surfaces/sphere.off

TEST(TetgenBuilder, SphereIsPositiveFillsTheSurfaceAndCarriesTheSignedDistance) {
  TetgenBuildDesc desc;
  desc.surface = test::sourceDir() + "/datasets/surfaces/sphere.off";
  desc.maxVolume = 0.002;
  RawMesh raw = buildFromDesc(desc);
  TetMesh mesh = test::expectBuildSound(raw, "tetgen_sphere");

  TriangleMesh surface = readSurface(desc.surface);
  prepareClosedSurface(surface, desc.surface);
  double enclosed = enclosedVolume(surface);
  EXPECT_NEAR(test::rawVolume(raw), enclosed, 0.01 * enclosed);
  EXPECT_NEAR(enclosed, 4.0 / 3.0 * M_PI * kRadius * kRadius * kRadius, 0.03 * enclosed);  // the polyhedron vs the sphere

  // Mesh size h: the median edge length. The field is negative inside, so it approximates
  // -(r - |x|) = |x| - r, within h / 2 at interior vertices.
  std::vector<double> edges;
  for (size_t t = 0; t < raw.tetCount(); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const double* a = &raw.positions[3 * raw.tets[4 * t + i]];
        const double* b = &raw.positions[3 * raw.tets[4 * t + j]];
        edges.push_back(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
      }
  std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
  double h = edges[edges.size() / 2];
  ASSERT_EQ(raw.fields.size(), 1u);
  ASSERT_EQ(raw.fields[0].name, "signed_distance");
  size_t interior = 0;
  double worst = 0;
  for (size_t v = 0; v < raw.vertexCount(); ++v) {
    double r = std::hypot(raw.positions[3 * v], raw.positions[3 * v + 1], raw.positions[3 * v + 2]);
    if (r > kRadius - 0.5 * h) continue;
    ++interior;
    EXPECT_LT(raw.fields[0].values[v], 0.0);
    worst = std::max(worst, std::abs(raw.fields[0].values[v] - (r - kRadius)));
  }
  EXPECT_GT(interior, 20u);
  EXPECT_LE(worst, 0.5 * h) << "h " << h;
}

}  // namespace
}  // namespace photic
