// VTK legacy files (.vtk), ASCII and BINARY (big-endian, as VTK writes them).
//
// Datasets: UNSTRUCTURED_GRID (cells of file versions up to 4.2, "CELLS n size", and of
// 5.x, OFFSETS + CONNECTIVITY), and the grids STRUCTURED_POINTS, STRUCTURED_GRID and
// RECTILINEAR_GRID, which are split into 5 tets per hexahedron (appendStructuredGridTets).
// POLYDATA holds no volume and is refused. Cells: see VtkCellCollector.
// Point data become fields: SCALARS (any number of components), VECTORS, NORMALS,
// TEXTURE_COORDINATES, TENSORS(6) and every numeric array of a FIELD. Cell data, lookup
// tables, colour scalars, id arrays, string and bit arrays and METADATA are read past.
#include <charconv>
#include <cmath>
#include <optional>

#include "core/byte_reader.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/text_scanner.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/vtk_common.h"

namespace photic {

namespace {

// A legacy array type: a number of one of VTK's types, or bits or strings, which photic
// reads past.
enum class Kind { Number, Bit, String };

struct ValueType {
  Kind kind;
  VtkValueType number;  // when kind is Number
  // Per value in a BINARY file (0 for bit and string arrays).
  int bytes() const { return kind == Kind::Number ? vtkValueBytes(number) : 0; }
};


std::optional<ValueType> parseValueType(std::string_view word) {
  struct Entry {
    const char* name;
    ValueType type;
  };
  // "long" is 8 bytes as VTK writes it on LP64 systems; vtkIdType is written as int.
  using V = VtkValueType;
  static constexpr Entry kTypes[] = {
      {"bit", {Kind::Bit, V::UInt8}},
      {"char", {Kind::Number, V::Int8}},
      {"signed_char", {Kind::Number, V::Int8}},
      {"unsigned_char", {Kind::Number, V::UInt8}},
      {"short", {Kind::Number, V::Int16}},
      {"unsigned_short", {Kind::Number, V::UInt16}},
      {"int", {Kind::Number, V::Int32}},
      {"unsigned_int", {Kind::Number, V::UInt32}},
      {"long", {Kind::Number, V::Int64}},
      {"unsigned_long", {Kind::Number, V::UInt64}},
      {"vtktypeint64", {Kind::Number, V::Int64}},
      {"vtktypeuint64", {Kind::Number, V::UInt64}},
      {"vtkidtype", {Kind::Number, V::Int32}},
      {"float", {Kind::Number, V::Float32}},
      {"double", {Kind::Number, V::Float64}},
      {"string", {Kind::String, V::UInt8}},
      {"utf8_string", {Kind::String, V::UInt8}},
  };
  for (const Entry& e : kTypes)
    if (equalsNoCase(word, e.name)) return e.type;
  return std::nullopt;
}

bool isNumeric(ValueType t) { return t.kind == Kind::Number; }

// Colours and lookup tables: floats in ASCII files, bytes in binary ones.
constexpr ValueType kFloats{Kind::Number, VtkValueType::Float32};
constexpr ValueType kBytes{Kind::Number, VtkValueType::UInt8};

enum class Dataset { Unstructured, StructuredPoints, StructuredGrid, Rectilinear };
enum class Section { None, Point, Cell };

constexpr uint64_t kMaxVertices = UINT32_MAX;  // tets index vertices with uint32
constexpr uint64_t kMaxComponents = 1 << 16;

class LegacyReader {
 public:
  explicit LegacyReader(const std::string& path)
      : data_(readFileBytes(path)), s_(data_, path), b_(data_, path, /*bigEndian=*/true) {
    mesh_.source = path;
  }

  RawMesh read() {
    readHeader();
    while (!s_.atEnd()) readKeyword();
    return finish();
  }

 private:
  const std::string& file() const { return mesh_.source; }

