#include "render/pel.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#define PHOTIC_PEL_SSE 1
#else
#define PHOTIC_PEL_SSE 0
#endif
// evaluateAll's tests in AVX-512 lanes (evaluate16), where the CPU has it.
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include "render/simd_target.h"
#define PHOTIC_PEL_VECTORS 1
#else
#define PHOTIC_PEL_VECTORS 0
#endif

namespace photic {

namespace {

// A tangent basis of the unit normal n: u across the axis least aligned with n.
void tangentBasis(const glm::vec3& n, glm::vec3& u, glm::vec3& v) {
  const glm::vec3 an = glm::abs(n);
  const glm::vec3 axis = an.x <= an.y && an.x <= an.z ? glm::vec3(1, 0, 0)
                         : an.y <= an.z               ? glm::vec3(0, 1, 0)
                                                      : glm::vec3(0, 0, 1);
  u = glm::normalize(glm::cross(n, axis));
  v = glm::cross(n, u);
}

// I = |n . l| for the unnormalised gradient g at p and a point light.
float illumination(const glm::vec3& p, const glm::vec3& g, const glm::vec3& light) {
  const float gl = glm::length(g);
  const glm::vec3 dl = light - p;
  const float ll = glm::length(dl);
  if (!(gl > 0.0f) || !(ll > 0.0f)) return 0.0f;
  return std::abs(glm::dot(g, dl)) / (gl * ll);
}

// illumination() at four points at once, 0 where inside[k] is false: with SSE the same
// operations in the same order, so the same values bit for bit.
void illumination4(const glm::vec3 p[4], const glm::vec3 g[4], const bool inside[4], const glm::vec3& light,
                   float I[4]) {
#if PHOTIC_PEL_SSE
  const __m128 gx = _mm_setr_ps(g[0].x, g[1].x, g[2].x, g[3].x), gy = _mm_setr_ps(g[0].y, g[1].y, g[2].y, g[3].y),
               gz = _mm_setr_ps(g[0].z, g[1].z, g[2].z, g[3].z);
  const __m128 dx = _mm_sub_ps(_mm_set1_ps(light.x), _mm_setr_ps(p[0].x, p[1].x, p[2].x, p[3].x)),
               dy = _mm_sub_ps(_mm_set1_ps(light.y), _mm_setr_ps(p[0].y, p[1].y, p[2].y, p[3].y)),
               dz = _mm_sub_ps(_mm_set1_ps(light.z), _mm_setr_ps(p[0].z, p[1].z, p[2].z, p[3].z));
  const auto dot = [](__m128 ax, __m128 ay, __m128 az, __m128 bx, __m128 by, __m128 bz) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, bx), _mm_mul_ps(ay, by)), _mm_mul_ps(az, bz));
  };
  const __m128 gl = _mm_sqrt_ps(dot(gx, gy, gz, gx, gy, gz)), ll = _mm_sqrt_ps(dot(dx, dy, dz, dx, dy, dz));
  const __m128 absMask = _mm_castsi128_ps(_mm_set1_epi32(0x7FFFFFFF));
  const __m128 value = _mm_div_ps(_mm_and_ps(dot(gx, gy, gz, dx, dy, dz), absMask), _mm_mul_ps(gl, ll));
  const __m128 zero = _mm_setzero_ps();
  const __m128 in = _mm_castsi128_ps(_mm_setr_epi32(-int(inside[0]), -int(inside[1]), -int(inside[2]), -int(inside[3])));
  const __m128 keep = _mm_and_ps(in, _mm_and_ps(_mm_cmpgt_ps(gl, zero), _mm_cmpgt_ps(ll, zero)));
  _mm_storeu_ps(I, _mm_and_ps(keep, value));
#else
  for (int k = 0; k < 4; ++k) I[k] = inside[k] ? illumination(p[k], g[k], light) : 0.0f;
#endif
}

// The first of the hint's used slots whose centre lies nearest p (the squared distance as
// glm::dot computes it, strictly least), or -1 where none is finite. With SSE, four slots at a
// time and no branch per slot: the same slot.
int nearestSlot(const PelHint& h, const glm::vec3& p) {
#if PHOTIC_PEL_SSE
  static_assert(PelHint::kSlots % 4 == 0);
  const __m128 inf = _mm_set1_ps(INFINITY);
  __m128 d2[PelHint::kSlots / 4];
  __m128 least = inf;
  for (int g = 0; g < PelHint::kSlots / 4; ++g) {
    const __m128 x = _mm_sub_ps(_mm_loadu_ps(h.cx + 4 * g), _mm_set1_ps(p.x)),
                 y = _mm_sub_ps(_mm_loadu_ps(h.cy + 4 * g), _mm_set1_ps(p.y)),
                 z = _mm_sub_ps(_mm_loadu_ps(h.cz + 4 * g), _mm_set1_ps(p.z));
    const __m128 d = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
    const __m128i lane = _mm_setr_epi32(4 * g, 4 * g + 1, 4 * g + 2, 4 * g + 3);
    const __m128 used = _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_set1_epi32(h.used), lane));
    // Unused slots and distances that are not less than infinity (inf, NaN) count as inf.
    const __m128 keep = _mm_and_ps(used, _mm_cmplt_ps(d, inf));
    d2[g] = _mm_or_ps(_mm_and_ps(keep, d), _mm_andnot_ps(keep, inf));
    least = _mm_min_ps(least, d2[g]);
  }
  least = _mm_min_ps(least, _mm_shuffle_ps(least, least, _MM_SHUFFLE(2, 3, 0, 1)));
  least = _mm_min_ps(least, _mm_shuffle_ps(least, least, _MM_SHUFFLE(1, 0, 3, 2)));
  if (!(_mm_cvtss_f32(least) < INFINITY)) return -1;
  unsigned equal = 0;
  for (int g = 0; g < PelHint::kSlots / 4; ++g) equal |= unsigned(_mm_movemask_ps(_mm_cmpeq_ps(d2[g], least))) << (4 * g);
  return __builtin_ctz(equal);
#else
  int slot = -1;
  float best = INFINITY;
  for (int i = 0; i < h.used; ++i) {
    const glm::vec3 gap = glm::vec3(h.cx[i], h.cy[i], h.cz[i]) - p;
    const float d2 = glm::dot(gap, gap);
    if (d2 < best) best = d2, slot = i;
  }
  return slot;
#endif
}

}  // namespace

// A hint's sample starts a walk where it lies within this many spacings of the new sample.
constexpr float kHintReach = 1.0f;
// One pair's |dI| times (1 - this) is at most |grad I| computed from both pairs, whatever the
// rounding (that is a few float ulps, about 1e-7 each).
constexpr float kPairMargin = 1e-5f;

// The four tangential samples around a centre: +u, -u, +v, -v at distance delta.
struct PelDetector::Stencil {
  glm::vec3 u{0.0f}, v{0.0f};
  float delta = 0.0f;
  bool inside[4] = {false, false, false, false};
  uint32_t tet[4] = {kBoundary, kBoundary, kBoundary, kBoundary};
  uint32_t start[4] = {kBoundary, kBoundary, kBoundary, kBoundary};  // where the walks begin
  glm::vec3 p[4], grad[4]{};  // grad: 0 until located (illumination4 reads all four)
};

PelDetector::PelDetector(const TetMesh& mesh, const FieldGradients& gradients, const glm::uvec4* cells,
                         const glm::vec4* vertices)
    : mesh_(mesh), cells_(cells), vertices_(vertices) {
  std::vector<float> radius(mesh.vertexCount(), 0.0f);
  std::vector<uint32_t> n(mesh.vertexCount(), 0);
  for (size_t t = 0; t < mesh.tetCount(); ++t)
    for (int k = 0; k < 4; ++k) {
      radius[mesh.tets[t][k]] += mesh.insphere[t];
      ++n[mesh.tets[t][k]];
    }
  vertexData_.resize(mesh.vertexCount());
  for (size_t v = 0; v < n.size(); ++v)
    vertexData_[v] = glm::vec4(gradients.vertexGradient[v], n[v] ? radius[v] / float(n[v]) : 0.0f);
}

