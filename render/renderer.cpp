#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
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
// the sanitizer's runtime is up, and crashes there. Not with Clang: Clang 14 emits calls to
// the clones' resolvers of these member templates but not the resolvers (undefined at link).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__) && \
    !defined(__SANITIZE_THREAD__)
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
  if (o.stepCapRays) noteStepCap(o.firstStepCapX, o.firstStepCapY, o.firstStepCapTet, o.stepCapRays);
  pel.add(o.pel);
}

void RenderStats::noteStepCap(int x, int y, uint32_t tet, uint64_t rays) {
  if (!stepCapRays || y < firstStepCapY || (y == firstStepCapY && x < firstStepCapX)) {
    firstStepCapX = x;
    firstStepCapY = y;
    firstStepCapTet = tet;
  }
  stepCapRays += rays;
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
  PelWait* pelWait = nullptr;            // where a test waits whose line ends the ray (null: none waits)
  size_t framePixel = 0;                 // the ray's pixel in the frame (where pelWait is set)
  int waits = 0;                         // the ray's tests in pelWait so far
  // A test where the ray goes on past the surface and a line (a translucent one; pelWait
  // set): the ray pauses there until the test is done (the packet walk parks it), with the
  // hit's test and both colours.
  bool canPause = false;  // the walk can park the ray (else such a test runs in place)
  bool paused = false;
  PelQuery pausedQuery;
  int pausedIso = -1;
  bool pausedFirst = false;
  glm::vec4 pausedWithLine{0.0f}, pausedWithout{0.0f};
  float farthestEntry = INFINITY;        // no entry face beyond this depth (EntryScene::Coverage)
  uint32_t firstFace = kBoundary;        // the face the ray enters by first (Coverage::entries), if known
  // The faces it enters by after leaving, nearest first (Coverage::later), when laterKept;
  // laterNext: the first of them not yet passed.
  EntryScene::Coverage::Faces later;
  bool laterKept = false;
  uint32_t laterNext = 0;
  float lineStrength = NAN, lineScaled = NAN;
  // The entry faces the frame's raster gives pixel (x, y); c must outlive the walk.
  void entriesFrom(const EntryScene::Coverage& c, int x, int y) {
    firstFace = c.entry(x, y);
    later = c.laterFaces(x, y);
    laterKept = c.laterKept;
  }
};

