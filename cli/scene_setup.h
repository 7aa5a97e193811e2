#pragma once
// What `photic render` and `photic bench` share: the scene with the command line's overrides,
// and a scene prepared for rendering (mesh, gradients, pre-integration table, Embree scene,
// camera, settings), with the time of each stage.
#include <memory>
#include <string>
#include <vector>

#include "core/scene.h"
#include "mesh/tet_mesh.h"
#include "render/renderer.h"

namespace photic::cli {

// --size WxH as the two overrides image.width and image.height (InputError if malformed).
void appendSizeOverrides(const std::string& size, std::vector<std::string>& overrides);

struct StageSeconds {
  double load = 0, gradients = 0, table = 0, embree = 0;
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
// The frame's settings; an output with layers (.exr) gets the line strengths in full.
RenderSettings frameSettings(const SceneDesc& scene, const TetMesh& mesh, const std::string& output);

}  // namespace photic::cli
