// Photic extremum lines: what the PEL issue asks the ray caster's lines to show, on analytic
// fields sampled on generated meshes (docs/pel.md).
#include "render/pel.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <random>

#include "core/image_compare.h"
#include "core/scene.h"
#include "core/scene_camera.h"
#include "mesh/load.h"
#include "render/line_raster.h"
#include "render/renderer.h"

namespace photic {
namespace {

// A scene's mesh, prepared once; frames of it with overrides.
struct Prepared {
  TetMesh mesh;
  FieldGradients gradients;
  explicit Prepared(const std::string& sceneText) {
    SceneDesc scene = parseSceneText(sceneText, "scene");
    mesh = loadMesh(scene.mesh);
    gradients = computeGradients(mesh, mesh.fieldIndex(scene.mesh.field));
  }
  Frame render(const std::string& sceneText, const std::vector<std::string>& overrides, RenderStats* statsOut = nullptr) {
    SceneDesc scene = parseSceneText(sceneText, "scene", overrides);
    const int field = mesh.fieldIndex(scene.mesh.field);
    const Field& f = mesh.fields[size_t(field)];
    PreIntegrator pre(makeTransferFunction(scene.transferFunction, f.minValue, f.maxValue), 64);
    Renderer renderer(mesh, gradients, field, pre);
    Camera camera = makeCamera(scene.camera, scene.image, mesh.dataMin, mesh.dataMax, mesh.normalization.center,
                               mesh.normalization.scale);
    RenderStats stats;
    Frame frame = renderer.render(camera, makeRenderSettings(scene, mesh.normalization), stats);
    if (statsOut) *statsOut = stats;
    return frame;
  }
};

std::string gridScene(const std::string& field, int points, const std::string& camera, const std::string& pel) {
  return R"({"mesh": {"grid": {"points": [)" + std::to_string(points) + "," + std::to_string(points) + "," +
         std::to_string(points) + R"(], "fields": [")" + field + R"("]}},
      "transfer_function": {"opacity": [[-10, 0], [10, 0]]},
      "isosurfaces": [{"value": 0, "pel": {"enabled": true)" + pel + R"(}}],
      "camera": )" + camera + R"(,
      "render": {"style": "lines"},
      "image": {"width": 256, "height": 256}})";
}

const std::string kBumpyCamera = R"({"azimuth": 20, "elevation": 25, "fov": 30, "distance": 3.0})";

size_t count(const std::vector<uint8_t>& mask) { return size_t(std::count(mask.begin(), mask.end(), 1)); }

// The mask rotated by quarter turns about the image centre (square images).
std::vector<uint8_t> rotateQuarter(const std::vector<uint8_t>& m, int n, int turns) {
  std::vector<uint8_t> out(m.size());
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      int sx = x, sy = y;
      for (int t = 0; t < turns; ++t) std::tie(sx, sy) = std::make_pair(sy, n - 1 - sx);
      out[size_t(y) * n + x] = m[size_t(sy) * n + sx];
    }
  return out;
}

// The mask rotated by an angle about the image centre, nearest pixel.
std::vector<uint8_t> rotate(const std::vector<uint8_t>& m, int n, double angle) {
  std::vector<uint8_t> out(m.size(), 0);
  const double c = std::cos(angle), s = std::sin(angle), h = 0.5 * n;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double dx = x + 0.5 - h, dy = y + 0.5 - h;
      int sx = int(std::floor(c * dx - s * dy + h)), sy = int(std::floor(s * dx + c * dy + h));
      if (sx >= 0 && sy >= 0 && sx < n && sy < n) out[size_t(y) * n + x] = m[size_t(sy) * n + sx];
    }
  return out;
}

// Line pixels in connected pieces (8-neighbourhood) of at most `small` pixels.
size_t fragmentPixels(const std::vector<uint8_t>& m, int w, int h, size_t small) {
  std::vector<int> seen(m.size(), 0);
  size_t total = 0;
  std::vector<int> stack;
  for (int i = 0; i < w * h; ++i) {
    if (!m[size_t(i)] || seen[size_t(i)]) continue;
    size_t size = 0;
    stack.assign(1, i);
    seen[size_t(i)] = 1;
    while (!stack.empty()) {
      int p = stack.back();
      stack.pop_back();
      ++size;
      int px = p % w, py = p / w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          int qx = px + dx, qy = py + dy;
          if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
          int q = qy * w + qx;
          if (m[size_t(q)] && !seen[size_t(q)]) {
            seen[size_t(q)] = 1;
            stack.push_back(q);
          }
        }
    }
    if (size <= small) total += size;
  }
  return total;
}

