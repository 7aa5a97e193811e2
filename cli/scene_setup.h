#pragma once
// What `photic render`, `bench` and `sweep` share: the scene and its command-line options,
// the scene with the command line's overrides, a scene prepared for rendering (mesh,
// gradients, pre-integration table, Embree scene, camera, settings) with the time of each
// stage, and the report of rays stopped by the step cap.
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "core/scene.h"
#include "mesh/tet_mesh.h"
#include "render/renderer.h"

namespace photic::cli {

// --size WxH as the two overrides image.width and image.height (InputError if malformed).
void appendSizeOverrides(const std::string& size, std::vector<std::string>& overrides);

// The options every rendering command takes: the scene file, --set, --size, --threads.
struct SceneArgs {
  std::string scene, size;
  std::vector<std::string> sets;
  int threads = 0;  // 0: all cores
  // --set in order, then --size as image.width / image.height.
  std::vector<std::string> overrides() const;
  // Caps TBB's threads at --threads while the returned object lives (null: no cap).
  std::unique_ptr<tbb::global_control> limitThreads() const;
};
// Registers the scene positional and --set, --size, --threads; setHelp says what --set reaches.
void addSceneOptions(CLI::App* cmd, SceneArgs& args, const std::string& setHelp);

// Rays stopped by the step cap are a bug: one line on stderr naming the first pixel and tet
// (and `where`, e.g. "frame 3", if not empty) and exit code 1. Nothing when there were none.
void reportStepCap(const RenderStats& stats, const std::string& where);

struct StageSeconds {
  double load = 0, gradients = 0, table = 0, embree = 0;
  double region = 0;  // the walked part for the scene's TF and isovalues (Renderer::walkRegion)
  double firstRay = 0;  // from opening the mesh to the renderer being ready for the first ray
};

// The parts of a scene that take time to set up. Not movable: the renderer keeps references.
struct PreparedScene {
  TetMesh mesh;
  int field = 0;
  FieldGradients gradients;
  std::unique_ptr<PreIntegrator> pre;
  std::unique_ptr<Renderer> renderer;
  StageSeconds times;
  std::string tableKey;  // the transfer function and table size the table was built for
  PreparedScene() = default;
  PreparedScene(const PreparedScene&) = delete;
  PreparedScene& operator=(const PreparedScene&) = delete;

  // Bytes resident per tet while rendering: the arrays of the mesh, the gradients and the
  // renderer as allocated, and Embree's buffers with an estimate of its BVH.
  double bytesPerTet() const;
};

std::unique_ptr<PreparedScene> prepareScene(const SceneDesc& scene);
// Rebuilds the pre-integration table in place (the renderer keeps a reference to it) when
// the scene's transfer function or render.table_size differ from the table's; true if it did.
bool refreshTable(PreparedScene& prepared, const SceneDesc& scene);
// What the table depends on: the transfer function and render.table_size (PreparedScene::tableKey).
std::string tableKey(const SceneDesc& scene);

// The frame's camera and settings for a scene on a prepared mesh.
Camera sceneCamera(const SceneDesc& scene, const TetMesh& mesh);
// The frame's settings; an output with layers (.exr) gets them (RenderSettings::hitLayers)
// and the line strengths in full, the others the colour only.
RenderSettings frameSettings(const SceneDesc& scene, const TetMesh& mesh, const std::string& output);

}  // namespace photic::cli
