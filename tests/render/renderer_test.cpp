#include "render/renderer.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <random>

#include "render_test_support.h"

namespace photic {
namespace {

using test::RenderFixture;

TransferFunction constantTf(float tau, glm::vec3 color = {0.2f, 0.6f, 0.9f}) {
  return TransferFunction({TfPoint{-1e6f, color, tau}, TfPoint{1e6f, color, tau}});
}

RenderSettings dvrOnly() {
  RenderSettings s;
  s.background = glm::vec4(0.0f);
  s.earlyTermination = 1.0f;
  return s;
}

TEST(Renderer, BeerLambertThroughConstantBox) {
  // The cube [-1,1]^3 is the unit cube [-0.5,0.5]^3 after normalisation: every axis-parallel
  // ray through it has length 1.
  const float tau = 1.7f;
  RenderFixture fx(test::gridMesh(7, GridSplit::Six, "c", [](const glm::dvec3&) { return 0.5; }), constantTf(tau));
  Camera cam = test::lookAt({0.0, 0.0, 3.0}, 32, 32, 30.0, Projection::Orthographic, 0.9);
  RenderStats stats;
  Frame f = fx.renderer->render(cam, dvrOnly(), stats);
  const float alpha = 1.0f - std::exp(-tau);
  for (const glm::vec4& c : f.color) {
    EXPECT_NEAR(c.a, alpha, 1e-5);
    EXPECT_NEAR(c.r, 0.2f * alpha, 1e-5);
    EXPECT_NEAR(c.b, 0.9f * alpha, 1e-5);
  }
  EXPECT_EQ(stats.raysInMesh, 32u * 32u);
  EXPECT_EQ(stats.stepCapRays, 0u);
}

TEST(Renderer, LinearFieldThroughSlabMatchesOneSegment) {
  // s = z is linear along a ray parallel to z: the whole chord is one linear segment, so the
  // walk's composition of per-cell pieces must equal the exact integral of the chord.
  TransferFunction tf({TfPoint{-1.0f, {1.0f, 0.2f, 0.0f}, 0.5f}, TfPoint{0.0f, {0.1f, 0.9f, 0.3f}, 3.0f},
                       TfPoint{0.4f, {0.0f, 0.3f, 1.0f}, 0.2f}, TfPoint{1.0f, {0.8f, 0.8f, 0.8f}, 2.0f}});
  RenderFixture fx(test::gridMesh(9, GridSplit::Five, "z", [](const glm::dvec3& p) { return p.z; }), tf);
  Camera cam = test::lookAt({0.0, 0.0, 3.0}, 16, 16, 30.0, Projection::Orthographic, 0.9);
  RenderSettings s = dvrOnly();
  s.integrator = Integrator::Exact;
  RenderStats stats;
  Frame f = fx.renderer->render(cam, s, stats);
  // The ray goes down from z = 1 to z = -1: length 1 in unit-cube coordinates.
  glm::vec4 expected = fx.pre->segmentExact(1.0f, -1.0f, 1.0f);
  for (const glm::vec4& c : f.color)
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(c[k], expected[k], 2e-5);
  // And the table integrator within 1/255.
  s.integrator = Integrator::Table;
  f = fx.renderer->render(cam, s, stats);
  for (const glm::vec4& c : f.color)
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(c[k], expected[k], 1.0 / 255);
}

TEST(Renderer, SphereIsosurfaceDepthMatchesAnalyticIntersection) {
  const double r = 0.6;
  const uint32_t n = 33;
  RenderFixture fx(test::gridMesh(n, GridSplit::Six, "d", [](const glm::dvec3& p) { return glm::length(p); }),
                   constantTf(0.0f));
  const glm::dvec3 eyeData(0.3, -2.5, 1.1);
  const double scale = fx.mesh.normalization.scale;  // 0.5
  Camera cam = test::lookAt(eyeData * scale, 48, 48, 35.0);
  RenderSettings s;
  s.volume = false;
  s.isosurfaces = {IsoSpec{float(r), glm::vec3(1.0f), 1.0f, {}}};
  s.lights = {LightSpec{}};
  RenderStats stats;
  Frame f = fx.renderer->render(cam, s, stats);
  const double h = 2.0 / (n - 1);
  int hits = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      Ray ray = cam.ray(x + 0.5, y + 0.5);
      glm::dvec3 o = glm::dvec3(ray.origin) / scale, d = glm::normalize(glm::dvec3(ray.direction));
      double b = glm::dot(o, d), c = glm::dot(o, o) - r * r, disc = b * b - c;
      size_t i = size_t(y) * 48 + x;
      if (disc < 0.02) continue;  // grazing rays: the piecewise-linear surface may differ
      double t = -b - std::sqrt(disc);
      ASSERT_EQ(f.isoId[i], 0) << x << "," << y;
      // Linear interpolation of |p| over tets with edges up to h sqrt 3 moves the surface
      // inwards by O(h^2 / r).
      EXPECT_NEAR(f.depth[i], t, 1.5 * h * h / r) << x << "," << y;
      ++hits;
    }
  EXPECT_GT(hits, 400);
  EXPECT_GE(stats.isoHits, static_cast<uint64_t>(hits));
}

TEST(Renderer, OutputIndependentOfThreadCount) {
  TransferFunction tf({TfPoint{0.0f, {1, 0, 0}, 0.5f}, TfPoint{0.8f, {0, 1, 0}, 4.0f}, TfPoint{1.8f, {0, 0, 1}, 1.0f}});
  RenderFixture fx(test::gridMesh(12, GridSplit::Five, "d", [](const glm::dvec3& p) { return glm::length(p); }), tf);
  Camera cam = test::lookAt({1.2, -1.9, 1.0}, 64, 48, 35.0);
  RenderSettings s;
  s.isosurfaces = {IsoSpec{0.7f, glm::vec3(0.9f), 0.6f, {}}, IsoSpec{1.1f, glm::vec3(0.5f, 0.5f, 1.0f), 0.4f, {}}};
  s.lights = {LightSpec{}};
  std::vector<Frame> frames;
  for (int threads : {1, 2, 8}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    RenderStats stats;
    frames.push_back(fx.renderer->render(cam, s, stats));
  }
  for (size_t k = 1; k < frames.size(); ++k) {
    EXPECT_EQ(0, std::memcmp(frames[0].color.data(), frames[k].color.data(), frames[0].color.size() * 16));
    EXPECT_EQ(frames[0].isoId, frames[k].isoId);
    EXPECT_EQ(0, std::memcmp(frames[0].depth.data(), frames[k].depth.data(), frames[0].depth.size() * 4));
  }
}

// The counts are kept per thread (not per tile): their sums, and the step-capped ray the
// stats name first (the first in row order), are the same whatever the threads, the tiles
// and the walk. A cap of 6 steps stops many of the rays.
TEST(Renderer, StatsIndependentOfThreadsAndTiles) {
  RenderFixture fx(
      test::gridMesh(10, GridSplit::Five, "d", [](const glm::dvec3& p) { return p.x + 2.0 * p.y; }),
      constantTf(0.5f));
  Camera cam = test::lookAt({1.3, -1.7, 1.1}, 61, 47, 35.0);
  RenderSettings base = dvrOnly();
  base.maxSteps = 6;
  // The reference: one tile, one thread, one ray at a time, rows in order.
  RenderSettings one = base;
  one.tileSize = 64;
  one.packets = false;
  RenderStats ref;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    fx.renderer->render(cam, one, ref);
  }
  ASSERT_GT(ref.stepCapRays, 100u);
  ASSERT_LT(ref.stepCapRays, ref.raysInMesh);  // some rays finish within the cap
  for (bool packets : {false, true})
    for (int tile : {3, 8, 16})
      for (int threads : {1, 2, 8}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
        RenderSettings s = base;
        s.packets = packets;
        s.tileSize = tile;
        RenderStats st;
        fx.renderer->render(cam, s, st);
        const std::string what = "packets " + std::to_string(packets) + ", tile " + std::to_string(tile) +
                                 ", " + std::to_string(threads) + " threads";
        test::expectSameCounts(ref, st, what);
      }
}

