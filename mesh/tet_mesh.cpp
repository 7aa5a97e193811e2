#include "mesh/tet_mesh.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <memory>
#include <numeric>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/timer.h"

namespace photic {

namespace {

constexpr uint64_t kMaxTets = (1ull << 30) - 1;  // face codes keep 2 bits for the local face

struct FaceRecord {
  uint32_t v[3];  // sorted vertex indices
  uint32_t code;  // faceCode(tet, local face)
  bool operator<(const FaceRecord& o) const {
    if (v[0] != o.v[0]) return v[0] < o.v[0];
    if (v[1] != o.v[1]) return v[1] < o.v[1];
    if (v[2] != o.v[2]) return v[2] < o.v[2];
    return code < o.code;
  }
  bool sameFace(const FaceRecord& o) const { return v[0] == o.v[0] && v[1] == o.v[1] && v[2] == o.v[2]; }
};

// +1 or -1: the parity of the permutation that sorts three distinct values.
int sortParity(uint32_t a, uint32_t b, uint32_t c) {
  int inversions = (a > b) + (a > c) + (b > c);
  return inversions % 2 == 0 ? 1 : -1;
}

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

double det3(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) { return glm::dot(a, glm::cross(b, c)); }

// The items that produce(i, emit) emits (emit(item), any number of times) for i in [0, count),
// sorted by operator<, whose first field is vertexOf(item) < n: a counting sort by that
// vertex (counts and places by atomic cursors, in parallel), then each vertex's items (a
// few tens) by std::sort. The order is one sort's of them all where no two items are equal,
// whatever order the threads place a vertex's items in; 1.7-2.9x faster than
// tbb::parallel_sort on the meshes of docs/performance.md (item 39). At most 2^32 - 1 items.
template <typename T, typename Produce, typename VertexOf>
std::vector<T> sortedByVertex(size_t count, size_t n, const Produce& produce, const VertexOf& vertexOf) {
  std::unique_ptr<std::atomic<uint32_t>[]> cursor(new std::atomic<uint32_t>[n + 1]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n + 1, 65536), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) cursor[v].store(0, std::memory_order_relaxed);
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i)
      produce(i,
              [&](const T& x) { cursor[size_t(vertexOf(x)) + 1].fetch_add(1, std::memory_order_relaxed); });
  });
  std::vector<uint32_t> start(n + 1, 0);
  for (size_t v = 0; v < n; ++v) {
    start[v + 1] = start[v] + cursor[v + 1].load(std::memory_order_relaxed);
    cursor[v].store(start[v], std::memory_order_relaxed);
  }
  std::vector<T> out(start[n]);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i)
      produce(i, [&](const T& x) { out[cursor[vertexOf(x)].fetch_add(1, std::memory_order_relaxed)] = x; });
  });
  cursor.reset();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v)
      std::sort(out.begin() + start[v], out.begin() + start[v + 1]);
  });
  return out;
}

}  // namespace

void TetMesh::releaseTopology() {
  releasedTetCount_ = tetCount();
  std::vector<glm::uvec4>().swap(tets);
  std::vector<uint32_t>().swap(neighbors);
}

int TetMesh::findField(const std::string& name) const {
  for (size_t i = 0; i < fields.size(); ++i)
    if (fields[i].name == name) return static_cast<int>(i);
  return -1;
}

int TetMesh::fieldIndex(const std::string& name) const {
  if (fields.empty()) throw InputError::inFile(source, "the mesh has no vertex field" + (name.empty() ? "" : " (asked for '" + name + "')"));
  if (name.empty()) return 0;
  int i = findField(name);
  if (i >= 0) return i;
  std::string list;
  for (const Field& f : fields) list += (list.empty() ? "" : ", ") + f.name;
  throw InputError::inFile(source, "no field named '" + name + "'; the fields are: " + list);
}

