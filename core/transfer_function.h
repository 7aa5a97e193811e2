#pragma once
// Piecewise-linear transfer function over the scalar, and its partial pre-integration
// (Moreland and Angel 2004).
//
// Model: emission-absorption with colour C(s) (rgb in [0,1]) and attenuation tau(s)
// (per unit length in unit-cube coordinates: a segment of length D at constant tau has
// opacity 1 - exp(-tau D), whatever the mesh resolution). The light of a segment is
// I = int_0^D C(t) tau(t) T(t) dt with T(t) = exp(-int_0^t tau); alpha = 1 - T(D).
// Results are premultiplied RGBA, composited front to back.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace photic {

struct TfPoint {
  float value;       // scalar
  glm::vec3 color;   // rgb in [0,1]
  float attenuation; // tau >= 0, per unit-cube length
};

class TransferFunction {
 public:
  TransferFunction() = default;  // no points: eval gives black with tau 0
  // points: at least one, values strictly increasing after sorting (InputError otherwise).
  explicit TransferFunction(std::vector<TfPoint> points);

  // C and tau at s; constant beyond the first and last control points.
  TfPoint eval(float s) const;
  const std::vector<TfPoint>& points() const { return points_; }
  float maxAttenuation() const;
  // True when tau is zero everywhere in [lo, hi] (empty-space skipping).
  bool transparentOver(float lo, float hi) const;

 private:
  std::vector<TfPoint> points_;
};

// Named colour maps (viridis, magma, inferno, plasma, cividis, cool-warm, gray). The scene
// places the samples as control points over [lo, hi], attenuation from opacity points.
std::vector<std::string> colormapNames();
// count colours at t = i / (count - 1) over the map (t = 0.5 for count 1), interpolated
// linearly between its anchors. InputError for an unknown name (listing the known ones) or
// count < 1.
std::vector<glm::vec3> colormapSamples(const std::string& name, int count);

enum class Integrator { Table, Exact };

class PreIntegrator {
 public:
  // tableSize: resolution of the Psi table along each axis (>= 2, InputError otherwise).
  explicit PreIntegrator(TransferFunction tf, int tableSize = kBuiltPsiSize);

  // Premultiplied RGBA of a straight segment of length D (unit-cube) along which the
  // scalar goes linearly from sf to sb. The segment is split at the TF's control points so
  // that C and tau are linear on each piece; pieces composite front to back, from sf towards
  // sb (sb < sf is a ray going down the scalar). length <= 0 gives 0. No allocation, no
  // exceptions: the per-cell call.
  glm::vec4 segment(float sf, float sb, float length) const;
  // The same along a ray, where each segment starts at the scalar the last one ended at:
  // piece is pieceOf(sf) on entry (or -1: not known) and pieceOf(sb) on return, so a segment
  // within one piece of the TF costs two comparisons to classify. Same result as segment().
  glm::vec4 segment(float sf, float sb, float length, int& piece) const;
  // The index of the first control point above s (the TF's piece s lies in, 0 and n outside).
  int pieceOf(float s) const { return upperBound(s); }
  // segment() for the pieces its inline fast path does not take.
  glm::vec4 segmentGeneral(float sf, float sb, float length) const;
  // segment() across more than one control point: sf's piece i, sb's piece k (|k - i| > 1).
  glm::vec4 segmentAcross(float sf, float sb, float length, int i, int k) const;
  // The same with Psi computed exactly for each piece (reference mode, slower).
  glm::vec4 segmentExact(float sf, float sb, float length) const;

  // Psi(tau_f D, tau_b D) = (1/D) int_0^D T(t) dt by table lookup (bilinear, within 6e-6 of
  // exact at size 512 over the whole domain) / exactly
  // (composite Gauss-Legendre, absolute error < 2e-14).
  float psiTable(float tauFD, float tauBD) const;
  static double psiExact(double tauFD, double tauBD);

  const TransferFunction& transferFunction() const { return tf_; }
  int tableSize() const { return size_; }

  // Piece i (between points i-1 and i) in one record for the per-cell fast path.
  struct Piece {
    float lo, hi;              // the piece holds lo <= s < hi
    float base, inv;           // C and tau are linear in u = (s - base) * inv
    float tau0, dtau;          // tau = tau0 + u dtau
    glm::vec3 c0, dc;          // C = c0 + u dc
    bool transparent;          // tau = 0 all over the piece: the segment adds nothing
  };
  // For the walk's vector code (render/packet_walk.inc), which integrates thin segments
  // within one piece or across one control point as segment() does, bit for bit, and hands
  // the rest to segment().
  const Piece& piece(int i) const { return pieces_[size_t(i)]; }
  int pieceCount() const { return static_cast<int>(pieces_.size()); }

