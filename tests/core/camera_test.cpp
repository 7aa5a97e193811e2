#include "core/camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/scene.h"
#include "core/scene_camera.h"

namespace photic {
namespace {

constexpr double kPi = 3.14159265358979323846;

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

glm::dvec3 dir(const Ray& r) { return glm::dvec3(r.direction); }

void expectNear(const glm::dvec3& a, const glm::dvec3& b, double tol, const char* what = "") {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

// ---- Camera ----

TEST(CameraRays, CentreRayHitsTheTarget) {
  const glm::dvec3 eye(1, 2, 3), target(0, 0.5, -1);
  Camera cam(Projection::Perspective, eye, target, {0, 0, 1}, 40, 1, 640, 480);
  Ray r = cam.ray(320, 240);
  expectNear(glm::dvec3(r.origin), eye, 1e-6);
  expectNear(dir(r), glm::normalize(target - eye), 1e-6);
  EXPECT_NEAR(glm::length(dir(r)), 1.0, 1e-6);
  glm::dvec3 p = cam.project(target);
  EXPECT_NEAR(p.x, 320, 1e-9);
  EXPECT_NEAR(p.y, 240, 1e-9);
  EXPECT_NEAR(p.z, glm::length(target - eye), 1e-9);
  // The frame is orthonormal and right-handed: right = forward x up.
  EXPECT_NEAR(glm::dot(cam.right(), cam.forward()), 0, 1e-12);
  EXPECT_NEAR(glm::dot(cam.up(), cam.forward()), 0, 1e-12);
  expectNear(glm::cross(cam.forward(), cam.up()), cam.right(), 1e-12);
  EXPECT_GT(cam.up().z, 0);
}

// The packet walk's rays by a tile's column and row factors (Camera::rayAt) are the rays of
// the direct formula, bit for bit, in both projections.
TEST(CameraRays, RaysByFactorsAreTheDirectFormulasBitForBit) {
  const glm::dvec3 eye(1.3, -2.1, 0.7), target(0.1, 0.2, -0.3);
  const int W = 97, H = 61;
  for (const Projection projection : {Projection::Perspective, Projection::Orthographic}) {
    const double fov = 37.0, orthoHeight = 1.7;
    Camera cam(projection, eye, target, {0, 0, 1}, fov, orthoHeight, W, H);
    const double tanHalf = std::tan(glm::radians(fov) * 0.5), halfH = 0.5 * orthoHeight;
    const double aspect = double(W) / double(H);
    for (int y = 0; y < H; y += 5)
      for (int x = 0; x < W; x += 3) {
        const double px = x + 0.5, py = y + 0.5;
        const double sx = 2.0 * px / W - 1.0, sy = 1.0 - 2.0 * py / H;
        Ray direct;
        if (projection == Projection::Perspective) {
          const glm::dvec3 d =
              cam.forward() + (sx * tanHalf * aspect) * cam.right() + (sy * tanHalf) * cam.up();
          direct = Ray{glm::vec3(eye), glm::vec3(glm::normalize(d))};
        } else {
          const glm::dvec3 o = eye + (sx * halfH * aspect) * cam.right() + (sy * halfH) * cam.up();
          direct = Ray{glm::vec3(o), glm::vec3(cam.forward())};
        }
        const Ray a = cam.ray(px, py), b = cam.rayAt(cam.columnFactor(px), cam.rowFactor(py));
        for (int k = 0; k < 3; ++k) {
          EXPECT_EQ(a.origin[k], direct.origin[k]) << x << "," << y;
          EXPECT_EQ(a.direction[k], direct.direction[k]) << x << "," << y;
          EXPECT_EQ(b.origin[k], a.origin[k]) << x << "," << y;
          EXPECT_EQ(b.direction[k], a.direction[k]) << x << "," << y;
        }
      }
  }
}

TEST(CameraRays, EdgeAndCornerRaysAtTheFieldOfView) {
  const double fov = 50, w = 800, h = 400, aspect = w / h;
  Camera cam(Projection::Perspective, {0, 0, 0}, {0, 5, 0}, {0, 0, 1}, fov, 1, int(w), int(h));
  const double t = std::tan(fov * kPi / 360);
  // Top and bottom edges at half the vertical field of view, the top one above.
  EXPECT_NEAR(angleBetween(dir(cam.ray(w / 2, 0)), cam.forward()), fov * kPi / 360, 1e-6);
  EXPECT_NEAR(angleBetween(dir(cam.ray(w / 2, h)), cam.forward()), fov * kPi / 360, 1e-6);
  EXPECT_GT(dir(cam.ray(w / 2, 0)).z, 0);
  EXPECT_LT(dir(cam.ray(w / 2, h)).z, 0);
  // Left edge at atan(aspect tan(fov/2)), on the left (-x when looking along +y with z up).
  EXPECT_NEAR(angleBetween(dir(cam.ray(0, h / 2)), cam.forward()), std::atan(aspect * t), 1e-6);
  EXPECT_LT(dir(cam.ray(0, h / 2)).x, 0);
  // The top-left corner.
  glm::dvec3 c = dir(cam.ray(0, 0));
  EXPECT_NEAR(angleBetween(c, cam.forward()), std::atan(t * std::sqrt(1 + aspect * aspect)), 1e-6);
  expectNear(c, glm::normalize(glm::dvec3(-aspect * t, 1, t)), 1e-6);
  // Pixel centres: the top-left pixel's ray goes through (0.5, 0.5).
  glm::dvec3 p = cam.project(glm::dvec3(cam.eye()) + 3.0 * dir(cam.ray(0.5, 0.5)));
  EXPECT_NEAR(p.x, 0.5, 1e-4);
  EXPECT_NEAR(p.y, 0.5, 1e-4);
}

TEST(CameraRays, OrthographicRaysAreParallel) {
  const glm::dvec3 eye(2, -3, 1), target(0, 0, 0);
  const double height = 1.5;
  Camera cam(Projection::Orthographic, eye, target, {0, 0, 1}, 30, height, 300, 200);
  const glm::dvec3 f = glm::normalize(target - eye);
  for (double py : {0.0, 10.5, 200.0})
    for (double px : {0.0, 150.0, 299.5}) {
      Ray r = cam.ray(px, py);
      expectNear(dir(r), f, 1e-6, "direction");
      // Origins lie in the plane through the eye, perpendicular to forward.
      EXPECT_NEAR(glm::dot(glm::dvec3(r.origin) - eye, f), 0, 1e-6);
    }
  const double halfH = height / 2, halfW = halfH * 1.5;
  expectNear(glm::dvec3(cam.ray(0, 0).origin), eye - halfW * cam.right() + halfH * cam.up(), 1e-6);
  expectNear(glm::dvec3(cam.ray(150, 100).origin), eye, 1e-6);
  EXPECT_NEAR(glm::length(glm::dvec3(cam.ray(11.5, 7.5).origin) - glm::dvec3(cam.ray(10.5, 7.5).origin)),
              cam.pixelSize(1.0), 1e-6);
  EXPECT_DOUBLE_EQ(cam.pixelSize(7.0), height / 200);
  glm::dvec3 p = cam.project(glm::dvec3(cam.ray(42.5, 17.5).origin) + 2.0 * f);
  EXPECT_NEAR(p.x, 42.5, 1e-4);
  EXPECT_NEAR(p.y, 17.5, 1e-4);
  EXPECT_NEAR(p.z, 2.0, 1e-6);
}

TEST(CameraRays, PixelSizeMatchesNeighbouringRays) {
  Camera cam(Projection::Perspective, {0, 0, 0}, {1, 1, 1}, {0, 0, 1}, 35, 1, 640, 512);
  for (double distance : {0.5, 2.0, 7.0}) {
    EXPECT_NEAR(cam.pixelSize(distance), 2 * std::tan(35 * kPi / 360) * distance / 512, 1e-15);
    // Neighbouring rays meet the plane at that depth one pixel size apart, anywhere.
    for (auto [x, y] : {std::pair{320.5, 256.5}, std::pair{3.5, 500.5}}) {
      auto hit = [&](double px, double py) {
        glm::dvec3 d = dir(cam.ray(px, py));
        return cam.eye() + d * (distance / glm::dot(d, cam.forward()));
      };
      EXPECT_NEAR(glm::length(hit(x + 1, y) - hit(x, y)) / cam.pixelSize(distance), 1.0, 1e-3);
      EXPECT_NEAR(glm::length(hit(x, y + 1) - hit(x, y)) / cam.pixelSize(distance), 1.0, 1e-3);
    }
  }
  // At the centre, the angle between neighbouring rays is the pixel size at distance 1.
  double angle = angleBetween(dir(cam.ray(320.5, 256.5)), dir(cam.ray(321.5, 256.5)));
  EXPECT_NEAR(angle / cam.pixelSize(1.0), 1.0, 1e-3);
}

TEST(CameraRays, UpParallelToTheViewPicksAnotherUpDeterministically) {
  // Straight down a z-up scene: +y is up in the image, +x to the right.
  Camera down(Projection::Perspective, {0, 0, 5}, {0, 0, 0}, {0, 0, 1}, 30, 1, 64, 64);
  expectNear(down.up(), {0, 1, 0}, 1e-12);
  expectNear(down.right(), {1, 0, 0}, 1e-12);
  // Along y with y up: +z is up in the image.
  Camera along(Projection::Perspective, {0, -5, 0}, {0, 0, 0}, {0, 1, 0}, 30, 1, 64, 64);
  expectNear(along.up(), {0, 0, 1}, 1e-12);
  // A zero up is treated as +z.
  Camera zero(Projection::Perspective, {5, 0, 0}, {0, 0, 0}, {0, 0, 0}, 30, 1, 64, 64);
  expectNear(zero.up(), {0, 0, 1}, 1e-12);
}

TEST(CameraRays, RejectsDegenerateInput) {
  EXPECT_THROW(Camera(Projection::Perspective, {1, 1, 1}, {1, 1, 1}, {0, 0, 1}, 30, 1, 64, 64), InputError);
  EXPECT_THROW(Camera(Projection::Perspective, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}, 180, 1, 64, 64), Error);
  EXPECT_THROW(Camera(Projection::Orthographic, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}, 30, 0, 64, 64), Error);
  EXPECT_THROW(Camera(Projection::Perspective, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}, 30, 1, 0, 64), Error);
}

