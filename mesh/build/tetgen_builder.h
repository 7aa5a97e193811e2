#pragma once
// TetGen behind plain data: the constrained Delaunay tet mesh of a closed triangle surface,
// with TetGen's quality bound (-q), maximum volume (-a) and an optional region of finer
// cells. No TetGen type leaves tetgen_builder.cpp.
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "mesh/raw_mesh.h"
#include "mesh/triangle_mesh.h"

namespace photic {

// A box (lo, hi) or a sphere (center, radius) inside which no tet may exceed maxVolume.
// A tet belongs to the region when its centroid does.
struct RefineRegion {
  bool sphere = false;
  glm::dvec3 lo{0.0}, hi{0.0};
  glm::dvec3 center{0.0};
  double radius = 0;
  double maxVolume = 0;  // data units^3, > 0
  bool contains(const glm::dvec3& p) const;
};

struct TetgenOptions {
  double radiusEdgeRatio = 1.5;  // -q bound on circumradius / shortest edge; 0 = no quality refinement
  double maxVolume = 0;          // -a bound for every tet (data units^3); 0 = none
  std::optional<RefineRegion> refine;
};

// surface: closed and oriented (prepareClosedSurface). name names it in errors. Returns the
// mesh's positions (the surface's vertices first, in order, then TetGen's Steiner points)
// and positively oriented tets, no fields; notes record TetGen's switches. InputError with
// TetGen's diagnosis when it refuses the input (self-intersections, tiny features), Error
// for its internal failures.
RawMesh tetrahedralizeSurface(const TriangleMesh& surface, const std::string& name, const TetgenOptions& options);

}  // namespace photic
