#pragma once
// CGAL Mesh_3 behind plain data: the tet mesh of an implicit domain {p in box : f(p) < level}.
// No CGAL type leaves cgal_implicit.cpp.
#include <cstdint>

#include <glm/glm.hpp>

#include "mesh/build/grid.h"
#include "mesh/raw_mesh.h"

namespace photic {

struct ImplicitOptions {
  glm::dvec3 lo{-1.0}, hi{1.0};  // the domain is clipped to this box (flat faces where it cuts)
  double level = 0;
  // Mesh_3's criteria (data units): facets' minimum angle (degrees), size (radius of their
  // surface Delaunay ball), distance (between facet circumcentre and the surface); cells'
  // circumradius / shortest edge bound and circumradius bound.
  double facetAngle = 25, facetSize = 0.05, facetDistance = 0.004, cellRadiusEdge = 3, cellSize = 0.08;
  uint32_t seed = 1;  // CGAL's random generator, so that the same options give the same mesh
};

// Positions of the vertices of the cells in the complex (3 per vertex, in order of first use)
// and positively oriented tets; no fields. InputError when the domain is empty in the box
// (checked on a 32^3 lattice: a domain thinner than its spacing may be refused too).
RawMesh meshImplicit(const ScalarFunction& f, const ImplicitOptions& options);

}  // namespace photic
