#include "render/renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "core/error.h"
#include "core/timer.h"
#include "render/walk_kernel.h"

// The walk is compiled for the x86-64 baseline and for x86-64-v3 (AVX2) and -v4 (AVX-512),
// and the loader picks the one the CPU runs (an ifunc): the same binary everywhere, 4-5 %
// fewer CPU-seconds on torus64 where AVX is there (docs/performance.md). The file is built
// with -ffp-contract=off, so no clone uses FMA and all give the same bits. Not under
// ThreadSanitizer: the instrumented ifunc resolver runs while the loader relocates, before
// the sanitizer's runtime is up, and crashes there.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__) && !defined(__SANITIZE_THREAD__)
#define PHOTIC_WALK_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define PHOTIC_WALK_CLONES
#endif

namespace photic {

using walk::crossing;
using walk::loadVertex;
using walk::localIndex;
using walk::RayFrame;
using walk::RayVertex;

void RenderStats::add(const RenderStats& o) {
  rays += o.rays;
  raysInMesh += o.raysInMesh;
  cellSteps += o.cellSteps;
  entryQueries += o.entryQueries;
  reentries += o.reentries;
  isoHits += o.isoHits;
  behindEyeSteps += o.behindEyeSteps;
  ambiguousExits += o.ambiguousExits;
  earlyTerminated += o.earlyTerminated;
  packetSteps += o.packetSteps;
  if (o.stepCapRays && !stepCapRays) {
    firstStepCapX = o.firstStepCapX;
    firstStepCapY = o.firstStepCapY;
    firstStepCapTet = o.firstStepCapTet;
  }
  stepCapRays += o.stepCapRays;
  pel.add(o.pel);
}

struct Renderer::PixelOut {
  glm::vec4 acc{0.0f};
  float depth = INFINITY;
  glm::vec3 normal{0.0f};
  int iso = -1;
  bool stepCap = false;
  uint32_t stepCapTet = kBoundary;
  double walkLength = 0;
  int segments = 0;
  bool pelTested = false, line = false;  // the first line test along the ray
  PelHint* pelHint = nullptr;            // the tile's (see PelHint)
  float farthestEntry = INFINITY;        // no entry face beyond this depth (EntryScene::Coverage)
  uint32_t firstFace = kBoundary;        // the face the ray enters by first (Coverage::entries), if known
  float lineStrength = NAN, lineScaled = NAN;
};

namespace {

// The coverage cull's blocks (EntryScene::Coverage): 4x4 pixels (2^2), a float each. A ray that has
// left the walked part beyond its block's farthest face depth by more than the slack (unit-cube
// lengths; the re-entry query starts 1e-5 before the exit) queries no more.
constexpr int kCoverageShift = 2;
constexpr float kCoverageSlack = 1e-4f;

// Barycentric point on a face by global vertex ids (for the normal at isosurface hits).
struct FacePoint {
  uint32_t g[3];
  float w[3];
  void set(const RayVertex& a, const RayVertex& b, const RayVertex& c, const float wf[3]) {
    g[0] = a.id;
    g[1] = b.id;
    g[2] = c.id;
    for (int k = 0; k < 3; ++k) w[k] = wf[k];
  }
};

glm::vec3 shade(const RenderSettings& s, const IsoSpec& iso, glm::vec3 n, const glm::vec3& x, const glm::vec3& d) {
  if (glm::dot(n, d) > 0.0f) n = -n;  // two-sided: the side facing the viewer
  glm::vec3 diffuse(0.0f), specular(0.0f);
  for (const LightSpec& light : s.lights) {
    glm::vec3 l;
    switch (light.kind) {
      case LightKind::Headlight: l = -d; break;
      case LightKind::Directional: l = -light.direction; break;
      default: {
        glm::vec3 dl = light.position - x;
        float len = glm::length(dl);
        l = len > 0 ? dl / len : -d;
      }
    }
    float ndl = glm::dot(n, l);
    if (ndl <= 0.0f) continue;
    diffuse += light.color * ndl;
    glm::vec3 h = l - d;
    float hl = glm::length(h);
    if (hl > 0) specular += light.color * std::pow(std::max(glm::dot(n, h / hl), 0.0f), s.shading.shininess);
  }
  return iso.color * (s.shading.ambient + s.shading.diffuse * diffuse) + s.shading.specular * specular;
}

inline void composite(glm::vec4& acc, const glm::vec4& c) { acc += (1.0f - acc.a) * c; }

}  // namespace

// Position and value side by side: one cache line per vertex the walk visits.
std::vector<glm::vec4> Renderer::walkVertices(const TetMesh& mesh, const std::vector<float>& scalar) {
  std::vector<glm::vec4> v(mesh.vertexCount());
  for (size_t i = 0; i < v.size(); ++i) v[i] = glm::vec4(mesh.positions[i], scalar[i]);
  return v;
}

std::vector<Renderer::WalkCell> Renderer::walkCells(const TetMesh& mesh) {
  if (mesh.tets.size() != mesh.tetCount())
    throw Error("the renderer needs the mesh's tets and neighbours (this mesh has released them)");
  static_assert(sizeof(WalkCell) == kCellWords * sizeof(glm::uvec4));
  std::vector<WalkCell> cells(mesh.tetCount());
  for (size_t t = 0; t < cells.size(); ++t)
    cells[t] = WalkCell{mesh.tets[t], glm::uvec4(mesh.neighbors[4 * t], mesh.neighbors[4 * t + 1],
                                                 mesh.neighbors[4 * t + 2], mesh.neighbors[4 * t + 3])};
  return cells;
}

Renderer::Renderer(const TetMesh& mesh, const FieldGradients& gradients, int field, const PreIntegrator& preintegrator)
    : mesh_(mesh),
      scalar_(mesh.fields.at(static_cast<size_t>(field)).values),
      vertices_(walkVertices(mesh, scalar_)),
      cells_(walkCells(mesh)),
      pre_(preintegrator),
      entry_(mesh),
      // The PEL test's point-location walks read the same records.
      pel_(mesh, gradients, cellWords(), vertices_.data()) {
  boundsLo_ = glm::vec3(INFINITY);
  boundsHi_ = glm::vec3(-INFINITY);
  for (const glm::vec3& p : mesh.positions) {
    boundsLo_ = glm::min(boundsLo_, p);
    boundsHi_ = glm::max(boundsHi_, p);
  }
}

float Renderer::startDistance(const Ray& ray) const {
  // An eye inside the mesh's bounds: start the walk outside them, behind the eye, and
  // integrate only from the eye on (the walk itself locates the eye).
  const glm::vec3 lo = boundsLo_ - 1e-4f, hi = boundsHi_ + 1e-4f;
  const glm::vec3& o = ray.origin;
  if (o.x < lo.x || o.y < lo.y || o.z < lo.z || o.x > hi.x || o.y > hi.y || o.z > hi.z) return 0.0f;
  float back = INFINITY;
  for (int k = 0; k < 3; ++k) {
    float dk = -ray.direction[k];  // walking backwards
    if (dk > 0) back = std::min(back, (hi[k] - o[k]) / dk);
    else if (dk < 0) back = std::min(back, (lo[k] - o[k]) / dk);
  }
  return back + 1e-3f;
}

[[gnu::always_inline]] inline bool Renderer::hitsBounds(const Ray& ray) const {
  // The bounds grown by 1e-4 (unit-cube lengths; the mesh spans about 1): rounding in the
  // slab test cannot cull a ray Embree would find entering the mesh.
  float t0 = 0.0f, t1 = INFINITY;
  for (int k = 0; k < 3; ++k) {
    const float lo = boundsLo_[k] - 1e-4f, hi = boundsHi_[k] + 1e-4f, o = ray.origin[k], d = ray.direction[k];
    if (d == 0.0f) {
      if (o < lo || o > hi) return false;
      continue;
    }
    float ta = (lo - o) / d, tb = (hi - o) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 * 1.0001f + 1e-4f;
}

Renderer::View Renderer::makeView(const Camera& camera) {
  View v;
  v.eye = glm::vec3(camera.eye());
  v.forward = glm::vec3(camera.forward());
  v.orthographic = camera.projection() == Projection::Orthographic;
  v.pixelSize = static_cast<float>(camera.pixelSize(1.0));
  return v;
}

// Lines composite in front of their surface at the same depth: opaque lines (the default)
// hide the surface, translucent ones tint it.
void Renderer::isoHit(const RenderSettings& s, const View& view, const IsoHit& h, glm::vec4& acc, PixelOut& out,
                      RenderStats& stats) const {
  const IsoSpec& iso = s.isosurfaces[size_t(h.iso)];
  const bool linesStyle = s.style == RenderStyle::Lines;
  if (linesStyle && !iso.pel.enabled) return;  // the lines style draws only surfaces with lines
  ++stats.isoHits;
  const float gl = glm::length(h.gradient);
  const glm::vec3 n = gl > 0 ? h.gradient / gl : -h.direction;
  const glm::vec3 hitPoint = h.origin + h.t * h.direction;
  // Only where the hit can still show: a line behind 1/256 of transmittance changes no pixel.
  if (iso.pel.enabled && 1.0f - acc.a > 1.0f / 256.0f) {
    const PelResult r = pel_.evaluate(hitPoint, h.tet, view.eye, view.pixelSizeAt(hitPoint), iso.pel, stats.pel, out.pelHint);
    if (!out.pelTested) {
      out.pelTested = true;
      out.line = r.line;
      if (r.valid) {
        out.lineStrength = r.strength;
        out.lineScaled = r.scaled;
      }
    }
    if (r.line) composite(acc, glm::vec4(iso.pel.color * iso.pel.opacity, iso.pel.opacity));
  }
  if (linesStyle) {
    composite(acc, glm::vec4(glm::vec3(s.background), 1.0f));  // an occluder the colour of the paper
  } else {
    const glm::vec3 rgb = shade(s, iso, n, hitPoint, h.direction);
    composite(acc, glm::vec4(rgb * iso.opacity, iso.opacity));
  }
  if (out.iso < 0) {
    out.iso = h.iso;
    out.depth = h.t - h.tStart;
    out.normal = glm::dot(n, h.direction) > 0 ? -n : n;
  }
}

// The state of one ray's walk between two steps.
//
// The entry face is a ring r[0], r[1], r[2] in the order whose normal points out of the
// current tet, with e[k] = D(r[k] -> r[k+1]), where D(a -> b) = a.x b.y - a.y b.x is the
// value of edge a -> b (D(b -> a) is exactly -D(a -> b): the same two products). Each step
// loads and projects only the tet's fourth vertex v, computes D(v -> r[k]), and the exit
// face (v, x, y) replaces the one ring vertex it lacks by v: the ring stays in order.
//
// The walk's frame starts at the first entry point: coordinates relative to a nearby origin
// keep the projections, and so every crossing depth, accurate to float resolution of the
// mesh size rather than of the distance to the eye. All t are measured from there.
struct Renderer::Walk {
  RayFrame frame;
  RayVertex r[3];
  float e[3];
  uint32_t tet;
  int entryFace;
  float tIn, sIn;      // where the ray enters the current tet
  float tStart;        // the eye
  float chordStart;    // where the ray last entered the walked part
  int steps = 0;
  int piece = -1;      // the TF piece of sIn when known (pre_.segment carries it along the ray)
  bool reentry = false;
  FacePoint pIn;       // the entry point by vertex ids and weights (isosurface normals)
  // Colour and counters, written back once per ray.
  glm::vec4 acc{0.0f};
  uint64_t cellSteps = 0, behindEye = 0, ambiguous = 0;
};

template <bool kIso>
[[gnu::always_inline]] inline void Renderer::enterFace(Walk& w) const {
  walk::enterRing(vertices_.data(), w.frame, cells_[w.tet].vertex, kFaceVertices[w.entryFace].data(), w.r, w.e);
  // Entering: the outward edges are negative; their negatives weigh the entry point.
  float wt[3];
  crossing(w.r[0], w.r[1], w.r[2], -w.e[0], -w.e[1], -w.e[2], wt, w.tIn, w.sIn);
  w.tIn = boundaryT(w.frame.o, w.frame.d, faceCode(w.tet, uint32_t(w.entryFace)), w.tIn);
  if constexpr (kIso) w.pIn.set(w.r[0], w.r[1], w.r[2], wt);
}

template <bool kIso>
[[gnu::always_inline]] inline bool Renderer::beginWalk(const Ray& ray, float tStart, const EntryScene& entry,
                                                       uint32_t firstFace, Walk& w, RenderStats& stats) const {
  EntryHit hit;
  if (!(firstFace != kBoundary && rasterHit(ray, firstFace, hit))) {
    // A ray that misses the mesh's bounds misses its boundary: no Embree query (on the small
    // meshes most of the image's rays miss, and a slab test costs a tenth of a query). The
    // rays whose pixel no entry face reaches (EntryScene::Coverage) render() and
    // tracePackets() do not even make.
    if (!hitsBounds(ray)) return false;
    ++stats.entryQueries;
    if (!entry.next(ray.origin, ray.direction, 0.0f, kBoundary, hit)) return false;
  }
  ++stats.raysInMesh;
  w.frame = RayFrame(Ray{ray.origin + hit.t * ray.direction, ray.direction});
  w.tStart = tStart - hit.t;
  w.tet = codeTet(hit.faceCode);
  w.entryFace = static_cast<int>(codeFace(hit.faceCode));
  enterFace<kIso>(w);
  w.chordStart = w.tIn;
  return true;
}

// One cell: the exit face, the segment's integral (and isosurface crossings), and the next
// cell (or the next entry found by Embree). False when the ray is done.
template <bool kVolume, bool kIso, bool kLog, bool kChords>
[[gnu::always_inline]] inline bool Renderer::walkStep(Walk& w, const RenderSettings& s, const View& view,
                                                      const WalkRegion* region, const EntryScene& entry,
                                                      PixelOut& out, RenderStats& stats,
                                                      std::vector<TraceStep>* log) const {
  RayVertex* const r = w.r;
  float* const e = w.e;
  const float earlyTermination = s.earlyTermination;
  const bool table = s.integrator == Integrator::Table;
  if (++w.steps > s.maxSteps) {
    out.stepCap = true;
    out.stepCapTet = w.tet;
    return false;
  }
  const WalkCell& cell = cells_[w.tet];
  const glm::uvec4 q = cell.vertex;
  const RayVertex v = loadVertex(vertices_.data(), w.frame, q[w.entryFace]);
  // The exit face (v, x, y), outward, x = r[ix], y = r[iy], and the ring vertex it lacks
  // r[io]. The vertex and face selections below branch, as exitCase does: see there.
  float d[3];
  int which;
  if (!walk::exitCase(v, r, d, which)) ++w.ambiguous;
  const auto [ix, iy, io] = walk::exitIndices(which);
  const int exitFace = localIndex(q, r[io].id);
  const uint32_t code = faceCode(w.tet, static_cast<uint32_t>(exitFace));
  const uint32_t nb = cell.neighbor[exitFace];
  // Leaving the walked part: at the mesh's boundary, or into a tet that adds nothing.
  const bool leaves = nb == kBoundary || (region && !region->walked(codeTet(nb)));
  float wt[3], tOut, sOut;
  // Outward edges of (v, x, y): v->x is d[ix], x->y is -e[iy], y->v is -d[iy].
  crossing(v, r[ix], r[iy], d[ix], -e[iy], -d[iy], wt, tOut, sOut);
  if (nb == kBoundary) tOut = boundaryT(w.frame.o, w.frame.d, code, tOut);
  const float tIn = w.tIn, sIn = w.sIn, tStart = w.tStart;
  tOut = std::max(tOut, tIn);
  FacePoint pOut;
  if constexpr (kIso) pOut.set(v, r[ix], r[iy], wt);
  if constexpr (kLog)
    log->push_back(TraceStep{w.tet, w.entryFace, exitFace, tIn - tStart, tOut - tStart, sIn, sOut, w.reentry});
  w.reentry = false;

  glm::vec4 acc = w.acc;
  if (tOut <= tStart) {
    ++w.behindEye;
    w.piece = -1;
  } else {
    ++w.cellSteps;
    // Clip the segment to start at the eye.
    float ta = tIn, sa = sIn, fa = 0.0f;  // where the part still to integrate starts
    if (ta < tStart) {
      fa = (tStart - tIn) / (tOut - tIn);
      sa = sIn + fa * (sOut - sIn);
      ta = tStart;
      w.piece = -1;
    }
    if constexpr (kChords) {
      out.walkLength += double(tOut) - double(ta);
      ++out.segments;
    }
    if constexpr (kIso) {
      // Isosurface crossings in this segment, in ray order; (s >= value) decides the side,
      // so a vertex exactly at the isovalue is crossed once.
      const int isoCount = static_cast<int>(s.isosurfaces.size());
      const float segLen = tOut - tIn;
      const bool up = sOut > sa;
      for (int k = 0; k < isoCount && acc.a < earlyTermination; ++k) {
        const int isoIndex = up ? k : isoCount - 1 - k;
        const float value = s.isosurfaces[size_t(isoIndex)].value;
        if ((sa >= value) == (sOut >= value)) continue;
        const float f = std::clamp((value - sIn) / (sOut - sIn), fa, 1.0f);
        const float tHit = tIn + f * segLen;
        if constexpr (kVolume)
          composite(acc, table ? pre_.segment(sa, value, tHit - ta) : pre_.segmentExact(sa, value, tHit - ta));
        // The gradients from the line test's vertex records (the same values as the mesh's).
        const glm::vec4* vertexData = pel_.vertexData();
        glm::vec3 grad(0.0f);
        for (int k2 = 0; k2 < 3; ++k2) {
          grad += (1.0f - f) * w.pIn.w[k2] * glm::vec3(vertexData[w.pIn.g[k2]]);
          grad += f * pOut.w[k2] * glm::vec3(vertexData[pOut.g[k2]]);
        }
        isoHit(s, view, IsoHit{w.tet, isoIndex, tHit, grad, w.frame.o, w.frame.u, w.frame.v, w.frame.d, tStart}, acc,
               out, stats);
        ta = tHit;
        sa = value;
        w.piece = -1;
      }
    }
    if constexpr (kVolume) {
      if (acc.a < earlyTermination)
        composite(acc, table ? pre_.segment(sa, sOut, tOut - ta, w.piece) : pre_.segmentExact(sa, sOut, tOut - ta));
    }
    if (acc.a >= earlyTermination) {
      ++stats.earlyTerminated;
      w.acc = acc;
      return false;
    }
  }
  w.acc = acc;

  if (leaves) {
    // Left the mesh (or the walked part): Embree finds where the ray enters again
    // (cavities, holes, seams; the next tet that counts), unless the ray is past every entry
    // face its pixel sees.
    if (glm::dot(w.frame.o + tOut * w.frame.d - view.eye, view.forward) > out.farthestEntry + kCoverageSlack)
      return false;
    ++stats.entryQueries;
    const float tNear = std::max({tOut - 1e-5f, w.chordStart + 1e-7f, 0.0f});
    EntryHit hit;
    if (!entry.next(w.frame.o, w.frame.d, tNear, code, hit)) return false;
    ++stats.reentries;
    w.tet = codeTet(hit.faceCode);
    w.entryFace = static_cast<int>(codeFace(hit.faceCode));
    enterFace<kIso>(w);
    w.piece = -1;
    w.tIn = std::max(w.tIn, tOut);
    w.chordStart = w.tIn;
    w.reentry = true;
    return true;
  }
  w.tet = codeTet(nb);
  w.entryFace = static_cast<int>(codeFace(nb));
  walk::passFace(r, e, d, v, walk::ExitIndices{ix, iy, io});
  w.tIn = tOut;
  w.sIn = sOut;
  if constexpr (kIso) w.pIn = pOut;
  return true;
}

template <bool kVolume, bool kIso, bool kLog, bool kChords>
PHOTIC_WALK_CLONES void Renderer::traceRay(const Ray& ray, float tStart, const RenderSettings& s, const View& view,
                        const WalkRegion* region, PixelOut& out, RenderStats& stats, std::vector<TraceStep>* log) const {
  const EntryScene& entry = entryOf(region);
  Walk w;
  w.acc = out.acc;
  if (!beginWalk<kIso>(ray, tStart, entry, out.firstFace, w, stats)) return;
  while (walkStep<kVolume, kIso, kLog, kChords>(w, s, view, region, entry, out, stats, log)) {
  }
  out.acc = w.acc;
  stats.cellSteps += w.cellSteps;
  stats.behindEyeSteps += w.behindEye;
  stats.ambiguousExits += w.ambiguous;
}

// ---------------------------------------------------------------------------------------
// The packet walk: 8 rays side by side in the lanes of AVX2 registers, each in its own cell
// (no coherence needed: each lane loads its own records). One vector step does for every
// lane what walkStep() does in the common case: a cell inside the walked part, in front of
// the eye, a thin segment within the lane's TF piece or across one control point. A lane
// whose step is anything else (the mesh's boundary or the walked part's, an ambiguous exit,
// an isovalue, the eye, the step cap) has that step done by walkStep() itself and goes back
// to its lane; one whose segment alone is (thick, or over more than one control point) has
// it integrated as walkStep() integrates it. The vector step computes what walkStep()
// computes, operation for operation, in the same order and without FMA (this file is built
// with -ffp-contract=off): the images are bit for bit those of the one-ray walk
// (tests/render/packets_test.cpp). Lanes refill from the tile's next pixels as rays finish.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define PHOTIC_HAVE_PACKETS 1
#else
#define PHOTIC_HAVE_PACKETS 0
#endif

bool Renderer::packetsAvailable() {
#if PHOTIC_HAVE_PACKETS
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
#else
  return false;
#endif
}

bool Renderer::usesPackets(const RenderSettings& s) const {
  // The lanes address the records and vertices with 32-bit offsets.
  const bool volume = s.drawsVolume();
  return s.packets && packetsAvailable() && (volume || !s.isosurfaces.empty()) &&
         (!volume || s.integrator == Integrator::Table) && cells_.size() < (size_t(1) << 28) &&
         vertices_.size() < (size_t(1) << 29);
}

#if PHOTIC_HAVE_PACKETS
}  // namespace photic
#include <immintrin.h>
namespace photic {

// Everything from here to tracePackets' end is compiled for AVX2 (lambdas too); it runs only
// where packetsAvailable(). Only functions defined in this part get these options.
#pragma GCC push_options
#pragma GCC target("avx2,bmi,bmi2,popcnt")
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {
// PreIntegrator::Piece by fields, each an array of 8 lanes.
enum PieceField { kLo, kHi, kBase, kInv, kTau0, kDtau, kC0, kDc = kC0 + 3, kClear = kDc + 3, kPieceFields };
struct alignas(32) PieceSlots {
  float f[kPieceFields][8];
};
// One piece's fields in a row (pieceTable).
struct alignas(64) PieceRow {
  float f[kPieceFields];
};
}  // namespace

// The lanes' state, one array of 8 per quantity (structure of arrays).
struct alignas(32) Renderer::Lanes {
  static constexpr int kWidth = 8;
  using F = float[kWidth];
  using U = int32_t[kWidth];
  F o[3], u[3], v[3], d[3];      // the ray frame
  F rx[3], ry[3], rz[3], rs[3];  // the ring: projection, depth, scalar
  U rid[3];                      // vertex ids, biased by 2^31 (AVX2 compares signed)
  F e[3];
  U tet, face, steps;
  F tIn, sIn, tStart;
  U pg[3];  // the entry point as walkStep's FacePoint: vertex ids and weights (isosurface normals)
  F pw[3];
  F acc[4];
  U piece;        // the TF piece of sIn
  F segS, segLen;  // the last vector step's segment: its start scalar and length
  PieceSlots p;   // its record
};

namespace {

// Masks are vectors of all-ones or all-zero lanes.
using vf = __m256;
using vi = __m256i;
inline vf c(float f) { return _mm256_set1_ps(f); }
inline vi ci(int i) { return _mm256_set1_epi32(i); }
inline vf mul(vf a, vf b) { return _mm256_mul_ps(a, b); }
inline vf add(vf a, vf b) { return _mm256_add_ps(a, b); }
inline vf sub(vf a, vf b) { return _mm256_sub_ps(a, b); }
inline vf land(vf a, vf b) { return _mm256_and_ps(a, b); }
inline vf lor(vf a, vf b) { return _mm256_or_ps(a, b); }
inline vf landnot(vf a, vf b) { return _mm256_andnot_ps(b, a); }  // a and not b
inline vf asf(vi a) { return _mm256_castsi256_ps(a); }
inline vi asi(vf a) { return _mm256_castps_si256(a); }
inline vf blend(vf m, vf a, vf b) { return _mm256_blendv_ps(a, b, m); }  // b where m
inline vi blendi(vf m, vi a, vi b) { return asi(_mm256_blendv_ps(asf(a), asf(b), m)); }
inline vf neg(vf a) { return _mm256_xor_ps(a, c(-0.0f)); }
// std::max(a, b) and std::min(a, b) as the scalar code has them: (a < b) ? b : a and (b < a) ? b : a.
inline vf smax(vf a, vf b) { return _mm256_max_ps(b, a); }
inline vf smin(vf a, vf b) { return _mm256_min_ps(b, a); }
#define PHOTIC_CMP(a, b, pred) _mm256_cmp_ps((a), (b), (pred))
inline vf ieq(vi a, vi b) { return asf(_mm256_cmpeq_epi32(a, b)); }
inline int bits(vf m) { return _mm256_movemask_ps(m); }
inline vf ld(const float* p) { return _mm256_load_ps(p); }
inline vi ldi(const int32_t* p) { return _mm256_load_si256(reinterpret_cast<const vi*>(p)); }
// Lanes m of v into p. A blend and a full store: vmaskmov stores are slow on AMD's cores, and
// a full store forwards to the next step's loads.
inline void st(float* p, vf m, vf v) { _mm256_store_ps(p, blend(m, ld(p), v)); }
inline void sti(int32_t* p, vf m, vi v) {
  vi* const q = reinterpret_cast<vi*>(p);
  _mm256_store_si256(q, blendi(m, _mm256_load_si256(q), v));
}

// Four registers, each holding two lanes' rows of 4 words (lane i in the low half, lane i + 4
// in the high half, i = 0-3), transposed: out[k] holds word k of lanes 0-7.
inline void transposeRows(vf t0, vf t1, vf t2, vf t3, vf out[4]) {
  const __m256d u0 = _mm256_castps_pd(_mm256_unpacklo_ps(t0, t1)), u1 = _mm256_castps_pd(_mm256_unpackhi_ps(t0, t1));
  const __m256d u2 = _mm256_castps_pd(_mm256_unpacklo_ps(t2, t3)), u3 = _mm256_castps_pd(_mm256_unpackhi_ps(t2, t3));
  out[0] = _mm256_castpd_ps(_mm256_unpacklo_pd(u0, u2));
  out[1] = _mm256_castpd_ps(_mm256_unpackhi_pd(u0, u2));
  out[2] = _mm256_castpd_ps(_mm256_unpacklo_pd(u1, u3));
  out[3] = _mm256_castpd_ps(_mm256_unpackhi_pd(u1, u3));
}
// Gathers are slow on the AMD cores this runs on (4 vpgatherdd of 8 lanes took 30-35 ns here,
// 8 row loads and a transpose 16 ns): lane i's 4 words at base + off[i] by one 16-byte load
// each, transposed, so that out[k] holds word k of every lane. The same values as 4 gathers.
inline void loadRows(const float* base, const int32_t off[8], vf out[4]) {
  auto pair = [&](int i) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(base + off[i])), _mm_loadu_ps(base + off[i + 4]), 1);
  };
  transposeRows(pair(0), pair(1), pair(2), pair(3), out);
}
// The same for 32-byte records (Renderer::WalkCell, 32-byte aligned): lo[k] word k, hi[k]
// word 4 + k of lane i's record at base + off[i].
inline void loadRecords(const int32_t* base, const int32_t off[8], vi lo[4], vi hi[4]) {
  vf r[8];
  for (int i = 0; i < 8; ++i) r[i] = _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const vi*>(base + off[i])));
  // Lane i's low half and lane i + 4's in one register, then the same for the high halves.
  vf l[4], h[4], lw[4], hw[4];
  for (int i = 0; i < 4; ++i) {
    l[i] = _mm256_permute2f128_ps(r[i], r[i + 4], 0x20);
    h[i] = _mm256_permute2f128_ps(r[i], r[i + 4], 0x31);
  }
  transposeRows(l[0], l[1], l[2], l[3], lw);
  transposeRows(h[0], h[1], h[2], h[3], hw);
  for (int k = 0; k < 4; ++k) {
    lo[k] = _mm256_castps_si256(lw[k]);
    hi[k] = _mm256_castps_si256(hw[k]);
  }
}

