#include "render/renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/timer.h"

// The walk is compiled for the x86-64 baseline and for x86-64-v3 (AVX2) and -v4 (AVX-512),
// and the loader picks the one the CPU runs (an ifunc): the same binary everywhere, 4-5 %
// fewer CPU-seconds on torus64 where AVX is there (docs/performance.md). The file is built
// with -ffp-contract=off, so no clone uses FMA and all give the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define PHOTIC_WALK_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define PHOTIC_WALK_CLONES
#endif

namespace photic {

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
  float lineStrength = NAN, lineScaled = NAN;
};

namespace {

// The ray's frame: u, v span the plane the vertices are projected to, d = u x v.
struct RayFrame {
  glm::vec3 o, u, v, d;
  explicit RayFrame(const Ray& r) : o(r.origin), d(r.direction) {
    glm::vec3 a = std::abs(d.x) < 0.57f ? glm::vec3(1, 0, 0) : (std::abs(d.y) < 0.57f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1));
    u = glm::normalize(glm::cross(a, d));
    v = glm::cross(d, u);
  }
  glm::vec3 project(const glm::vec3& p) const {
    glm::vec3 a = p - o;
    return {glm::dot(a, u), glm::dot(a, v), glm::dot(a, d)};
  }
};

struct Edge {
  float value;    // signed for the edge's direction
  bool positive;  // the side, with ties broken by the global index order
};

// The side of edge (a -> b) the ray passes, computed identically by every tet that has the
// edge: always from the lower global index to the higher, ties counted positive for that
// order. Written with selects rather than branches: the order is random along a ray.
inline Edge edgeSide(uint32_t ga, const glm::vec3& pa, uint32_t gb, const glm::vec3& pb) {
  const bool ordered = ga < gb;
  const glm::vec3& lo = ordered ? pa : pb;
  const glm::vec3& hi = ordered ? pb : pa;
  const float e = lo.x * hi.y - lo.y * hi.x;
  const bool canonicalPositive = e >= 0.0f;
  return {ordered ? e : -e, ordered == canonicalPositive};
}

// A vertex in the ray frame: global id, projection (x, y, depth z) and scalar.
struct RayVertex {
  uint32_t id;
  glm::vec3 p;
  float s;
};

inline RayVertex loadVertex(const glm::vec4* vertices, const RayFrame& frame, uint32_t id) {
  const glm::vec4 p = vertices[id];
  return RayVertex{id, frame.project(glm::vec3(p)), p.w};
}

inline Edge side(const RayVertex& a, const RayVertex& b) { return edgeSide(a.id, a.p, b.id, b.p); }

// Where the ray crosses triangle (a, b, c), from the edge values of its three edges
// (oriented so that the crossing has them positive): barycentric weights, depth, scalar.
inline void crossing(const RayVertex& a, const RayVertex& b, const RayVertex& c, float eab, float ebc, float eca,
                     float w[3], float& t, float& sv) {
  w[0] = std::max(ebc, 0.0f);
  w[1] = std::max(eca, 0.0f);
  w[2] = std::max(eab, 0.0f);
  float sum = w[0] + w[1] + w[2];
  if (!(sum > 0.0f)) {
    w[0] = w[1] = w[2] = 1.0f / 3.0f;
  } else {
    float inv = 1.0f / sum;
    w[0] *= inv;
    w[1] *= inv;
    w[2] *= inv;
  }
  t = w[0] * a.p.z + w[1] * b.p.z + w[2] * c.p.z;
  sv = w[0] * a.s + w[1] * b.s + w[2] * c.s;
}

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

inline int localIndex(const glm::uvec4& q, uint32_t id) { return q[0] == id ? 0 : q[1] == id ? 1 : q[2] == id ? 2 : 3; }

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

