#pragma once
// Lines on a surface drawn through a camera: a line image (a mask of the renderer's size)
// and an SVG, with the parts hidden by the surface removed.
//
// Visibility: a point p of a line is visible when the ray from the eye towards p (for an
// orthographic camera, along the view direction from the eye plane) reaches no triangle of
// the surface before |p - eye| - tolerance, with tolerance = depthTolerance pixels at p's
// depth (Camera::pixelSize). The lines lie on the surface itself, so a small tolerance keeps
// them visible while the far side of the surface hides them. Embree, robust mode.
//
// Everything is in the camera's coordinates (photic's unit cube). Rasterisation: every
// segment is sampled every half pixel in the image (the 3-D point is interpolated, then
// projected, so perspective is exact); the pixel holding a visible sample is set. Wider
// lines (width w > 1) set every pixel within (w - 1) / 2 of such a pixel.
#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "mesh/surface_pel.h"
#include "mesh/tet_mesh.h"
#include "mesh/triangle_mesh.h"

namespace photic {

class SurfaceOcclusion {
 public:
  // surface in the camera's coordinates.
  explicit SurfaceOcclusion(const TriangleMesh& surface);
  ~SurfaceOcclusion();
  SurfaceOcclusion(const SurfaceOcclusion&) = delete;
  SurfaceOcclusion& operator=(const SurfaceOcclusion&) = delete;

  bool visible(const Camera& camera, const glm::dvec3& p, double depthTolerancePixels) const;

 private:
  struct Impl;
  Impl* impl_;
};

struct LineDrawOptions {
  double depthTolerance = 1.0;  // pixels, see above
  double width = 1.0;           // line width in pixels (line image and SVG stroke)
};

// The mask (camera.width() * camera.height(), row 0 at the top, 1 = line). occlusion may be
// null: nothing is hidden.
std::vector<uint8_t> rasterizeLines(const std::vector<Polyline>& lines, const Camera& camera,
                                    const SurfaceOcclusion* occlusion, const LineDrawOptions& options = {});

// An SVG of the camera's image size (pixel coordinates, y down, white background): one
// <polyline> per run of visible line vertices, black, options.width pixels wide.
std::string linesToSvg(const std::vector<Polyline>& lines, const Camera& camera, const SurfaceOcclusion* occlusion,
                       const LineDrawOptions& options = {});

// The whole object-space check in one call, for tests that score ray-cast lines: the
// isosurface iso of field (marching tetrahedra, gradient normals), its PELs with the light
// at the camera's eye (options.light is replaced), and their line image through the camera
// with hidden parts removed. camera: in the mesh's unit-cube coordinates, as the renderer's.
std::vector<uint8_t> objectSpaceLineImage(const TetMesh& mesh, int field, const FieldGradients& gradients, float iso,
                                          const Camera& camera, SurfacePelOptions options = {},
                                          const LineDrawOptions& draw = {});

}  // namespace photic
