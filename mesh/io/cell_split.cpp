#include "mesh/io/cell_split.h"

#include <algorithm>

namespace photic {

namespace {
struct Face {
  int n;
  int v[4];
};
constexpr Face kPyramid[] = {{4, {0, 1, 2, 3}}, {3, {0, 1, 4}}, {3, {1, 2, 4}}, {3, {2, 3, 4}}, {3, {3, 0, 4}}};
constexpr Face kWedge[] = {{3, {0, 1, 2}}, {3, {3, 4, 5}}, {4, {0, 1, 4, 3}}, {4, {1, 2, 5, 4}}, {4, {2, 0, 3, 5}}};
constexpr Face kHex[] = {{4, {0, 1, 2, 3}}, {4, {4, 5, 6, 7}}, {4, {0, 1, 5, 4}},
                         {4, {1, 2, 6, 5}}, {4, {2, 3, 7, 6}}, {4, {3, 0, 4, 7}}};
}  // namespace

int cellNodeCount(CellShape shape) {
  switch (shape) {
    case CellShape::Tet: return 4;
    case CellShape::Pyramid: return 5;
    case CellShape::Wedge: return 6;
    case CellShape::Hexahedron: return 8;
  }
  return 0;
}

int splitCell(CellShape shape, const uint32_t* nodes, std::vector<uint32_t>& out) {
  if (shape == CellShape::Tet) {
    out.insert(out.end(), nodes, nodes + 4);
    return 1;
  }
  const Face* faces = nullptr;
  int faceCount = 0;
  switch (shape) {
    case CellShape::Pyramid: faces = kPyramid; faceCount = 5; break;
    case CellShape::Wedge: faces = kWedge; faceCount = 5; break;
    default: faces = kHex; faceCount = 6; break;
  }
  const int n = cellNodeCount(shape);
  const uint32_t apex = *std::min_element(nodes, nodes + n);
  int emitted = 0;
  auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (a == apex || b == apex || c == apex) return;
    out.insert(out.end(), {apex, a, b, c});
    ++emitted;
  };
  for (int f = 0; f < faceCount; ++f) {
    const Face& face = faces[f];
    uint32_t g[4];
    for (int i = 0; i < face.n; ++i) g[i] = nodes[face.v[i]];
    if (face.n == 3) {
      emit(g[0], g[1], g[2]);
      continue;
    }
    int m = static_cast<int>(std::min_element(g, g + 4) - g);
    if (m % 2 == 0) {  // diagonal 0-2
      emit(g[0], g[1], g[2]);
      emit(g[0], g[2], g[3]);
    } else {  // diagonal 1-3
      emit(g[1], g[2], g[3]);
      emit(g[1], g[3], g[0]);
    }
  }
  return emitted;
}

}  // namespace photic
