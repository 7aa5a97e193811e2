#include "render/entry_scene.h"

#include <embree3/rtcore.h>
#include <immintrin.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/timer.h"

namespace photic {

struct EntryScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<uint32_t> faceCodes;  // primID -> face code
  std::vector<glm::vec3> normals;   // primID -> outward normal (unnormalised)
  // Embree's own vertex and index buffers (kept by the scene), for coverage().
  const float* vertices = nullptr;
  const uint32_t* indices = nullptr;
  size_t vertexCount = 0, faceCount = 0;
};

namespace {

struct EntryContext {
  RTCIntersectContext context;  // first member: Embree hands this pointer to the filter
  const glm::vec3* normals;
  uint32_t skipPrim;
  float sign;  // +1: keep entries (normal against the ray), -1: keep exits
};

void entryFilter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const EntryContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    glm::vec3 d(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                RTCRayN_dir_z(args->ray, args->N, i));
    // Exit-facing faces and the face just left are not entries.
    if (prim == ctx->skipPrim || ctx->sign * glm::dot(ctx->normals[prim], d) >= 0.0f) args->valid[i] = 0;
  }
}

// A face for the raster, with the pixels [x0, x1] x [y0, y1] whose centres its image's
// bounding box holds.
struct RasterBox {
  uint32_t face;
  int x0, x1, y0, y1;
};

// A face whose image holds a pixel centre, for the raster's later faces: the pixel of the
// band (by the band's columns that faces reach: row * span + x - x0), the face's code and its
// key (the nearest rule's).
struct Held {
  uint32_t pixel, code;
  double key;
};

// What the raster gives Coverage: entries, and with later its laterStart and later.
struct Raster {
  std::vector<uint32_t> entries, laterStart, later;
  bool laterKept = false;
};

// A face's three edges for the raster. Edge k runs from vertex k to k + 1 and weighs the
// vertex opposite it (k + 2). Its value at a point is computed from its lower vertex id, so
// that the two faces that share it compute the same number; sg turns that into this face's
// inner side. A point exactly on the edge (value 0) goes to the face for which sg is positive:
// one of the two, since neighbouring faces facing the eye run along their common edge in
// opposite directions. right: the edges whose value does not grow along a row.
struct FaceEdges {
  double ox[3], oy[3], ex[3], ey[3], sg[3], weight[3];
  bool right[3];
};

// The face's key at the pixel centre (px, py) (the weighted sum of its edge values), NaN
// where the centre is not inside; past where the face is out there and at every pixel to the
// right of it.
inline double pixelKey(const FaceEdges& f, double py, double px, bool& past) {
  double v[3];
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    v[k] = f.sg[k] * (f.ex[k] * (py - f.oy[k]) - f.ey[k] * (px - f.ox[k]));
    const bool in = v[k] > 0.0 || (v[k] == 0.0 && f.sg[k] > 0.0);
    inside = inside && in;
    // Each edge's value is monotonic in px as rounded (a product by a constant, then a
    // difference from one): where it falls along the row and is out here, finite, it is out
    // at every pixel to the right, and so is the face.
    past = past || (!in && f.right[k] && std::isfinite(v[k]));
  }
  if (!inside) return NAN;
  double key = 0.0;
  for (int k = 0; k < 3; ++k) key += v[k] * f.weight[k];
  return key;
}