// The line tests of a packet tile that wait for its end: a test waits where the line would end
// its ray, so that the ray goes on as without the line, its pixel is written so (and with no
// line in the line layers), and the test needs only the colour with the line where it is one.
struct Renderer::PelWait {
  std::vector<PelQuery> queries;
  std::vector<int> iso;             // each test's isosurface
  std::vector<uint8_t> first;       // the ray's first test: its result is the line layers'
  std::vector<glm::vec4> withLine;  // the pixel's colour with the line
  std::vector<size_t> pixel;        // the frame's pixel
  std::vector<uint8_t> order;       // the test's place among its ray's waiting tests (0: first)
  std::vector<PelResult> results;
  // The tests in the order the packet walk runs them: by order, then as they came.
  std::vector<uint32_t> runs;
  std::vector<PelQuery> runQueries;
  std::vector<PelResult> runResults;
  void clear() {
    queries.clear();
    iso.clear();
    first.clear();
    withLine.clear();
    pixel.clear();
    order.clear();
  }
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
bool Renderer::isoHit(const RenderSettings& s, const View& view, const IsoHit& h, glm::vec4& acc, PixelOut& out,
                      RenderStats& stats) const {
  const IsoSpec& iso = s.isosurfaces[size_t(h.iso)];
  const bool linesStyle = s.style == RenderStyle::Lines;
  if (linesStyle && !iso.pel.enabled) return false;  // the lines style draws only surfaces with lines
  ++stats.isoHits;
  const float gl = glm::length(h.gradient);
  const glm::vec3 n = gl > 0 ? h.gradient / gl : -h.direction;
  const glm::vec3 hitPoint = h.origin + h.t * h.direction;
  // The surface: in the lines style an occluder the colour of the paper.
  const glm::vec4 surface = linesStyle ? glm::vec4(glm::vec3(s.background), 1.0f)
                                       : glm::vec4(shade(s, iso, n, hitPoint, h.direction) * iso.opacity, iso.opacity);
  // Only where the hit can still show: a line behind 1/256 of transmittance changes no pixel.
  if (iso.pel.enabled && 1.0f - acc.a > 1.0f / 256.0f) {
    const glm::vec4 line(iso.pel.color * iso.pel.opacity, iso.pel.opacity);
    const PelQuery query{hitPoint, h.tet, view.pixelSizeAt(hitPoint)};
    glm::vec4 withLine = acc, without = acc;
    composite(withLine, line);
    composite(withLine, surface);
    composite(without, surface);
    if (out.pelWait && withLine.a >= s.earlyTermination) {
      // The line would end the ray here: the test waits for the tile's end (PelWait), and the
      // walk goes on with the colour without the line. Where the test finds one, the pixel
      // becomes withLine, what the ray would have ended with (the first such test along the
      // ray wins), so no ray pauses for a test that can only end it.
      PelWait& wait = *out.pelWait;
      wait.queries.push_back(query);
      wait.iso.push_back(h.iso);
      wait.first.push_back(!out.pelTested);
      wait.withLine.push_back(withLine);
      wait.pixel.push_back(out.framePixel);
      wait.order.push_back(uint8_t(std::min(out.waits++, 255)));
      out.pelTested = true;
      acc = without;
    } else if (out.pelWait && out.canPause) {
      // The ray goes on past the surface, differently with the line: it pauses here until
      // the test is done (the packet walk parks it and runs such tests at the tile's end).
      out.paused = true;
      out.pausedQuery = query;
      out.pausedIso = h.iso;
      out.pausedFirst = !out.pelTested;
      out.pausedWithLine = withLine;
      out.pausedWithout = without;
      out.pelTested = true;
    } else {
      const PelResult r = pel_.evaluate(query.x, query.tet, view.eye, query.pixelSize, iso.pel, stats.pel, out.pelHint);
      if (!out.pelTested) {
        out.pelTested = true;
        out.line = r.line;
        if (r.valid) {
          out.lineStrength = r.strength;
          out.lineScaled = r.scaled;
        }
      }
      acc = r.line ? withLine : without;
    }
  } else {
    composite(acc, surface);
  }
  if (out.iso < 0) {
    out.iso = h.iso;
    out.depth = h.t - h.tStart;
    out.normal = glm::dot(n, h.direction) > 0 ? -n : n;
  }
  return out.paused;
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
  // Paused at an isosurface hit in the current tet (PixelOut::paused): walkStep takes the tet
  // again from there, the next isosurface of its order resumeIso, the segment from resumeT
  // and resumeS on, and acc as the test left it (nothing counted twice). -1: not paused.
  int resumeIso = -1;
  float resumeT = 0.0f, resumeS = 0.0f;
  // Paused where the packet walk's vector step had taken the next cell already (the lanes of
  // its isoBits): the walk is in that cell, and the paused segment is the last cell's, from
  // (tailT, tailS) by tailPIn to (tIn, sIn) by pIn; the packet walk resumes it from resumeIso,
  // resumeT and resumeS by integrateSegment, not walkStep.
  bool tail = false;
  uint32_t tailTet = kBoundary;
  float tailT = 0.0f, tailS = 0.0f;
  FacePoint tailPIn;
  bool reentry = false;
  bool rasterEntry = false;  // entered first by the raster's face (PixelOut::firstFace)
  FacePoint pIn;       // the entry point by vertex ids and weights (isosurface normals)
  // Colour and counters, written back once per ray.
  glm::vec4 acc{0.0f};
  uint64_t cellSteps = 0, behindEye = 0, ambiguous = 0;
};

template <bool kIso>
[[gnu::always_inline]] inline void Renderer::enterFace(Walk& w, double planeT) const {
  walk::enterRing(vertices_.data(), w.frame, cells_[w.tet].vertex, kFaceVertices[w.entryFace].data(), w.r, w.e);
  // Entering: the outward edges are negative; their negatives weigh the entry point.
  float wt[3];
  crossing(w.r[0], w.r[1], w.r[2], -w.e[0], -w.e[1], -w.e[2], wt, w.tIn, w.sIn);
  w.tIn = std::isfinite(planeT) ? static_cast<float>(planeT)
                                : boundaryT(w.frame.o, w.frame.d, faceCode(w.tet, uint32_t(w.entryFace)), w.tIn);
  if constexpr (kIso) w.pIn.set(w.r[0], w.r[1], w.r[2], wt);
}

template <bool kIso>
[[gnu::always_inline]] inline bool Renderer::beginWalk(const Ray& ray, float tStart, const EntryScene& entry,
                                                       uint32_t firstFace, Walk& w, RenderStats& stats,
                                                       const FacePlane* known) const {
  EntryHit hit;
  // The raster's face's plane, for the ray's depth there and again from the walk's origin.
  FacePlane plane{glm::dvec3(0.0), glm::dvec3(0.0)};
  w.rasterEntry = false;
  if (firstFace != kBoundary) {
    plane = known ? *known : facePlane(firstFace);
    w.rasterEntry = rasterHit(ray, firstFace, plane, hit);
  }
  if (!w.rasterEntry) {
    // A ray that misses the mesh's bounds misses its boundary: no Embree query (on the small
    // meshes most of the image's rays miss, and a slab test costs a tenth of a query). The
    // rays whose pixel no entry face reaches (EntryScene::Coverage) render() and the packet
    // walk do not even make.
    if (!hitsBounds(ray)) return false;
    ++stats.entryQueries;
    if (!entry.next(ray.origin, ray.direction, 0.0f, kBoundary, hit)) return false;
  }
  ++stats.raysInMesh;
  w.frame.set(Ray{ray.origin + hit.t * ray.direction, ray.direction});
  w.tStart = tStart - hit.t;
  w.tet = codeTet(hit.faceCode);
  w.entryFace = static_cast<int>(codeFace(hit.faceCode));
  // The raster's face: its plane from the frame's origin, as enterFace would compute it.
  enterFace<kIso>(w, w.rasterEntry ? plane.t(Ray{w.frame.o, w.frame.d}) : NAN);
  w.chordStart = w.tIn;
  return true;
}

// One cell's segment as integrateSegment() takes it: the cell, where the ray enters and leaves
// it (depth, scalar; fa: the part before the eye, 0 unless clipped there), the scalar the
// isosurfaces' order follows, the eye, the entry and exit points by vertex ids and weights,
// and the ray's frame.
struct Renderer::Segment {
  uint32_t tet;
  float tIn, sIn, tOut, sOut, fa, saFirst, tStart;
  const FacePoint* pIn;
  const FacePoint* pOut;
  const RayFrame* frame;
};

// A segment's isosurface crossings from firstIso on, in ray order, and its integral from
// (ta, sa) on, into acc: walkStep's, and the packet walk's for the lanes whose next cell its
// vector step took. Returns -1, or where the ray pauses for a line test (PixelOut::paused):
// the isosurface to resume from, with (ta, sa) at the hit and acc as it was before it.
template <bool kVolume, bool kIso>
[[gnu::always_inline]] inline int Renderer::integrateSegment(const RenderSettings& s, const View& view,
                                                             const Segment& g, int firstIso, float& ta,
                                                             float& sa, int& piece, glm::vec4& acc,
                                                             PixelOut& out, RenderStats& stats) const {
  const float earlyTermination = s.earlyTermination;
  const bool table = s.integrator == Integrator::Table;
  if constexpr (kIso) {
    // Isosurface crossings in this segment, in ray order; (s >= value) decides the side,
    // so a vertex exactly at the isovalue is crossed once.
    const int isoCount = static_cast<int>(s.isosurfaces.size());
    const float segLen = g.tOut - g.tIn;
    const bool up = g.sOut > g.saFirst;
    for (int k = firstIso; k < isoCount && acc.a < earlyTermination; ++k) {
      const int isoIndex = up ? k : isoCount - 1 - k;
      const float value = s.isosurfaces[size_t(isoIndex)].value;
      if ((sa >= value) == (g.sOut >= value)) continue;
      const float f = std::clamp((value - g.sIn) / (g.sOut - g.sIn), g.fa, 1.0f);
      const float tHit = g.tIn + f * segLen;
      if constexpr (kVolume)
        composite(acc, table ? pre_.segment(sa, value, tHit - ta) : pre_.segmentExact(sa, value, tHit - ta));
      // The gradients from the line test's vertex records (the same values as the mesh's).
      const glm::vec4* vertexData = pel_.vertexData();
      glm::vec3 grad(0.0f);
      for (int k2 = 0; k2 < 3; ++k2) {
        grad += (1.0f - f) * g.pIn->w[k2] * glm::vec3(vertexData[g.pIn->g[k2]]);
        grad += f * g.pOut->w[k2] * glm::vec3(vertexData[g.pOut->g[k2]]);
      }
      const RayFrame& fr = *g.frame;
      const bool paused = isoHit(
          s, view, IsoHit{g.tet, isoIndex, tHit, grad, fr.o, fr.u, fr.v, fr.d, g.tStart}, acc, out, stats);
      ta = tHit;
      sa = value;
      piece = -1;
      if (paused) return k + 1;
    }
  }
  if constexpr (kVolume) {
    if (acc.a < earlyTermination)
      composite(acc, table ? pre_.segment(sa, g.sOut, g.tOut - ta, piece)
                           : pre_.segmentExact(sa, g.sOut, g.tOut - ta));
  }
  return -1;
}

// The ray has left the mesh (or the walked part) at tOut by the face code: where it enters
// again (cavities, holes, seams; the next tet that counts), unless it is past every entry face
// its pixel sees. False when the ray is done. walkStep's, and the packet walk's for the lanes
// whose vector step integrated their last segment.
template <bool kIso>
[[gnu::always_inline]] inline bool Renderer::leaveWalk(Walk& w, float tOut, uint32_t code, const View& view,
                                                       const EntryScene& entry, PixelOut& out,
                                                       RenderStats& stats) const {
  if (glm::dot(w.frame.o + tOut * w.frame.d - view.eye, view.forward) > out.farthestEntry + kCoverageSlack)
    return false;
  const float tNear = std::max({tOut - 1e-5f, w.chordStart + 1e-7f, 0.0f});
  EntryHit hit;
  double planeT = NAN;  // where the ray meets the entry face's plane, when known
  if (w.rasterEntry && out.laterKept) {
    // A ray that entered by the raster's face: its pixel's later faces, nearest first, are
    // where it can enter again; the first met at tNear or beyond (on its plane, in double,
    // what enterFace takes as the entry depth) other than the face just left. None: the
    // ray leaves for good.
    bool found = false;
    while (!found && out.laterNext < out.later.count) {
      const uint32_t face = out.later.first[out.laterNext++];
      planeT = facePlaneT(Ray{w.frame.o, w.frame.d}, face);
      found = face != code && planeT >= double(tNear) && std::isfinite(planeT);
      hit.faceCode = face;
    }
    if (!found) return false;
  } else {
    ++stats.entryQueries;
    if (!entry.next(w.frame.o, w.frame.d, tNear, code, hit)) return false;
  }
  ++stats.reentries;
  w.tet = codeTet(hit.faceCode);
  w.entryFace = static_cast<int>(codeFace(hit.faceCode));
  enterFace<kIso>(w, planeT);
  w.piece = -1;
  w.tIn = std::max(w.tIn, tOut);
  w.chordStart = w.tIn;
  w.reentry = true;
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
  const bool resuming = w.resumeIso >= 0;
  if (!resuming && ++w.steps > s.maxSteps) {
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
  if (!walk::exitCase(v, r, d, which) && !resuming) ++w.ambiguous;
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
    if (!resuming) log->push_back(TraceStep{w.tet, w.entryFace, exitFace, tIn - tStart, tOut - tStart, sIn, sOut, w.reentry});
  w.reentry = false;

  glm::vec4 acc = w.acc;
  if (tOut <= tStart) {
    ++w.behindEye;
    w.piece = -1;
  } else {
    if (!resuming) ++w.cellSteps;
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
    [[maybe_unused]] const float saFirst = sa;  // the isosurfaces' order is the segment's, resumed or not
    [[maybe_unused]] int firstIso = 0;
    if (resuming) {
      firstIso = w.resumeIso;
      ta = w.resumeT;
      sa = w.resumeS;
      w.resumeIso = -1;
      w.piece = -1;
    }
    const Segment g{w.tet, tIn, sIn, tOut, sOut, fa, saFirst, tStart, &w.pIn, &pOut, &w.frame};
    const int paused =
        integrateSegment<kVolume, kIso>(s, view, g, firstIso, ta, sa, w.piece, acc, out, stats);
    if (paused >= 0) {
      // Paused for the line test: the tet again from this hit once it is done.
      w.resumeIso = paused;
      w.resumeT = ta;
      w.resumeS = sa;
      w.acc = acc;
      return true;
    }
    if (acc.a >= earlyTermination) {
      ++stats.earlyTerminated;
      w.acc = acc;
      return false;
    }
  }
  w.acc = acc;
  if (leaves) return leaveWalk<kIso>(w, tOut, code, view, entry, out, stats);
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
// The packet walk: 8 rays side by side in the lanes of AVX2 registers, or 16 in AVX-512's,
// each in its own cell (no coherence needed: each lane loads its own records). One vector
// step does for every lane what walkStep() does in the common case: a cell inside the walked
// part, in front of the eye, a thin segment within the lane's TF piece or across one control
// point. A lane whose segment alone is anything else (thick, over more than one control
// point, across an isovalue: integrateSegment()) has it integrated as walkStep() integrates
// it; one that leaves the mesh or the walked part has its segment integrated all the same and
// leaveWalk() finds where it enters again. A lane whose step is anything else (an ambiguous
// exit, the eye, the step cap, an isovalue in the last cell) has that step done by walkStep()
// itself and goes back to its lane. The vector step computes what walkStep() computes,
// operation for operation, in the same order and without FMA (this file is built with
// -ffp-contract=off): the images are bit for bit those of the one-ray walk
// (tests/render/packets_test.cpp; but for rare line pixels, see PelHint). Lanes refill from
// the tile's next pixels as rays finish.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__)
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

int Renderer::widestPackets() {
#if PHOTIC_HAVE_PACKETS
  static const int width = !packetsAvailable() ? 0
                           : (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                              __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl"))
                               ? 16
                               : 8;
  return width;
#else
  return 0;
#endif
}

int Renderer::packetWidth(const RenderSettings& s) const {
  if (!usesPackets(s)) return 0;
  return s.packetWidth == 8 ? 8 : widestPackets();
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

#include "render/simd_target.h"
namespace photic {

namespace {
// PreIntegrator::Piece by fields (the packet walk's PieceSlots and PieceLanes).
enum PieceField { kLo, kHi, kBase, kInv, kTau0, kDtau, kC0, kDc = kC0 + 3, kClear = kDc + 3, kPieceFields };
// One piece's fields in a row (pieceTable).
struct alignas(64) PieceRow {
  float f[kPieceFields];
};
// The pieces a TF can have for the permutes (PieceLanes::permute) at any width.
constexpr int kPieceRowLength = 32;
}  // namespace

// The TF's pieces, one row of fields (PieceField) each, for the lanes' loads, and where it
// has at most kPermutePieces pieces (per width), the same field by field, so that the lanes
// crossing into a new piece load it by permutes (PieceLanes::permute: 4-8 % faster frames at
// 16 lanes than one lane at a time, docs/performance.md item 27). Once per frame: per tile
// they cost 1-2 % of a frame (docs/performance.md item 33).
struct Renderer::PacketPieces {
  std::vector<PieceRow> table;
  alignas(64) float rows[kPieceFields][kPieceRowLength] = {};
  // The TF's control points (the upper ends of all pieces but the last), NaN after them,
  // where they fit (pointsFit): PreIntegrator::pieceOf(s) is how many of them are at most s,
  // counted by compares without a branch (piecesBelow) where the lanes take a new ray.
  alignas(64) float points[kPieceRowLength];
  bool pointsFit = false;
};

std::shared_ptr<const Renderer::PacketPieces> Renderer::packetPieces() const {
  const PreIntegrator& pre = pre_;
  auto out = std::make_shared<PacketPieces>();
  const size_t pieces = size_t(pre.pieceCount());
  out->table.resize(pieces);
  for (size_t i = 0; i < pieces; ++i) {
    const PreIntegrator::Piece& p = pre.piece(int(i));
    const float clearBits = p.transparent ? -std::numeric_limits<float>::quiet_NaN() : 0.0f;  // sign set: a mask
    const float fields[kPieceFields] = {p.lo,    p.hi,    p.base,  p.inv,   p.tau0,  p.dtau,   p.c0.x,
                                        p.c0.y,  p.c0.z,  p.dc.x,  p.dc.y,  p.dc.z,  clearBits};
    for (int k = 0; k < kPieceFields; ++k) {
      out->table[i].f[k] = fields[k];
      if (i < size_t(kPieceRowLength)) out->rows[k][i] = fields[k];
    }
  }
  std::fill(std::begin(out->points), std::end(out->points), std::numeric_limits<float>::quiet_NaN());
  out->pointsFit = pieces <= size_t(kPieceRowLength) + 1;
  if (out->pointsFit)
    for (size_t i = 0; i + 1 < pieces; ++i) out->points[i] = pre.piece(int(i)).hi;
  return out;
}

// The packet walk is render/packet_walk.inc, compiled twice below: for AVX2 (8 lanes) and
// for AVX-512 (16 lanes). Each part is compiled for its instruction set (lambdas too) and
// runs only where the CPU has it (packetWidth); only functions defined in a part get its
// options. Each part first defines the primitives the walk is written in, on vf (floats),
// vi (ints) and vm (masks): the same IEEE operations at both widths.
PHOTIC_TARGET_AVX2_BEGIN
namespace pk8 {
namespace {
constexpr int kW = 8;
// Masks are vectors of all-ones or all-zero lanes.
using vf = __m256;
using vi = __m256i;
using vm = __m256;
inline vf c(float f) { return _mm256_set1_ps(f); }
inline vi ci(int i) { return _mm256_set1_epi32(i); }
inline vf mul(vf a, vf b) { return _mm256_mul_ps(a, b); }
inline vf add(vf a, vf b) { return _mm256_add_ps(a, b); }
inline vf sub(vf a, vf b) { return _mm256_sub_ps(a, b); }
inline vf div(vf a, vf b) { return _mm256_div_ps(a, b); }
inline vm land(vm a, vm b) { return _mm256_and_ps(a, b); }
inline vm lor(vm a, vm b) { return _mm256_or_ps(a, b); }
inline vm lxor(vm a, vm b) { return _mm256_xor_ps(a, b); }
inline vm landnot(vm a, vm b) { return _mm256_andnot_ps(b, a); }  // a and not b
inline vm mnone() { return _mm256_setzero_ps(); }
inline vf blend(vm m, vf a, vf b) { return _mm256_blendv_ps(a, b, m); }  // b where m
inline vm mblend(vm m, vm a, vm b) { return _mm256_blendv_ps(a, b, m); }
inline vi blendi(vm m, vi a, vi b) {
  return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), m));
}
inline vf neg(vf a) { return _mm256_xor_ps(a, c(-0.0f)); }
// std::max(a, b) and std::min(a, b) as the scalar code has them: (a < b) ? b : a and (b < a) ? b : a.
inline vf smax(vf a, vf b) { return _mm256_max_ps(b, a); }
inline vf smin(vf a, vf b) { return _mm256_min_ps(b, a); }
template <int kPred>
inline vm cmp(vf a, vf b) { return _mm256_cmp_ps(a, b, kPred); }
inline vm ieq(vi a, vi b) { return _mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b)); }
inline vm igt(vi a, vi b) { return _mm256_castsi256_ps(_mm256_cmpgt_epi32(a, b)); }
inline vm signs(vf a) { return a; }  // blendv reads the sign bits
inline unsigned bits(vm m) { return unsigned(_mm256_movemask_ps(m)); }
inline vm liveMask(uint32_t live) {
  const vi bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  return ieq(_mm256_and_si256(_mm256_set1_epi32(int(live)), bit), bit);
}
inline vm laneMask(int i) { return ieq(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), ci(i)); }
inline vi iadd(vi a, vi b) { return _mm256_add_epi32(a, b); }
inline vi iand(vi a, vi b) { return _mm256_and_si256(a, b); }
inline vi ixor(vi a, vi b) { return _mm256_xor_si256(a, b); }
template <int kBits>
inline vi isll(vi a) { return _mm256_slli_epi32(a, kBits); }
template <int kBits>
inline vi isrl(vi a) { return _mm256_srli_epi32(a, kBits); }
inline vi isrlv(vi a, vi n) { return _mm256_srlv_epi32(a, n); }
inline vf ld(const float* p) { return _mm256_load_ps(p); }
inline vi ldi(const int32_t* p) { return _mm256_load_si256(reinterpret_cast<const vi*>(p)); }
inline void store(float* p, vf v) { _mm256_store_ps(p, v); }
inline void storei(int32_t* p, vi v) { _mm256_store_si256(reinterpret_cast<vi*>(p), v); }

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
inline void loadRows(const float* base, const int32_t off[kW], vf out[4]) {
  auto pair = [&](int i) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(base + off[i])), _mm_loadu_ps(base + off[i + 4]), 1);
  };
  transposeRows(pair(0), pair(1), pair(2), pair(3), out);
}
// The same for 32-byte records (Renderer::WalkCell, 32-byte aligned): lo[k] word k, hi[k]
// word 4 + k of lane i's record at base + off[i].
inline void loadRecords(const int32_t* base, const int32_t off[kW], vi lo[4], vi hi[4]) {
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
// Word off[i] of base in lane i: 8 loads rather than a gather (see loadRows).
inline vi loadWords(const int32_t* base, const int32_t off[kW]) {
  return _mm256_setr_epi32(base[off[0]], base[off[1]], base[off[2]], base[off[3]], base[off[4]], base[off[5]],
                           base[off[6]], base[off[7]]);
}
// row[j[i]] in lane i of the lanes m, 0 in the others (j in [0, kPermutePieces) where m).
constexpr int kPermutePieces = 8;
inline vf pickPieces(const float* row, vi j, vm m) { return _mm256_and_ps(m, _mm256_permutevar8x32_ps(ld(row), j)); }
}  // namespace
}  // namespace pk8
#define PHOTIC_PK pk8
#define PHOTIC_PK_TRACE tracePackets8
#include "render/packet_walk.inc"
#undef PHOTIC_PK_TRACE
#undef PHOTIC_PK
PHOTIC_TARGET_END

