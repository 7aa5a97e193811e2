#pragma once
// Readers of triangle surfaces (the input of the TetGen builder) and of PLY vertex tables
// (the samples of the points builder). Every reader throws InputError naming the file and
// the line (text) or byte offset (binary) on malformed input, and never allocates more than
// the file could hold.
//
// Polygons with more than three corners are split into a fan from their first corner.
// Faces keep the file's vertex order; nothing is reoriented or welded here, except STL,
// whose triangles carry their own corners: equal coordinates become one vertex (first
// appearance order), so that a closed STL surface is closed as a TriangleMesh too.
#include <string>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace photic {

// By extension: .off, .ply, .stl, .obj (STL ascii or binary told apart by content).
TriangleMesh readSurface(const std::string& path);

TriangleMesh readSurfaceOff(const std::string& path);  // [OFF] / nv nf ne / x y z ... / n i0 i1 ...
TriangleMesh readSurfacePly(const std::string& path);  // ascii, binary_little/big_endian 1.0
TriangleMesh readSurfaceStl(const std::string& path);
TriangleMesh readSurfaceObj(const std::string& path);  // v and f lines (f a/b/c, negative indices)

// The vertex element of a PLY file: every scalar property as a column of doubles, in the
// header's order (columns[i][v] is property names[i] of vertex v), and the faces when the
// file has a face element with a vertex_indices (or vertex_index) list.
struct PlyVertices {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::vector<std::vector<uint32_t>> faces;  // one list of vertex indices per face
  size_t count = 0;
  int find(const std::string& name) const;  // column index, or -1
};
PlyVertices readPlyVertices(const std::string& path);

}  // namespace photic
