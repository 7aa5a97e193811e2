// The packet walk (render/packet_walk.inc: 8 rays in AVX2 lanes, 16 in AVX-512 lanes) against
// the one-ray walk: the same frame bit for bit and the same counters at each width the CPU
// has, on generated meshes and on shared data sets, with every case the vector step hands
// back to walkStep (mesh and walked-part boundaries, control points, thick segments, the eye
// inside the mesh, early termination, the step cap). And the coverage cull
// (EntryScene::Coverage: rays that cannot enter skip Embree's query) on and off: the same
// frame, fewer queries; and the entries by its raster (Coverage::entries, Coverage::later)
// against Embree's: the same faces, nearly the same frame.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "mesh/load.h"
#include "render_test_support.h"
#include "test_support.h"

namespace photic {
namespace {

using test::RenderFixture;

// Renders with `toggle` off, then on, and expects the same bits and the same counters, but
// for Embree's queries and the packet steps (what the toggles change); returns both counts.
// pastLines: the render with the toggle on walks past hits whose lines would end their rays
// (test::expectSameCounts).
std::pair<RenderStats, RenderStats> expectSameBits(const Renderer& renderer, const Camera& cam,
                                                   RenderSettings s, bool RenderSettings::*toggle,
                                                   const std::string& what, bool pastLines = false) {
  s.*toggle = false;
  RenderStats off;
  const Frame a = renderer.render(cam, s, off);
  s.*toggle = true;
  RenderStats on;
  const Frame b = renderer.render(cam, s, on);
  size_t differing = 0, first = a.color.size();
  for (size_t i = 0; i < a.color.size(); ++i)
    if (std::memcmp(&a.color[i], &b.color[i], sizeof(glm::vec4)) != 0) {
      ++differing;
      first = std::min(first, i);
    }
  EXPECT_EQ(differing, 0u) << what << ": first at pixel " << first % size_t(cam.width()) << ","
                           << first / size_t(cam.width());
  auto sameBytes = [](const auto& x, const auto& y) {
    return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
  };
  EXPECT_TRUE(sameBytes(a.depth, b.depth)) << what;
  EXPECT_TRUE(sameBytes(a.normal, b.normal)) << what;
  EXPECT_EQ(a.isoId, b.isoId) << what;
  EXPECT_EQ(a.lineMask, b.lineMask) << what;
  EXPECT_TRUE(sameBytes(a.lineStrength, b.lineStrength)) << what;
  EXPECT_TRUE(sameBytes(a.lineScaled, b.lineScaled)) << what;
  test::expectSameCounts(off, on, what, pastLines);
  return {off, on};
}

// The packet widths this CPU runs (none without AVX2: then both walks are the one-ray walk).
std::vector<int> packetWidths() {
  std::vector<int> widths;
  if (Renderer::widestPackets() >= 8) widths.push_back(8);
  if (Renderer::widestPackets() >= 16) widths.push_back(16);
  return widths;
}

// Renders with packets on and off and expects the same bits and counters, at every packet
// width the CPU has; returns the share of the cell steps the vector walk took at the widest.
double expectSameFrame(const Renderer& renderer, const Camera& cam, RenderSettings s, const std::string& what,
                       bool pastLines = false) {
  double share = 0.0;
  for (int width : packetWidths().empty() ? std::vector<int>{0} : packetWidths()) {
    s.packetWidth = width;
    const std::string run = what + ", " + std::to_string(width) + " lanes";
    const auto [one, packed] = expectSameBits(renderer, cam, s, &RenderSettings::packets, run, pastLines);
    s.packets = true;
    EXPECT_EQ(one.packetSteps, 0u) << run;
    EXPECT_EQ(renderer.usesPackets(s), Renderer::packetsAvailable()) << run;
    EXPECT_EQ(renderer.packetWidth(s), width) << run;
    if (pastLines)
      EXPECT_GE(packed.entryQueries, one.entryQueries) << run;
    else
      EXPECT_EQ(one.entryQueries, packed.entryQueries) << run;
    share = packed.cellSteps ? double(packed.packetSteps) / double(packed.cellSteps) : 0.0;
  }
  return share;
}

// The coverage cull (EntryScene::Coverage) on and off: the same frame; returns the queries
// saved.
int64_t expectSameWithCull(const Renderer& renderer, const Camera& cam, RenderSettings s, const std::string& what) {
  s.rasterEntry = false;  // the entries by the raster are expectNearlySameWithRaster's
  const auto [off, on] = expectSameBits(renderer, cam, s, &RenderSettings::coverageCull, what + ", cull");
  EXPECT_LE(on.entryQueries, off.entryQueries) << what;
  EXPECT_EQ(on.packetSteps, off.packetSteps) << what;
  return int64_t(off.entryQueries) - int64_t(on.entryQueries);
}

// The first entries by the raster of the entry faces (Coverage::entries) against Embree's:
// the same rays enter, the frames differ only where a pixel centre lies on an edge or by the
// rounding of the entry point, and all but those rays skip Embree.
void expectNearlySameWithRaster(const Renderer& renderer, const Camera& cam, RenderSettings s, const std::string& what) {
  s.rasterEntry = false;
  RenderStats off;
  const Frame a = renderer.render(cam, s, off);
  s.rasterEntry = true;
  RenderStats on;
  const Frame b = renderer.render(cam, s, on);
  float worst = 0.0f;
  size_t differing = 0;
  for (size_t i = 0; i < a.color.size(); ++i) {
    const float d = glm::length(a.color[i] - b.color[i]);
    worst = std::max(worst, d);
    differing += d > 1e-3f;
  }
  EXPECT_LE(differing, a.color.size() / 1000 + 1) << what << " (worst " << worst << ")";
  EXPECT_EQ(off.rays, on.rays) << what;
  EXPECT_EQ(off.raysInMesh, on.raysInMesh) << what;
  EXPECT_EQ(off.reentries, on.reentries) << what;
  EXPECT_NEAR(double(on.cellSteps), double(off.cellSteps), 1e-4 * double(off.cellSteps) + 8) << what;
  // What is left for Embree: the re-entries, and the pixels whose bounding-box coverage no face holds.
  EXPECT_LT(on.entryQueries, off.entryQueries) << what;
  // The re-entries by the raster's later faces (Coverage::later) against Embree's, both with
  // the first entries by the raster: the same re-entries, nearly the same frame, and only the
  // rays that did not enter by the raster's face ask Embree again.
  s.rasterReentry = false;
  RenderStats embree;
  const Frame c = renderer.render(cam, s, embree);
  size_t moved = 0;
  for (size_t i = 0; i < c.color.size(); ++i) moved += glm::length(c.color[i] - b.color[i]) > 1e-3f;
  EXPECT_LE(moved, c.color.size() / 1000 + 1) << what << ", re-entries";
  EXPECT_EQ(embree.raysInMesh, on.raysInMesh) << what;
  EXPECT_NEAR(double(on.reentries), double(embree.reentries), 1e-3 * double(embree.reentries) + 2) << what;
  EXPECT_NEAR(double(on.cellSteps), double(embree.cellSteps), 1e-4 * double(embree.cellSteps) + 8) << what;
  EXPECT_LE(on.entryQueries, embree.entryQueries) << what;
  if (embree.reentries > 0) {
    EXPECT_LE(on.entryQueries, embree.entryQueries - embree.reentries / 2) << what;
  }
}

// A torus field on a grid, a TF of many control points with a transparent end (the walk
// region skips the far corners), thin and thick pieces.
TransferFunction torusTf(float scale) {
  std::vector<TfPoint> pts;
  for (int i = 0; i <= 16; ++i) {
    const float s = -0.25f + 0.5f * float(i) / 16.0f;
    const float tau = scale * (i == 16 ? 0.0f : (i % 5 == 3 ? 12.0f : 2.0f - 0.1f * float(i)));
    pts.push_back(TfPoint{s, glm::vec3(0.2f + 0.05f * float(i), 0.8f - 0.04f * float(i), 0.5f), tau});
  }
  return TransferFunction(pts);
}

// An eye in a corner of the grid, inside the mesh.
Camera eyeInTheMesh() {
  return Camera(Projection::Perspective, {0.45, -0.45, 0.3}, {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 70.0, 1.0, 40, 36);
}

TetMesh torusGrid(uint32_t n) {
  return test::gridMesh(n, GridSplit::Six, "t",
                        [](const glm::dvec3& p) { return std::hypot(0.6 - std::hypot(p.x, p.y), p.z) - 0.25; });
}

TEST(Packets, SameFrameAsTheOneRayWalkOnAGrid) {
  if (!Renderer::packetsAvailable()) std::printf("[ packets ] this CPU has no AVX2: both walks are the one-ray walk\n");
  RenderFixture fx(torusGrid(24), torusTf(1.0f));
  RenderSettings s;
  s.background = glm::vec4(0.1f, 0.2f, 0.3f, 1.0f);
  ASSERT_TRUE(fx.renderer->walkRegion(s));  // the far corners are skipped: walked-part boundaries
  const Camera outside = test::lookAt({1.4, -2.1, 1.6}, 61, 47, 40.0);
  const double share = expectSameFrame(*fx.renderer, outside, s, "perspective");
  if (Renderer::packetsAvailable()) {
    EXPECT_GT(share, 0.8);
  }
  expectSameFrame(*fx.renderer, test::lookAt({0.3, -2.5, 0.9}, 40, 40, 30.0, Projection::Orthographic, 1.6), s,
                  "orthographic");
  // From inside the mesh: the steps behind the eye and the clipped one are walkStep's.
  expectSameFrame(*fx.renderer, eyeInTheMesh(), s, "eye inside");
  EXPECT_GT(expectSameWithCull(*fx.renderer, outside, s, "perspective"), 0);
  EXPECT_GT(expectSameWithCull(*fx.renderer, test::lookAt({0.3, -2.5, 0.9}, 40, 40, 30.0, Projection::Orthographic, 1.6),
                               s, "orthographic"),
            0);
  expectNearlySameWithRaster(*fx.renderer, outside, s, "perspective");
  expectNearlySameWithRaster(*fx.renderer,
                             test::lookAt({0.3, -2.5, 0.9}, 40, 40, 30.0, Projection::Orthographic, 1.6), s,
                             "orthographic");
  // Inside the mesh but outside the walked part: that part's boundary is in front of the eye.
  expectSameWithCull(*fx.renderer, eyeInTheMesh(), s, "eye inside");
  RenderSettings all = s;
  all.skipEmpty = false;
  expectSameFrame(*fx.renderer, outside, all, "no empty-space skipping");
  EXPECT_GT(expectSameWithCull(*fx.renderer, outside, all, "no empty-space skipping"), 0);
  // The mesh's boundary all around the eye: faces behind it, so no cull.
  EXPECT_EQ(expectSameWithCull(*fx.renderer, eyeInTheMesh(), all, "eye inside, no skipping"), 0);
  RenderSettings early = s;
  early.earlyTermination = 0.3f;
  expectSameFrame(*fx.renderer, outside, early, "early termination");
  RenderSettings capped = s;
  capped.maxSteps = 25;
  expectSameFrame(*fx.renderer, outside, capped, "step cap");
  RenderSettings tiles = s;
  tiles.tileSize = 5;  // tiles of fewer pixels than lanes at the image's edge
  expectSameFrame(*fx.renderer, outside, tiles, "small tiles");
}

TEST(Packets, SameFrameWithIsosurfacesAndLines) {
  RenderFixture fx(torusGrid(24), torusTf(1.0f));
  RenderSettings s;
  s.isosurfaces = {IsoSpec{0.0f, glm::vec3(0.9f, 0.8f, 0.7f), 0.6f, {}}, IsoSpec{0.12f, glm::vec3(0.5f, 0.6f, 1.0f), 0.3f, {}}};
  s.lights = {LightSpec{}};
  const Camera outside = test::lookAt({1.4, -2.1, 1.6}, 61, 47, 40.0);
  const double share = expectSameFrame(*fx.renderer, outside, s, "volume and isosurfaces");
  if (Renderer::packetsAvailable()) {
    EXPECT_GT(share, 0.8);
  }
  expectSameFrame(*fx.renderer, eyeInTheMesh(), s, "isosurfaces, eye inside");
  RenderSettings isoOnly = s;
  isoOnly.volume = false;
  expectSameFrame(*fx.renderer, outside, isoOnly, "isosurfaces only");
  // Photic extremum lines on the first isosurface, shaded and in the lines style.
  RenderSettings lines = s;
  lines.isosurfaces[0].pel.enabled = true;
  expectSameFrame(*fx.renderer, test::lookAt({1.4, -2.1, 1.6}, 96, 80, 40.0), lines, "lines");
  expectSameWithCull(*fx.renderer, test::lookAt({1.4, -2.1, 1.6}, 96, 80, 40.0), lines, "lines");
  lines.style = RenderStyle::Lines;
  expectSameFrame(*fx.renderer, test::lookAt({1.4, -2.1, 1.6}, 96, 80, 40.0), lines, "lines style");
  // An opaque surface: in the packet walk its tests wait for the tile's end and run there in
  // vector lanes (RenderSettings::pelBatch), in the lines style and shaded alike.
  // A low threshold, so that the frame has lines to get right.
  lines.isosurfaces[0].opacity = 1.0f;
  lines.isosurfaces[0].pel.epsilon = 0.002f;
  const Camera near = test::lookAt({1.4, -2.1, 1.6}, 160, 128, 30.0);
  expectSameBits(*fx.renderer, near, lines, &RenderSettings::pelBatch, "lines style, tests at the tile's end");
  lines.style = RenderStyle::Shaded;
  expectSameFrame(*fx.renderer, near, lines, "lines, opaque surface");
  const auto [each, batched] =
      expectSameBits(*fx.renderer, near, lines, &RenderSettings::pelBatch, "lines, opaque surface, tests at the tile's end");
  EXPECT_GT(batched.pel.lines, 100u);
  EXPECT_GT(batched.pel.evaluations, 2000u);
  // Translucent surfaces, both with lines: an opaque line would end the ray, so its test waits
  // for the tile's end and the ray goes on as without it (its pixel then the colour at the
  // line where the test finds one); the same bits as each test in place, with more walked.
  lines.isosurfaces[0].opacity = 0.6f;
  lines.isosurfaces[1].pel = lines.isosurfaces[0].pel;
  expectSameFrame(*fx.renderer, near, lines, "lines, translucent surfaces", true);
  const auto [inPlace, waited] = expectSameBits(*fx.renderer, near, lines, &RenderSettings::pelBatch,
                                                "lines, translucent surfaces, tests at the tile's end", true);
  EXPECT_GT(inPlace.pel.lines, 100u);
  EXPECT_GT(inPlace.pel.evaluations, batched.pel.evaluations);
  EXPECT_GT(waited.cellSteps, inPlace.cellSteps);  // past the lines
  EXPECT_GT(waited.pel.evaluations, inPlace.pel.evaluations);
  // Translucent lines: the ray goes on past the line, differently with it, so it pauses at
  // each test (twice in a tet where one crosses both surfaces) and goes on once it is done.
  RenderSettings tinted = lines;
  for (IsoSpec& iso : tinted.isosurfaces) iso.pel.opacity = 0.5f;
  expectSameFrame(*fx.renderer, near, tinted, "translucent lines", true);
  expectSameBits(*fx.renderer, near, tinted, &RenderSettings::pelBatch, "translucent lines, rays paused",
                 true);
  // Two surfaces close together: many cells' segments cross both, so rays pause twice in one
  // segment, also where the vector step took the next cell before the first test (Walk::tail);
  // with opaque lines, rays have two tests waiting, the first line along the ray the one shown.
  for (const float opacity : {1.0f, 0.5f}) {
    RenderSettings close = lines;
    close.isosurfaces[1].value = 0.004f;
    for (IsoSpec& iso : close.isosurfaces) iso.pel.opacity = opacity;
    const std::string what = opacity < 1.0f ? "translucent lines" : "lines";
    expectSameFrame(*fx.renderer, near, close, what + ", two close translucent surfaces", true);
    expectSameBits(*fx.renderer, near, close, &RenderSettings::pelBatch,
                   what + ", two close translucent surfaces, tests at the tile's end", true);
  }
  // Tiles above 64x64 pixels keep no per-pixel walks: their rays do not pause, the tests of
  // translucent lines run where they meet the surfaces.
  for (const float opacity : {1.0f, 0.5f}) {
    RenderSettings big = lines;
    big.tileSize = 80;
    for (IsoSpec& iso : big.isosurfaces) iso.pel.opacity = opacity;
    expectSameBits(
        *fx.renderer, near, big, &RenderSettings::pelBatch,
        std::string(opacity < 1.0f ? "translucent lines" : "lines") + ", translucent surfaces, 80x80 tiles",
        true);
  }
}

// A renderer's PreIntegrator replaced between frames (as a sweep replaces it for a new TF):
// the next frame is that of a renderer built with the new one, in both walks (the packet
// walk's piece tables are the frame's, not the renderer's).
TEST(Packets, FrameAfterTheTransferFunctionIsReplacedIsTheNewOnes) {
  RenderFixture fx(torusGrid(16), torusTf(1.0f));
  // The same TF in other colours and a lower opacity: segments the vector step integrates
  // itself, with the new pieces' fields.
  std::vector<TfPoint> other = torusTf(0.5f).points();
  for (TfPoint& p : other) p.color = glm::vec3(p.color.z, 1.0f - p.color.x, p.color.y);
  const Camera cam = test::lookAt({1.4, -2.1, 1.6}, 64, 48, 40.0);
  for (bool packets : {false, true}) {
    RenderSettings s;
    s.packets = packets;
    RenderStats stats;
    const Frame before = fx.renderer->render(cam, s, stats);
    *fx.pre = PreIntegrator(TransferFunction(other), 512);
    const Frame after = fx.renderer->render(cam, s, stats);
    PreIntegrator fresh(TransferFunction(other), 512);
    const Renderer renderer(fx.mesh, fx.gradients, 0, fresh);
    const Frame expected = renderer.render(cam, s, stats);
    ASSERT_EQ(after.color.size(), expected.color.size());
    size_t differing = 0, changed = 0;
    for (size_t i = 0; i < after.color.size(); ++i) {
      differing += std::memcmp(&after.color[i], &expected.color[i], sizeof(glm::vec4)) != 0;
      changed += std::memcmp(&after.color[i], &before.color[i], sizeof(glm::vec4)) != 0;
    }
    EXPECT_EQ(differing, 0u) << (packets ? "packets" : "one ray");
    EXPECT_GT(changed, after.color.size() / 10) << (packets ? "packets" : "one ray");
    *fx.pre = PreIntegrator(torusTf(1.0f), 512);
  }
}

// The mesh small in a large image: most tiles no ray of which can enter are not traced at all
// (their pixels keep the background render() starts every pixel with), and in the others the
// rays of blocks no entry face reaches skip their set-up. The same frame as with the cull off,
// where every ray is traced and written, over a coloured translucent background, in both walks.
TEST(Packets, TilesNoRayEntersAreTheBackground) {
  RenderFixture fx(torusGrid(10), torusTf(1.0f));
  const Camera far = test::lookAt({6.0, -9.0, 7.0}, 150, 130, 30.0);
  for (bool packets : {false, true}) {
    RenderSettings s;
    s.packets = packets;
    s.background = glm::vec4(0.2f, 0.5f, 0.7f, 0.6f);
    s.isosurfaces = {IsoSpec{0.0f, glm::vec3(0.9f, 0.8f, 0.7f), 0.6f, {}}};
    s.isosurfaces[0].pel.enabled = true;
    s.lights = {LightSpec{}};
    const std::string what = packets ? "packets" : "one ray";
    s.rasterEntry = false;
    const auto [off, on] = expectSameBits(*fx.renderer, far, s, &RenderSettings::coverageCull, what);
    s.rasterEntry = true;
    expectNearlySameWithRaster(*fx.renderer, far, s, what);
    EXPECT_EQ(on.rays, uint64_t(150 * 130)) << what;
    EXPECT_GT(on.raysInMesh, 300u) << what;  // the mesh is in the picture
    EXPECT_LT(on.entryQueries, off.entryQueries) << what;
    // A corner pixel: the background as writePixel() composites it over nothing.
    RenderStats again;
    const Frame f = fx.renderer->render(far, s, again);
    const glm::vec4 bg = s.background;
    EXPECT_EQ(f.color[0], glm::vec4(glm::vec3(bg) * bg.a, bg.a)) << what;
    EXPECT_EQ(f.isoId[0], -1) << what;
    EXPECT_EQ(f.lineMask[0], 0) << what;
    // Most of the image is background (most of its 10 x 9 tiles are, too).
    const size_t background = size_t(std::count(f.isoId.begin(), f.isoId.end(), -1));
    EXPECT_GT(background, f.isoId.size() * 3 / 4) << what;
  }
}

// The raster's edge rule: on a grid seen straight along an axis, orthographic, a column and a
// row of pixel centres lie exactly on grid lines (x = 0 and y = 0), the middle one on a
// vertex; each of those centres still enters by a face of the cube's near side z = 0.5 (as
// Embree's hit), and no centre of the cube's image is missed.
TEST(Packets, RasterGivesPixelCentresOnEdgesToOneFace) {
  const TetMesh mesh = torusGrid(5);  // spacing 0.25 over [-0.5, 0.5]^3 (the unit cube)
  const EntryScene entry(mesh);
  const int n = 65;  // pixel centre 32 at x = 0 exactly
  const Camera cam(Projection::Orthographic, {0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 30.0, 2.0, n, n);
  const EntryScene::Coverage c = entry.coverage(cam, 2, true);
  ASSERT_FALSE(c.empty());
  int inside = 0, missed = 0, other = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const Ray ray = cam.ray(x + 0.5, y + 0.5);
      const bool within = std::abs(ray.origin.x) < 0.5f && std::abs(ray.origin.y) < 0.5f;
      const uint32_t face = c.entry(x, y);
      if (!within) {
        EXPECT_EQ(face, kBoundary) << x << "," << y;
        continue;
      }
      ++inside;
      if (face == kBoundary) {
        ++missed;
        continue;
      }
      // A face of the near side.
      const glm::uvec4& q = mesh.tets[codeTet(face)];
      for (int k = 0; k < 3; ++k) EXPECT_EQ(mesh.positions[q[kFaceVertices[codeFace(face)][k]]].z, 0.5f) << x << "," << y;
      EntryHit hit;
      ASSERT_TRUE(entry.next(ray.origin, ray.direction, 0.0f, kBoundary, hit));
      other += hit.faceCode != face;
    }
  EXPECT_EQ(inside, 33 * 33);  // centres 16-48 of each row and column
  EXPECT_EQ(missed, 0);
  // With the later faces: none (a ray enters a convex mesh once), and the same first faces.
  const EntryScene::Coverage all = entry.coverage(cam, 2, true, true);
  EXPECT_TRUE(all.laterKept);
  EXPECT_TRUE(all.later.empty());
  EXPECT_EQ(all.laterFaces(32, 32).count, 0u);
  EXPECT_EQ(all.entries, c.entries);
  // The rows one pixel at a time give every centre on an edge to the same face as 8 at a time.
  EXPECT_EQ(entry.coverage(cam, 2, true, false, false).entries, c.entries);
  std::printf("[ raster ] grid seen along z: %d centres, %d on another face than Embree's\n", inside, other);
}

TEST(Packets, TracePixelWithTheFramesRasterIsTheSame) {
  // A caller tracing many pixels passes the frame's raster once; the trace must be the one
  // tracePixel makes with its own raster, step for step.
  RenderFixture fx(torusGrid(12), torusTf(1.0f));
  RenderSettings s;
  const Camera cam = test::lookAt({1.3, -1.8, 1.1}, 40, 32, 35.0);
  const EntryScene::Coverage raster = fx.renderer->entryRaster(cam, s);
  ASSERT_FALSE(raster.entries.empty());
  int traced = 0;
  for (int y = 0; y < 32; y += 3)
    for (int x = 0; x < 40; x += 3) {
      std::vector<TraceStep> own, shared;
      const glm::vec4 a = fx.renderer->tracePixel(cam, s, x, y, own);
      const glm::vec4 b = fx.renderer->tracePixel(cam, s, x, y, shared, &raster);
      EXPECT_EQ(0, std::memcmp(&a, &b, sizeof a)) << x << "," << y;
      ASSERT_EQ(own.size(), shared.size()) << x << "," << y;
      for (size_t k = 0; k < own.size(); ++k) {
        EXPECT_EQ(own[k].tet, shared[k].tet);
        EXPECT_EQ(own[k].tIn, shared[k].tIn);
      }
      traced += !own.empty();
    }
  EXPECT_GT(traced, 20);
  s.rasterEntry = false;
  EXPECT_TRUE(fx.renderer->entryRaster(cam, s).entries.empty());
}

TEST(Packets, ThickSegmentsAndOpaqueVolumes) {
  // Opacities so high that most segments are too thick for the series (walkStep's general
  // integrator) and rays terminate early, and the longer series in between.
  for (float scale : {4.0f, 40.0f}) {
    RenderFixture fx(torusGrid(14), torusTf(scale));
    RenderSettings s;
    expectSameFrame(*fx.renderer, test::lookAt({1.2, -1.9, 1.0}, 48, 40, 35.0), s,
                    "opacity x" + std::to_string(int(scale)));
  }
}

// The lanes that cross into a new TF piece load it by permutes of the table's rows where it
// has few enough pieces (8 at 8 lanes, 32 at 16), else one lane at a time; a new ray's first
// piece is counted from the control points where there are at most 32 of them, else searched
// (PreIntegrator::pieceOf). TFs of 7, 33, 34 and 41 pieces (up to 34 of their control points
// beyond the field's values), each bit for bit the one-ray walk's at each width. Thin pieces
// on a fine grid, so that most segments cross at most one control point (the vector step's
// case).
TEST(Packets, PiecesLoadedByPermutesOrLaneByLane) {
  for (int beyond : {0, 26, 27, 34}) {
    std::vector<TfPoint> pts;
    for (int i = 0; i < 6; ++i)
      pts.push_back(TfPoint{-0.25f + 0.1f * float(i), glm::vec3(0.1f + 0.16f * float(i), 0.5f, 0.9f - 0.15f * float(i)),
                            i == 3 ? 0.0f : 0.3f + 0.2f * float(i % 3)});
    for (int i = 0; i < beyond; ++i) pts.push_back(TfPoint{1.0f + 0.01f * float(i), glm::vec3(0.5f), 1.0f});
    RenderFixture fx(torusGrid(24), TransferFunction(pts));
    ASSERT_EQ(fx.pre->pieceCount(), 7 + beyond);
    RenderSettings s;
    expectSameFrame(*fx.renderer, test::lookAt({1.4, -2.1, 1.6}, 61, 47, 40.0), s,
                    std::to_string(7 + beyond) + " pieces");
  }
}

TEST(Packets, SameOnAnyThreadCount) {
  RenderFixture fx(torusGrid(16), torusTf(1.0f));
  RenderSettings s;
  const Camera cam = test::lookAt({1.4, -2.1, 1.6}, 50, 40, 40.0);
  std::vector<Frame> frames;
  for (int threads : {1, 2, 8}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    RenderStats stats;
    frames.push_back(fx.renderer->render(cam, s, stats));
  }
  for (size_t k = 1; k < frames.size(); ++k)
    EXPECT_EQ(0, std::memcmp(frames[0].color.data(), frames[k].color.data(), frames[0].color.size() * 16));
}

TEST(Packets, NotUsedWhereTheyDoNotApply) {
  RenderFixture fx(torusGrid(8), torusTf(1.0f));
  RenderSettings s;
  s.packets = false;
  EXPECT_FALSE(fx.renderer->usesPackets(s));
  s.packets = true;
  EXPECT_EQ(fx.renderer->usesPackets(s), Renderer::packetsAvailable());
  s.integrator = Integrator::Exact;
  EXPECT_FALSE(fx.renderer->usesPackets(s));  // the exact integrator: the one-ray walk
  s.volume = false;
  EXPECT_FALSE(fx.renderer->usesPackets(s));  // nothing to draw
  s.isosurfaces = {IsoSpec{0.0f, glm::vec3(0.9f), 0.5f, {}}};
  EXPECT_EQ(fx.renderer->usesPackets(s), Renderer::packetsAvailable());  // isosurfaces alone: no integral
  // The width: the widest the CPU has unless 8 is asked for; 16 without AVX-512 is 8.
  EXPECT_EQ(fx.renderer->packetWidth(s), Renderer::widestPackets());
  s.packetWidth = 8;
  EXPECT_EQ(fx.renderer->packetWidth(s), Renderer::packetsAvailable() ? 8 : 0);
  s.packetWidth = 16;
  EXPECT_EQ(fx.renderer->packetWidth(s), Renderer::widestPackets());
  s.packets = false;
  EXPECT_EQ(fx.renderer->packetWidth(s), 0);
}

// Non-convex meshes (re-entries through Embree), slivers, meshes from files.
class DatasetPackets : public ::testing::TestWithParam<const char*> {};

TEST_P(DatasetPackets, SameFrameAsTheOneRayWalk) {
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/" + GetParam());
  const std::vector<float>& v = mesh.fields.at(0).values;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  std::vector<TfPoint> pts;
  for (int i = 0; i <= 12; ++i)
    pts.push_back(TfPoint{*lo + (*hi - *lo) * float(i) / 12.0f, glm::vec3(0.1f * float(i % 7), 0.5f, 0.9f - 0.06f * float(i)),
                          i % 4 == 1 ? 0.0f : 1.5f + float(i % 3)});
  RenderFixture fx(std::move(mesh), TransferFunction(pts));
  RenderSettings s;
  for (const glm::dvec3 eye : {glm::dvec3(1.3, -2.0, 1.1), glm::dvec3(-2.2, 0.4, -0.8)}) {
    expectSameFrame(*fx.renderer, test::lookAt(eye, 72, 60, 35.0), s, GetParam());
    EXPECT_GT(expectSameWithCull(*fx.renderer, test::lookAt(eye, 72, 60, 35.0), s, GetParam()), 0);
    RenderSettings all = s;
    all.skipEmpty = false;
    EXPECT_GT(expectSameWithCull(*fx.renderer, test::lookAt(eye, 72, 60, 35.0), all, GetParam()), 0);
    expectNearlySameWithRaster(*fx.renderer, test::lookAt(eye, 72, 60, 35.0), all, GetParam());
  }
}

// What the cull rests on: a ray through a pixel centre enters the boundary by no face beyond
// its block's depth (none at all where the block has none), for every pixel of a view.
TEST_P(DatasetPackets, CoverageHoldsEveryEntry) {
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/" + GetParam());
  const EntryScene entry(mesh);
  for (const Camera& cam : {test::lookAt({1.3, -2.0, 1.1}, 90, 70, 35.0), test::lookAt({-2.2, 0.4, -0.8}, 64, 64, 28.0),
                            test::lookAt({0.4, 2.2, 0.3}, 60, 50, 30.0, Projection::Orthographic, 1.2)}) {
    const EntryScene::Coverage c = entry.coverage(cam, 2);
    ASSERT_FALSE(c.empty());
    int entries = 0, culled = 0;
    for (int y = 0; y < cam.height(); ++y)
      for (int x = 0; x < cam.width(); ++x) {
        const Ray ray = cam.ray(x + 0.5, y + 0.5);
        const float farthest = c.farthest(x, y);
        culled += farthest == -INFINITY;
        EntryHit hit;
        float t = 0.0f;
        for (int k = 0; k < 64 && entry.next(ray.origin, ray.direction, t, hit.faceCode, hit); ++k, t = hit.t) {
          ++entries;
          const float depth = glm::dot(ray.direction * hit.t + ray.origin - glm::vec3(cam.eye()), glm::vec3(cam.forward()));
          ASSERT_LE(depth, farthest) << GetParam() << " pixel " << x << "," << y;
        }
      }
    EXPECT_GT(entries, 0);
    EXPECT_GT(culled, 0);
  }
}

// The raster's rows 8 pixels at a time in AVX-512 lanes against one pixel at a time: the
// same entries and later faces, bit for bit (the same operations), at image sizes whose rows
// end inside a chunk of 8, and in both projections.
TEST_P(DatasetPackets, RasterRowsInVectorLanesAreTheScalarRows) {
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/" + GetParam());
  const EntryScene entry(mesh);
  for (const Camera& cam :
       {test::lookAt({1.3, -2.0, 1.1}, 181, 139, 35.0), test::lookAt({-2.2, 0.4, -0.8}, 256, 256, 28.0),
        test::lookAt({0.4, 2.2, 0.3}, 123, 101, 30.0, Projection::Orthographic, 1.2)}) {
    for (const bool later : {false, true}) {
      const EntryScene::Coverage v = entry.coverage(cam, 2, true, later, true);
      const EntryScene::Coverage s = entry.coverage(cam, 2, true, later, false);
      ASSERT_FALSE(s.empty());
      size_t entered = 0;
      for (const uint32_t f : s.entries) entered += f != kBoundary;
      EXPECT_GT(entered, 1000u) << GetParam();
      EXPECT_EQ(v.entries, s.entries) << GetParam() << (later ? ", later faces" : "");
      EXPECT_EQ(v.laterStart, s.laterStart) << GetParam();
      EXPECT_EQ(v.later, s.later) << GetParam();
      EXPECT_EQ(v.laterKept, s.laterKept) << GetParam();
      EXPECT_EQ(v.depth, s.depth) << GetParam();
    }
  }
}

// The raster's first entry faces against Embree's first hits, pixel by pixel: the same face
// but where a pixel centre lies within rounding of an edge (then a face next to it, entered
// at the same depth), and a face exactly where Embree finds one. And no pixel centre of the
// mesh's image falls between two faces (the edge rule gives each centre on an edge to one).
TEST_P(DatasetPackets, RasterFindsEmbreesFirstEntries) {
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/" + GetParam());
  const EntryScene entry(mesh);
  for (const Camera& cam : {test::lookAt({1.3, -2.0, 1.1}, 180, 140, 35.0), test::lookAt({-2.2, 0.4, -0.8}, 128, 128, 28.0),
                            test::lookAt({0.4, 2.2, 0.3}, 120, 100, 30.0, Projection::Orthographic, 1.2)}) {
    const EntryScene::Coverage c = entry.coverage(cam, 2, true);
    ASSERT_FALSE(c.empty());
    ASSERT_EQ(c.entries.size(), size_t(cam.width()) * size_t(cam.height()));
    int hits = 0, same = 0, onlyEmbree = 0, onlyRaster = 0;
    for (int y = 0; y < cam.height(); ++y)
      for (int x = 0; x < cam.width(); ++x) {
        const Ray ray = cam.ray(x + 0.5, y + 0.5);
        EntryHit hit;
        const bool embree = entry.next(ray.origin, ray.direction, 0.0f, kBoundary, hit);
        const uint32_t face = c.entry(x, y);
        if (!embree) {
          onlyRaster += face != kBoundary;
          continue;
        }
        ++hits;
        if (face == kBoundary) {
          ++onlyEmbree;
          continue;
        }
        if (face == hit.faceCode) {
          ++same;
          continue;
        }
        // Another face: it must share a vertex with Embree's and be met at the same depth.
        const auto corners = [&](uint32_t code) {
          const glm::uvec4& q = mesh.tets[codeTet(code)];
          const auto& fv = kFaceVertices[codeFace(code)];
          return std::array<uint32_t, 3>{q[fv[0]], q[fv[1]], q[fv[2]]};
        };
        const auto fa = corners(face), fb = corners(hit.faceCode);
        bool shares = false;
        for (uint32_t i : fa) shares = shares || std::find(fb.begin(), fb.end(), i) != fb.end();
        EXPECT_TRUE(shares) << GetParam() << " pixel " << x << "," << y;
        const glm::dvec3 A(mesh.positions[fa[0]]), B(mesh.positions[fa[1]]), C(mesh.positions[fa[2]]);
        const glm::dvec3 n = glm::cross(B - A, C - A);
        const double t = glm::dot(n, A - glm::dvec3(ray.origin)) / glm::dot(n, glm::dvec3(ray.direction));
        EXPECT_NEAR(t, hit.t, 1e-5 * (1.0 + std::abs(t))) << GetParam() << " pixel " << x << "," << y;
      }
    std::printf("[ raster ] %s %dx%d: %d Embree hits, raster same face %d, another %d, none %d; raster only %d\n",
                GetParam(), cam.width(), cam.height(), hits, same, hits - same - onlyEmbree, onlyEmbree, onlyRaster);
    EXPECT_GT(hits, 1000) << GetParam();
    EXPECT_GE(same, hits - hits / 500) << GetParam();
    EXPECT_LE(onlyEmbree, hits / 2000) << GetParam();
    EXPECT_LE(onlyRaster, hits / 2000) << GetParam();
  }
}

// Every face the raster gives a pixel (Coverage::entries, then Coverage::later) against the
// entries Embree finds one after another along the pixel's ray: the same faces in the same
// order, but where a pixel centre lies within rounding of an edge (a face next to Embree's at
// the same depth, or Embree's hit on both faces of the edge).
void expectRasterListsEmbreesEntries(const EntryScene& entry, const TetMesh& mesh, const Camera& cam,
                                     const std::string& what, int* pixelsWithLater = nullptr) {
  const EntryScene::Coverage c = entry.coverage(cam, 2, true, true);
  ASSERT_FALSE(c.empty()) << what;
  ASSERT_TRUE(c.laterKept) << what;
  const auto corners = [&](uint32_t code) {
    const glm::uvec4& q = mesh.tets[codeTet(code)];
    const auto& fv = kFaceVertices[codeFace(code)];
    return std::array<uint32_t, 3>{q[fv[0]], q[fv[1]], q[fv[2]]};
  };
  int pixels = 0, withLater = 0, same = 0, nextTo = 0, other = 0;
  for (int y = 0; y < cam.height(); ++y)
    for (int x = 0; x < cam.width(); ++x) {
      const Ray ray = cam.ray(x + 0.5, y + 0.5);
      std::vector<EntryHit> hits;
      EntryHit hit;
      float t = 0.0f;
      for (uint32_t skip = kBoundary; hits.size() < 64 && entry.next(ray.origin, ray.direction, t, skip, hit);
           t = hit.t, skip = hit.faceCode)
        hits.push_back(hit);
      std::vector<uint32_t> faces;
      if (c.entry(x, y) != kBoundary) faces.push_back(c.entry(x, y));
      const EntryScene::Coverage::Faces later = c.laterFaces(x, y);
      if (later.count) {
        ASSERT_NE(c.entry(x, y), kBoundary) << what << " pixel " << x << "," << y;
      }
      faces.insert(faces.end(), later.first, later.first + later.count);
      if (hits.empty() && faces.empty()) continue;
      ++pixels;
      withLater += later.count > 0;
      bool exact = hits.size() == faces.size(), near = exact;
      for (size_t k = 0; k < hits.size() && k < faces.size(); ++k) {
        if (faces[k] == hits[k].faceCode) continue;
        exact = false;
        // Another face: it shares a vertex with Embree's and is met at the same depth.
        const auto fa = corners(faces[k]), fb = corners(hits[k].faceCode);
        bool shares = false;
        for (uint32_t i : fa) shares = shares || std::find(fb.begin(), fb.end(), i) != fb.end();
        const glm::dvec3 A(mesh.positions[fa[0]]), B(mesh.positions[fa[1]]), C(mesh.positions[fa[2]]);
        const glm::dvec3 n = glm::cross(B - A, C - A);
        const double tf = glm::dot(n, A - glm::dvec3(ray.origin)) / glm::dot(n, glm::dvec3(ray.direction));
        near = near && shares && std::abs(tf - hits[k].t) <= 1e-5 * (1.0 + std::abs(tf));
      }
      same += exact;
      nextTo += !exact && near;
      other += !exact && !near;
    }
  std::printf("[ raster ] %s %dx%d: %d pixels entered, %d with later faces; the same faces %d, next to them %d, "
              "other %d\n",
              what.c_str(), cam.width(), cam.height(), pixels, withLater, same, nextTo, other);
  EXPECT_GT(pixels, 1000) << what;
  EXPECT_GE(same, pixels - pixels / 500) << what;
  EXPECT_LE(other, pixels / 2000 + 1) << what;
  if (pixelsWithLater) *pixelsWithLater = withLater;
}

TEST_P(DatasetPackets, RasterListsEmbreesEntries) {
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/" + GetParam());
  const EntryScene entry(mesh);
  int withLater = 0;
  for (const Camera& cam : {test::lookAt({1.3, -2.0, 1.1}, 180, 140, 35.0), test::lookAt({-2.2, 0.4, -0.8}, 128, 128, 28.0),
                            test::lookAt({0.4, 2.2, 0.3}, 120, 100, 30.0, Projection::Orthographic, 1.2)}) {
    int n = 0;
    expectRasterListsEmbreesEntries(entry, mesh, cam, GetParam(), &n);
    withLater += n;
  }
  // The torso's skin and organ surfaces and the post's hole: rays that leave and enter again.
  if (std::string(GetParam()).find("bluntfin") == std::string::npos) {
    EXPECT_GT(withLater, 100) << GetParam();
  }
}

// The same on a mesh that is not convex without the data sets: the torus grid's walked part
// (empty-space skipping leaves out its far corners and the field's transparent end), whose
// boundary rays leave and enter again.
TEST(Packets, RasterListsEmbreesEntriesOfAWalkedPart) {
  RenderFixture fx(torusGrid(14), torusTf(1.0f));
  RenderSettings s;
  const std::shared_ptr<const Renderer::WalkRegion> region = fx.renderer->walkRegion(s);
  ASSERT_TRUE(region && region->entry);
  int withLater = 0;
  expectRasterListsEmbreesEntries(*region->entry, fx.mesh, test::lookAt({1.4, -2.1, 1.6}, 96, 80, 40.0), "walked part",
                                  &withLater);
  EXPECT_GT(withLater, 50);
}

INSTANTIATE_TEST_SUITE_P(Shared, DatasetPackets,
                         ::testing::Values("torso/torso_laplace.off", "oxygen_post/post.off", "bluntfin/bluntfin.off"),
                         [](const auto& info) { return test::testName(info.param); });

}  // namespace
}  // namespace photic
