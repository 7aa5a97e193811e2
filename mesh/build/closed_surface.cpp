#include "mesh/build/closed_surface.h"

#include <algorithm>
#include <cstdint>
#include <tuple>
#include <vector>

#include "core/error.h"

namespace photic {

namespace {

struct EdgeUse {
  uint32_t lo, hi;  // the edge's vertices, lo < hi
  uint32_t tri;
  bool forward;     // the triangle runs lo -> hi
  bool operator<(const EdgeUse& o) const { return std::tie(lo, hi, tri) < std::tie(o.lo, o.hi, o.tri); }
};

std::string edgeName(const EdgeUse& e) { return "edge " + std::to_string(e.lo) + "-" + std::to_string(e.hi); }

}  // namespace

double enclosedVolume(const TriangleMesh& s) {
  double v = 0;
  for (const glm::uvec3& t : s.triangles)
    v += glm::dot(s.positions[t.x], glm::cross(s.positions[t.y], s.positions[t.z]));
  return v / 6.0;
}

ClosedSurfaceReport prepareClosedSurface(TriangleMesh& s, const std::string& name) {
  ClosedSurfaceReport report;
  const size_t nt = s.triangles.size();
  std::vector<EdgeUse> uses;
  uses.reserve(3 * nt);
  for (uint32_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = s.triangles[t][k], b = s.triangles[t][(k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  std::sort(uses.begin(), uses.end());

  // Each edge's two triangles; sameDirection when both run it the same way (one must flip).
  std::vector<std::vector<std::pair<uint32_t, bool>>> adjacent(nt);
  size_t boundaryEdges = 0;
  const EdgeUse* firstBoundary = nullptr;
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    if (j - i == 1) {
      if (!boundaryEdges++) firstBoundary = &uses[i];
    } else if (j - i > 2) {
      std::string tris;
      for (size_t k = i; k < j; ++k) tris += (k > i ? ", " : "") + std::to_string(uses[k].tri);
      throw InputError::inFile(name, "non-manifold surface: " + edgeName(uses[i]) + " is shared by " +
                                         std::to_string(j - i) + " triangles (" + tris + "); a mesher needs each edge on exactly two");
    } else {
      bool same = uses[i].forward == uses[i + 1].forward;
      adjacent[uses[i].tri].emplace_back(uses[i + 1].tri, same);
      adjacent[uses[i + 1].tri].emplace_back(uses[i].tri, same);
    }
    i = j;
  }
  if (boundaryEdges)
    throw InputError::inFile(name, "open surface: " + std::to_string(boundaryEdges) + " boundary edges (" +
                                       edgeName(*firstBoundary) + " belongs to triangle " + std::to_string(firstBoundary->tri) +
                                       " only); a tet mesh needs a closed surface");

  // Breadth-first over each component: a neighbour that runs the shared edge the same way
  // gets the opposite flip.
  std::vector<int8_t> flip(nt, -1);
  std::vector<uint32_t> queue;
  for (uint32_t seed = 0; seed < nt; ++seed) {
    if (flip[seed] >= 0) continue;
    ++report.components;
    flip[seed] = 0;
    queue.assign(1, seed);
    for (size_t q = 0; q < queue.size(); ++q) {
      uint32_t t = queue[q];
      for (auto [u, same] : adjacent[t]) {
        int8_t want = int8_t(flip[t] ^ int8_t(same));
        if (flip[u] < 0) {
          flip[u] = want;
          queue.push_back(u);
        } else if (flip[u] != want) {
          throw InputError::inFile(name, "non-orientable surface: triangles " + std::to_string(t) + " and " +
                                             std::to_string(u) + " cannot agree on an orientation");
        }
      }
    }
  }
  for (uint32_t t = 0; t < nt; ++t)
    if (flip[t]) std::swap(s.triangles[t].y, s.triangles[t].z);
  bool reverse = enclosedVolume(s) < 0;
  for (uint32_t t = 0; t < nt; ++t) {
    if (reverse) std::swap(s.triangles[t].y, s.triangles[t].z);
    report.flippedTriangles += size_t(bool(flip[t]) != reverse);
  }

  std::vector<uint32_t> remap(s.positions.size(), UINT32_MAX);
  for (const glm::uvec3& t : s.triangles)
    for (int k = 0; k < 3; ++k) remap[t[k]] = 0;
  std::vector<glm::dvec3> kept;
  for (size_t v = 0; v < remap.size(); ++v)
    if (remap[v] == 0) {
      remap[v] = uint32_t(kept.size());
      kept.push_back(s.positions[v]);
    }
  report.droppedVertices = s.positions.size() - kept.size();
  if (report.droppedVertices) {
    for (glm::uvec3& t : s.triangles) t = glm::uvec3(remap[t.x], remap[t.y], remap[t.z]);
    s.positions = std::move(kept);
    s.normals.clear();
    s.values.clear();
  }
  return report;
}

}  // namespace photic