// What a location step reads, as plain pointers held in locals for a walk (so that the
// compiler keeps them in registers across the walk's stores).
struct PelDetector::Records {
  const glm::uvec4* cells;
  const float* barycentric;
  const glm::vec4* vertices;
  const float* insphere;
  const glm::vec4* vertexData;
  const glm::uvec4& vertexIds(uint32_t t) const { return cells[2 * size_t(t)]; }
  // One indexed load (glm's operator[] is a switch over the components).
  uint32_t neighbor(uint32_t t, int f) const { return (&cells[2 * size_t(t) + 1].x)[f]; }
};

PelDetector::Records PelDetector::records() const {
  return Records{cells_, &mesh_.barycentric.data()[0][0][0], vertices_, mesh_.insphere.data(), vertexData_.data()};
}

// One step of a point-location walk. The barycentric coordinates are (1 - l.x - l.y - l.z,
// l.x, l.y, l.z), l = B (p - v0) as glm computes a mat3 times a vec3; the walk leaves by the
// face of the most negative one (the first of equal ones) and stops where that one is at
// least -1e-6 (inclusive, so that a point on a shared face is found from either side). With
// SSE the same operations in the same order, four at a time: the same results bit for bit.
[[gnu::always_inline]] inline PelDetector::Step PelDetector::step(const Records& r, const glm::vec3& p,
                                                                  uint32_t& t, uint32_t& previous,
                                                                  glm::vec4& blend) {
  const glm::uvec4& q = r.vertexIds(t);
  const float* const B = r.barycentric + 9 * size_t(t);
#if PHOTIC_PEL_SSE
  const __m128 d = _mm_sub_ps(_mm_setr_ps(p.x, p.y, p.z, 0.0f), _mm_loadu_ps(&r.vertices[q.x].x));
  // The columns of B: floats 0-2, 3-5 and 6-8 (the last loaded from 5 on, within the matrix).
  const __m128 c0 = _mm_loadu_ps(B), c1 = _mm_loadu_ps(B + 3);
  const __m128 c2 = _mm_shuffle_ps(_mm_loadu_ps(B + 5), _mm_loadu_ps(B + 5), _MM_SHUFFLE(3, 3, 2, 1));
  const __m128 l = _mm_add_ps(
      _mm_add_ps(_mm_mul_ps(c0, _mm_shuffle_ps(d, d, 0x00)), _mm_mul_ps(c1, _mm_shuffle_ps(d, d, 0x55))),
      _mm_mul_ps(c2, _mm_shuffle_ps(d, d, 0xAA)));
  const float lx = _mm_cvtss_f32(l), ly = _mm_cvtss_f32(_mm_shuffle_ps(l, l, 0x55)),
              lz = _mm_cvtss_f32(_mm_shuffle_ps(l, l, 0xAA));
  // lx, ly and lz all 0 (a NaN is not): one mask instead of three compares.
  const bool zeroFrame = (_mm_movemask_ps(_mm_cmpneq_ps(l, _mm_setzero_ps())) & 7) == 0;
#else
  const glm::mat3& m = *reinterpret_cast<const glm::mat3*>(B);
  const glm::vec3 l3 = m * (p - glm::vec3(r.vertices[q.x]));
  const float lx = l3.x, ly = l3.y, lz = l3.z;
  const bool zeroFrame = !(lx != 0.0f || ly != 0.0f || lz != 0.0f);
#endif
  // A zero-volume tet has B = 0, so l = 0: only then is its radius read (one array less).
  if (zeroFrame && !(r.insphere[t] > 0.0f)) {
    // No barycentric frame: pass through by the first face that does not lead back (its
    // neighbours are where the point can be).
    for (int f = 0; f < 4; ++f) {
      const uint32_t nb = r.neighbor(t, f);
      if (nb != kBoundary && codeTet(nb) != previous) {
        previous = t;
        t = codeTet(nb);
        return Step::Moved;
      }
    }
    return Step::Outside;
  }
  const float l0 = 1.0f - lx - ly - lz;
  int face = 0;
  float least = l0;
  face = lx < least ? 1 : face;
  least = lx < least ? lx : least;
  face = ly < least ? 2 : face;
  least = ly < least ? ly : least;
  face = lz < least ? 3 : face;
  least = lz < least ? lz : least;
  if (least >= -1e-6f) {
    // (gradient, radius) blended with the coordinates clamped at 0 (std::max(lambda, 0)).
#if PHOTIC_PEL_SSE
    const __m128 lambda = _mm_max_ps(
        _mm_setzero_ps(), _mm_move_ss(_mm_shuffle_ps(l, l, _MM_SHUFFLE(2, 1, 0, 0)), _mm_set_ss(l0)));
    __m128 b = _mm_setzero_ps();
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0x00), _mm_loadu_ps(&r.vertexData[q.x].x)));
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0x55), _mm_loadu_ps(&r.vertexData[q.y].x)));
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0xAA), _mm_loadu_ps(&r.vertexData[q.z].x)));
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0xFF), _mm_loadu_ps(&r.vertexData[q.w].x)));
    _mm_storeu_ps(&blend.x, b);
#else
    const float lambda[4] = {l0, lx, ly, lz};
    blend = glm::vec4(0.0f);
    for (int k = 0; k < 4; ++k) blend += std::max(lambda[k], 0.0f) * r.vertexData[q[k]];
#endif
    return Step::Found;
  }
  const uint32_t nb = r.neighbor(t, face);
  if (nb == kBoundary) return Step::Outside;
  previous = t;
  t = codeTet(nb);
  return Step::Moved;
}

uint32_t PelDetector::locate(const glm::vec3& p, uint32_t start, glm::vec3& grad, PelStats& stats,
                             float* radius) const {
  const Records r = records();
  ++stats.locates;
  uint32_t t = start, previous = kBoundary;
  glm::vec4 blend;
  int i = 0;
  Step st = Step::Moved;
  while (st == Step::Moved && i < kPelMaxLocateSteps) {
    st = step(r, p, t, previous, blend);
    ++i;
  }
  stats.locateSteps += uint64_t(i);
  if (st == Step::Found) {
    grad = glm::vec3(blend);
    if (radius) *radius = blend.w;
    return t;
  }
  ++stats.outside;
  return kBoundary;
}

void PelDetector::locateSamples(Stencil& st, unsigned mask, PelStats& stats) const {
  // The walks in turns, step by step: they are independent, so the memory accesses of one
  // overlap those of the others. The same results and counts as one locate() per sample.
  const Records r = records();
  uint32_t t[4], previous[4];
  int steps[4] = {0, 0, 0, 0};
  unsigned active = mask & 0xFu;
  uint64_t taken = 0;
  for (int k = 0; k < 4; ++k) {
    t[k] = st.start[k];
    previous[k] = kBoundary;
    if (active & (1u << k)) {
      st.tet[k] = kBoundary;
      ++stats.locates;
    }
  }
  // One step of walk k, if it is still going; written out four times below so that each
  // walk's state stays in registers.
  const auto advance = [&](int k) __attribute__((always_inline)) {
    if (!(active & (1u << k))) return;
    ++taken;
    glm::vec4 blend;
    const Step how = step(r, st.p[k], t[k], previous[k], blend);
    if (how == Step::Moved && ++steps[k] < kPelMaxLocateSteps) return;
    if (how == Step::Found) {
      st.tet[k] = t[k];
      st.grad[k] = glm::vec3(blend);
    } else {
      ++stats.outside;
    }
    st.inside[k] = how == Step::Found;
    active &= ~(1u << k);
  };
  while (active) {
    advance(0);
    advance(1);
    advance(2);
    advance(3);
  }
  stats.locateSteps += taken;
}