// A piece per lane in registers.
struct PieceLanes {
  vf f[kPieceFields];
  static PieceLanes load(const PieceSlots& slots) {
    PieceLanes p;
    for (int k = 0; k < kPieceFields; ++k) p.f[k] = ld(slots.f[k]);
    return p;
  }
  // Piece j[i] of the table (one row of kPieceFields floats per piece) in lanes m, one lane at
  // a time, each field broadcast from the row and blended into its lane (the other lanes are
  // 0): in a vector step only one or two lanes cross into a new piece, 13 gathers cost far
  // more than their few loads, and lanes written to memory one by one and read back as
  // vectors would wait for the stores to retire.
  static PieceLanes gather(const PieceRow* table, vi j, vf m) {
    alignas(32) int32_t index[8];
    _mm256_store_si256(reinterpret_cast<vi*>(index), j);
    PieceLanes p;
    for (int k = 0; k < kPieceFields; ++k) p.f[k] = _mm256_setzero_ps();
    const vi lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    for (unsigned b = unsigned(bits(m)); b; b &= b - 1) {
      const int i = __builtin_ctz(b);
      const vf lane = asf(_mm256_cmpeq_epi32(lanes, _mm256_set1_epi32(i)));
      const PieceRow& row = table[index[i]];
      for (int k = 0; k < kPieceFields; ++k) p.f[k] = blend(lane, p.f[k], _mm256_broadcast_ss(&row.f[k]));
    }
    return p;
  }
};