  // The Psi table of size n (psi_ below), shared by every PreIntegrator of that size while
  // one of them, or a holder of what this returns, keeps it: a scene's preparation computes
  // it while the mesh loads (it does not depend on the mesh or the TF). Of size
  // kBuiltPsiSize, in an executable that embeds the build's table (builtPsiTable), a copy of
  // that one.
  static std::shared_ptr<const std::vector<float>> psiTableOfSize(int n);
  // The table of size n computed (row j: tau_b D at coordinate j / (n - 1), column i: tau_f D;
  // node n - 1, tau D infinite, left at 0), in parallel.
  static std::vector<float> computePsiTable(int n);
  // The default table size (RenderSettings::tableSize), whose table the build computes once
  // (core/psi_table) and the executables embed.
  static constexpr int kBuiltPsiSize = 512;
  // That table where this executable embeds it (photic, the tests, the benchmarks), else null
  // (photic_psi_gen itself); null for every other n.
  static const float* builtPsiTable(int n);

 private:
  template <bool kExact>
  glm::vec4 integrate(float sf, float sb, float length) const;

  TransferFunction tf_;
  int size_;
  std::vector<float> invSpan_;  // invSpan_[i] = 1 / (v[i] - v[i-1]) (i >= 1): no division per cell
  // pieces_[i] for 0 <= i <= n: piece i between points i-1 and i; pieces 0 and n are the
  // constant ends below the first and above the last point (inv = 0).
  std::vector<Piece> pieces_;
  // The thin-piece integral of piece p from sf to sb (both inside it), or false when the
  // segment is too thick for the series.
  bool thinSegment(const Piece& p, float sf, float sb, float length, glm::vec4& out) const;
  // psi_[j * size_ + i], i from the front tauD, j from the back; node i at
  // w = i / (size_ - 1) with w = 1 - (1 - gamma)^(1/4) = 1 - (1 + tauD)^(-1/4),
  // gamma = tauD / (1 + tauD): gamma warped so that Psi ~ sqrt(1 - gamma) near gamma = 1 is
  // smooth in w; the last node (tauD = infinity) holds Psi = 0. It depends on the size alone:
  // PreIntegrators of one size that exist together share one (a sweep that changes the TF
  // from frame to frame builds a PreIntegrator per frame); psiData_ is its first element.
  std::shared_ptr<const std::vector<float>> psi_;
  const float* psiData_ = nullptr;
  // Control-point search in O(1): bucket k of kBuckets uniform buckets over [v0, v_last]
  // holds the index of the first point above the bucket's start.
  // Index of the first control point above s.
  int upperBound(float s) const;
  std::vector<uint16_t> bucket_;
  float bucketLo_ = 0, bucketScale_ = 0;
};

namespace detail {
// Thin pieces (the common case in a fine mesh): Psi from the Taylor series of exp(-phi) with
// phi(u) = a u + c u^2, c = (b - a) / 2, integrated term by term to third order; the first
// dropped term is below max(a, b)^4 / 120 < 1e-6 for max(a, b) < kThinPiece.
constexpr float kThinPiece = 0.1f;
// The same series collected in powers of a (half the operations of the form in c):
// 1 - a/3 - b/6 + a^2/15 + 3ab/40 + b^2/40 - a^3/105 - 29a^2b/1680 - ab^2/84 - b^3/336.
inline float thinPsi(float a, float b) {
  const float p0 = 1.0f + b * (-1.0f / 6.0f + b * (1.0f / 40.0f - b * (1.0f / 336.0f)));
  const float p1 = -1.0f / 3.0f + b * (3.0f / 40.0f - b * (1.0f / 84.0f));
  const float p2 = 1.0f / 15.0f - b * (29.0f / 1680.0f);
  return p0 + a * (p1 + a * (p2 - a * (1.0f / 105.0f)));
}
// Thinner pieces (the usual cell of a fine mesh): the same series to second order. The third-
// order terms dropped sum to at most max(a, b)^3 / 24 (their coefficients 1/105 + 29/1680 +
// 1/84 + 1/336 = 1/24), below 6.6e-7 for max(a, b) < kThinnerPiece; alpha = 1 - exp(-x) to
// third order, x^4 / 24 < 1.7e-8.
constexpr float kThinnerPiece = 0.025f;
inline float thinnerPsi(float a, float b) {
  return 1.0f + b * (-1.0f / 6.0f + b * (1.0f / 40.0f)) + a * (-1.0f / 3.0f + b * (3.0f / 40.0f) + a * (1.0f / 15.0f));
}
}  // namespace detail

