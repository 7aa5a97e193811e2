// CGAL translation unit: isotropic remeshing, angle smoothing and tangential relaxation
// (Polygon_mesh_processing) on a Surface_mesh copy of a TriangleMesh, and the closest points
// of the result on the input (AABB tree of the input's triangles).
#include "mesh/build/cgal_surface_processing.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/angle_and_area_smoothing.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Polygon_mesh_processing/tangential_relaxation.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <iterator>
#include <set>

#include "core/error.h"
#include "core/timer.h"

namespace photic {

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Triangles = std::vector<Kernel::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using FacePair = std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>;

// The pairs of faces of m that intersect, each as (smaller, larger).
std::vector<FacePair> intersectingPairs(const SurfaceMesh& m) {
  std::vector<FacePair> pairs;
  CGAL::Polygon_mesh_processing::self_intersections(faces(m), m, std::back_inserter(pairs));
  for (FacePair& p : pairs)
    if (p.second < p.first) std::swap(p.first, p.second);
  return pairs;
}

glm::dvec3 toGlm(const Point& p) { return {p.x(), p.y(), p.z()}; }

// Barycentric weights of p (on or near triangle abc) in it, clamped to the triangle. A
// triangle too thin for the 2x2 system: the closest point of its longest edge instead.
glm::dvec3 barycentricWeights(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 e0 = b - a, e1 = c - a, d = p - a;
  const double d00 = glm::dot(e0, e0), d01 = glm::dot(e0, e1), d11 = glm::dot(e1, e1);
  const double det = d00 * d11 - d01 * d01;
  if (det > 1e-12 * d00 * d11) {
    const double d20 = glm::dot(d, e0), d21 = glm::dot(d, e1);
    glm::dvec3 w;
    w.y = (d11 * d20 - d01 * d21) / det;
    w.z = (d00 * d21 - d01 * d20) / det;
    w.x = 1.0 - w.y - w.z;
    w = glm::max(w, glm::dvec3(0.0));
    return w / (w.x + w.y + w.z);
  }
  const glm::dvec3 corner[3] = {a, b, c};
  int longest = 0;  // the edge from corner k to corner k + 1
  double length2 = -1;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 e = corner[(k + 1) % 3] - corner[k];
    if (glm::dot(e, e) > length2) length2 = glm::dot(e, e), longest = k;
  }
  glm::dvec3 w(0.0);
  const glm::dvec3 u = corner[longest], e = corner[(longest + 1) % 3] - u;
  const double t = length2 > 0 ? std::clamp(glm::dot(p - u, e) / length2, 0.0, 1.0) : 0.0;
  w[longest] = 1.0 - t;
  w[(longest + 1) % 3] = t;
  return w;
}

}  // namespace