#if defined(__x86_64__) && defined(__GNUC__)
#define PHOTIC_RASTER_VECTORS 1
#pragma GCC diagnostic push
// GCC 12 warns of uninitialised values in AVX-512 intrinsics that start from an undefined
// vector (GCC bug 105593).
#pragma GCC diagnostic ignored "-Wuninitialized"
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// pixelKey along row py from x0 to x1 (inclusive) in AVX-512 lanes, 8 pixels to a chunk, the
// same operations (this file is built with -ffp-contract=off): chunk c's bit j set in
// inside[c] where pixel x0 + 8c + j is inside, with its key in keys[8c + j], up to the first
// pixel the face is past, whose chunk is the last. Returns the chunks computed.
__attribute__((target("avx512f"))) int rowRun8(const FaceEdges& f, double py, int x0, int x1, double* keys,
                                               uint8_t* inside) {
  const __m512d zero = _mm512_setzero_pd(), inf = _mm512_set1_pd(INFINITY), half = _mm512_set1_pd(0.5);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m512d sg[3], rowPart[3], ey[3], ox[3], weight[3];
  for (int k = 0; k < 3; ++k) {
    sg[k] = _mm512_set1_pd(f.sg[k]);
    // ex (py - oy) is the row's, the same number at every pixel.
    rowPart[k] = _mm512_set1_pd(f.ex[k] * (py - f.oy[k]));
    ey[k] = _mm512_set1_pd(f.ey[k]);
    ox[k] = _mm512_set1_pd(f.ox[k]);
    weight[k] = _mm512_set1_pd(f.weight[k]);
  }
  int c = 0;
  for (int x = x0; x <= x1; x += 8) {
    const int n = std::min(8, x1 - x + 1);
    const __mmask8 valid = __mmask8((1u << n) - 1u);
    const __m512d px = _mm512_add_pd(_mm512_cvtepi32_pd(_mm256_add_epi32(_mm256_set1_epi32(x), lanes)), half);
    __mmask8 in = valid, out = 0;
    __m512d key = zero;
    for (int k = 0; k < 3; ++k) {
      const __m512d v =
          _mm512_mul_pd(sg[k], _mm512_sub_pd(rowPart[k], _mm512_mul_pd(ey[k], _mm512_sub_pd(px, ox[k]))));
      const __mmask8 edgeIn =
          f.sg[k] > 0.0 ? _mm512_cmp_pd_mask(v, zero, _CMP_GE_OQ) : _mm512_cmp_pd_mask(v, zero, _CMP_GT_OQ);
      in &= edgeIn;
      if (f.right[k]) out |= __mmask8(~edgeIn & _mm512_cmp_pd_mask(_mm512_abs_pd(v), inf, _CMP_LT_OQ));
      key = _mm512_add_pd(key, _mm512_mul_pd(v, weight[k]));
    }
    out &= valid;
    _mm512_storeu_pd(keys + 8 * c, key);
    // The pixels before the first one past.
    inside[c++] = uint8_t(unsigned(in) & (out ? (1u << __builtin_ctz(out)) - 1u : 0xffu));
    if (out) break;
  }
  return c;
}

#pragma GCC diagnostic pop

bool rasterVectors() {
  static const bool available = __builtin_cpu_supports("avx512f");
  return available;
}
#endif