TEST(Pel, TorusAlongItsAxisIsRotationallySymmetric) {
  // The paper's correctness case: a grid torus, six tets per cell, light at the eye. Seen
  // along its axis the lines (the silhouettes and the rim of the hole) are circles.
  const std::string scene =
      gridScene("torus", 48, R"({"position": [0, 0, 3.4], "target": [0, 0, 0], "up": [0, 1, 0], "fov": 30})",
                R"(, "epsilon": 0.02)");
  Prepared p(scene);
  Frame f = p.render(scene, {});
  const int n = f.width;
  ASSERT_GT(count(f.lineMask), 500u);
  for (int turns = 1; turns <= 3; ++turns) {
    LineScores s = compareLineMasks(f.lineMask, rotateQuarter(f.lineMask, n, turns), n, n);
    RecordProperty("f1_2px_turn" + std::to_string(turns), std::to_string(s.f1[1]));
    EXPECT_GE(s.f1[1], 0.9) << turns << " quarter turns";
  }
  for (double deg : {30.0, 45.0}) {
    LineScores s = compareLineMasks(f.lineMask, rotate(f.lineMask, n, deg * M_PI / 180.0), n, n);
    RecordProperty("f1_2px_" + std::to_string(int(deg)) + "deg", std::to_string(s.f1[1]));
    EXPECT_GE(s.f1[1], 0.85) << deg << " degrees";
  }
}

// OR-pools a mask by an integer factor (a fine line image seen at the coarse size).
std::vector<uint8_t> pool(const std::vector<uint8_t>& m, int n, int factor) {
  const int c = n / factor;
  std::vector<uint8_t> out(size_t(c) * c, 0);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      if (m[size_t(y) * n + x]) out[size_t(y / factor) * c + x / factor] = 1;
  return out;
}

TEST(Pel, ScaledTestGivesTheSameLinesAtEveryImageSize) {
  // The paper's strength falls as 1/H^2 on smooth lines, so a fixed epsilon means something
  // else at each size; the scaled test (the default) does not.
  const std::string scene = gridScene("bumpy_sphere", 48, kBumpyCamera, "");
  Prepared p(scene);
  Frame small = p.render(scene, {"image.width=256", "image.height=256"});
  Frame large = p.render(scene, {"image.width=1024", "image.height=1024"});
  const std::vector<uint8_t> pooled = pool(large.lineMask, 1024, 4);
  LineScores s = compareLineMasks(small.lineMask, pooled, 256, 256);
  RecordProperty("f1_2px", std::to_string(s.f1[1]));
  ASSERT_GT(count(small.lineMask), 200u);
  EXPECT_GE(s.f1[1], 0.7) << "256^2 against 1024^2 pooled by 4";  // measured 0.76
  // The paper's test at one epsilon: lines at 256^2 mostly vanish at 1024^2.
  Frame paperSmall = p.render(scene, {"image.width=256", "image.height=256", "isosurfaces.0.pel.test=paper",
                                      "isosurfaces.0.pel.epsilon=0.2"});
  Frame paperLarge = p.render(scene, {"image.width=1024", "image.height=1024", "isosurfaces.0.pel.test=paper",
                                      "isosurfaces.0.pel.epsilon=0.2"});
  const size_t a = count(paperSmall.lineMask), b = count(pool(paperLarge.lineMask, 1024, 4));
  RecordProperty("paper_pixels_256", std::to_string(a));
  RecordProperty("paper_pixels_1024_pooled", std::to_string(b));
  EXPECT_LT(double(b), 0.5 * double(a));
}

// The lines of two scenes at 512x512 scored against each other (reference first), with the
// F1 within 2 and 3 px recorded in the test's output.
LineScores compareScenes(const std::string& reference, const std::string& candidate) {
  const std::vector<std::string> size = {"image.width=512", "image.height=512"};
  const Frame a = Prepared(reference).render(reference, size);
  const Frame b = Prepared(candidate).render(candidate, size);
  const LineScores s = compareLineMasks(a.lineMask, b.lineMask, 512, 512);
  ::testing::Test::RecordProperty("f1_2px", std::to_string(s.f1[1]));
  ::testing::Test::RecordProperty("f1_3px", std::to_string(s.f1[2]));
  return s;
}

