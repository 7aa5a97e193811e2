#pragma once
// Photic extremum lines (PELs) at isosurface hits, evaluated while the ray walks: the
// algorithm of the paper's sections V-VI (docs/pel.md has the formulas and the choices).
//
// At a hit x in tet T on an isosurface, with one point light at the eye (plus optional
// auxiliary point lights):
//   I(p)   = |n(p) . l(p)|, n the normalised barycentric blend of the Green-Gauss vertex
//            gradients of the tet containing p, l the unit vector from p to the light;
//   grad I = tangential central differences at p +- delta u, p +- delta v, (u, v) a tangent
//            basis of n(p), delta = alpha * r(p); one-sided where a sample point lies outside
//            the mesh. r(p): the insphere radius of the tet containing p (the paper, spacing
//            "tet"), or by default ("smooth") the barycentric blend at p of the vertices' mean
//            insphere radii, which does not jump from tet to tet on irregular meshes;
//   w = grad I(x) / |grad I(x)|, v0 = |grad I(x - gamma w)|, v1 = |grad I(x)|,
//   v2 = |grad I(x + gamma w)|, gamma = beta * d_p, d_p the pixel size at x;
//   strength = v1 - max(v0, v2); scaled = strength * (kPelReferencePixel / d_p)^2.
// A line where the chosen measure exceeds epsilon. All lengths in unit-cube coordinates.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/scene.h"
#include "mesh/tet_mesh.h"

namespace photic {

// The pixel size at which `scaled` equals the paper's strength: a 512-pixel image across the
// unit cube. On a smooth line the strength falls as d_p^2 (it is a second difference of
// |grad I| over gamma = beta d_p), so scaled keeps its value at every image size.
constexpr float kPelReferencePixel = 1.0f / 512.0f;
// Point-location walks stop after this many cells (the sample is then treated as outside).
constexpr int kPelMaxLocateSteps = 64;

// The parameters of one isosurface's lines, in unit-cube coordinates.
struct PelSpec {
  bool enabled = false;
  float alpha = 4.0f, beta = 3.0f, epsilon = kPelDefaultEpsilonScaled;
  PelTest test = PelTest::Scaled;
  // Beyond the paper: where gamma < delta, also require v1 >= |grad I(x +- delta w)|, so
  // that maxima finer than the derivative stencil (cell-interface noise) are not lines.
  bool stencilFilter = true;
  PelSpacing spacing = PelSpacing::Smooth;
  // false: once one side point rules a hit out, the other is skipped, and the strength
  // reported there is an upper bound (v1 - v_side); true: both always (for strength layers).
  bool exactStrength = false;
  glm::vec3 color{0.0f};
  float opacity = 1.0f;
  std::vector<glm::vec3> lights;  // auxiliary point lights; the eye light is always used
};

// Per-thread counters of the PEL work (summed in a fixed order by the renderer).
struct PelStats {
  uint64_t evaluations = 0;    // hits where the test ran
  uint64_t lines = 0;          // hits that are on a line
  uint64_t locates = 0;        // point locations
  uint64_t locateSteps = 0;    // cells visited by them
  uint64_t outside = 0;        // samples outside the mesh (one-sided differences)
  void add(const PelStats& o) {
    evaluations += o.evaluations;
    lines += o.lines;
    locates += o.locates;
    locateSteps += o.locateSteps;
    outside += o.outside;
  }
};

struct PelResult {
  bool valid = false;     // false: no gradient of I, or no neighbour sample inside the mesh
  bool line = false;
  float strength = 0.0f;  // v1 - max(v0, v2) (the eye light's, or the largest over the lights)
  float scaled = 0.0f;    // strength * (kPelReferencePixel / d_p)^2
};

// What the last evaluations in the same tile leave for the next: their centre stencils'
// sample points and tets, the last kSlots of them. A new stencil's walks start at the tets
// of the one whose centre lies nearest, where its points lie close to the new ones (one cell
// away, mostly, instead of the stencil spacing from the hit's tet). One per tile, filled in
// the tile's fixed order of evaluations: the result never depends on the thread count.
struct PelHint {
  // 16: a batch of vector tests (PelDetector::evaluateAll) reads the one before it, the 16
  // hits tested just before (two rows of an 8x8 tile's pixels, where each ray has one).
  static constexpr int kSlots = 16;
  int used = 0, next = 0;
  // Slot by slot, each coordinate in an array of its own (the vector test reads each as one
  // register): the centres, and each stencil sample k's point and tet (kBoundary where it lies
  // outside). The points and tets of the slots from used on are unset, and not read.
  alignas(64) float cx[kSlots] = {}, cy[kSlots] = {}, cz[kSlots] = {};
  alignas(64) float px[4][kSlots], py[4][kSlots], pz[4][kSlots];
  alignas(64) uint32_t tet[4][kSlots];
  glm::vec3 point(int slot, int k) const { return glm::vec3(px[k][slot], py[k][slot], pz[k][slot]); }
};

// One line test for PelDetector::evaluateAll: the hit x in tet, d_p at x.
struct PelQuery {
  glm::vec3 x{0.0f};
  uint32_t tet = kBoundary;
  float pixelSize = 0.0f;
};

class PelDetector {
 public:
  // Keeps references and pointers; needs mesh.barycentric and mesh.insphere
  // (TetMesh::computeGeometry). cells: the walk's per-tet records, 2 uvec4 per tet (the 4
  // vertex ids, then the 4 neighbour codes as in TetMesh::neighbors), so that a location step
  // reads one cache line for both; vertices: its vertex records (position, then anything),
  // so that a position is one 16-byte load. Both must outlive the detector.
  PelDetector(const TetMesh& mesh, const FieldGradients& gradients, const glm::uvec4* cells,
              const glm::vec4* vertices);

