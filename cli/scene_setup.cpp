#include "cli/scene_setup.h"

#include <tbb/task_group.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/huge_pages.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/scene_camera.h"
#include "core/timer.h"
#include "mesh/load.h"

namespace photic::cli {

void appendSizeOverrides(const std::string& size, std::vector<std::string>& overrides) {
  if (size.empty()) return;
  int w = 0, h = 0;
  char extra = 0;
  if (std::sscanf(size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w < 1 || h < 1)
    throw InputError("--size: expected WxH (e.g. 1024x768), found '" + size + "'");
  overrides.push_back("image.width=" + std::to_string(w));
  overrides.push_back("image.height=" + std::to_string(h));
}

std::vector<std::string> SceneArgs::overrides() const {
  std::vector<std::string> out = sets;
  appendSizeOverrides(size, out);
  return out;
}

std::unique_ptr<tbb::global_control> SceneArgs::limitThreads() const {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
}

void addSceneOptions(CLI::App* cmd, SceneArgs& args, const std::string& setHelp) {
  cmd->add_option("scene", args.scene, "Scene file (JSON, see docs/scene.md)")->required();
  cmd->add_option("--set", args.sets, "Override a scene key" + (setHelp.empty() ? "" : " " + setHelp) + ": --set camera.fov=40 (repeatable)");
  cmd->add_option("--size", args.size, "Image size WxH (same as image.width / image.height)");
  cmd->add_option("--threads", args.threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
}

void reportStepCap(const RenderStats& stats, const std::string& where) {
  if (!stats.stepCapRays) return;
  std::fprintf(stderr,
               "photic: internal error: %llu rays hit the step cap; first%s%s at pixel %d,%d in tet %u "
               "(replay with photic render --pixel %d,%d)\n",
               (unsigned long long)stats.stepCapRays, where.empty() ? "" : " in ", where.c_str(), stats.firstStepCapX,
               stats.firstStepCapY, stats.firstStepCapTet, stats.firstStepCapX, stats.firstStepCapY);
  setExitCode(1);
}

namespace {
template <class T>
double arrayBytes(const std::vector<T>& v) {
  return double(v.capacity()) * sizeof(T);
}
}  // namespace

double PreparedScene::bytesPerTet() const {
  const double tets = double(mesh.tetCount());
  if (tets == 0) return 0.0;
  double bytes = arrayBytes(mesh.positions) + arrayBytes(mesh.tets) + arrayBytes(mesh.neighbors) +
                 arrayBytes(mesh.boundaryFaces) + arrayBytes(mesh.barycentric) + arrayBytes(mesh.insphere) +
                 arrayBytes(gradients.tetGradient) + arrayBytes(gradients.vertexGradient);
  for (const Field& f : mesh.fields) bytes += arrayBytes(f.values);
  bytes += double(renderer->ownBytes()) + double(renderer->entryScene().bytes());
  return bytes / tets;
}

std::string tableKey(const SceneDesc& scene) {
  const nlohmann::json j = nlohmann::json::parse(sceneToJson(scene));
  return j["transfer_function"].dump() + " " + std::to_string(scene.render.tableSize);
}

namespace {

std::unique_ptr<PreIntegrator> makeTable(const SceneDesc& scene, const PreparedScene& p) {
  const Field& f = p.mesh.fields[size_t(p.field)];
  return std::make_unique<PreIntegrator>(makeTransferFunction(scene.transferFunction, f.minValue, f.maxValue),
                                         scene.render.tableSize);
}

}  // namespace

bool refreshTable(PreparedScene& prepared, const SceneDesc& scene) {
  std::string key = tableKey(scene);
  if (key == prepared.tableKey) return false;
  *prepared.pre = std::move(*makeTable(scene, prepared));
  prepared.tableKey = std::move(key);
  return true;
}

std::unique_ptr<PreparedScene> prepareScene(const SceneDesc& scene) {
  keepFreedBlocks(false);
  auto p = std::make_unique<PreparedScene>();
  Timer all, stage;
  // The Psi table while the mesh loads, whose parser leaves the other cores idle for most of
  // its time (docs/performance.md item 38): at the default size a copy of the build's table
  // (item 45), at another size computed (35 ms of CPU at 512, whatever the mesh); makeTable
  // below finds it made. A size the PreIntegrator rejects is left to it, for its error.
  // Should the load throw, ~task_group waits for the task as the stack unwinds (psi, declared
  // first, outlives it) and the load's error is the one reported.
  std::shared_ptr<const std::vector<float>> psi;
  tbb::task_group psiTask;
  if (scene.render.tableSize >= 2)
    psiTask.run([&psi, n = scene.render.tableSize] { psi = PreIntegrator::psiTableOfSize(n); });
  p->mesh = loadMesh(scene.mesh);
  p->field = p->mesh.fieldIndex(scene.mesh.field);
  p->times.load = stage.seconds();
  stage.reset();
  p->gradients = computeGradients(p->mesh, p->field);
  p->times.gradients = stage.seconds();
  stage.reset();
  psiTask.wait();
  p->pre = makeTable(scene, *p);
  p->tableKey = tableKey(scene);
  p->times.table = stage.seconds();
  stage.reset();
  p->renderer = std::make_unique<Renderer>(p->mesh, p->gradients, p->field, *p->pre);
  p->times.embree = stage.seconds();
  stage.reset();
  // Empty-space skipping's region for the scene as given: built here rather than in the first
  // frame, like the table (frames with another TF or isovalues build their own).
  p->renderer->walkRegion(makeRenderSettings(scene, p->mesh.normalization));
  p->times.region = stage.seconds();
  // What rendering no longer reads: the mesh's tets and neighbours (the renderer's walk records
  // hold both; 32 bytes per tet), the per-tet gradients (12; the vertex gradients are made) and
  // the vertex gradients (12 bytes per vertex; the line test's vertex records hold a copy, which
  // the isosurface normals read too). The barycentric matrices and insphere radii (40 bytes per
  // tet) stay: the photic extremum line test locates points and sizes its stencils with them.
  p->mesh.releaseTopology();
  std::vector<glm::vec3>().swap(p->gradients.tetGradient);
  std::vector<glm::vec3>().swap(p->gradients.vertexGradient);
  // What loading and these releases freed: back to the system when it is much (glibc keeps
  // freed heap pages resident otherwise), kept for the frames when it is a few MB.
  releaseFreedHeap();
  // From here big blocks freed are kept for the frames' layers (cli/huge_pages.h).
  keepFreedBlocks(true);
  p->times.firstRay = all.seconds();
  return p;
}

Camera sceneCamera(const SceneDesc& scene, const TetMesh& mesh) {
  return makeCamera(scene.camera, scene.image, mesh.dataMin, mesh.dataMax, mesh.normalization.center,
                    mesh.normalization.scale);
}

RenderSettings frameSettings(const SceneDesc& scene, const TetMesh& mesh, const std::string& output) {
  RenderSettings settings = makeRenderSettings(scene, mesh.normalization);
  // An EXR carries the hit and strength layers: compute the strength in full where a line is
  // ruled out early. Other formats store the colour only.
  const bool exr = lowerExtension(output) == ".exr";
  if (exr)
    for (IsoSpec& iso : settings.isosurfaces) iso.pel.exactStrength = true;
  settings.hitLayers = exr;
  return settings;
}

}  // namespace photic::cli