TEST(Pel, LinesAreFeaturesOfTheFieldNotOfTheMesh) {
  // The same bumpy sphere on two grid resolutions.
  const std::string coarse = gridScene("bumpy_sphere", 40, kBumpyCamera, "");
  const std::string fine = gridScene("bumpy_sphere", 80, kBumpyCamera, "");
  const LineScores s = compareScenes(fine, coarse);
  // Measured 0.56 within 2 px and 0.73 within 3 px (README): the staircases of the coarse
  // grid's lines are mesh artefacts, the lines themselves agree.
  EXPECT_GE(s.f1[1], 0.5);
  EXPECT_GE(s.f1[2], 0.65);
}

TEST(Pel, LinesOnAnUnstructuredMeshOfTheSameField) {
  // CGAL Mesh_3's mesh of {bumpy_sphere < 0.15} (about 119 k irregular tets) against the
  // 64^3 grid: the same lines, noisier, since Green-Gauss gradients are less accurate on
  // irregular tets (README has the numbers).
  const std::string grid = gridScene("bumpy_sphere", 64, kBumpyCamera, "");
  std::string cgal = grid;
  const std::string gridKey = R"({"grid": {"points": [64,64,64], "fields": ["bumpy_sphere"]}})";
  cgal.replace(cgal.find(gridKey), gridKey.size(),
               R"({"implicit": {"function": "bumpy_sphere", "level": 0.15, "cell_size": 0.04}})");
  const LineScores s = compareScenes(grid, cgal);
  EXPECT_GE(s.f1[2], 0.45);
}

TEST(Pel, ParametersHaveTheirDocumentedEffects) {
  const std::string scene = gridScene("bumpy_sphere", 48, kBumpyCamera, "");
  Prepared p(scene);
  auto lines = [&](const std::vector<std::string>& o) { return p.render(scene, o).lineMask; };
  // beta widens the maximum check: more line pixels.
  const size_t b1 = count(lines({"isosurfaces.0.pel.beta=1"})), b3 = count(lines({"isosurfaces.0.pel.beta=3"})),
               b5 = count(lines({"isosurfaces.0.pel.beta=5"}));
  EXPECT_LT(b1, b3);
  EXPECT_LT(b3, b5);
  // epsilon keeps only strong lines: fewer line pixels.
  const size_t e1 = count(lines({"isosurfaces.0.pel.epsilon=0.1"})),
               e3 = count(lines({"isosurfaces.0.pel.epsilon=0.3"})),
               e9 = count(lines({"isosurfaces.0.pel.epsilon=0.9"}));
  EXPECT_GT(e1, e3);
  EXPECT_GT(e3, e9);
  // alpha = 1 differences within a cell or two: cell-interface noise in short fragments.
  const std::vector<uint8_t> a1 = lines({"isosurfaces.0.pel.alpha=1"}), a4 = lines({"isosurfaces.0.pel.alpha=4"});
  const size_t f1 = fragmentPixels(a1, 256, 256, 4), f4 = fragmentPixels(a4, 256, 256, 4);
  RecordProperty("fragments_alpha1", std::to_string(f1));
  RecordProperty("fragments_alpha4", std::to_string(f4));
  EXPECT_GT(f1, f4);
}

TEST(Pel, RayCastLinesConvergeToObjectSpaceLines) {
  // The independent check of issue 6: the isosurface extracted by marching tets, its PELs in
  // object space (Xie et al.) through the same camera, scored against the ray-cast lines,
  // at epsilon 0.01 and beta 5 (1-pixel object-space lines against beta-wide ray-cast ones).
  double previous = 0;
  for (int n : {48, 64, 96}) {
    const std::string scene =
        gridScene("bumpy_sphere", n, kBumpyCamera, R"(, "epsilon": 0.01, "beta": 5)");
    Prepared p(scene);
    Frame f = p.render(scene, {"image.width=512", "image.height=512"});
    SceneDesc desc = parseSceneText(scene, "scene", {"image.width=512", "image.height=512"});
    Camera camera = makeCamera(desc.camera, desc.image, p.mesh.dataMin, p.mesh.dataMax,
                               p.mesh.normalization.center, p.mesh.normalization.scale);
    std::vector<uint8_t> reference = objectSpaceLineImage(p.mesh, 0, p.gradients, 0.0f, camera);
    LineScores s = compareLineMasks(reference, f.lineMask, 512, 512);
    RecordProperty("f1_2px_" + std::to_string(n), std::to_string(s.f1[1]));
    EXPECT_GT(s.f1[1], previous) << n << "^3";
    previous = s.f1[1];
    if (n == 96) {
      EXPECT_GE(s.f1[1], 0.8);
    }
  }
}