TetMesh TetMesh::build(RawMesh raw) {
  Timer timer;
  TetMesh mesh;
  mesh.source = raw.source;
  if (raw.positions.size() % 3 != 0 || raw.tets.size() % 4 != 0)
    throw Error("RawMesh from " + raw.source + " has ragged arrays");
  const size_t n = raw.vertexCount();
  const size_t m = raw.tetCount();
  mesh.report.inputVertices = n;
  mesh.report.inputTets = m;
  mesh.report.notes = raw.notes;
  if (m == 0) throw InputError::inFile(raw.source, "the mesh has no tetrahedra");
  if (m > kMaxTets)
    throw InputError::inFile(raw.source, std::to_string(m) + " tets exceed photic's limit of " + std::to_string(kMaxTets));

  // Finite coordinates and values, indices in range.
  for (size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(raw.positions[3 * v + k]))
        throw InputError(raw.describeVertex(v) + ": coordinate is NaN or Inf");
  for (const RawField& f : raw.fields) {
    if (f.values.size() != n)
      throw Error("field '" + f.name + "' of " + raw.source + " has " + std::to_string(f.values.size()) +
                  " values for " + std::to_string(n) + " vertices");
    for (size_t v = 0; v < n; ++v)
      if (!std::isfinite(f.values[v]))
        throw InputError(raw.describeVertex(v) + ": value of field '" + f.name + "' is NaN or Inf");
  }
  for (size_t t = 0; t < m; ++t)
    for (int k = 0; k < 4; ++k)
      if (raw.tets[4 * t + k] >= n)
        throw InputError(raw.describeTet(t) + ": vertex index " + std::to_string(raw.tets[4 * t + k]) +
                         " out of range (the mesh has " + std::to_string(n) + " vertices, 0-based)");

  // Orientation, in double on the data's own coordinates.
  std::vector<uint8_t> flags(m, 0);  // 1 flipped, 2 zero volume, 4 near degenerate, 8 repeated index
  auto pos = [&](uint32_t v) { return glm::dvec3(raw.positions[3 * v], raw.positions[3 * v + 1], raw.positions[3 * v + 2]); };
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      uint32_t* q = &raw.tets[4 * t];
      if (q[0] == q[1] || q[0] == q[2] || q[0] == q[3] || q[1] == q[2] || q[1] == q[3] || q[2] == q[3]) {
        flags[t] = 8;
        continue;
      }
      glm::dvec3 p0 = pos(q[0]), p1 = pos(q[1]), p2 = pos(q[2]), p3 = pos(q[3]);
      double d = det3(p1 - p0, p2 - p0, p3 - p0);
      double l2 = std::max({glm::dot(p1 - p0, p1 - p0), glm::dot(p2 - p0, p2 - p0), glm::dot(p3 - p0, p3 - p0),
                            glm::dot(p2 - p1, p2 - p1), glm::dot(p3 - p1, p3 - p1), glm::dot(p3 - p2, p3 - p2)});
      double l3 = l2 * std::sqrt(l2);
      uint8_t f = 0;
      if (std::abs(d) <= kZeroVolumeRelTol * l3) f |= 2;
      if (std::abs(d) < 1e-6 * l3) f |= 4;
      if (d < 0 && !(f & 2)) {
        std::swap(q[2], q[3]);
        f |= 1;
      }
      flags[t] = f;
    }
  });

  // Duplicate tets: the same four vertices, in any order.
  using TetKey = std::array<uint32_t, 5>;  // the sorted vertex ids, then the tet
  std::vector<TetKey> keys = sortedByVertex<TetKey>(
      m, n,
      [&](size_t t, const auto& emit) {
        if (flags[t] & 8) return;
        TetKey k{raw.tets[4 * t], raw.tets[4 * t + 1], raw.tets[4 * t + 2], raw.tets[4 * t + 3],
                 static_cast<uint32_t>(t)};
        std::sort(k.begin(), k.begin() + 4);
        emit(k);
      },
      [](const TetKey& k) { return k[0]; });
  std::vector<uint8_t> drop(m, 0);
  for (size_t i = 1; i < keys.size(); ++i)
    if (std::equal(keys[i].begin(), keys[i].begin() + 4, keys[i - 1].begin())) drop[keys[i][4]] = 1;
  keys.clear();
  keys.shrink_to_fit();

  std::vector<uint32_t> origin;  // kept tet -> raw tet, for error messages
  origin.reserve(m);
  for (size_t t = 0; t < m; ++t) {
    if (flags[t] & 8) {
      ++mesh.report.repeatedIndexTets;
      continue;
    }
    if (drop[t]) {
      ++mesh.report.duplicateTets;
      continue;
    }
    origin.push_back(static_cast<uint32_t>(t));
    mesh.report.flippedTets += (flags[t] & 1) != 0;
    mesh.report.zeroVolumeTets += (flags[t] & 2) != 0;
    mesh.report.nearDegenerateTets += (flags[t] & 4) != 0;
  }
  if (origin.empty()) throw InputError::inFile(raw.source, "no valid tetrahedra (all repeat a vertex index)");
  const size_t kept = origin.size();
  mesh.tets.resize(kept);
  for (size_t t = 0; t < kept; ++t) {
    const uint32_t* q = &raw.tets[4 * origin[t]];
    mesh.tets[t] = glm::uvec4(q[0], q[1], q[2], q[3]);
  }
  std::vector<uint8_t> zeroVolume(kept);
  for (size_t t = 0; t < kept; ++t) zeroVolume[t] = (flags[origin[t]] & 2) != 0;

  // Normalise into the unit cube centred at the origin.
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (size_t v = 0; v < n; ++v) {
    lo = glm::min(lo, pos(static_cast<uint32_t>(v)));
    hi = glm::max(hi, pos(static_cast<uint32_t>(v)));
  }
  mesh.dataMin = lo;
  mesh.dataMax = hi;
  double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  mesh.normalization.center = 0.5 * (lo + hi);
  mesh.normalization.scale = extent > 0 ? 1.0 / extent : 1.0;
  mesh.positions.resize(n);
  for (size_t v = 0; v < n; ++v) mesh.positions[v] = glm::vec3(mesh.normalization.toUnit(pos(static_cast<uint32_t>(v))));
  mesh.fields.reserve(raw.fields.size());
  for (RawField& f : raw.fields) {
    Field out;
    out.name = f.name;
    out.values.assign(f.values.begin(), f.values.end());
    auto [mn, mx] = std::minmax_element(out.values.begin(), out.values.end());
    if (mn != out.values.end()) {
      out.minValue = *mn;
      out.maxValue = *mx;
    }
    mesh.fields.push_back(std::move(out));
    f.values = {};
  }
  mesh.times.validate = timer.seconds();

  // Face adjacency by sorting face keys (sortedByVertex: by their smallest vertex first).
  timer.reset();
  std::vector<FaceRecord> faces = sortedByVertex<FaceRecord>(
      kept, n,
      [&mesh](size_t t, const auto& emit) {
        for (uint32_t i = 0; i < 4; ++i) {
          const auto& fv = kFaceVertices[i];
          uint32_t a = mesh.tets[t][fv[0]], b = mesh.tets[t][fv[1]], c = mesh.tets[t][fv[2]];
          if (a > b) std::swap(a, b);
          if (b > c) std::swap(b, c);
          if (a > b) std::swap(a, b);
          emit(FaceRecord{{a, b, c}, faceCode(static_cast<uint32_t>(t), i)});
        }
      },
      [](const FaceRecord& f) { return f.v[0]; });
  mesh.neighbors.assign(4 * kept, kBoundary);
  auto faceOrientation = [&](uint32_t code) {
    const auto& fv = kFaceVertices[codeFace(code)];
    const glm::uvec4& q = mesh.tets[codeTet(code)];
    return sortParity(q[fv[0]], q[fv[1]], q[fv[2]]);
  };
  for (size_t i = 0; i < faces.size();) {
    size_t j = i + 1;
    while (j < faces.size() && faces[j].sameFace(faces[i])) ++j;
    if (j - i == 2) {
      uint32_t a = faces[i].code, b = faces[i + 1].code;
      mesh.neighbors[a] = b;
      mesh.neighbors[b] = a;
      if (faceOrientation(a) == faceOrientation(b) && !zeroVolume[codeTet(a)] && !zeroVolume[codeTet(b)])
        ++mesh.report.sameSideFacePairs;
    } else if (j - i > 2) {
      std::string msg = "face (" + std::to_string(faces[i].v[0]) + " " + std::to_string(faces[i].v[1]) + " " +
                        std::to_string(faces[i].v[2]) + ") is shared by " + std::to_string(j - i) +
                        " tets (at most 2 allowed):";
      for (size_t k = i; k < j && k < i + 4; ++k) msg += " [" + raw.describeTet(origin[codeTet(faces[k].code)]) + "]";
      throw InputError(msg);
    } else {
      mesh.boundaryFaces.push_back(faces[i].code);
    }
    i = j;
  }
  faces.clear();
  faces.shrink_to_fit();
  std::sort(mesh.boundaryFaces.begin(), mesh.boundaryFaces.end());

  // Boundary components (faces connected through shared vertices) and unused vertices.
  UnionFind uf(n);
  std::vector<uint8_t> onBoundary(n, 0);
  for (uint32_t code : mesh.boundaryFaces) {
    const auto& fv = kFaceVertices[codeFace(code)];
    const glm::uvec4& q = mesh.tets[codeTet(code)];
    uf.unite(q[fv[0]], q[fv[1]]);
    uf.unite(q[fv[0]], q[fv[2]]);
    for (int k = 0; k < 3; ++k) onBoundary[q[fv[k]]] = 1;
  }
  for (size_t v = 0; v < n; ++v)
    if (onBoundary[v] && uf.find(static_cast<uint32_t>(v)) == v) ++mesh.boundaryComponents;
  std::vector<uint8_t> used(n, 0);
  for (const glm::uvec4& q : mesh.tets)
    for (int k = 0; k < 4; ++k) used[q[k]] = 1;
  mesh.report.unusedVertices = static_cast<uint64_t>(std::count(used.begin(), used.end(), 0));
  mesh.times.adjacency = timer.seconds();

  timer.reset();
  mesh.computeGeometry();
  mesh.times.geometry = timer.seconds();
  return mesh;
}