void PelDetector::placeStencil(const Sample& c, const PelSpec& spec, Stencil& st, const Stencil* near,
                               const PelHint* hint) const {
  const float gl = glm::length(c.grad);
  const glm::vec3 n = gl > 0.0f ? c.grad / gl : glm::vec3(0, 0, 1);
  // Next to a stencil already built (the side points lie gamma, a few pixels, from the
  // centre), take its basis projected onto this tangent plane, so that each sample lies
  // next to that stencil's and its walk starts in that sample's tet.
  const glm::vec3 uNear = near ? near->u - glm::dot(near->u, n) * n : glm::vec3(0.0f);
  if (near && glm::dot(uNear, uNear) > 1e-12f) {
    st.u = glm::normalize(uNear);
    st.v = glm::cross(n, st.u);
  } else {
    near = nullptr;
    tangentBasis(n, st.u, st.v);
  }
  float r = spec.spacing == PelSpacing::Smooth ? c.radius : mesh_.insphere[c.tet];
  if (!(r > 0.0f)) {
    // A hit in a zero-volume tet: take the spacing of its largest neighbour.
    const Records rec = records();
    for (int f = 0; f < 4; ++f) {
      const uint32_t nb = rec.neighbor(c.tet, f);
      if (nb != kBoundary) r = std::max(r, mesh_.insphere[codeTet(nb)]);
    }
  }
  st.delta = spec.alpha * r;
  const glm::vec3 dirs[4] = {st.u, -st.u, st.v, -st.v};
  // The hint's stencil with the nearest centre, and its points within kHintReach spacings.
  const int slot = !near && hint ? nearestSlot(*hint, c.p) : -1;
  const float hintRadius2 = kHintReach * kHintReach * st.delta * st.delta;
  for (int k = 0; k < 4; ++k) {
    st.p[k] = c.p + st.delta * dirs[k];
    st.start[k] = near && near->inside[k] ? near->tet[k] : c.tet;
    if (slot >= 0 && hint->tet[k][slot] != kBoundary) {
      const glm::vec3 gap = hint->point(slot, k) - st.p[k];
      if (glm::dot(gap, gap) < hintRadius2) st.start[k] = hint->tet[k][slot];
    }
  }
}

void PelDetector::buildStencil(const Sample& c, Stencil& st, const PelSpec& spec, PelStats& stats,
                               PelHint* hint) const {
  placeStencil(c, spec, st, nullptr, hint);
  locateSamples(st, 0xFu, stats);
  if (hint) {
    const int i = hint->next;
    hint->next = (i + 1) % PelHint::kSlots;
    hint->used = std::max(hint->used, i + 1);
    hint->cx[i] = c.p.x;
    hint->cy[i] = c.p.y;
    hint->cz[i] = c.p.z;
    for (int k = 0; k < 4; ++k) {
      hint->px[k][i] = st.p[k].x;
      hint->py[k][i] = st.p[k].y;
      hint->pz[k][i] = st.p[k].z;
      hint->tet[k][i] = st.tet[k];
    }
  }
}

// Central where both samples are inside, one-sided where one is (the paper's rule at the
// boundary); a direction with neither counts as flat.
float PelDetector::pairDerivative(const Stencil& st, const float I[4], float I0, int plus, int minus) {
  if (st.inside[plus] && st.inside[minus]) return (I[plus] - I[minus]) / (2.0f * st.delta);
  if (st.inside[plus]) return (I[plus] - I0) / st.delta;
  if (st.inside[minus]) return (I0 - I[minus]) / st.delta;
  return 0.0f;
}

glm::vec3 PelDetector::illuminationGradient(const Stencil& st, const glm::vec3& light, float I0, bool& ok,
                                            float* curvature) {
  ok = false;
  if (curvature) *curvature = 0.0f;
  if (!(st.delta > 0.0f)) return glm::vec3(0.0f);
  float I[4];
  illumination4(st.p, st.grad, st.inside, light, I);
  ok = st.inside[0] || st.inside[1] || st.inside[2] || st.inside[3];
  const float du = pairDerivative(st, I, I0, 0, 1), dv = pairDerivative(st, I, I0, 2, 3);
  if (curvature && st.inside[0] && st.inside[1] && st.inside[2] && st.inside[3]) {
    const float g2 = du * du + dv * dv;
    if (g2 > 0.0f) {
      const float iuu = I[0] - 2.0f * I0 + I[1], ivv = I[2] - 2.0f * I0 + I[3];
      *curvature = (du * du * iuu + dv * dv * ivv) / g2;  // times delta^2: only its sign is used
    }
  }
  return du * st.u + dv * st.v;
}

float PelDetector::sideMax(const Sample& c, const glm::vec3& x, const glm::vec3& w, float v1, float d,
                           float firstSign, bool stopEarly, const Stencil* near, const glm::vec3& light,
                           float measureScale, const PelSpec& spec, PelStats& stats) const {
  float vmax = -INFINITY;
  for (float sign : {firstSign, -firstSign}) {
    Sample side;
    side.p = x + sign * d * w;
    side.tet = locate(side.p, c.tet, side.grad, stats, &side.radius);
    if (side.tet == kBoundary) continue;
    Stencil sst;
    placeStencil(side, spec, sst, near, nullptr);
    unsigned rest = 0xFu;
    const float I0 = illumination(side.p, side.grad, light);
    if (stopEarly && sst.delta > 0.0f) {
      // The pair of samples along the basis vector nearer to w first: |grad I| at the
      // side is at least that pair's |dI|, which often rules the hit out already, and the
      // other pair is then not located. The margin covers the rounding of |grad I| (a
      // few ulps), so this rules out only what the full gradient would: the same lines.
      const int a = std::abs(glm::dot(w, sst.u)) >= std::abs(glm::dot(w, sst.v)) ? 0 : 2;
      locateSamples(sst, 3u << a, stats);
      rest &= ~(3u << a);
      if (sst.inside[a] || sst.inside[a + 1]) {
        float I[4];  // the other pair's are 0 (not located yet)
        illumination4(sst.p, sst.grad, sst.inside, light, I);
        const float bound = std::abs(pairDerivative(sst, I, I0, a, a + 1)) * (1.0f - kPairMargin);
        if ((v1 - std::max(vmax, bound)) * measureScale <= spec.epsilon) {
          vmax = std::max(vmax, bound);
          break;
        }
      }
    }
    locateSamples(sst, rest, stats);
    bool sideOk = false;
    const glm::vec3 g = illuminationGradient(sst, light, I0, sideOk);
    if (!sideOk) continue;
    vmax = std::max(vmax, glm::length(g));
    if (stopEarly && (v1 - vmax) * measureScale <= spec.epsilon) break;
  }
  return vmax;
}

PelResult PelDetector::evaluate(const glm::vec3& x, uint32_t tet, const glm::vec3& eye, float pixelSize,
                                const PelSpec& spec, PelStats& stats, PelHint* hint) const {
  PelResult result;
  ++stats.evaluations;
  Sample c;
  c.p = x;
  c.tet = locate(x, tet, c.grad, stats, &c.radius);
  if (c.tet == kBoundary) return result;
  Stencil st;
  buildStencil(c, st, spec, stats, hint);
  const float gamma = spec.beta * pixelSize;
  const float scale = kPelReferencePixel / pixelSize;
  // The side samples x -+ gamma w depend on the light (through w): located per light, each
  // with its own stencil; the centre's stencil is shared by all lights.
  const size_t lightCount = 1 + spec.lights.size();
  bool first = true;
  for (size_t li = 0; li < lightCount; ++li) {
    const glm::vec3 light = li == 0 ? eye : spec.lights[li - 1];
    bool ok = false;
    float curvature = 0.0f;
    const glm::vec3 g1 = illuminationGradient(st, light, illumination(c.p, c.grad, light), ok, &curvature);
    const float v1 = glm::length(g1);
    if (!ok || !(v1 > 0.0f)) continue;
    const glm::vec3 w = g1 / v1;
    // The measure of a strength, and the threshold it must pass.
    const float measureScale = spec.test == PelTest::Paper ? 1.0f : scale * scale;
    // The side first where |grad I| is likely the larger (d|grad I|/dw = w.H w, estimated by
    // the centre stencil's curvature along w): it is the one more likely to rule the line out.
    const float firstSign = curvature > 0.0f ? 1.0f : -1.0f;
    auto sides = [&](float d, bool stopEarly, const Stencil* near) {
      return sideMax(c, x, w, v1, d, firstSign, stopEarly, near, light, measureScale, spec, stats);
    };
    // strength <= v1 (|grad I| >= 0 on the sides): a weak v1 rules the hit out before any
    // side is evaluated, and v1 is then the bound reported.
    const bool weak = !spec.exactStrength && v1 * measureScale <= spec.epsilon;
    const float vmax = weak ? 0.0f : sides(gamma, !spec.exactStrength, &st);
    if (vmax == -INFINITY) continue;
    const float strength = v1 - vmax;
    const float scaled = strength * scale * scale;
    const float measure = spec.test == PelTest::Paper ? strength : scaled;
    if (first || measure > (spec.test == PelTest::Paper ? result.strength : result.scaled)) {
      result.strength = strength;
      result.scaled = scaled;
    }
    first = false;
    result.valid = true;
    // Costs two more gradients, spent only where the line test passed.
    if (!result.line && measure > spec.epsilon)
      result.line = !(spec.stencilFilter && gamma < st.delta && sides(st.delta, false, nullptr) > v1);
  }
  if (result.line) ++stats.lines;
  return result;
}

