#include "core/scene_camera.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace photic {

Camera makeCamera(const CameraDesc& desc, const ImageDesc& image, const glm::dvec3& dataMin,
                  const glm::dvec3& dataMax, const glm::dvec3& center, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw Error("makeCamera: normalisation scale must be positive");
  auto toUnit = [&](const glm::dvec3& p) { return (p - center) * scale; };
  const glm::dvec3 lo = toUnit(dataMin), hi = toUnit(dataMax);
  const glm::dvec3 boundsCentre = 0.5 * (lo + hi);
  double radius = 0.5 * glm::length(hi - lo);
  if (!(radius > 0.0)) radius = 0.5;  // a single point: frame a unit cube around it
  const glm::dvec3 target = desc.target ? toUnit(*desc.target) : boundsCentre;
  // A sphere around target that holds the bounds' bounding sphere.
  const double sphereRadius = radius + glm::length(target - boundsCentre);
  const double fitRadius = sphereRadius * desc.fitMargin;

  const double aspect = double(image.width) / double(image.height);
  const double halfV = glm::radians(desc.fov) * 0.5;
  // A tall image is limited by its horizontal view.
  const double halfNarrow = aspect < 1.0 ? std::atan(aspect * std::tan(halfV)) : halfV;
  const double fitDistance = fitRadius / std::sin(halfNarrow);
  const double orthoHeight =
      desc.orthoHeight ? *desc.orthoHeight * scale : 2.0 * fitRadius / std::min(1.0, aspect);

  if (desc.position)
    return Camera(desc.projection, toUnit(*desc.position), target, desc.up, desc.fov, orthoHeight,
                  image.width, image.height);

  const glm::dvec3 u = glm::length(desc.up) > 0.0 ? glm::normalize(desc.up) : glm::dvec3(0, 0, 1);
  glm::dvec3 e1 = glm::dvec3(1, 0, 0) - u.x * u;
  if (glm::length(e1) < 1e-6) e1 = glm::dvec3(0, 1, 0) - u.y * u;
  e1 = glm::normalize(e1);
  const glm::dvec3 e2 = glm::cross(u, e1);
  const double az = glm::radians(desc.azimuth), el = glm::radians(desc.elevation);
  const glm::dvec3 outward = std::cos(el) * (std::cos(az) * e1 + std::sin(az) * e2) + std::sin(el) * u;
  double distance;
  if (desc.distance)
    distance = *desc.distance * scale;
  else if (desc.projection == Projection::Perspective)
    distance = fitDistance;
  else
    distance = std::max(fitDistance, 2.0 * sphereRadius);  // as perspective, but the data in front
  const glm::dvec3 eye = target + distance * outward;
  const glm::dvec3 right = -std::sin(az) * e1 + std::cos(az) * e2;
  const glm::dvec3 screenUp = glm::cross(right, -outward);
  return Camera(desc.projection, eye, target, screenUp, desc.fov, orthoHeight, image.width, image.height);
}

}  // namespace photic