void TetMesh::computeGeometry() {
  const size_t m = tets.size();
  barycentric.assign(m, glm::mat3(0.0f));
  insphere.assign(m, 0.0f);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const glm::uvec4& q = tets[t];
      glm::dvec3 p0(positions[q[0]]);
      glm::dvec3 a = glm::dvec3(positions[q[1]]) - p0, b = glm::dvec3(positions[q[2]]) - p0,
                 c = glm::dvec3(positions[q[3]]) - p0;
      double d = det3(a, b, c);
      double l2 = std::max({glm::dot(a, a), glm::dot(b, b), glm::dot(c, c), glm::dot(b - a, b - a),
                            glm::dot(c - a, c - a), glm::dot(c - b, c - b)});
      if (std::abs(d) <= kZeroVolumeRelTol * l2 * std::sqrt(l2)) continue;  // zero-volume policy
      barycentric[t] = glm::mat3(glm::inverse(glm::dmat3(a, b, c)));
      glm::dvec3 ab = glm::cross(a, b), bc = glm::cross(b, c), ca = glm::cross(c, a);
      double area2 = glm::length(ab) + glm::length(bc) + glm::length(ca) + glm::length(ab + bc + ca);
      insphere[t] = static_cast<float>(std::abs(d) / area2);
    }
  });
}