  void readHeader() {
    std::string_view first = s_.restOfLine();
    constexpr std::string_view kMagic = "# vtk DataFile Version";
    if (first.size() < kMagic.size() || !equalsNoCase(first.substr(0, kMagic.size()), kMagic))
      s_.failAt(1, data_.empty()
                       ? "empty file, expected the header '# vtk DataFile Version x.y'"
                       : "expected the header '# vtk DataFile Version x.y', found " + quoteToken(first));
    std::string_view version = first.substr(kMagic.size());
    while (!version.empty() && version.front() == ' ') version.remove_prefix(1);
    std::from_chars(version.data(), version.data() + version.size(), majorVersion_);
    s_.restOfLine();  // title
    std::string_view mode = s_.token("ASCII or BINARY");
    if (equalsNoCase(mode, "binary"))
      binary_ = true;
    else if (!equalsNoCase(mode, "ascii"))
      s_.fail("expected ASCII or BINARY on line 3, found " + quoteToken(mode));
    mesh_.locationIsByte = binary_;
    s_.expectWord("DATASET");
    std::string_view kind = s_.token("dataset type");
    if (equalsNoCase(kind, "unstructured_grid"))
      dataset_ = Dataset::Unstructured;
    else if (equalsNoCase(kind, "structured_points"))
      dataset_ = Dataset::StructuredPoints;
    else if (equalsNoCase(kind, "structured_grid"))
      dataset_ = Dataset::StructuredGrid;
    else if (equalsNoCase(kind, "rectilinear_grid"))
      dataset_ = Dataset::Rectilinear;
    else if (equalsNoCase(kind, "polydata"))
      s_.fail(
          "DATASET POLYDATA holds points, lines and surfaces, no volume cells; expected UNSTRUCTURED_GRID, "
          "STRUCTURED_POINTS, STRUCTURED_GRID or RECTILINEAR_GRID");
    else
      s_.fail("unsupported DATASET " + quoteToken(kind) +
              "; expected UNSTRUCTURED_GRID, STRUCTURED_POINTS, STRUCTURED_GRID or RECTILINEAR_GRID");
  }

  void readKeyword() {
    std::string_view word = s_.token("keyword");
    auto is = [&](const char* k) { return equalsNoCase(word, k); };
    const bool grid = dataset_ != Dataset::Unstructured;
    if (is("points") && (dataset_ == Dataset::Unstructured || dataset_ == Dataset::StructuredGrid)) {
      readPoints();
    } else if (is("cells") && !grid) {
      readCells();
    } else if (is("cell_types") && !grid) {
      readCellTypes();
    } else if (is("dimensions") && grid) {
      readDimensions();
    } else if ((is("origin") || is("spacing") || is("aspect_ratio")) &&
               dataset_ == Dataset::StructuredPoints) {
      double* target = is("origin") ? origin_ : spacing_;
      for (int c = 0; c < 3; ++c) target[c] = s_.number(is("origin") ? "origin coordinate" : "spacing");
    } else if ((is("x_coordinates") || is("y_coordinates") || is("z_coordinates")) &&
               dataset_ == Dataset::Rectilinear) {
      readCoordinates(std::tolower(static_cast<unsigned char>(word[0])) - 'x');
    } else if (is("point_data") || is("cell_data")) {
      section_ = is("point_data") ? Section::Point : Section::Cell;
      sectionLine_ = s_.line();
      sectionCount_ = s_.count(is("point_data") ? "number of points" : "number of cells", kMaxVertices * 8);
      if (section_ == Section::Point) {
        if (pointDataLine_ != 0) s_.fail("second POINT_DATA section");
        pointDataLine_ = sectionLine_;
        pointDataCount_ = sectionCount_;
      }
    } else if (is("field")) {
      readField();
    } else if (is("metadata")) {
      skipMetadata();
    } else if (section_ != Section::None && readAttribute(word)) {
      // done
    } else if (!word.empty() &&
               (std::isdigit(static_cast<unsigned char>(word[0])) || word[0] == '-' || word[0] == '.')) {
      s_.fail("found the number " + quoteToken(word) +
              " where a keyword was expected: the count in the last section header is smaller than its data");
    } else {
      s_.fail("unexpected keyword " + quoteToken(word) + " in a " + datasetName() + " file");
    }
  }

  const char* datasetName() const {
    switch (dataset_) {
      case Dataset::Unstructured:
        return "UNSTRUCTURED_GRID";
      case Dataset::StructuredPoints:
        return "STRUCTURED_POINTS";
      case Dataset::StructuredGrid:
        return "STRUCTURED_GRID";
      case Dataset::Rectilinear:
        return "RECTILINEAR_GRID";
    }
    return "";
  }