TEST(Pel, LinesDoNotDependOnTheThreadCount) {
  const std::string scene = gridScene("bumpy_sphere", 32, kBumpyCamera, "");
  Prepared p(scene);
  Frame one, eight;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = p.render(scene, {"render.style=shaded"});
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 8);
    eight = p.render(scene, {"render.style=shaded"});
  }
  ASSERT_EQ(one.lineMask, eight.lineMask);
  ASSERT_EQ(0, std::memcmp(one.color.data(), eight.color.data(), one.color.size() * sizeof(glm::vec4)));
  ASSERT_EQ(0, std::memcmp(one.lineScaled.data(), eight.lineScaled.data(), one.lineScaled.size() * sizeof(float)));
}

TEST(Pel, SkippingTheSecondSideChangesNoLine) {
  // Where one side point already rules a hit out the other is skipped (exactStrength off):
  // the same lines, and the same strengths wherever a line is drawn.
  const std::string text = gridScene("bumpy_sphere", 32, kBumpyCamera, "");
  Prepared p(text);
  SceneDesc scene = parseSceneText(text, "scene");
  const Field& f = p.mesh.fields[0];
  PreIntegrator pre(makeTransferFunction(scene.transferFunction, f.minValue, f.maxValue), 64);
  Renderer renderer(p.mesh, p.gradients, 0, pre);
  Camera camera = makeCamera(scene.camera, scene.image, p.mesh.dataMin, p.mesh.dataMax,
                             p.mesh.normalization.center, p.mesh.normalization.scale);
  RenderSettings s = makeRenderSettings(scene, p.mesh.normalization);
  RenderStats fastStats, exactStats;
  Frame fast = renderer.render(camera, s, fastStats);
  s.isosurfaces[0].pel.exactStrength = true;
  Frame exact = renderer.render(camera, s, exactStats);
  ASSERT_EQ(fast.lineMask, exact.lineMask);
  for (size_t i = 0; i < fast.lineMask.size(); ++i) {
    if (fast.lineMask[i]) {
      EXPECT_EQ(fast.lineStrength[i], exact.lineStrength[i]);
    }
    if (std::isfinite(exact.lineStrength[i])) {
      EXPECT_GE(fast.lineStrength[i], exact.lineStrength[i]);
    }
  }
  EXPECT_LT(fastStats.pel.locates, exactStats.pel.locates);
}

TEST(Pel, LinesStyleIsLinesOnThePaper) {
  const std::string scene = gridScene("bumpy_sphere", 32, kBumpyCamera, "");
  Prepared p(scene);
  RenderStats stats;
  Frame f = p.render(scene, {}, &stats);
  ASSERT_GT(stats.pel.lines, 0u);
  for (size_t i = 0; i < f.color.size(); ++i) {
    const glm::vec4 c = f.color[i];
    if (f.lineMask[i]) EXPECT_EQ(c, glm::vec4(0, 0, 0, 1)) << i;
    else EXPECT_EQ(c, glm::vec4(1, 1, 1, 1)) << i;
  }
  EXPECT_EQ(stats.pel.lines, size_t(count(f.lineMask)));  // opaque surfaces: one test per pixel
}

TEST(Pel, LocateFindsTheContainingTetAndSaysWhenOutside) {
  const std::string scene = gridScene("sphere", 9, kBumpyCamera, "");
  Prepared p(scene);
  PreIntegrator pre(makeTransferFunction(TransferFunctionDesc{}, -1.0f, 1.0f), 16);
  const Renderer renderer(p.mesh, p.gradients, p.mesh.fieldIndex(""), pre);
  const PelDetector& pel = renderer.pelDetector();
  PelStats stats;
  glm::vec3 grad;
  // From tet 0 to the centre of every tet: found, and the blended gradient there is that of
  // the tet's own barycentric blend.
  for (uint32_t t = 0; t < p.mesh.tetCount(); t += 7) {
    const glm::uvec4 q = p.mesh.tets[t];
    glm::vec3 c(0.0f), g(0.0f);
    for (int k = 0; k < 4; ++k) {
      c += 0.25f * p.mesh.positions[q[k]];
      g += 0.25f * p.gradients.vertexGradient[q[k]];
    }
    uint32_t found = pel.locate(c, 0, grad, stats);
    ASSERT_EQ(found, t);
    EXPECT_LT(glm::length(grad - g), 1e-4f * std::max(1.0f, glm::length(g)));
  }
  EXPECT_EQ(pel.locate(glm::vec3(0.9f, 0.0f, 0.0f), 0, grad, stats), kBoundary);
  EXPECT_GT(stats.outside, 0u);
}

