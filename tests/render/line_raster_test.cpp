#include "render/line_raster.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/image_compare.h"
#include "core/scene.h"
#include "core/scene_camera.h"
#include "mesh/analytic_surface.h"  // tests/mesh

namespace photic {
namespace {

// An extracted isosurface 0 of an analytic field with its PELs and the line image through
// a look-at camera at eye (data coordinates), looking at the origin.
struct Extracted {
  TriangleMesh unit;
  Camera camera;
  SurfacePels pels;
};

Extracted extractLines(const std::string& field, uint32_t n, double h, const glm::dvec3& eye, const glm::dvec3& up,
                       int size, double minStrength = 0.1) {
  TetMesh mesh = test::gridMesh(n, field, analyticField(field), h);
  Extracted e;
  e.unit = test::unitIsosurface(mesh);
  CameraDesc cam;
  cam.position = eye;
  cam.target = glm::dvec3(0.0);
  cam.up = up;
  cam.fov = 30;
  ImageDesc image;
  image.width = image.height = size;
  e.camera = makeCamera(cam, image, mesh.dataMin, mesh.dataMax, mesh.normalization.center, mesh.normalization.scale);
  SurfacePelOptions options;
  options.light = e.camera.eye();
  options.minStrength = minStrength;
  e.pels = surfacePels(e.unit, options);
  return e;
}

std::vector<uint8_t> lineImage(const Extracted& e, bool hide = true) {
  SurfaceOcclusion occlusion(e.unit);
  return rasterizeLines(e.pels.lines, e.camera, hide ? &occlusion : nullptr);
}

size_t count(const std::vector<uint8_t>& m) {
  size_t n = 0;
  for (uint8_t v : m) n += v;
  return n;
}

TEST(SurfaceOcclusion, HidesWhatLiesBehindTheSurface) {
  TriangleMesh square;
  square.positions = {{-0.2, -0.2, 0}, {0.2, -0.2, 0}, {0.2, 0.2, 0}, {-0.2, 0.2, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Camera camera(Projection::Perspective, {0, 0, 2}, {0, 0, 0}, {0, 1, 0}, 30, 1, 64, 64);
  SurfaceOcclusion occlusion(square);
  EXPECT_TRUE(occlusion.visible(camera, {0.05, 0.03, 0.0}, 1.0));   // on the surface
  EXPECT_TRUE(occlusion.visible(camera, {0.1, 0.0, 0.2}, 1.0));     // in front of it
  EXPECT_FALSE(occlusion.visible(camera, {0.05, 0.03, -0.1}, 1.0)); // behind it
  EXPECT_TRUE(occlusion.visible(camera, {0.5, 0.5, -0.1}, 1.0));    // beside it
  // A segment across the image: one pixel per column it crosses, none twice.
  Polyline line;
  line.points = {{-0.3, 0.0, 0.01}, {0.3, 0.0, 0.01}};
  std::vector<uint8_t> mask = rasterizeLines({line}, camera, &occlusion);
  const glm::dvec3 a = camera.project(line.points[0]), b = camera.project(line.points[1]);
  const double columns = std::floor(b.x) - std::floor(a.x) + 1;
  EXPECT_NEAR(double(count(mask)), columns, 1.0);
  // Three pixels wide: the row above and below too (and the caps at the ends).
  LineDrawOptions wide;
  wide.width = 3;
  EXPECT_NEAR(double(count(rasterizeLines({line}, camera, &occlusion, wide))), 3 * columns + 2, 3.0);
}

TEST(LineImage, TorusAlongItsAxisIsRotationallySymmetric) {
  const int W = 192;
  // Strength 0.5 drops the short fragments of mesh artefacts beside the contours (where the
  // six-tet split's diagonals break the symmetry).
  Extracted e = extractLines("torus", 48, 1.0, {0, 0, 3.4}, {0, 1, 0}, W, 0.5);
  const std::vector<uint8_t> mask = lineImage(e);
  ASSERT_GT(count(mask), 300u);
  // Rotations by 90 and 180 degrees about the image centre, and a mirror image.
  std::vector<uint8_t> r90(mask.size()), r180(mask.size()), mirror(mask.size());
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < W; ++x) {
      const uint8_t m = mask[size_t(y) * W + size_t(x)];
      r90[size_t(x) * W + size_t(W - 1 - y)] = m;
      r180[size_t(W - 1 - y) * W + size_t(W - 1 - x)] = m;
      mirror[size_t(y) * W + size_t(W - 1 - x)] = m;
    }
  for (const auto* other : {&r90, &r180, &mirror}) {
    LineScores s = compareLineMasks(mask, *other, W, W);
    EXPECT_GT(s.f1[1], 0.9) << "F1 at 2 px " << s.f1[1];
    std::printf("torus symmetry: F1 at 1/2 px %.3f %.3f\n", s.f1[0], s.f1[1]);
  }
  // The lines hug the two contours (the hole's rim and the outside): measured radii from the
  // image centre cluster at the projected radii of the circles rho = R -+ r, z = 0 (within
  // a few pixels: the lines lie just inside the contours).
  const double fy = W / 2.0 / std::tan(15.0 * 3.14159265358979 / 180.0);
  auto projectedRadius = [&](double rho) { return fy * rho / 3.4; };
  const double rIn = projectedRadius(0.35), rOut = projectedRadius(0.85);
  size_t nearContour = 0;
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < W; ++x)
      if (mask[size_t(y) * W + size_t(x)]) {
        const double r = std::hypot(x + 0.5 - W / 2.0, y + 0.5 - W / 2.0);
        nearContour += std::abs(r - rIn) < 4 || std::abs(r - rOut) < 4;
      }
  EXPECT_GT(double(nearContour), 0.9 * double(count(mask)));
}

TEST(LineImage, HiddenLinesAreRemoved) {
  Extracted e = extractLines("torus", 40, 1.0, {2.2, -3.3, 2.2}, {0, 0, 1}, 128);
  const std::vector<uint8_t> visible = lineImage(e, true), all = lineImage(e, false);
  EXPECT_LT(count(visible), count(all) * 9 / 10);
  EXPECT_GT(count(visible), count(all) / 3);
  for (size_t i = 0; i < all.size(); ++i) EXPECT_LE(visible[i], all[i]);
}

TEST(LineImage, BumpySphereLinesConvergeWithTheGrid) {
  // Grids over [-0.7, 0.7]^3 (the surface fills it): 20, 30 and 56 points a side.
  const glm::dvec3 eye(1.2, -2.0, 1.1);
  const int W = 256;
  const std::vector<uint8_t> fine = lineImage(extractLines("bumpy_sphere", 56, 0.7, eye, {0, 0, 1}, W));
  double last = 0;
  for (uint32_t n : {20u, 30u}) {
    LineScores s = compareLineMasks(fine, lineImage(extractLines("bumpy_sphere", n, 0.7, eye, {0, 0, 1}, W)), W, W);
    std::printf("bumpy sphere %u^3 vs 56^3: F1 at 2 px %.3f\n", n, s.f1[1]);
    EXPECT_GT(s.f1[1], last) << n;
    last = s.f1[1];
  }
  EXPECT_GT(last, 0.6);
}

TEST(LineImage, ObjectSpaceLineImageIsTheExtractPipelineInOneCall) {
  const glm::dvec3 eye(1.2, -2.0, 1.1);
  const Extracted e = extractLines("bumpy_sphere", 24, 0.7, eye, {0, 0, 1}, 128);
  const TetMesh mesh = test::gridMesh(24, "bumpy_sphere", analyticField("bumpy_sphere"), 0.7);
  const std::vector<uint8_t> mask = objectSpaceLineImage(mesh, 0, computeGradients(mesh, 0), 0.0f, e.camera);
  EXPECT_GT(count(mask), 100u);
  EXPECT_EQ(mask, lineImage(e));
}

}  // namespace
}  // namespace photic
