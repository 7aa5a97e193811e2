#include "mesh/surface_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace photic {
namespace {

TEST(SurfaceStats, ShapeOfARegularTetrahedronAndOfASliver) {
  // Alternate corners of a cube: a regular tetrahedron of edge 2 sqrt 2, outward faces.
  TriangleMesh tet;
  tet.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  tet.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  SurfaceStats st = surfaceStats(tet);
  EXPECT_TRUE(st.closedManifold());
  EXPECT_EQ(st.euler(), 2);
  EXPECT_NEAR(st.meanEdgeLength, 2 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(st.minAngle, 60, 1e-9);
  EXPECT_NEAR(st.maxAngle, 60, 1e-9);
  EXPECT_NEAR(st.angleDeviation, 0, 1e-6);
  // A right isosceles triangle and a zero-area one (0, 0, 180 by definition).
  TriangleMesh two;
  two.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
  two.triangles = {{0, 1, 2}, {0, 1, 3}};
  st = surfaceStats(two);
  EXPECT_NEAR(st.minAngle, 0, 1e-12);
  EXPECT_NEAR(st.maxAngle, 180, 1e-12);
  // Angles 90, 45, 45, 0, 0, 180: deviations 30, 15, 15, 60, 60, 120.
  EXPECT_NEAR(st.angleDeviation, std::sqrt((900.0 + 225 + 225 + 3600 + 3600 + 14400) / 6), 1e-9);
  EXPECT_NEAR(st.meanEdgeLength, (1 + std::sqrt(2.0) + 1 + 2 + 1) / 5, 1e-12);
}

}  // namespace
}  // namespace photic
