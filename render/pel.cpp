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
  glm::vec3 p[4], grad[4];
};

PelDetector::PelDetector(const TetMesh& mesh, const FieldGradients& gradients) : mesh_(mesh) {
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
// compiler keeps them in registers across the walk's stores). Vertex ids and neighbour codes
// come from the walk records when given (the mesh may have released its own,
// TetMesh::releaseTopology), else from the mesh.
struct PelDetector::Records {
  const glm::uvec4* cells;
  const glm::uvec4* tets;
  const uint32_t* neighbors;
  const float* barycentric;
  const glm::vec3* positions;
  const glm::vec4* vertices;
  const float* insphere;
  const glm::vec4* vertexData;
  glm::uvec4 vertexIds(uint32_t t) const { return cells ? cells[2 * size_t(t)] : tets[t]; }
  uint32_t neighbor(uint32_t t, int f) const {
    return cells ? cells[2 * size_t(t) + 1][f] : neighbors[faceCode(t, uint32_t(f))];
  }
};

PelDetector::Records PelDetector::records() const {
  return Records{cells_,
                 mesh_.tets.data(),
                 mesh_.neighbors.data(),
                 &mesh_.barycentric.data()[0][0][0],
                 mesh_.positions.data(),
                 vertices_,
                 mesh_.insphere.data(),
                 vertexData_.data()};
}

// One step of a point-location walk. The barycentric coordinates are (1 - l.x - l.y - l.z,
// l.x, l.y, l.z), l = B (p - v0) as glm computes a mat3 times a vec3; the walk leaves by the
// face of the most negative one (the first of equal ones) and stops where that one is at
// least -1e-6 (inclusive, so that a point on a shared face is found from either side). With
// SSE the same operations in the same order, four at a time: the same results bit for bit.
[[gnu::always_inline]] inline PelDetector::Step PelDetector::step(const Records& r, const glm::vec3& p,
                                                                  uint32_t& t, uint32_t& previous,
                                                                  glm::vec4& blend) {
  const glm::uvec4 q = r.vertexIds(t);
  const float* const B = r.barycentric + 9 * size_t(t);
#if PHOTIC_PEL_SSE
  const glm::vec3& v0 = r.positions[q[0]];
  const __m128 origin = r.vertices ? _mm_loadu_ps(&r.vertices[q[0]].x) : _mm_setr_ps(v0.x, v0.y, v0.z, 0.0f);
  const __m128 d = _mm_sub_ps(_mm_setr_ps(p.x, p.y, p.z, 0.0f), origin);
  // The columns of B: floats 0-2, 3-5 and 6-8 (the last loaded from 5 on, within the matrix).
  const __m128 c0 = _mm_loadu_ps(B), c1 = _mm_loadu_ps(B + 3);
  const __m128 c2 = _mm_shuffle_ps(_mm_loadu_ps(B + 5), _mm_loadu_ps(B + 5), _MM_SHUFFLE(3, 3, 2, 1));
  const __m128 l = _mm_add_ps(
      _mm_add_ps(_mm_mul_ps(c0, _mm_shuffle_ps(d, d, 0x00)), _mm_mul_ps(c1, _mm_shuffle_ps(d, d, 0x55))),
      _mm_mul_ps(c2, _mm_shuffle_ps(d, d, 0xAA)));
  const float lx = _mm_cvtss_f32(l), ly = _mm_cvtss_f32(_mm_shuffle_ps(l, l, 0x55)),
              lz = _mm_cvtss_f32(_mm_shuffle_ps(l, l, 0xAA));
#else
  const glm::mat3& m = *reinterpret_cast<const glm::mat3*>(B);
  const glm::vec3 l3 = m * (p - r.positions[q[0]]);
  const float lx = l3.x, ly = l3.y, lz = l3.z;
#endif
  // A zero-volume tet has B = 0, so l = 0: only then is its radius read (one array less).
  if (!(lx != 0.0f || ly != 0.0f || lz != 0.0f || r.insphere[t] > 0.0f)) {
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
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0x00), _mm_loadu_ps(&r.vertexData[q[0]].x)));
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0x55), _mm_loadu_ps(&r.vertexData[q[1]].x)));
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0xAA), _mm_loadu_ps(&r.vertexData[q[2]].x)));
    b = _mm_add_ps(b, _mm_mul_ps(_mm_shuffle_ps(lambda, lambda, 0xFF), _mm_loadu_ps(&r.vertexData[q[3]].x)));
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
  while (active) {
#pragma GCC unroll 4
    for (int k = 0; k < 4; ++k) {
      if (!(active & (1u << k))) continue;
      ++taken;
      glm::vec4 blend;
      const Step how = step(r, st.p[k], t[k], previous[k], blend);
      if (how == Step::Moved && ++steps[k] < kPelMaxLocateSteps) continue;
      if (how == Step::Found) {
        st.tet[k] = t[k];
        st.grad[k] = glm::vec3(blend);
      } else {
        ++stats.outside;
      }
      st.inside[k] = how == Step::Found;
      active &= ~(1u << k);
    }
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
  int slot = -1;
  if (!near && hint) {
    float best = INFINITY;
    for (int i = 0; i < hint->used; ++i) {
      const glm::vec3 gap = hint->centre[i] - c.p;
      const float d2 = glm::dot(gap, gap);
      if (d2 < best) best = d2, slot = i;
    }
  }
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
    hint->centre[i] = c.p;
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

glm::vec3 PelDetector::illuminationGradient(const Sample& c, const Stencil& st, const glm::vec3& light,
                                            bool& ok, float* curvature) const {
  ok = false;
  if (curvature) *curvature = 0.0f;
  if (!(st.delta > 0.0f)) return glm::vec3(0.0f);
  float I[4];
  for (int k = 0; k < 4; ++k) I[k] = st.inside[k] ? illumination(st.p[k], st.grad[k], light) : 0.0f;
  const float I0 = illumination(c.p, c.grad, light);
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
    const glm::vec3 g1 = illuminationGradient(c, st, light, ok, &curvature);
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
        if (stopEarly && sst.delta > 0.0f) {
          // The pair of samples along the basis vector nearer to w first: |grad I| at the
          // side is at least that pair's |dI|, which often rules the hit out already, and the
          // other pair is then not located. The margin covers the rounding of |grad I| (a
          // few ulps), so this rules out only what the full gradient would: the same lines.
          const int a = std::abs(glm::dot(w, sst.u)) >= std::abs(glm::dot(w, sst.v)) ? 0 : 2;
          locateSamples(sst, 3u << a, stats);
          rest &= ~(3u << a);
          if (sst.inside[a] || sst.inside[a + 1]) {
            float I[4] = {0.0f, 0.0f, 0.0f, 0.0f};
            for (int k = a; k < a + 2; ++k)
              if (sst.inside[k]) I[k] = illumination(sst.p[k], sst.grad[k], light);
            const float I0 = illumination(side.p, side.grad, light);
            const float bound = std::abs(pairDerivative(sst, I, I0, a, a + 1)) * (1.0f - kPairMargin);
            if ((v1 - std::max(vmax, bound)) * measureScale <= spec.epsilon) {
              vmax = std::max(vmax, bound);
              break;
            }
          }
        }
        locateSamples(sst, rest, stats);
        bool sideOk = false;
        const glm::vec3 g = illuminationGradient(side, sst, light, sideOk);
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