  ValueType valueType(const char* what) {
    std::string_view word = s_.token(what);
    std::optional<ValueType> t = parseValueType(word);
    if (!t)
      s_.fail(std::string("expected ") + what + " (float, double, int, unsigned_char, ...), found " +
              quoteToken(word));
    return *t;
  }

  // ---- reading arrays -------------------------------------------------------------

  // Moves from the end of a keyword line to the binary data after it (VTK reads the rest
  // of the line, then the bytes).
  void beginBinary() {
    s_.restOfLine();
    b_.seek(s_.offset());
  }
  void endBinary() { s_.seek(b_.offset()); }

  // Reads n numeric values into out, `group` values per tuple (a vertex's coordinates).
  // locations, when given, gets the line (ASCII) or byte offset (BINARY) of each tuple.
  void readNumbers(ValueType t, uint64_t n, std::vector<double>& out, const char* what, uint64_t group = 1,
                   std::vector<uint64_t>* locations = nullptr) {
    if (!isNumeric(t)) s_.fail(std::string(what) + " must be numeric, not a bit or string array");
    if (binary_) {
      beginBinary();
      b_.checkFits(n, static_cast<uint64_t>(t.bytes()), what);
      out.resize(n);
      if (locations)
        for (uint64_t i = 0; i < n; i += group) locations->push_back(b_.offset() + i * t.bytes());
      readVtkValues(b_, t.number, out.data(), n, what);
      for (uint64_t i = 0; i < n; ++i)
        if (!std::isfinite(out[i]))
          b_.failAt(b_.offset() - (n - i) * t.bytes(),
                    std::string(what) + " of tuple " + std::to_string(i / group) + " is " +
                        (std::isnan(out[i]) ? "NaN" : "infinite") + ", expected a finite number");
      endBinary();
    } else {
      s_.checkFits(n, 1, what);
      out.resize(n);
      for (uint64_t i = 0; i < n; ++i) {
        out[i] = s_.number(what);
        if (locations && i % group == 0) locations->push_back(s_.line());
      }
    }
  }

  // Reads past n values of type t.
  void skipValues(ValueType t, uint64_t n, const char* what) {
    if (binary_) {
      beginBinary();
      if (t.kind == Kind::Bit) {
        b_.skip((n + 7) / 8, what);
      } else if (t.kind == Kind::String) {
        // Each string: a length whose size the top two bits of its first byte give.
        for (uint64_t i = 0; i < n; ++i) {
          uint8_t first = b_.read<uint8_t>(what);
          uint64_t length = first & 0x3f;
          int more = (first >> 6) == 3 ? 0 : (first >> 6) == 2 ? 1 : (first >> 6) == 1 ? 3 : 7;
          for (int k = 0; k < more; ++k) length = (length << 8) | b_.read<uint8_t>(what);
          b_.skip(length, what);
        }
      } else {
        b_.checkFits(n, static_cast<uint64_t>(t.bytes()), what);
        b_.skip(n * t.bytes(), what);
      }
      endBinary();
    } else if (t.kind == Kind::String) {
      s_.restOfLine();
      for (uint64_t i = 0; i < n; ++i) {
        if (s_.remaining() == 0)
          s_.fail(std::string("expected ") + what + " (a string per line), found end of file");
        s_.restOfLine();
      }
    } else {
      s_.checkFits(n, 1, what);
      for (uint64_t i = 0; i < n; ++i) s_.token(what);
    }
  }

  // An array of tuples x components of a point or cell section: kept as fields when it
  // is numeric point data, read past otherwise.
  void readSectionArray(const std::string& name, ValueType t, uint64_t components, const char* what) {
    if (components == 0 || components > kMaxComponents)
      s_.fail(std::string(what) + " '" + name + "' has " + std::to_string(components) + " components");
    const uint64_t n = sectionCount_ * components;
    if (section_ != Section::Point) {
      skipValues(t, n, what);
      ignoredCellArrays_.push_back(name);
      return;
    }
    if (!isNumeric(t)) {
      skipValues(t, n, what);
      mesh_.notes.push_back("ignored point array '" + name + "' (not numeric)");
      return;
    }
    std::vector<double> values;
    readNumbers(t, n, values, what, components);
    addVtkPointArray(mesh_, name, components, std::move(values));
  }