Renderer::Renderer(const TetMesh& mesh, const FieldGradients& gradients, int field, const PreIntegrator& preintegrator)
    : mesh_(mesh),
      gradients_(gradients),
      scalar_(mesh.fields.at(static_cast<size_t>(field)).values),
      pre_(preintegrator),
      entry_(mesh),
      pel_(mesh, gradients) {
  if (mesh.tets.size() != mesh.tetCount())
    throw Error("the renderer needs the mesh's tets and neighbours (this mesh has released them)");
  // Position and value side by side: one cache line per vertex the walk visits.
  vertices_.resize(mesh.vertexCount());
  for (size_t v = 0; v < vertices_.size(); ++v) vertices_[v] = glm::vec4(mesh.positions[v], scalar_[v]);
  cells_.resize(mesh.tetCount());
  for (size_t t = 0; t < cells_.size(); ++t)
    cells_[t] = WalkCell{mesh.tets[t], glm::uvec4(mesh.neighbors[4 * t], mesh.neighbors[4 * t + 1],
                                                  mesh.neighbors[4 * t + 2], mesh.neighbors[4 * t + 3])};
  // The PEL test's point-location walks read the same records.
  static_assert(sizeof(WalkCell) == kCellWords * sizeof(glm::uvec4));
  pel_.useCells(cellWords());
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

Renderer::View Renderer::makeView(const Camera& camera) {
  View v;
  v.eye = glm::vec3(camera.eye());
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

template <bool kVolume, bool kIso, bool kLog, bool kChords>
PHOTIC_WALK_CLONES void Renderer::traceRay(const Ray& ray, float tStart, const RenderSettings& s, const View& view,
                        const WalkRegion* region, PixelOut& out, RenderStats& stats, std::vector<TraceStep>* log) const {
  const int isoCount = static_cast<int>(s.isosurfaces.size());
  const EntryScene& entry = region ? *region->entry : entry_;
  EntryHit hit;
  ++stats.entryQueries;
  if (!entry.next(ray.origin, ray.direction, 0.0f, kBoundary, hit)) return;
  ++stats.raysInMesh;
  // The walk's frame starts at the first entry point: coordinates relative to a nearby origin
  // keep the projections, and so every crossing depth, accurate to float resolution of the
  // mesh size rather than of the distance to the eye. All t below are measured from there.
  const RayFrame frame(Ray{ray.origin + hit.t * ray.direction, ray.direction});
  tStart -= hit.t;
  hit.t = 0.0f;
  const WalkCell* const cells = cells_.data();
  const glm::vec4* const vertices = vertices_.data();
  const float earlyTermination = s.earlyTermination;
  const bool table = s.integrator == Integrator::Table;
  // Counters and the colour live in registers for the walk; written back once at the end.
  glm::vec4 acc = out.acc;
  uint64_t cellSteps = 0, behindEye = 0, ambiguous = 0;

  // The entry face as a ring r[0], r[1], r[2] in the order whose normal points out of the
  // current tet, with e[k] = D(r[k] -> r[k+1]), where D(a -> b) = a.x b.y - a.y b.x is the
  // value of edge a -> b (D(b -> a) is exactly -D(a -> b): the same two products). Each step
  // loads and projects only the tet's fourth vertex v, computes D(v -> r[k]), and the exit
  // face (v, x, y) replaces the one ring vertex it lacks by v: the ring stays in order.
  RayVertex r[3];
  float e[3];
  uint32_t tet = codeTet(hit.faceCode);
  int entryFace = static_cast<int>(codeFace(hit.faceCode));
  float w[3], tIn, sIn;
  auto enterFace = [&]() {
    const glm::uvec4 q = cells[tet].vertex;
    const auto& fv = kFaceVertices[entryFace];
    for (int k = 0; k < 3; ++k) r[k] = loadVertex(vertices, frame, q[fv[k]]);
    for (int k = 0; k < 3; ++k) e[k] = side(r[k], r[(k + 1) % 3]).value;
    // Entering: the outward edges are negative; their negatives weigh the entry point.
    crossing(r[0], r[1], r[2], -e[0], -e[1], -e[2], w, tIn, sIn);
    tIn = boundaryT(frame.o, frame.d, faceCode(tet, uint32_t(entryFace)), tIn);
  };
  enterFace();
  FacePoint pIn, pOut;
  if constexpr (kIso) pIn.set(r[0], r[1], r[2], w);
  float chordStart = tIn;
  bool reentry = false;
  int steps = 0;
  int piece = -1;  // the TF piece of sIn when known (pre_.segment carries it along the ray)

  while (true) {
    if (++steps > s.maxSteps) {
      out.stepCap = true;
      out.stepCapTet = tet;
      break;
    }
    const WalkCell& cell = cells[tet];
    const glm::uvec4 q = cell.vertex;
    const RayVertex v = loadVertex(vertices, frame, q[entryFace]);
    // d[k] = D(v -> r[k]); its side is positive when the canonical edge (lower global index
    // first) has a value >= 0: for v first, d >= 0; for r[k] first, not -d >= 0.
    float d[3];
    int signs = 0;
    for (int k = 0; k < 3; ++k) {
      d[k] = v.p.x * r[k].p.y - v.p.y * r[k].p.x;
      const bool positive = v.id < r[k].id ? d[k] >= 0.0f : !(d[k] <= 0.0f);
      signs |= int(positive) << k;
    }
    // Exit face (v, x, y), outward, x = r[which+1], y = r[which], and the ring vertex it lacks
    // r[which+2] (indices mod 3), chosen by the three signs with a branch (a jump table), not
    // a table lookup: neighbouring rays of a tile cross the same cells in the same order, so
    // the branch predictor learns the path, and a predicted exit face lets the next cell's
    // loads start before this cell's products are done (the lookup made them wait: 16 %
    // slower, docs/performance.md). Likewise the vertex and face selections below branch.
    //   case 0: (v, r1, r0) when v->r1 positive and v->r0 not;
    //   case 1: (v, r2, r1) when v->r2 positive and v->r1 not;
    //   case 2: (v, r0, r2) when v->r0 positive and v->r2 not.
    int which;
    switch (signs) {
      case 2: case 6: which = 0; break;
      case 4: case 5: which = 1; break;
      case 1: case 3: which = 2; break;
      default: which = -1;
    }
    if (which < 0) {
      // All three on one side: a ray exactly through a vertex or along an edge, where the
      // tie rule cannot decide. Take the face the ray passes most inside of.
      ++ambiguous;
      const float sb = std::min(d[1], -d[0]), sc = std::min(d[2], -d[1]), sa = std::min(d[0], -d[2]);
      which = (sb >= sc && sb >= sa) ? 0 : (sc >= sa ? 1 : 2);
    }
    static constexpr int8_t kNext[3] = {1, 2, 0}, kPrev[3] = {2, 0, 1};
    const int ix = kNext[which], iy = which, io = kPrev[which];
    const int exitFace = localIndex(q, r[io].id);
    const uint32_t code = faceCode(tet, static_cast<uint32_t>(exitFace));
    const uint32_t nb = cell.neighbor[exitFace];
    // Leaving the walked part: at the mesh's boundary, or into a tet that adds nothing.
    const bool leaves = nb == kBoundary || (region && !region->walked(codeTet(nb)));
    float tOut, sOut;
    // Outward edges of (v, x, y): v->x is d[ix], x->y is -e[iy], y->v is -d[iy].
    crossing(v, r[ix], r[iy], d[ix], -e[iy], -d[iy], w, tOut, sOut);
    if (nb == kBoundary) tOut = boundaryT(frame.o, frame.d, code, tOut);
    tOut = std::max(tOut, tIn);
    if constexpr (kIso) pOut.set(v, r[ix], r[iy], w);
    if constexpr (kLog)
      log->push_back(TraceStep{tet, entryFace, exitFace, tIn - tStart, tOut - tStart, sIn, sOut, reentry});
    reentry = false;

    if (tOut <= tStart) {
      ++behindEye;
      piece = -1;
    } else {
      ++cellSteps;
      // Clip the segment to start at the eye.
      float ta = tIn, sa = sIn, fa = 0.0f;  // where the part still to integrate starts
      if (ta < tStart) {
        fa = (tStart - tIn) / (tOut - tIn);
        sa = sIn + fa * (sOut - sIn);
        ta = tStart;
        piece = -1;
      }
      if constexpr (kChords) {
        out.walkLength += double(tOut) - double(ta);
        ++out.segments;
      }
      if constexpr (kIso) {
        // Isosurface crossings in this segment, in ray order; (s >= value) decides the side,
        // so a vertex exactly at the isovalue is crossed once.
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
          glm::vec3 grad(0.0f);
          for (int k2 = 0; k2 < 3; ++k2) {
            grad += (1.0f - f) * pIn.w[k2] * gradients_.vertexGradient[pIn.g[k2]];
            grad += f * pOut.w[k2] * gradients_.vertexGradient[pOut.g[k2]];
          }
          isoHit(s, view, IsoHit{tet, isoIndex, tHit, grad, frame.o, frame.u, frame.v, frame.d, tStart}, acc, out, stats);
          ta = tHit;
          sa = value;
          piece = -1;
        }
      }
      if constexpr (kVolume) {
        if (acc.a < earlyTermination)
          composite(acc, table ? pre_.segment(sa, sOut, tOut - ta, piece) : pre_.segmentExact(sa, sOut, tOut - ta));
      }
      if (acc.a >= earlyTermination) {
        ++stats.earlyTerminated;
        break;
      }
    }

    if (leaves) {
      // Left the mesh (or the walked part): Embree finds where the ray enters again
      // (cavities, holes, seams; the next tet that counts).
      ++stats.entryQueries;
      const float tNear = std::max({tOut - 1e-5f, chordStart + 1e-7f, 0.0f});
      if (!entry.next(frame.o, frame.d, tNear, code, hit)) break;
      ++stats.reentries;
      tet = codeTet(hit.faceCode);
      entryFace = static_cast<int>(codeFace(hit.faceCode));
      enterFace();
      piece = -1;
      tIn = std::max(tIn, tOut);
      if constexpr (kIso) pIn.set(r[0], r[1], r[2], w);
      chordStart = tIn;
      reentry = true;
      continue;
    }
    // The same face seen from the neighbour points the other way: (v, y, x), which is the
    // ring with r[io] replaced by v. Its edges: v->y is d[iy], y->x is e[iy] (kept), x->v is -d[ix].
    tet = codeTet(nb);
    entryFace = static_cast<int>(codeFace(nb));
    e[io] = d[iy];
    e[ix] = -d[ix];
    r[io] = v;
    tIn = tOut;
    sIn = sOut;
    if constexpr (kIso) pIn = pOut;
  }
  out.acc = acc;
  stats.cellSteps += cellSteps;
  stats.behindEyeSteps += behindEye;
  stats.ambiguousExits += ambiguous;
}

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
  frame.color.assign(n, glm::vec4(0.0f));
  frame.depth.assign(n, INFINITY);
  frame.normal.assign(n, glm::vec3(0.0f));
  frame.isoId.assign(n, -1);
  const bool lines = std::any_of(s.isosurfaces.begin(), s.isosurfaces.end(), [](const IsoSpec& i) { return i.pel.enabled; });
  if (lines) {
    frame.lineMask.assign(n, 0);
    frame.lineStrength.assign(n, NAN);
    frame.lineScaled.assign(n, NAN);
  }
  const View view = makeView(camera);
  const std::shared_ptr<const WalkRegion> region = walkRegion(s);
  const int tile = std::max(1, s.tileSize);
  const int tilesX = (W + tile - 1) / tile, tilesY = (H + tile - 1) / tile;
  std::vector<RenderStats> tileStats(size_t(tilesX) * tilesY);
  const glm::vec4 bg = s.background;
  const int totalTiles = tilesX * tilesY;
  std::atomic<int> tilesDone{0};
  std::atomic_flag reporting = ATOMIC_FLAG_INIT;
  tbb::parallel_for(tbb::blocked_range<int>(0, totalTiles, 1), [&](const tbb::blocked_range<int>& r) {
    for (int ti = r.begin(); ti != r.end(); ++ti) {
      RenderStats& st = tileStats[size_t(ti)];
      const int x0 = (ti % tilesX) * tile, y0 = (ti / tilesX) * tile;
      PelHint hint;
      for (int y = y0; y < std::min(H, y0 + tile); ++y)
        for (int x = x0; x < std::min(W, x0 + tile); ++x) {
          Ray ray = camera.ray(x + 0.5, y + 0.5);
          float back = startDistance(ray);
          Ray walk{ray.origin - back * ray.direction, ray.direction};
          PixelOut out;
          out.pelHint = &hint;
          ++st.rays;
          dispatch(walk, back, s, view, region.get(), out, st, nullptr);
          if (out.stepCap) {
            if (!st.stepCapRays) {
              st.firstStepCapX = x;
              st.firstStepCapY = y;
              st.firstStepCapTet = out.stepCapTet;
            }
            ++st.stepCapRays;
          }
          const size_t i = size_t(y) * W + x;
          glm::vec4 c = out.acc;
          c += (1.0f - c.a) * glm::vec4(glm::vec3(bg) * bg.a, bg.a);
          frame.color[i] = c;
          if (out.iso >= 0) {
            frame.depth[i] = out.depth / static_cast<float>(mesh_.normalization.scale);
            frame.normal[i] = out.normal;
            frame.isoId[i] = out.iso;
          }
          if (lines) {
            frame.lineMask[i] = out.line ? 1 : 0;
            frame.lineStrength[i] = out.lineStrength;
            frame.lineScaled[i] = out.lineScaled;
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

namespace {
// Layers of skippable tets next to the walked ones that are walked anyway (walkRegion()).
constexpr int kSkipMargin = 4;
}  // namespace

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
  // Grown by a few layers of tets: an Embree query costs about what 15 steps do, so a gap of
  // a few tets (a thin transparent sheet) is cheaper to walk than to jump. The walk crosses
  // the added tets at no cost to the picture (they add exactly nothing).
  for (int layer = 0; layer < kSkipMargin; ++layer) {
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

glm::vec4 Renderer::tracePixel(const Camera& camera, const RenderSettings& s, int x, int y,
                               std::vector<TraceStep>& steps) const {
  Ray ray = camera.ray(x + 0.5, y + 0.5);
  float back = startDistance(ray);
  Ray walk{ray.origin - back * ray.direction, ray.direction};
  PixelOut out;
  RenderStats st;
  const std::shared_ptr<const WalkRegion> region = walkRegion(s);
  dispatch(walk, back, s, makeView(camera), region.get(), out, st, &steps);
  const glm::vec4 bg = s.background;
  return out.acc + (1.0f - out.acc.a) * glm::vec4(glm::vec3(bg) * bg.a, bg.a);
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
  glm::dvec3 a(mesh_.positions[q[fv[0]]]), b(mesh_.positions[q[fv[1]]]), c(mesh_.positions[q[fv[2]]]);
  glm::dvec3 n = glm::cross(b - a, c - a);
  return glm::dot(n, a - glm::dvec3(ray.origin)) / glm::dot(n, glm::dvec3(ray.direction));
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