TEST(Renderer, WithoutHitLayersTheSameColours) {
  // RenderSettings::hitLayers off (outputs that store the colour only): the same colours, bit
  // for bit, in both walks, and no other layer; with lines on too.
  TransferFunction tf({TfPoint{0.0f, {1, 0, 0}, 0.5f}, TfPoint{0.8f, {0, 1, 0}, 4.0f}, TfPoint{1.8f, {0, 0, 1}, 1.0f}});
  RenderFixture fx(test::gridMesh(12, GridSplit::Five, "d", [](const glm::dvec3& p) { return glm::length(p); }), tf);
  Camera cam = test::lookAt({1.2, -1.9, 1.0}, 64, 48, 35.0);
  for (bool packets : {true, false})
    for (bool lines : {false, true}) {
      RenderSettings s;
      s.packets = packets;
      s.isosurfaces = {IsoSpec{0.7f, glm::vec3(0.9f), 0.6f, {}}};
      s.isosurfaces[0].pel.enabled = lines;
      s.lights = {LightSpec{}};
      RenderStats a, b;
      const Frame full = fx.renderer->render(cam, s, a);
      s.hitLayers = false;
      const Frame bare = fx.renderer->render(cam, s, b);
      ASSERT_EQ(full.color.size(), bare.color.size());
      EXPECT_EQ(0, std::memcmp(full.color.data(), bare.color.data(), full.color.size() * 16));
      EXPECT_EQ(a.isoHits, b.isoHits);
      EXPECT_GT(a.isoHits, 0u);
      EXPECT_EQ(full.isoId.size(), full.color.size());
      EXPECT_TRUE(bare.depth.empty() && bare.normal.empty() && bare.isoId.empty() && bare.lineMask.empty() &&
                  bare.lineStrength.empty() && bare.lineScaled.empty());
      EXPECT_EQ(full.lineMask.empty(), !lines);
    }
}
// Empty-space skipping: the tets whose range lies where the TF is transparent and holds no
// isovalue add nothing, so jumping over them (Embree from the walked part's boundary) gives the
// same picture to float rounding, with fewer cell steps; also from an eye inside the mesh,
// with the volume off (only the isosurfaces' tets walked), and on any thread count.
TEST(Renderer, EmptySpaceSkippingChangesOnlyTheSteps) {
  auto torus = [](const glm::dvec3& p) { return std::hypot(0.6 - std::hypot(p.x, p.y), p.z) - 0.25; };
  // Opaque inside the torus and a shell around it, transparent beyond 0.3; an isosurface in
  // the transparent part (0.45) must still be drawn.
  TransferFunction tf({TfPoint{-0.25f, {0.2f, 0.4f, 0.9f}, 3.0f}, TfPoint{0.1f, {0.9f, 0.5f, 0.2f}, 1.0f},
                       TfPoint{0.3f, {0.9f, 0.9f, 0.9f}, 0.0f}});
  RenderFixture fx(test::gridMesh(32, GridSplit::Six, "t", torus), tf);
  RenderSettings s;
  s.isosurfaces = {IsoSpec{0.45f, glm::vec3(0.9f), 0.5f, {}}};
  s.lights = {LightSpec{}};
  RenderSettings off = s;
  off.skipEmpty = false;
  auto region = fx.renderer->walkRegion(s);
  ASSERT_TRUE(region);
  EXPECT_LT(region->walkedTets, uint64_t(0.9 * double(fx.mesh.tetCount())));
  EXPECT_FALSE(fx.renderer->walkRegion(off));
  auto compare = [&](const Camera& cam, const RenderSettings& a, const RenderSettings& b, const char* what) {
    RenderStats sa, sb;
    const Frame fa = fx.renderer->render(cam, a, sa), fb = fx.renderer->render(cam, b, sb);
    float maxDiff = 0.0f;
    for (size_t i = 0; i < fa.color.size(); ++i)
      for (int c = 0; c < 4; ++c) maxDiff = std::max(maxDiff, std::abs(fa.color[i][c] - fb.color[i][c]));
    EXPECT_LT(maxDiff, 2e-5f) << what;
    EXPECT_EQ(fa.isoId, fb.isoId) << what;
    for (size_t i = 0; i < fa.depth.size(); ++i)
      if (std::isfinite(fa.depth[i])) {
        EXPECT_NEAR(fa.depth[i], fb.depth[i], 1e-5f) << what << " pixel " << i;
      }
    EXPECT_EQ(sa.stepCapRays + sb.stepCapRays, 0u) << what;
    EXPECT_EQ(sa.isoHits, sb.isoHits) << what;
    EXPECT_LT(double(sb.cellSteps), 0.95 * double(sa.cellSteps)) << what;
    EXPECT_GT(sb.reentries, sa.reentries) << what;
  };
  compare(test::lookAt({1.4, -2.1, 1.6}, 72, 64, 40.0), off, s, "outside");
  // An eye in a skipped corner of the box, inside the mesh.
  compare(Camera(Projection::Perspective, {0.45, -0.45, 0.45}, {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 70.0, 1.0, 48, 48),
          off, s, "inside");
  RenderSettings isoOnly = s, isoOnlyOff = off;
  isoOnly.volume = isoOnlyOff.volume = false;
  isoOnly.isosurfaces = isoOnlyOff.isosurfaces = {IsoSpec{0.0f, glm::vec3(0.9f), 1.0f, {}}};
  auto isoRegion = fx.renderer->walkRegion(isoOnly);
  ASSERT_TRUE(isoRegion);
  EXPECT_LT(isoRegion->walkedTets, region->walkedTets);
  compare(test::lookAt({1.4, -2.1, 1.6}, 72, 64, 40.0), isoOnlyOff, isoOnly, "isosurface only");
  // The same bits on any thread count.
  std::vector<Frame> frames;
  for (int threads : {1, 2, 8}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    RenderStats stats;
    frames.push_back(fx.renderer->render(test::lookAt({1.4, -2.1, 1.6}, 40, 32, 40.0), s, stats));
  }
  for (size_t k = 1; k < frames.size(); ++k)
    EXPECT_EQ(0, std::memcmp(frames[0].color.data(), frames[k].color.data(), frames[0].color.size() * 16));
}

TEST(Renderer, CameraInsideTheMesh) {
  // A constant box seen from its centre: every ray travels 0.5 unit-cube lengths or more.
  const float tau = 2.0f;
  RenderFixture fx(test::gridMesh(6, GridSplit::Six, "c", [](const glm::dvec3&) { return 1.0; }), constantTf(tau));
  Camera cam(Projection::Perspective, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}, 60.0, 1.0, 16, 16);
  RenderStats stats;
  Frame f = fx.renderer->render(cam, dvrOnly(), stats);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      Ray ray = cam.ray(x + 0.5, y + 0.5);
      // Distance from the centre to the cube's face along the ray.
      glm::vec3 d = ray.direction;
      float len = 0.5f / std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
      EXPECT_NEAR(f.color[size_t(y) * 16 + x].a, 1.0f - std::exp(-tau * len), 1e-4) << x << "," << y;
    }
  EXPECT_GT(stats.behindEyeSteps, 0u);
}

