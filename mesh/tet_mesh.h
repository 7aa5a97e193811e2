#pragma once
// TetMesh: a validated, positively oriented tetrahedral mesh with face adjacency, in
// unit-cube coordinates, ready for rendering. Built once from a RawMesh (or loaded from
// the binary .ptm format); afterwards everything only reads it.
//
// Conventions (see DESIGN.md):
// - positions: float, normalised: p_unit = (p_data - normalization.center) * normalization.scale,
//   so the bounding box is centred at the origin and its longest side is 1.
// - tets[t] = (v0, v1, v2, v3) with det[v1-v0, v2-v0, v3-v0] > 0 (zero-volume tets excepted).
// - local face i of a tet is the face opposite its vertex i; kFaceVertices[i] lists the
//   face's vertices in the order whose right-hand normal points out of the tet.
// - neighbors[4t+i] = (u << 2) | j when tet u lies across local face i of t and that face is
//   u's local face j; kBoundary when face i of t is on the boundary.
// - boundaryFaces: the (t << 2) | i codes of all boundary faces, in increasing order.
//
// Policy for zero-volume tets (|det| <= kZeroVolumeRelTol * (longest edge)^3), e.g. the 77 of
// Blunt Fin: they are KEPT, so that the adjacency stays conforming and a walk crosses them
// instead of leaking through a hole; they get a zero gradient, a zero barycentric matrix and
// a zero insphere radius, weigh nothing in the Green-Gauss sums, and are counted in the
// report. Tets that repeat a vertex index are dropped (they have no volume and no faces of
// their own), duplicate tets (the same four vertices) are dropped after the first.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "mesh/raw_mesh.h"

namespace photic {

constexpr uint32_t kBoundary = 0xFFFFFFFFu;
constexpr double kZeroVolumeRelTol = 1e-12;
// Outward-oriented vertex triples of the local faces of a positively oriented tet.
constexpr std::array<std::array<int, 3>, 4> kFaceVertices{{{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};

inline uint32_t faceCode(uint32_t tet, uint32_t face) { return (tet << 2) | face; }
inline uint32_t codeTet(uint32_t code) { return code >> 2; }
inline uint32_t codeFace(uint32_t code) { return code & 3u; }

struct Normalization {
  glm::dvec3 center{0.0};
  double scale = 1.0;  // unit-cube length per data length
  glm::dvec3 toUnit(const glm::dvec3& p) const { return (p - center) * scale; }
  glm::dvec3 toData(const glm::dvec3& p) const { return p / scale + center; }
};

struct Field {
  std::string name;
  std::vector<float> values;  // one per vertex
  float minValue = 0, maxValue = 0;
};

// What validation found and fixed; shown by `photic info`.
struct ValidationReport {
  uint64_t inputVertices = 0, inputTets = 0;
  uint64_t flippedTets = 0;         // orientation reversed (last two indices swapped)
  uint64_t zeroVolumeTets = 0;      // kept, see the policy above
  uint64_t repeatedIndexTets = 0;   // dropped
  uint64_t duplicateTets = 0;       // dropped
  uint64_t unusedVertices = 0;      // kept (indices stay those of the file), weigh nothing
  uint64_t nearDegenerateTets = 0;  // 6V / lmax^3 < 1e-6, zero-volume ones included
  uint64_t sameSideFacePairs = 0;   // two tets on the same side of a shared face (overlap)
  std::vector<std::string> notes;   // the reader's notes
};

struct StageTimes {
  double parse = 0, validate = 0, adjacency = 0, geometry = 0, gradients = 0;
};

class TetMesh {
 public:
  // Validates raw (InputError naming the file, line and element on bad input), fixes
  // orientation, drops what the policy drops, normalises, builds the adjacency and the
  // boundary, and computes the per-tet geometry.
  static TetMesh build(RawMesh raw);

  size_t vertexCount() const { return positions.size(); }
  size_t tetCount() const { return tets.empty() ? releasedTetCount_ : tets.size(); }

  // Frees tets and neighbors (32 bytes per tet) once a Renderer holds its own copy of them (its
  // walk records): for a mesh that is only rendered from then on. tetCount() keeps the count;
  // the writers, the validation and the extraction need a mesh that still has them.
  void releaseTopology();

  int findField(const std::string& name) const;
  // Index of the field named name, or 0 for "" (the first field). InputError listing the
  // fields otherwise (also when the mesh has none).
  int fieldIndex(const std::string& name) const;

  // Per-tet geometry (independent of the field): barycentric matrix and insphere radius.
  void computeGeometry();

  // A copy in the data's own coordinates, for the writers.
  RawMesh toRaw() const;

  std::string source;
  std::vector<glm::vec3> positions;     // unit-cube coordinates
  std::vector<glm::uvec4> tets;         // vertex indices
  std::vector<uint32_t> neighbors;      // 4 per tet, see above
  std::vector<uint32_t> boundaryFaces;  // face codes
  uint32_t boundaryComponents = 0;      // boundary faces connected through shared vertices
  std::vector<Field> fields;
  Normalization normalization;
  glm::dvec3 dataMin{0.0}, dataMax{0.0};  // bounding box in data coordinates

  // barycentric[t] = B = [v1-v0, v2-v0, v3-v0]^-1 (column vectors); (l1,l2,l3) = B (x - v0),
  // l0 = 1 - l1 - l2 - l3. Zero for zero-volume tets.
  std::vector<glm::mat3> barycentric;
  // insphere[t] = 6V / (|a| + |b| + |c| + |a+b+c|), a, b, c the cross products of the edge
  // vectors from v0 (= 3V / total face area). Unit-cube length.
  std::vector<float> insphere;

  ValidationReport report;
  StageTimes times;

 private:
  size_t releasedTetCount_ = 0;
};

// The gradients of one field, in field units per unit-cube length.
struct FieldGradients {
  int field = -1;
  std::vector<glm::vec3> tetGradient;     // constant gradient of the linear field in each tet
  std::vector<glm::vec3> vertexGradient;  // Green-Gauss: sum_i V_i g_i / sum_i V_i over incident tets
};

// Per-tet gradients from the 3x3 system of edge vectors (solved through B^T) and the
// volume-weighted vertex gradients, divided by the total incident volume (zero at unused
// vertices).
FieldGradients computeGradients(const TetMesh& mesh, int field);

// Bytes per tet of what the renderer keeps resident for one field (cli::prepareScene releases
// the rest): the walk record (vertex ids and neighbour codes), barycentric matrix and insphere
// radius per tet (72); positions, the field's values, the walk's (position, value) and the line
// test's (gradient, radius) per vertex (48; the vertex gradients are released, the line test
// holds a copy); boundary face codes and Embree's index buffer (16 per boundary face); shared
// out over the tets. Embree's own BVH is not included (render --stats reports the entry scene).
struct MemoryFootprint {
  uint64_t totalBytes = 0;
  double bytesPerTet = 0;
};
MemoryFootprint renderFootprint(const TetMesh& mesh);

// Tet quality: insphere radius over the longest edge (a regular tet has 1/(2 sqrt 6) ~ 0.204).
// Slivers (and other flat tets: caps, needles) are those below a tenth of the regular tet's,
// the cells a Delaunay mesh of scattered points is full of and a quality mesher removes.
constexpr double kSliverQuality = 0.02;
struct QualityRange {
  double min = 0, median = 0, max = 0;
  uint64_t slivers = 0;  // tets with quality < kSliverQuality
};
QualityRange tetQuality(const TetMesh& mesh);

}  // namespace photic