RawMesh TetMesh::toRaw() const {
  RawMesh raw;
  raw.source = source;
  raw.positions.resize(3 * positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    glm::dvec3 p = normalization.toData(glm::dvec3(positions[v]));
    raw.positions[3 * v] = p.x;
    raw.positions[3 * v + 1] = p.y;
    raw.positions[3 * v + 2] = p.z;
  }
  raw.tets.resize(4 * tets.size());
  for (size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 4; ++k) raw.tets[4 * t + k] = tets[t][k];
  for (const Field& f : fields) raw.fields.push_back(RawField{f.name, std::vector<double>(f.values.begin(), f.values.end())});
  return raw;
}

FieldGradients computeGradients(const TetMesh& mesh, int field) {
  FieldGradients g;
  g.field = field;
  const std::vector<float>& s = mesh.fields.at(static_cast<size_t>(field)).values;
  const size_t m = mesh.tetCount(), n = mesh.vertexCount();
  g.tetGradient.assign(m, glm::vec3(0.0f));
  std::vector<double> volume(m, 0.0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const glm::uvec4& q = mesh.tets[t];
      if (mesh.insphere[t] == 0.0f) continue;  // zero-volume: no gradient, no weight
      const double s0 = s[q[0]];
      glm::dvec3 ds{s[q[1]] - s0, s[q[2]] - s0, s[q[3]] - s0};
      // E^T g = ds with E = [v1-v0, v2-v0, v3-v0]; B = E^-1, so g = B^T ds.
      g.tetGradient[t] = glm::vec3(glm::transpose(glm::dmat3(mesh.barycentric[t])) * ds);
      glm::dvec3 p0(mesh.positions[q[0]]);
      volume[t] = det3(glm::dvec3(mesh.positions[q[1]]) - p0, glm::dvec3(mesh.positions[q[2]]) - p0,
                       glm::dvec3(mesh.positions[q[3]]) - p0) / 6.0;
    }
  });
  // Serial, in tet order: the sums do not depend on the thread count.
  std::vector<glm::dvec3> sum(n, glm::dvec3(0.0));
  std::vector<double> weight(n, 0.0);
  for (size_t t = 0; t < m; ++t) {
    double v = std::abs(volume[t]);
    if (v == 0) continue;
    glm::dvec3 gv = glm::dvec3(g.tetGradient[t]) * v;
    for (int k = 0; k < 4; ++k) {
      sum[mesh.tets[t][k]] += gv;
      weight[mesh.tets[t][k]] += v;
    }
  }
  g.vertexGradient.resize(n);
  for (size_t v = 0; v < n; ++v) g.vertexGradient[v] = weight[v] > 0 ? glm::vec3(sum[v] / weight[v]) : glm::vec3(0.0f);
  return g;
}