// PreIntegrator::thinSegment by lanes, operation for operation: the colour and alpha of piece
// p's segment from scalar sf to sb over length len, and the lanes where the series applies
// (a transparent piece, or both optical depths below kThinPiece). want: the lanes that count
// (the longer series is computed only when one of them needs it).
[[gnu::always_inline]] inline vf thinSegment(const PieceLanes& p, vf sf, vf sb, vf len, vf want, vf out[4]) {
  const vf one = c(1.0f);
  const vf clear = p.f[kClear];
  const vf uf = mul(sub(sf, p.f[kBase]), p.f[kInv]), ub = mul(sub(sb, p.f[kBase]), p.f[kInv]);
  const vf a = mul(add(p.f[kTau0], mul(uf, p.f[kDtau])), len), b = mul(add(p.f[kTau0], mul(ub, p.f[kDtau])), len);
  const vf kThin = c(detail::kThinPiece), kThinner = c(detail::kThinnerPiece);
  const vf thin = land(_mm256_cmp_ps(a, kThin, _CMP_LT_OQ), _mm256_cmp_ps(b, kThin, _CMP_LT_OQ));
  const vf thinner = land(_mm256_cmp_ps(a, kThinner, _CMP_LT_OQ), _mm256_cmp_ps(b, kThinner, _CMP_LT_OQ));
  const vf x = mul(c(0.5f), add(a, b));
  // alpha = x (1 - x (0.5 - x / 6)), Psi by detail::thinnerPsi.
  vf alpha = mul(x, sub(one, mul(x, sub(c(0.5f), mul(x, c(1.0f / 6.0f))))));
  vf psi = add(add(one, mul(b, add(c(-1.0f / 6.0f), mul(b, c(1.0f / 40.0f))))),
               mul(a, add(add(c(-1.0f / 3.0f), mul(b, c(3.0f / 40.0f))), mul(a, c(1.0f / 15.0f)))));
  const vf thick = landnot(landnot(land(want, thin), clear), thinner);
  if (bits(thick)) {
    // The longer series (detail::thinPsi) between kThinnerPiece and kThinPiece.
    const vf alpha5 =
        mul(x, sub(one, mul(x, sub(c(0.5f), mul(x, sub(c(1.0f / 6.0f), mul(x, sub(c(1.0f / 24.0f), mul(x, c(1.0f / 120.0f))))))))));
    const vf p0 = add(one, mul(b, add(c(-1.0f / 6.0f), mul(b, sub(c(1.0f / 40.0f), mul(b, c(1.0f / 336.0f)))))));
    const vf p1 = add(c(-1.0f / 3.0f), mul(b, sub(c(3.0f / 40.0f), mul(b, c(1.0f / 84.0f)))));
    const vf p2 = sub(c(1.0f / 15.0f), mul(b, c(29.0f / 1680.0f)));
    const vf psi5 = add(p0, mul(a, add(p1, mul(a, sub(p2, mul(a, c(1.0f / 105.0f)))))));
    alpha = blend(thick, alpha, alpha5);
    psi = blend(thick, psi, psi5);
  }
  const vf zeta = sub(one, alpha);
  psi = smin(smax(psi, zeta), one);
  // cf (1 - psi) + cb (psi - zeta) with cf, cb = c0 + u dc; a transparent piece gives 0.
  const vf kc = add(mul(uf, sub(one, psi)), mul(ub, sub(psi, zeta)));
  const vf zero = _mm256_setzero_ps();
  for (int k = 0; k < 3; ++k) out[k] = blend(clear, add(mul(p.f[kC0 + k], alpha), mul(p.f[kDc + k], kc)), zero);
  out[3] = blend(clear, alpha, zero);
  return lor(clear, thin);
}

}  // namespace

