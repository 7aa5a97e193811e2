#include "mesh/io/vtk_common.h"

#include <cmath>

#include "core/error.h"
#include "mesh/io/cell_split.h"

namespace photic {

namespace {

enum VtkType : int {
  kTetra = 10,
  kVoxel = 11,
  kHexahedron = 12,
  kWedge = 13,
  kPyramid = 14,
};

struct CellTypeInfo {
  int type;
  const char* name;
  bool lowerDimensional;  // 0-, 1- or 2-D: ignored, it has no volume to render
};

constexpr CellTypeInfo kCellTypes[] = {
    {0, "VTK_EMPTY_CELL", true},
    {1, "VTK_VERTEX", true},
    {2, "VTK_POLY_VERTEX", true},
    {3, "VTK_LINE", true},
    {4, "VTK_POLY_LINE", true},
    {5, "VTK_TRIANGLE", true},
    {6, "VTK_TRIANGLE_STRIP", true},
    {7, "VTK_POLYGON", true},
    {8, "VTK_PIXEL", true},
    {9, "VTK_QUAD", true},
    {10, "VTK_TETRA", false},
    {11, "VTK_VOXEL", false},
    {12, "VTK_HEXAHEDRON", false},
    {13, "VTK_WEDGE", false},
    {14, "VTK_PYRAMID", false},
    {15, "VTK_PENTAGONAL_PRISM", false},
    {16, "VTK_HEXAGONAL_PRISM", false},
    {21, "VTK_QUADRATIC_EDGE", true},
    {22, "VTK_QUADRATIC_TRIANGLE", true},
    {23, "VTK_QUADRATIC_QUAD", true},
    {24, "VTK_QUADRATIC_TETRA", false},
    {25, "VTK_QUADRATIC_HEXAHEDRON", false},
    {26, "VTK_QUADRATIC_WEDGE", false},
    {27, "VTK_QUADRATIC_PYRAMID", false},
    {28, "VTK_BIQUADRATIC_QUAD", true},
    {29, "VTK_TRIQUADRATIC_HEXAHEDRON", false},
    {30, "VTK_QUADRATIC_LINEAR_QUAD", true},
    {31, "VTK_QUADRATIC_LINEAR_WEDGE", false},
    {32, "VTK_BIQUADRATIC_QUADRATIC_WEDGE", false},
    {33, "VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON", false},
    {34, "VTK_BIQUADRATIC_TRIANGLE", true},
    {35, "VTK_CUBIC_LINE", true},
    {36, "VTK_QUADRATIC_POLYGON", true},
    {37, "VTK_TRIQUADRATIC_PYRAMID", false},
    {41, "VTK_CONVEX_POINT_SET", false},
    {42, "VTK_POLYHEDRON", false},
    {51, "VTK_PARAMETRIC_CURVE", true},
    {52, "VTK_PARAMETRIC_SURFACE", true},
    {53, "VTK_PARAMETRIC_TRI_SURFACE", true},
    {54, "VTK_PARAMETRIC_QUAD_SURFACE", true},
    {55, "VTK_PARAMETRIC_TETRA_REGION", false},
    {56, "VTK_PARAMETRIC_HEX_REGION", false},
    {60, "VTK_HIGHER_ORDER_EDGE", true},
    {61, "VTK_HIGHER_ORDER_TRIANGLE", true},
    {62, "VTK_HIGHER_ORDER_QUAD", true},
    {63, "VTK_HIGHER_ORDER_POLYGON", true},
    {64, "VTK_HIGHER_ORDER_TETRAHEDRON", false},
    {65, "VTK_HIGHER_ORDER_WEDGE", false},
    {66, "VTK_HIGHER_ORDER_PYRAMID", false},
    {67, "VTK_HIGHER_ORDER_HEXAHEDRON", false},
    {68, "VTK_LAGRANGE_CURVE", true},
    {69, "VTK_LAGRANGE_TRIANGLE", true},
    {70, "VTK_LAGRANGE_QUADRILATERAL", true},
    {71, "VTK_LAGRANGE_TETRAHEDRON", false},
    {72, "VTK_LAGRANGE_HEXAHEDRON", false},
    {73, "VTK_LAGRANGE_WEDGE", false},
    {74, "VTK_LAGRANGE_PYRAMID", false},
    {75, "VTK_BEZIER_CURVE", true},
    {76, "VTK_BEZIER_TRIANGLE", true},
    {77, "VTK_BEZIER_QUADRILATERAL", true},
    {78, "VTK_BEZIER_TETRAHEDRON", false},
    {79, "VTK_BEZIER_HEXAHEDRON", false},
    {80, "VTK_BEZIER_WEDGE", false},
    {81, "VTK_BEZIER_PYRAMID", false},
};

const CellTypeInfo* findCellType(int64_t type) {
  for (const CellTypeInfo& info : kCellTypes)
    if (info.type == type) return &info;
  return nullptr;
}

std::string describeType(int64_t type) {
  return "VTK type " + std::to_string(type) + " (" + vtkCellTypeName(static_cast<int>(type)) + ")";
}

}  // namespace

const char* vtkCellTypeName(int type) {
  const CellTypeInfo* info = findCellType(type);
  return info ? info->name : "unknown";
}

std::string VtkCellCollector::add(int64_t type, const uint32_t* nodes, uint64_t nodeCount,
                                  uint64_t location) {
  const CellTypeInfo* info = findCellType(type);
  if (!info) return "has unknown " + describeType(type);
  if (info->lowerDimensional) {
    ++ignored_[info->type];
    return "";
  }
  CellShape shape;
  uint64_t expected;
  switch (type) {
    case kTetra:
      shape = CellShape::Tet, expected = 4;
      break;
    case kVoxel:
    case kHexahedron:
      shape = CellShape::Hexahedron, expected = 8;
      break;
    case kWedge:
      shape = CellShape::Wedge, expected = 6;
      break;
    case kPyramid:
      shape = CellShape::Pyramid, expected = 5;
      break;
    default:
      return "has " + describeType(type) +
             ": photic reads linear volume cells only (tetra, hexahedron, voxel, wedge, pyramid)";
  }
  if (nodeCount != expected)
    return "has " + describeType(type) + " with " + std::to_string(nodeCount) + " nodes, expected " +
           std::to_string(expected);
  uint32_t v[8];
  for (uint64_t i = 0; i < nodeCount; ++i) {
    if (nodes[i] >= vertexCount_)
      return "uses vertex " + std::to_string(nodes[i]) + ", out of range (" + std::to_string(vertexCount_) +
             " points)";
    v[i] = nodes[i];
  }
  if (type == kVoxel) {  // a voxel numbers its corners like a pixel grid; a hexahedron goes around
    std::swap(v[2], v[3]);
    std::swap(v[6], v[7]);
  }
  int made = splitCell(shape, v, mesh_.tets);
  mesh_.tetLocation.insert(mesh_.tetLocation.end(), static_cast<size_t>(made), location);
  if (type != kTetra) {
    ++split_[info->type];
    splitTets_ += static_cast<uint64_t>(made);
  }
  return "";
}

void VtkCellCollector::finish() {
  auto list = [](const std::map<int, uint64_t>& counts) {
    std::string s;
    for (const auto& [type, n] : counts) {
      if (!s.empty()) s += ", ";
      s += std::to_string(n) + " " + vtkCellTypeName(type);
    }
    return s;
  };
  if (!split_.empty())
    mesh_.notes.push_back("split " + list(split_) + " into " + std::to_string(splitTets_) + " tets");
  if (!ignored_.empty()) mesh_.notes.push_back("ignored " + list(ignored_) + " (not volume cells)");
  if (mesh_.tets.empty())
    throw InputError::inFile(mesh_.source, ignored_.empty()
                                               ? "has no cells, expected tetrahedra or other volume cells"
                                               : "has no volume cells, only " + list(ignored_));
}

void addVtkPointArray(RawMesh& mesh, const std::string& name, uint64_t components,
                      std::vector<double>&& values) {
  auto add = [&](const std::string& fieldName, std::vector<double>&& v) {
    if (mesh.findField(fieldName) >= 0) {
      mesh.notes.push_back("ignored a second point array named '" + fieldName + "'");
      return;
    }
    mesh.fields.push_back({fieldName, std::move(v)});
  };
  if (components == 1) {
    add(name, std::move(values));
    return;
  }
  const size_t n = components ? values.size() / components : 0;
  std::vector<double> magnitude(n, 0.0);
  for (uint64_t c = 0; c < components; ++c) {
    std::vector<double> comp(n);
    for (size_t v = 0; v < n; ++v) {
      comp[v] = values[v * components + c];
      magnitude[v] += comp[v] * comp[v];
    }
    std::string suffix = components <= 3 ? std::string(1, static_cast<char>('X' + c)) : std::to_string(c);
    add(name + "_" + suffix, std::move(comp));
  }
  for (double& m : magnitude) m = std::sqrt(m);
  add(name + "_Magnitude", std::move(magnitude));
}

void appendStructuredGridTets(uint32_t ni, uint32_t nj, uint32_t nk, std::vector<uint32_t>& tets) {
  if (ni < 2 || nj < 2 || nk < 2) return;
  // Corner c of the cell: bit 0 steps i, bit 1 steps j (p2, p3 go around the face), bit 2 steps k.
  static constexpr int kEven[5][4] = {{0, 1, 3, 4}, {2, 1, 6, 3}, {5, 1, 4, 6}, {7, 3, 6, 4}, {1, 3, 4, 6}};
  static constexpr int kOdd[5][4] = {{1, 0, 2, 5}, {3, 0, 7, 2}, {4, 0, 5, 7}, {6, 2, 7, 5}, {0, 2, 5, 7}};
  tets.reserve(tets.size() + size_t{20} * (ni - 1) * (nj - 1) * (nk - 1));
  const uint64_t sj = ni, sk = uint64_t{ni} * nj;
  for (uint32_t k = 0; k + 1 < nk; ++k)
    for (uint32_t j = 0; j + 1 < nj; ++j)
      for (uint32_t i = 0; i + 1 < ni; ++i) {
        const uint64_t base = i + sj * j + sk * k;
        const uint32_t p[8] = {static_cast<uint32_t>(base),
                               static_cast<uint32_t>(base + 1),
                               static_cast<uint32_t>(base + 1 + sj),
                               static_cast<uint32_t>(base + sj),
                               static_cast<uint32_t>(base + sk),
                               static_cast<uint32_t>(base + 1 + sk),
                               static_cast<uint32_t>(base + 1 + sj + sk),
                               static_cast<uint32_t>(base + sj + sk)};
        const auto& split = (i + j + k) % 2 == 0 ? kEven : kOdd;
        for (const auto& t : split) tets.insert(tets.end(), {p[t[0]], p[t[1]], p[t[2]], p[t[3]]});
      }
}

std::string decodeVtkName(std::string_view name) {
  std::string out;
  out.reserve(name.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (size_t i = 0; i < name.size(); ++i) {
    if (name[i] == '%' && i + 2 < name.size() && hex(name[i + 1]) >= 0 && hex(name[i + 2]) >= 0) {
      out += static_cast<char>(hex(name[i + 1]) * 16 + hex(name[i + 2]));
      i += 2;
    } else {
      out += name[i];
    }
  }
  return out;
}

}  // namespace photic
