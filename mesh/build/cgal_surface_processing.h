#pragma once
// Remeshing and smoothing of a triangle surface (an extracted isosurface) with CGAL's Polygon
// Mesh Processing, behind plain data: no CGAL type leaves cgal_surface_processing.cpp.
//
// The surface stays on itself: remeshing projects its vertices onto the input surface, every
// smoothing iteration moves them to their closest points on the input (an AABB tree), and
// at the end every output vertex is told where on the input it is (SurfacePoint), so that
// what was interpolated on the input (the Green-Gauss gradients of marching tetrahedra) can
// be interpolated again at the new vertices (resampleOnInput). The connectivity keeps its
// topology (no operation changes the Euler characteristic or opens a closed surface) and
// its orientation. Boundary edges of an open surface are split but never collapsed, flipped
// or moved: the boundary curve stays the same polyline, refined. Smoothing moves that make
// the surface intersect itself (where it did not before) are undone. Serial and free of
// random choices: the same input gives the same output, bit for bit.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "mesh/triangle_mesh.h"

namespace photic {

enum class SmoothMethod {
  Angle,       // CGAL angle_and_area_smoothing with use_area_smoothing(false) (area smoothing
               // needs Ceres): vertices move to make angles uniform; moves that lower the
               // smallest angle around a vertex are rejected (use_safety_constraints)
  Tangential,  // CGAL tangential_relaxation: each vertex to its neighbours' centroid, within
               // its tangent plane
};

struct SurfaceProcessing {
  // Target edge length of isotropic remeshing (splits, collapses, flips, tangential
  // relaxation, projection), in the positions' units; 0 for no remeshing.
  double remeshEdgeLength = 0;
  unsigned remeshIterations = 3;
  unsigned smoothIterations = 0;  // after the remeshing; 0 for no smoothing
  SmoothMethod smoothMethod = SmoothMethod::Angle;
};

// Where an output vertex lies on the input surface: in triangle `triangle` of the input, at
// barycentric weights (w.x, w.y, w.z) of its corners triangles[triangle].x, .y, .z (each
// >= 0, summing to 1). The vertex's position is exactly that blend of the corners.
struct SurfacePoint {
  uint32_t triangle = 0;
  glm::dvec3 weights{1.0, 0.0, 0.0};
};

struct ProcessedSurface {
  TriangleMesh surface;               // positions and triangles; normals and values empty
  std::vector<SurfacePoint> origins;  // one per output vertex
  uint64_t degenerateRemoved = 0;     // degenerate triangles removed before smoothing
  unsigned smoothIterationsDone = 0;  // fewer than asked when smoothStopped
  bool smoothStopped = false;         // an iteration could not be kept free of self-intersections
  uint64_t heldBackVertices = 0;      // summed over the iterations: moves undone, as they folded the surface
  uint64_t inputSelfIntersections = 0;  // pairs of triangles of the input that intersect
  uint64_t selfIntersections = 0;       // the same of the result
  // Wall-clock seconds: isotropic remeshing; the closest points on the input after it;
  // smoothing (with its projections); the self-intersection tests (before, during, after).
  double remeshSeconds = 0, projectSeconds = 0, smoothSeconds = 0, checkSeconds = 0;
};

// input: a consistently oriented 2-manifold (closed or with boundary), e.g. marching tets'
// output. InputError naming `name` when it is not one (an edge in more than two triangles,
// a vertex where two sheets touch) or has no triangles.
ProcessedSurface processSurface(const TriangleMesh& input, const SurfaceProcessing& options, const std::string& name);

// Per-vertex data of the input (one per input position) interpolated at the output vertices.
template <typename T>
std::vector<T> resampleOnInput(const std::vector<T>& inputValues, const TriangleMesh& input,
                               const std::vector<SurfacePoint>& origins) {
  std::vector<T> out(origins.size());
  for (size_t i = 0; i < origins.size(); ++i) {
    const glm::uvec3& t = input.triangles[origins[i].triangle];
    const glm::dvec3& w = origins[i].weights;
    out[i] = inputValues[t.x] * w.x + inputValues[t.y] * w.y + inputValues[t.z] * w.z;
  }
  return out;
}

}  // namespace photic