template <bool kVolume, bool kIso>
void Renderer::tracePackets(const Camera& camera, const RenderSettings& s, const View& view,
                            const WalkRegion* region, const EntryScene::Coverage& coverage, int x0, int y0, int x1,
                            int y1, Frame& frame, RenderStats& stats) const {
  constexpr int N = Lanes::kWidth;
  constexpr uint32_t kBias = 0x80000000u;
  const EntryScene& entry = entryOf(region);
  const int tileW = x1 - x0, count = (x1 - x0) * (y1 - y0);
  const glm::vec4 bg = s.background;
  Lanes L{};
  Walk walks[N];
  PixelOut outs[N];
  // One hint for the line test (PelHint) for all lanes: the lanes' schedule is fixed per
  // tile, so the result stays independent of the thread count.
  PelHint hint;
  const int isoCount = kIso ? static_cast<int>(s.isosurfaces.size()) : 0;
  int pixel[N];
  int next = 0;
  int firstCap = -1;  // the tile's first pixel (in pixel order) stopped by the step cap
  // The TF's pieces, one row of fields (PieceField) each, for the lanes' loads.
  const size_t pieces = size_t(pre_.pieceCount());
  std::vector<PieceRow> pieceTable(pieces);
  for (size_t i = 0; i < pieces; ++i) {
    const PreIntegrator::Piece& p = pre_.piece(int(i));
    const float clearBits = p.transparent ? -std::numeric_limits<float>::quiet_NaN() : 0.0f;  // sign set: a blend mask
    const float fields[kPieceFields] = {p.lo,    p.hi,    p.base,  p.inv,   p.tau0,  p.dtau,   p.c0.x,
                                        p.c0.y,  p.c0.z,  p.dc.x,  p.dc.y,  p.dc.z,  clearBits};
    for (int k = 0; k < kPieceFields; ++k) pieceTable[i].f[k] = fields[k];
  }
  const vi pieceCount = _mm256_set1_epi32(int(pieces));

  auto store = [&](int p, const PixelOut& out) {
    const int x = x0 + p % tileW, y = y0 + p / tileW;
    if (out.stepCap) {
      ++stats.stepCapRays;
      if (firstCap < 0 || p < firstCap) {
        firstCap = p;
        stats.firstStepCapX = x;
        stats.firstStepCapY = y;
        stats.firstStepCapTet = out.stepCapTet;
      }
    }
    writePixel(frame, size_t(y) * size_t(frame.width) + size_t(x), out, bg);
  };
  // Lane i's TF piece, looked up from the scalar sIn when not known (-1), and its record.
  auto putPiece = [&](int i, int& piece, float sIn) {
    if (piece < 0) piece = pre_.pieceOf(sIn);
    L.piece[i] = piece;
    for (int k = 0; k < kPieceFields; ++k) L.p.f[k][i] = pieceTable[size_t(piece)].f[k];
  };
  // Lane i from walks[i], its piece looked up when not known.
  auto toLane = [&](int i) {
    Walk& w = walks[i];
    for (int k = 0; k < 3; ++k) {
      L.o[k][i] = w.frame.o[k];
      L.u[k][i] = w.frame.u[k];
      L.v[k][i] = w.frame.v[k];
      L.d[k][i] = w.frame.d[k];
      L.rx[k][i] = w.r[k].p.x;
      L.ry[k][i] = w.r[k].p.y;
      L.rz[k][i] = w.r[k].p.z;
      L.rs[k][i] = w.r[k].s;
      L.rid[k][i] = int32_t(w.r[k].id ^ kBias);
      L.e[k][i] = w.e[k];
    }
    L.tet[i] = int32_t(w.tet);
    L.face[i] = w.entryFace;
    L.steps[i] = w.steps;
    L.tIn[i] = w.tIn;
    L.sIn[i] = w.sIn;
    L.tStart[i] = w.tStart;
    for (int k = 0; k < 4; ++k) L.acc[k][i] = w.acc[k];
    if constexpr (kIso)
      for (int k = 0; k < 3; ++k) {
        L.pg[k][i] = int32_t(w.pIn.g[k]);
        L.pw[k][i] = w.pIn.w[k];
      }
    if constexpr (!kVolume) return;
    // segment() with the piece unknown looks it up from the segment's start: the same piece.
    putPiece(i, w.piece, w.sIn);
  };
  // walks[i] from lane i (what the vector steps change).
  auto fromLane = [&](int i) {
    Walk& w = walks[i];
    for (int k = 0; k < 3; ++k) {
      w.r[k] = RayVertex{uint32_t(L.rid[k][i]) ^ kBias, glm::vec3(L.rx[k][i], L.ry[k][i], L.rz[k][i]), L.rs[k][i]};
      w.e[k] = L.e[k][i];
    }
    w.tet = uint32_t(L.tet[i]);
    w.entryFace = L.face[i];
    w.steps = L.steps[i];
    w.tIn = L.tIn[i];
    w.sIn = L.sIn[i];
    w.piece = L.piece[i];
    for (int k = 0; k < 4; ++k) w.acc[k] = L.acc[k][i];
    if constexpr (kIso)
      for (int k = 0; k < 3; ++k) {
        w.pIn.g[k] = uint32_t(L.pg[k][i]);
        w.pIn.w[k] = L.pw[k][i];
      }
  };
  // The ray of the tile's next pixel into lane i; false when the tile has no more.
  auto fill = [&](int i) {
    while (next < count) {
      const int p = next++;
      ++stats.rays;
      const int x = x0 + p % tileW, y = y0 + p / tileW;
      const float farthest = coverage.farthest(x, y);
      if (farthest == -INFINITY) continue;  // no entry: the background render() filled in
      walks[i] = Walk{};
      outs[i] = PixelOut{};
      outs[i].pelHint = &hint;
      outs[i].farthestEntry = farthest;
      const Ray ray = camera.ray(x + 0.5, y + 0.5);
      const float back = startDistance(ray);
      outs[i].firstFace = coverage.entry(x, y);
      if (beginWalk<kIso>(Ray{ray.origin - back * ray.direction, ray.direction}, back, entry, outs[i].firstFace,
                          walks[i], stats)) {
        pixel[i] = p;
        toLane(i);
        return true;
      }
      store(p, outs[i]);
    }
    return false;
  };
  auto finish = [&](int i) {
    const Walk& w = walks[i];
    outs[i].acc = w.acc;
    stats.cellSteps += w.cellSteps;
    stats.behindEyeSteps += w.behindEye;
    stats.ambiguousExits += w.ambiguous;
    store(pixel[i], outs[i]);
  };

  uint32_t live = 0;
  for (int i = 0; i < N; ++i)
    if (fill(i)) live |= 1u << i;

  const int* const cellBase = reinterpret_cast<const int*>(cells_.data());
  const float* const vertBase = reinterpret_cast<const float*>(vertices_.data());
  const int* const bitsBase = region ? reinterpret_cast<const int*>(region->walkBits.data()) : nullptr;
  const vf zero = _mm256_setzero_ps(), one = c(1.0f), et = c(s.earlyTermination);
  const vi maxSteps = ci(s.maxSteps), boundary = ci(int(kBoundary)), bias = ci(int(kBias));
  const vf laneBit = asf(_mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128));
  uint64_t vectorSteps = 0;

  while (live) {
    const vf lv = asf(_mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int(live)), asi(laneBit)), asi(laneBit)));
    // The cell's vertex ids and the new vertex v (the one opposite the entry face).
    // Lanes that are not live read record 0 and vertex 0 (their values are not used).
    const vi face = ldi(L.face);
    alignas(32) int32_t off[N];
    _mm256_store_si256(reinterpret_cast<vi*>(off), _mm256_slli_epi32(blendi(lv, ci(0), ldi(L.tet)), 3));  // 8 words each
    vi q[4], nbs[4];
    loadRecords(cellBase, off, q, nbs);
    vi vid = q[0];
    vid = blendi(ieq(face, ci(1)), vid, q[1]);
    vid = blendi(ieq(face, ci(2)), vid, q[2]);
    vid = blendi(ieq(face, ci(3)), vid, q[3]);
    _mm256_store_si256(reinterpret_cast<vi*>(off), _mm256_slli_epi32(blendi(lv, ci(0), vid), 2));  // 4 floats each
    vf vp[4];
    loadRows(vertBase, off, vp);
    // Projected into each lane's frame: glm::dot(p - o, axis) = (a.x ax.x + a.y ax.y) + a.z ax.z.
    const vf ax = sub(vp[0], ld(L.o[0])), ay = sub(vp[1], ld(L.o[1])), az = sub(vp[2], ld(L.o[2]));
    const vf px = add(add(mul(ax, ld(L.u[0])), mul(ay, ld(L.u[1]))), mul(az, ld(L.u[2])));
    const vf py = add(add(mul(ax, ld(L.v[0])), mul(ay, ld(L.v[1]))), mul(az, ld(L.v[2])));
    const vf pz = add(add(mul(ax, ld(L.d[0])), mul(ay, ld(L.d[1]))), mul(az, ld(L.d[2])));
    const vf ps = vp[3];
    const vi vidBiased = _mm256_xor_si256(vid, bias);

    // The edge values d[k] = D(v -> r[k]) and their sides with the tie rule.
    vf rz[3], rs[3], e[3], dk[3], pos[3];
    vi rid[3];
    for (int k = 0; k < 3; ++k) {
      rz[k] = ld(L.rz[k]);
      rs[k] = ld(L.rs[k]);
      rid[k] = ldi(L.rid[k]);
      e[k] = ld(L.e[k]);
      dk[k] = sub(mul(px, ld(L.ry[k])), mul(py, ld(L.rx[k])));
      const vf vFirst = asf(_mm256_cmpgt_epi32(rid[k], vidBiased));  // v.id < r[k].id, unsigned
      const vf ge = PHOTIC_CMP(dk[k], zero, _CMP_GE_OQ);              // d >= 0
      const vf nle = PHOTIC_CMP(dk[k], zero, _CMP_NLE_UQ);            // !(d <= 0)
      pos[k] = blend(vFirst, nle, ge);
    }
    // which = 0, 1, 2 (walkStep's cases); none: ambiguous, left to walkStep.
    const vf m0 = landnot(pos[1], pos[0]), m1 = landnot(pos[2], pos[1]), m2 = landnot(pos[0], pos[2]);
    vf ok = land(lv, lor(m0, lor(m1, m2)));
    // x = r[which+1], y = r[which], o = r[which+2].
    auto pickX = [&](const vf* a) { return blend(m1, blend(m0, a[0], a[1]), a[2]); };
    auto pickY = [&](const vf* a) { return blend(m2, blend(m1, a[0], a[1]), a[2]); };
    const vi oid = _mm256_xor_si256(blendi(m2, blendi(m0, rid[0], rid[2]), rid[1]), bias);
    const vf dX = pickX(dk), dY = pickY(dk), eY = pickY(e);
    const vf xz = pickX(rz), xs = pickX(rs), yz = pickY(rz), ys = pickY(rs);
    // The exit face: the local index of r[which+2] in the cell, and the neighbour across it.
    vi nb = nbs[3];
    for (int k = 2; k >= 0; --k) nb = blendi(ieq(q[k], oid), nb, nbs[k]);
    ok = landnot(ok, ieq(nb, boundary));
    const vi nbTet = _mm256_srli_epi32(nb, 2);
    if (bitsBase) {
      // 8 loads rather than a gather (see loadRows); lanes not ok read word 0.
      _mm256_store_si256(reinterpret_cast<vi*>(off), _mm256_srli_epi32(blendi(ok, ci(0), nbTet), 5));
      const vi word = _mm256_setr_epi32(bitsBase[off[0]], bitsBase[off[1]], bitsBase[off[2]], bitsBase[off[3]],
                                        bitsBase[off[4]], bitsBase[off[5]], bitsBase[off[6]], bitsBase[off[7]]);
      const vi bit = _mm256_and_si256(_mm256_srlv_epi32(word, _mm256_and_si256(nbTet, ci(31))), ci(1));
      ok = land(ok, ieq(bit, ci(1)));
    }
    // crossing(v, x, y, d[ix], -e[iy], -d[iy]).
    vf w0 = smax(neg(eY), zero), w1 = smax(neg(dY), zero), w2 = smax(dX, zero);
    const vf sum = add(add(w0, w1), w2);
    const vf flat = PHOTIC_CMP(sum, zero, _CMP_NGT_UQ);  // !(sum > 0)
    const vf inv = _mm256_div_ps(one, sum);
    const vf third = c(1.0f / 3.0f);
    w0 = blend(flat, mul(w0, inv), third);
    w1 = blend(flat, mul(w1, inv), third);
    w2 = blend(flat, mul(w2, inv), third);
    const vf tIn = ld(L.tIn), sIn = ld(L.sIn), tStart = ld(L.tStart);
    vf tOut = add(add(mul(w0, pz), mul(w1, xz)), mul(w2, yz));
    const vf sOut = add(add(mul(w0, ps), mul(w1, xs)), mul(w2, ys));
    tOut = smax(tOut, tIn);
    vf acc[4];
    for (int k = 0; k < 4; ++k) acc[k] = ld(L.acc[k]);
    const vi steps = ldi(L.steps);
    ok = land(ok, asf(_mm256_cmpgt_epi32(maxSteps, steps)));  // ++steps > maxSteps: walkStep
    ok = land(ok, PHOTIC_CMP(tOut, tStart, _CMP_GT_OQ));       // in front of the eye
    ok = land(ok, PHOTIC_CMP(tIn, tStart, _CMP_NLT_UQ));       // not clipped at the eye
    const vf accOk = PHOTIC_CMP(acc[3], et, _CMP_LT_OQ);        // composited at all
    if constexpr (kIso) {
      // A segment that crosses an isovalue is walkStep's (the hit's shading, the line test).
      for (int k = 0; k < isoCount; ++k) {
        const vf value = c(s.isosurfaces[size_t(k)].value);
        ok = landnot(ok, _mm256_xor_ps(PHOTIC_CMP(sIn, value, _CMP_GE_OQ), PHOTIC_CMP(sOut, value, _CMP_GE_OQ)));
      }
    }
    // okGeo: the lanes whose next cell the vector step takes (the walk's tests, not the
    // integral's); ok: those of them whose segment it integrates too. The next cell is
    // stored for all of okGeo, so that the next step's loads need not wait for this step's
    // integral; the few lanes of okGeo but not ok have their segment integrated below as
    // walkStep() integrates it.
    vf okGeo;
    vf done = zero, crossing = zero;  // early termination; into the next TF piece
    vi j = ci(0);                     // that piece
    PieceLanes Q;
    bool anyCrossing = false;
    if constexpr (kVolume) {
      // The segment's integral: PreIntegrator::segment's fast paths, within the lane's piece or
      // across one control point into the next piece; anything else is walkStep's.
      const vf len = sub(tOut, tIn);
      ok = land(ok, PHOTIC_CMP(len, zero, _CMP_GT_OQ));
      okGeo = ok;
      ok = land(ok, accOk);
      _mm256_store_ps(L.segS, sIn);
      _mm256_store_ps(L.segLen, len);
      const PieceLanes P = PieceLanes::load(L.p);
      const vf inPiece = land(PHOTIC_CMP(sOut, P.f[kLo], _CMP_GE_OQ), PHOTIC_CMP(sOut, P.f[kHi], _CMP_LT_OQ));
      vf out[4];
      vf segOk = land(inPiece, thinSegment(P, sIn, sOut, len, land(ok, inPiece), out));
      crossing = landnot(ok, inPiece);
      j = ldi(L.piece);
      anyCrossing = bits(crossing) != 0;
      if (anyCrossing) {
        // Into the next piece up or down: split at the control point, each part by the series.
        const vf up = PHOTIC_CMP(sOut, P.f[kHi], _CMP_GE_OQ);
        j = _mm256_add_epi32(j, blendi(up, ci(-1), ci(1)));
        const vf validJ = land(crossing, landnot(asf(_mm256_cmpgt_epi32(pieceCount, j)), asf(_mm256_cmpgt_epi32(ci(0), j))));
        Q = PieceLanes::gather(pieceTable.data(), j, validJ);
        const vf qIn = land(PHOTIC_CMP(sOut, Q.f[kLo], _CMP_GE_OQ), PHOTIC_CMP(sOut, Q.f[kHi], _CMP_LT_OQ));
        const vf split = blend(up, P.f[kLo], P.f[kHi]);
        const vf d0 = mul(len, _mm256_div_ps(sub(split, sIn), sub(sOut, sIn))), d1 = sub(len, d0);
        const vf want = land(validJ, qIn);
        vf front[4], back[4];
        const vf frontOk = thinSegment(P, sIn, split, d0, want, front);
        const vf backOk = thinSegment(Q, split, sOut, d1, want, back);
        const vf crossOk = land(land(want, land(frontOk, backOk)),
                                land(PHOTIC_CMP(d0, zero, _CMP_GT_OQ), PHOTIC_CMP(d1, zero, _CMP_GT_OQ)));
        // front + (1 - front.a) back
        const vf keepFront = sub(one, front[3]);
        for (int k = 0; k < 4; ++k) out[k] = blend(crossing, out[k], add(front[k], mul(keepFront, back[k])));
        segOk = lor(segOk, crossOk);
      }
      ok = land(ok, segOk);
      // composite(acc, C): acc += (1 - acc.a) C.
      const vf keep = sub(one, acc[3]);
      for (int k = 0; k < 4; ++k) acc[k] = blend(ok, acc[k], add(acc[k], mul(keep, out[k])));
      done = land(ok, PHOTIC_CMP(acc[3], et, _CMP_GE_OQ));
    } else {
      ok = land(ok, accOk);
      okGeo = ok;
    }
    const vf moved = landnot(ok, done);
    const int geoBits = bits(okGeo);

    // Commit what the vector step did: the colour for the lanes ok; the step count, the next
    // cell and the ring for the lanes okGeo (walkStep's ring update, per lane; of those, the
    // lanes that end here are refilled before their state is read again).
    const int okBits = bits(ok), doneBits = bits(done);
    vectorSteps += uint64_t(__builtin_popcount(unsigned(okBits)));
    for (int k = 0; k < 4; ++k) _mm256_store_ps(L.acc[k], acc[k]);  // changed in lanes ok only
    sti(L.steps, okGeo, _mm256_add_epi32(steps, ci(1)));
    sti(L.tet, okGeo, nbTet);
    sti(L.face, okGeo, _mm256_and_si256(nb, ci(3)));
    st(L.tIn, okGeo, tOut);
    st(L.sIn, okGeo, sOut);
    if (anyCrossing) {
      const vf into = land(moved, crossing);
      sti(L.piece, into, j);
      for (int k = 0; k < kPieceFields; ++k) st(L.p.f[k], into, Q.f[k]);  // their new piece (into is in validJ)
    }
    // Slot k is r[io] (replaced by v, its edge becomes d[iy]) or r[ix] (its edge becomes -d[ix]).
    const vf isO[3] = {m1, m2, m0}, isX[3] = {m2, m0, m1};
    const vf negDX = neg(dX);
    for (int k = 0; k < 3; ++k) {
      const vf o = land(okGeo, isO[k]);
      st(L.rx[k], o, px);
      st(L.ry[k], o, py);
      st(L.rz[k], o, pz);
      st(L.rs[k], o, ps);
      sti(L.rid[k], o, vidBiased);
      st(L.e[k], land(okGeo, lor(isO[k], isX[k])), blend(isX[k], dY, negDX));
    }
    if constexpr (kIso) {
      // pOut = (v, x, y) with the crossing's weights becomes the next cell's pIn.
      const vi xid = _mm256_xor_si256(blendi(m1, blendi(m0, rid[0], rid[1]), rid[2]), bias);
      const vi yid = _mm256_xor_si256(blendi(m2, blendi(m1, rid[0], rid[1]), rid[2]), bias);
      sti(L.pg[0], okGeo, vid);
      sti(L.pg[1], okGeo, xid);
      sti(L.pg[2], okGeo, yid);
      st(L.pw[0], okGeo, w0);
      st(L.pw[1], okGeo, w1);
      st(L.pw[2], okGeo, w2);
    }
    for (uint32_t m = uint32_t(doneBits); m; m &= m - 1) {
      const int i = __builtin_ctz(m);
      fromLane(i);
      ++stats.earlyTerminated;
      finish(i);
      if (!fill(i)) live &= ~(1u << i);
    }
    // The other live lanes: this step by walkStep(), or for the lanes okGeo its segment alone.
    for (uint32_t m = uint32_t(bits(lv)) & ~uint32_t(okBits); m; m &= m - 1) {
      const int i = __builtin_ctz(m);
      if constexpr (kVolume) {
        if (geoBits & (1 << i)) {
          // walkStep's integral of a segment in front of the eye without isosurface
          // crossings; the lane already holds the next cell.
          glm::vec4 a(L.acc[0][i], L.acc[1][i], L.acc[2][i], L.acc[3][i]);
          int piece = L.piece[i];
          ++stats.cellSteps;
          if (a.a < s.earlyTermination) composite(a, pre_.segment(L.segS[i], L.sIn[i], L.segLen[i], piece));
          if (a.a >= s.earlyTermination) {
            fromLane(i);
            walks[i].acc = a;
            ++stats.earlyTerminated;
            finish(i);
            if (!fill(i)) live &= ~(1u << i);
          } else {
            for (int k = 0; k < 4; ++k) L.acc[k][i] = a[k];
            putPiece(i, piece, L.sIn[i]);
          }
          continue;
        }
      }
      fromLane(i);
      if (walkStep<kVolume, kIso, false, false>(walks[i], s, view, region, entry, outs[i], stats, nullptr)) {
        toLane(i);
      } else {
        finish(i);
        if (!fill(i)) live &= ~(1u << i);
      }
    }
  }
  stats.cellSteps += vectorSteps;
  stats.packetSteps += vectorSteps;
}
#undef PHOTIC_CMP
#pragma GCC diagnostic pop
#pragma GCC pop_options
#else
template <bool kVolume, bool kIso>
void Renderer::tracePackets(const Camera&, const RenderSettings&, const View&, const WalkRegion*,
                            const EntryScene::Coverage&, int, int, int, int, Frame&, RenderStats&) const {
  throw Error("the packet walk is not built for this platform");
}
#endif

