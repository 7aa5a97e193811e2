// CGAL translation unit: self-intersections (Polygon_mesh_processing) and signed distance
// (AABB tree + Side_of_triangle_mesh) on a Surface_mesh copy of the TriangleMesh.
#include "mesh/build/cgal_surface.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace photic {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using Inside = CGAL::Side_of_triangle_mesh<SurfaceMesh, Kernel, CGAL::Default, Tree>;

// Face i of the result is triangle i of the surface. A halfedge structure cannot hold a
// vertex where two sheets touch (closed edges do not exclude it): refused, naming it.
SurfaceMesh toSurfaceMesh(const TriangleMesh& s, const std::string& name) {
  SurfaceMesh m;
  for (const glm::dvec3& p : s.positions) m.add_vertex(Point(p.x, p.y, p.z));
  for (size_t t = 0; t < s.triangles.size(); ++t) {
    const glm::uvec3& f = s.triangles[t];
    using V = SurfaceMesh::Vertex_index;
    if (m.add_face(V(f.x), V(f.y), V(f.z)) == SurfaceMesh::null_face())
      throw InputError::inFile(name, "non-manifold surface: triangle " + std::to_string(t) +
                                         " meets the others at a vertex where two sheets touch");
  }
  return m;
}

}  // namespace

std::vector<std::pair<uint32_t, uint32_t>> selfIntersections(const TriangleMesh& surface, const std::string& name) {
  SurfaceMesh m = toSurfaceMesh(surface, name);
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(faces(m), m, std::back_inserter(pairs));
  std::vector<std::pair<uint32_t, uint32_t>> out;
  out.reserve(pairs.size());
  for (const auto& [a, b] : pairs) out.emplace_back(std::min(uint32_t(a), uint32_t(b)), std::max(uint32_t(a), uint32_t(b)));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<double> signedDistance(const TriangleMesh& surface, const std::vector<double>& xyz) {
  SurfaceMesh m = toSurfaceMesh(surface, "the surface");
  Tree tree(faces(m).first, faces(m).second, m);
  tree.accelerate_distance_queries();
  Inside inside(tree);
  std::vector<double> d(xyz.size() / 3);
  for (size_t i = 0; i < d.size(); ++i) {
    Point p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    CGAL::Bounded_side side = inside(p);
    double dist = side == CGAL::ON_BOUNDARY ? 0.0 : std::sqrt(CGAL::to_double(tree.squared_distance(p)));
    d[i] = side == CGAL::ON_BOUNDED_SIDE ? -dist : dist;
  }
  return d;
}

}  // namespace photic
