// Triangle surfaces: OFF, PLY (ascii and binary), STL (ascii and binary), OBJ.
#include "mesh/io/surface_read.h"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>

#include "core/byte_reader.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/text_scanner.h"

namespace photic {

namespace {

constexpr uint64_t kMaxCount = std::numeric_limits<uint32_t>::max();

// Checks one polygon (indices into n vertices) and adds it as a fan of triangles. fail(msg)
// reports at the polygon's line or byte.
template <class Fail>
void addPolygon(TriangleMesh& mesh, const std::vector<uint64_t>& idx, const Fail& fail) {
  if (idx.size() < 3) fail("a face needs at least 3 vertices, found " + std::to_string(idx.size()));
  for (size_t i = 0; i < idx.size(); ++i) {
    if (idx[i] >= mesh.positions.size())
      fail("vertex index " + std::to_string(idx[i]) + " out of range (the file has " +
           std::to_string(mesh.positions.size()) + " vertices)");
    for (size_t j = 0; j < i; ++j)
      if (idx[j] == idx[i]) fail("the face repeats vertex " + std::to_string(idx[i]) + " (a degenerate face)");
  }
  for (size_t i = 1; i + 1 < idx.size(); ++i)
    mesh.triangles.emplace_back(uint32_t(idx[0]), uint32_t(idx[i]), uint32_t(idx[i + 1]));
}

void requireTriangles(const TriangleMesh& mesh, const std::string& path) {
  if (mesh.triangles.empty()) throw InputError::inFile(path, "the surface has no faces");
}

// ---- PLY ----

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType countType = PlyType::UInt8, type = PlyType::Float32;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

int plySize(PlyType t) {
  static const int kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return kSizes[int(t)];
}

PlyType plyType(const TextScanner& s, std::string_view t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},   {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},   {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [name, type] : kNames)
    if (t == name) return type;
  s.fail("unknown PLY property type " + quoteToken(t));
}

double readBinary(ByteReader& r, PlyType t, const char* what) {
  switch (t) {
    case PlyType::Int8: return r.read<int8_t>(what);
    case PlyType::UInt8: return r.read<uint8_t>(what);
    case PlyType::Int16: return r.read<int16_t>(what);
    case PlyType::UInt16: return r.read<uint16_t>(what);
    case PlyType::Int32: return r.read<int32_t>(what);
    case PlyType::UInt32: return r.read<uint32_t>(what);
    case PlyType::Float32: return r.read<float>(what);
    case PlyType::Float64: return r.read<double>(what);
  }
  return 0;
}

bool isFaceList(const PlyProperty& p) { return p.list && (p.name == "vertex_indices" || p.name == "vertex_index"); }

}  // namespace

int PlyVertices::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return int(i);
  return -1;
}

