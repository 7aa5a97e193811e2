#pragma once
// What the VTK readers (legacy .vtk and XML .vtu) share: binary values of VTK's types,
// VTK cell types turned into tets, point arrays turned into named fields, and the 5-tet
// split of structured grids.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/byte_reader.h"
#include "mesh/raw_mesh.h"

namespace photic {

// The numeric types of VTK arrays.
enum class VtkValueType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

constexpr int vtkValueBytes(VtkValueType t) {
  switch (t) {
    case VtkValueType::Int8:
    case VtkValueType::UInt8:
      return 1;
    case VtkValueType::Int16:
    case VtkValueType::UInt16:
      return 2;
    case VtkValueType::Int32:
    case VtkValueType::UInt32:
    case VtkValueType::Float32:
      return 4;
    default:
      return 8;
  }
}

constexpr bool isFloatType(VtkValueType t) {
  return t == VtkValueType::Float32 || t == VtkValueType::Float64;
}

// Reads n values stored as t from r (in r's byte order) into out[0..n), converted to U.
template <class U>
void readVtkValues(ByteReader& r, VtkValueType t, U* out, uint64_t n, const char* what) {
  switch (t) {
    case VtkValueType::Int8:
      r.readArray<int8_t>(out, n, what);
      break;
    case VtkValueType::UInt8:
      r.readArray<uint8_t>(out, n, what);
      break;
    case VtkValueType::Int16:
      r.readArray<int16_t>(out, n, what);
      break;
    case VtkValueType::UInt16:
      r.readArray<uint16_t>(out, n, what);
      break;
    case VtkValueType::Int32:
      r.readArray<int32_t>(out, n, what);
      break;
    case VtkValueType::UInt32:
      r.readArray<uint32_t>(out, n, what);
      break;
    case VtkValueType::Int64:
      r.readArray<int64_t>(out, n, what);
      break;
    case VtkValueType::UInt64:
      r.readArray<uint64_t>(out, n, what);
      break;
    case VtkValueType::Float32:
      r.readArray<float>(out, n, what);
      break;
    case VtkValueType::Float64:
      r.readArray<double>(out, n, what);
      break;
  }
}

// VTK's name of a cell type ("VTK_QUADRATIC_TETRA"), or "unknown".
const char* vtkCellTypeName(int type);

// Collects the cells of one file into mesh.tets (and mesh.tetLocation):
//   tetra (10) kept; hexahedron (12), voxel (11), wedge (13) and pyramid (14) split into
//   tets by splitCell (conforming); vertices, lines and surface cells (types 1-9 and
//   their quadratic and higher-order kin) ignored and counted; every other 3-D cell
//   (quadratic and higher-order volumes, prisms of 5 and 6 sides, polyhedra) refused.
class VtkCellCollector {
 public:
  // vertexCount: the number of points the cells may index (0-based).
  VtkCellCollector(RawMesh& mesh, uint64_t vertexCount) : mesh_(mesh), vertexCount_(vertexCount) {}

  // Adds one cell with its VTK type and node indices; location (line or byte, 0 if
  // unknown) goes to mesh.tetLocation for every tet it makes. Returns "" when the cell
  // is taken or ignored, else what is wrong ("has VTK type 24 (VTK_QUADRATIC_TETRA) ...").
  std::string add(int64_t type, const uint32_t* nodes, uint64_t nodeCount, uint64_t location);

  // Writes what was split and ignored into mesh.notes; refuses a file with no volume cell.
  void finish();

 private:
  RawMesh& mesh_;
  uint64_t vertexCount_;
  std::map<int, uint64_t> split_, ignored_;
  uint64_t splitTets_ = 0;
};

// Adds a point array of `components` values per vertex (values[v * components + c]) as
// fields: one component as `name`; several as name_X, name_Y, name_Z (name_0, name_1, ...
// beyond three) and name_Magnitude, as ParaView names them. A name already taken is
// skipped with a note.
void addVtkPointArray(RawMesh& mesh, const std::string& name, uint64_t components,
                      std::vector<double>&& values);

// Tets of an ni x nj x nk point grid (points numbered i + ni*(j + nj*k)), 5 per cell,
// with the alternating split of ../shared/datasets/README.md, so that faces conform and
// the result equals the derived .off files up to orientation. Appends to tets.
void appendStructuredGridTets(uint32_t ni, uint32_t nj, uint32_t nk, std::vector<uint32_t>& tets);

// Decodes VTK's %XX escapes in legacy names ("my%20field" -> "my field").
std::string decodeVtkName(std::string_view name);

}  // namespace photic