// ---- makeCamera ----

struct Bounds {
  glm::dvec3 lo, hi, center;
  double scale;
};

// Data bounds normalised the way TetMesh does: centre at the origin, longest side 1.
Bounds makeBounds(const glm::dvec3& lo, const glm::dvec3& hi) {
  glm::dvec3 size = hi - lo;
  return {lo, hi, 0.5 * (lo + hi), 1.0 / std::max({size.x, size.y, size.z})};
}

Camera build(const CameraDesc& c, const ImageDesc& image, const Bounds& b) {
  return makeCamera(c, image, b.lo, b.hi, b.center, b.scale);
}

glm::dvec3 toUnit(const Bounds& b, const glm::dvec3& p) { return (p - b.center) * b.scale; }

void expectCornersInside(const Camera& cam, const Bounds& b, const std::string& what) {
  for (int k = 0; k < 8; ++k) {
    glm::dvec3 corner(k & 1 ? b.hi.x : b.lo.x, k & 2 ? b.hi.y : b.lo.y, k & 4 ? b.hi.z : b.lo.z);
    glm::dvec3 p = cam.project(toUnit(b, corner));
    EXPECT_GT(p.z, 0) << what;
    EXPECT_GE(p.x, -1e-9) << what;
    EXPECT_LE(p.x, cam.width() + 1e-9) << what;
    EXPECT_GE(p.y, -1e-9) << what;
    EXPECT_LE(p.y, cam.height() + 1e-9) << what;
  }
}

