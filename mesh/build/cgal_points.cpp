// CGAL translation unit: the 3D Delaunay triangulation of a point set (exact predicates).
#include "mesh/build/cgal_points.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <array>
#include <map>

#include "core/error.h"

namespace photic {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<uint32_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<Vb>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

}  // namespace

DelaunayTets delaunayTets(const std::vector<double>& xyz, const std::string& name) {
  const size_t n = xyz.size() / 3;
  DelaunayTets out;
  out.duplicateOf.resize(n);
  // Duplicates resolved here, so that which copy survives does not depend on CGAL's order.
  std::map<std::array<double, 3>, uint32_t> first;
  std::vector<std::pair<Kernel::Point_3, uint32_t>> points;
  points.reserve(n);
  for (uint32_t i = 0; i < n; ++i) {
    auto [it, added] = first.try_emplace(std::array<double, 3>{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, i);
    out.duplicateOf[i] = it->second;
    if (added) points.emplace_back(Kernel::Point_3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), i);
    else ++out.duplicates;
  }
  Delaunay dt(points.begin(), points.end());  // spatially sorted insertion: deterministic
  if (dt.dimension() < 3)
    throw InputError::inFile(name, "the " + std::to_string(points.size()) + " distinct samples are " +
                     (dt.dimension() <= 0 ? "fewer than 2" : dt.dimension() == 1 ? "collinear" : "coplanar") +
                     ": no tetrahedron");
  out.tets.reserve(4 * dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
    for (int i = 0; i < 4; ++i) out.tets.push_back(c->vertex(i)->info());
  return out;
}

}  // namespace photic