  // One of the attribute keywords of a POINT_DATA or CELL_DATA section; false if word is none.
  bool readAttribute(std::string_view word) {
    auto is = [&](const char* k) { return equalsNoCase(word, k); };
    if (is("scalars")) {
      std::string name = decodeVtkName(s_.token("scalars name"));
      ValueType t = valueType("scalars type");
      std::string_view next = s_.token("LOOKUP_TABLE");
      uint64_t components = 1;
      if (!equalsNoCase(next, "lookup_table")) {
        uint64_t c = 0;
        auto [p, ec] = std::from_chars(next.data(), next.data() + next.size(), c);
        if (ec != std::errc() || p != next.data() + next.size() || c < 1 || c > 4)
          s_.fail("expected the number of components (1 to 4) or LOOKUP_TABLE, found " + quoteToken(next));
        components = c;
        s_.expectWord("LOOKUP_TABLE");
      }
      s_.token("lookup table name");
      readSectionArray(name, t, components, "scalars");
    } else if (is("vectors") || is("normals")) {
      std::string name = decodeVtkName(s_.token("array name"));
      readSectionArray(name, valueType("array type"), 3, is("vectors") ? "vectors" : "normals");
    } else if (is("tensors") || is("tensors6")) {
      std::string name = decodeVtkName(s_.token("array name"));
      readSectionArray(name, valueType("array type"), is("tensors") ? 9 : 6, "tensors");
    } else if (is("texture_coordinates")) {
      std::string name = decodeVtkName(s_.token("array name"));
      uint64_t dim = s_.count("texture coordinate dimension", 3);
      if (dim < 1) s_.fail("texture coordinate dimension must be 1, 2 or 3");
      readSectionArray(name, valueType("array type"), dim, "texture coordinates");
    } else if (is("color_scalars")) {
      s_.token("color scalars name");
      uint64_t components = s_.count("number of colour components", 4);
      skipValues(binary_ ? kBytes : kFloats, sectionCount_ * components, "colour scalars");
    } else if (is("lookup_table")) {
      s_.token("lookup table name");
      uint64_t size = s_.count("lookup table size", kMaxVertices);
      skipValues(binary_ ? kBytes : kFloats, size * 4, "lookup table");
    } else if (is("global_ids") || is("pedigree_ids") || is("edge_flags")) {
      s_.token("array name");
      skipValues(valueType("array type"), sectionCount_, "id array");
    } else {
      return false;
    }
    return true;
  }

  // FIELD name n, then n arrays "name components tuples type" (or NULL_ARRAY).
  void readField() {
    s_.token("field name");
    uint64_t arrays = s_.count("number of field arrays", 1 << 20);
    for (uint64_t a = 0; a < arrays; ++a) {
      std::string_view raw = s_.token("field array name");
      if (raw == "NULL_ARRAY") continue;
      std::string name = decodeVtkName(raw);
      uint64_t components = s_.count("number of components", kMaxComponents);
      uint64_t tuplesLine = s_.line();
      uint64_t tuples = s_.count("number of tuples", kMaxVertices * 8);
      ValueType t = valueType("field array type");
      if (section_ == Section::None) {  // field data of the whole dataset
        skipValues(t, tuples * components, "field array");
        continue;
      }
      if (tuples != sectionCount_)
        s_.failAt(tuplesLine, "field array '" + name + "' has " + std::to_string(tuples) +
                                  " tuples, but the " +
                                  (section_ == Section::Point ? "POINT_DATA" : "CELL_DATA") +
                                  " section has " + std::to_string(sectionCount_));
      readSectionArray(name, t, components, "field array");
    }
  }

  // METADATA: lines up to an empty one (component names, information keys).
  void skipMetadata() {
    s_.restOfLine();
    while (s_.remaining() > 0) {
      std::string_view line = s_.restOfLine();
      if (line.find_first_not_of(" \t\r") == std::string_view::npos) break;
    }
  }

  // ---- geometry -------------------------------------------------------------------

