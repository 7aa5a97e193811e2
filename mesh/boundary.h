#pragma once
// Topology of the boundary surface of a TetMesh.
#include <cstdint>

#include "mesh/tet_mesh.h"

namespace photic {

struct BoundaryTopology {
  uint64_t vertices = 0, edges = 0, faces = 0;
  uint64_t nonManifoldEdges = 0;  // boundary edges not shared by exactly two boundary faces
  int64_t euler() const { return int64_t(vertices) - int64_t(edges) + int64_t(faces); }
  // Closed 2-manifold: every boundary edge in exactly two boundary faces.
  bool closed() const { return nonManifoldEdges == 0; }
};

BoundaryTopology analyzeBoundary(const TetMesh& mesh);

}  // namespace photic
