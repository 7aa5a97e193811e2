#include "render/line_raster.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/image_compare.h"
#include "mesh/marching_tets.h"

namespace photic {

struct SurfaceOcclusion::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
};

SurfaceOcclusion::SurfaceOcclusion(const TriangleMesh& surface) : impl_(new Impl) {
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device) {
    delete impl_;
    throw Error("cannot create an Embree device");
  }
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), surface.vertexCount()));
  for (size_t i = 0; i < surface.vertexCount(); ++i)
    for (int c = 0; c < 3; ++c) vb[3 * i + size_t(c)] = float(surface.positions[i][c]);
  auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(uint32_t), surface.triangleCount()));
  for (size_t i = 0; i < surface.triangleCount(); ++i)
    for (int c = 0; c < 3; ++c) ib[3 * i + size_t(c)] = surface.triangles[i][c];
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
}

SurfaceOcclusion::~SurfaceOcclusion() {
  rtcReleaseScene(impl_->scene);
  rtcReleaseDevice(impl_->device);
  delete impl_;
}

bool SurfaceOcclusion::visible(const Camera& camera, const glm::dvec3& p, double depthTolerancePixels) const {
  const double depth = camera.project(p).z;
  glm::dvec3 origin = camera.eye(), dir = p - origin;
  if (camera.projection() == Projection::Orthographic) {
    dir = camera.forward() * depth;
    origin = p - dir;
  }
  const double dist = glm::length(dir);
  const double tfar = dist - depthTolerancePixels * camera.pixelSize(depth);
  if (!(dist > 0) || tfar <= 0) return true;
  dir /= dist;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray{};
  ray.org_x = float(origin.x), ray.org_y = float(origin.y), ray.org_z = float(origin.z);
  ray.dir_x = float(dir.x), ray.dir_y = float(dir.y), ray.dir_z = float(dir.z);
  ray.tnear = 0.0f;
  ray.tfar = float(tfar);
  ray.mask = 0xFFFFFFFFu;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar != -std::numeric_limits<float>::infinity();
}

namespace {

// Calls f(p, q) for the sample points of every segment of every line, q = camera.project(p),
// every half pixel in the image.
template <class F>
void forEachSample(const std::vector<Polyline>& lines, const Camera& camera, F&& f) {
  for (const Polyline& line : lines) {
    const size_t n = line.points.size();
    const size_t segs = line.closed ? n : (n ? n - 1 : 0);
    for (size_t k = 0; k < segs; ++k) {
      const glm::dvec3 a = line.points[k], b = line.points[(k + 1) % n];
      const glm::dvec3 qa = camera.project(a), qb = camera.project(b);
      const double len = std::hypot(qb.x - qa.x, qb.y - qa.y);
      const int steps = std::isfinite(len) ? std::max(1, int(std::ceil(len / 0.5))) : 1;
      for (int s = 0; s <= steps; ++s) {
        const glm::dvec3 p = a + (double(s) / steps) * (b - a);
        f(p, camera.project(p));
      }
    }
  }
}

bool inFront(const Camera& camera, const glm::dvec3& q) {
  return camera.projection() == Projection::Orthographic || q.z > 0;
}

}  // namespace

std::vector<uint8_t> rasterizeLines(const std::vector<Polyline>& lines, const Camera& camera,
                                    const SurfaceOcclusion* occlusion, const LineDrawOptions& options) {
  const int W = camera.width(), H = camera.height();
  std::vector<uint8_t> mask(size_t(W) * size_t(H), 0);
  forEachSample(lines, camera, [&](const glm::dvec3& p, const glm::dvec3& q) {
    if (!inFront(camera, q) || !(q.x >= 0 && q.x < W && q.y >= 0 && q.y < H)) return;
    uint8_t& m = mask[size_t(q.y) * size_t(W) + size_t(q.x)];
    if (!m && (!occlusion || occlusion->visible(camera, p, options.depthTolerance))) m = 1;
  });
  if (options.width > 1) {
    const std::vector<float> d = distanceTransform(mask, W, H);
    const double r = 0.5 * (options.width - 1) + 1e-6;
    for (size_t i = 0; i < mask.size(); ++i) mask[i] = d[i] <= r;
  }
  return mask;
}

std::string linesToSvg(const std::vector<Polyline>& lines, const Camera& camera, const SurfaceOcclusion* occlusion,
                       const LineDrawOptions& options) {
  const int W = camera.width(), H = camera.height();
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\">\n"
                "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
                "<g fill=\"none\" stroke=\"black\" stroke-width=\"%g\" stroke-linecap=\"round\" "
                "stroke-linejoin=\"round\">\n",
                W, H, W, H, options.width);
  std::string out = buf;
  std::string run;
  int runPoints = 0;
  auto flush = [&] {
    if (runPoints >= 2) out += "<polyline points=\"" + run + "\"/>\n";
    run.clear();
    runPoints = 0;
  };
  for (const Polyline& line : lines) {
    const size_t n = line.points.size();
    for (size_t k = 0; k < n + (line.closed ? 1 : 0); ++k) {
      const glm::dvec3& p = line.points[k % n];
      const glm::dvec3 q = camera.project(p);
      if (!inFront(camera, q) || (occlusion && !occlusion->visible(camera, p, options.depthTolerance))) {
        flush();
        continue;
      }
      std::snprintf(buf, sizeof buf, "%s%.2f,%.2f", runPoints ? " " : "", q.x, q.y);
      run += buf;
      ++runPoints;
    }
    flush();
  }
  out += "</g>\n</svg>\n";
  return out;
}

std::vector<uint8_t> objectSpaceLineImage(const TetMesh& mesh, int field, const FieldGradients& gradients, float iso,
                                          const Camera& camera, SurfacePelOptions options, const LineDrawOptions& draw) {
  const TriangleMesh unit = toUnitCube(marchingTets(mesh, field, gradients, iso), mesh.normalization);
  options.light = camera.eye();
  const SurfaceOcclusion occlusion(unit);
  return rasterizeLines(surfacePels(unit, options).lines, camera, &occlusion, draw);
}

}  // namespace photic
