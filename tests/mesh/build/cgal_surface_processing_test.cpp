#include "mesh/build/cgal_surface_processing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "../analytic_surface.h"
#include "core/error.h"
#include "mesh/marching_tets.h"
#include "mesh/surface_stats.h"

namespace photic {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadius = 0.6;  // analytic_fields.h's sphere

struct Extracted {
  TriangleMesh surface;
  std::vector<glm::dvec3> gradients;  // marching tets' interpolated Green-Gauss gradients
  double spacing = 0;                 // grid spacing (data units)
};

// The sphere |p| = 0.6 on an n^3 grid over [-h, h]^3.
Extracted sphere(uint32_t n, double h = 1.0) {
  TetMesh mesh = test::gridMesh(n, "sphere", analyticField("sphere"), h);
  Extracted e;
  e.surface = marchingTets(mesh, 0, computeGradients(mesh, 0), 0.0f, NormalSource::Gradient, nullptr, &e.gradients);
  e.spacing = 2 * h / (n - 1);
  return e;
}

double largestRadialError(const TriangleMesh& s) {
  double worst = 0;
  for (const glm::dvec3& p : s.positions) worst = std::max(worst, std::abs(glm::length(p) - kRadius));
  return worst;
}

void expectOnInput(const ProcessedSurface& p, const TriangleMesh& input) {
  EXPECT_EQ(p.selfIntersections, 0u);
  ASSERT_EQ(p.origins.size(), p.surface.vertexCount());
  // Each vertex is exactly the blend its origin names (the same arithmetic, the same bits).
  const std::vector<glm::dvec3> blended = resampleOnInput(input.positions, input, p.origins);
  for (size_t i = 0; i < blended.size(); ++i) {
    ASSERT_EQ(blended[i], p.surface.positions[i]) << i;
    const glm::dvec3& w = p.origins[i].weights;
    EXPECT_GE(std::min({w.x, w.y, w.z}), 0.0);
    EXPECT_NEAR(w.x + w.y + w.z, 1.0, 1e-12);
  }
}

TEST(SurfaceProcessing, RemeshedSphereIsClosedOnTheSphereAtTheTargetLength) {
  const Extracted e = sphere(32);
  const SurfaceStats before = surfaceStats(e.surface);
  for (double factor : {1.0, 2.0}) {
    SurfaceProcessing options;
    options.remeshEdgeLength = factor * before.meanEdgeLength;
    const ProcessedSurface p = processSurface(e.surface, options, "sphere");
    const SurfaceStats st = surfaceStats(p.surface);
    EXPECT_TRUE(st.closedManifold()) << factor;
    EXPECT_EQ(st.euler(), 2) << factor;
    EXPECT_EQ(st.isolatedVertices, 0u);
    EXPECT_GT(st.signedVolume, 0) << "orientation kept (normals out)";
    EXPECT_NEAR(st.area, 4 * kPi * kRadius * kRadius, 0.01 * 4 * kPi * kRadius * kRadius) << factor;
    EXPECT_NEAR(st.meanEdgeLength, options.remeshEdgeLength, 0.2 * options.remeshEdgeLength) << factor;
    // On the extracted surface, which lies within 0.3 grid spacings of the sphere.
    EXPECT_LT(largestRadialError(p.surface), 0.3 * e.spacing) << factor;
    expectOnInput(p, e.surface);
    // Isotropic: marching tets' slivers are gone.
    EXPECT_LT(before.minAngle, 5.0);
    EXPECT_GT(st.minAngle, 15.0) << factor;
    EXPECT_LT(st.angleDeviation, 0.6 * before.angleDeviation) << factor;
    if (factor == 2.0) {
      EXPECT_LT(st.triangles, before.triangles / 2);
    }
  }
}

TEST(SurfaceProcessing, SmoothingImprovesTheAnglesAndKeepsTheSphere) {
  const Extracted e = sphere(24);
  const SurfaceStats before = surfaceStats(e.surface);
  for (SmoothMethod method : {SmoothMethod::Angle, SmoothMethod::Tangential}) {
    SurfaceProcessing options;
    options.smoothIterations = 5;
    options.smoothMethod = method;
    const ProcessedSurface p = processSurface(e.surface, options, "sphere");
    const SurfaceStats st = surfaceStats(p.surface);
    const char* name = method == SmoothMethod::Angle ? "angle" : "tangential";
    EXPECT_EQ(p.smoothIterationsDone, 5u) << name;
    EXPECT_FALSE(p.smoothStopped) << name;
    EXPECT_TRUE(st.closedManifold()) << name;
    EXPECT_EQ(st.euler(), 2) << name;
    // Smoothing moves vertices and keeps the connectivity (repairs of degenerate triangles aside).
    if (p.degenerateRemoved == 0) {
      EXPECT_EQ(p.surface.triangles, e.surface.triangles) << name;
    }
    EXPECT_LT(st.angleDeviation, 0.8 * before.angleDeviation) << name;
    if (method == SmoothMethod::Angle) {
      EXPECT_GE(st.minAngle, before.minAngle) << "safety constraints";
    }
    EXPECT_LT(largestRadialError(p.surface), 0.3 * e.spacing) << name;
    EXPECT_NEAR(st.area, before.area, 0.01 * before.area) << name;
    expectOnInput(p, e.surface);
  }
  // Remeshing, then smoothing.
  SurfaceProcessing both;
  both.remeshEdgeLength = before.meanEdgeLength;
  both.smoothIterations = 3;
  const ProcessedSurface p = processSurface(e.surface, both, "sphere");
  const SurfaceStats st = surfaceStats(p.surface);
  EXPECT_TRUE(st.closedManifold());
  EXPECT_EQ(st.euler(), 2);
  EXPECT_GT(st.minAngle, 15.0);
}

TEST(SurfaceProcessing, GradientsResampledAtTheNewVerticesGiveRadialNormals) {
  const Extracted e = sphere(24);
  SurfaceProcessing options;
  options.remeshEdgeLength = surfaceStats(e.surface).meanEdgeLength;
  options.smoothIterations = 2;
  ProcessedSurface p = processSurface(e.surface, options, "sphere");
  const std::vector<glm::vec3> normals =
      gradientNormals(p.surface, resampleOnInput(e.gradients, e.surface, p.origins));
  ASSERT_EQ(normals.size(), p.surface.vertexCount());
  // The Green-Gauss gradient of |p| - r on a grid is radial to within a few degrees.
  double worst = 1;
  for (size_t i = 0; i < normals.size(); ++i)
    worst = std::min(worst, glm::dot(glm::dvec3(normals[i]), glm::normalize(p.surface.positions[i])));
  EXPECT_GT(worst, std::cos(5.0 * kPi / 180));
}

TEST(SurfaceProcessing, SameInputSameBits) {
  const Extracted e = sphere(20);
  SurfaceProcessing options;
  options.remeshEdgeLength = 0.8 * surfaceStats(e.surface).meanEdgeLength;
  options.smoothIterations = 2;
  const ProcessedSurface a = processSurface(e.surface, options, "sphere");
  const ProcessedSurface b = processSurface(e.surface, options, "sphere");
  ASSERT_EQ(a.surface.vertexCount(), b.surface.vertexCount());
  ASSERT_EQ(a.surface.triangles, b.surface.triangles);
  EXPECT_EQ(std::memcmp(a.surface.positions.data(), b.surface.positions.data(),
                        a.surface.vertexCount() * sizeof(glm::dvec3)),
            0);
}

TEST(SurfaceProcessing, OpenSurfaceKeepsItsBoundaryCurve) {
  // The sphere r = 0.6 on a grid over [-0.5, 0.5]^3: six caps cut off, a surface with six
  // boundary loops on the faces of the box (Euler 2 - 6).
  const Extracted e = sphere(20, 0.5);
  const SurfaceStats before = surfaceStats(e.surface);
  ASSERT_GT(before.boundaryEdges, 0u);
  ASSERT_EQ(before.euler(), -4);
  auto boundaryPoints = [](const TriangleMesh& s) {
    std::map<std::pair<uint32_t, uint32_t>, int> count;
    for (const glm::uvec3& t : s.triangles)
      for (int k = 0; k < 3; ++k) ++count[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    std::vector<glm::dvec3> points;
    for (const auto& [edge, n] : count)
      if (n == 1) points.push_back(s.positions[edge.first]), points.push_back(s.positions[edge.second]);
    return points;
  };
  const std::vector<glm::dvec3> inputBoundary = boundaryPoints(e.surface);
  for (double factor : {0.7, 1.5}) {
    SurfaceProcessing options;
    options.remeshEdgeLength = factor * before.meanEdgeLength;
    options.smoothIterations = 2;
    const ProcessedSurface p = processSurface(e.surface, options, "sphere");
    const SurfaceStats st = surfaceStats(p.surface);
    EXPECT_EQ(st.euler(), before.euler()) << factor;
    EXPECT_EQ(st.nonManifoldEdges + st.misorientedEdges, 0u) << factor;
    EXPECT_GE(st.boundaryEdges, before.boundaryEdges) << "split, never collapsed";
    // Every boundary point of the input is still one (within rounding of the snap), and
    // every new boundary point lies on a face of the box.
    const std::vector<glm::dvec3> outputBoundary = boundaryPoints(p.surface);
    for (const glm::dvec3& q : inputBoundary) {
      double nearest = 1e9;
      for (const glm::dvec3& r : outputBoundary) nearest = std::min(nearest, glm::length(q - r));
      EXPECT_LT(nearest, 1e-12) << factor;
    }
    for (const glm::dvec3& r : outputBoundary) {
      const double onFace = 0.5 - std::max({std::abs(r.x), std::abs(r.y), std::abs(r.z)});
      EXPECT_NEAR(onFace, 0.0, 1e-12) << factor;
    }
  }
}

TEST(SurfaceProcessing, RefusesANonManifoldSurface) {
  TriangleMesh fin;  // three triangles on one edge
  fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  SurfaceProcessing options;
  options.smoothIterations = 1;
  try {
    processSurface(fin, options, "fin.ply");
    FAIL() << "no error";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("fin.ply"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("non-manifold"), std::string::npos) << err.what();
  }
  EXPECT_THROW(processSurface(TriangleMesh{}, options, "empty"), InputError);
}

}  // namespace
}  // namespace photic