inline int PreIntegrator::upperBound(float s) const {
  const std::vector<TfPoint>& pts = tf_.points();
  const int n = static_cast<int>(pts.size());
  int i;
  if (!(s >= bucketLo_)) {
    i = 0;  // below the first point (or NaN: the loop below settles it)
  } else {
    const float f = (s - bucketLo_) * bucketScale_;
    i = f < float(bucket_.size()) ? bucket_[static_cast<size_t>(f)] : n;
  }
  // The bucket's start may round either way: step back, then forward, to the exact answer.
  while (i > 0 && pts[size_t(i) - 1].value > s) --i;
  while (i < n && pts[size_t(i)].value <= s) ++i;
  return i;
}

// The fast path of the per-cell integrator, inline in the walk: a thin segment within one
// piece of the transfer function (no control point between sf and sb) is integrated here with
// the series above; everything else goes to segmentGeneral(). Both give the same integral.
[[gnu::always_inline]] inline bool PreIntegrator::thinSegment(const Piece& p, float sf, float sb, float length,
                                                                glm::vec4& out) const {
  if (p.transparent) {
    out = glm::vec4(0.0f);
    return true;
  }
  const float uf = (sf - p.base) * p.inv, ub = (sb - p.base) * p.inv;
  const float tauF = p.tau0 + uf * p.dtau;
  const float tauB = p.tau0 + ub * p.dtau;
  const float a = tauF * length, b = tauB * length;
  if (!(a < detail::kThinPiece && b < detail::kThinPiece)) return false;
  const float x = 0.5f * (a + b);
  float alpha, psi;
  if (a < detail::kThinnerPiece && b < detail::kThinnerPiece) {  // the same for every cell of a fine mesh
    alpha = x * (1.0f - x * (0.5f - x * (1.0f / 6.0f)));
    psi = detail::thinnerPsi(a, b);
  } else {
    alpha = x * (1.0f - x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f - x * (1.0f / 120.0f)))));
    psi = detail::thinPsi(a, b);
  }
  const float zeta = 1.0f - alpha;
  psi = std::min(std::max(psi, zeta), 1.0f);
  // cf (1 - psi) + cb (psi - zeta) with cf, cb = c0 + u dc, and 1 - zeta = alpha.
  out = glm::vec4(p.c0 * alpha + p.dc * (uf * (1.0f - psi) + ub * (psi - zeta)), alpha);
  return true;
}

[[gnu::always_inline]] inline glm::vec4 PreIntegrator::segment(float sf, float sb, float length) const {
  int piece = -1;
  return segment(sf, sb, length, piece);
}

[[gnu::always_inline]] inline glm::vec4 PreIntegrator::segment(float sf, float sb, float length, int& piece) const {
  const int i = piece >= 0 ? piece : upperBound(sf);
  const Piece& p = pieces_[size_t(i)];
  glm::vec4 out;
  if (sb >= p.lo && sb < p.hi) {  // pieceOf(sb) == i: one piece
    piece = i;
    if (length > 0.0f && thinSegment(p, sf, sb, length, out)) return out;
    return segmentGeneral(sf, sb, length);
  }
  // Into the next piece up or down (one control point crossed, the common case after one
  // piece): split there, each part by the series when thin. A part may have no length: a
  // segment that ends at a control point going up, or starts at one going down (an
  // isosurface hit where the isovalue is a control point, the rest of the segment after it).
  // The series gives that part 0 exactly, so the sum is the other part's.
  const bool up = sb >= p.hi;
  const int j = up ? i + 1 : i - 1;
  if (j >= 0 && j < static_cast<int>(pieces_.size())) {
    const Piece& q = pieces_[size_t(j)];
    if (sb >= q.lo && sb < q.hi) {
      piece = j;
      const float split = up ? p.hi : p.lo;
      const float d0 = length * ((split - sf) / (sb - sf)), d1 = length - d0;
      glm::vec4 front, back;
      if (length > 0.0f && d0 >= 0.0f && d1 >= 0.0f && thinSegment(p, sf, split, d0, front) &&
          thinSegment(q, split, sb, d1, back))
        return front + (1.0f - front.a) * back;
      return segmentGeneral(sf, sb, length);
    }
  }
  piece = upperBound(sb);
  return segmentAcross(sf, sb, length, i, piece);
}

// Brute-force quadrature of the same integral with n samples (midpoint rule on T and I),
// for tests.
glm::vec4 integrateSegmentBruteForce(const TransferFunction& tf, float sf, float sb, float length, int n);

}  // namespace photic
