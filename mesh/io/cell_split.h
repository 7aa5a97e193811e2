#pragma once
// Conforming splits of linear cells into tets, shared by the VTK, VTU and Gmsh readers.
//
// Rule: every quadrilateral face is cut by the diagonal through its vertex of smallest
// global index, and the cell is the cone from its own smallest-index vertex over the
// boundary triangles not containing that vertex. Two cells that share a quad pick the
// same diagonal, so the result is conforming without new vertices: hexahedron -> 6 tets,
// wedge -> 3, pyramid -> 2. Orientation is left to TetMesh::build, which fixes it.
#include <cstdint>
#include <vector>

namespace photic {

enum class CellShape { Tet, Pyramid, Wedge, Hexahedron };

// Node order is VTK's (and Gmsh's, which is the same for these linear cells):
//   pyramid: base 0-1-2-3, apex 4; wedge: triangles 0-1-2 and 3-4-5, edges 0-3, 1-4, 2-5;
//   hexahedron: bottom 0-1-2-3, top 4-5-6-7, edges 0-4, 1-5, 2-6, 3-7.
// Appends the tets (4 indices each) to out and returns how many it appended.
int splitCell(CellShape shape, const uint32_t* nodes, std::vector<uint32_t>& out);

int cellNodeCount(CellShape shape);

}  // namespace photic
