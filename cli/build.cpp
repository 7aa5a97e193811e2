// photic build grid|tetgen|implicit|points ... -o mesh.{vtu,off,ptm}: builds a tet mesh
// with fields. The flags are the scene keys of mesh.grid, mesh.tetgen, mesh.implicit and
// mesh.points (docs/scene.md), checked by the same code, so a command line and a scene
// file build the same mesh.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "core/scene.h"
#include "core/timer.h"
#include "mesh/build/builders.h"

namespace photic::cli {

namespace {

struct BuildArgs {
  std::string kind, output, encoding = "appended", offField;
  bool quiet = false;
  nlohmann::json keys = nlohmann::json::object();  // the builder's scene keys given as flags
};

void runBuild(const BuildArgs& args) {
  VtuEncoding encoding = parseVtuEncoding(args.encoding);
  checkMeshOutput(args.output);
  nlohmann::json scene = {{"mesh", {{args.kind, args.keys}}}};
  SceneDesc desc = parseSceneText(scene.dump(), "photic build " + args.kind);
  Timer timer;
  RawMesh raw = *buildMesh(desc.mesh);
  double build = timer.seconds();
  timer.reset();
  TetMesh mesh = TetMesh::build(raw);
  double validate = timer.seconds();
  timer.reset();
  writeMeshOutput(mesh, raw, args.output, encoding, args.offField);
  double write = timer.seconds();
  if (args.quiet) return;
  const ValidationReport& r = mesh.report;
  QualityRange q = tetQuality(mesh);
  std::printf("built       %s: %zu vertices, %zu tets, %zu boundary faces\n", raw.source.c_str(), mesh.vertexCount(),
              mesh.tetCount(), mesh.boundaryFaces.size());
  for (const std::string& note : raw.notes) std::printf("            %s\n", note.c_str());
  for (const Field& f : mesh.fields)
    std::printf("field       %-16s [%.6g, %.6g]\n", f.name.c_str(), f.minValue, f.maxValue);
  std::printf("quality     insphere radius / longest edge: min %.3g, median %.3g, max %.3g (regular tet 0.204); "
              "%llu slivers (< %g)\n",
              q.min, q.median, q.max, static_cast<unsigned long long>(q.slivers), kSliverQuality);
  std::printf("validation  %llu flipped, %llu dropped, %llu zero-volume, %llu unused vertices\n",
              static_cast<unsigned long long>(r.flippedTets),
              static_cast<unsigned long long>(r.repeatedIndexTets + r.duplicateTets),
              static_cast<unsigned long long>(r.zeroVolumeTets), static_cast<unsigned long long>(r.unusedVertices));
  std::printf("times       build %.3f s, validate %.3f s, write %.3f s\n", build, validate, write);
  std::printf("wrote       %s\n", args.output.c_str());
}

// Flags that set a scene key only when given, so that the defaults stay those of core/scene.h.
template <class T>
CLI::Option* key(CLI::App* cmd, BuildArgs& args, const std::string& flag, const std::string& name, const std::string& help) {
  return cmd->add_option_function<T>(flag, [&args, name](const T& v) { args.keys[name] = v; }, help);
}
CLI::Option* vec3(CLI::App* cmd, BuildArgs& args, const std::string& flag, const std::string& name, const std::string& help) {
  return key<std::vector<double>>(cmd, args, flag, name, help + " (x,y,z)")->delimiter(',')->expected(3);
}

CLI::App* subcommand(CLI::App* build, const std::shared_ptr<BuildArgs>& args, const char* kind, const char* help) {
  CLI::App* cmd = build->add_subcommand(kind, help);
  cmd->add_option("-o,--output", args->output, "Output mesh: .vtu, .off or .ptm")->required();
  cmd->add_option("--encoding", args->encoding, "VTU data encoding: ascii, base64, appended (raw) or zlib");
  cmd->add_option("--off-field", args->offField, "OFF output: the field to write (default: the first)");
  cmd->add_flag("--quiet", args->quiet, "Print nothing on success");
  cmd->callback([args, kind] {
    args->kind = kind;
    runBuild(*args);
  });
  return cmd;
}

}  // namespace

void addBuildCommand(CLI::App& app) {
  auto args = std::make_shared<BuildArgs>();
  BuildArgs& a = *args;
  CLI::App* build = app.add_subcommand("build", "Build a tet mesh with fields: grid, tetgen, implicit or points");
  build->require_subcommand(1);

  CLI::App* grid = subcommand(build, args, "grid", "A regular grid split into tets, with analytic fields");
  key<std::vector<int>>(grid, a, "--points", "points", "Vertices along x,y,z (default 48,48,48)")->delimiter(',')->expected(3);
  vec3(grid, a, "--lo", "lo", "Box corner (default -1,-1,-1)");
  vec3(grid, a, "--hi", "hi", "Box corner (default 1,1,1)");
  key<std::string>(grid, a, "--split", "split", "six (one diagonal, the paper's torus case) or five (alternating parity)");
  key<std::vector<std::string>>(grid, a, "--field", "fields",
                                "Analytic field, repeatable: torus, sphere, bumpy_sphere, marschner_lobb, tangle, gaussians, ramp");
  key<int>(grid, a, "--seed", "seed", "Seed of gaussians");

  CLI::App* tetgen = subcommand(build, args, "tetgen", "TetGen's quality tet mesh of a closed triangle surface");
  key<std::string>(tetgen, a, "surface", "surface", "Closed triangle surface: .off, .ply, .stl or .obj")->required();
  key<double>(tetgen, a, "-q,--quality", "quality", "TetGen -q: circumradius / shortest edge bound, >= 1 (default 1.5; 0 = off)");
  key<double>(tetgen, a, "-a,--max-volume", "max_volume", "TetGen -a: largest tet volume (default 0 = no bound)");
  vec3(tetgen, a, "--refine-lo", "refine_lo", "Refinement box corner");
  vec3(tetgen, a, "--refine-hi", "refine_hi", "Refinement box corner");
  vec3(tetgen, a, "--refine-center", "refine_center", "Refinement sphere centre");
  key<double>(tetgen, a, "--refine-radius", "refine_radius", "Refinement sphere radius");
  key<double>(tetgen, a, "--refine-max-volume", "refine_max_volume", "Largest tet volume inside the refinement region");
  key<std::vector<std::string>>(tetgen, a, "--field", "fields",
                                "Vertex field, repeatable: signed_distance (default; negative inside) or an analytic field");
  key<int>(tetgen, a, "--seed", "seed", "Seed of gaussians");

  CLI::App* implicit = subcommand(build, args, "implicit", "CGAL Mesh_3's tet mesh of {f < level} for an analytic f");
  key<std::string>(implicit, a, "--function", "function", "Analytic function (default torus); also the vertex field");
  key<double>(implicit, a, "--level", "level", "The domain is f < level (default 0)");
  vec3(implicit, a, "--lo", "lo", "Box the domain is clipped to (default -1,-1,-1)");
  vec3(implicit, a, "--hi", "hi", "(default 1,1,1)");
  key<double>(implicit, a, "--facet-angle", "facet_angle", "Smallest facet angle, degrees, <= 30 (default 25)");
  key<double>(implicit, a, "--facet-size", "facet_size", "Facet size (default 0.05)");
  key<double>(implicit, a, "--facet-distance", "facet_distance", "Facet distance to the surface (default 0.004)");
  key<double>(implicit, a, "--cell-radius-edge", "cell_radius_edge", "Cell circumradius / shortest edge bound, >= 2 (default 3)");
  key<double>(implicit, a, "--cell-size", "cell_size", "Cell circumradius bound (default 0.08)");
  key<int>(implicit, a, "--seed", "seed", "Seed of CGAL's random generator (and of gaussians)");

  CLI::App* points = subcommand(build, args, "points", "CGAL's Delaunay tets of scattered samples (convex hull)");
  key<std::string>(points, a, "samples", "file", "Samples: .csv (x,y,z,value) or .ply with a scalar property")->required();
  key<std::string>(points, a, "--property", "property", "PLY: the scalar property (default: the first besides x, y, z)");
}

}  // namespace photic::cli