bool PelDetector::vectorTestsAvailable() {
#if PHOTIC_PEL_VECTORS
  static const bool available = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                                __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
  return available;
#else
  return false;
#endif
}

void PelDetector::evaluateAll(const PelQuery* q, size_t n, const glm::vec3& eye, const PelSpec& spec, PelStats& stats,
                              PelHint* hint, PelResult* out) const {
  // Fewer than 4 tests do not fill enough lanes to pay for a vector pass.
  constexpr size_t kFewest = 4;
  size_t i = 0;
  if (vectorTestsAvailable() && spec.lights.empty() && !spec.exactStrength) {
    // The tests that pass wait for their stencil filter, which then runs 16 at a time too
    // (they are about 5 % of the tests: too few per batch of 16 to fill lanes).
    std::vector<FilterCase> filter;
    // The side points located together where the batch before sent at least this many lanes
    // to the second side (evaluate16's pairSides; the same results and counters either way).
    // The batches of a tile lie side by side, so one's share predicts the next one's. Paired
    // always, the tests were 3 % faster on Blunt Fin (39 % of its tests reach the second
    // side) and 2-3 % slower on Oxygen Post (10 %); paired so, all three are 1.3-2 % faster.
    constexpr int kPairSecondSides = 5;
    int secondSides = 0;
    Centres centres;
    while (n - i >= kFewest) {
      const int m = int(std::min<size_t>(16, n - i));
      const bool pair = secondSides >= kPairSecondSides;
      secondSides = 0;
      const size_t after = n - i - size_t(m);
      const int nextCount = after >= kFewest ? int(std::min<size_t>(16, after)) : 0;
      for (uint32_t rest = evaluate16(q + i, m, eye, spec, stats, hint, out + i, i, filter, pair, secondSides,
                                      centres, q + i + size_t(m), nextCount);
           rest; rest &= rest - 1) {
        const size_t k = i + size_t(__builtin_ctz(rest));
        out[k] = evaluate(q[k].x, q[k].tet, eye, q[k].pixelSize, spec, stats, nullptr);
      }
      i += size_t(m);
    }
    for (size_t f = 0; f < filter.size(); f += 16) {
      const int m = int(std::min<size_t>(16, filter.size() - f));
      bool rejected[16] = {};
      const uint32_t rest = filter16(&filter[f], m, eye, spec, stats, rejected);
      for (int k = 0; k < m; ++k) {
        const FilterCase& fc = filter[f + size_t(k)];
        if (rest & (1u << k)) {
          Sample centre;
          centre.tet = fc.tet;
          rejected[k] = sideMax(centre, fc.x, fc.w, fc.v1, fc.d, fc.firstSign, false, nullptr, eye, fc.measureScale,
                                spec, stats) > fc.v1;
        }
        out[fc.test].line = !rejected[k];
        stats.lines += uint64_t(!rejected[k]);
      }
    }
  }
  for (; i < n; ++i) out[i] = evaluate(q[i].x, q[i].tet, eye, q[i].pixelSize, spec, stats, hint);
}

#if PHOTIC_PEL_VECTORS
PHOTIC_TARGET_AVX512_BEGIN
// GCC 12's warnings of uninitialised values in AVX-512 intrinsics that start from
// _mm512_undefined_ps() (GCC bug 105593): as possible ones the region silences; here they also
// come as certain ones.
#pragma GCC diagnostic ignored "-Wuninitialized"
namespace {
// The scalar test's operations on 16 lanes: the same IEEE operations in the same order
// (this file is built with -ffp-contract=off, so no FMA), so the same values lane by lane.
namespace pel16 {
#include "render/lanes16.inc"
inline vf vsqrt(vf a) { return _mm512_sqrt_ps(a); }
inline vf vabs(vf a) { return _mm512_abs_ps(a); }
inline vm lt(vf a, vf b) { return cmp<_CMP_LT_OQ>(a, b); }
inline vm le(vf a, vf b) { return cmp<_CMP_LE_OQ>(a, b); }
inline vm gt(vf a, vf b) { return cmp<_CMP_GT_OQ>(a, b); }
inline vm ge(vf a, vf b) { return cmp<_CMP_GE_OQ>(a, b); }
inline vm eq(vf a, vf b) { return cmp<_CMP_EQ_OQ>(a, b); }
inline int count(vm m) { return __builtin_popcount(unsigned(m)); }

// glm's vec3 operations, lane by lane.
struct V3 {
  vf x, y, z;
};
inline V3 add(const V3& a, const V3& b) { return {add(a.x, b.x), add(a.y, b.y), add(a.z, b.z)}; }
inline V3 sub(const V3& a, const V3& b) { return {sub(a.x, b.x), sub(a.y, b.y), sub(a.z, b.z)}; }
inline V3 scale(vf s, const V3& a) { return {mul(s, a.x), mul(s, a.y), mul(s, a.z)}; }
inline V3 divide(const V3& a, vf s) { return {div(a.x, s), div(a.y, s), div(a.z, s)}; }
inline V3 neg(const V3& a) { return {neg(a.x), neg(a.y), neg(a.z)}; }
inline V3 blend(vm m, const V3& a, const V3& b) { return {blend(m, a.x, b.x), blend(m, a.y, b.y), blend(m, a.z, b.z)}; }
inline vf dot(const V3& a, const V3& b) { return add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z)); }
inline vf length(const V3& a) { return vsqrt(dot(a, a)); }
inline V3 cross(const V3& a, const V3& b) {
  return {sub(mul(a.y, b.z), mul(b.y, a.z)), sub(mul(a.z, b.x), mul(b.z, a.x)), sub(mul(a.x, b.y), mul(b.x, a.y))};
}
inline V3 normalize(const V3& a) { return scale(div(c(1.0f), vsqrt(dot(a, a))), a); }  // a * inversesqrt(dot)
// sum_k d[k] * e[k] in the order sum_k d[k].x e[k].x, as glm has it (du * u + dv * v).
inline V3 combine(vf du, const V3& u, vf dv, const V3& v) { return add(scale(du, u), scale(dv, v)); }

// What a location step reads (PelDetector::Records), as the lanes address it.
struct Rec {
  const int32_t* cells;
  const float* barycentric;
  const float* vertices;
  const float* insphere;
  const float* vertexData;
};

// The lanes' located samples: tet (-1 = kBoundary where not found), blended gradient and
// radius, and which lanes found one.
struct Located {
  vi tet;
  V3 grad;
  vf radius;
  vm inside;
};

// What a group of walks leaves per lane where not every lane will use its walk (walkGroups'
// kByLane), for tally() to count for the lanes that do.
struct ByLane {
  vi steps;  // the cells each lane visited
  vm odd;    // the lanes that met a zero-volume tet
};