// Barycentric coordinates of x in tet t, in double.
glm::dvec4 barycentricOf(const TetMesh& mesh, uint32_t t, const glm::vec3& x) {
  const glm::uvec4 q = mesh.tets[t];
  const glm::dvec3 v0(mesh.positions[q[0]]);
  const glm::dmat3 m(glm::dvec3(mesh.positions[q[1]]) - v0, glm::dvec3(mesh.positions[q[2]]) - v0,
                     glm::dvec3(mesh.positions[q[3]]) - v0);
  const glm::dvec3 l = glm::inverse(m) * (glm::dvec3(x) - v0);
  return glm::dvec4(1.0 - l.x - l.y - l.z, l.x, l.y, l.z);
}

TEST(Pel, LocateEndsInATetThatHoldsThePoint) {
  // Points inside a tet, next to one of its faces, and off its vertex 0 (in a neighbour, or
  // outside the mesh), located from that tet: a tet found holds the point (to float rounding)
  // and the gradient is the blend of its vertex gradients there; outside only where no tet
  // holds the point.
  const std::string scene = gridScene("bumpy_sphere", 8, kBumpyCamera, "");
  Prepared p(scene);
  PreIntegrator pre(makeTransferFunction(TransferFunctionDesc{}, -1.0f, 1.0f), 16);
  const Renderer renderer(p.mesh, p.gradients, p.mesh.fieldIndex(""), pre);
  const PelDetector& pel = renderer.pelDetector();
  PelStats stats;
  uint64_t found = 0, outside = 0;
  for (uint32_t t = 0; t < p.mesh.tetCount(); t += 5) {
    const glm::uvec4 q = p.mesh.tets[t];
    const glm::vec3 v0 = p.mesh.positions[q[0]], v1 = p.mesh.positions[q[1]], v2 = p.mesh.positions[q[2]],
                    v3 = p.mesh.positions[q[3]];
    for (const glm::vec3& x : {0.1f * v0 + 0.2f * v1 + 0.3f * v2 + 0.4f * v3, 0.5f * v0 + 0.5f * v1 + 1e-7f * v2,
                               v0 + 0.3f * (v0 - v3)}) {
      glm::vec3 grad(0.0f);
      float radius = 0.0f;
      const uint32_t u = pel.locate(x, t, grad, stats, &radius);
      if (u != kBoundary) {
        ++found;
        const glm::dvec4 l = barycentricOf(p.mesh, u, x);
        EXPECT_GE(std::min(std::min(l.x, l.y), std::min(l.z, l.w)), -1e-5) << t << " -> " << u;
        glm::dvec3 g(0.0);
        for (int k = 0; k < 4; ++k) g += std::max(l[k], 0.0) * glm::dvec3(p.gradients.vertexGradient[p.mesh.tets[u][k]]);
        EXPECT_LT(glm::length(glm::dvec3(grad) - g), 1e-4 * std::max(1.0, glm::length(g))) << t;
        EXPECT_GT(radius, 0.0f) << t;
        continue;
      }
      ++outside;
      for (uint32_t v = 0; v < p.mesh.tetCount(); ++v) {
        const glm::dvec4 l = barycentricOf(p.mesh, v, x);
        ASSERT_LT(std::min(std::min(l.x, l.y), std::min(l.z, l.w)), 1e-6) << "tet " << v << " holds a point located outside";
      }
    }
  }
  EXPECT_GT(found, p.mesh.tetCount() / 5);
  EXPECT_GT(outside, 0u);  // points off a boundary vertex
  EXPECT_EQ(stats.outside, outside);
}

// Line tests at points all over a mesh, in runs along the tets as a tile's hits are, with
// pixel sizes from 1/128 to 1/1024, and a few outside it.
std::vector<PelQuery> testQueries(const TetMesh& mesh, size_t n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<PelQuery> q;
  uint32_t t = 0;
  while (q.size() < n) {
    t = uint32_t((t + 1 + rng() % 3) % mesh.tetCount());
    float l[4], sum = 0.0f;
    for (float& x : l) sum += x = unit(rng) + 0.01f;
    glm::vec3 x(0.0f);
    for (int k = 0; k < 4; ++k) x += (l[k] / sum) * mesh.positions[mesh.tets[t][k]];
    if (q.size() % 97 == 0) x += glm::vec3(2.0f, 0.0f, 0.0f);  // outside: no centre
    q.push_back(PelQuery{x, t, std::exp2(-7.0f - 3.0f * unit(rng))});
  }
  return q;
}

