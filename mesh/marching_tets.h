#pragma once
// Marching tetrahedra: the isosurface s = iso of a field of a TetMesh as a TriangleMesh.
//
// - A vertex counts as above the isovalue when s >= iso (the renderer's rule), so the
//   surface bounds the closed region {s >= iso}.
// - One output vertex per crossed tet edge, shared by every tet around that edge (key: the
//   edge's two global vertex indices, sorted). The point is interpolated from the lower
//   global index a to the higher b, t = (iso - s_a) / (s_b - s_a), p = p_a + t (p_b - p_a),
//   in double from the same inputs, so every tet gives the bit-identical point.
// - A mesh vertex exactly at the isovalue becomes one output vertex of its own (key: the
//   vertex), at its position, for every edge it ends: surfaces through vertices, edges and
//   faces of the mesh stay connected instead of splitting into coincident copies.
// - Triangles whose corners repeat an output vertex (the surface runs along a mesh edge), or
//   whose area is exactly zero, are dropped; so are pairs of triangles with the same three
//   vertices and opposite orientations (a surface on a mesh face with the region below on
//   both sides: the two sides cancel).
// - Orientation: (b - a) x (c - a) points towards larger values (along the tet's gradient;
//   in a zero-volume tet along the interpolated vertex gradients).
// - Normals: the Green-Gauss vertex gradients interpolated with the same t and normalised
//   (NormalSource::Gradient, the field the ray caster shades with), or area-weighted face
//   normals of the extracted mesh (NormalSource::Mesh). Either way they point towards larger
//   values; a zero gradient falls back to the mesh normal.
// - Positions are written in data coordinates (TriangleMesh's convention), values = iso.
#include <cstdint>

#include "mesh/tet_mesh.h"
#include "mesh/triangle_mesh.h"

namespace photic {

enum class NormalSource { Gradient, Mesh };

struct IsoStats {
  uint64_t crossedTets = 0;
  uint64_t degenerateTriangles = 0;  // repeated vertex or zero area, dropped
  uint64_t cancelledPairs = 0;       // opposite pairs on a mesh face, dropped
  uint64_t verticesAtIso = 0;        // mesh vertices exactly at the isovalue that were used
};

// gradients: of the same field (computeGradients); used for orientation in zero-volume tets
// and for NormalSource::Gradient. vertexGradients (when given): the interpolated Green-Gauss
// gradient at each output vertex (field units per unit-cube length), one per position, so
// that a later stage can re-interpolate them on the surface (the remeshing of
// mesh/build/cgal_surface_processing.h).
TriangleMesh marchingTets(const TetMesh& mesh, int field, const FieldGradients& gradients, float iso,
                          NormalSource normals = NormalSource::Gradient, IsoStats* stats = nullptr,
                          std::vector<glm::dvec3>* vertexGradients = nullptr);

// Area-weighted vertex normals ((b - a) x (c - a) summed per vertex, normalised; zero for a
// vertex of no triangle of nonzero area). One per position.
std::vector<glm::vec3> areaWeightedNormals(const TriangleMesh& surface);

// Normals from per-vertex gradients (one per position): normalised; where a gradient is zero,
// the area-weighted mesh normal.
std::vector<glm::vec3> gradientNormals(const TriangleMesh& surface, const std::vector<glm::dvec3>& gradients);

}  // namespace photic
