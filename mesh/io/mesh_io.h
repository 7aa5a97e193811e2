#pragma once
// Entry points of mesh/io: one reader (and where it exists one writer) per format, and
// readMesh(), which picks the format by content, then by extension.
//
// Every reader returns a RawMesh in the data's own coordinates and throws InputError
// naming the file, the line (or byte offset) and what was expected on malformed input.
// A reader never allocates more than the file could hold (counts are checked against
// the bytes left before any resize).
#include <string>

#include "mesh/raw_mesh.h"

namespace photic {

enum class MeshFormat { Unknown, VtkLegacy, Vtu, Gmsh, TetGen, Off, Plot3d, PhoticBinary };

struct ReadOptions {
  // PLOT3D: the solution (q) file to pair with the grid file. Empty: the reader looks for
  // the grid name with "xyz" replaced by "q" (bluntfinxyz.bin -> bluntfinq.bin).
  std::string plot3dSolution;
};

const char* formatName(MeshFormat format);
// By the first bytes of the file, then by its extension; Unknown when neither tells.
MeshFormat detectFormat(const std::string& path);

RawMesh readMesh(const std::string& path, const ReadOptions& options = {});

// One per format (mesh/io/<format>.cpp).
RawMesh readVtkLegacy(const std::string& path);
RawMesh readVtu(const std::string& path);
RawMesh readGmsh(const std::string& path);
// path: the .node or the .ele file, or their common stem.
RawMesh readTetGen(const std::string& path);
RawMesh readOff(const std::string& path);
RawMesh readPlot3d(const std::string& gridPath, const std::string& solutionPath);

enum class VtuEncoding { Ascii, Base64, Appended, Zlib };
void writeVtu(const RawMesh& mesh, const std::string& path, VtuEncoding encoding = VtuEncoding::Appended);
void writeOff(const RawMesh& mesh, const std::string& path, const std::string& fieldName = "");

}  // namespace photic
