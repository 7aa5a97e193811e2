#include "mesh/boundary.h"

#include <algorithm>
#include <vector>

namespace photic {

BoundaryTopology analyzeBoundary(const TetMesh& mesh) {
  BoundaryTopology topo;
  std::vector<uint64_t> edges;
  std::vector<uint32_t> verts;
  edges.reserve(3 * mesh.boundaryFaces.size());
  for (uint32_t code : mesh.boundaryFaces) {
    const auto& fv = kFaceVertices[codeFace(code)];
    const glm::uvec4& q = mesh.tets[codeTet(code)];
    for (int k = 0; k < 3; ++k) {
      uint32_t a = q[fv[k]], b = q[fv[(k + 1) % 3]];
      if (a > b) std::swap(a, b);
      edges.push_back((uint64_t(a) << 32) | b);
      verts.push_back(a);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    ++topo.edges;
    if ((j - i) % 2 == 1) ++topo.borderEdges;
    else if (j - i > 2) ++topo.nonManifoldEdges;
    i = j;
  }
  for (uint32_t code : mesh.boundaryFaces) {
    const auto& fv = kFaceVertices[codeFace(code)];
    for (int k = 0; k < 3; ++k) verts.push_back(mesh.tets[codeTet(code)][fv[k]]);
  }
  std::sort(verts.begin(), verts.end());
  topo.vertices = static_cast<uint64_t>(std::unique(verts.begin(), verts.end()) - verts.begin());
  topo.faces = mesh.boundaryFaces.size();

  return topo;
}

}  // namespace photic
