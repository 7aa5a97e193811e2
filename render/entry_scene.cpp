#include "render/entry_scene.h"

#include <embree3/rtcore.h>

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

EntryScene::Coverage EntryScene::coverage(const Camera& camera, int shift) const {
  Coverage c;
  c.shift = std::clamp(shift, 0, 8);
  const int W = camera.width(), H = camera.height(), block = 1 << c.shift;
  c.columns = (W + block - 1) >> c.shift;
  c.depth.assign(size_t(c.columns) * size_t((H + block - 1) >> c.shift), -INFINITY);
  const bool perspective = camera.projection() == Projection::Perspective;
  std::vector<glm::vec3> projected(impl_->vertexCount);
  for (size_t i = 0; i < impl_->vertexCount; ++i) {
    const float* v = impl_->vertices + 3 * i;
    const glm::dvec3 q = camera.project(glm::dvec3(v[0], v[1], v[2]));
    // A vertex at or behind the eye's plane: its face's image is no bounded box. Every ray
    // queries; so also where the projection is not finite.
    if ((perspective && !(q.z > 1e-6)) || !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
      return Coverage{};
    projected[i] = glm::vec3(q);
  }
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
    if (glm::dot(n, toEye) < -1e-4 * glm::length(n) * glm::length(toEye)) continue;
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
