// photic convert IN -o OUT: any readable mesh to .vtu, .off or the binary .ptm.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/error.h"
#include "core/timer.h"
#include "mesh/io/photic_binary.h"
#include "mesh/load.h"

namespace photic::cli {

namespace {

struct ConvertArgs {
  std::string input, output, field, solution, encoding = "appended";
  bool quiet = false;
};

void runConvert(const ConvertArgs& args) {
  ReadOptions options;
  options.plot3dSolution = args.solution;
  VtuEncoding encoding = parseVtuEncoding(args.encoding);
  checkMeshOutput(args.output);
  Timer timer;
  TetMesh mesh = loadMesh(args.input, options);
  double load = timer.seconds();
  timer.reset();
  writeMeshOutput(mesh, mesh.toRaw(), args.output, encoding, args.field);
  if (!args.quiet)
    std::printf("wrote %s: %zu vertices, %zu tets, %zu fields (load %.3f s, write %.3f s)\n", args.output.c_str(),
                mesh.vertexCount(), mesh.tetCount(), mesh.fields.size(), load, timer.seconds());
}

}  // namespace

VtuEncoding parseVtuEncoding(const std::string& name) {
  if (name == "ascii") return VtuEncoding::Ascii;
  if (name == "base64") return VtuEncoding::Base64;
  if (name == "zlib") return VtuEncoding::Zlib;
  if (name == "appended") return VtuEncoding::Appended;
  throw InputError("--encoding: expected ascii, base64, appended or zlib, found '" + name + "'");
}

void checkMeshOutput(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".vtu" && ext != ".off" && ext != ".ptm")
    throw InputError(path + ": unknown output extension '" + ext + "' (expected .vtu, .off or .ptm)");
}

void writeMeshOutput(const TetMesh& mesh, const RawMesh& raw, const std::string& path, VtuEncoding encoding,
                     const std::string& offField) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".ptm") writePhoticBinary(mesh, path);
  else if (ext == ".vtu") writeVtu(raw, path, encoding);
  else writeOff(raw, path, offField.empty() ? "" : mesh.fields[size_t(mesh.fieldIndex(offField))].name);
}

void addConvertCommand(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand("convert", "Convert a mesh to .vtu, .off or the binary .ptm (validated, with adjacency)");
  cmd->add_option("input", args->input, "Mesh file to read")->required();
  cmd->add_option("-o,--output", args->output, "Output file: .vtu, .off or .ptm")->required();
  cmd->add_option("--field", args->field, "OFF output: the field to write (default: the first)");
  cmd->add_option("--solution", args->solution, "PLOT3D solution (q) file paired with the grid file");
  cmd->add_option("--encoding", args->encoding, "VTU data encoding: ascii, base64, appended (raw) or zlib");
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  cmd->callback([args] { runConvert(*args); });
}

}  // namespace photic::cli