PlyVertices readPlyVertices(const std::string& path) {
  std::string bytes = readFileBytes(path);
  TextScanner s(bytes, path);
  if (s.tryToken() != "ply") s.fail("expected the PLY magic line 'ply'");
  int format = -1;  // 0 ascii, 1 little endian, 2 big endian
  std::vector<PlyElement> elements;
  for (;;) {
    std::string_view word = s.token("a PLY header line (the header ends with 'end_header')");
    if (word == "format") {
      std::string_view f = s.token("the PLY format");
      if (f == "ascii") format = 0;
      else if (f == "binary_little_endian") format = 1;
      else if (f == "binary_big_endian") format = 2;
      else s.fail("unknown PLY format " + quoteToken(f) + " (expected ascii, binary_little_endian or binary_big_endian)");
      s.restOfLine();
    } else if (word == "comment" || word == "obj_info") {
      s.restOfLine();
    } else if (word == "element") {
      PlyElement e;
      e.name = std::string(s.token("the element name"));
      e.count = s.count("the element count", kMaxCount);
      elements.push_back(std::move(e));
    } else if (word == "property") {
      if (elements.empty()) s.fail("a PLY property before any element");
      PlyProperty p;
      std::string_view type = s.token("a PLY property type");
      if (type == "list") {
        p.list = true;
        p.countType = plyType(s, s.token("the PLY list count type"));
        if (p.countType == PlyType::Float32 || p.countType == PlyType::Float64) s.fail("a PLY list count must be an integer type");
        type = s.token("the PLY list item type");
      }
      p.type = plyType(s, type);
      p.name = std::string(s.token("the property name"));
      elements.back().properties.push_back(std::move(p));
    } else if (word == "end_header") {
      s.restOfLine();
      break;
    } else {
      s.fail("unexpected PLY header word " + quoteToken(word));
    }
  }
  if (format < 0) s.fail("the PLY header has no 'format' line");

  PlyVertices out;
  const PlyElement* vertexElement = nullptr;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") vertexElement = &e;
  if (!vertexElement) throw InputError::inFile(path, "the PLY file has no 'vertex' element");
  out.count = vertexElement->count;
  for (const PlyProperty& p : vertexElement->properties)
    if (!p.list) out.names.push_back(p.name);

  ByteReader r(bytes, path, format == 2);
  r.seek(s.offset());
  std::vector<uint64_t> polygon;
  for (const PlyElement& e : elements) {
    bool isVertex = &e == vertexElement, isFace = e.name == "face";
    uint64_t minBytes = 0;
    for (const PlyProperty& p : e.properties) minBytes += format == 0 ? 2 : plySize(p.list ? p.countType : p.type);
    if (format == 0) s.checkFits(e.count, minBytes, ("PLY " + e.name + " elements").c_str());
    else r.checkFits(e.count, minBytes, ("PLY " + e.name + " elements").c_str());
    if (isVertex) out.columns.assign(out.names.size(), std::vector<double>(e.count));
    for (uint64_t k = 0; k < e.count; ++k) {
      if (format == 0) s.skipSpace();  // to the element's own line
      uint64_t where = format == 0 ? s.currentLine() : r.offset();
      auto fail = [&](const std::string& message) {
        std::string m = e.name + " " + std::to_string(k) + ": " + message;
        if (format == 0) throw InputError::atLine(path, where, m);
        throw InputError::atByte(path, where, m);
      };
      size_t column = 0;
      for (const PlyProperty& p : e.properties) {
        if (!p.list) {
          double v = format == 0 ? s.number("a PLY property value") : readBinary(r, p.type, "a PLY property value");
          if (!std::isfinite(v)) fail("property " + p.name + " is NaN or Inf");
          if (isVertex) out.columns[column++][k] = v;
          continue;
        }
        double n = format == 0 ? double(s.count("a PLY list count", 1u << 20)) : readBinary(r, p.countType, "a PLY list count");
        if (n < 0) fail("negative list count");
        if (format != 0) r.checkFits(uint64_t(n), plySize(p.type), "a PLY list");
        polygon.clear();
        for (uint64_t i = 0; i < uint64_t(n); ++i) {
          double v = format == 0 ? s.number("a PLY list item") : readBinary(r, p.type, "a PLY list item");
          if (v < 0 || v != double(uint64_t(v))) fail("expected a vertex index, found " + std::to_string(v));
          polygon.push_back(uint64_t(v));
        }
        if (isFace && isFaceList(p)) {
          for (uint64_t i : polygon)
            if (i >= out.count)
              fail("vertex index " + std::to_string(i) + " out of range (the file has " + std::to_string(out.count) +
                   " vertices)");
          out.faces.emplace_back(polygon.begin(), polygon.end());
        }
      }
    }
  }
  return out;
}