  // Per vertex, the Green-Gauss gradient (xyz) and the mean insphere radius of the incident
  // tets (w). The renderer's isosurface normals read these gradients too, so that a line
  // test's first location finds the hit's vertices in the cache.
  const glm::vec4* vertexData() const { return vertexData_.data(); }

  // x: the hit (unit cube), in tet; eye: the PEL light at the viewer; pixelSize: d_p at x.
  // hint (optional): the tile's last evaluations (PelHint), updated.
  PelResult evaluate(const glm::vec3& x, uint32_t tet, const glm::vec3& eye, float pixelSize, const PelSpec& spec,
                     PelStats& stats, PelHint* hint = nullptr) const;

  // evaluate() on queries[0, n) in order, results in out[i]. Where the CPU has AVX-512 (and
  // the spec one light and exactStrength off), up to 16 tests at a time in vector lanes, the
  // same operations in the same order as evaluate(): the same results wherever the walks meet
  // the same tets. The hint is what differs: the tests of one batch all start their stencils'
  // walks from the hint as it was before the batch, and give it their stencils after it, in
  // order. Elsewhere one evaluate() after another, as the one-ray walk has them.
  void evaluateAll(const PelQuery* queries, size_t n, const glm::vec3& eye, const PelSpec& spec, PelStats& stats,
                   PelHint* hint, PelResult* out) const;
  // Whether evaluateAll can run tests in vector lanes on this CPU.
  static bool vectorTestsAvailable();

  // The tet containing p, walking the adjacency from `start` towards the most negative
  // barycentric coordinate; kBoundary when the walk leaves the mesh or runs out of steps.
  // On success grad is the blended vertex gradient at p, and *radius (when given) the blended
  // vertex radius.
  uint32_t locate(const glm::vec3& p, uint32_t start, glm::vec3& grad, PelStats& stats, float* radius = nullptr) const;

