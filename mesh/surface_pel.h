#pragma once
// Object-space photic extremum lines on a triangle mesh (Xie, Tian, Hou et al. 2007,
// "Surface illustration based on photic extremum lines"), with the light of photic's
// renderer: one point light at the eye, I = |n . l|.
//
// Per vertex v (n_v its unit normal, x_v its position):
//   I_v = |n_v . normalize(light - x_v)|;
//   grad f at v, for a per-vertex scalar f: the gradients of f's linear interpolant on the
//     triangles around v, weighted by their areas, averaged, and projected into v's tangent
//     plane (g - (g . n_v) n_v) -- the operator `tangentGradient` below;
//   G = |grad I|, w = grad I / G (0 where G = 0);
//   F = D_w G = grad G . w, S = D_w D_w G = grad F . w (the same operator applied again).
// A PEL crosses the mesh edge (a, b) where F changes sign (F >= 0 counts as positive), at
// t = F_a / (F_a - F_b) from the lower vertex index a (so both triangles of the edge agree
// bit for bit), when S < 0 there (a maximum of G along w), G > minGradient there, and
// w_a . w_b > 0 (where w turns round, grad I vanishes: a sign change of F there is not an
// extremum). A triangle with two such crossings holds one segment; segments are chained into
// polylines through their shared edges. A polyline is kept when its strength, the integral
// of G along it (the measure of Xie et al.), is at least minStrength.
//
// Units are those of the positions passed in: give the unit-cube copy (toUnitCube) so that
// the thresholds mean what they mean in the renderer. Everything is serial and in a fixed
// order: the result does not depend on threads.
#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "mesh/tet_mesh.h"
#include "mesh/triangle_mesh.h"

namespace photic {

struct SurfacePelOptions {
  glm::dvec3 light{0.0, 0.0, 3.0};  // the point light (the eye), in the surface's coordinates
  double minGradient = 0.0;          // G at a crossing must exceed this (1 / length)
  double minStrength = 0.1;          // integral of G along a polyline (dimensionless)
};

struct Polyline {
  std::vector<glm::dvec3> points;
  std::vector<float> gradient;  // G at each point
  double strength = 0;          // integral of G along the line
  bool closed = false;          // the last point joins the first (the first is not repeated)
};

// Per-vertex quantities (one per surface vertex), for tests and for inspecting a result.
struct PelFields {
  std::vector<double> intensity, gradient, dw, dww;  // I, G, F, S
  std::vector<glm::dvec3> w;
};

struct SurfacePels {
  std::vector<Polyline> lines;
  PelFields fields;
  size_t segments = 0;        // segments found, before the strength filter
  size_t droppedLines = 0;    // polylines below minStrength
};

// surface: positions and unit normals (surface.normals; area-weighted ones when empty).
SurfacePels surfacePels(const TriangleMesh& surface, const SurfacePelOptions& options);

// The per-vertex tangent-plane gradient of f (one value per vertex) described above.
std::vector<glm::dvec3> tangentGradient(const TriangleMesh& surface, const std::vector<glm::vec3>& normals,
                                        const std::vector<double>& f);

// The surface in unit-cube coordinates (positions mapped by normalization.toUnit; normals,
// triangles and values unchanged), and lines mapped back to data coordinates.
TriangleMesh toUnitCube(const TriangleMesh& surface, const Normalization& normalization);
std::vector<std::vector<glm::dvec3>> toData(const std::vector<Polyline>& lines, const Normalization& normalization);

}  // namespace photic
