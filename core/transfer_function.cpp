#include "core/transfer_function.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <type_traits>
#include <utility>

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "core/error.h"

namespace photic {

namespace {

std::string formatValue(float v) {
  std::ostringstream os;
  os.precision(9);
  os << v;
  return os.str();
}

// Index of the first point with value > s (points sorted by value). Branch-free: the loop runs
// ceil(log2 n) times whatever s is, so it never mispredicts in the per-cell loop.
inline int upperBound(const TfPoint* p, int n, float s) {
  if (n == 0) return 0;
  const TfPoint* base = p;
  for (int len = n; len > 1;) {
    const int half = len >> 1;
    base = base[half].value <= s ? base + half : base;
    len -= half;
  }
  return static_cast<int>(base - p) + (base->value <= s ? 1 : 0);
}

// C and tau at s, given i: v[i-1] <= s <= v[i] (i == 0 or n: clamped to the ends). invSpan
// (1 / (v[i] - v[i-1])) replaces the division in float; the reference path divides in double.
template <typename R>
inline void evalAt(const TfPoint* p, const float* invSpan, int n, int i, float s, glm::vec<3, R>& c, R& tau) {
  if (i <= 0) {
    c = glm::vec<3, R>(p[0].color);
    tau = R(p[0].attenuation);
  } else if (i >= n) {
    c = glm::vec<3, R>(p[n - 1].color);
    tau = R(p[n - 1].attenuation);
  } else {
    const TfPoint& a = p[i - 1];
    const TfPoint& b = p[i];
    R t;
    if constexpr (std::is_same_v<R, float>) t = (s - a.value) * invSpan[i];
    else t = (R(s) - R(a.value)) / (R(b.value) - R(a.value));
    c = glm::vec<3, R>(a.color) + t * (glm::vec<3, R>(b.color) - glm::vec<3, R>(a.color));
    tau = R(a.attenuation) + t * (R(b.attenuation) - R(a.attenuation));
  }
}

// alpha = 1 - exp(-x) and zeta = exp(-x). In float, expf is ~3x cheaper than expm1f; a series
// keeps alpha's relative accuracy for thin pieces.
inline void transmittance(double x, double& alpha, double& zeta) {
  alpha = -std::expm1(-x);
  zeta = std::exp(-x);
}
inline void transmittance(float x, float& alpha, float& zeta) {
  if (x < 0.1f) {
    // Thin pieces, the common case: alpha = 1 - exp(-x) by its series (no exp, no
    // cancellation); the first dropped term is below x^6 / 720 < 2e-9.
    alpha = x * (1.0f - x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f - x * (1.0f / 120.0f)))));
    zeta = 1.0f - alpha;
    return;
  }
  zeta = std::exp(-x);
  alpha = 1.0f - zeta;
}