TriangleMesh readSurfacePly(const std::string& path) {
  PlyVertices ply = readPlyVertices(path);
  int x = ply.find("x"), y = ply.find("y"), z = ply.find("z");
  if (x < 0 || y < 0 || z < 0) throw InputError::inFile(path, "the PLY vertex element lacks an x, y or z property");
  TriangleMesh mesh;
  mesh.positions.resize(ply.count);
  for (size_t v = 0; v < ply.count; ++v)
    mesh.positions[v] = glm::dvec3(ply.columns[x][v], ply.columns[y][v], ply.columns[z][v]);
  std::vector<uint64_t> polygon;
  for (size_t f = 0; f < ply.faces.size(); ++f) {
    polygon.assign(ply.faces[f].begin(), ply.faces[f].end());
    addPolygon(mesh, polygon, [&](const std::string& m) { throw InputError::inFile(path, "face " + std::to_string(f) + ": " + m); });
  }
  requireTriangles(mesh, path);
  return mesh;
}

TriangleMesh readSurfaceOff(const std::string& path) {
  std::string bytes = readFileBytes(path);
  TextScanner s(bytes, path, '#');
  s.skipSpace();
  size_t save = s.offset();
  std::string_view first = s.tryToken();
  if (!equalsNoCase(first, "OFF")) s.seek(save);
  uint64_t nv = s.count("the vertex count (header 'nverts nfaces nedges')", kMaxCount);
  uint64_t nf = s.count("the face count (header 'nverts nfaces nedges')", kMaxCount);
  if (s.moreOnLine()) s.count("the edge count", std::numeric_limits<uint64_t>::max());
  s.checkFits(nv, 6, "vertices");
  s.checkFits(nf, 7, "faces");
  TriangleMesh mesh;
  mesh.positions.resize(nv);
  for (uint64_t v = 0; v < nv; ++v) {
    double x = s.number("a vertex x"), y = s.number("a vertex y"), z = s.number("a vertex z");
    mesh.positions[v] = glm::dvec3(x, y, z);
    s.skipLine();  // colours or normals
  }
  std::vector<uint64_t> polygon;
  for (uint64_t f = 0; f < nf; ++f) {
    uint64_t n = s.count("the corner count of a face", 1u << 20);
    uint64_t line = s.line();
    polygon.clear();
    for (uint64_t i = 0; i < n; ++i) polygon.push_back(s.count("a vertex index", kMaxCount));
    addPolygon(mesh, polygon, [&](const std::string& m) { s.failAt(line, "face " + std::to_string(f) + ": " + m); });
    s.skipLine();  // colours
  }
  if (!s.atEnd()) s.fail("expected end of file after " + std::to_string(nf) + " faces, found more data");
  requireTriangles(mesh, path);
  return mesh;
}

TriangleMesh readSurfaceObj(const std::string& path) {
  std::string bytes = readFileBytes(path);
  TextScanner s(bytes, path, '#');
  TriangleMesh mesh;
  std::vector<uint64_t> polygon;
  uint64_t faces = 0;
  while (!s.atEnd()) {
    std::string_view word = s.token("an OBJ keyword");
    if (word == "v") {
      double x = s.number("a vertex x"), y = s.number("a vertex y"), z = s.number("a vertex z");
      mesh.positions.emplace_back(x, y, z);
      s.skipLine();  // w, or vertex colours
    } else if (word == "f") {
      uint64_t line = s.line();
      polygon.clear();
      while (s.moreOnLine()) {
        std::string_view t = s.token("a face corner");
        std::string_view index = t.substr(0, t.find('/'));  // v, v/vt, v//vn, v/vt/vn
        int64_t i = 0;
        auto [p, ec] = std::from_chars(index.data(), index.data() + index.size(), i);
        if (ec != std::errc() || p != index.data() + index.size() || i == 0)
          s.fail("expected a vertex index (1-based, or negative from the end), found " + quoteToken(t));
        int64_t resolved = i > 0 ? i - 1 : int64_t(mesh.positions.size()) + i;
        if (resolved < 0) s.fail("vertex index " + std::to_string(i) + " reaches before the first vertex");
        polygon.push_back(uint64_t(resolved));
      }
      addPolygon(mesh, polygon, [&](const std::string& m) { s.failAt(line, "face " + std::to_string(faces) + ": " + m); });
      ++faces;
    } else {
      s.skipLine();  // vt, vn, g, o, s, usemtl, mtllib, l, ...
    }
  }
  requireTriangles(mesh, path);
  return mesh;
}

