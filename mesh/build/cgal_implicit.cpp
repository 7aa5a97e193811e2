// CGAL translation unit: Mesh_3 on a labelled implicit domain. The heaviest header set in
// photic; nothing outside this file includes it.
#include "mesh/build/cgal_implicit.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Random.h>
#include <CGAL/make_mesh_3.h>

#include <algorithm>
#include <map>

#include "core/error.h"

namespace photic {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Domain = CGAL::Labeled_mesh_domain_3<Kernel>;
// Sequential on purpose: the parallel mesher's result depends on thread timing.
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

}  // namespace

RawMesh meshImplicit(const ScalarFunction& f, const ImplicitOptions& o) {
  const glm::dvec3 lo = o.lo, hi = o.hi, mid = (lo + hi) * 0.5, half = (hi - lo) * 0.5;
  // Negative inside: below the level and inside the box (max of the two = intersection).
  auto inside = [&f, level = o.level, mid, half](const Kernel::Point_3& p) {
    glm::dvec3 q(p.x(), p.y(), p.z());
    glm::dvec3 d = glm::abs(q - mid) - half;
    return std::max(f(q) - level, std::max(d.x, std::max(d.y, d.z)));
  };
  // Mesh_3 looks for its first surface points by shooting random rays and never stops when
  // there is no surface: refuse a domain that no sample of a 32^3 lattice of the box hits.
  constexpr int kLattice = 32;
  bool hit = false;
  for (int k = 0; k < kLattice && !hit; ++k)
    for (int j = 0; j < kLattice && !hit; ++j)
      for (int i = 0; i < kLattice && !hit; ++i) {
        glm::dvec3 t = (glm::dvec3(i, j, k) + 0.5) / double(kLattice);
        glm::dvec3 q = lo + t * (hi - lo);
        hit = inside(Kernel::Point_3(q.x, q.y, q.z)) < 0;
      }
  if (!hit)
    throw InputError("implicit: the domain f < " + std::to_string(o.level) +
                     " is empty in the box (no sample of a 32^3 lattice lies in it): raise the level or move the box");
  CGAL::Random random(o.seed);
  CGAL::get_default_random() = CGAL::Random(o.seed);
  glm::dvec3 margin = half * 0.05;
  Kernel::Iso_cuboid_3 bounds(Kernel::Point_3(lo.x - margin.x, lo.y - margin.y, lo.z - margin.z),
                              Kernel::Point_3(hi.x + margin.x, hi.y + margin.y, hi.z + margin.z));
  namespace params = CGAL::parameters;
  // CGAL 5.5's Mesh_3 still takes Boost.Parameter keywords (name = value).
  Domain domain = Domain::create_implicit_mesh_domain(inside, bounds, params::relative_error_bound = 1e-6,
                                                      params::p_rng = &random);
  Criteria criteria(params::facet_angle = o.facetAngle, params::facet_size = o.facetSize,
                    params::facet_distance = o.facetDistance, params::cell_radius_edge_ratio = o.cellRadiusEdge,
                    params::cell_size = o.cellSize);
  // Exudation removes most slivers (84 of 9,076 tets -> 3 of 8,683 on the default torus, for
  // about 5x the time); perturbation would add more time for little more. Without a time
  // limit of its own, make_mesh_3 gives exudation as long as the refinement took, and the
  // result would depend on the machine's speed and load; time_limit 0 is none.
  C3t3 c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_perturb(),
                                      params::exude(params::time_limit = 0), params::manifold());

  RawMesh raw;
  std::map<Tr::Vertex_handle, uint32_t> index;
  const Tr& tr = c3t3.triangulation();
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
    for (int i = 0; i < 4; ++i) {
      auto [it, added] = index.try_emplace(c->vertex(i), uint32_t(index.size()));
      if (added) {
        const Kernel::Point_3& p = tr.point(c, i).point();
        raw.positions.insert(raw.positions.end(), {p.x(), p.y(), p.z()});
      }
      raw.tets.push_back(it->second);
    }
  }
  if (raw.tets.empty())
    throw InputError("implicit: the domain f < " + std::to_string(o.level) +
                     " is empty inside the box (or thinner than the criteria resolve)");
  return raw;
}

}  // namespace photic