// PelDetector::step's walks for the lanes `active` towards p from start, 16 at a time: the
// same steps and the same blends. Lanes that meet a zero-volume tet join odd (the scalar walk
// passes through those) and stop.
// kGroups independent groups of such walks at once (group g: the points p[g] from start[g]
// for the lanes active[g]), a step of each per round, so that one group's chain of loads
// overlaps the others': the same steps and results as kGroups calls of one group.
// With kByLane the counters and odd lanes are not taken but left in byLane[g].
// Kept out of line: inlined into evaluate16, the stencils' walks made the tests 1.5 % slower.
template <int kGroups, bool kByLane = false>
__attribute__((noinline)) void walkGroups(const Rec& r, const V3* p, const vi* start, const vm* active,
                                          Located* out, vm& odd, PelStats& stats, ByLane* byLane = nullptr) {
  const vf zero = _mm512_setzero_ps();
  alignas(64) int32_t off[kGroups][16];
  vi t[kGroups], foundTet[kGroups], foundIds[kGroups][4];
  vf lambda[kGroups][4];
  vm act[kGroups], found[kGroups];
  uint64_t steps = 0;
  unsigned any = 0;
  for (int g = 0; g < kGroups; ++g) {
    if constexpr (kByLane) byLane[g] = ByLane{ci(0), 0};
    out[g] = Located{ci(-1), {zero, zero, zero}, zero, 0};
    t[g] = start[g];
    foundTet[g] = ci(-1);
    for (int k = 0; k < 4; ++k) {
      foundIds[g][k] = ci(0);
      lambda[g][k] = zero;
    }
    act[g] = active[g];
    found[g] = 0;
    any |= active[g];
  }
  if (!any) return;
  // One step of group g's walks.
  const auto step = [&](int g, int it) __attribute__((always_inline)) {
    if constexpr (kByLane)
      byLane[g].steps = _mm512_mask_add_epi32(byLane[g].steps, act[g], byLane[g].steps, ci(1));
    else
      steps += uint64_t(count(act[g]));
    const vi tt = _mm512_maskz_mov_epi32(act[g], t[g]);  // lanes not walking read tet 0
    storei(off[g], _mm512_slli_epi32(tt, 3));
    vi q[4], nb[4];
    loadRecords(r.cells, off[g], q, nb);
    storei(off[g], _mm512_slli_epi32(q[0], 2));
    vf v0[4];
    loadRows(r.vertices, off[g], v0);
    // B's 9 floats (column-major): 0-7 by one 32-byte row per lane, 5-8 by a 16-byte one
    // (for float 8), both from one set of offsets.
    const vi b9 = _mm512_mullo_epi32(tt, ci(9));
    vf B03[4], B47[4], B58[4];
    storei(off[g], b9);
    {
      vi lo[4], hi[4];
      loadRecords(reinterpret_cast<const int32_t*>(r.barycentric), off[g], lo, hi);
      for (int k = 0; k < 4; ++k) {
        B03[k] = _mm512_castsi512_ps(lo[k]);
        B47[k] = _mm512_castsi512_ps(hi[k]);
      }
    }
    loadRows(r.barycentric + 5, off[g], B58);
    const vf dx = sub(p[g].x, v0[0]), dy = sub(p[g].y, v0[1]), dz = sub(p[g].z, v0[2]);
    const vf lx = add(add(mul(B03[0], dx), mul(B03[3], dy)), mul(B47[2], dz));
    const vf ly = add(add(mul(B03[1], dx), mul(B47[0], dy)), mul(B47[3], dz));
    const vf lz = add(add(mul(B03[2], dx), mul(B47[1], dy)), mul(B58[3], dz));
    // A zero-volume tet (B = 0, so l = 0, and no insphere): the scalar walk's.
    for (unsigned m = act[g] & eq(lx, zero) & eq(ly, zero) & eq(lz, zero); m; m &= m - 1) {
      const int i = __builtin_ctz(m);
      if (!(r.insphere[off[g][i] / 9] > 0.0f)) {
        if constexpr (kByLane)
          byLane[g].odd = vm(byLane[g].odd | (1u << i));
        else
          odd = vm(odd | (1u << i));
        act[g] = vm(act[g] & ~(1u << i));
      }
    }
    const vf l0 = sub(sub(sub(c(1.0f), lx), ly), lz);
    vi face = ci(0);
    vf least = l0;
    vm m = lt(lx, least);
    face = blendi(m, face, ci(1));
    least = blend(m, least, lx);
    m = lt(ly, least);
    face = blendi(m, face, ci(2));
    least = blend(m, least, ly);
    m = lt(lz, least);
    face = blendi(m, face, ci(3));
    least = blend(m, least, lz);
    const vm here = act[g] & ge(least, c(-1e-6f));
    lambda[g][0] = blend(here, lambda[g][0], l0);
    lambda[g][1] = blend(here, lambda[g][1], lx);
    lambda[g][2] = blend(here, lambda[g][2], ly);
    lambda[g][3] = blend(here, lambda[g][3], lz);
    for (int k = 0; k < 4; ++k) foundIds[g][k] = blendi(here, foundIds[g][k], q[k]);
    foundTet[g] = blendi(here, foundTet[g], tt);
    found[g] = vm(found[g] | here);
    vi code = nb[0];
    code = blendi(ieq(face, ci(1)), code, nb[1]);
    code = blendi(ieq(face, ci(2)), code, nb[2]);
    code = blendi(ieq(face, ci(3)), code, nb[3]);
    const vm moved = vm(act[g] & ~here & ~ieq(code, ci(-1)));
    t[g] = blendi(moved, t[g], _mm512_srli_epi32(code, 2));
    act[g] = it < kPelMaxLocateSteps ? moved : vm(0);
  };
  for (int it = 1; any; ++it) {
    any = 0;
    for (int g = 0; g < kGroups; ++g) {
      if (act[g]) step(g, it);
      any |= act[g];
    }
  }
  for (int g = 0; g < kGroups; ++g) {
    if constexpr (!kByLane) {
      stats.locates += uint64_t(count(active[g]));
      stats.outside += uint64_t(count(vm(active[g] & ~found[g] & ~odd)));
    }
    if (!found[g]) continue;
    // (gradient, radius) blended with the coordinates clamped at 0, as step() has it.
    vf b[4] = {zero, zero, zero, zero};
    for (int k = 0; k < 4; ++k) {
      storei(off[g], _mm512_slli_epi32(_mm512_maskz_mov_epi32(found[g], foundIds[g][k]), 2));
      vf d[4];
      loadRows(r.vertexData, off[g], d);
      const vf l = _mm512_max_ps(zero, lambda[g][k]);
      for (int j = 0; j < 4; ++j) b[j] = add(b[j], mul(l, d[j]));
    }
    out[g].tet = foundTet[g];
    out[g].grad = {b[0], b[1], b[2]};
    out[g].radius = b[3];
    out[g].inside = found[g];
  }
  stats.locateSteps += steps;
}

// What a walk of walkGroups<1> from the same start would have counted and marked odd, for the
// lanes `used` of a kByLane walk (byLane: its group's).
inline void tally(const Located& at, const ByLane& byLane, vm used, vm& odd, PelStats& stats) {
  const vm newOdd = vm(byLane.odd & used);
  stats.locates += uint64_t(count(used));
  stats.locateSteps += uint64_t(_mm512_reduce_add_epi32(_mm512_maskz_mov_epi32(used, byLane.steps)));
  stats.outside += uint64_t(count(vm(used & ~at.inside & ~newOdd)));
  odd = vm(odd | newOdd);
}

// One group of walks (walkGroups).
Located walk(const Rec& r, const V3& p, vi start, vm active, vm& odd, PelStats& stats) {
  Located out;
  walkGroups<1>(r, &p, &start, &active, &out, odd, stats);
  return out;
}

// The spacing's radius at located samples (PelSpacing): the blend, or the tet's insphere.
inline vf radiusAt(const Rec& r, const PelSpec& spec, const Located& s, vm m) {
  if (spec.spacing == PelSpacing::Smooth) return s.radius;
  return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, s.tet, r.insphere, 4);
}

// illumination(): I = |n . l| at p for the lanes m (and gradient, light direction nonzero), 0 elsewhere.
inline vf illumination(const V3& p, const V3& g, const V3& light, vm m) {
  const vf zero = _mm512_setzero_ps();
  const vf gl = length(g);
  const V3 dl = sub(light, p);
  const vf ll = length(dl);
  const vf value = div(vabs(dot(g, dl)), mul(gl, ll));
  return _mm512_maskz_mov_ps(vm(m & gt(gl, zero) & gt(ll, zero)), value);
}

