// TetGen .node/.ele pairs, and the headerless .pts/.tet pairs of the SCIRun ECG toolkit.
//
// .node: "<#points> <dimension 3> <#attributes> <#boundary markers 0|1>" (the last three
//        may be left out: 3, 0, 0), then "index x y z [attributes] [marker]" per line.
// .ele:  "<#tets> <nodes per tet 4|10> <#region attributes>" (defaults 4, 0), then
//        "index n1 n2 n3 n4 [6 more for 10-node tets] [attributes]" per line.
// '#' starts a comment anywhere. The first point index (0 or 1) is the base of the point
// numbering, and the .ele indices use the same base. Point attributes become fields
// attribute0, attribute1, ...; 10-node tets keep their 4 corners; region attributes and
// boundary markers are read and dropped.
//
// The .node file is read first and the .ele file is looked for afterwards, so an error
// names the file it is in. RawMesh::source is the .ele (or .tet) file: tetLocation holds
// its line numbers; vertexLocation stays empty (the vertices are in the other file).
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text_scanner.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/pts_tet.h"

namespace photic {

namespace {

// After the last of n records nothing may follow: extra values on the last record's line
// (prevLine), or more records than the header counts.
void expectEndAfterRecords(TextScanner& s, uint64_t prevLine, const std::string& perLine, uint64_t n,
                           const char* records) {
  if (s.atEnd()) return;
  s.token("end of file");
  if (s.line() == prevLine) s.fail("too many values on this line (expected " + perLine + ")");
  s.fail("expected the end of the file after " + std::to_string(n) + " " + records + " (more " + records +
         " than the header says?), found more data");
}

namespace fs = std::filesystem;

constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max() - 1;


bool isFile(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string stemOf(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  return path.substr(0, path.size() - ext.size());
}

[[noreturn]] void missingFile(const std::string& missing, const std::string& a, const std::string& b) {
  throw InputError::inFile(missing, "cannot open: no such file (a mesh in this format needs both " + a + " and " + b +
                                        ")");
}

// An optional non-negative integer on the header line, or fallback when the line ends.
uint64_t optionalCount(TextScanner& s, const char* what, uint64_t maxValue, uint64_t fallback) {
  if (!s.moreOnLine()) return fallback;
  return s.count(what, maxValue);
}

struct NodeFile {
  std::vector<double> positions;
  std::vector<RawField> fields;
  int64_t base = 0;
};

NodeFile readNodeFile(const std::string& path) {
  std::string bytes = readFileBytes(path);
  TextScanner s(bytes, path, '#');
  NodeFile out;
  if (s.atEnd())
    s.fail("expected the header '<#points> <dimension> <#attributes> <#boundary markers>', found an empty file");
  uint64_t n = s.count("number of points", kMaxVertices);
  const uint64_t headerLine = s.line();
  uint64_t dim = optionalCount(s, "dimension", 1000, 3);
  uint64_t nattr = optionalCount(s, "number of attributes", s.remaining(), 0);
  uint64_t markers = optionalCount(s, "number of boundary markers", 1000, 0);
  if (s.moreOnLine()) {
    s.token("end of line");
    s.failAt(headerLine, "too many values on the header line (expected '<#points> <dimension> <#attributes> "
                         "<#boundary markers>')");
  }
  if (n == 0)
    s.failAt(headerLine, "expected a positive number of points (a .node file with 0 points keeps its points in a "
                         ".poly/.smesh file, which is not supported)");
  if (dim != 3) s.failAt(headerLine, "expected dimension 3, found " + std::to_string(dim) + " (only 3-D meshes)");
  if (markers > 1)
    s.failAt(headerLine, "expected 0 or 1 boundary markers, found " + std::to_string(markers));
  const uint64_t perLine = 4 + nattr + markers;
  // At least one byte per value (the last line may lack its newline).
  s.checkFits(n, perLine, "points");

  out.positions.resize(3 * n);
  out.fields.resize(nattr);
  for (uint64_t a = 0; a < nattr; ++a) {
    out.fields[a].name = "attribute" + std::to_string(a);
    out.fields[a].values.resize(n);
  }
  auto describe = [&] {
    return "index, x, y, z" + (nattr ? ", " + std::to_string(nattr) + " attribute(s)" : std::string()) +
           (markers ? ", a boundary marker" : "");
  };
  uint64_t prevLine = headerLine;
  for (uint64_t i = 0; i < n; ++i) {
    if (s.atEnd())
      s.fail("expected point " + std::to_string(out.base + static_cast<int64_t>(i)) + " of " + std::to_string(n) +
             ", found end of file (truncated file or wrong count in the header)");
    int64_t idx = s.integer("point index");
    const uint64_t line = s.line();
    if (line == prevLine)
      s.failAt(line, "too many values on this line (expected " + std::to_string(perLine) + ": " + describe() + ")");
    if (i == 0) {
      if (idx != 0 && idx != 1) s.fail("expected the first point index to be 0 or 1, found " + std::to_string(idx));
      out.base = idx;
    } else if (idx != out.base + static_cast<int64_t>(i)) {
      s.fail("expected point index " + std::to_string(out.base + static_cast<int64_t>(i)) + ", found " +
             std::to_string(idx) + " (points must be numbered consecutively)");
    }
    auto value = [&](const char* what) {
      if (!s.moreOnLine())
        s.failAt(line, "point " + std::to_string(idx) + ": too few values (expected " + std::to_string(perLine) +
                           ": " + describe() + ")");
      return s.number(what);
    };
    for (int c = 0; c < 3; ++c) out.positions[3 * i + c] = value(c == 0 ? "x" : c == 1 ? "y" : "z");
    for (uint64_t a = 0; a < nattr; ++a) out.fields[a].values[i] = value("point attribute");
    if (markers) {
      if (!s.moreOnLine())
        s.failAt(line, "point " + std::to_string(idx) + ": too few values (expected " + std::to_string(perLine) +
                           ": " + describe() + ")");
      s.integer("boundary marker");
    }
    prevLine = line;
  }
  expectEndAfterRecords(s, prevLine, std::to_string(perLine) + ": " + describe(), n, "points");
  return out;
}

void readEleFile(const std::string& path, const std::string& nodePath, const NodeFile& nodes, RawMesh& mesh) {
  std::string bytes = readFileBytes(path);
  TextScanner s(bytes, path, '#');
  if (s.atEnd())
    s.fail("expected the header '<#tetrahedra> <nodes per tet> <#attributes>', found an empty file");
  uint64_t n = s.count("number of tetrahedra", std::numeric_limits<uint32_t>::max());
  const uint64_t headerLine = s.line();
  uint64_t perTet = optionalCount(s, "nodes per tetrahedron", 1000, 4);
  uint64_t nattr = optionalCount(s, "number of region attributes", s.remaining(), 0);
  if (s.moreOnLine()) {
    s.token("end of line");
    s.failAt(headerLine, "too many values on the header line (expected '<#tetrahedra> <nodes per tet> "
                         "<#attributes>')");
  }
  if (perTet != 4 && perTet != 10)
    s.failAt(headerLine, "expected 4 or 10 nodes per tetrahedron, found " + std::to_string(perTet));
  if (n == 0) s.failAt(headerLine, "expected a positive number of tetrahedra, found 0");
  const uint64_t perLine = 1 + perTet + nattr;
  s.checkFits(n, perLine, "tetrahedra");

  const int64_t base = nodes.base;
  const int64_t nv = static_cast<int64_t>(nodes.positions.size() / 3);
  mesh.tets.resize(4 * n);
  mesh.tetLocation.resize(n);
  auto describe = [&] {
    return "index, " + std::to_string(perTet) + " vertex indices" +
           (nattr ? ", " + std::to_string(nattr) + " region attribute(s)" : std::string());
  };
  uint64_t prevLine = headerLine;
  int64_t first = 0;
  for (uint64_t t = 0; t < n; ++t) {
    if (s.atEnd())
      s.fail("expected tetrahedron " + std::to_string(t + 1) + " of " + std::to_string(n) +
             ", found end of file (truncated file or wrong count in the header)");
    int64_t idx = s.integer("tetrahedron index");
    const uint64_t line = s.line();
    if (line == prevLine)
      s.failAt(line, "too many values on this line (expected " + std::to_string(perLine) + ": " + describe() + ")");
    if (t == 0) {
      if (idx != 0 && idx != 1)
        s.fail("expected the first tetrahedron index to be 0 or 1, found " + std::to_string(idx));
      first = idx;
    } else if (idx != first + static_cast<int64_t>(t)) {
      s.fail("expected tetrahedron index " + std::to_string(first + static_cast<int64_t>(t)) + ", found " +
             std::to_string(idx) + " (tetrahedra must be numbered consecutively)");
    }
    auto tooFew = [&] {
      s.failAt(line, "tetrahedron " + std::to_string(idx) + ": too few values (expected " + std::to_string(perLine) +
                         ": " + describe() + ")");
    };
    for (uint64_t k = 0; k < perTet; ++k) {
      if (!s.moreOnLine()) tooFew();
      int64_t v = s.integer("vertex index");
      if (v < base || v - base >= nv)
        s.fail("tetrahedron " + std::to_string(idx) + ": vertex index " + std::to_string(v) +
               " is out of range (" + nodePath + " has points " + std::to_string(base) + " to " +
               std::to_string(base + nv - 1) + ")");
      if (k < 4) mesh.tets[4 * t + k] = static_cast<uint32_t>(v - base);
    }
    for (uint64_t a = 0; a < nattr; ++a) {
      if (!s.moreOnLine()) tooFew();
      s.number("region attribute");
    }
    mesh.tetLocation[t] = line;
    prevLine = line;
  }
  expectEndAfterRecords(s, prevLine, std::to_string(perLine) + ": " + describe(), n, "tetrahedra");
  if (perTet == 10) {
    std::vector<uint8_t> used(static_cast<size_t>(nv), 0);
    for (uint32_t v : mesh.tets) used[v] = 1;
    const size_t unused = static_cast<size_t>(std::count(used.begin(), used.end(), uint8_t{0}));
    mesh.notes.push_back("kept the 4 corner nodes of " + std::to_string(n) + " quadratic (10-node) tetrahedra" +
                         (unused ? "; " + std::to_string(unused) + " points used only as mid-edge nodes stay unused"
                                 : std::string()));
  }
  if (nattr)
    mesh.notes.push_back("ignored " + std::to_string(nattr) + " region attribute(s) per tetrahedron");
}

// .pts: "x y z" per line. Returns the positions.
std::vector<double> readPts(const std::string& path) {
  std::string bytes = readFileBytes(path);
  TextScanner s(bytes, path, '#');
  std::vector<double> positions;
  positions.reserve(bytes.size() / 8);  // a guess (about 24 bytes per line); grows if needed
  while (!s.atEnd()) {
    if (positions.size() / 3 >= kMaxVertices) s.fail("more than " + std::to_string(kMaxVertices) + " points");
    double x = s.number("x");
    const uint64_t line = s.line();
    if (!s.moreOnLine()) s.failAt(line, "expected 3 coordinates (x y z) on this line, found 1");
    double y = s.number("y");
    if (!s.moreOnLine()) s.failAt(line, "expected 3 coordinates (x y z) on this line, found 2");
    double z = s.number("z");
    positions.insert(positions.end(), {x, y, z});
    if (s.moreOnLine()) {
      s.token("end of line");
      s.failAt(line, "too many values on this line (expected 3 coordinates: x y z)");
    }
  }
  if (positions.empty()) s.fail("expected points (one 'x y z' per line), found an empty file");
  return positions;
}

}  // namespace

RawMesh readPtsTet(const std::string& path) {
  std::string ext = lowerExtension(path);
  std::string stem = (ext == ".pts" || ext == ".tet") ? stemOf(path) : path;
  const std::string ptsPath = stem + ".pts", tetPath = stem + ".tet";
  if (!isFile(ptsPath)) missingFile(ptsPath, ptsPath, tetPath);
  std::vector<double> positions = readPts(ptsPath);
  if (!isFile(tetPath)) missingFile(tetPath, ptsPath, tetPath);

  RawMesh mesh;
  mesh.source = tetPath;
  mesh.positions = std::move(positions);
  const uint64_t nv = mesh.vertexCount();
  std::string bytes = readFileBytes(tetPath);
  TextScanner s(bytes, tetPath, '#');
  mesh.tets.reserve(bytes.size() / 2);
  uint32_t minIndex = std::numeric_limits<uint32_t>::max(), maxIndex = 0;
  while (!s.atEnd()) {
    int64_t v = s.integer("vertex index");
    const uint64_t line = s.line();
    for (int k = 0; k < 4; ++k) {
      if (k > 0) {
        if (!s.moreOnLine())
          s.failAt(line, "expected 4 vertex indices on this line, found " + std::to_string(k));
        v = s.integer("vertex index");
      }
      // Larger than any vertex in either base: the range check below names the tet.
      if (v < 0 || v > static_cast<int64_t>(nv))
        s.fail("tet " + std::to_string(mesh.tetCount()) + ": vertex index " + std::to_string(v) +
               " is out of range (" + ptsPath + " has " + std::to_string(nv) + " points)");
      const uint32_t u = static_cast<uint32_t>(v);
      minIndex = std::min(minIndex, u);
      maxIndex = std::max(maxIndex, u);
      mesh.tets.push_back(u);
    }
    if (s.moreOnLine()) {
      s.token("end of line");
      s.failAt(line, "too many values on this line (expected 4 vertex indices)");
    }
    mesh.tetLocation.push_back(line);
  }
  if (mesh.tets.empty()) s.fail("expected tets (4 vertex indices per line), found an empty file");
  mesh.tets.shrink_to_fit();

  // No header tells the base: an index 0 means 0-based, else 1-based.
  const uint32_t base = minIndex == 0 ? 0 : 1;
  if (static_cast<uint64_t>(maxIndex) - base >= nv) {
    for (size_t i = 0; i < mesh.tets.size(); ++i)
      if (static_cast<uint64_t>(mesh.tets[i]) - base >= nv)
        s.failAt(mesh.tetLocation[i / 4],
                 "tet " + std::to_string(i / 4) + ": vertex index " + std::to_string(mesh.tets[i]) +
                     " is out of range (" + ptsPath + " has " + std::to_string(nv) + " points; the indices are " +
                     (base ? "1-based: no index 0 appears" : "0-based: index 0 appears") + ")");
  }
  if (base)
    for (uint32_t& v : mesh.tets) v -= 1;
  mesh.notes.push_back(std::string(base ? "1-based" : "0-based") + " vertex indices in " + tetPath +
                       (base ? " (no index 0 appears)" : " (index 0 appears)"));
  return mesh;
}

RawMesh readTetGen(const std::string& path) {
  std::string ext = lowerExtension(path);
  if (ext == ".pts" || ext == ".tet") return readPtsTet(path);
  std::string stem = (ext == ".node" || ext == ".ele") ? stemOf(path) : path;
  const std::string nodePath = stem + ".node", elePath = stem + ".ele";
  // A bare stem with only a .pts/.tet pair beside it.
  if (ext != ".node" && ext != ".ele" && !isFile(nodePath) && !isFile(elePath) &&
      (isFile(stem + ".pts") || isFile(stem + ".tet")))
    return readPtsTet(stem);
  if (!isFile(nodePath)) missingFile(nodePath, nodePath, elePath);
  NodeFile nodes = readNodeFile(nodePath);
  if (!isFile(elePath)) missingFile(elePath, nodePath, elePath);

  RawMesh mesh;
  mesh.source = elePath;
  readEleFile(elePath, nodePath, nodes, mesh);
  mesh.positions = std::move(nodes.positions);
  mesh.fields = std::move(nodes.fields);
  mesh.notes.insert(mesh.notes.begin(), std::string(nodes.base ? "1-based" : "0-based") + " indices (the first point "
                                                    "index in " + nodePath + " is " + std::to_string(nodes.base) + ")");
  return mesh;
}

}  // namespace photic