TEST(Pel, VectorLanesGiveTheScalarTestsResults) {
  // evaluateAll's tests in vector lanes (a CPU with AVX-512; elsewhere it is evaluate() one
  // after another) against evaluate() one at a time, both without a hint: the same results
  // bit for bit, and the same evaluations and lines, for each kind of test.
  const std::string scene = gridScene("bumpy_sphere", 20, kBumpyCamera, "");
  Prepared p(scene);
  PreIntegrator pre(makeTransferFunction(TransferFunctionDesc{}, -1.0f, 1.0f), 16);
  const Renderer renderer(p.mesh, p.gradients, p.mesh.fieldIndex(""), pre);
  const PelDetector& pel = renderer.pelDetector();
  const std::vector<PelQuery> q = testQueries(p.mesh, 3001);  // not a multiple of 16: a short last batch
  const glm::vec3 eye(0.4f, -2.6f, 0.9f);
  std::vector<PelSpec> specs(5);
  for (PelSpec& s : specs) s.enabled = true;
  specs[1].epsilon = 0.0f;  // many lines: the stencil filter for many lanes
  specs[2].test = PelTest::Paper;
  specs[2].epsilon = 0.0f;
  specs[3].spacing = PelSpacing::Tet;
  specs[3].epsilon = 0.01f;
  specs[4].stencilFilter = false;
  specs[4].alpha = 1.5f;
  specs[4].beta = 6.0f;
  for (size_t si = 0; si < specs.size(); ++si) {
    PelStats one, all;
    std::vector<PelResult> a(q.size()), b(q.size());
    for (size_t i = 0; i < q.size(); ++i) a[i] = pel.evaluate(q[i].x, q[i].tet, eye, q[i].pixelSize, specs[si], one);
    pel.evaluateAll(q.data(), q.size(), eye, specs[si], all, nullptr, b.data());
    size_t valid = 0;
    for (size_t i = 0; i < q.size(); ++i) {
      ASSERT_EQ(a[i].valid, b[i].valid) << "spec " << si << ", test " << i;
      ASSERT_EQ(a[i].line, b[i].line) << "spec " << si << ", test " << i;
      ASSERT_EQ(std::memcmp(&a[i].strength, &b[i].strength, sizeof(float)), 0) << "spec " << si << ", test " << i;
      ASSERT_EQ(std::memcmp(&a[i].scaled, &b[i].scaled, sizeof(float)), 0) << "spec " << si << ", test " << i;
      valid += a[i].valid;
    }
    EXPECT_EQ(one.evaluations, all.evaluations) << si;
    EXPECT_EQ(one.lines, all.lines) << si;
    EXPECT_EQ(one.locates, all.locates) << si;
    EXPECT_EQ(one.locateSteps, all.locateSteps) << si;
    EXPECT_EQ(one.outside, all.outside) << si;
    EXPECT_GT(valid, q.size() / 2) << si;
    EXPECT_LT(valid, q.size()) << si;  // the points outside
    if (si == 1 || si == 2) {
      EXPECT_GT(one.lines, q.size() / 20) << si;
    }
  }
  // With the hint the batches start their walks from the stencils of the batch before: nearly
  // always the same tets, so nearly always the same results, and fewer cells per location
  // than without it.
  PelStats one, all, none;
  PelHint h1, h2;
  std::vector<PelResult> a(q.size()), b(q.size()), c(q.size());
  for (size_t i = 0; i < q.size(); ++i) a[i] = pel.evaluate(q[i].x, q[i].tet, eye, q[i].pixelSize, specs[1], one, &h1);
  pel.evaluateAll(q.data(), q.size(), eye, specs[1], all, &h2, b.data());
  pel.evaluateAll(q.data(), q.size(), eye, specs[1], none, nullptr, c.data());
  size_t differ = 0;
  for (size_t i = 0; i < q.size(); ++i) differ += a[i].line != b[i].line || a[i].valid != b[i].valid;
  EXPECT_LE(differ, q.size() / 100);
  EXPECT_LT(double(all.locateSteps) / double(all.locates), double(none.locateSteps) / double(none.locates));
  RecordProperty("vector_lanes", PelDetector::vectorTestsAvailable() ? "16" : "none");
}

}  // namespace
}  // namespace photic