// pairDerivative(): central where both are inside, one-sided where one is, else 0. Each
// lane's quotient is picked before the one division (the same operands, so the same value).
inline vf pairDerivative(vf Ip, vf Im, vm inP, vm inM, vf I0, vf delta) {
  const vm both = vm(inP & inM);
  vf num = blend(inP, sub(I0, Im), sub(Ip, I0));
  num = blend(both, num, sub(Ip, Im));
  const vf den = blend(both, delta, mul(c(2.0f), delta));
  return _mm512_maskz_div_ps(vm(inP | inM), num, den);
}

// placeStencil's basis: n = grad / |grad| (0, 0, 1 where that is 0); u from nearU projected
// onto the tangent plane where it is long enough (usedNear), else tangentBasis(n).
inline void stencilBasis(const V3& grad, const V3* nearU, V3& u, V3& v, vm& usedNear) {
  const vf zero = _mm512_setzero_ps(), one = c(1.0f);
  const vf gl = length(grad);
  const V3 n = blend(gt(gl, zero), V3{zero, zero, one}, divide(grad, gl));
  const vf ax = vabs(n.x), ay = vabs(n.y), az = vabs(n.z);
  const vm isX = vm(le(ax, ay) & le(ax, az)), isY = vm(~isX & le(ay, az)), isZ = vm(~isX & ~isY);
  const V3 axis{blend(isX, zero, one), blend(isY, zero, one), blend(isZ, zero, one)};
  u = normalize(cross(n, axis));
  usedNear = 0;
  if (nearU) {
    const V3 projected = sub(*nearU, scale(dot(*nearU, n), n));
    usedNear = gt(dot(projected, projected), c(1e-12f));
    u = blend(usedNear, u, normalize(projected));
  }
  v = cross(n, u);
}

// placeStencil on the lanes go: the basis (from nearU, where given and long enough:
// usedNear), the spacing delta = alpha r and the four sample points around centre. The
// lanes without a spacing (a zero-volume tet, where placeStencil takes a neighbour's) join
// odd and leave go.
struct Placed {
  V3 u, v, p[4];
  vf delta;
  vm usedNear;
};
inline Placed placeStencil(const Rec& r, const PelSpec& spec, const Located& at, const V3& centre, const V3* nearU,
                           vm& go, vm& odd) {
  Placed st;
  stencilBasis(at.grad, nearU, st.u, st.v, st.usedNear);
  const vf radius = radiusAt(r, spec, at, go);
  odd = vm(odd | (go & ~gt(radius, _mm512_setzero_ps())));
  go = vm(go & ~odd);
  st.delta = mul(c(spec.alpha), radius);
  const V3 dirs[4] = {st.u, neg(st.u), st.v, neg(st.v)};
  for (int k = 0; k < 4; ++k) st.p[k] = add(centre, scale(st.delta, dirs[k]));
  return st;
}
}  // namespace pel16
}  // namespace