ProcessedSurface processSurface(const TriangleMesh& input, const SurfaceProcessing& options, const std::string& name) {
  if (input.triangles.empty()) throw InputError::inFile(name, "cannot remesh or smooth an empty surface");
  SurfaceMesh m;
  for (const glm::dvec3& p : input.positions) m.add_vertex(Point(p.x, p.y, p.z));
  Triangles triangles;
  triangles.reserve(input.triangles.size());
  for (size_t t = 0; t < input.triangles.size(); ++t) {
    const glm::uvec3& f = input.triangles[t];
    using V = SurfaceMesh::Vertex_index;
    if (m.add_face(V(f.x), V(f.y), V(f.z)) == SurfaceMesh::null_face())
      throw InputError::inFile(name, "cannot remesh or smooth a non-manifold surface: triangle " + std::to_string(t) +
                                         " makes an edge of three triangles or a vertex where two sheets touch (an "
                                         "isovalue equal to vertex values can make those: move it slightly)");
    triangles.emplace_back(m.point(V(f.x)), m.point(V(f.y)), m.point(V(f.z)));
  }
  // Marching tets leaves no vertex unused; other inputs might.
  for (SurfaceMesh::Vertex_index v : m.vertices())
    if (m.is_isolated(v)) m.remove_vertex(v);
  m.collect_garbage();
  Tree tree(triangles.cbegin(), triangles.cend());
  tree.accelerate_distance_queries();

  ProcessedSurface out;
  auto checked = [&out](const SurfaceMesh& mesh) {
    Timer timer;
    std::vector<FacePair> pairs = intersectingPairs(mesh);
    out.checkSeconds += timer.seconds();
    return pairs;
  };
  out.inputSelfIntersections = checked(m).size();
  Timer timer;
  if (options.remeshEdgeLength > 0) {
    // Boundary edges count as constrained: split, never collapsed, flipped or moved.
    PMP::isotropic_remeshing(
        faces(m), options.remeshEdgeLength, m,
        CGAL::parameters::number_of_iterations(options.remeshIterations).collapse_constraints(false));
    m.collect_garbage();
    out.remeshSeconds = timer.seconds();
  }
  if (options.smoothIterations > 0) {
    // The smoother's angles are undefined on triangles without area; CGAL's repair collapses
    // or flips them away (the input's may have some, remeshing leaves none).
    for (SurfaceMesh::Face_index f : m.faces()) out.degenerateRemoved += PMP::is_degenerate_triangle_face(f, m);
    if (out.degenerateRemoved) {
      PMP::remove_degenerate_faces(m);
      m.collect_garbage();
    }
  }

  // Every vertex onto its closest point of the input, and where that is (vertex indices are
  // compact after collect_garbage). The positions are the blends the origins name, so what
  // is checked for intersections below is exactly what is returned.
  std::vector<SurfacePoint> origins(m.number_of_vertices());
  auto project = [&](SurfaceMesh::Vertex_index v) {
    const auto [q, it] = tree.closest_point_and_primitive(m.point(v));
    const uint32_t t = uint32_t(it - triangles.cbegin());
    const glm::uvec3& f = input.triangles[t];
    const glm::dvec3 a = input.positions[f.x], b = input.positions[f.y], c = input.positions[f.z];
    const SurfacePoint sp{t, barycentricWeights(toGlm(q), a, b, c)};
    const glm::dvec3 p = a * sp.weights.x + b * sp.weights.y + c * sp.weights.z;
    m.point(v) = Point(p.x, p.y, p.z);
    origins[size_t(v)] = sp;
  };
  timer.reset();
  for (SurfaceMesh::Vertex_index v : m.vertices()) project(v);
  out.projectSeconds = timer.seconds();

  if (options.smoothIterations > 0) {
    // One iteration at a time, each projected onto the input (not onto the previous
    // iterate, so nothing drifts). Where a move makes the surface intersect itself where it
    // did not before (angle smoothing can fold marching tets' slivers over), the vertices of
    // those triangles go back to where they were, until no new intersection is left; when
    // that takes too many rounds, the whole iteration is undone and the smoothing stops.
    const std::vector<FacePair> before = checked(m);
    const std::set<FacePair> allowed(before.begin(), before.end());
    std::vector<Point> savedPoints;
    std::vector<SurfacePoint> savedOrigins;
    for (unsigned i = 0; i < options.smoothIterations && !out.smoothStopped; ++i) {
      timer.reset();
      savedPoints.assign(m.points().begin(), m.points().end());
      savedOrigins = origins;
      if (options.smoothMethod == SmoothMethod::Angle)
        PMP::angle_and_area_smoothing(faces(m), m,
                                      CGAL::parameters::number_of_iterations(1)
                                          .use_angle_smoothing(true)
                                          .use_area_smoothing(false)
                                          .use_safety_constraints(true)
                                          .do_project(false));
      else
        PMP::tangential_relaxation(vertices(m), m, CGAL::parameters::number_of_iterations(1));
      for (SurfaceMesh::Vertex_index v : m.vertices()) project(v);
      out.smoothSeconds += timer.seconds();
      std::vector<uint8_t> heldBack(m.number_of_vertices(), 0);
      for (int round = 0;; ++round) {
        std::vector<FacePair> pairs = checked(m);
        pairs.erase(std::remove_if(pairs.begin(), pairs.end(), [&](const FacePair& p) { return allowed.count(p) > 0; }),
                    pairs.end());
        if (pairs.empty()) break;
        if (round == 8) {
          std::copy(savedPoints.begin(), savedPoints.end(), m.points().begin());
          origins = savedOrigins;
          out.smoothStopped = true;
          break;
        }
        for (const auto& [f, g] : pairs)
          for (SurfaceMesh::Face_index h : {f, g})
            for (SurfaceMesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(h), m)) {
              m.point(v) = savedPoints[size_t(v)];
              origins[size_t(v)] = savedOrigins[size_t(v)];
              heldBack[size_t(v)] = 1;
            }
      }
      if (out.smoothStopped) break;
      ++out.smoothIterationsDone;
      for (uint8_t held : heldBack) out.heldBackVertices += held;
    }
  }

  // Marching tets' surfaces of a valid tet mesh are free of self-intersections (one planar
  // piece per tet); new ones come from remeshing (smoothing undoes its own).
  out.selfIntersections = checked(m).size();
  out.surface.positions.reserve(m.number_of_vertices());
  for (SurfaceMesh::Vertex_index v : m.vertices()) out.surface.positions.push_back(toGlm(m.point(v)));
  out.origins = std::move(origins);
  out.surface.triangles.reserve(m.number_of_faces());
  for (SurfaceMesh::Face_index f : m.faces()) {
    glm::uvec3 tri;
    int k = 0;
    for (SurfaceMesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m)) tri[k++] = uint32_t(v);
    out.surface.triangles.push_back(tri);
  }
  return out;
}

}  // namespace photic
