#include "mesh/surface_stats.h"

#include <algorithm>
#include <array>
#include <vector>

namespace photic {

SurfaceStats surfaceStats(const TriangleMesh& s) {
  SurfaceStats st;
  st.vertices = s.vertexCount();
  st.triangles = s.triangleCount();
  // Directed edges (from, to), sorted by their undirected key: an edge of a closed oriented
  // manifold appears exactly twice, once each way.
  struct Directed {
    uint64_t key;
    bool forward;  // from < to
  };
  std::vector<Directed> edges;
  edges.reserve(3 * s.triangleCount());
  std::vector<uint8_t> used(s.vertexCount(), 0);
  for (const glm::uvec3& t : s.triangles) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      edges.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), a < b});
      used[a] = 1;
    }
    const glm::dvec3 &a = s.positions[t.x], &b = s.positions[t.y], &c = s.positions[t.z];
    st.area += 0.5 * glm::length(glm::cross(b - a, c - a));
    st.signedVolume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  std::sort(edges.begin(), edges.end(), [](const Directed& x, const Directed& y) { return x.key < y.key; });
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    int forward = 0;
    while (j < edges.size() && edges[j].key == edges[i].key) forward += edges[j++].forward;
    const size_t n = j - i;
    ++st.edges;
    if (n == 1) ++st.boundaryEdges;
    else if (n > 2) ++st.nonManifoldEdges;
    else if (forward != 1) ++st.misorientedEdges;
    i = j;
  }
  for (uint8_t u : used) st.isolatedVertices += !u;
  return st;
}

}  // namespace photic
