#pragma once
// CGAL Delaunay_triangulation_3 behind plain data: the tets of the convex hull of scattered
// points. No CGAL type leaves cgal_points.cpp.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace photic {

struct DelaunayTets {
  // 4 per tet, indices into the input points, positively oriented.
  std::vector<uint32_t> tets;
  // duplicateOf[i] = the first input point with the same coordinates as point i (i itself
  // when it is the first); duplicates are not vertices of any tet.
  std::vector<uint32_t> duplicateOf;
  size_t duplicates = 0;
};

// xyz: 3 doubles per point. InputError naming `name` when fewer than 4 distinct points or
// all of them coplanar (no tet).
DelaunayTets delaunayTets(const std::vector<double>& xyz, const std::string& name);

}  // namespace photic