TEST(CameraFit, TheCornersOfTheBoundsProjectInsideTheImage) {
  const Bounds boxes[] = {makeBounds({0, 0, 0}, {1, 1, 1}), makeBounds({-10, 3, 100}, {30, 5, 101}),
                          makeBounds({0, 0, -2}, {0.1, 0.1, 2})};
  const std::pair<int, int> sizes[] = {{640, 480}, {300, 800}, {512, 512}, {2000, 100}};
  int count = 0;
  for (const Bounds& b : boxes)
    for (auto [w, h] : sizes)
      for (Projection proj : {Projection::Perspective, Projection::Orthographic})
        for (double az : {0.0, 30.0, 135.0, 270.0})
          for (double el : {-60.0, 0.0, 25.0, 90.0})
            for (double margin : {1.0, 1.05}) {
              CameraDesc c;
              c.projection = proj;
              c.azimuth = az;
              c.elevation = el;
              c.fitMargin = margin;
              c.fov = proj == Projection::Perspective ? 30 : 60;
              ImageDesc image;
              image.width = w;
              image.height = h;
              std::string what = "size " + std::to_string(w) + "x" + std::to_string(h) + " az " +
                                 std::to_string(az) + " el " + std::to_string(el);
              expectCornersInside(build(c, image, b), b, what);
              ++count;
            }
  EXPECT_EQ(count, 3 * 4 * 2 * 4 * 4 * 2);
}

