#pragma once
// Topology of the boundary surface of a TetMesh.
#include <cstdint>

#include "mesh/tet_mesh.h"

namespace photic {

struct BoundaryTopology {
  uint64_t vertices = 0, edges = 0, faces = 0;
  // Boundary edges in more than two boundary faces (an even number: sheets touching along
  // an edge), and in an odd number (an open border: a hole in the boundary).
  uint64_t nonManifoldEdges = 0, borderEdges = 0;
  int64_t euler() const { return int64_t(vertices) - int64_t(edges) + int64_t(faces); }
  // Watertight: every boundary edge in an even number of boundary faces.
  bool closed() const { return borderEdges == 0; }
  // A closed 2-manifold: every boundary edge in exactly two boundary faces.
  bool manifold() const { return closed() && nonManifoldEdges == 0; }
};

BoundaryTopology analyzeBoundary(const TetMesh& mesh);

}  // namespace photic
