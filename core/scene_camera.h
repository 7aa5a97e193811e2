#pragma once
// The camera of a scene, built in the unit-cube coordinates photic traces in. core knows
// nothing of meshes: the caller passes the data's bounds and its normalisation
// p_unit = (p_data - center) * scale (TetMesh::normalization).
//
// Look-at when camera.position is set: the eye at position, looking at target (default:
// the centre of the bounds). Otherwise an orbit around target, with u = normalize(up):
//   e1 = +x projected into the plane perpendicular to u (+y when u is along x), normalised;
//   e2 = u x e1;
//   eye = target + distance (cos(el) cos(az) e1 + cos(el) sin(az) e2 + sin(el) u),
// so azimuth 0 looks from +x towards the target, azimuth 90 from +y (z up: a right-handed
// turn about up, counter-clockwise seen from above), elevation 90 from straight above.
// The image's right vector is -sin(az) e1 + cos(az) e2 at every elevation, so even a view
// straight along up has a definite orientation (the continuous limit).
//
// Fit (no distance / ortho_height given): S is the radius of the bounds' bounding sphere
// grown by the distance from its centre to target (a sphere around target that holds the
// data), R = S * fit_margin. A sphere of radius R fills the narrower of the vertical and
// horizontal views: perspective distance R / sin(half angle); orthographic height 2R
// (divided by the aspect when the image is taller than wide). An orthographic orbit camera
// without a distance sits where the perspective one would, but at least 2S from target,
// so that all the data is in front of its eye plane.
#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/scene.h"

namespace photic {

// InputError when the eye falls on the target (camera.position at the default target).
Camera makeCamera(const CameraDesc& camera, const ImageDesc& image, const glm::dvec3& dataMin,
                  const glm::dvec3& dataMax, const glm::dvec3& center, double scale);

}  // namespace photic
