#include "mesh/io/point_samples.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text_scanner.h"
#include "mesh/io/surface_read.h"

namespace photic {

namespace {

PointSamples readCsv(const std::string& path) {
  std::string bytes = readFileBytes(path);
  // An empty column ("1,,2") would vanish once commas become blanks: refuse it first.
  uint64_t line = 1;
  for (size_t i = 0; i < bytes.size(); ++i) {
    char c = bytes[i];
    if (c == '\n') ++line;
    if (c == '#') {
      while (i + 1 < bytes.size() && bytes[i + 1] != '\n') ++i;
      continue;
    }
    if (c != ',') continue;
    size_t prev = bytes.find_last_not_of(" \t\r", i - (i > 0));
    size_t next = bytes.find_first_not_of(" \t\r", i + 1);
    bool emptyBefore = i == 0 || prev == std::string::npos || bytes[prev] == ',' || bytes[prev] == '\n';
    bool emptyAfter = next == std::string::npos || bytes[next] == ',' || bytes[next] == '\n' || bytes[next] == '#';
    if (emptyBefore || emptyAfter) throw InputError::atLine(path, line, "an empty CSV column (expected x,y,z,value)");
  }
  for (char& c : bytes)
    if (c == ',') c = ' ';
  TextScanner s(bytes, path, '#');
  PointSamples out;
  s.skipSpace();
  if (!s.atEnd()) {
    // A header when the first line does not start with a number.
    size_t save = s.offset();
    std::string_view first = s.tryToken();
    bool numeric = first.find_first_not_of("0123456789+-.eE") == std::string_view::npos;
    if (!numeric) {
      std::vector<std::string_view> names{first};
      while (s.moreOnLine()) names.push_back(s.tryToken());
      if (names.size() != 4)
        s.fail("the CSV header names " + std::to_string(names.size()) + " columns, expected 4 (x,y,z,value)");
      out.valueName = std::string(names[3]);
    } else {
      s.seek(save);
    }
  }
  while (!s.atEnd()) {
    double x = s.number("x (CSV columns x,y,z,value)");
    uint64_t row = s.line();
    double v[3];
    const char* what[3] = {"y (CSV columns x,y,z,value)", "z (CSV columns x,y,z,value)", "value (CSV columns x,y,z,value)"};
    for (int k = 0; k < 3; ++k) {
      if (!s.moreOnLine()) s.failAt(row, "expected 4 columns (x,y,z,value), found " + std::to_string(k + 1));
      v[k] = s.number(what[k]);
    }
    if (s.moreOnLine()) s.failAt(row, "expected 4 columns (x,y,z,value), found more");
    out.positions.insert(out.positions.end(), {x, v[0], v[1]});
    out.values.push_back(v[2]);
  }
  if (out.values.empty()) throw InputError::inFile(path, "no samples (expected lines x,y,z,value)");
  return out;
}

PointSamples readPly(const std::string& path, const std::string& property) {
  PlyVertices ply = readPlyVertices(path);
  int x = ply.find("x"), y = ply.find("y"), z = ply.find("z");
  if (x < 0 || y < 0 || z < 0) throw InputError::inFile(path, "the PLY vertex element lacks an x, y or z property");
  int value = -1;
  if (!property.empty()) {
    value = ply.find(property);
    if (value < 0) throw InputError::inFile(path, "the PLY vertex element has no property '" + property + "'");
  } else {
    for (size_t i = 0; i < ply.names.size() && value < 0; ++i)
      if (int(i) != x && int(i) != y && int(i) != z) value = int(i);
    if (value < 0) throw InputError::inFile(path, "the PLY vertex element has no scalar property besides x, y, z");
  }
  PointSamples out;
  out.valueName = ply.names[size_t(value)];
  out.positions.resize(3 * ply.count);
  out.values = ply.columns[size_t(value)];
  for (size_t v = 0; v < ply.count; ++v) {
    out.positions[3 * v] = ply.columns[x][v];
    out.positions[3 * v + 1] = ply.columns[y][v];
    out.positions[3 * v + 2] = ply.columns[z][v];
  }
  if (out.values.empty()) throw InputError::inFile(path, "no samples (the vertex element is empty)");
  return out;
}

}  // namespace

PointSamples readPointSamples(const std::string& path, const std::string& property) {
  std::string ext = lowerExtension(path);
  if (ext == ".ply") return readPly(path, property);
  if (ext == ".csv" || ext == ".txt") {
    if (!property.empty() && property != "value")
      throw InputError::inFile(path, "a CSV file has one value column; --property applies to PLY files");
    return readCsv(path);
  }
  throw InputError::inFile(path, "unknown samples format '" + ext + "' (expected .csv or .ply)");
}

}  // namespace photic