void Renderer::dispatch(const Ray& ray, float tStart, const RenderSettings& s, const View& view,
                        const WalkRegion* region, PixelOut& out, RenderStats& stats, std::vector<TraceStep>* log) const {
  const bool iso = !s.isosurfaces.empty();
  const bool volume = s.drawsVolume();
  if (log) {
    traceRay<true, true, true>(ray, tStart, s, view, region, out, stats, log);
  } else if (volume && iso) {
    traceRay<true, true, false>(ray, tStart, s, view, region, out, stats, nullptr);
  } else if (volume) {
    traceRay<true, false, false>(ray, tStart, s, view, region, out, stats, nullptr);
  } else if (iso) {
    traceRay<false, true, false>(ray, tStart, s, view, region, out, stats, nullptr);
  } else {
    traceRay<false, false, false>(ray, tStart, s, view, region, out, stats, nullptr);
  }
}

namespace {

// A frame layer of n values: its pages asked for as transparent huge pages where the kernel
// offers them on request (Linux, "madvise" mode), before it is first written. A 1024x1024
// frame's layers are 38 MB (47 MB with lines), and a fresh frame faulted them in 4 kB at a
// time: about 9,200 page faults, most of a frame's serial part on the small meshes.
template <typename T>
void layer(std::vector<T>& v, size_t n, const T& value) {
  v.clear();
  v.reserve(n);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(v.data()) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(v.data() + n)) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // a hint: failure is harmless
#endif
  v.assign(n, value);
}

}  // namespace