  void readPoints() {
    if (pointsLine_ != 0) s_.fail("second POINTS section");
    pointsLine_ = s_.line();
    pointCount_ = s_.count("number of points", kMaxVertices);
    ValueType t = valueType("points type");
    mesh_.vertexLocation.clear();
    readNumbers(t, pointCount_ * 3, mesh_.positions, "point coordinates", 3, &mesh_.vertexLocation);
  }

  void readDimensions() {
    for (int c = 0; c < 3; ++c) dims_[c] = s_.count("grid dimension", kMaxVertices);
    uint64_t n = dims_[0] * dims_[1] * dims_[2];
    if (dims_[0] == 0 || dims_[1] == 0 || dims_[2] == 0 || n > kMaxVertices)
      s_.fail("grid DIMENSIONS " + std::to_string(dims_[0]) + " " + std::to_string(dims_[1]) + " " +
              std::to_string(dims_[2]) + " give no points or more than " + std::to_string(kMaxVertices));
    haveDims_ = true;
  }

  void readCoordinates(int axis) {
    uint64_t n = s_.count("number of coordinates", kMaxVertices);
    ValueType t = valueType("coordinates type");
    readNumbers(t, n, coords_[axis], "grid coordinates");
  }

  // Converts an index read from the file to uint32, or fails at the element.
  uint32_t vertexIndex(double v, uint64_t location) {
    if (!(v >= 0 && v <= static_cast<double>(kMaxVertices)) || v != std::floor(v))
      fail(location, "vertex index " + formatNumber(v) + " is not a valid point index");
    return static_cast<uint32_t>(v);
  }

  static std::string formatNumber(double v) {
    char buf[32];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, p);
  }

  [[noreturn]] void fail(uint64_t location, const std::string& message) {
    if (binary_) throw InputError::atByte(file(), location, message);
    throw InputError::atLine(file(), location, message);
  }

  void readCells() {
    if (cellsLine_ != 0) s_.fail("second CELLS section");
    cellsLine_ = s_.line();
    if (majorVersion_ >= 5) {
      readCellsV5();
      return;
    }
    const uint64_t n = s_.count("number of cells", kMaxVertices * 8);
    const uint64_t size = s_.count("CELLS size (number of values)", uint64_t{1} << 40);
    if (n > size)
      s_.fail("CELLS says " + std::to_string(n) + " cells in " + std::to_string(size) + " values");
    cellStart_.reserve(n + 1);
    cellLocation_.reserve(n);
    cellStart_.push_back(0);
    uint64_t used = 0;
    if (binary_) {
      beginBinary();
      b_.checkFits(size, 4, "cell values");
      cellNodes_.reserve(size - n);
      for (uint64_t c = 0; c < n; ++c) {
        cellLocation_.push_back(b_.offset());
        int32_t count = b_.read<int32_t>("number of points of a cell");
        if (count < 0 || used + 1 + static_cast<uint64_t>(count) > size)
          b_.failAt(cellLocation_.back(), "cell " + std::to_string(c) + " has " + std::to_string(count) +
                                              " points, more than the CELLS size " + std::to_string(size) +
                                              " leaves");
        used += 1 + static_cast<uint64_t>(count);
        for (int32_t k = 0; k < count; ++k) {
          const int32_t v = b_.read<int32_t>("cell point index");
          cellNodes_.push_back(vertexIndex(v, b_.offset() - 4));
        }
        cellStart_.push_back(cellNodes_.size());
      }
      endBinary();
    } else {
      s_.checkFits(size, 1, "cell values");
      cellNodes_.reserve(size - n);
      for (uint64_t c = 0; c < n; ++c) {
        int64_t count = s_.integer("number of points of a cell");
        cellLocation_.push_back(s_.line());
        if (count < 0 || used + 1 + static_cast<uint64_t>(count) > size)
          s_.fail("cell " + std::to_string(c) + " has " + std::to_string(count) +
                  " points, more than the CELLS size " + std::to_string(size) + " leaves");
        used += 1 + static_cast<uint64_t>(count);
        for (int64_t k = 0; k < count; ++k) {
          const int64_t v = s_.integer("cell point index");
          cellNodes_.push_back(vertexIndex(static_cast<double>(v), s_.line()));
        }
        cellStart_.push_back(cellNodes_.size());
      }
    }
    if (used != size)
      fail(cellLocation_.empty() ? cellsLine_ : cellLocation_.back(),
           "CELLS size says " + std::to_string(size) + " values, but the " + std::to_string(n) +
               " cells hold " + std::to_string(used));
  }