TEST(CameraFit, DistanceAndHeightFollowTheDocumentedFormulas) {
  const Bounds b = makeBounds({0, 0, 0}, {2, 2, 2});  // the unit cube [-0.5, 0.5]^3
  const double radius = std::sqrt(3.0) / 2;
  CameraDesc c;
  ImageDesc square;
  Camera cam = build(c, square, b);
  EXPECT_NEAR(glm::length(cam.eye()), radius * 1.05 / std::sin(15 * kPi / 180), 1e-12);
  // A tall image is limited by its horizontal view.
  ImageDesc tall;
  tall.width = 256;
  tall.height = 512;
  double halfH = std::atan(0.5 * std::tan(15 * kPi / 180));
  EXPECT_NEAR(glm::length(build(c, tall, b).eye()), radius * 1.05 / std::sin(halfH), 1e-12);
  // With margin 1 the bounding sphere touches the top and bottom of the view.
  c.fitMargin = 1.0;
  cam = build(c, square, b);
  EXPECT_NEAR(std::asin(radius / glm::length(cam.eye())), 15 * kPi / 180, 1e-12);

  CameraDesc o;
  o.projection = Projection::Orthographic;
  EXPECT_NEAR(build(o, square, b).pixelSize(1) * 512, 2 * radius * 1.05, 1e-12);
  EXPECT_NEAR(build(o, tall, b).pixelSize(1) * 512, 2 * radius * 1.05 / 0.5, 1e-12);
  // ortho_height and distance are in data units (the data is 2 wide, the unit cube 1).
  o.orthoHeight = 3.0;
  o.distance = 10.0;
  Camera oc = build(o, square, b);
  EXPECT_NEAR(oc.pixelSize(1) * 512, 1.5, 1e-12);
  EXPECT_NEAR(glm::length(oc.eye()), 5.0, 1e-12);
  // The default orthographic eye is outside the bounding sphere.
  o = CameraDesc{};
  o.projection = Projection::Orthographic;
  o.fitMargin = 0.2;
  EXPECT_NEAR(glm::length(build(o, square, b).eye()), 2 * radius, 1e-12);
}

TEST(CameraFit, AnOffCentreTargetStillFits) {
  const Bounds b = makeBounds({0, 0, 0}, {4, 2, 1});
  CameraDesc c;
  c.target = glm::dvec3(4, 2, 1);  // a corner
  ImageDesc image;
  Camera cam = build(c, image, b);
  glm::dvec3 p = cam.project(toUnit(b, *c.target));
  EXPECT_NEAR(p.x, 256, 1e-9);
  EXPECT_NEAR(p.y, 256, 1e-9);
  expectCornersInside(cam, b, "target at a corner");
}

TEST(CameraOrbit, TheEyeIsWhereTheDocsSay) {
  const Bounds b = makeBounds({-1, -1, -1}, {1, 1, 1});  // scale 0.5
  ImageDesc image;
  struct Case {
    double az, el;
    glm::dvec3 direction;  // from the target to the eye
  };
  const double s = std::sqrt(0.5);
  const Case cases[] = {{0, 0, {1, 0, 0}},  {90, 0, {0, 1, 0}}, {180, 0, {-1, 0, 0}}, {-90, 0, {0, -1, 0}},
                        {0, 90, {0, 0, 1}}, {45, 0, {s, s, 0}}, {0, 45, {s, 0, s}},   {0, -90, {0, 0, -1}}};
  for (const Case& k : cases) {
    CameraDesc c;
    c.azimuth = k.az;
    c.elevation = k.el;
    c.distance = 8.0;  // data units: 4 in the unit cube
    c.target = glm::dvec3(1, 0, 0);
    Camera cam = build(c, image, b);
    glm::dvec3 t = toUnit(b, *c.target);
    std::string what = "az " + std::to_string(k.az) + " el " + std::to_string(k.el);
    expectNear(cam.eye(), t + 4.0 * k.direction, 1e-12, what.c_str());
    expectNear(cam.forward(), -k.direction, 1e-12, what.c_str());
    // Right is horizontal, -sin(az) x + cos(az) y, at every elevation.
    double az = k.az * kPi / 180;
    expectNear(cam.right(), {-std::sin(az), std::cos(az), 0}, 1e-12, what.c_str());
  }
  // The defaults: azimuth 30, elevation 25.
  CameraDesc c;
  c.distance = 2.0;
  Camera cam = build(c, image, b);
  double az = 30 * kPi / 180, el = 25 * kPi / 180;
  expectNear(cam.eye(), glm::dvec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)),
             1e-12);
  EXPECT_GT(cam.up().z, 0);
}