// Coverage::entries: per pixel of a W x H image the code of the nearest face whose image
// (vertices projected by Camera::project: pixel coordinates and the depth along the view
// axis) holds the pixel centre, kBoundary where none does; with later, also the other faces
// that hold it, nearest first (Coverage::later). Rows in bands of kBand, the bands in
// parallel, the faces of each in the scene's order: the result does not depend on the thread
// count. vectorRows: a face's rows 8 pixels at a time (rowRun8) where the CPU can.
Raster rasterise(int W, int H, bool perspective, const std::vector<glm::dvec3>& p, const uint32_t* indices,
                 const std::vector<uint32_t>& faceCodes, const std::vector<RasterBox>& boxes, bool later,
                 bool vectorRows) {
  constexpr int kBand = 8;
  const int bands = (H + kBand - 1) / kBand;
#if PHOTIC_RASTER_VECTORS
  vectorRows = vectorRows && rasterVectors();
#else
  (void)vectorRows;
#endif
  std::vector<std::vector<uint32_t>> inBand(static_cast<size_t>(bands));
  for (size_t i = 0; i < boxes.size(); ++i)
    for (int b = boxes[i].y0 / kBand; b <= boxes[i].y1 / kBand; ++b) inBand[size_t(b)].push_back(uint32_t(i));
  Raster out;
  std::vector<uint32_t>& entries = out.entries;
  entries.assign(size_t(W) * size_t(H), kBoundary);
  // With later: per band its pixels' later faces in pixel order, and per pixel first their
  // count (then, below, where they start).
  std::vector<std::vector<uint32_t>> bandLater(later ? size_t(bands) : 0);
  if (later) out.laterStart.assign(size_t(W) * size_t(H) + 1, 0u);
  tbb::parallel_for(0, bands, [&](int b) {
    const int yb0 = b * kBand, yb1 = std::min(H, yb0 + kBand) - 1;
    // The nearest face's key at each pixel of the band: minus the inverse depth (perspective,
    // where 1/depth is affine in the image) or the depth (orthographic).
    std::vector<double> nearest(later ? 0 : size_t(yb1 - yb0 + 1) * size_t(W), INFINITY);
    // With later, the faces of the pixels that more than one face's image holds, in the
    // band's order of faces: (pixel of the band, face code, key), sorted below; a pixel's
    // first face is held only once a second one comes (faces[q]: 0, 1 or 2 for more). The
    // thread's, kept from band to band and frame to frame (docs/performance.md item 47).
    thread_local std::vector<Held> held;
    thread_local std::vector<uint8_t> faces;
    thread_local std::vector<double> firstKey;  // the first face's key, where faces[q] is 1
    held.clear();
    // With later: the columns the band's faces reach, [x0, x0 + span), which its pixels
    // are held by (the passes over them below skip the rest of the band's rows).
    int x0 = W, x1 = -1;
    if (later)
      for (const uint32_t i : inBand[size_t(b)]) {
        x0 = std::min(x0, boxes[i].x0);
        x1 = std::max(x1, boxes[i].x1);
      }
    const int span = std::max(0, x1 - x0 + 1);
    // A row's keys and chunks (rowRun8), the thread's.
    thread_local std::vector<double> rowKeys;
    thread_local std::vector<uint8_t> rowInside;
    if (vectorRows) {
      rowKeys.resize(size_t(W) + 8);
      rowInside.resize(size_t(W) / 8 + 2);
    }
    if (later) {
      faces.assign(size_t(yb1 - yb0 + 1) * size_t(span), 0);
      firstKey.resize(faces.size());
    }
    for (const uint32_t i : inBand[size_t(b)]) {
      const RasterBox& box = boxes[i];
      const uint32_t* const t = indices + 3 * size_t(box.face);
      const glm::dvec3& A = p[t[0]];
      const glm::dvec3& B = p[t[1]];
      const glm::dvec3& C = p[t[2]];
      const double area = (B.x - A.x) * (C.y - A.y) - (B.y - A.y) * (C.x - A.x);
      if (!(area != 0.0)) continue;  // edge-on: no centre strictly inside
      const double s = area > 0.0 ? 1.0 : -1.0;
      FaceEdges f;  // (the edge values' rule: FaceEdges)
      for (int k = 0; k < 3; ++k) {
        const uint32_t i0 = t[k], i1 = t[(k + 1) % 3];
        const bool up = i0 < i1;
        const glm::dvec3& lo = up ? p[i0] : p[i1];
        const glm::dvec3& hi = up ? p[i1] : p[i0];
        f.ox[k] = lo.x;
        f.oy[k] = lo.y;
        f.ex[k] = hi.x - lo.x;
        f.ey[k] = hi.y - lo.y;
        f.sg[k] = up ? s : -s;
        const double z = p[t[(k + 2) % 3]].z;
        f.weight[k] = (perspective ? -1.0 / z : z) / std::abs(area);
        // The edges whose value does not grow along a row (sg ey >= 0).
        f.right[k] = f.sg[k] * f.ey[k] >= 0.0;
      }
      const uint32_t code = faceCodes[box.face];
      for (int y = std::max(box.y0, yb0); y <= std::min(box.y1, yb1); ++y) {
        const double py = y + 0.5;
        double* const row = later ? nullptr : nearest.data() + size_t(y - yb0) * size_t(W);
        uint32_t* const first = entries.data() + size_t(y) * size_t(W);
        const auto take = [&](int x, double key) {
          if (later) {
            // What the nearest rule would consider (key < inf: not NaN, not inf). A pixel's
            // first face goes into entries, and into held with the second.
            if (key < INFINITY) {
              const uint32_t q = uint32_t(y - yb0) * uint32_t(span) + uint32_t(x - x0);
              uint8_t& n = faces[q];
              if (n == 0) {
                n = 1;
                first[x] = code;
                firstKey[q] = key;
                return;
              }
              if (n == 1) {
                held.push_back(Held{q, first[x], firstKey[q]});
                n = 2;
              }
              held.push_back(Held{q, code, key});
            }
          } else if (key < row[x]) {
            row[x] = key;
            first[x] = code;
          }
        };
#if PHOTIC_RASTER_VECTORS
        if (vectorRows) {
          const int chunks = rowRun8(f, py, box.x0, box.x1, rowKeys.data(), rowInside.data());
          for (int k = 0; k < chunks; ++k)
            for (unsigned m = rowInside[size_t(k)]; m; m &= m - 1) {
              const int j = 8 * k + __builtin_ctz(m);
              take(box.x0 + j, rowKeys[size_t(j)]);
            }
          continue;
        }
#endif
        for (int x = box.x0; x <= box.x1; ++x) {
          bool past = false;
          const double key = pixelKey(f, py, x + 0.5, past);
          if (past) break;
          if (!std::isnan(key)) take(x, key);
        }
      }
    }
    // No pixel of the band that more than one face holds: its entries are the pixels' one
    // face or as assigned, their counts 0.
    if (!later || held.empty()) return;
    // By pixel, stably (each pixel's in the band's order of faces), then each pixel's by key,
    // stably (ties in the scene's order): nearest first, the face the nearest rule keeps.
    std::stable_sort(held.begin(), held.end(),
                     [](const Held& a, const Held& c) { return a.pixel < c.pixel; });
    std::vector<uint32_t>& mine = bandLater[size_t(b)];
    mine.reserve(held.size());
    for (size_t a = 0, e = 0; a < held.size(); a = e) {
      for (e = a + 1; e < held.size() && held[e].pixel == held[a].pixel;) ++e;
      Held* const first = held.data() + a;
      const uint32_t n = uint32_t(e - a);
      for (uint32_t j = 1; j < n; ++j)  // insertion sort: a pixel has a few faces at most
        for (uint32_t k = j; k > 0 && first[k].key < first[k - 1].key; --k) std::swap(first[k], first[k - 1]);
      const uint32_t q = first[0].pixel;
      const size_t pixel =
          size_t(yb0 + int(q / uint32_t(span))) * size_t(W) + size_t(x0) + q % uint32_t(span);
      entries[pixel] = first[0].code;
      for (uint32_t j = 1; j < n; ++j) mine.push_back(first[j].code);
      out.laterStart[pixel] = n - 1;
    }
  });
  if (!later) return out;
  // The counts into starts: the bands' offsets in order, then each band's pixels.
  std::vector<size_t> bandStart(size_t(bands) + 1, 0);
  for (int b = 0; b < bands; ++b) bandStart[size_t(b) + 1] = bandStart[size_t(b)] + bandLater[size_t(b)].size();
  const size_t total = bandStart.back();
  // More than 32-bit starts can index: none kept (every re-entry asks Embree).
  out.laterKept = total < size_t(UINT32_MAX);
  if (total == 0 || !out.laterKept) {
    out.laterStart.clear();  // no pixel has a later face (or none kept)
    return out;
  }
  out.later.resize(total);
  out.laterStart.back() = uint32_t(total);
  tbb::parallel_for(0, bands, [&](int b) {
    const int yb0 = b * kBand, yb1 = std::min(H, yb0 + kBand);
    uint32_t at = uint32_t(bandStart[size_t(b)]);
    if (bandLater[size_t(b)].empty()) {  // every count 0: the band's start throughout
      std::fill(out.laterStart.begin() + std::ptrdiff_t(size_t(yb0) * size_t(W)),
                out.laterStart.begin() + std::ptrdiff_t(size_t(yb1) * size_t(W)), at);
      return;
    }
    for (size_t q = size_t(yb0) * size_t(W); q < size_t(yb1) * size_t(W); ++q) {
      const uint32_t count = out.laterStart[q];
      out.laterStart[q] = at;
      at += count;
    }
    std::copy(bandLater[size_t(b)].begin(), bandLater[size_t(b)].end(), out.later.begin() + std::ptrdiff_t(bandStart[size_t(b)]));
  });
  return out;
}

}  // namespace