TriangleMesh readSurfaceStl(const std::string& path) {
  std::string bytes = readFileBytes(path);
  TriangleMesh mesh;
  std::map<std::array<double, 3>, uint32_t> weld;
  auto corner = [&](double x, double y, double z) {
    auto [it, added] = weld.try_emplace(std::array<double, 3>{x, y, z}, uint32_t(mesh.positions.size()));
    if (added) mesh.positions.emplace_back(x, y, z);
    return uint64_t(it->second);
  };
  std::vector<uint64_t> polygon(3);
  bool binary = false;
  if (bytes.size() >= 84) {
    ByteReader r(bytes, path);
    r.seek(80);
    uint64_t n = r.read<uint32_t>("the triangle count");
    binary = 84 + 50 * n == bytes.size() || bytes.compare(0, 5, "solid") != 0;
    if (binary) {
      if (84 + 50 * n != bytes.size())
        r.failAt(80, "binary STL: " + std::to_string(n) + " triangles need " + std::to_string(84 + 50 * n) +
                         " bytes, the file has " + std::to_string(bytes.size()));
      for (uint64_t t = 0; t < n; ++t) {
        uint64_t where = r.offset();
        r.skip(12, "a facet normal");
        for (int c = 0; c < 3; ++c) {
          float x = r.read<float>("a vertex x"), y = r.read<float>("a vertex y"), z = r.read<float>("a vertex z");
          if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
            r.failAt(where, "triangle " + std::to_string(t) + ": a NaN or Inf coordinate");
          polygon[c] = corner(x, y, z);
        }
        r.skip(2, "the attribute byte count");
        addPolygon(mesh, polygon, [&](const std::string& m) { r.failAt(where, "triangle " + std::to_string(t) + ": " + m); });
      }
    }
  }
  if (!binary) {
    TextScanner s(bytes, path);
    s.expectWord("solid");
    s.restOfLine();
    uint64_t t = 0;
    for (;;) {
      std::string_view word = s.token("'facet' or 'endsolid'");
      if (equalsNoCase(word, "endsolid")) {
        s.restOfLine();
        if (s.atEnd()) break;
        s.expectWord("solid");  // several solids in one file
        s.restOfLine();
        continue;
      }
      if (!equalsNoCase(word, "facet")) s.fail("expected 'facet' or 'endsolid', found " + quoteToken(word));
      uint64_t line = s.line();
      s.expectWord("normal");
      for (int i = 0; i < 3; ++i) s.number("a facet normal component");
      s.expectWord("outer");
      s.expectWord("loop");
      for (int c = 0; c < 3; ++c) {
        s.expectWord("vertex");
        double x = s.number("a vertex x"), y = s.number("a vertex y"), z = s.number("a vertex z");
        polygon[c] = corner(x, y, z);
      }
      s.expectWord("endloop");
      s.expectWord("endfacet");
      addPolygon(mesh, polygon, [&](const std::string& m) { s.failAt(line, "facet " + std::to_string(t) + ": " + m); });
      ++t;
    }
  }
  requireTriangles(mesh, path);
  return mesh;
}

TriangleMesh readSurface(const std::string& path) {
  std::string ext = lowerExtension(path);
  if (ext == ".off") return readSurfaceOff(path);
  if (ext == ".ply") return readSurfacePly(path);
  if (ext == ".stl") return readSurfaceStl(path);
  if (ext == ".obj") return readSurfaceObj(path);
  throw InputError::inFile(path, "unknown surface format '" + ext + "' (expected .off, .ply, .stl or .obj)");
}

}  // namespace photic