uint32_t PelDetector::evaluate16(const PelQuery* q, int n, const glm::vec3& eye, const PelSpec& spec,
                                 PelStats& stats, PelHint* hint, PelResult* out, size_t base,
                                 std::vector<FilterCase>& filter, bool pairSides, int& secondSides,
                                 Centres& centres, const PelQuery* next, int nextCount) const {
  using namespace pel16;
  const vf zero = _mm512_setzero_ps();
  const Rec r{reinterpret_cast<const int32_t*>(cells_), &mesh_.barycentric.data()[0][0][0],
              reinterpret_cast<const float*>(vertices_), mesh_.insphere.data(),
              reinterpret_cast<const float*>(vertexData_.data())};
  // The queries by rows (PelQuery: x, tet, pixel size; 5 words), lanes from n on repeating the
  // first: words 0-3 (x, tet) and 1-4 (for the pixel size).
  static_assert(sizeof(PelQuery) == 5 * sizeof(float), "a query is 5 words");
  const auto queries = [](const PelQuery* from, int count, V3& at, vi& tets, vf* size) {
    alignas(64) int32_t off[16];
    for (int i = 0; i < 16; ++i) off[i] = i < count ? 5 * i : 0;
    const float* const words = reinterpret_cast<const float*>(from);
    vf row[4];
    loadRows(words, off, row);
    at = V3{row[0], row[1], row[2]};
    tets = _mm512_castps_si512(row[3]);
    if (size) {
      loadRows(words + 1, off, row);
      *size = row[3];
    }
  };
  V3 x;
  vi queryTets;
  vf pixelSize;
  queries(q, n, x, queryTets, &pixelSize);
  const vm lanes = vm((1u << n) - 1u);
  const V3 light{c(eye.x), c(eye.y), c(eye.z)};
  vm odd = 0;

  // The centre (located by the batch before, or now) and its stencil (buildStencil), the
  // hint's nearest stencil giving the starts.
  Located centre;
  if (centres.given) {
    centre = Located{ldi(centres.tet),
                     {ld(centres.grad[0]), ld(centres.grad[1]), ld(centres.grad[2])},
                     ld(centres.radius),
                     vm(centres.inside)};
    tally(centre, ByLane{ldi(centres.steps), vm(centres.odd)}, lanes, odd, stats);
  } else {
    centre = walk(r, x, queryTets, lanes, odd, stats);
  }
  centres.given = false;
  // The next batch's centres, located beside this batch's first side point.
  V3 nextX{zero, zero, zero};  // read only where nextCount > 0, but copied with the side points
  vi nextTets = ci(0);
  if (nextCount > 0) queries(next, nextCount, nextX, nextTets, nullptr);
  const vm nextLanes = vm((1u << nextCount) - 1u);
  const auto keepNext = [&](const Located& l, const ByLane& by) {
    storei(centres.tet, l.tet);
    store(centres.grad[0], l.grad.x);
    store(centres.grad[1], l.grad.y);
    store(centres.grad[2], l.grad.z);
    store(centres.radius, l.radius);
    storei(centres.steps, by.steps);
    centres.inside = l.inside;
    centres.odd = by.odd;
    centres.given = true;
  };
  vm alive = vm(centre.inside & ~odd);
  const Placed st = pel16::placeStencil(r, spec, centre, x, nullptr, alive, odd);
  const V3& u = st.u;
  const V3& v = st.v;
  const V3* const p = st.p;
  const vf delta = st.delta;
  vi start[4] = {centre.tet, centre.tet, centre.tet, centre.tet};
  if (hint && hint->used > 0) {
    vi slot = ci(-1);
    vf best = c(INFINITY);
    for (int i = 0; i < hint->used; ++i) {
      const V3 gap = sub(V3{c(hint->cx[i]), c(hint->cy[i]), c(hint->cz[i])}, x);
      const vf d2 = dot(gap, gap);
      const vm nearer = lt(d2, best);
      slot = blendi(nearer, slot, ci(i));
      best = blend(nearer, best, d2);
    }
    const vm hasSlot = _mm512_cmpge_epi32_mask(slot, ci(0));
    static_assert(PelHint::kSlots == 16, "the hint's slots are permuted as one register");
    // The used slots' points and tets (slots from used on read as 0 and kBoundary).
    const vm usedSlots = vm((1u << hint->used) - 1u);
    for (int k = 0; k < 4; ++k) {
      const vi slotTets = _mm512_mask_load_epi32(ci(-1), usedSlots, hint->tet[k]);
      const vi tet = _mm512_permutexvar_epi32(slot, slotTets);
      const V3 gap = sub(V3{_mm512_permutexvar_ps(slot, _mm512_maskz_load_ps(usedSlots, hint->px[k])),
                            _mm512_permutexvar_ps(slot, _mm512_maskz_load_ps(usedSlots, hint->py[k])),
                            _mm512_permutexvar_ps(slot, _mm512_maskz_load_ps(usedSlots, hint->pz[k]))},
                         p[k]);
      const vm take = vm(hasSlot & ~ieq(tet, ci(-1)) & lt(dot(gap, gap), mul(delta, delta)));
      start[k] = blendi(take, start[k], tet);
    }
  }
  Located sample[4];
  const vm aliveAll[4] = {alive, alive, alive, alive};
  walkGroups<4>(r, p, start, aliveAll, sample, odd, stats);
  alive = vm(alive & ~odd);

  // grad I at the centre for the eye's light, w, and the curvature that picks the first side.
  const vf I0 = pel16::illumination(x, centre.grad, light, lanes);
  vf I[4];
  for (int k = 0; k < 4; ++k) I[k] = pel16::illumination(p[k], sample[k].grad, light, sample[k].inside);
  const vm in[4] = {sample[0].inside, sample[1].inside, sample[2].inside, sample[3].inside};
  const vf du = pel16::pairDerivative(I[0], I[1], in[0], in[1], I0, delta);
  const vf dv = pel16::pairDerivative(I[2], I[3], in[2], in[3], I0, delta);
  const vf g2 = add(mul(du, du), mul(dv, dv));
  const vf iuu = add(sub(I[0], mul(c(2.0f), I0)), I[1]), ivv = add(sub(I[2], mul(c(2.0f), I0)), I[3]);
  const vm curved = vm(in[0] & in[1] & in[2] & in[3] & gt(g2, zero));
  const vf curvature = _mm512_maskz_mov_ps(curved, div(add(mul(mul(du, du), iuu), mul(mul(dv, dv), ivv)), g2));
  const V3 g1 = combine(du, u, dv, v);
  const vf v1 = length(g1);
  alive = vm(alive & gt(delta, zero) & (in[0] | in[1] | in[2] | in[3]) & gt(v1, zero));
  const V3 w = divide(g1, v1);
  const vf scaleFactor = div(c(kPelReferencePixel), pixelSize);
  const vf measureScale = spec.test == PelTest::Paper ? c(1.0f) : mul(scaleFactor, scaleFactor);
  const vf gamma = mul(c(spec.beta), pixelSize), epsilon = c(spec.epsilon);
  const vf firstSign = blend(gt(curvature, zero), c(-1.0f), c(1.0f));
  const vm weak = vm(alive & le(mul(v1, measureScale), epsilon));
  vf vmax = blend(weak, c(-INFINITY), zero);

  // sideMax(gamma, stopEarly, the centre's stencil): the sides in turn; a lane stops once a
  // side rules its hit out. With pairSides the two side points are located at once, for every
  // lane that may need them, though the second is needed only where the first side does not
  // rule the hit out: a lane's walk does not depend on the others', and a second group
  // alongside hides the first's chain of loads, but more lanes walking make more steps per
  // group. Each side then counts the walks it uses (tally).
  V3 sidePoints[2];
  for (int side = 0; side < 2; ++side)
    sidePoints[side] = add(x, scale(mul(side == 0 ? firstSign : neg(firstSign), gamma), w));
  Located sideAt[3];
  ByLane sideBy[3];
  if (pairSides) {
    const vm may = vm(alive & ~weak & ~odd);
    const V3 points[3] = {sidePoints[0], sidePoints[1], nextX};
    const vm mayLanes[3] = {may, may, nextLanes};
    const vi starts[3] = {centre.tet, centre.tet, nextTets};
    if (nextCount > 0) {
      walkGroups<3, true>(r, points, starts, mayLanes, sideAt, odd, stats, sideBy);
      keepNext(sideAt[2], sideBy[2]);
    } else {
      walkGroups<2, true>(r, points, starts, mayLanes, sideAt, odd, stats, sideBy);
    }
  }
  vm stopped = 0;
  for (int side = 0; side < 2; ++side) {
    vm go = vm(alive & ~weak & ~stopped & ~odd);
    if (!go) break;
    if (side == 1) secondSides = count(go);
    const V3& sp = sidePoints[side];
    if (pairSides) {
      tally(sideAt[side], sideBy[side], go, odd, stats);
    } else if (side == 0 && nextCount > 0) {
      const V3 points[2] = {sp, nextX};
      const vm walkLanes[2] = {go, nextLanes};
      const vi starts[2] = {centre.tet, nextTets};
      walkGroups<2, true>(r, points, starts, walkLanes, sideAt, odd, stats, sideBy);
      tally(sideAt[0], sideBy[0], go, odd, stats);
      keepNext(sideAt[1], sideBy[1]);
    } else {
      sideAt[side] = walk(r, sp, centre.tet, go, odd, stats);
    }
    const Located& at = sideAt[side];
    go = vm(go & at.inside & ~odd);
    const Placed sst = pel16::placeStencil(r, spec, at, sp, &u, go, odd);
    const V3& su = sst.u;
    const V3& sv = sst.v;
    const V3* const spk = sst.p;
    const vf sdelta = sst.delta;
    odd = vm(odd | (go & ~gt(sdelta, zero)));  // no spacing: evaluate() locates all four there
    go = vm(go & ~odd);
    if (!go) continue;
    vi sstart[4];
    for (int k = 0; k < 4; ++k) sstart[k] = blendi(vm(sst.usedNear & in[k]), at.tet, sample[k].tet);
    const vf I0s = pel16::illumination(sp, at.grad, light, lanes);
    // The pair along the basis vector nearer to w first (a = 0: u, else v), its bound.
    const vm alongU = ge(vabs(dot(w, su)), vabs(dot(w, sv)));
    const V3 aPlus = blend(alongU, spk[2], spk[0]), aMinus = blend(alongU, spk[3], spk[1]);
    const V3 bPlus = blend(alongU, spk[0], spk[2]), bMinus = blend(alongU, spk[1], spk[3]);
    const V3 aPoints[2] = {aPlus, aMinus};
    const vi aStarts[2] = {blendi(alongU, sstart[2], sstart[0]), blendi(alongU, sstart[3], sstart[1])};
    const vm aLanes[2] = {go, go};
    Located aFound[2];
    walkGroups<2>(r, aPoints, aStarts, aLanes, aFound, odd, stats);
    const Located& ap = aFound[0];
    const Located& am = aFound[1];
    go = vm(go & ~odd);
    const vf Iap = pel16::illumination(aPlus, ap.grad, light, ap.inside), Iam = pel16::illumination(aMinus, am.grad, light, am.inside);
    const vf bound = mul(vabs(pel16::pairDerivative(Iap, Iam, ap.inside, am.inside, I0s, sdelta)), c(1.0f - kPairMargin));
    const vm ruled = vm(go & (ap.inside | am.inside) &
                        le(mul(sub(v1, smax(vmax, bound)), measureScale), epsilon));
    vmax = blend(ruled, vmax, smax(vmax, bound));
    stopped = vm(stopped | ruled);
    go = vm(go & ~ruled);
    // The other pair, and the side's full gradient.
    const V3 bPoints[2] = {bPlus, bMinus};
    const vi bStarts[2] = {blendi(alongU, sstart[0], sstart[2]), blendi(alongU, sstart[1], sstart[3])};
    const vm bLanes[2] = {go, go};
    Located bFound[2];
    walkGroups<2>(r, bPoints, bStarts, bLanes, bFound, odd, stats);
    const Located& bp = bFound[0];
    const Located& bm = bFound[1];
    go = vm(go & ~odd);
    const vf Ibp = pel16::illumination(bPlus, bp.grad, light, bp.inside), Ibm = pel16::illumination(bMinus, bm.grad, light, bm.inside);
    const vm sin0 = vm((alongU & ap.inside) | (~alongU & bp.inside)), sin1 = vm((alongU & am.inside) | (~alongU & bm.inside));
    const vm sin2 = vm((alongU & bp.inside) | (~alongU & ap.inside)), sin3 = vm((alongU & bm.inside) | (~alongU & am.inside));
    const vf sI0 = blend(alongU, Ibp, Iap), sI1 = blend(alongU, Ibm, Iam);
    const vf sI2 = blend(alongU, Iap, Ibp), sI3 = blend(alongU, Iam, Ibm);
    const vf sdu = pel16::pairDerivative(sI0, sI1, sin0, sin1, I0s, sdelta);
    const vf sdv = pel16::pairDerivative(sI2, sI3, sin2, sin3, I0s, sdelta);
    const vm sideOk = vm(go & (sin0 | sin1 | sin2 | sin3));
    vmax = blend(sideOk, vmax, smax(vmax, length(combine(sdu, su, sdv, sv))));
    stopped = vm(stopped | (sideOk & le(mul(sub(v1, vmax), measureScale), epsilon)));
  }

  // The results; the stencil filter (sideMax(delta), no early stop) for the lanes that pass.
  alive = vm(alive & ~odd);
  const vm valid = vm(alive & ~eq(vmax, c(-INFINITY)));
  const vf strength = sub(v1, vmax);
  const vf scaled = mul(mul(strength, scaleFactor), scaleFactor);
  const vf measure = spec.test == PelTest::Paper ? strength : scaled;
  const unsigned pass = unsigned(valid & gt(measure, epsilon));
  alignas(64) float str[16], scl[16], wx[16], wy[16], wz[16], vv1[16], dl[16], gm[16], fs[16], ms[16];
  alignas(64) int32_t ct[16];
  _mm512_store_ps(str, strength);
  _mm512_store_ps(scl, scaled);
  if (pass) {
    _mm512_store_ps(wx, w.x);
    _mm512_store_ps(wy, w.y);
    _mm512_store_ps(wz, w.z);
    _mm512_store_ps(vv1, v1);
    _mm512_store_ps(dl, delta);
    _mm512_store_ps(gm, gamma);
    _mm512_store_ps(fs, firstSign);
    _mm512_store_ps(ms, measureScale);
    storei(ct, centre.tet);
  }
  for (int i = 0; i < n; ++i) {
    if (odd & (1u << i)) continue;
    ++stats.evaluations;
    PelResult& res = out[i];
    res = PelResult{};
    if (!(valid & (1u << i))) continue;
    res.valid = true;
    res.strength = str[i];
    res.scaled = scl[i];
    if (pass & (1u << i)) {
      res.line = true;
      if (spec.stencilFilter && gm[i] < dl[i])
        filter.push_back(FilterCase{q[i].x, glm::vec3(wx[i], wy[i], wz[i]), uint32_t(ct[i]), vv1[i], dl[i], fs[i],
                                    ms[i], base + size_t(i)});
      else
        ++stats.lines;
    }
  }

  // The hint: the stencils of the lanes whose centre was found, in lane order, into the slots
  // from next on (round the ring), as one after another would: those lanes compressed to the
  // front, then rotated to start at slot next, and stored in their slots.
  if (hint) {
    const vm given = vm(centre.inside & ~odd & lanes);
    const int count = pel16::count(given), from = hint->next;
    if (count > 0) {
      static_assert(PelHint::kSlots == 16, "the hint's slots are one register");
      // Slot s takes the compressed lane (s - from) mod 16; the slots written: from, from + 1, ...
      const vi slotIndex = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
      const vi lane = _mm512_and_si512(_mm512_sub_epi32(slotIndex, ci(from)), ci(15));
      const unsigned run = (1u << count) - 1u;
      const vm slots = vm(((run << from) | (run >> (16 - from))) & 0xFFFFu);
      const auto put = [&](float* to, vf v) {
        _mm512_mask_store_ps(to, slots, _mm512_permutexvar_ps(lane, _mm512_maskz_compress_ps(given, v)));
      };
      put(hint->cx, x.x);
      put(hint->cy, x.y);
      put(hint->cz, x.z);
      for (int k = 0; k < 4; ++k) {
        put(hint->px[k], p[k].x);
        put(hint->py[k], p[k].y);
        put(hint->pz[k], p[k].z);
        _mm512_mask_store_epi32(
            hint->tet[k], slots,
            _mm512_permutexvar_epi32(lane, _mm512_maskz_compress_epi32(given, sample[k].tet)));
      }
      hint->used = from + count > PelHint::kSlots ? PelHint::kSlots : std::max(hint->used, from + count);
      hint->next = (from + count) % PelHint::kSlots;
    }
  }
  return unsigned(odd & lanes);
}

