// OFF tet meshes (the HAVS / datasets convention):
//   [OFF]                      optional keyword line
//   nverts ntets
//   x y z [s0 s1 ...]          nverts lines, the same number of columns on every line
//   a b c d                    ntets lines, 0-based vertex indices
// '#' starts a comment; blank lines are ignored. Values are parsed as floats even when
// written as integers ("100 80 1 13").
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text_scanner.h"
#include "mesh/io/mesh_io.h"

namespace photic {

namespace {



[[noreturn]] void failTruncated(const TextScanner& s, const std::string& what) {
  s.fail(what + ", found end of file (truncated file or wrong counts in the header)");
}

// The smallest vertex line is "0 0 0\n", the smallest tet line "0 0 0 0\n".
constexpr uint64_t kMinVertexBytes = 6;
constexpr uint64_t kMinTetBytes = 8;
constexpr uint64_t kMaxCount = std::numeric_limits<uint32_t>::max();

}  // namespace

RawMesh readOff(const std::string& path) {
  std::string bytes = readFileBytes(path);
  TextScanner s(bytes, path, '#');
  RawMesh mesh;
  mesh.source = path;

  // Header: optional "OFF" keyword, then "nverts ntets" alone on a line.
  s.skipSpace();
  if (!s.atEnd()) {
    size_t save = s.offset();
    std::string_view first = s.tryToken();
    // Not the keyword: go back (seek recounts lines from the start; only done once).
    if (!equalsNoCase(first, "OFF")) s.seek(save);
  }
  if (s.atEnd()) s.fail("expected the header 'nverts ntets', found end of file (empty file)");
  uint64_t nverts = s.count("the vertex count (header 'nverts ntets')", kMaxCount);
  uint64_t headerLine = s.line();
  if (!s.moreOnLine())
    s.fail("expected the tet count after the vertex count (header 'nverts ntets' on one line)");
  uint64_t ntets = s.count("the tet count (header 'nverts ntets')", kMaxCount);
  if (s.moreOnLine()) {
    std::string_view extra = s.tryToken();
    s.fail("expected only 'nverts ntets' on the header line, found also " + quoteToken(extra) +
           (extra.find_first_not_of("0123456789") == std::string_view::npos
                ? " (a surface OFF header 'nverts nfaces nedges'? photic reads tet OFF files)"
                : ""));
  }
  // Before any allocation: the counts must fit in the bytes left.
  uint64_t left = s.remaining();
  // (The counts are below 2^32: no overflow. +1: the last line may lack its newline.)
  if (nverts * kMinVertexBytes + ntets * kMinTetBytes > left + 1)
    s.failAt(headerLine, std::to_string(nverts) + " vertices and " + std::to_string(ntets) +
                             " tets cannot fit in the " + std::to_string(left) +
                             " bytes left in the file (truncated file or wrong counts)");

  // Vertices. The first line fixes the column count: 3 coordinates + k fields.
  mesh.positions.resize(3 * nverts);
  mesh.vertexLocation.resize(nverts);
  size_t columns = 0;
  uint64_t firstLine = 0;
  std::vector<double> firstExtra;
  for (uint64_t v = 0; v < nverts; ++v) {
    if (s.atEnd())
      s.fail("expected vertex " + std::to_string(v) + " of " + std::to_string(nverts) +
             ", found end of file (truncated file or wrong counts in the header)");
    double* p = &mesh.positions[3 * v];
    p[0] = s.number("vertex x coordinate");
    uint64_t line = s.line();
    mesh.vertexLocation[v] = line;
    for (int c = 1; c < 3; ++c) {
      if (!s.moreOnLine()) {
        if (s.atEnd())
          failTruncated(
              s, "vertex " + std::to_string(v) + ": expected the " + (c == 1 ? "y" : "z") + " coordinate");
        s.failAt(line, "vertex " + std::to_string(v) + " has " + std::to_string(c) +
                           " value(s), expected 'x y z' and optionally scalars");
      }
      p[c] = s.number(c == 1 ? "vertex y coordinate" : "vertex z coordinate");
    }
    if (v == 0) {
      firstLine = line;
      while (s.moreOnLine()) firstExtra.push_back(s.number("vertex scalar"));
      columns = 3 + firstExtra.size();
      size_t nf = firstExtra.size();
      // Every further vertex line holds `columns` numbers of at least 2 bytes each.
      s.checkFits(nverts - 1, 2 * columns, "further vertex lines");
      mesh.fields.resize(nf);
      for (size_t f = 0; f < nf; ++f) {
        mesh.fields[f].name = nf == 1 ? "scalar" : "scalar" + std::to_string(f);
        mesh.fields[f].values.resize(nverts);
        mesh.fields[f].values[0] = firstExtra[f];
      }
      continue;
    }
    for (size_t f = 0; f < mesh.fields.size(); ++f) {
      if (!s.moreOnLine()) {
        if (s.atEnd())
          failTruncated(s, "vertex " + std::to_string(v) + ": expected scalar " + std::to_string(f));
        s.failAt(line, "vertex " + std::to_string(v) + " has " + std::to_string(3 + f) +
                           " values, expected " + std::to_string(columns) +
                           " like the first vertex line (line " + std::to_string(firstLine) + ")");
      }
      mesh.fields[f].values[v] = s.number("vertex scalar");
    }
    if (s.moreOnLine())
      s.failAt(line, "vertex " + std::to_string(v) + " has more than " + std::to_string(columns) +
                         " values; every vertex line must have as many as the first (line " +
                         std::to_string(firstLine) + ")");
  }

  // Tets: exactly 4 indices per line, each < nverts.
  mesh.tets.resize(4 * ntets);
  mesh.tetLocation.resize(ntets);
  for (uint64_t t = 0; t < ntets; ++t) {
    uint32_t* q = &mesh.tets[4 * t];
    if (s.atEnd())
      s.fail("expected tet " + std::to_string(t) + " of " + std::to_string(ntets) +
             ", found end of file (truncated file or wrong counts in the header)");
    for (int c = 0; c < 4; ++c) {
      if (c > 0 && !s.moreOnLine()) {
        if (s.atEnd()) failTruncated(s, "tet " + std::to_string(t) + ": expected 4 vertex indices");
        s.fail("tet " + std::to_string(t) + " has " + std::to_string(c) + " vertex indices, expected 4");
      }
      uint64_t index = s.count("a tet vertex index", kMaxCount);
      if (c == 0) mesh.tetLocation[t] = s.line();
      if (index >= nverts)
        s.fail("tet " + std::to_string(t) + ": vertex index " + std::to_string(index) +
               " out of range (the file has " + std::to_string(nverts) + " vertices, indices are 0-based)");
      q[c] = static_cast<uint32_t>(index);
    }
    if (s.moreOnLine()) {
      std::string_view extra = s.tryToken();
      s.fail("tet " + std::to_string(t) + " has more than 4 vertex indices (found " + quoteToken(extra) +
             "); expected 'a b c d'");
    }
  }
  if (!s.atEnd()) {
    std::string_view extra = s.tryToken();
    s.fail("unexpected " + quoteToken(extra) + " after the last of the " + std::to_string(ntets) +
           " tets (wrong count in the header?)");
  }
  return mesh;
}

namespace {

// %.9g like the datasets when that loses nothing: for a float32 value (9 digits round-trip
// every float), or for a double that reads back identical (a value read from such a file,
// so read + write reproduces the file). Otherwise the shortest text that round-trips.
char* formatValue(char* out, char* end, double v) {
  char* p = std::to_chars(out, end, v, std::chars_format::general, 9).ptr;
  if (static_cast<double>(static_cast<float>(v)) == v) return p;
  double back = 0;
  auto [q, ec] = std::from_chars(out, p, back);
  if (ec == std::errc() && q == p && back == v) return p;
  return std::to_chars(out, end, v).ptr;
}

}  // namespace

void writeOff(const RawMesh& mesh, const std::string& path, const std::string& fieldName) {
  size_t nv = mesh.vertexCount(), nt = mesh.tetCount();
  if (mesh.positions.size() != 3 * nv || mesh.tets.size() != 4 * nt)
    throw Error("writeOff: positions or tets array of " + mesh.source + " has a partial element");
  const RawField* field = nullptr;
  if (!fieldName.empty()) {
    int i = mesh.findField(fieldName);
    if (i < 0) {
      std::string names;
      for (const RawField& f : mesh.fields) names += (names.empty() ? "" : ", ") + f.name;
      throw InputError::inFile(path, "cannot write field '" + fieldName + "' of " + mesh.source +
                                         ": no such field (fields: " + (names.empty() ? "none" : names) +
                                         ")");
    }
    field = &mesh.fields[static_cast<size_t>(i)];
  } else if (!mesh.fields.empty()) {
    field = &mesh.fields[0];
  }
  if (field && field->values.size() != nv)
    throw Error("writeOff: field '" + field->name + "' of " + mesh.source + " has " +
                std::to_string(field->values.size()) + " values for " + std::to_string(nv) + " vertices");

  AtomicFile file(path);
  std::string buffer;
  constexpr size_t kFlush = 1 << 20;
  buffer.reserve(kFlush + 256);
  char tmp[160];
  auto flushIfFull = [&] {
    if (buffer.size() >= kFlush) {
      file.write(buffer);
      buffer.clear();
    }
  };
  buffer += std::to_string(nv) + " " + std::to_string(nt) + "\n";
  for (size_t v = 0; v < nv; ++v) {
    char* p = tmp;
    char* end = tmp + sizeof tmp;
    for (int c = 0; c < 4; ++c) {
      if (c == 3 && !field) break;
      double x = c < 3 ? mesh.positions[3 * v + static_cast<size_t>(c)] : field->values[v];
      if (!std::isfinite(x))
        throw InputError::inFile(path, "cannot write " + mesh.describeVertex(v) + ": non-finite " +
                                           (c < 3 ? "coordinate" : "value of field '" + field->name + "'"));
      if (c > 0) *p++ = ' ';
      p = formatValue(p, end, x);
    }
    *p++ = '\n';
    buffer.append(tmp, static_cast<size_t>(p - tmp));
    flushIfFull();
  }
  for (size_t t = 0; t < nt; ++t) {
    char* p = tmp;
    char* end = tmp + sizeof tmp;
    for (int c = 0; c < 4; ++c) {
      if (c > 0) *p++ = ' ';
      p = std::to_chars(p, end, mesh.tets[4 * t + static_cast<size_t>(c)]).ptr;
    }
    *p++ = '\n';
    buffer.append(tmp, static_cast<size_t>(p - tmp));
    flushIfFull();
  }
  file.write(buffer);
  file.commit();
}

}  // namespace photic