TEST(Renderer, ChordLengthInvariantOnGeneratedMeshes) {
  for (GridSplit split : {GridSplit::Six, GridSplit::Five}) {
    RenderFixture fx(test::gridMesh(10, split, "x", [](const glm::dvec3& p) { return p.x; }), constantTf(1.0f));
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int inMesh = 0;
    for (int i = 0; i < 3000; ++i) {
      glm::vec3 target(0.45f * u(rng), 0.45f * u(rng), 0.45f * u(rng));
      glm::vec3 origin = 2.0f * glm::normalize(glm::vec3(u(rng), u(rng), u(rng)));
      Ray ray{origin, glm::normalize(target - origin)};
      // Every tenth ray runs along a grid line (an edge of many tets), or through a face
      // diagonal's plane: the degenerate cases of the exit test.
      if (i % 10 == 0) {
        // Interior grid lines only: a ray in the boundary's own plane has no defined inside.
        float y = -0.5f + float(1 + i % 8) / 9.0f, z = -0.5f + float(1 + (i / 10) % 8) / 9.0f;
        ray = Ray{glm::vec3(2.0f, y, z), glm::vec3(-1.0f, 0.0f, 0.0f)};
        if (i % 20 == 0) ray.direction = glm::normalize(glm::vec3(-1.0f, -1.0f, 0.0f));
      }
      Renderer::ChordCheck c = fx.renderer->checkChords(ray);
      ASSERT_FALSE(c.stepCap);
      if (c.embreeChords == 0) continue;
      ++inMesh;
      EXPECT_NEAR(c.walkLength, c.embreeLength, 1e-5 * std::max(c.embreeLength, 0.01)) << i;
    }
    EXPECT_GT(inMesh, 2800);
  }
}

}  // namespace
}  // namespace photic