PHOTIC_TARGET_AVX512_BEGIN
namespace pk16 {
namespace {
constexpr int kW = 16;
// The types and primitives shared with the line test's lanes, and the loads by rows and
// transposes (transposeRows, loadRows, loadRecords). Masks are mask registers, one bit per lane.
#include "render/lanes16.inc"
inline vm land(vm a, vm b) { return vm(a & b); }
inline vm lor(vm a, vm b) { return vm(a | b); }
inline vm lxor(vm a, vm b) { return vm(a ^ b); }
inline vm landnot(vm a, vm b) { return vm(a & ~b); }  // a and not b
inline vm mnone() { return vm(0); }
inline vm mblend(vm m, vm a, vm b) { return vm((a & ~m) | (b & m)); }
inline vm signs(vf a) { return _mm512_movepi32_mask(_mm512_castps_si512(a)); }
inline unsigned bits(vm m) { return unsigned(m); }
inline vm liveMask(uint32_t live) { return vm(live); }
inline vm laneMask(int i) { return vm(1u << i); }
inline vi iadd(vi a, vi b) { return _mm512_add_epi32(a, b); }
inline vi iand(vi a, vi b) { return _mm512_and_si512(a, b); }
inline vi ixor(vi a, vi b) { return _mm512_xor_si512(a, b); }
template <int kBits>
inline vi isll(vi a) { return _mm512_slli_epi32(a, kBits); }
template <int kBits>
inline vi isrl(vi a) { return _mm512_srli_epi32(a, kBits); }
inline vi isrlv(vi a, vi n) { return _mm512_srlv_epi32(a, n); }
inline vi loadWords(const int32_t* base, const int32_t off[kW]) {
  return _mm512_i32gather_epi32(_mm512_load_si512(off), base, 4);
}
// row[j[i]] in lane i of the lanes m, 0 in the others: one permute of two registers.
constexpr int kPermutePieces = 32;
inline vf pickPieces(const float* row, vi j, vm m) { return _mm512_maskz_permutex2var_ps(m, ld(row), j, ld(row + 16)); }
}  // namespace
}  // namespace pk16
#define PHOTIC_PK pk16
#define PHOTIC_PK_TRACE tracePackets16
#include "render/packet_walk.inc"
#undef PHOTIC_PK_TRACE
#undef PHOTIC_PK
PHOTIC_TARGET_END
#else
template <bool kVolume, bool kIso>
void Renderer::tracePackets8(const Camera&, const RenderSettings&, const View&, const WalkRegion*,
                             const EntryScene::Coverage&, const PacketPieces&, int, int, int, int, Frame&,
                             RenderStats&) const {
  throw Error("the packet walk is not built for this platform");
}
template <bool kVolume, bool kIso>
void Renderer::tracePackets16(const Camera&, const RenderSettings&, const View&, const WalkRegion*,
                              const EntryScene::Coverage&, const PacketPieces&, int, int, int, int, Frame&,
                              RenderStats&) const {
  throw Error("the packet walk is not built for this platform");
}
struct Renderer::PacketPieces {};
std::shared_ptr<const Renderer::PacketPieces> Renderer::packetPieces() const { return nullptr; }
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
        if (s.coverageCull)
          coverage = entryOf(region.get()).coverage(camera, kCoverageShift, s.rasterEntry, s.rasterEntry && s.rasterReentry);
      });
  const View view = makeView(camera);
  const int tile = std::max(1, s.tileSize);
  const int tilesX = (W + tile - 1) / tile, tilesY = (H + tile - 1) / tile;
  // The counts per thread, not per tile: a 1024x1024 frame's 16 k tiles of 8x8 took 2.6 MB of
  // them, and a fresh process's first frame faulted those pages in (650 faults, 5-7 ms of a
  // 70 ms frame on the torso). The sums and the first step-capped ray do not depend on which
  // thread counted what.
  tbb::enumerable_thread_specific<RenderStats> threadStats;
  const int totalTiles = tilesX * tilesY;
  std::atomic<int> tilesDone{0};
  std::atomic_flag reporting = ATOMIC_FLAG_INIT;
  const int packets = packetWidth(s);
  const std::shared_ptr<const PacketPieces> pieces = packets ? packetPieces() : nullptr;
  tbb::parallel_for(tbb::blocked_range<int>(0, totalTiles, 1), [&](const tbb::blocked_range<int>& r) {
    for (int ti = r.begin(); ti != r.end(); ++ti) {
      RenderStats& st = threadStats.local();
      const int x0 = (ti % tilesX) * tile, y0 = (ti / tilesX) * tile;
      PelHint hint;
      const int x1 = std::min(W, x0 + tile), y1 = std::min(H, y0 + tile);
      if (coverage.noneIn(x0, y0, x1, y1)) {
        st.rays += uint64_t(x1 - x0) * uint64_t(y1 - y0);  // no ray of the tile enters: background
      } else if (packets) {
        // The width's packet walk, for what the frame draws.
        auto walk = [&](auto volume, auto iso) {
          constexpr bool kVolume = decltype(volume)::value, kIso = decltype(iso)::value;
          if (packets == 16)
            tracePackets16<kVolume, kIso>(camera, s, view, region.get(), coverage, *pieces, x0, y0, x1, y1, frame, st);
          else
            tracePackets8<kVolume, kIso>(camera, s, view, region.get(), coverage, *pieces, x0, y0, x1, y1, frame, st);
        };
        if (!s.drawsVolume())
          walk(std::false_type{}, std::true_type{});
        else if (!s.isosurfaces.empty())
          walk(std::true_type{}, std::true_type{});
        else
          walk(std::true_type{}, std::false_type{});
      } else {
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          ++st.rays;
          const float farthest = coverage.farthest(x, y);
          if (farthest == -INFINITY) continue;  // no entry: the background
          PixelOut out;
          out.pelHint = &hint;
          out.farthestEntry = farthest;
          out.entriesFrom(coverage, x, y);
          Ray ray = camera.ray(x + 0.5, y + 0.5);
          float back = startDistance(ray);
          Ray walk{ray.origin - back * ray.direction, ray.direction};
          dispatch(walk, back, s, view, region.get(), out, st, nullptr);
          if (out.stepCap) st.noteStepCap(x, y, out.stepCapTet);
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
  for (const RenderStats& t : threadStats) stats.add(t);
  stats.packetWidth = packets;
  stats.seconds += timer.seconds();
  return frame;
}

uint64_t Renderer::ownBytes() const {
  uint64_t bytes = cells_.capacity() * sizeof(WalkCell) + vertices_.capacity() * sizeof(glm::vec4);
  std::lock_guard<std::mutex> lock(regionMutex_);
  for (const auto& [key, region] : regions_)
    if (region)
      bytes += (region->walkBits.capacity() + region->exitMasks.capacity()) * sizeof(uint32_t) + region->entry->bytes();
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
    region->exitMasks.assign((m + 7) / 8, 0u);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, region->exitMasks.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t w = r.begin(); w != r.end(); ++w) {
        uint32_t bits = 0;
        for (size_t t = 8 * w; t < std::min(m, 8 * w + 8); ++t)
          for (uint32_t f = 0; f < 4; ++f) {
            const uint32_t nb = cells_[t].neighbor[f];
            if (nb != kBoundary && region->walked(codeTet(nb))) bits |= 1u << (4 * (t - 8 * w) + f);
          }
        region->exitMasks[w] = bits;
      }
    });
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
  return entryOf(walkRegion(s).get()).coverage(camera, kCoverageShift, true, s.rasterReentry);
}

