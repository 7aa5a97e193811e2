#pragma once
// Pinhole (perspective) and orthographic cameras, in the coordinates the rays are traced
// in (photic traces in the mesh's unit-cube coordinates). Pixel (x, y) has its centre at
// (x + 0.5, y + 0.5); y = 0 is the top row of the image.
#include <glm/glm.hpp>

namespace photic {

enum class Projection { Perspective, Orthographic };

struct Ray {
  glm::vec3 origin;
  glm::vec3 direction;  // unit length
};

class Camera {
 public:
  Camera() = default;
  // fovY: vertical field of view in degrees (perspective); orthoHeight: the height of the
  // view in world units (orthographic). When up is (nearly) parallel to the view direction,
  // the first of +y, +z, +x that is least parallel to it is used instead.
  Camera(Projection projection, const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up, double fovY,
         double orthoHeight, int width, int height);

  // The ray through continuous image coordinates (px, py): the centre of pixel (x, y) is
  // ray(x + 0.5, y + 0.5); (0, 0) is the top-left corner of the image.
  Ray ray(double px, double py) const;
  // ray() in its parts, for loops over pixels whose columns and rows repeat (the packet
  // walk's tiles): ray(px, py) is rayAt(columnFactor(px), rowFactor(py)), bit for bit, the
  // factors that scale right() and up() (two of ray()'s four divisions, and a third, the
  // aspect, once per column).
  double columnFactor(double px) const;
  double rowFactor(double py) const;
  Ray rayAt(double column, double row) const;
  // Object-space size of one pixel at distance `distance` from the eye along the view axis
  // (perspective: 2 tan(fov/2) distance / height; orthographic: orthoHeight / height).
  double pixelSize(double distance) const;

  // The continuous pixel coordinates (x, y) of point p, and its depth along forward()
  // (a perspective camera sees p only when the depth is > 0).
  glm::dvec3 project(const glm::dvec3& p) const;

  Projection projection() const { return projection_; }
  glm::dvec3 eye() const { return eye_; }
  glm::dvec3 forward() const { return forward_; }
  // The image's right and up directions (unit, orthogonal to forward).
  glm::dvec3 right() const { return right_; }
  glm::dvec3 up() const { return up_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  Projection projection_ = Projection::Perspective;
  glm::dvec3 eye_{0.0, 0.0, 3.0}, forward_{0.0, 0.0, -1.0}, right_{1.0, 0.0, 0.0}, up_{0.0, 1.0, 0.0};
  double tanHalf_ = 0.268, orthoHeight_ = 1.0;
  int width_ = 1, height_ = 1;
};

}  // namespace photic
