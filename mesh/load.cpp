#include "mesh/load.h"

#include "core/error.h"
#include "core/timer.h"
#include "mesh/build/analytic_fields.h"
#include "mesh/build/grid.h"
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
  if (!desc.grid) {
    if (desc.file.empty()) throw InputError("the scene names no mesh: set mesh.file or mesh.grid");
    ReadOptions options;
    options.plot3dSolution = desc.solution;
    return loadMesh(desc.file, options);
  }
  const GridBuildDesc& g = *desc.grid;
  Timer timer;
  GridSpec spec;
  spec.points = {uint32_t(g.points.x), uint32_t(g.points.y), uint32_t(g.points.z)};
  spec.lo = g.lo;
  spec.hi = g.hi;
  spec.split = g.split == "five" ? GridSplit::Five : GridSplit::Six;
  std::vector<std::pair<std::string, ScalarFunction>> fields;
  for (const std::string& name : g.fields) fields.emplace_back(name, analyticField(name, uint64_t(g.seed)));
  RawMesh raw = buildGrid(spec, fields);
  double build = timer.seconds();
  TetMesh mesh = TetMesh::build(std::move(raw));
  mesh.times.parse = build;
  return mesh;
}

}  // namespace photic
