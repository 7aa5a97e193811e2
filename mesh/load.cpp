#include "mesh/load.h"

#include "core/error.h"
#include "core/timer.h"
#include "mesh/build/builders.h"
#include "mesh/io/photic_binary.h"

namespace photic {

TetMesh loadMesh(const std::string& path, const ReadOptions& options) {
  if (detectFormat(path) == MeshFormat::PhoticBinary) return readPhoticBinary(path);
  Timer timer;
  RawMesh raw = readMesh(path, options);
  double parse = timer.seconds();
  TetMesh mesh = TetMesh::build(std::move(raw));
  mesh.times.parse = parse;
  return mesh;
}

TetMesh loadMesh(const MeshDesc& desc) {
  Timer timer;
  std::optional<RawMesh> raw = buildMesh(desc);
  if (!raw) {
    if (desc.file.empty()) throw InputError("the scene names no mesh: set mesh.file or a builder (mesh.grid, mesh.tetgen, mesh.implicit, mesh.points)");
    ReadOptions options;
    options.plot3dSolution = desc.solution;
    return loadMesh(desc.file, options);
  }
  double build = timer.seconds();
  TetMesh mesh = TetMesh::build(std::move(*raw));
  mesh.times.parse = build;
  return mesh;
}

}  // namespace photic