 private:
  struct Sample {
    uint32_t tet = kBoundary;
    glm::vec3 p{0.0f}, grad{0.0f};
    float radius = 0.0f;
  };
  struct Stencil;
  enum class Step { Found, Moved, Outside };
  struct Records;
  Records records() const;
  // One step of a location walk towards p from tet t (previous: the tet it came from). Found:
  // blend = the blended (gradient, radius) at p. Moved: t is the next tet.
  static Step step(const Records& r, const glm::vec3& p, uint32_t& t, uint32_t& previous, glm::vec4& blend);
  // The stencil's samples in `mask` (bit k: sample k) located at once (interleaved walks) from
  // st.start; st.tet[k] = kBoundary and st.inside[k] = false where outside.
  void locateSamples(Stencil& st, unsigned mask, PelStats& stats) const;
  // The stencil's basis, spacing, sample points and walk starts, nothing located yet.
  // near: a stencil a few pixels away whose basis and tets to follow; else hint (if any) gives
  // the walks' starts (its stencil with the nearest centre, where a point lies within one
  // spacing of this stencil's).
  void placeStencil(const Sample& center, const PelSpec& spec, Stencil& st, const Stencil* near,
                    const PelHint* hint) const;
  // placeStencil, all four samples located, and the stencil given to hint (if any).
  void buildStencil(const Sample& center, Stencil& st, const PelSpec& spec, PelStats& stats,
                    PelHint* hint) const;
  // dI along the stencil's pair (plus, minus) of samples, over the spacing: central where both
  // are inside, one-sided where one is, 0 where neither. I0 = I at the centre.
  static float pairDerivative(const Stencil& st, const float I[4], float I0, int plus, int minus);
  // grad I at the stencil's centre from its samples (central differences), I0 = I at the
  // centre. With curvature set, also d2I/dw2 along w = grad I / |grad I| from the same
  // samples (the uu and vv differences; no uv term, so an estimate), 0 unless all four samples
  // are inside.
  static glm::vec3 illuminationGradient(const Stencil& st, const glm::vec3& light, float I0, bool& ok,
                                        float* curvature = nullptr);
  // The larger |grad I| of the two side points x -+ d w (centre: the hit's located sample),
  // firstSign's side first; -inf where neither is inside the mesh. With stopEarly, once one
  // side rules the line out (v1 - v_side is an upper bound of the strength, against
  // measureScale and spec.epsilon), the other is not evaluated. near: as placeStencil's.
  float sideMax(const Sample& centre, const glm::vec3& x, const glm::vec3& w, float v1, float d, float firstSign,
                bool stopEarly, const Stencil* near, const glm::vec3& light, float measureScale, const PelSpec& spec,
                PelStats& stats) const;
  // A hit that passed the line test and waits for the stencil filter (spec.stencilFilter,
  // gamma < delta): its two sides at d = delta, neither above v1 for a line.
  struct FilterCase {
    glm::vec3 x, w;
    uint32_t tet;  // the centre's
    float v1, d, firstSign, measureScale;
    size_t test;   // its index in evaluateAll's queries
  };
  // A batch's centres located by the batch before (evaluate16), as its lanes hold them: tet,
  // blended gradient and radius, cells walked per lane, the lanes found and those odd.
  struct Centres {
    alignas(64) int32_t tet[16];
    alignas(64) float grad[3][16];
    alignas(64) float radius[16];
    alignas(64) int32_t steps[16];
    uint16_t inside = 0, odd = 0;
    bool given = false;
  };
  // Up to 16 of evaluateAll's tests in vector lanes (AVX-512): results in out[i] for the lanes
  // not returned; the returned lanes (a degenerate tet met, or a zero spacing) are left for
  // evaluate(). The hint is read before and updated after, in lane order. The tests that pass
  // and need the stencil filter get line = true and join filter (base: queries' index of 0).
  // pairSides: both side points located at once (for lanes that may not need the second);
  // secondSides: set to the lanes that went on to the second side. centres: in, this batch's
  // where given; out, the next batch's (its nextCount queries at next), located beside this
  // batch's first side point, whose walk alone waited on its chain of loads (item 68 of
  // docs/performance.md); not given where this batch walks no side point.
  uint32_t evaluate16(const PelQuery* queries, int n, const glm::vec3& eye, const PelSpec& spec,
                      PelStats& stats, PelHint* hint, PelResult* out, size_t base,
                      std::vector<FilterCase>& filter, bool pairSides, int& secondSides, Centres& centres,
                      const PelQuery* next, int nextCount) const;
  // The stencil filter of up to 16 cases in vector lanes: rejected[i] where a side's |grad I|
  // exceeds v1. The returned lanes (a degenerate tet met) are left for sideMax().
  uint32_t filter16(const FilterCase* cases, int n, const glm::vec3& eye, const PelSpec& spec, PelStats& stats,
                    bool* rejected) const;

  const TetMesh& mesh_;
  const glm::uvec4* cells_;
  const glm::vec4* vertices_;
  // Per vertex, what a located sample blends: the Green-Gauss gradient (xyz) and the mean
  // insphere radius of the incident tets (w), in one load.
  std::vector<glm::vec4> vertexData_;
};

}  // namespace photic
