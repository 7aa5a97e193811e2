#include "mesh/marching_tets.h"

#include <algorithm>
#include <array>
#include <unordered_map>

#include "core/error.h"

namespace photic {

namespace {

// The welded output vertices: one per crossed edge or per mesh vertex at the isovalue.
class Welder {
 public:
  Welder(const TetMesh& mesh, const std::vector<float>& values, const FieldGradients& gradients, float iso,
         IsoStats& stats)
      : mesh_(mesh), values_(values), gradients_(gradients), iso_(iso), stats_(stats) {}

  // The output vertex of the crossed edge (u, v) of the mesh (one above, one below).
  uint32_t vertex(uint32_t u, uint32_t v) {
    const uint32_t a = std::min(u, v), b = std::max(u, v);
    const float sa = values_[a], sb = values_[b];
    uint32_t keyA = a, keyB = b;
    if (sa == iso_) keyB = a;  // at a mesh vertex: weld by the vertex
    else if (sb == iso_) keyA = b;
    const uint64_t key = (uint64_t(keyA) << 32) | keyB;
    auto [it, inserted] = index_.emplace(key, uint32_t(positions.size()));
    if (!inserted) return it->second;
    glm::dvec3 p, g;
    if (keyA == keyB) {
      p = glm::dvec3(mesh_.positions[keyA]);
      g = glm::dvec3(gradients_.vertexGradient[keyA]);
      ++stats_.verticesAtIso;
    } else {
      // From the lower index to the higher, in double: the same bits from every tet.
      const double t = (double(iso_) - double(sa)) / (double(sb) - double(sa));
      const glm::dvec3 pa(mesh_.positions[a]), pb(mesh_.positions[b]);
      const glm::dvec3 ga(gradients_.vertexGradient[a]), gb(gradients_.vertexGradient[b]);
      p = pa + t * (pb - pa);
      g = ga + t * (gb - ga);
    }
    positions.push_back(p);
    gradient.push_back(g);
    return it->second;
  }

  std::vector<glm::dvec3> positions;  // unit-cube coordinates
  std::vector<glm::dvec3> gradient;   // interpolated vertex gradients

 private:
  const TetMesh& mesh_;
  const std::vector<float>& values_;
  const FieldGradients& gradients_;
  float iso_;
  IsoStats& stats_;
  std::unordered_map<uint64_t, uint32_t> index_;
};

// Drops pairs of triangles over the same three vertices with opposite orientations.
size_t cancelOppositePairs(std::vector<glm::uvec3>& tris) {
  struct Entry {
    std::array<uint32_t, 3> key;
    bool even;  // the orientation class of the corner order relative to the sorted key
    uint32_t index;
  };
  std::vector<Entry> entries(tris.size());
  for (size_t i = 0; i < tris.size(); ++i) {
    std::array<uint32_t, 3> k{tris[i].x, tris[i].y, tris[i].z};
    // Rotate the smallest first: (m, x, y) is even when x < y.
    const int r = k[0] < k[1] ? (k[0] < k[2] ? 0 : 2) : (k[1] < k[2] ? 1 : 2);
    std::rotate(k.begin(), k.begin() + r, k.end());
    const bool even = k[1] < k[2];
    if (!even) std::swap(k[1], k[2]);
    entries[i] = {k, even, uint32_t(i)};
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : (a.even != b.even ? a.even : a.index < b.index);
  });
  std::vector<uint8_t> drop(tris.size(), 0);
  size_t pairs = 0;
  for (size_t i = 0; i < entries.size();) {
    size_t j = i;
    while (j < entries.size() && entries[j].key == entries[i].key) ++j;
    std::vector<uint32_t> even, odd;
    for (size_t k = i; k < j; ++k) (entries[k].even ? even : odd).push_back(entries[k].index);
    const size_t n = std::min(even.size(), odd.size());
    for (size_t k = 0; k < n; ++k) drop[even[k]] = drop[odd[k]] = 1;
    pairs += n;
    i = j;
  }
  if (pairs) {
    size_t out = 0;
    for (size_t i = 0; i < tris.size(); ++i)
      if (!drop[i]) tris[out++] = tris[i];
    tris.resize(out);
  }
  return pairs;
}

}  // namespace

std::vector<glm::vec3> areaWeightedNormals(const TriangleMesh& surface) {
  std::vector<glm::dvec3> sum(surface.vertexCount(), glm::dvec3(0.0));
  for (const glm::uvec3& t : surface.triangles) {
    const glm::dvec3 n = glm::cross(surface.positions[t.y] - surface.positions[t.x],
                                    surface.positions[t.z] - surface.positions[t.x]);
    for (int k = 0; k < 3; ++k) sum[t[k]] += n;
  }
  std::vector<glm::vec3> normals(sum.size(), glm::vec3(0.0f));
  for (size_t i = 0; i < sum.size(); ++i) {
    const double l = glm::length(sum[i]);
    if (l > 0) normals[i] = glm::vec3(sum[i] / l);
  }
  return normals;
}