glm::vec4 Renderer::overBackground(const glm::vec4& acc, const glm::vec4& bg) {
  return acc + (1.0f - acc.a) * glm::vec4(glm::vec3(bg) * bg.a, bg.a);
}

void Renderer::writePixel(Frame& frame, size_t i, const PixelOut& out, const glm::vec4& bg) const {
  frame.color[i] = overBackground(out.acc, bg);
  if (out.iso >= 0 && !frame.isoId.empty()) {
    frame.depth[i] = out.depth / static_cast<float>(mesh_.normalization.scale);
    frame.normal[i] = out.normal;
    frame.isoId[i] = out.iso;
  }
  if (!frame.lineMask.empty()) {
    frame.lineMask[i] = out.line ? 1 : 0;
    frame.lineStrength[i] = out.lineStrength;
    frame.lineScaled[i] = out.lineScaled;
  }
}

Frame Renderer::render(const Camera& camera, const RenderSettings& s, RenderStats& stats,
                       const Progress& progress) const {
  if (static_cast<int>(s.isosurfaces.size()) > kMaxIsosurfaces)
    throw InputError("at most " + std::to_string(kMaxIsosurfaces) + " isosurfaces per scene");
  Timer timer;
  Frame frame;
  const int W = camera.width(), H = camera.height();
  frame.width = W;
  frame.height = H;
  const size_t n = size_t(W) * size_t(H);
  const glm::vec4 bg = s.background;
  const bool lines = std::any_of(s.isosurfaces.begin(), s.isosurfaces.end(), [](const IsoSpec& i) { return i.pel.enabled; });
  std::shared_ptr<const WalkRegion> region;
  EntryScene::Coverage coverage;
  // The layers (colour, about half the bytes, apart from the rest) and the walked part with
  // its coverage, side by side.
  tbb::parallel_invoke(
      [&] {
        // Every pixel starts as writePixel() leaves a ray that enters nothing, so that the
        // rays the coverage cull rules out need not write at all.
        layer(frame.color, n, overBackground(glm::vec4(0.0f), bg));
      },
      [&] {
        if (!s.hitLayers) return;
        layer(frame.depth, n, float(INFINITY));
        layer(frame.normal, n, glm::vec3(0.0f));
        layer(frame.isoId, n, int32_t(-1));
        if (lines) {
          layer(frame.lineMask, n, uint8_t(0));
          layer(frame.lineStrength, n, float(NAN));
          layer(frame.lineScaled, n, float(NAN));
        }
      },
      [&] {
        region = walkRegion(s);
        // The pixels whose rays can enter what the frame walks; the others skip Embree's query.
        if (s.coverageCull) coverage = entryOf(region.get()).coverage(camera, kCoverageShift, s.rasterEntry);
      });
  const View view = makeView(camera);
  const int tile = std::max(1, s.tileSize);
  const int tilesX = (W + tile - 1) / tile, tilesY = (H + tile - 1) / tile;
  std::vector<RenderStats> tileStats(size_t(tilesX) * tilesY);
  const int totalTiles = tilesX * tilesY;
  std::atomic<int> tilesDone{0};
  std::atomic_flag reporting = ATOMIC_FLAG_INIT;
  const bool packets = usesPackets(s);
  tbb::parallel_for(tbb::blocked_range<int>(0, totalTiles, 1), [&](const tbb::blocked_range<int>& r) {
    for (int ti = r.begin(); ti != r.end(); ++ti) {
      RenderStats& st = tileStats[size_t(ti)];
      const int x0 = (ti % tilesX) * tile, y0 = (ti / tilesX) * tile;
      PelHint hint;
      const int x1 = std::min(W, x0 + tile), y1 = std::min(H, y0 + tile);
      if (coverage.noneIn(x0, y0, x1, y1)) {
        st.rays += uint64_t(x1 - x0) * uint64_t(y1 - y0);  // no ray of the tile enters: background
      } else if (packets) {
        if (!s.drawsVolume())
          tracePackets<false, true>(camera, s, view, region.get(), coverage, x0, y0, x1, y1, frame, st);
        else if (!s.isosurfaces.empty())
          tracePackets<true, true>(camera, s, view, region.get(), coverage, x0, y0, x1, y1, frame, st);
        else
          tracePackets<true, false>(camera, s, view, region.get(), coverage, x0, y0, x1, y1, frame, st);
      } else {
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          ++st.rays;
          const float farthest = coverage.farthest(x, y);
          if (farthest == -INFINITY) continue;  // no entry: the background
          PixelOut out;
          out.pelHint = &hint;
          out.farthestEntry = farthest;
          out.firstFace = coverage.entry(x, y);
          Ray ray = camera.ray(x + 0.5, y + 0.5);
          float back = startDistance(ray);
          Ray walk{ray.origin - back * ray.direction, ray.direction};
          dispatch(walk, back, s, view, region.get(), out, st, nullptr);
          if (out.stepCap) {
            if (!st.stepCapRays) {
              st.firstStepCapX = x;
              st.firstStepCapY = y;
              st.firstStepCapTet = out.stepCapTet;
            }
            ++st.stepCapRays;
          }
          writePixel(frame, size_t(y) * W + x, out, bg);
        }
      }
      const int done = tilesDone.fetch_add(1, std::memory_order_relaxed) + 1;
      if (progress && !reporting.test_and_set(std::memory_order_acquire)) {
        progress(done, totalTiles);
        reporting.clear(std::memory_order_release);
      }
    }
  });
  for (const RenderStats& t : tileStats) stats.add(t);
  stats.seconds += timer.seconds();
  return frame;
}

