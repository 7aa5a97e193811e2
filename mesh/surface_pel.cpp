#include "mesh/surface_pel.h"

#include <algorithm>
#include <array>
#include <unordered_map>

#include "mesh/marching_tets.h"

namespace photic {

namespace {

uint64_t edgeKey(uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

// One accepted crossing of an edge.
struct Crossing {
  glm::dvec3 p;
  double g;
};

}  // namespace

std::vector<glm::dvec3> tangentGradient(const TriangleMesh& s, const std::vector<glm::vec3>& normals,
                                        const std::vector<double>& f) {
  std::vector<glm::dvec3> sum(s.vertexCount(), glm::dvec3(0.0));
  std::vector<double> area(s.vertexCount(), 0.0);
  for (const glm::uvec3& t : s.triangles) {
    const glm::dvec3 &a = s.positions[t.x], &b = s.positions[t.y], &c = s.positions[t.z];
    const glm::dvec3 n2 = glm::cross(b - a, c - a);  // twice the area, along the normal
    const double twoArea2 = glm::dot(n2, n2);
    if (twoArea2 == 0) continue;
    // grad phi_k = n x (edge opposite k) / (2A) = n2 x e_k / |n2|^2.
    const glm::dvec3 g = (glm::cross(n2, c - b) * f[t.x] + glm::cross(n2, a - c) * f[t.y] +
                          glm::cross(n2, b - a) * f[t.z]) / twoArea2;
    const double A = 0.5 * std::sqrt(twoArea2);
    for (int k = 0; k < 3; ++k) {
      sum[t[k]] += A * g;
      area[t[k]] += A;
    }
  }
  for (size_t v = 0; v < sum.size(); ++v) {
    if (area[v] == 0) continue;
    const glm::dvec3 n(normals[v]);
    const glm::dvec3 g = sum[v] / area[v];
    sum[v] = g - glm::dot(g, n) * n;
  }
  return sum;
}

SurfacePels surfacePels(const TriangleMesh& s, const SurfacePelOptions& options) {
  const size_t nv = s.vertexCount();
  const std::vector<glm::vec3> normals = s.normals.size() == nv ? s.normals : areaWeightedNormals(s);
  SurfacePels out;
  PelFields& f = out.fields;
  f.intensity.resize(nv);
  for (size_t v = 0; v < nv; ++v) {
    const glm::dvec3 l = options.light - s.positions[v];
    const double len = glm::length(l);
    f.intensity[v] = len > 0 ? std::abs(glm::dot(glm::dvec3(normals[v]), l / len)) : 0.0;
  }
  const std::vector<glm::dvec3> gI = tangentGradient(s, normals, f.intensity);
  f.gradient.resize(nv);
  f.w.resize(nv);
  for (size_t v = 0; v < nv; ++v) {
    f.gradient[v] = glm::length(gI[v]);
    f.w[v] = f.gradient[v] > 0 ? gI[v] / f.gradient[v] : glm::dvec3(0.0);
  }
  const std::vector<glm::dvec3> gG = tangentGradient(s, normals, f.gradient);
  f.dw.resize(nv);
  for (size_t v = 0; v < nv; ++v) f.dw[v] = glm::dot(gG[v], f.w[v]);
  const std::vector<glm::dvec3> gF = tangentGradient(s, normals, f.dw);
  f.dww.resize(nv);
  for (size_t v = 0; v < nv; ++v) f.dww[v] = glm::dot(gF[v], f.w[v]);

  // Crossings, one per edge (computed once, from the lower index), then segments per triangle.
  std::unordered_map<uint64_t, int64_t> crossingOf;  // edge key -> index into crossings, -1: none
  std::vector<Crossing> crossings;
  auto crossing = [&](uint32_t u, uint32_t v) -> int64_t {
    const uint64_t key = edgeKey(u, v);
    auto [it, inserted] = crossingOf.emplace(key, -1);
    if (!inserted) return it->second;
    const uint32_t a = std::min(u, v), b = std::max(u, v);
    const double Fa = f.dw[a], Fb = f.dw[b];
    if ((Fa >= 0) == (Fb >= 0) || glm::dot(f.w[a], f.w[b]) <= 0) return -1;
    const double t = Fa / (Fa - Fb);
    const double S = f.dww[a] + t * (f.dww[b] - f.dww[a]);
    const double G = f.gradient[a] + t * (f.gradient[b] - f.gradient[a]);
    if (!(S < 0) || !(G > options.minGradient)) return -1;
    it->second = int64_t(crossings.size());
    crossings.push_back({s.positions[a] + t * (s.positions[b] - s.positions[a]), G});
    return it->second;
  };
  std::vector<std::array<uint32_t, 2>> segments;
  for (const glm::uvec3& t : s.triangles) {
    std::array<int64_t, 3> c{crossing(t.x, t.y), crossing(t.y, t.z), crossing(t.z, t.x)};
    std::array<uint32_t, 3> found;
    int n = 0;
    for (int64_t i : c)
      if (i >= 0) found[size_t(n++)] = uint32_t(i);
    if (n == 2) segments.push_back({found[0], found[1]});
  }
  out.segments = segments.size();

  // Chain: every crossing lies on one edge, shared by at most two triangles, so it ends at
  // most two segments. Start at the ends of open chains, then walk the closed loops.
  std::vector<std::array<int64_t, 2>> incident(crossings.size(), {-1, -1});
  for (size_t i = 0; i < segments.size(); ++i)
    for (uint32_t c : segments[i]) {
      auto& slot = incident[c];
      (slot[0] < 0 ? slot[0] : slot[1]) = int64_t(i);
    }
  std::vector<uint8_t> usedSegment(segments.size(), 0);
  auto walk = [&](uint32_t start) {
    Polyline line;
    uint32_t at = start;
    line.points.push_back(crossings[at].p);
    line.gradient.push_back(float(crossings[at].g));
    while (true) {
      int64_t next = -1;
      for (int64_t sgm : incident[at])
        if (sgm >= 0 && !usedSegment[size_t(sgm)]) {
          next = sgm;
          break;
        }
      if (next < 0) break;
      usedSegment[size_t(next)] = 1;
      const auto& sg = segments[size_t(next)];
      at = sg[0] == at ? sg[1] : sg[0];
      if (at == start) {
        line.closed = true;
        break;
      }
      line.points.push_back(crossings[at].p);
      line.gradient.push_back(float(crossings[at].g));
    }
    const size_t n = line.points.size();
    for (size_t k = 0; k + 1 < n + (line.closed ? 1 : 0); ++k) {
      const size_t j = (k + 1) % n;
      line.strength += 0.5 * (line.gradient[k] + line.gradient[j]) * glm::length(line.points[j] - line.points[k]);
    }
    if (line.strength >= options.minStrength && n >= 2) out.lines.push_back(std::move(line));
    else ++out.droppedLines;
  };
  for (uint32_t c = 0; c < crossings.size(); ++c) {
    const auto& inc = incident[c];
    const bool end = (inc[0] >= 0) != (inc[1] >= 0);
    if (end && !usedSegment[size_t(std::max(inc[0], inc[1]))]) walk(c);
  }
  for (size_t i = 0; i < segments.size(); ++i)
    if (!usedSegment[i]) walk(segments[i][0]);
  return out;
}

TriangleMesh toUnitCube(const TriangleMesh& surface, const Normalization& normalization) {
  TriangleMesh u = surface;
  for (glm::dvec3& p : u.positions) p = normalization.toUnit(p);
  return u;
}

std::vector<std::vector<glm::dvec3>> toData(const std::vector<Polyline>& lines, const Normalization& normalization) {
  std::vector<std::vector<glm::dvec3>> out;
  out.reserve(lines.size());
  for (const Polyline& l : lines) {
    std::vector<glm::dvec3> pts;
    for (const glm::dvec3& p : l.points) pts.push_back(normalization.toData(p));
    if (l.closed && !pts.empty()) pts.push_back(pts.front());
    out.push_back(std::move(pts));
  }
  return out;
}

}  // namespace photic