// 16-point Gauss-Legendre nodes and weights on [-1, 1], by Newton on P_16.
constexpr int kGaussN = 16;
struct GaussLegendre {
  std::array<double, kGaussN> x{}, w{};
  GaussLegendre() {
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < kGaussN; ++i) {
      double z = std::cos(pi * (i + 0.75) / (kGaussN + 0.5));
      // P_N(z) and its derivative by the three-term recurrence.
      auto legendre = [](double z, double& derivative) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= kGaussN; ++k) {
          const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        derivative = kGaussN * (z * p1 - p0) / (z * z - 1.0);
        return p1;
      };
      double dp = 1.0;
      for (int iter = 0; iter < 100; ++iter) {
        const double dz = legendre(z, dp) / dp;
        z -= dz;
        if (std::fabs(dz) < 1e-15) break;
      }
      legendre(z, dp);
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

const GaussLegendre& gaussLegendre() {
  static const GaussLegendre gl;
  return gl;
}

// Table coordinate of tau*D: w = 1 - (1 + x)^(-1/4) = 1 - (1 - gamma)^(1/4), gamma = x/(1+x).
// Plain gamma puts Psi(0, x) ~ sqrt(pi / 2x) = sqrt((1-gamma)/gamma) in the last cells, whose
// infinite slope costs ~0.014 at 512; the fourth root makes every corner smooth (5e-6 at 512).
inline float tableCoord(float x) { return 1.0f - 1.0f / std::sqrt(std::sqrt(1.0f + x)); }
inline double tauDOfCoord(double w) {
  const double q = (1.0 - w) * (1.0 - w);
  return 1.0 / (q * q) - 1.0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// TransferFunction

TransferFunction::TransferFunction(std::vector<TfPoint> points) : points_(std::move(points)) {
  if (points_.empty()) throw InputError("transfer function: needs at least one control point");
  for (const TfPoint& p : points_) {
    if (!std::isfinite(p.value))
      throw InputError("transfer function: control point value " + formatValue(p.value) +
                       " is not finite");
    if (!(p.attenuation >= 0.0f) || !std::isfinite(p.attenuation))
      throw InputError("transfer function: control point at value " + formatValue(p.value) +
                       " has attenuation " + formatValue(p.attenuation) +
                       " (expected a finite value >= 0)");
    for (int c = 0; c < 3; ++c) {
      if (!(p.color[c] >= 0.0f && p.color[c] <= 1.0f))
        throw InputError("transfer function: control point at value " + formatValue(p.value) +
                         " has colour component " + formatValue(p.color[c]) +
                         " (expected a value in [0, 1])");
    }
  }
  std::stable_sort(points_.begin(), points_.end(),
                   [](const TfPoint& a, const TfPoint& b) { return a.value < b.value; });
  for (size_t i = 1; i < points_.size(); ++i) {
    if (!(points_[i - 1].value < points_[i].value))
      throw InputError("transfer function: two control points at value " +
                       formatValue(points_[i].value) + " (values must be distinct)");
  }
}

TfPoint TransferFunction::eval(float s) const {
  const int n = static_cast<int>(points_.size());
  if (n == 0) return TfPoint{s, glm::vec3(0.0f), 0.0f};
  glm::dvec3 c;
  double tau;
  evalAt<double>(points_.data(), nullptr, n, upperBound(points_.data(), n, s), s, c, tau);
  return TfPoint{s, glm::vec3(c), static_cast<float>(tau)};
}

float TransferFunction::maxAttenuation() const {
  float m = 0.0f;
  for (const TfPoint& p : points_) m = std::max(m, p.attenuation);
  return m;
}

bool TransferFunction::transparentOver(float lo, float hi) const {
  if (hi < lo) std::swap(lo, hi);
  const int n = static_cast<int>(points_.size());
  if (n == 0) return true;
  // tau is piecewise linear and >= 0: zero on [lo, hi] iff zero at both ends and at every
  // control point between them.
  if (eval(lo).attenuation > 0.0f || eval(hi).attenuation > 0.0f) return false;
  for (int i = upperBound(points_.data(), n, lo); i < n && points_[i].value < hi; ++i)
    if (points_[i].attenuation > 0.0f) return false;
  return true;
}

// ---------------------------------------------------------------------------------------------
// PreIntegrator

PreIntegrator::PreIntegrator(TransferFunction tf, int tableSize) : tf_(std::move(tf)), size_(tableSize) {
  if (tableSize < 2)
    throw InputError("pre-integration: table size " + std::to_string(tableSize) + " (expected >= 2)");
  // A default-constructed TF integrates to nothing; one transparent point keeps segment() free
  // of an emptiness check.
  if (tf_.points().empty()) tf_ = TransferFunction({TfPoint{0.0f, glm::vec3(0.0f), 0.0f}});
  const std::vector<TfPoint>& pts = tf_.points();
  invSpan_.assign(pts.size(), 0.0f);
  for (size_t i = 1; i < pts.size(); ++i) invSpan_[i] = 1.0f / (pts[i].value - pts[i - 1].value);
  const float inf = std::numeric_limits<float>::infinity();
  pieces_.assign(pts.size() + 1, Piece{});
  pieces_.front() = Piece{-inf, pts.front().value, pts.front().value, 0.0f, pts.front().attenuation, 0.0f,
                          pts.front().color, glm::vec3(0.0f), pts.front().attenuation == 0.0f};
  pieces_.back() = Piece{pts.back().value, inf, pts.back().value, 0.0f, pts.back().attenuation, 0.0f,
                         pts.back().color, glm::vec3(0.0f), pts.back().attenuation == 0.0f};
  for (size_t i = 1; i < pts.size(); ++i) {
    const TfPoint &p0 = pts[i - 1], &p1 = pts[i];
    pieces_[i] = Piece{p0.value, p1.value, p0.value, invSpan_[i], p0.attenuation, p1.attenuation - p0.attenuation,
                       p0.color, p1.color - p0.color, p0.attenuation == 0.0f && p1.attenuation == 0.0f};
  }
  constexpr int kBuckets = 1024;
  bucketLo_ = pts.front().value;
  const float span = pts.back().value - pts.front().value;
  bucketScale_ = span > 0 ? float(kBuckets) / span : 0.0f;
  bucket_.resize(kBuckets);
  for (int k = 0; k < kBuckets; ++k)
    bucket_[k] = static_cast<uint16_t>(::photic::upperBound(pts.data(), static_cast<int>(pts.size()),
                                                            bucketLo_ + span * (float(k) / kBuckets)));
  psi_ = psiTableOfSize(size_);
  psiData_ = psi_->data();
}

// The build's table (core/psi_table/psi_table.S.in), where the executable links it; weak
// references, so null where it does not.
extern "C" {
extern const float photic_psi_table[] __attribute__((weak));
extern const float photic_psi_table_end[] __attribute__((weak));
}

const float* PreIntegrator::builtPsiTable(int n) {
  const float* begin = photic_psi_table;
  const float* end = photic_psi_table_end;
  if (n != kBuiltPsiSize || !begin || !end || end - begin != std::ptrdiff_t(n) * n) return nullptr;
  return begin;
}

std::vector<float> PreIntegrator::computePsiTable(int n) {
  std::vector<float> psi(static_cast<size_t>(n) * n, 0.0f);
  // Node n-1 is tauD = infinity on that axis, where Psi -> 0 (left at 0). In a context of its
  // own: a caller's cancelled task group (prepareScene computes the table in one while the
  // mesh loads) must not cut the loop short and leave a table half made in the cache.
  tbb::task_group_context own(tbb::task_group_context::isolated);
  tbb::parallel_for(
      0, n - 1,
      [&](int j) {
        const double tb = tauDOfCoord(double(j) / (n - 1));
        for (int i = 0; i < n - 1; ++i)
          psi[static_cast<size_t>(j) * n + i] =
              static_cast<float>(psiExact(tauDOfCoord(double(i) / (n - 1)), tb));
      },
      own);
  return psi;
}

std::shared_ptr<const std::vector<float>> PreIntegrator::psiTableOfSize(int n) {
  // Weak references: a table lives while a PreIntegrator holds it (a sweep builds the next
  // frame's before it drops the last one's), so sizes no longer used are freed (4096 is 64 MB).
  static std::mutex mutex;
  static std::map<int, std::weak_ptr<const std::vector<float>>> tables;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = tables.find(n);
    if (it != tables.end())
      if (auto table = it->second.lock()) return table;
  }
  // Made without the lock held (the parallel loop's thread may run another task that asks
  // for a table); two threads asking at once for a new size both make it, the same. The
  // build's table of the default size is copied (0.1 ms), not computed (35 ms of CPU).
  const float* built = builtPsiTable(n);
  auto psi = std::make_shared<std::vector<float>>(built ? std::vector<float>(built, built + size_t(n) * size_t(n))
                                                        : computePsiTable(n));
  std::lock_guard<std::mutex> lock(mutex);
  std::weak_ptr<const std::vector<float>>& slot = tables[n];
  if (auto table = slot.lock()) return table;
  std::shared_ptr<const std::vector<float>> table = std::move(psi);
  slot = table;
  return table;
}

namespace {
// Bilinear lookup in the warped Psi table (inlined into the per-cell integrator).
inline float lookupPsi(const float* psi, int n, float tauFD, float tauBD) {
  const float last = float(n - 1);
  // fmin/fmax also send a NaN to a valid cell.
  const float x = std::fmin(std::fmax(tableCoord(tauFD) * last, 0.0f), last);
  const float y = std::fmin(std::fmax(tableCoord(tauBD) * last, 0.0f), last);
  const int i = std::min(static_cast<int>(x), n - 2);
  const int j = std::min(static_cast<int>(y), n - 2);
  const float fx = x - float(i), fy = y - float(j);
  const float* r0 = psi + static_cast<size_t>(j) * n + i;
  const float* r1 = r0 + n;
  const float p0 = r0[0] + fx * (r0[1] - r0[0]);
  const float p1 = r1[0] + fx * (r1[1] - r1[0]);
  return p0 + fy * (p1 - p0);
}

}  // namespace

float PreIntegrator::psiTable(float tauFD, float tauBD) const { return lookupPsi(psiData_, size_, tauFD, tauBD); }

// Psi(a, b) = int_0^1 exp(-phi(u)) du with phi(u) = a u + (b - a) u^2 / 2 (tau linear from a
// to b over a unit length). Composite 16-point Gauss-Legendre: the panels split [0, U] where phi
// rises by kRise, so that max(tau) * width <= 2 kRise = 16 on each (rule error at round-off,
// ~1e-15, in a scan against a 20-point rule on 32x finer panels); U is where phi reaches kCut,
// beyond which the integrand is below exp(-32) = 1.3e-14. At most 4 panels (64 exps); a == b
// is closed form. The closed forms with erf/Dawson cancel badly as tau_b - tau_a -> 0.
double PreIntegrator::psiExact(double a, double b) {
  constexpr double kRise = 8.0, kCut = 32.0;
  if (std::isnan(a) || std::isnan(b)) return std::numeric_limits<double>::quiet_NaN();
  a = std::max(a, 0.0);
  b = std::max(b, 0.0);
  if (std::isinf(a) || std::isinf(b)) return 0.0;
  if (a == b) return a == 0.0 ? 1.0 : -std::expm1(-a) / a;
  const double k = b - a;
  // phi(u) = p: the root in [0, 1], in the form without cancellation (phi' >= 0 on [0, 1]).
  auto uAt = [&](double p) { return 2.0 * p / (a + std::sqrt(std::max(0.0, a * a + 2.0 * k * p))); };
  const double phi1 = 0.5 * (a + b);
  const double top = std::min(phi1, kCut);
  const double uEnd = phi1 <= kCut ? 1.0 : uAt(kCut);
  const int panels = std::max(1, static_cast<int>(std::ceil(top / kRise)));
  const GaussLegendre& gl = gaussLegendre();
  double sum = 0.0, u0 = 0.0;
  for (int m = 1; m <= panels; ++m) {
    const double u1 = m == panels ? uEnd : uAt(top * m / panels);
    const double c = 0.5 * (u0 + u1), r = 0.5 * (u1 - u0);
    double s = 0.0;
    for (int i = 0; i < kGaussN; ++i) {
      const double u = c + r * gl.x[i];
      s += gl.w[i] * std::exp(-u * (a + 0.5 * k * u));
    }
    sum += r * s;
    u0 = u1;
  }
  return sum;
}

template <bool kExact>
glm::vec4 PreIntegrator::integrate(float sf, float sb, float length) const {
  using R = std::conditional_t<kExact, double, float>;
  using V3 = glm::vec<3, R>;
  using V4 = glm::vec<4, R>;
  if (!(length > 0.0f)) return glm::vec4(0.0f);
  const TfPoint* p = tf_.points().data();
  const float* inv = invSpan_.data();
  const int n = static_cast<int>(tf_.points().size());
  const R len = R(length);

  V4 acc(R(0));
  // One piece, C and tau linear from (cf, tf) to (cb, tb) over length d; composited behind acc.
  auto piece = [&](const V3& cf, R tauF, const V3& cb, R tauB, R d) {
    const R a = tauF * d, b = tauB * d;
    const R x = R(0.5) * (a + b);  // optical depth
    R alpha, zeta, psi;
    transmittance(x, alpha, zeta);
    if constexpr (kExact) psi = psiExact(a, b);
    else psi = std::max(a, b) < detail::kThinPiece ? detail::thinPsi(a, b) : lookupPsi(psiData_, size_, a, b);
    psi = std::min(std::max(psi, zeta), R(1));  // zeta <= Psi <= 1 holds exactly
    const V3 rgb = cf * (R(1) - psi) + cb * (psi - zeta);
    const R w = R(1) - acc.a;
    acc += w * V4(rgb, alpha);
  };

  if (sf == sb) {  // constant scalar: Beer-Lambert
    V3 c;
    R tau;
    evalAt<R>(p, inv, n, upperBound(sf), sf, c, tau);
    R alpha, zeta;
    transmittance(tau * len, alpha, zeta);
    return glm::vec4(V4(c * alpha, alpha));
  }

  const bool up = sf < sb;
  const float lo = up ? sf : sb, hi = up ? sb : sf;
  const int i0 = upperBound(lo);  // points strictly inside (lo, hi): [i0, i1)
  int i1 = upperBound(hi);
  if (i1 > 0 && p[i1 - 1].value == hi) --i1;  // the first point >= hi
  V3 cLo, cHi;
  R tLo, tHi;
  evalAt<R>(p, inv, n, i0, lo, cLo, tLo);
  evalAt<R>(p, inv, n, i1, hi, cHi, tHi);
  if (i0 >= i1) {
    if (up) piece(cLo, tLo, cHi, tHi, len);
    else piece(cHi, tHi, cLo, tLo, len);
    return glm::vec4(acc);
  }

  const R span = R(hi) - R(lo);
  if (up) {
    V3 c = cLo;
    R t = tLo;
    float s = lo;
    for (int j = i0; j < i1; ++j) {
      const V3 cj(p[j].color);
      const R tj = R(p[j].attenuation);
      piece(c, t, cj, tj, len * ((R(p[j].value) - R(s)) / span));
      c = cj;
      t = tj;
      s = p[j].value;
    }
    piece(c, t, cHi, tHi, len * ((R(hi) - R(s)) / span));
  } else {
    V3 c = cHi;
    R t = tHi;
    float s = hi;
    for (int j = i1 - 1; j >= i0; --j) {
      const V3 cj(p[j].color);
      const R tj = R(p[j].attenuation);
      piece(c, t, cj, tj, len * ((R(s) - R(p[j].value)) / span));
      c = cj;
      t = tj;
      s = p[j].value;
    }
    piece(c, t, cLo, tLo, len * ((R(s) - R(lo)) / span));
  }
  return glm::vec4(acc);
}

glm::vec4 PreIntegrator::segmentGeneral(float sf, float sb, float length) const {
  return integrate<false>(sf, sb, length);
}

glm::vec4 PreIntegrator::segmentAcross(float sf, float sb, float length, int i, int k) const {
  // Piece by piece, each part by the series while every part is thin, as the fast path does
  // across one point (the torso's VTK view, whose TF has 18 points, has 67 k such segments a
  // frame, most across two; docs/performance.md item 54). The parts' lengths from the
  // fractions of the scalar's change at each control point, in order, so that they are
  // monotonic and sum to length; a part that is not thin, or more than kAcross control
  // points, go to integrate.
  constexpr int kAcross = 4;
  const int step = k > i ? 1 : -1;
  if (length > 0.0f && (k - i) * step <= kAcross) {
    const float span = sb - sf;
    glm::vec4 acc(0.0f), part;
    float s = sf, done = 0.0f;  // where the part starts, and the length before it
    for (int j = i;; j += step) {
      const Piece& p = pieces_[size_t(j)];
      const float end = j == k ? sb : (step > 0 ? p.hi : p.lo);
      const float upto = j == k ? length : length * ((end - sf) / span);
      const float d = upto - done;
      if (!(d >= 0.0f) || !thinSegment(p, s, end, d, part)) return integrate<false>(sf, sb, length);
      acc += (1.0f - acc.a) * part;
      if (j == k) return acc;
      s = end;
      done = upto;
    }
  }
  return integrate<false>(sf, sb, length);
}

glm::vec4 PreIntegrator::segmentExact(float sf, float sb, float length) const {
  return integrate<true>(sf, sb, length);
}

// ---------------------------------------------------------------------------------------------

glm::vec4 integrateSegmentBruteForce(const TransferFunction& tf, float sf, float sb, float length, int n) {
  if (!(length > 0.0f) || n < 1) return glm::vec4(0.0f);
  // n slabs, each with C and tau taken at its midpoint (the midpoint rule on int tau, and on
  // the light with T advanced slab by slab).
  const double dt = double(length) / n;
  double transmit = 1.0;
  glm::dvec3 light(0.0);
  for (int i = 0; i < n; ++i) {
    const double s = double(sf) + (double(sb) - double(sf)) * ((i + 0.5) / n);
    const TfPoint q = tf.eval(static_cast<float>(s));
    const double e = std::exp(-double(q.attenuation) * dt);
    light += transmit * (1.0 - e) * glm::dvec3(q.color);
    transmit *= e;
  }
  return glm::vec4(glm::vec3(light), static_cast<float>(1.0 - transmit));
}

}  // namespace photic