uint64_t Renderer::ownBytes() const {
  uint64_t bytes = cells_.capacity() * sizeof(WalkCell) + vertices_.capacity() * sizeof(glm::vec4);
  std::lock_guard<std::mutex> lock(regionMutex_);
  for (const auto& [key, region] : regions_)
    if (region) bytes += region->walkBits.capacity() * sizeof(uint32_t) + region->entry->bytes();
  return bytes;
}

std::shared_ptr<const Renderer::WalkRegion> Renderer::walkRegion(const RenderSettings& s) const {
  if (!s.skipEmpty) return nullptr;
  // What the region depends on: whether the volume is drawn, the attenuation of the transfer
  // function (its control points), and the isovalues.
  const bool volume = s.drawsVolume();
  const TransferFunction& tf = pre_.transferFunction();
  std::string key(volume ? "v" : "-");
  auto addFloat = [&key](float f) { key.append(reinterpret_cast<const char*>(&f), sizeof f); };
  if (volume)
    for (const TfPoint& p : tf.points()) {
      addFloat(p.value);
      addFloat(p.attenuation);
    }
  key += '|';
  for (const IsoSpec& iso : s.isosurfaces) addFloat(iso.value);
  key += '|' + std::to_string(s.skipMargin);
  // Built outside the lock: the build runs TBB tasks, and a thread waiting for them may take
  // up another frame's render (sweep --jobs), which would then wait for this lock.
  {
    std::lock_guard<std::mutex> lock(regionMutex_);
    for (const auto& [k, r] : regions_)
      if (k == key) return r;
  }
  Timer timer;
  const size_t m = mesh_.tetCount();
  auto region = std::make_shared<WalkRegion>();
  region->walkBits.assign((m + 31) / 32, 0u);
  // One word of 32 tets per task: no two tasks write the same word.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, region->walkBits.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t w = r.begin(); w != r.end(); ++w) {
      uint32_t bits = 0;
      for (size_t t = 32 * w; t < std::min(m, 32 * w + 32); ++t) {
        const glm::uvec4& q = cells_[t].vertex;
        float lo = scalar_[q[0]], hi = lo;
        for (int k = 1; k < 4; ++k) {
          lo = std::min(lo, scalar_[q[k]]);
          hi = std::max(hi, scalar_[q[k]]);
        }
        bool walk = volume && !tf.transparentOver(lo, hi);
        for (const IsoSpec& iso : s.isosurfaces) walk = walk || (iso.value >= lo && iso.value <= hi);
        if (walk) bits |= 1u << (t - 32 * w);
      }
      region->walkBits[w] = bits;
    }
  });
  // Grown by skipMargin layers of tets (none by default): a gap of a few tets (a thin
  // transparent sheet) can be cheaper to walk than to jump with an Embree query. The walk
  // crosses the added tets at no cost to the picture (they add exactly nothing).
  for (int layer = 0; layer < s.skipMargin; ++layer) {
    std::vector<uint32_t> grown = region->walkBits;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, grown.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t w = r.begin(); w != r.end(); ++w) {
        for (size_t t = 32 * w; t < std::min(m, 32 * w + 32); ++t) {
          if (region->walked(uint32_t(t))) continue;
          for (int f = 0; f < 4; ++f) {
            const uint32_t nb = cells_[t].neighbor[f];
            if (nb != kBoundary && region->walked(codeTet(nb))) {
              grown[w] |= 1u << (t - 32 * w);
              break;
            }
          }
        }
      }
    });
    region->walkBits.swap(grown);
  }
  for (uint32_t bits : region->walkBits) region->walkedTets += uint64_t(__builtin_popcount(bits));
  // Not worth the extra Embree queries when little can be skipped.
  std::shared_ptr<const WalkRegion> result;
  if (double(region->walkedTets) <= 0.9 * double(m)) {
    std::vector<uint32_t> faces;
    for (uint32_t t = 0; t < uint32_t(m); ++t) {
      if (!region->walked(t)) continue;
      for (uint32_t f = 0; f < 4; ++f) {
        const uint32_t nb = cells_[t].neighbor[f];
        if (nb == kBoundary || !region->walked(codeTet(nb))) faces.push_back(faceCode(t, f));
      }
    }
    // From the walk records: the mesh may have released its own (TetMesh::releaseTopology).
    region->entry = std::make_unique<EntryScene>(mesh_.positions, cellWords(), kCellWords, std::move(faces));
    region->buildSeconds = timer.seconds();
    result = region;
  }
  std::lock_guard<std::mutex> lock(regionMutex_);
  for (const auto& [k, r] : regions_)
    if (k == key) return r;  // another frame built it meanwhile
  if (regions_.size() >= 4) regions_.erase(regions_.begin());
  regions_.emplace_back(key, result);
  return result;
}

