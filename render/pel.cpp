#include "render/pel.h"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#define PHOTIC_PEL_SSE 1
#else
#define PHOTIC_PEL_SSE 0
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
    if (slot >= 0 && hint->tet[slot][k] != kBoundary) {
      const glm::vec3 gap = hint->p[slot][k] - st.p[k];
      if (glm::dot(gap, gap) < hintRadius2) st.start[k] = hint->tet[slot][k];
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
      hint->p[i][k] = st.p[k];
      hint->tet[i][k] = st.tet[k];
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
    // |grad I| at x -+ d w; -inf where neither side is inside the mesh. With stopEarly, once
    // one side already rules the line out (v1 - v_side is an upper bound of the strength),
    // the other is not evaluated.
    // The side first where |grad I| is likely the larger (d|grad I|/dw = w.H w, estimated by
    // the centre stencil's curvature along w): it is the one more likely to rule the line out.
    const float firstSign = curvature > 0.0f ? 1.0f : -1.0f;
    auto sideMax = [&](float d, bool stopEarly, const Stencil* near) {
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
    };
    // strength <= v1 (|grad I| >= 0 on the sides): a weak v1 rules the hit out before any
    // side is evaluated, and v1 is then the bound reported.
    const bool weak = !spec.exactStrength && v1 * measureScale <= spec.epsilon;
    const float vmax = weak ? 0.0f : sideMax(gamma, !spec.exactStrength, &st);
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
      result.line = !(spec.stencilFilter && gamma < st.delta && sideMax(st.delta, false, nullptr) > v1);
  }
  if (result.line) ++stats.lines;
  return result;
}

}  // namespace photic
