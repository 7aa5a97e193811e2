#pragma once
// Topology and measures of a triangle surface: what `photic extract` reports and the tests
// check (a closed isosurface must be a watertight, consistently oriented 2-manifold).
#include <cstdint>

#include "mesh/triangle_mesh.h"

namespace photic {

struct SurfaceStats {
  uint64_t vertices = 0, edges = 0, triangles = 0;
  uint64_t boundaryEdges = 0;     // in exactly one triangle
  uint64_t nonManifoldEdges = 0;  // in more than two triangles
  uint64_t misorientedEdges = 0;  // in two triangles that traverse it the same way
  uint64_t isolatedVertices = 0;  // in no triangle
  int64_t euler() const { return int64_t(vertices) - int64_t(edges) + int64_t(triangles); }
  bool closedManifold() const { return boundaryEdges == 0 && nonManifoldEdges == 0 && misorientedEdges == 0; }
  double area = 0;
  // sum over triangles of a . (b x c) / 6: the enclosed volume of a closed surface, positive
  // when the normals point out (for an isosurface: when larger values lie outside).
  double signedVolume = 0;
  // Shape: the mean length of the (undirected) edges, and the triangles' interior angles in
  // degrees (smallest, largest, and their root-mean-square deviation from 60, 0 for a mesh of
  // equilateral triangles). Triangles of zero area count with angles 0, 0 and 180.
  double meanEdgeLength = 0;
  double minAngle = 0, maxAngle = 0, angleDeviation = 0;
};

SurfaceStats surfaceStats(const TriangleMesh& surface);

}  // namespace photic
