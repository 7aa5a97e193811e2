#include "mesh/surface_pel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "analytic_surface.h"

namespace photic {
namespace {

TriangleMesh unitIsosurface(const std::string& field, uint32_t n, double h) {
  return test::unitIsosurface(test::gridMesh(n, field, analyticField(field), h));
}

TEST(TangentGradient, ExactForLinearFunctionsOnAPlane) {
  // A 5x5 vertex grid of the plane z = 0, split into triangles both ways.
  TriangleMesh s;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) s.positions.emplace_back(i * 0.3, j * 0.2 + 0.05 * (i % 2), 0.0);
  for (uint32_t j = 0; j < 4; ++j)
    for (uint32_t i = 0; i < 4; ++i) {
      uint32_t a = j * 5 + i, b = a + 1, c = a + 6, d = a + 5;
      if ((i + j) % 2) s.triangles.push_back({a, b, c}), s.triangles.push_back({a, c, d});
      else s.triangles.push_back({a, b, d}), s.triangles.push_back({b, c, d});
    }
  std::vector<glm::vec3> normals(s.vertexCount(), glm::vec3(0, 0, 1));
  std::vector<double> f;
  for (const glm::dvec3& p : s.positions) f.push_back(2 * p.x - 3 * p.y + 1);
  for (const glm::dvec3& g : tangentGradient(s, normals, f)) {
    EXPECT_NEAR(g.x, 2.0, 1e-12);
    EXPECT_NEAR(g.y, -3.0, 1e-12);
    EXPECT_NEAR(g.z, 0.0, 1e-12);
  }
}

// Length of the lines, split by how squarely the surface faces the light there (|n . l|
// interpolated from the nearest line point's intensity is not stored: use the geometry of a
// sphere-like surface centred at the origin, n ~ p / |p|).
struct FacingSplit {
  double facing = 0, grazing = 0;  // length where |n . l| > 0.5, and the rest
};

FacingSplit splitByFacing(const std::vector<Polyline>& lines, const glm::dvec3& light) {
  FacingSplit s;
  for (const Polyline& l : lines)
    for (size_t k = 0; k + 1 < l.points.size(); ++k) {
      const glm::dvec3 m = 0.5 * (l.points[k] + l.points[k + 1]);
      const double len = glm::length(l.points[k + 1] - l.points[k]);
      (std::abs(glm::dot(glm::normalize(m), glm::normalize(light - m))) > 0.5 ? s.facing : s.grazing) += len;
    }
  return s;
}

TEST(SurfacePels, SphereLinesHugTheSilhouetteBumpyOnesDoNot) {
  // A point light at the eye: on a sphere |grad I| grows monotonically towards the contour,
  // so the only PELs run next to the silhouette. A bumpy sphere has PELs along its bumps,
  // where the surface faces the light (the case of papers/README.md).
  const glm::dvec3 eye(0.6, -1.2, 0.9);  // unit-cube coordinates, distance 1.6
  SurfacePelOptions options;
  options.light = eye;
  const SurfacePels sphere = surfacePels(unitIsosurface("sphere", 40, 0.7), options);
  const SurfacePels bumpy = surfacePels(unitIsosurface("bumpy_sphere", 40, 0.7), options);
  const FacingSplit s = splitByFacing(sphere.lines, eye), b = splitByFacing(bumpy.lines, eye);
  EXPECT_GT(s.grazing, 1.0);
  EXPECT_LT(s.facing, 0.05 * s.grazing) << "interior lines on a plain sphere";
  EXPECT_GT(b.facing, 0.5) << "no lines along the bumps";
  EXPECT_GT(b.facing, 0.3 * (b.facing + b.grazing));
  // Every crossing point of a line has G above the threshold and lies on the surface.
  for (const Polyline& l : bumpy.lines)
    for (size_t k = 0; k < l.points.size(); ++k) {
      EXPECT_GE(l.gradient[k], 0.0f);
      EXPECT_NEAR(glm::length(l.points[k]), 0.6 / 1.4, 0.12 * 0.6 / 1.4);
    }
}

TEST(SurfacePels, ThresholdsOnlyRemoveLinesAndPolylinesShareTheirPoints) {
  SurfacePelOptions all;
  all.light = glm::dvec3(1.0, 1.2, 0.4);
  all.minStrength = 0;
  const TriangleMesh s = unitIsosurface("bumpy_sphere", 32, 0.7);
  const SurfacePels a = surfacePels(s, all);
  SurfacePelOptions strong = all;
  strong.minStrength = 0.2;
  const SurfacePels b = surfacePels(s, strong);
  EXPECT_EQ(a.segments, b.segments);
  EXPECT_EQ(b.lines.size() + b.droppedLines, a.lines.size());
  EXPECT_LT(b.lines.size(), a.lines.size());
  for (const Polyline& l : b.lines) EXPECT_GE(l.strength, 0.2);
  // Chaining joins segments at shared crossings: no point appears in two polylines, and the
  // number of segments is the number of links.
  std::set<std::array<double, 3>> seen;
  size_t links = 0;
  for (const Polyline& l : a.lines) {
    links += l.points.size() - (l.closed ? 0 : 1);
    for (const glm::dvec3& p : l.points) EXPECT_TRUE(seen.insert({p.x, p.y, p.z}).second);
  }
  EXPECT_EQ(links, a.segments);
  // Deterministic: the same input gives the same lines, bit for bit.
  const SurfacePels again = surfacePels(s, all);
  ASSERT_EQ(again.lines.size(), a.lines.size());
  for (size_t i = 0; i < a.lines.size(); ++i) EXPECT_EQ(again.lines[i].points, a.lines[i].points);
}

}  // namespace
}  // namespace photic