glm::vec4 Renderer::tracePixel(const Camera& camera, const RenderSettings& s, int x, int y,
                               std::vector<TraceStep>& steps, const EntryScene::Coverage* raster) const {
  Ray ray = camera.ray(x + 0.5, y + 0.5);
  float back = startDistance(ray);
  Ray walk{ray.origin - back * ray.direction, ray.direction};
  PixelOut out;
  RenderStats st;
  const std::shared_ptr<const WalkRegion> region = walkRegion(s);
  // The entry faces the frame's raster gives this pixel, so that the trace is the frame's ray
  // (own: the raster made for this call; out.later points into it, so it lives until the
  // walk is done).
  EntryScene::Coverage own;
  if (s.coverageCull && s.rasterEntry && x >= 0 && y >= 0 && x < camera.width() && y < camera.height()) {
    if (!raster) own = entryRaster(camera, s);
    out.entriesFrom(raster ? *raster : own, x, y);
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

Renderer::FacePlane Renderer::facePlane(uint32_t code) const {
  // In double: Embree's float t is itself off by a few ulps on grazing faces.
  const glm::uvec4& q = cells_[codeTet(code)].vertex;
  const auto& fv = kFaceVertices[codeFace(code)];
  // The walk's own copy of the positions (the lines the walk has just read).
  const glm::dvec3 a{glm::vec3(vertices_[q[fv[0]]])}, b{glm::vec3(vertices_[q[fv[1]]])}, c{glm::vec3(vertices_[q[fv[2]]])};
  return FacePlane{glm::cross(b - a, c - a), a};
}

bool Renderer::rasterHit(const Ray& ray, uint32_t code, const FacePlane& plane, EntryHit& hit) const {
  const double t = plane.t(ray);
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
  s.packetWidth = scene.render.packetWidth;
  s.coverageCull = scene.render.coverageCull;
  s.rasterEntry = scene.render.rasterEntry;
  s.rasterReentry = scene.render.rasterReentry;
  s.pelBatch = scene.render.pelBatch;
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
