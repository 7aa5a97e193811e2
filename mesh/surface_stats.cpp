#include "mesh/surface_stats.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace photic {

namespace {

// The interior angles at a, b and c in degrees; (0, 0, 180) when the triangle has no area.
std::array<double, 3> triangleAngles(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 p[3] = {a, b, c};
  std::array<double, 3> angles{};
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
    // atan2 of |u x v| and u . v: accurate for tiny and for obtuse angles alike.
    angles[size_t(k)] = std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v)) * (180.0 / 3.14159265358979323846);
  }
  if (glm::cross(b - a, c - a) == glm::dvec3(0.0)) angles = {0.0, 0.0, 180.0};
  return angles;
}

}  // namespace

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
  double angleSquares = 0;
  st.minAngle = s.triangles.empty() ? 0 : 180;
  for (const glm::uvec3& t : s.triangles) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      edges.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), a < b});
      used[a] = 1;
    }
    const glm::dvec3 &a = s.positions[t.x], &b = s.positions[t.y], &c = s.positions[t.z];
    st.area += 0.5 * glm::length(glm::cross(b - a, c - a));
    st.signedVolume += glm::dot(a, glm::cross(b, c)) / 6.0;
    const std::array<double, 3> angles = triangleAngles(a, b, c);
    for (double angle : angles) {
      st.minAngle = std::min(st.minAngle, angle);
      st.maxAngle = std::max(st.maxAngle, angle);
      angleSquares += (angle - 60) * (angle - 60);
    }
  }
  if (!s.triangles.empty()) st.angleDeviation = std::sqrt(angleSquares / (3.0 * double(s.triangles.size())));
  std::sort(edges.begin(), edges.end(), [](const Directed& x, const Directed& y) { return x.key < y.key; });
  double edgeLengths = 0;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    int forward = 0;
    while (j < edges.size() && edges[j].key == edges[i].key) forward += edges[j++].forward;
    const size_t n = j - i;
    ++st.edges;
    const uint32_t a = uint32_t(edges[i].key >> 32), b = uint32_t(edges[i].key);
    edgeLengths += glm::length(s.positions[b] - s.positions[a]);
    if (n == 1) ++st.boundaryEdges;
    else if (n > 2) ++st.nonManifoldEdges;
    else if (forward != 1) ++st.misorientedEdges;
    i = j;
  }
  if (st.edges) st.meanEdgeLength = edgeLengths / double(st.edges);
  for (uint8_t u : used) st.isolatedVertices += !u;
  return st;
}

}  // namespace photic
