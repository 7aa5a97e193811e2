#include "mesh/load.h"

#include "core/timer.h"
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

}  // namespace photic
