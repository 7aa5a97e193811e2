#include "core/camera.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace photic {

namespace {

// A replacement for an up vector parallel to the view: the candidate least parallel to
// forward, ties to the earlier one, so that a straight-down view of a z-up scene has +y up.
glm::dvec3 fallbackUp(const glm::dvec3& forward) {
  const glm::dvec3 candidates[3] = {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}};
  glm::dvec3 best = candidates[0];
  double bestDot = 2.0;
  for (const glm::dvec3& c : candidates) {
    double d = std::abs(glm::dot(c, forward));
    if (d < bestDot - 1e-12) {
      best = c;
      bestDot = d;
    }
  }
  return best;
}

}  // namespace

Camera::Camera(Projection projection, const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
               double fovY, double orthoHeight, int width, int height)
    : projection_(projection), eye_(eye), width_(width), height_(height) {
  if (width < 1 || height < 1)
    throw Error("Camera: image size " + std::to_string(width) + "x" + std::to_string(height) + " is empty");
  if (projection == Projection::Perspective && !(fovY > 0.0 && fovY < 180.0))
    throw Error("Camera: field of view " + std::to_string(fovY) + " is not in (0, 180) degrees");
  if (projection == Projection::Orthographic && !(orthoHeight > 0.0 && std::isfinite(orthoHeight)))
    throw Error("Camera: orthographic view height " + std::to_string(orthoHeight) + " is not positive");
  glm::dvec3 view = target - eye;
  double length = glm::length(view);
  if (!(length > 0.0) || !std::isfinite(length))
    throw InputError("camera: the eye is at the target point, so there is no view direction");
  forward_ = view / length;
  glm::dvec3 u = glm::length(up) > 0.0 ? glm::normalize(up) : glm::dvec3(0, 0, 1);
  if (glm::length(glm::cross(forward_, u)) < 1e-6) u = fallbackUp(forward_);
  right_ = glm::normalize(glm::cross(forward_, u));
  up_ = glm::cross(right_, forward_);
  tanHalf_ = std::tan(glm::radians(fovY) * 0.5);
  orthoHeight_ = orthoHeight;
}

Ray Camera::ray(double px, double py) const { return rayAt(columnFactor(px), rowFactor(py)); }

double Camera::columnFactor(double px) const {
  const double aspect = double(width_) / double(height_);
  const double sx = 2.0 * px / width_ - 1.0;  // -1 left .. +1 right
  return sx * (projection_ == Projection::Orthographic ? 0.5 * orthoHeight_ : tanHalf_) * aspect;
}

double Camera::rowFactor(double py) const {
  const double sy = 1.0 - 2.0 * py / height_;  // +1 top .. -1 bottom
  return sy * (projection_ == Projection::Orthographic ? 0.5 * orthoHeight_ : tanHalf_);
}

Ray Camera::rayAt(double column, double row) const {
  if (projection_ == Projection::Orthographic) {
    const glm::dvec3 origin = eye_ + column * right_ + row * up_;
    return Ray{glm::vec3(origin), glm::vec3(forward_)};
  }
  const glm::dvec3 d = forward_ + column * right_ + row * up_;
  return Ray{glm::vec3(eye_), glm::vec3(glm::normalize(d))};
}

double Camera::pixelSize(double distance) const {
  if (projection_ == Projection::Orthographic) return orthoHeight_ / height_;
  return 2.0 * tanHalf_ * distance / height_;
}

glm::dvec3 Camera::project(const glm::dvec3& p) const {
  const double aspect = double(width_) / double(height_);
  const glm::dvec3 v = p - eye_;
  const double depth = glm::dot(v, forward_);
  double sx, sy;
  if (projection_ == Projection::Orthographic) {
    const double halfH = 0.5 * orthoHeight_;
    sx = glm::dot(v, right_) / (halfH * aspect);
    sy = glm::dot(v, up_) / halfH;
  } else {
    sx = glm::dot(v, right_) / (depth * tanHalf_ * aspect);
    sy = glm::dot(v, up_) / (depth * tanHalf_);
  }
  return {(sx + 1.0) * 0.5 * width_, (1.0 - sy) * 0.5 * height_, depth};
}

}  // namespace photic