EntryScene::EntryScene(const TetMesh& mesh) : EntryScene(mesh, mesh.boundaryFaces) {}

EntryScene::EntryScene(const TetMesh& mesh, std::vector<uint32_t> faces)
    : EntryScene(mesh.positions, mesh.tets.data(), 1, std::move(faces)) {}

EntryScene::EntryScene(const std::vector<glm::vec3>& positions, const glm::uvec4* tetVertices, size_t stride,
                       std::vector<uint32_t> faces)
    : impl_(new Impl) {
  Timer timer;
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device) throw Error("cannot create an Embree device");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);

  std::sort(faces.begin(), faces.end());  // query() finds the face to skip by binary search
  const size_t nf = faces.size();
  // Compact vertex buffer of the boundary vertices only.
  std::vector<uint32_t> remap(positions.size(), kBoundary);
  std::vector<uint32_t> used;
  impl_->faceCodes = std::move(faces);
  impl_->normals.resize(nf);
  std::vector<uint32_t> indices(3 * nf);
  for (size_t f = 0; f < nf; ++f) {
    uint32_t code = impl_->faceCodes[f];
    const glm::uvec4& q = tetVertices[stride * codeTet(code)];
    const auto& fv = kFaceVertices[codeFace(code)];
    for (int k = 0; k < 3; ++k) {
      uint32_t v = q[fv[k]];
      if (remap[v] == kBoundary) {
        remap[v] = static_cast<uint32_t>(used.size());
        used.push_back(v);
      }
      indices[3 * f + k] = remap[v];
    }
    glm::vec3 a = positions[q[fv[0]]], b = positions[q[fv[1]]], c = positions[q[fv[2]]];
    impl_->normals[f] = glm::cross(b - a, c - a);
  }
  if (nf > 0) {  // an empty scene (nothing to walk) needs no geometry: every query misses
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), used.size()));
    for (size_t i = 0; i < used.size(); ++i) {
      vb[3 * i] = positions[used[i]].x;
      vb[3 * i + 1] = positions[used[i]].y;
      vb[3 * i + 2] = positions[used[i]].z;
    }
    auto* ib = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nf));
    std::copy(indices.begin(), indices.end(), ib);
    impl_->vertices = vb;
    impl_->indices = ib;
    impl_->vertexCount = used.size();
    impl_->faceCount = nf;
    rtcSetGeometryIntersectFilterFunction(geom, entryFilter);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl_->scene);
  if (RTCError err = rtcGetDeviceError(impl_->device); err != RTC_ERROR_NONE)
    throw Error("Embree failed to build the entry scene (error " + std::to_string(int(err)) + ")");
  bytes_ = used.size() * 12 + nf * (12 + 4 + 12) + nf * 64;  // buffers, normals, codes, and a BVH estimate
  buildSeconds_ = timer.seconds();
}