  // File version 5: "CELLS offsets connectivity", then OFFSETS and CONNECTIVITY arrays.
  void readCellsV5() {
    const uint64_t offsetCount = s_.count("number of offsets", kMaxVertices * 8 + 1);
    const uint64_t connCount = s_.count("connectivity size", uint64_t{1} << 40);
    if (offsetCount == 0) {
      cellStart_ = {0};
      return;
    }
    s_.expectWord("OFFSETS");
    ValueType offType = valueType("offsets type");
    std::vector<double> offsets;
    readNumbers(offType, offsetCount, offsets, "cell offsets");
    cellStart_.resize(offsetCount);
    for (uint64_t i = 0; i < offsetCount; ++i) {
      double v = offsets[i];
      double prev = i ? offsets[i - 1] : 0;
      if (v != std::floor(v) || v < prev || v > static_cast<double>(connCount) || (i == 0 && v != 0))
        s_.fail("cell offset " + std::to_string(i) + " is " + formatNumber(v) +
                ": offsets must start at 0 and grow up to the connectivity size " +
                std::to_string(connCount));
      cellStart_[i] = static_cast<uint64_t>(v);
    }
    if (cellStart_.back() != connCount)
      s_.fail("the last cell offset is " + std::to_string(cellStart_.back()) + ", but CELLS says " +
              std::to_string(connCount) + " connectivity values");
    s_.expectWord("CONNECTIVITY");
    ValueType connType = valueType("connectivity type");
    if (!isNumeric(connType)) s_.fail("connectivity must be numeric");
    const uint64_t cells = offsetCount - 1;
    cellLocation_.resize(cells);
    cellNodes_.resize(connCount);
    if (binary_) {
      std::vector<double> values;
      readNumbers(connType, connCount, values, "connectivity");
      const uint64_t start = b_.offset() - connCount * connType.bytes();
      for (uint64_t c = 0; c < cells; ++c) cellLocation_[c] = start + cellStart_[c] * connType.bytes();
      for (uint64_t j = 0; j < connCount; ++j)
        cellNodes_[j] = vertexIndex(values[j], start + j * connType.bytes());
    } else {
      s_.checkFits(connCount, 1, "connectivity");
      uint64_t c = 0;
      for (uint64_t j = 0; j < connCount; ++j) {
        double v = s_.number("connectivity");
        while (c < cells && cellStart_[c] == j) cellLocation_[c++] = s_.line();
        cellNodes_[j] = vertexIndex(v, s_.line());
      }
    }
  }

  void readCellTypes() {
    if (typesLine_ != 0) s_.fail("second CELL_TYPES section");
    typesLine_ = s_.line();
    const uint64_t n = s_.count("number of cell types", kMaxVertices * 8);
    readNumbers({Kind::Number, VtkValueType::Int32}, n, cellTypes_, "cell types");
  }

  // ---- the whole file -------------------------------------------------------------

  RawMesh finish() {
    if (dataset_ == Dataset::Unstructured)
      finishUnstructured();
    else
      finishGrid();
    if (pointDataLine_ != 0 && pointDataCount_ != mesh_.vertexCount())
      s_.failAt(pointDataLine_, "POINT_DATA " + std::to_string(pointDataCount_) + " does not match the " +
                                    std::to_string(mesh_.vertexCount()) + " points");
    if (!ignoredCellArrays_.empty()) {
      std::string names;
      for (const std::string& n : ignoredCellArrays_) names += (names.empty() ? "" : ", ") + n;
      mesh_.notes.push_back("ignored cell data (photic uses point data): " + names);
    }
    return std::move(mesh_);
  }

