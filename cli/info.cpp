// photic info MESH: counts, bounds, fields, validation, quality, memory and stage times.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/timer.h"
#include "mesh/boundary.h"
#include "mesh/load.h"

namespace photic::cli {

namespace {

struct InfoArgs {
  std::string mesh, field, solution;
  bool json = false;
};

std::string thousands(uint64_t v) {
  const std::string digits = std::to_string(v);
  std::string out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out.push_back(',');
    out.push_back(digits[i]);
  }
  return out;
}

void runInfo(const InfoArgs& args) {
  ReadOptions options;
  options.plot3dSolution = args.solution;
  TetMesh mesh = loadMesh(args.mesh, options);
  int field = mesh.fields.empty() && args.field.empty() ? -1 : mesh.fieldIndex(args.field);
  Timer timer;
  FieldGradients grads;
  if (field >= 0) grads = computeGradients(mesh, field);
  mesh.times.gradients = timer.seconds();
  MemoryFootprint mem = renderFootprint(mesh);
  QualityRange quality = tetQuality(mesh);
  BoundaryTopology topo = analyzeBoundary(mesh);
  const ValidationReport& r = mesh.report;
  MeshFormat format = detectFormat(args.mesh);

  if (args.json) {
    nlohmann::json j;
    j["mesh"] = args.mesh;
    j["format"] = formatName(format);
    j["vertices"] = mesh.vertexCount();
    j["tets"] = mesh.tetCount();
    j["boundary_faces"] = mesh.boundaryFaces.size();
    j["boundary_components"] = mesh.boundaryComponents;
    j["boundary_closed"] = topo.closed();
    j["boundary_euler"] = topo.euler();
    j["boundary_manifold"] = topo.manifold();
    j["boundary_nonmanifold_edges"] = topo.nonManifoldEdges;
    j["bounds"] = {{"min", {mesh.dataMin.x, mesh.dataMin.y, mesh.dataMin.z}},
                   {"max", {mesh.dataMax.x, mesh.dataMax.y, mesh.dataMax.z}}};
    j["fields"] = nlohmann::json::array();
    for (const Field& f : mesh.fields) j["fields"].push_back({{"name", f.name}, {"min", f.minValue}, {"max", f.maxValue}});
    j["active_field"] = field >= 0 ? mesh.fields[static_cast<size_t>(field)].name : "";
    j["validation"] = {{"input_vertices", r.inputVertices},   {"input_tets", r.inputTets},
                       {"flipped_tets", r.flippedTets},        {"zero_volume_tets", r.zeroVolumeTets},
                       {"repeated_index_tets", r.repeatedIndexTets}, {"duplicate_tets", r.duplicateTets},
                       {"unused_vertices", r.unusedVertices},  {"near_degenerate_tets", r.nearDegenerateTets},
                       {"same_side_face_pairs", r.sameSideFacePairs}, {"notes", r.notes}};
    j["quality"] = {{"min", quality.min}, {"median", quality.median}, {"max", quality.max}, {"slivers", quality.slivers}};
    j["bytes_per_tet"] = mem.bytesPerTet;
    j["resident_bytes"] = mem.totalBytes;
    j["times"] = {{"parse", mesh.times.parse},       {"validate", mesh.times.validate},
                  {"adjacency", mesh.times.adjacency}, {"geometry", mesh.times.geometry},
                  {"gradients", mesh.times.gradients}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("mesh        %s (%s)\n", args.mesh.c_str(), formatName(format));
  std::printf("vertices    %s\n", thousands(mesh.vertexCount()).c_str());
  std::printf("tets        %s\n", thousands(mesh.tetCount()).c_str());
  std::printf("boundary    %s faces in %u component%s, %s, Euler characteristic %lld\n",
              thousands(mesh.boundaryFaces.size()).c_str(), mesh.boundaryComponents,
              mesh.boundaryComponents == 1 ? "" : "s",
              topo.manifold() ? "closed 2-manifold"
              : topo.closed() ? "closed (watertight)"
                              : ("not closed: " + thousands(topo.borderEdges) + " open border edges").c_str(),
              static_cast<long long>(topo.euler()));
  if (topo.closed() && !topo.manifold())
    std::printf("            %s edges where sheets of the boundary touch (in 4 or more boundary faces)\n",
                thousands(topo.nonManifoldEdges).c_str());
  std::printf("bounds      x [%.6g, %.6g]  y [%.6g, %.6g]  z [%.6g, %.6g]\n", mesh.dataMin.x, mesh.dataMax.x,
              mesh.dataMin.y, mesh.dataMax.y, mesh.dataMin.z, mesh.dataMax.z);
  if (mesh.fields.empty()) std::printf("fields      none\n");
  for (size_t i = 0; i < mesh.fields.size(); ++i)
    std::printf("%s%s%-14s [%.6g, %.6g]%s\n", i == 0 ? "fields      " : "            ", "",
                mesh.fields[i].name.c_str(), mesh.fields[i].minValue, mesh.fields[i].maxValue,
                static_cast<int>(i) == field ? "  (active)" : "");
  std::printf("validation  %s tets flipped to positive orientation\n", thousands(r.flippedTets).c_str());
  std::printf("            %s zero-volume tets (kept for connectivity, no gradient weight)\n",
              thousands(r.zeroVolumeTets).c_str());
  std::printf("            %s near-degenerate tets (6V/lmax^3 < 1e-6)\n", thousands(r.nearDegenerateTets).c_str());
  std::printf("            %s tets with a repeated vertex dropped, %s duplicate tets dropped\n",
              thousands(r.repeatedIndexTets).c_str(), thousands(r.duplicateTets).c_str());
  std::printf("            %s unused vertices, %s overlapping face pairs\n", thousands(r.unusedVertices).c_str(),
              thousands(r.sameSideFacePairs).c_str());
  for (const std::string& note : r.notes) std::printf("            reader: %s\n", note.c_str());
  std::printf("quality     insphere radius / longest edge: min %.3g, median %.3g, max %.3g (regular tet 0.204)\n",
              quality.min, quality.median, quality.max);
  std::printf("            %s slivers (quality < %g)\n", thousands(quality.slivers).c_str(), kSliverQuality);
  std::printf("memory      %.1f bytes per tet resident for rendering (%.1f MB)\n", mem.bytesPerTet,
              double(mem.totalBytes) / 1e6);
  std::printf("times       parse %.3f s, validate %.3f s, adjacency %.3f s, geometry %.3f s, gradients %.3f s\n",
              mesh.times.parse, mesh.times.validate, mesh.times.adjacency, mesh.times.geometry,
              mesh.times.gradients);
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Load a mesh, validate it and report what it holds");
  cmd->add_option("mesh", args->mesh, "Mesh file (VTK, VTU, Gmsh, TetGen, OFF, PLOT3D grid, .ptm)")->required();
  cmd->add_option("--field", args->field, "Field to compute gradients for (default: the first)");
  cmd->add_option("--solution", args->solution, "PLOT3D solution (q) file paired with the grid file");
  cmd->add_flag("--json", args->json, "Print the report as JSON");
  cmd->callback([args] { runInfo(*args); });
}

}  // namespace photic::cli