EntryScene::Coverage Renderer::entryRaster(const Camera& camera, const RenderSettings& s) const {
  if (!s.coverageCull || !s.rasterEntry) return EntryScene::Coverage{};
  return entryOf(walkRegion(s).get()).coverage(camera, kCoverageShift, true);
}

glm::vec4 Renderer::tracePixel(const Camera& camera, const RenderSettings& s, int x, int y,
                               std::vector<TraceStep>& steps, const EntryScene::Coverage* raster) const {
  Ray ray = camera.ray(x + 0.5, y + 0.5);
  float back = startDistance(ray);
  Ray walk{ray.origin - back * ray.direction, ray.direction};
  PixelOut out;
  RenderStats st;
  const std::shared_ptr<const WalkRegion> region = walkRegion(s);
  // The entry face the frame's raster gives this pixel, so that the trace is the frame's ray.
  if (s.coverageCull && s.rasterEntry && x >= 0 && y >= 0 && x < camera.width() && y < camera.height()) {
    const EntryScene::Coverage own = raster ? EntryScene::Coverage{} : entryRaster(camera, s);
    out.firstFace = (raster ? raster : &own)->entry(x, y);
  }
  dispatch(walk, back, s, makeView(camera), region.get(), out, st, &steps);
  return overBackground(out.acc, s.background);
}

float Renderer::boundaryT(const glm::vec3& origin, const glm::vec3& direction, uint32_t code, float fallback) const {
  // Where a chord starts or ends, its length is what the picture integrates: take t from the
  // face's plane in double (the barycentric depth loses digits on grazing faces).
  double t = facePlaneT(Ray{origin, direction}, code);
  return std::isfinite(t) ? static_cast<float>(t) : fallback;
}

double Renderer::facePlaneT(const Ray& ray, uint32_t code) const {
  // In double: Embree's float t is itself off by a few ulps on grazing faces.
  const glm::uvec4& q = cells_[codeTet(code)].vertex;
  const auto& fv = kFaceVertices[codeFace(code)];
  // The walk's own copy of the positions (the lines the walk has just read).
  const glm::dvec3 a{glm::vec3(vertices_[q[fv[0]]])}, b{glm::vec3(vertices_[q[fv[1]]])}, c{glm::vec3(vertices_[q[fv[2]]])};
  const glm::dvec3 n = glm::cross(b - a, c - a);
  return glm::dot(n, a - glm::dvec3(ray.origin)) / glm::dot(n, glm::dvec3(ray.direction));
}

bool Renderer::rasterHit(const Ray& ray, uint32_t code, EntryHit& hit) const {
  const double t = facePlaneT(ray, code);
  if (!(t >= 0.0 && t < double(std::numeric_limits<float>::max()))) return false;
  hit.t = static_cast<float>(t);
  hit.faceCode = code;
  return true;
}

Renderer::ChordCheck Renderer::checkChords(const Ray& ray) const {
  ChordCheck check;
  RenderSettings s;
  s.volume = false;
  s.maxSteps = 1 << 22;
  PixelOut out;
  RenderStats st;
  traceRay<false, false, false, true>(ray, 0.0f, s, View{}, nullptr, out, st, nullptr);
  check.walkLength = out.walkLength;
  check.walkSegments = out.segments;
  check.stepCap = out.stepCap;
  // Embree's chords: alternate entries and exits.
  EntryHit in, outHit;
  float tNear = 0.0f;
  uint32_t skip = kBoundary;
  while (entry_.next(ray.origin, ray.direction, tNear, skip, in)) {
    // Past the entry point: on a seam the exit-facing twin of the entry face lies at the same t.
    if (!entry_.nextExit(ray.origin, ray.direction, in.t + 1e-6f, in.faceCode, outHit)) break;
    check.embreeLength += facePlaneT(ray, outHit.faceCode) - facePlaneT(ray, in.faceCode);
    ++check.embreeChords;
    tNear = std::max(outHit.t - 1e-5f, in.t + 1e-7f);
    skip = outHit.faceCode;
  }
  return check;
}

RenderSettings makeRenderSettings(const SceneDesc& scene, const Normalization& normalization) {
  RenderSettings s;
  s.volume = scene.render.volume;
  s.style = scene.render.style;
  s.integrator = scene.render.integrator;
  std::vector<IsosurfaceDesc> isos = scene.isosurfaces;
  if (static_cast<int>(isos.size()) > kMaxIsosurfaces)
    throw InputError(scene.sourceFile + ": at most " + std::to_string(kMaxIsosurfaces) + " isosurfaces");
  // Sorted by value: a segment meets its crossings in value order.
  std::stable_sort(isos.begin(), isos.end(), [](const auto& a, const auto& b) { return a.value < b.value; });
  for (const IsosurfaceDesc& d : isos) {
    IsoSpec iso{d.value, d.color, d.opacity, {}};
    iso.pel.enabled = d.pel.enabled;
    iso.pel.alpha = d.pel.alpha;
    iso.pel.beta = d.pel.beta;
    iso.pel.test = d.pel.test;
    iso.pel.epsilon = d.pel.epsilonOrDefault();
    iso.pel.stencilFilter = d.pel.stencilFilter;
    iso.pel.spacing = d.pel.spacing;
    iso.pel.color = d.pel.color;
    iso.pel.opacity = d.pel.opacity;
    for (const glm::dvec3& p : d.pel.lights) iso.pel.lights.push_back(glm::vec3(normalization.toUnit(p)));
    s.isosurfaces.push_back(iso);
  }
  for (const LightDesc& l : scene.lights) {
    LightSpec ls;
    ls.kind = l.kind;
    glm::dvec3 dir = glm::length(l.direction) > 0 ? glm::normalize(l.direction) : glm::dvec3(0, 0, -1);
    ls.direction = glm::vec3(dir);
    ls.position = glm::vec3(normalization.toUnit(l.position));
    ls.color = l.color * l.intensity;
    s.lights.push_back(ls);
  }
  s.shading = scene.shading;
  s.background = scene.image.background;
  s.earlyTermination = scene.render.earlyTermination;
  s.tileSize = scene.render.tileSize;
  s.maxSteps = scene.render.maxSteps;
  s.skipEmpty = scene.render.skipEmpty;
  s.skipMargin = scene.render.skipMargin;
  s.packets = scene.render.packets;
  s.coverageCull = scene.render.coverageCull;
  s.rasterEntry = scene.render.rasterEntry;
  return s;
}

TransferFunction makeTransferFunction(const TransferFunctionDesc& desc, float fieldMin, float fieldMax) {
  if (!desc.points.empty()) return TransferFunction(desc.points);
  glm::vec2 range = desc.range.value_or(glm::vec2(fieldMin, fieldMax));
  if (!(range.y > range.x)) range.y = range.x + 1.0f;
  const int n = std::max(2, desc.colormapSamples);
  std::vector<glm::vec3> colors = colormapSamples(desc.colormap, n);
  std::vector<glm::vec2> opacity = desc.opacity;
  if (opacity.empty()) opacity = {{range.x, 0.0f}, {range.y, desc.opacityScale}};
  std::sort(opacity.begin(), opacity.end(), [](auto a, auto b) { return a.x < b.x; });
  auto tauAt = [&](float v) {
    if (v <= opacity.front().x) return opacity.front().y;
    if (v >= opacity.back().x) return opacity.back().y;
    for (size_t i = 1; i < opacity.size(); ++i)
      if (v <= opacity[i].x) {
        float f = (v - opacity[i - 1].x) / std::max(opacity[i].x - opacity[i - 1].x, 1e-30f);
        return opacity[i - 1].y + f * (opacity[i].y - opacity[i - 1].y);
      }
    return opacity.back().y;
  };
  auto colorAt = [&](float v) {
    float f = std::clamp((v - range.x) / (range.y - range.x), 0.0f, 1.0f) * float(n - 1);
    int i = std::min(int(f), n - 2);
    return glm::mix(colors[size_t(i)], colors[size_t(i) + 1], f - float(i));
  };
  std::vector<float> values;
  for (int i = 0; i < n; ++i) values.push_back(range.x + (range.y - range.x) * float(i) / float(n - 1));
  for (const glm::vec2& o : opacity) values.push_back(o.x);
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::vector<TfPoint> points;
  for (float v : values) points.push_back(TfPoint{v, colorAt(v), tauAt(v)});
  return TransferFunction(points);
}

}  // namespace photic