EntryScene::~EntryScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->device) rtcReleaseDevice(impl_->device);
  delete impl_;
}

EntryScene::Coverage EntryScene::coverage(const Camera& camera, int shift, bool entries, bool later,
                                          bool vectorRows) const {
  Coverage c;
  c.shift = std::clamp(shift, 0, 8);
  const int W = camera.width(), H = camera.height(), block = 1 << c.shift;
  c.columns = (W + block - 1) >> c.shift;
  c.depth.assign(size_t(c.columns) * size_t((H + block - 1) >> c.shift), -INFINITY);
  const bool perspective = camera.projection() == Projection::Perspective;
  std::vector<glm::vec3> projected(impl_->vertexCount);
  std::vector<glm::dvec3> exact(entries ? impl_->vertexCount : 0);  // the raster's, in double
  for (size_t i = 0; i < impl_->vertexCount; ++i) {
    const float* v = impl_->vertices + 3 * i;
    const glm::dvec3 q = camera.project(glm::dvec3(v[0], v[1], v[2]));
    // A vertex at or behind the eye's plane: its face's image is no bounded box. Every ray
    // queries; so also where the projection is not finite.
    if ((perspective && !(q.z > 1e-6)) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
      return Coverage{};
    projected[i] = glm::vec3(q);
    if (entries) exact[i] = q;
  }
  std::vector<RasterBox> boxes;  // the raster's faces
  const glm::dvec3 eye = camera.eye(), forward = camera.forward();
  for (size_t f = 0; f < impl_->faceCount; ++f) {
    const uint32_t* t = impl_->indices + 3 * f;
    // Only faces a ray from the eye can enter by (its outward normal against the ray): for a
    // perspective camera those whose plane has the eye on its outer side, whatever the
    // pixel; for an orthographic one those facing the view direction. Nearly edge-on ones
    // count too (the filter decides them in float).
    const glm::dvec3 n(impl_->normals[f]);
    const float* v0 = impl_->vertices + 3 * size_t(t[0]);
    const glm::dvec3 toEye = perspective ? eye - glm::dvec3(v0[0], v0[1], v0[2]) : -forward;
    const double facing = glm::dot(n, toEye);
    if (facing < -1e-4 * glm::length(n) * glm::length(toEye)) continue;
    const glm::vec3 a = projected[t[0]], b = projected[t[1]], d = projected[t[2]];
    const glm::vec2 lo = glm::vec2(glm::min(glm::min(a, b), d)) - 1.0f, hi = glm::vec2(glm::max(glm::max(a, b), d)) + 1.0f;
    const float far = std::max({a.z, b.z, d.z});
    // The pixels whose centres (x + 0.5, y + 0.5) lie in [lo, hi], by blocks.
    const int px0 = int(std::ceil(std::max(lo.x - 0.5f, 0.0f))), px1 = int(std::floor(std::min(hi.x - 0.5f, float(W - 1))));
    const int py0 = int(std::ceil(std::max(lo.y - 0.5f, 0.0f))), py1 = int(std::floor(std::min(hi.y - 0.5f, float(H - 1))));
    if (px0 > px1 || py0 > py1) continue;  // no pixel centre inside (or off the image)
    for (int by = py0 >> c.shift; by <= py1 >> c.shift; ++by)
      for (int bx = px0 >> c.shift; bx <= px1 >> c.shift; ++bx) {
        float& depth = c.depth[size_t(by) * size_t(c.columns) + size_t(bx)];
        depth = std::max(depth, far);
      }
    // The raster takes the faces a ray enters by for certain (the eye strictly outside).
    if (entries && facing > 0.0) {
      const glm::dvec3 &A = exact[t[0]], &B = exact[t[1]], &C = exact[t[2]];
      const double xlo = std::min({A.x, B.x, C.x}) - 0.5, xhi = std::max({A.x, B.x, C.x}) - 0.5;
      const double ylo = std::min({A.y, B.y, C.y}) - 0.5, yhi = std::max({A.y, B.y, C.y}) - 0.5;
      // Clamped to the image before the conversion to int.
      const auto first = [](double lo, int n) { return int(std::ceil(std::clamp(lo, 0.0, double(n)))); };
      const auto last = [](double hi, int n) { return int(std::floor(std::clamp(hi, -1.0, double(n - 1)))); };
      const RasterBox box{uint32_t(f), first(xlo, W), last(xhi, W), first(ylo, H), last(yhi, H)};
      if (box.x0 <= box.x1 && box.y0 <= box.y1) boxes.push_back(box);
    }
  }
  if (entries) {
    c.width = W;
    Raster r =
        rasterise(W, H, perspective, exact, impl_->indices, impl_->faceCodes, boxes, later, vectorRows);
    c.entries = std::move(r.entries);
    c.laterStart = std::move(r.laterStart);
    c.later = std::move(r.later);
    c.laterKept = r.laterKept;
  }
  return c;
}

bool EntryScene::next(const glm::vec3& origin, const glm::vec3& direction, float tNear, uint32_t skipFace,
                      EntryHit& hit) const {
  return query(origin, direction, tNear, skipFace, true, hit);
}

bool EntryScene::nextExit(const glm::vec3& origin, const glm::vec3& direction, float tNear, uint32_t skipFace,
                          EntryHit& hit) const {
  return query(origin, direction, tNear, skipFace, false, hit);
}

bool EntryScene::query(const glm::vec3& origin, const glm::vec3& direction, float tNear, uint32_t skipFace,
                       bool entries, EntryHit& hit) const {
  EntryContext ctx;
  rtcInitIntersectContext(&ctx.context);
  ctx.normals = impl_->normals.data();
  ctx.skipPrim = 0xFFFFFFFFu;
  ctx.sign = entries ? 1.0f : -1.0f;
  if (skipFace != kBoundary) {
    auto it = std::lower_bound(impl_->faceCodes.begin(), impl_->faceCodes.end(), skipFace);
    if (it != impl_->faceCodes.end() && *it == skipFace) ctx.skipPrim = static_cast<uint32_t>(it - impl_->faceCodes.begin());
  }
  RTCRayHit rh;
  rh.ray.org_x = origin.x;
  rh.ray.org_y = origin.y;
  rh.ray.org_z = origin.z;
  rh.ray.dir_x = direction.x;
  rh.ray.dir_y = direction.y;
  rh.ray.dir_z = direction.z;
  rh.ray.tnear = tNear;
  rh.ray.tfar = INFINITY;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx.context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.faceCode = impl_->faceCodes[rh.hit.primID];
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return true;
}

}  // namespace photic