MemoryFootprint renderFootprint(const TetMesh& mesh) {
  const uint64_t m = mesh.tetCount(), n = mesh.vertexCount();
  MemoryFootprint f;
  // What stays while rendering (cli::prepareScene): per tet the walk record (4 vertex ids, 4
  // neighbour codes; the mesh's own tets and neighbours are released), the barycentric matrix
  // and the insphere radius; per vertex the position, one field, the walk's position-and-value
  // and the line test's gradient-and-radius (the Green-Gauss gradients themselves are released:
  // that record holds them); per boundary face its code and Embree's triangle.
  f.totalBytes = m * (2 * sizeof(glm::uvec4) + sizeof(glm::mat3) + sizeof(float)) +
                 n * (sizeof(glm::vec3) + sizeof(float) + 2 * sizeof(glm::vec4)) +
                 mesh.boundaryFaces.size() * (sizeof(uint32_t) + 3 * sizeof(uint32_t));
  f.bytesPerTet = m ? double(f.totalBytes) / double(m) : 0.0;
  return f;
}

QualityRange tetQuality(const TetMesh& mesh) {
  std::vector<double> q(mesh.tetCount());
  for (size_t t = 0; t < q.size(); ++t) {
    const glm::uvec4& v = mesh.tets[t];
    double l2 = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        glm::dvec3 e = glm::dvec3(mesh.positions[v[i]]) - glm::dvec3(mesh.positions[v[j]]);
        l2 = std::max(l2, glm::dot(e, e));
      }
    q[t] = l2 > 0 ? mesh.insphere[t] / std::sqrt(l2) : 0.0;
  }
  QualityRange r;
  if (q.empty()) return r;
  auto [mn, mx] = std::minmax_element(q.begin(), q.end());
  r.min = *mn;
  r.max = *mx;
  r.slivers = uint64_t(std::count_if(q.begin(), q.end(), [](double x) { return x < kSliverQuality; }));
  std::nth_element(q.begin(), q.begin() + q.size() / 2, q.end());
  r.median = q[q.size() / 2];
  return r;
}

}  // namespace photic