std::vector<glm::vec3> gradientNormals(const TriangleMesh& surface, const std::vector<glm::dvec3>& gradients) {
  if (gradients.size() != surface.vertexCount()) throw Error("gradientNormals: one gradient per vertex expected");
  std::vector<glm::vec3> normals = areaWeightedNormals(surface);
  for (size_t i = 0; i < gradients.size(); ++i) {
    const double l = glm::length(gradients[i]);
    if (l > 0) normals[i] = glm::vec3(gradients[i] / l);  // else keep the mesh normal
  }
  return normals;
}

TriangleMesh marchingTets(const TetMesh& mesh, int field, const FieldGradients& gradients, float iso,
                          NormalSource normals, IsoStats* statsOut, std::vector<glm::dvec3>* vertexGradients) {
  if (field < 0 || size_t(field) >= mesh.fields.size() || gradients.field != field)
    throw Error("marchingTets: field and gradients do not match");
  IsoStats stats;
  const std::vector<float>& s = mesh.fields[size_t(field)].values;
  Welder weld(mesh, s, gradients, iso, stats);
  std::vector<glm::uvec3> tris;

  auto emit = [&](uint32_t a, uint32_t b, uint32_t c, const glm::dvec3& up) {
    if (a == b || b == c || a == c) {
      ++stats.degenerateTriangles;
      return;
    }
    const glm::dvec3 n = glm::cross(weld.positions[b] - weld.positions[a], weld.positions[c] - weld.positions[a]);
    if (n == glm::dvec3(0.0)) {
      ++stats.degenerateTriangles;
      return;
    }
    if (glm::dot(n, up) < 0) std::swap(b, c);
    tris.emplace_back(a, b, c);
  };

  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const glm::uvec4 v = mesh.tets[t];
    std::array<bool, 4> above;
    int count = 0;
    for (int k = 0; k < 4; ++k) count += (above[size_t(k)] = s[v[k]] >= iso);
    if (count == 0 || count == 4) continue;
    ++stats.crossedTets;
    // Which way is "up" (larger values): the tet's gradient, or in a zero-volume tet the sum
    // of the vertex gradients.
    glm::dvec3 up(gradients.tetGradient[t]);
    if (mesh.barycentric[t] == glm::mat3(0.0f)) {
      up = glm::dvec3(0.0);
      for (int k = 0; k < 4; ++k) up += glm::dvec3(gradients.vertexGradient[v[k]]);
    }
    if (count == 1 || count == 3) {
      int lone = 0;
      while (above[size_t(lone)] != (count == 1)) ++lone;
      std::array<uint32_t, 3> q;
      int n = 0;
      for (int k = 0; k < 4; ++k)
        if (k != lone) q[size_t(n++)] = weld.vertex(v[lone], v[k]);
      emit(q[0], q[1], q[2], up);
    } else {
      std::array<int, 2> hi, lo;
      int nh = 0, nl = 0;
      for (int k = 0; k < 4; ++k) (above[size_t(k)] ? hi[size_t(nh++)] : lo[size_t(nl++)]) = k;
      // The quad's cycle: each corner shares a mesh vertex with the next.
      const std::array<uint32_t, 4> q{weld.vertex(v[hi[0]], v[lo[0]]), weld.vertex(v[hi[0]], v[lo[1]]),
                                      weld.vertex(v[hi[1]], v[lo[1]]), weld.vertex(v[hi[1]], v[lo[0]])};
      // Split along the shorter diagonal (better triangles; ties take q0-q2).
      const double d02 = glm::length(weld.positions[q[2]] - weld.positions[q[0]]);
      const double d13 = glm::length(weld.positions[q[3]] - weld.positions[q[1]]);
      if (d02 <= d13) {
        emit(q[0], q[1], q[2], up);
        emit(q[0], q[2], q[3], up);
      } else {
        emit(q[1], q[2], q[3], up);
        emit(q[1], q[3], q[0], up);
      }
    }
  }
  stats.cancelledPairs = cancelOppositePairs(tris);

  // Keep the vertices some triangle uses, in order of creation.
  std::vector<uint32_t> remap(weld.positions.size(), kBoundary);
  for (const glm::uvec3& t : tris)
    for (int k = 0; k < 3; ++k) remap[t[k]] = 0;
  TriangleMesh out;
  std::vector<glm::dvec3> grads;
  for (size_t i = 0; i < remap.size(); ++i) {
    if (remap[i] == kBoundary) continue;
    remap[i] = uint32_t(out.positions.size());
    out.positions.push_back(mesh.normalization.toData(weld.positions[i]));
    grads.push_back(weld.gradient[i]);
  }
  out.triangles.reserve(tris.size());
  for (const glm::uvec3& t : tris) out.triangles.emplace_back(remap[t.x], remap[t.y], remap[t.z]);
  out.values.assign(out.positions.size(), iso);
  out.normals = normals == NormalSource::Gradient ? gradientNormals(out, grads) : areaWeightedNormals(out);
  if (statsOut) *statsOut = stats;
  if (vertexGradients) *vertexGradients = std::move(grads);
  return out;
}

}  // namespace photic
