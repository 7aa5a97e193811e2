#pragma once
// One function per subcommand (cli/<name>.cpp) registers it with the app; the work runs
// in the subcommand's callback, and errors propagate to main().
#include <CLI/CLI.hpp>
#include <string>

#include "mesh/io/mesh_io.h"
#include "mesh/tet_mesh.h"
#include <vector>

namespace photic::cli {

void addInfoCommand(CLI::App& app);
void addConvertCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addSweepCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addBuildCommand(CLI::App& app);

// Mesh output by extension, shared by convert and build (defined in convert.cpp).
VtuEncoding parseVtuEncoding(const std::string& name);
// InputError for an extension other than .vtu, .off, .ptm: checked before any work.
void checkMeshOutput(const std::string& path);
// .ptm from mesh; .vtu and .off from raw (the same mesh in data units, e.g. mesh.toRaw(), or
// a builder's double-precision output). offField: the OFF file's one field ("" = the first).
void writeMeshOutput(const TetMesh& mesh, const RawMesh& raw, const std::string& path, VtuEncoding encoding,
                     const std::string& offField);
void addExtractCommand(CLI::App& app);

// The exit code a subcommand asked for (0 unless set), e.g. `compare` missing a threshold.
int exitCode();
void setExitCode(int code);

}  // namespace photic::cli