TEST(CameraOrbit, StraightUpOrDownIsTheLimitOfNearlySo) {
  const Bounds b = makeBounds({-1, -1, -1}, {1, 1, 1});
  ImageDesc image;
  for (double el : {90.0, -90.0}) {
    CameraDesc c;
    c.azimuth = 30;
    c.elevation = el;
    Camera exact = build(c, image, b);
    c.elevation = el > 0 ? 89.999 : -89.999;
    Camera near = build(c, image, b);
    expectNear(exact.up(), near.up(), 1e-4);
    expectNear(exact.right(), near.right(), 1e-4);
    EXPECT_FALSE(std::isnan(exact.up().x));
  }
  // Looking down: the image's up points from the eye's azimuth towards the target.
  CameraDesc c;
  c.azimuth = 0;
  c.elevation = 90;
  expectNear(build(c, image, b).up(), {-1, 0, 0}, 1e-12);
}

TEST(CameraOrbit, AnotherUpAxis) {
  // y up: azimuth 0 is still on the +x side; a right-handed turn about +y goes to -z.
  const Bounds b = makeBounds({-1, -1, -1}, {1, 1, 1});
  ImageDesc image;
  CameraDesc c;
  c.up = {0, 1, 0};
  c.elevation = 0;
  c.distance = 2.0;
  c.azimuth = 0;
  expectNear(build(c, image, b).eye(), {1, 0, 0}, 1e-12);
  c.azimuth = 90;
  expectNear(build(c, image, b).eye(), {0, 0, -1}, 1e-12);
  c.elevation = 90;
  expectNear(build(c, image, b).eye(), {0, 1, 0}, 1e-12);
  // Up along x: azimuth 0 is on the +y side.
  c.up = {1, 0, 0};
  c.azimuth = 0;
  c.elevation = 0;
  expectNear(build(c, image, b).eye(), {0, 1, 0}, 1e-12);
}

TEST(CameraLookAt, PositionAndTargetInDataCoordinates) {
  const Bounds b = makeBounds({10, 10, 10}, {14, 12, 11});  // centre (12, 11, 10.5), scale 0.25
  ImageDesc image;
  image.width = 320;
  image.height = 240;
  CameraDesc c;
  c.position = glm::dvec3(20, 11, 10.5);
  Camera cam = build(c, image, b);
  expectNear(cam.eye(), {2, 0, 0}, 1e-12);
  expectNear(cam.forward(), {-1, 0, 0}, 1e-12);  // towards the centre of the bounds
  EXPECT_NEAR(cam.pixelSize(2.0), 2 * std::tan(15 * kPi / 180) * 2 / 240, 1e-12);
  c.target = glm::dvec3(12, 15, 10.5);
  cam = build(c, image, b);
  expectNear(cam.forward(), glm::normalize(glm::dvec3(-2, 1, 0)), 1e-12);
  glm::dvec3 p = cam.project(toUnit(b, *c.target));
  EXPECT_NEAR(p.x, 160, 1e-9);
  EXPECT_NEAR(p.y, 120, 1e-9);
  // An eye at the default target has no view direction.
  CameraDesc bad;
  bad.position = glm::dvec3(12, 11, 10.5);
  EXPECT_THROW(build(bad, image, b), InputError);
}

TEST(CameraLookAt, FromAParsedScene) {
  SceneDesc s = parseSceneText(R"({"camera": {"projection": "orthographic", "position": [0, 0, 10],
                                   "target": [0, 0, 0], "ortho_height": 4},
                                   "image": {"width": 100, "height": 50}})",
                               "scene.json");
  const Bounds b = makeBounds({-1, -1, -1}, {1, 1, 1});
  Camera cam = makeCamera(s.camera, s.image, b.lo, b.hi, b.center, b.scale);
  EXPECT_EQ(cam.projection(), Projection::Orthographic);
  expectNear(cam.eye(), {0, 0, 5}, 1e-12);
  expectNear(cam.up(), {0, 1, 0}, 1e-12);  // straight down: +y up
  EXPECT_NEAR(cam.pixelSize(1) * 50, 2.0, 1e-12);
  EXPECT_EQ(cam.width(), 100);
}

}  // namespace
}  // namespace photic