uint32_t PelDetector::filter16(const FilterCase* fc, int n, const glm::vec3& eye, const PelSpec& spec,
                               PelStats& stats, bool* rejected) const {
  using namespace pel16;
  const vf zero = _mm512_setzero_ps();
  const Rec r{reinterpret_cast<const int32_t*>(cells_), &mesh_.barycentric.data()[0][0][0],
              reinterpret_cast<const float*>(vertices_), mesh_.insphere.data(),
              reinterpret_cast<const float*>(vertexData_.data())};
  alignas(64) float f[9][16];
  alignas(64) int32_t ct[16];
  for (int i = 0; i < 16; ++i) {
    const FilterCase& e = fc[i < n ? i : 0];
    const float v[9] = {e.x.x, e.x.y, e.x.z, e.w.x, e.w.y, e.w.z, e.v1, e.d, e.firstSign};
    for (int k = 0; k < 9; ++k) f[k][i] = v[k];
    ct[i] = int32_t(e.tet);
  }
  const vm lanes = vm((1u << n) - 1u);
  const V3 x{ld(f[0]), ld(f[1]), ld(f[2])}, w{ld(f[3]), ld(f[4]), ld(f[5])}, light{c(eye.x), c(eye.y), c(eye.z)};
  const vf v1 = ld(f[6]), d = ld(f[7]), firstSign = ld(f[8]);
  vm odd = 0;
  vf vmax = c(-INFINITY);
  // sideMax(d, no early stop, no near stencil): both sides, each with its own tangent basis.
  // Their walks at once (the two side points, then their stencils' eight samples), since a
  // side's walks do not depend on the other side's: one side after the other would leave out
  // of the second the lanes that met a zero-volume tet in the first, but those are odd either
  // way (evaluate() takes them; the counters count their walks).
  V3 sidePoint[2];
  const vi sideStart[2] = {ldi(ct), ldi(ct)};
  const vm sideLanes[2] = {lanes, lanes};
  Located at[2];
  for (int side = 0; side < 2; ++side) {
    const vf sign = side == 0 ? firstSign : neg(firstSign);
    sidePoint[side] = add(x, scale(mul(sign, d), w));
  }
  walkGroups<2>(r, sidePoint, sideStart, sideLanes, at, odd, stats);
  Placed sst[2];
  vm go[2];
  V3 samplePoint[8];
  vi sampleStart[8];
  vm sampleLanes[8];
  for (int side = 0; side < 2; ++side) {
    go[side] = vm(lanes & at[side].inside & ~odd);
    sst[side] = pel16::placeStencil(r, spec, at[side], sidePoint[side], nullptr, go[side], odd);
    for (int k = 0; k < 4; ++k) {
      samplePoint[4 * side + k] = sst[side].p[k];
      sampleStart[4 * side + k] = at[side].tet;
      sampleLanes[4 * side + k] = go[side];
    }
  }
  Located found[8];
  walkGroups<8>(r, samplePoint, sampleStart, sampleLanes, found, odd, stats);
  for (int side = 0; side < 2; ++side) {
    const vm ok = vm(go[side] & ~odd);
    const V3& su = sst[side].u;
    const V3& sv = sst[side].v;
    const V3* const spk = sst[side].p;
    const vf sdelta = sst[side].delta;
    const Located* const s = found + 4 * side;
    const vf I0s = pel16::illumination(sidePoint[side], at[side].grad, light, lanes);
    vf I[4];
    for (int k = 0; k < 4; ++k) I[k] = pel16::illumination(spk[k], s[k].grad, light, s[k].inside);
    const vf du = pel16::pairDerivative(I[0], I[1], s[0].inside, s[1].inside, I0s, sdelta);
    const vf dv = pel16::pairDerivative(I[2], I[3], s[2].inside, s[3].inside, I0s, sdelta);
    const vm sideOk = vm(ok & gt(sdelta, zero) & (s[0].inside | s[1].inside | s[2].inside | s[3].inside));
    vmax = blend(sideOk, vmax, smax(vmax, length(combine(du, su, dv, sv))));
  }
  const unsigned over = unsigned(gt(vmax, v1));
  for (int i = 0; i < n; ++i) rejected[i] = (over >> i) & 1u;
  return unsigned(odd & lanes);
}
PHOTIC_TARGET_END
#else
uint32_t PelDetector::evaluate16(const PelQuery*, int, const glm::vec3&, const PelSpec&, PelStats&, PelHint*,
                                 PelResult*, size_t, std::vector<FilterCase>&, bool, int&, Centres&,
                                 const PelQuery*, int) const {
  throw Error("the line test's vector lanes are not built for this platform");
}
uint32_t PelDetector::filter16(const FilterCase*, int, const glm::vec3&, const PelSpec&, PelStats&, bool*) const {
  throw Error("the line test's vector lanes are not built for this platform");
}
#endif

}  // namespace photic
