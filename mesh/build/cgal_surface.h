#pragma once
// CGAL on triangle surfaces, behind plain data (no CGAL type leaves cgal_surface.cpp).
// The surface must have passed prepareClosedSurface (closed, consistently oriented).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace photic {

// Pairs (i, j), i < j, of triangles that intersect other than along an edge or at a corner
// they share; sorted. Empty for a surface without self-intersections. InputError naming
// `name` for a vertex where two sheets of the surface touch.
std::vector<std::pair<uint32_t, uint32_t>> selfIntersections(const TriangleMesh& surface, const std::string& name);

// Signed distance from each point (xyz: 3 doubles per point) to the surface: the distance to
// the nearest triangle (AABB tree), negative inside the enclosed volume (ray-parity inside
// test), 0 on the surface. One value per point.
std::vector<double> signedDistance(const TriangleMesh& surface, const std::vector<double>& xyz);

}  // namespace photic