  void finishUnstructured() {
    if (pointsLine_ == 0) throw InputError::inFile(file(), "no POINTS section");
    if (cellsLine_ == 0) throw InputError::inFile(file(), "no CELLS section");
    if (typesLine_ == 0) throw InputError::inFile(file(), "no CELL_TYPES section");
    const uint64_t cells = cellStart_.size() - 1;
    if (cellTypes_.size() != cells)
      s_.failAt(typesLine_, "CELL_TYPES has " + std::to_string(cellTypes_.size()) +
                                " entries, but CELLS has " + std::to_string(cells) + " cells");
    VtkCellCollector collector(mesh_, pointCount_);
    for (uint64_t c = 0; c < cells; ++c) {
      std::string problem =
          collector.add(static_cast<int64_t>(cellTypes_[c]), cellNodes_.data() + cellStart_[c],
                        cellStart_[c + 1] - cellStart_[c], cellLocation_[c]);
      if (!problem.empty()) fail(cellLocation_[c], "cell " + std::to_string(c) + " " + problem);
    }
    collector.finish();
  }

  void finishGrid() {
    if (!haveDims_)
      throw InputError::inFile(file(), "no DIMENSIONS in the " + std::string(datasetName()) + " header");
    const uint64_t n = dims_[0] * dims_[1] * dims_[2];
    if (dataset_ == Dataset::StructuredGrid) {
      if (pointsLine_ == 0) throw InputError::inFile(file(), "no POINTS section");
      if (pointCount_ != n)
        s_.failAt(pointsLine_, "POINTS has " + std::to_string(pointCount_) + " points, DIMENSIONS gives " +
                                   std::to_string(n));
    } else {
      mesh_.positions.resize(3 * n);
      if (dataset_ == Dataset::Rectilinear)
        for (int c = 0; c < 3; ++c)
          if (coords_[c].size() != dims_[c])
            throw InputError::inFile(file(), std::string(1, static_cast<char>('X' + c)) +
                                                 "_COORDINATES has " + std::to_string(coords_[c].size()) +
                                                 " values, DIMENSIONS gives " + std::to_string(dims_[c]));
      uint64_t v = 0;
      for (uint64_t k = 0; k < dims_[2]; ++k)
        for (uint64_t j = 0; j < dims_[1]; ++j)
          for (uint64_t i = 0; i < dims_[0]; ++i, ++v) {
            const uint64_t ijk[3] = {i, j, k};
            for (int c = 0; c < 3; ++c)
              mesh_.positions[3 * v + c] = dataset_ == Dataset::Rectilinear
                                               ? coords_[c][ijk[c]]
                                               : origin_[c] + spacing_[c] * static_cast<double>(ijk[c]);
          }
    }
    appendStructuredGridTets(static_cast<uint32_t>(dims_[0]), static_cast<uint32_t>(dims_[1]),
                             static_cast<uint32_t>(dims_[2]), mesh_.tets);
    if (mesh_.tets.empty())
      throw InputError::inFile(file(), "the grid has DIMENSIONS " + std::to_string(dims_[0]) + " " +
                                           std::to_string(dims_[1]) + " " + std::to_string(dims_[2]) +
                                           ": no volume cells (every dimension must be at least 2)");
    mesh_.notes.push_back("split " + std::to_string(mesh_.tetCount() / 5) + " grid cells into " +
                          std::to_string(mesh_.tetCount()) + " tets (5 per cell)");
  }

  std::string data_;
  TextScanner s_;
  ByteReader b_;
  RawMesh mesh_;
  bool binary_ = false;
  int majorVersion_ = 0;
  Dataset dataset_ = Dataset::Unstructured;

  Section section_ = Section::None;
  uint64_t sectionCount_ = 0, sectionLine_ = 0;
  uint64_t pointDataLine_ = 0, pointDataCount_ = 0;
  std::vector<std::string> ignoredCellArrays_;

  uint64_t pointsLine_ = 0, pointCount_ = 0;
  uint64_t cellsLine_ = 0, typesLine_ = 0;
  std::vector<uint64_t> cellStart_;  // cell c has nodes cellNodes_[cellStart_[c] .. cellStart_[c+1])
  std::vector<uint32_t> cellNodes_;
  std::vector<uint64_t> cellLocation_;  // line or byte of each cell
  std::vector<double> cellTypes_;

  bool haveDims_ = false;
  uint64_t dims_[3] = {0, 0, 0};
  double origin_[3] = {0, 0, 0}, spacing_[3] = {1, 1, 1};
  std::vector<double> coords_[3];
};

}  // namespace

RawMesh readVtkLegacy(const std::string& path) { return LegacyReader(path).read(); }

}  // namespace photic
