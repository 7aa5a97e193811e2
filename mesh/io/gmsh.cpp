// Gmsh .msh reader: MSH 2.x (2.0-2.2) and 4.0/4.1, ASCII and binary.
//
// Sections read: $MeshFormat, $Nodes, $Elements, $NodeData. Every other section
// ($PhysicalNames, $Entities, $PartitionedEntities, $Periodic, $ElementData, ...) is
// skipped by scanning to its $End marker.
//
// Node tags are arbitrary positive integers (possibly sparse, in any order); vertices are
// numbered 0, 1, ... in order of appearance in $Nodes. Elements: 4-node tets are kept;
// hexahedra, prisms and pyramids are split with splitCell(); points, lines, triangles and
// quadrangles are ignored (one note counts them); higher-order and unknown element types
// are refused. $NodeData: per name, the first block's time step is kept; 1 component ->
// a field named by the string tag, 3 components -> name_x, name_y, name_z, otherwise
// name_0, name_1, ...
//
// In ASCII files every error names the line; in binary files the byte offset (also for the
// few ASCII header lines between binary blocks). RawMesh locations: the line (ASCII) or
// byte offset (binary) of each node's record (MSH 4.1: of its coordinates, which follow the
// block's tags) and of the element each tet came from (all tets of a split cell share it).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/byte_reader.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/text_scanner.h"
#include "mesh/io/cell_split.h"
#include "mesh/io/mesh_io.h"

namespace photic {

namespace {

enum class MshVersion { V2, V40, V41 };

enum class ElemKind { Tet, Split, Ignored, NonLinear, Unknown };

struct ElemType {
  ElemKind kind;
  int nodes;         // node count for Tet, Split and Ignored
  CellShape shape;   // for Split
  const char* name;  // for messages; may be null for NonLinear
};

// Gmsh's element type numbers (gmsh.info, "MSH file format", elm-type).
const char* nonLinearName(int64_t type) {
  switch (type) {
    case 8: return "3-node second-order line";
    case 9: return "6-node second-order triangle";
    case 10: return "9-node second-order quadrangle";
    case 11: return "10-node second-order tetrahedron";
    case 12: return "27-node second-order hexahedron";
    case 13: return "18-node second-order prism";
    case 14: return "14-node second-order pyramid";
    case 16: return "8-node second-order quadrangle";
    case 17: return "20-node second-order hexahedron";
    case 18: return "15-node second-order prism";
    case 19: return "13-node second-order pyramid";
    case 20: return "9-node third-order incomplete triangle";
    case 21: return "10-node third-order triangle";
    case 22: return "12-node fourth-order incomplete triangle";
    case 23: return "15-node fourth-order triangle";
    case 24: return "15-node fifth-order incomplete triangle";
    case 25: return "21-node fifth-order triangle";
    case 26: return "4-node third-order line";
    case 27: return "5-node fourth-order line";
    case 28: return "6-node fifth-order line";
    case 29: return "20-node third-order tetrahedron";
    case 30: return "35-node fourth-order tetrahedron";
    case 31: return "56-node fifth-order tetrahedron";
    case 92: return "64-node third-order hexahedron";
    case 93: return "125-node fourth-order hexahedron";
    default: return nullptr;
  }
}

// Gmsh numbers its element types 1..140 or so; anything else is not a Gmsh element.
constexpr int64_t kLastGmshType = 140;

ElemType elementType(int64_t type) {
  switch (type) {
    case 4: return {ElemKind::Tet, 4, CellShape::Tet, "tetrahedron"};
    case 5: return {ElemKind::Split, 8, CellShape::Hexahedron, "hexahedron"};
    case 6: return {ElemKind::Split, 6, CellShape::Wedge, "prism"};
    case 7: return {ElemKind::Split, 5, CellShape::Pyramid, "pyramid"};
    case 15: return {ElemKind::Ignored, 1, CellShape::Tet, "point"};
    case 1: return {ElemKind::Ignored, 2, CellShape::Tet, "line"};
    case 2: return {ElemKind::Ignored, 3, CellShape::Tet, "triangle"};
    case 3: return {ElemKind::Ignored, 4, CellShape::Tet, "quadrangle"};
    default: break;
  }
  if (type >= 1 && type <= kLastGmshType) return {ElemKind::NonLinear, 0, CellShape::Tet, nonLinearName(type)};
  return {ElemKind::Unknown, 0, CellShape::Tet, nullptr};
}

std::string refusedTypeMessage(int64_t elemTag, int64_t type, const ElemType& et) {
  std::string head = "element " + std::to_string(elemTag) + ": ";
  if (et.kind == ElemKind::Unknown) return head + "unknown element type " + std::to_string(type);
  std::string what = et.name ? "higher-order element type " + std::to_string(type) + " (" + et.name + ")"
                             : "element type " + std::to_string(type) + " (higher-order or special Gmsh element)";
  return head + what +
         " is not supported; photic reads linear elements only (4-node tetrahedra, 8-node hexahedra, "
         "6-node prisms, 5-node pyramids; points, lines, triangles and quadrangles are ignored)";
}

std::string_view trim(std::string_view s) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

bool parseInt(std::string_view s, int64_t& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

// Maps Gmsh node tags to 0-based vertex indices (order of appearance). Dense tags use a
// direct table, sparse ones (4.1 allows any size_t) a sorted array.
class NodeTagMap {
 public:
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

  void reserve(size_t n) { tags_.reserve(n); }
  void add(uint64_t tag) { tags_.push_back(tag); }
  size_t size() const { return tags_.size(); }

  // Builds the lookup. Returns the index of a node whose tag was already used (and in
  // firstIndex the earlier one, in dupTag the tag), or kNone.
  uint32_t build(uint32_t& firstIndex, uint64_t& dupTag) {
    uint64_t maxTag = 0;
    for (uint64_t t : tags_) maxTag = std::max(maxTag, t);
    dense_ = maxTag <= 4 * static_cast<uint64_t>(tags_.size()) + 1024;
    if (dense_) {
      table_.assign(static_cast<size_t>(maxTag) + 1, kNone);
      for (size_t i = 0; i < tags_.size(); ++i) {
        uint32_t& slot = table_[tags_[i]];
        if (slot != kNone) {
          firstIndex = slot;
          dupTag = tags_[i];
          return static_cast<uint32_t>(i);
        }
        slot = static_cast<uint32_t>(i);
      }
    } else {
      sorted_.resize(tags_.size());
      for (size_t i = 0; i < tags_.size(); ++i) sorted_[i] = {tags_[i], static_cast<uint32_t>(i)};
      std::sort(sorted_.begin(), sorted_.end());
      for (size_t i = 1; i < sorted_.size(); ++i)
        if (sorted_[i].first == sorted_[i - 1].first) {
          firstIndex = std::min(sorted_[i - 1].second, sorted_[i].second);
          dupTag = sorted_[i].first;
          return std::max(sorted_[i - 1].second, sorted_[i].second);
        }
    }
    std::vector<uint64_t>().swap(tags_);
    return kNone;
  }

  uint32_t find(uint64_t tag) const {
    if (dense_) return tag < table_.size() ? table_[tag] : kNone;
    auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::pair<uint64_t, uint32_t>{tag, 0});
    return it != sorted_.end() && it->first == tag ? it->second : kNone;
  }

 private:
  std::vector<uint64_t> tags_;
  bool dense_ = true;
  std::vector<uint32_t> table_;
  std::vector<std::pair<uint64_t, uint32_t>> sorted_;
};

// One $NodeData name: the values of its first time step, merged over the blocks of that
// step (a partitioned file writes one block per partition). Entries are kept as read, so
// storage grows with the file, not with (number of names) x (number of vertices); dense
// per-vertex arrays are made at the end, only for names whose values cover every vertex.
struct FieldGroup {
  std::string name;
  int64_t step = 0;
  int components = 1;
  std::vector<uint32_t> vertex;  // one per entry
  std::vector<double> values;    // components per entry
  int ignoredBlocks = 0;
};

class GmshReader {
 public:
  GmshReader(const std::string& path, std::string_view data) : path_(path), text_(data, path), bin_(data, path) {
    mesh_.source = path;
  }

  RawMesh read() {
    if (text_.data().substr(0, 3) == "\xEF\xBB\xBF") text_.seek(3);  // UTF-8 byte order mark
    readMeshFormat();
    while (true) {
      text_.skipSpace();
      if (text_.remaining() == 0) break;
      Line l = nextLine("a section header");
      if (l.text.empty() || l.text[0] != '$')
        failAt(l.where, "expected a section header such as $Nodes or $Elements, found " + quoteToken(l.text));
      std::string_view name = l.text.substr(1);
      if (name == "Nodes") {
        readNodes(l.where);
      } else if (name == "Elements") {
        readElements(l.where);
      } else if (name == "NodeData") {
        readNodeData(l.where);
      } else if (name == "MeshFormat") {
        failAt(l.where, "a second $MeshFormat section");
      } else if (name.empty() || name.substr(0, 3) == "End") {
        failAt(l.where, "unexpected " + quoteToken(l.text) + " without its opening section");
      } else {
        skipSection(name, l.where);
      }
    }
    finish();
    return std::move(mesh_);
  }

 private:
  struct Line {
    std::string_view text;
    uint64_t where;  // line number (ASCII file) or byte offset (binary file)
  };

  [[noreturn]] void failAt(uint64_t where, const std::string& message) const {
    if (binary_) throw InputError::atByte(path_, where, message);
    throw InputError::atLine(path_, where, message);
  }

  // The next non-blank line, trimmed.
  Line nextLine(const char* what) {
    text_.skipSpace();
    uint64_t where = binary_ ? text_.offset() : text_.currentLine();
    if (text_.remaining() == 0) failAt(where, std::string("expected ") + what + ", found end of file");
    std::string_view t = trim(text_.restOfLine());
    return {t, where};
  }

  void expectEnd(std::string_view section, const char* hint) {
    Line l = nextLine(("$End" + std::string(section)).c_str());
    if (l.text != "$End" + std::string(section))
      failAt(l.where, "expected $End" + std::string(section) + ", found " + quoteToken(l.text) + hint);
  }

  // A header line holding one integer in [0, maxValue].
  uint64_t lineCount(const char* what, uint64_t maxValue) {
    Line l = nextLine(what);
    int64_t v = 0;
    if (!parseInt(l.text, v) || v < 0)
      failAt(l.where, std::string("expected ") + what + " (a non-negative integer), found " + quoteToken(l.text));
    if (static_cast<uint64_t>(v) > maxValue)
      failAt(l.where, std::string(what) + " " + std::to_string(v) + " exceeds the limit " + std::to_string(maxValue));
    return static_cast<uint64_t>(v);
  }

  // Binary data starts right after the header line just read.
  void toBinary() { bin_.seek(text_.offset()); }
  void toText() { text_.seek(bin_.offset()); }

  uint64_t binSize(const char* what) {
    if (sizeT_ == 4) return bin_.read<uint32_t>(what);
    return bin_.read<uint64_t>(what);
  }

  double binCoord(const char* what) {
    size_t at = bin_.offset();
    double v = bin_.read<double>(what);
    if (!std::isfinite(v)) failAt(at, std::string("expected ") + what + " (a finite number), found NaN or Inf");
    return v;
  }

  uint64_t asciiTag(const char* what) {
    return text_.count(what, static_cast<uint64_t>(std::numeric_limits<int64_t>::max()));
  }

  void readMeshFormat() {
    text_.skipSpace();
    if (text_.remaining() == 0)
      failAt(text_.currentLine(), "empty file: expected a Gmsh mesh starting with $MeshFormat");
    Line l = nextLine("$MeshFormat");
    if (l.text.substr(0, 4) == "$NOD" || l.text.substr(0, 4) == "$NOE")
      failAt(l.where, "this is an MSH version 1 file ($NOD/$ELM sections), which is not supported; "
                      "expected $MeshFormat (MSH 2.2, 4.0 or 4.1)");
    if (l.text != "$MeshFormat")
      failAt(l.where, "expected $MeshFormat (a Gmsh .msh file starts with it), found " + quoteToken(l.text));
    Line f = nextLine("the format line 'version file-type data-size'");
    std::vector<std::string_view> w = words(f.text);
    if (w.size() != 3)
      failAt(f.where, "expected the format line 'version file-type data-size' (three values), found " +
                          quoteToken(f.text));
    if (w[0] == "2" || w[0] == "2.0" || w[0] == "2.1" || w[0] == "2.2")
      version_ = MshVersion::V2;
    else if (w[0] == "4" || w[0] == "4.0")
      version_ = MshVersion::V40;
    else if (w[0] == "4.1")
      version_ = MshVersion::V41;
    else
      failAt(f.where, "unsupported MSH version " + quoteToken(w[0]) + " (expected 2.2, 4.0 or 4.1)");
    int64_t fileType = 0, dataSize = 0;
    if (!parseInt(w[1], fileType) || (fileType != 0 && fileType != 1))
      failAt(f.where, "expected file-type 0 (ASCII) or 1 (binary), found " + quoteToken(w[1]));
    if (!parseInt(w[2], dataSize))
      failAt(f.where, "expected data-size (an integer), found " + quoteToken(w[2]));
    if (fileType == 1) {
      if (version_ == MshVersion::V2 && dataSize != 8)
        failAt(f.where, "binary MSH 2 needs data-size 8 (sizeof(double)), found " + std::to_string(dataSize));
      if (version_ != MshVersion::V2 && dataSize != 4 && dataSize != 8)
        failAt(f.where, "binary MSH 4 needs data-size 4 or 8 (sizeof(size_t)), found " + std::to_string(dataSize));
      sizeT_ = static_cast<size_t>(dataSize);
      binary_ = true;
      mesh_.locationIsByte = true;
      toBinary();
      size_t at = bin_.offset();
      uint32_t one = bin_.read<uint32_t>("the byte-order integer 1");
      if (one == 0x01000000u)
        bin_.setBigEndian(true);
      else if (one != 1)
        failAt(at, "expected the integer 1 in binary (byte-order mark), found bytes that are neither little- nor "
                   "big-endian 1");
      toText();
    }
    expectEnd("MeshFormat", "");
  }

  void skipSection(std::string_view name, uint64_t where) {
    std::string end = "$End" + std::string(name);
    size_t at = text_.data().find(end, text_.offset());
    if (at == std::string_view::npos)
      failAt(where, "section $" + std::string(name) + " is not closed: expected " + end + " before the end of the file");
    text_.seek(at);
    nextLine(end.c_str());
  }

  // ---- $Nodes -----------------------------------------------------------------------

  void addNode(uint64_t tag, double x, double y, double z, uint64_t where) {
    nodes_.add(tag);
    mesh_.positions.insert(mesh_.positions.end(), {x, y, z});
    mesh_.vertexLocation.push_back(where);
  }

  void readNodes(uint64_t where) {
    if (haveNodes_) failAt(where, "a second $Nodes section (photic reads files with one $Nodes section)");
    haveNodes_ = true;
    constexpr uint64_t kMaxNodes = std::numeric_limits<uint32_t>::max() - 1;
    if (version_ == MshVersion::V2) {
      uint64_t n = lineCount("the number of nodes", kMaxNodes);
      reserveNodes(n, binary_ ? 28 : 8);
      if (binary_) {
        toBinary();
        for (uint64_t i = 0; i < n; ++i) {
          size_t at = bin_.offset();
          int32_t tag = bin_.read<int32_t>("node tag");
          if (tag < 0) failAt(at, "expected a positive node tag, found " + std::to_string(tag));
          double x = binCoord("x"), y = binCoord("y"), z = binCoord("z");
          addNode(static_cast<uint64_t>(tag), x, y, z, at);
        }
        toText();
      } else {
        for (uint64_t i = 0; i < n; ++i) {
          uint64_t tag = asciiTag("node tag");
          uint64_t line = text_.line();
          double x = text_.number("x"), y = text_.number("y"), z = text_.number("z");
          addNode(tag, x, y, z, line);
        }
      }
    } else {
      const bool v41 = version_ == MshVersion::V41;
      uint64_t blocks = 0, n = 0;
      if (binary_) {
        toBinary();
        blocks = binSize("number of node blocks");
        n = binSize("number of nodes");
        if (v41) {
          binSize("minimum node tag");
          binSize("maximum node tag");
        }
        if (n > kMaxNodes) failAt(bin_.offset(), std::to_string(n) + " nodes exceed the limit " + std::to_string(kMaxNodes));
        bin_.checkFits(blocks, 12 + sizeT_, "node blocks");
        reserveNodes(n, (v41 ? sizeT_ : 4) + 24);
      } else {
        blocks = text_.count("number of node blocks", text_.remaining());
        n = text_.count("number of nodes", kMaxNodes);
        if (v41) {
          asciiTag("minimum node tag");
          asciiTag("maximum node tag");
        }
        text_.checkFits(blocks, 8, "node blocks");
        reserveNodes(n, 8);
      }
      std::vector<uint64_t> blockTags;
      uint64_t done = 0;
      for (uint64_t b = 0; b < blocks; ++b) {
        uint64_t blockWhere = binary_ ? bin_.offset() : 0;
        int64_t dim = 0, parametric = 0;
        uint64_t count = 0;
        if (binary_) {
          int32_t first = bin_.read<int32_t>(v41 ? "entity dimension" : "entity tag");
          int32_t second = bin_.read<int32_t>(v41 ? "entity tag" : "entity dimension");
          dim = v41 ? first : second;
          parametric = bin_.read<int32_t>("parametric flag");
          count = binSize("number of nodes in the block");
        } else {
          int64_t first = text_.integer(v41 ? "entity dimension" : "entity tag");
          blockWhere = text_.line();
          int64_t second = text_.integer(v41 ? "entity tag" : "entity dimension");
          dim = v41 ? first : second;
          parametric = text_.integer("parametric flag");
          count = text_.count("number of nodes in the block", kMaxNodes);
        }
        if (dim < 0 || dim > 3)
          failAt(blockWhere, "node block " + std::to_string(b + 1) + ": expected entity dimension 0 to 3, found " +
                                 std::to_string(dim));
        if (parametric != 0 && parametric != 1)
          failAt(blockWhere, "node block " + std::to_string(b + 1) + ": expected parametric flag 0 or 1, found " +
                                 std::to_string(parametric));
        if (count > n - done)
          failAt(blockWhere, "node block " + std::to_string(b + 1) + " has " + std::to_string(count) +
                                 " nodes, more than the " + std::to_string(n - done) +
                                 " left of the header's total (wrong count)");
        const int params = parametric ? static_cast<int>(dim) : 0;
        if (v41)
          readNodeBlock41(count, params, blockTags);
        else
          readNodeBlock40(count, params);
        done += count;
      }
      if (binary_) toText();
      if (done != n)
        failAt(binary_ ? bin_.offset() : text_.line(), "the node blocks hold " + std::to_string(done) +
                                                         " nodes, but the $Nodes header says " + std::to_string(n));
    }
    expectEnd("Nodes", " (more nodes than the count says?)");
    uint32_t first = 0;
    uint64_t dupTag = 0;
    uint32_t dup = nodes_.build(first, dupTag);
    if (dup != NodeTagMap::kNone)
      failAt(mesh_.vertexLocation[dup], "node tag " + std::to_string(dupTag) + " is defined twice (first at " +
                                            std::string(binary_ ? "byte " : "line ") +
                                            std::to_string(mesh_.vertexLocation[first]) + ")");
  }

  void reserveNodes(uint64_t n, uint64_t minBytesEach) {
    if (binary_)
      bin_.checkFits(n, minBytesEach, "nodes");
    else
      text_.checkFits(n, minBytesEach, "nodes");
    nodes_.reserve(n);
    mesh_.positions.reserve(3 * n);
    mesh_.vertexLocation.reserve(n);
  }

  // 4.1: the block's tags, then its coordinates.
  void readNodeBlock41(uint64_t count, int params, std::vector<uint64_t>& tags) {
    tags.resize(count);
    if (binary_) {
      bin_.checkFits(count, sizeT_ + 8 * (3 + params), "nodes of the block");
      for (uint64_t i = 0; i < count; ++i) tags[i] = binSize("node tag");
      for (uint64_t i = 0; i < count; ++i) {
        size_t at = bin_.offset();
        double x = binCoord("x"), y = binCoord("y"), z = binCoord("z");
        for (int p = 0; p < params; ++p) binCoord("parametric coordinate");
        addNode(tags[i], x, y, z, at);
      }
    } else {
      text_.checkFits(count, 8, "nodes of the block");
      for (uint64_t i = 0; i < count; ++i) tags[i] = asciiTag("node tag");
      for (uint64_t i = 0; i < count; ++i) {
        double x = text_.number("x");
        uint64_t line = text_.line();
        double y = text_.number("y"), z = text_.number("z");
        for (int p = 0; p < params; ++p) text_.number("parametric coordinate");
        addNode(tags[i], x, y, z, line);
      }
    }
  }

  // 4.0: one record per node, "tag x y z [u v w]".
  void readNodeBlock40(uint64_t count, int params) {
    if (binary_) {
      bin_.checkFits(count, 4 + 8 * (3 + params), "nodes of the block");
      for (uint64_t i = 0; i < count; ++i) {
        size_t at = bin_.offset();
        int32_t tag = bin_.read<int32_t>("node tag");
        if (tag < 0) failAt(at, "expected a positive node tag, found " + std::to_string(tag));
        double x = binCoord("x"), y = binCoord("y"), z = binCoord("z");
        for (int p = 0; p < params; ++p) binCoord("parametric coordinate");
        addNode(static_cast<uint64_t>(tag), x, y, z, at);
      }
    } else {
      text_.checkFits(count, 8, "nodes of the block");
      for (uint64_t i = 0; i < count; ++i) {
        uint64_t tag = asciiTag("node tag");
        uint64_t line = text_.line();
        double x = text_.number("x"), y = text_.number("y"), z = text_.number("z");
        for (int p = 0; p < params; ++p) text_.number("parametric coordinate");
        addNode(tag, x, y, z, line);
      }
    }
  }

  // ---- $Elements --------------------------------------------------------------------

  // One element whose node tags are in tags[0..et.nodes).
  void addElement(const ElemType& et, int64_t elemTag, const uint64_t* tags, uint64_t where) {
    if (et.kind == ElemKind::Ignored) {
      ++ignored_;
      return;
    }
    uint32_t idx[8];
    for (int i = 0; i < et.nodes; ++i) {
      idx[i] = nodes_.find(tags[i]);
      if (idx[i] == NodeTagMap::kNone)
        failAt(where, "element " + std::to_string(elemTag) + ": node tag " + std::to_string(tags[i]) +
                          " is not defined in $Nodes");
    }
    int made = 1;
    if (et.kind == ElemKind::Tet) {
      mesh_.tets.insert(mesh_.tets.end(), idx, idx + 4);
    } else {
      made = splitCell(et.shape, idx, mesh_.tets);
      int s = et.shape == CellShape::Hexahedron ? 0 : et.shape == CellShape::Wedge ? 1 : 2;
      ++splitCells_[s];
      splitTets_[s] += static_cast<uint64_t>(made);
    }
    mesh_.tetLocation.insert(mesh_.tetLocation.end(), static_cast<size_t>(made), where);
  }

  void checkType(int64_t elemTag, int64_t type, const ElemType& et, uint64_t where) {
    if (et.kind == ElemKind::NonLinear || et.kind == ElemKind::Unknown)
      failAt(where, refusedTypeMessage(elemTag, type, et));
  }

  void readElements(uint64_t where) {
    if (!haveNodes_) failAt(where, "$Elements before $Nodes (expected the $Nodes section first)");
    if (haveElements_) failAt(where, "a second $Elements section (photic reads files with one $Elements section)");
    haveElements_ = true;
    if (version_ == MshVersion::V2)
      readElements2();
    else
      readElements4();
    expectEnd("Elements", " (more elements than the count says?)");
  }

  void readElements2() {
    uint64_t n = lineCount("the number of elements", std::numeric_limits<int64_t>::max());
    uint64_t tags[8];
    if (!binary_) {
      text_.checkFits(n, 8, "elements");
      mesh_.tets.reserve(4 * n);
      for (uint64_t i = 0; i < n; ++i) {
        int64_t elemTag = text_.integer("element tag");
        uint64_t line = text_.line();
        int64_t type = text_.integer("element type");
        uint64_t ntags = text_.count("number of tags", text_.remaining());
        for (uint64_t t = 0; t < ntags; ++t) text_.integer("element tag value");
        ElemType et = elementType(type);
        checkType(elemTag, type, et, line);
        for (int k = 0; k < et.nodes; ++k) tags[k] = asciiTag("node tag");
        addElement(et, elemTag, tags, line);
      }
      return;
    }
    toBinary();
    bin_.checkFits(n, 8, "elements");  // a point with no tags: tag + node
    mesh_.tets.reserve(4 * n);
    uint64_t done = 0;
    while (done < n) {
      size_t at = bin_.offset();
      int32_t type = bin_.read<int32_t>("element type");
      int32_t count = bin_.read<int32_t>("number of elements in the block");
      int32_t ntags = bin_.read<int32_t>("number of tags");
      if (count <= 0 || static_cast<uint64_t>(count) > n - done)
        failAt(at, "element block of " + std::to_string(count) + " elements: expected 1 to " +
                       std::to_string(n - done) + " (the elements left of the header's total)");
      if (ntags < 0) failAt(at, "expected a non-negative number of tags, found " + std::to_string(ntags));
      ElemType et = elementType(type);
      if (et.kind == ElemKind::NonLinear || et.kind == ElemKind::Unknown) {
        int64_t first = bin_.remaining() >= 4 ? bin_.read<int32_t>("element tag") : -1;
        checkType(first, type, et, at);
      }
      const uint64_t ints = 1 + static_cast<uint64_t>(ntags) + static_cast<uint64_t>(et.nodes);
      bin_.checkFits(static_cast<uint64_t>(count), 4 * ints, "elements of the block");
      for (int32_t e = 0; e < count; ++e) {
        size_t elemAt = bin_.offset();
        int64_t elemTag = bin_.read<int32_t>("element tag");
        bin_.skip(4 * static_cast<size_t>(ntags), "element tags");
        for (int k = 0; k < et.nodes; ++k) {
          int32_t t = bin_.read<int32_t>("node tag");
          // A negative tag can match no node: map it to one that cannot exist either.
          tags[k] = t < 0 ? std::numeric_limits<uint64_t>::max() : static_cast<uint64_t>(t);
        }
        addElement(et, elemTag, tags, elemAt);
      }
      done += static_cast<uint64_t>(count);
    }
    toText();
  }

  void readElements4() {
    const bool v41 = version_ == MshVersion::V41;
    uint64_t blocks = 0, n = 0;
    if (binary_) {
      toBinary();
      blocks = binSize("number of element blocks");
      n = binSize("number of elements");
      if (v41) {
        binSize("minimum element tag");
        binSize("maximum element tag");
      }
      bin_.checkFits(blocks, 12 + sizeT_, "element blocks");
      bin_.checkFits(n, v41 ? 2 * sizeT_ : 8, "elements");
    } else {
      blocks = text_.count("number of element blocks", text_.remaining());
      n = text_.count("number of elements", std::numeric_limits<int64_t>::max());
      if (v41) {
        asciiTag("minimum element tag");
        asciiTag("maximum element tag");
      }
      text_.checkFits(blocks, 8, "element blocks");
      text_.checkFits(n, 4, "elements");
    }
    mesh_.tets.reserve(4 * n);
    uint64_t tags[8];
    uint64_t done = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
      uint64_t blockWhere = binary_ ? bin_.offset() : 0;
      int64_t type = 0;
      uint64_t count = 0;
      if (binary_) {
        bin_.read<int32_t>("entity dimension");
        bin_.read<int32_t>("entity tag");
        type = bin_.read<int32_t>("element type");
        count = binSize("number of elements in the block");
      } else {
        text_.integer(v41 ? "entity dimension" : "entity tag");
        blockWhere = text_.line();
        text_.integer(v41 ? "entity tag" : "entity dimension");
        type = text_.integer("element type");
        count = text_.count("number of elements in the block", std::numeric_limits<int64_t>::max());
      }
      if (count > n - done)
        failAt(blockWhere, "element block " + std::to_string(b + 1) + " has " + std::to_string(count) +
                               " elements, more than the " + std::to_string(n - done) +
                               " left of the header's total (wrong count)");
      ElemType et = elementType(type);
      if ((et.kind == ElemKind::NonLinear || et.kind == ElemKind::Unknown) && count > 0) {
        // Name the first element of the block.
        int64_t first = -1;
        uint64_t at = blockWhere;
        if (binary_) {
          at = bin_.offset();
          first = static_cast<int64_t>(v41 ? binSize("element tag") : bin_.read<int32_t>("element tag"));
        } else {
          first = text_.integer("element tag");
          at = text_.line();
        }
        checkType(first, type, et, at);
      }
      if (binary_) {
        const uint64_t width = v41 ? sizeT_ : 4;
        bin_.checkFits(count, width * (1 + static_cast<uint64_t>(et.nodes)), "elements of the block");
        for (uint64_t e = 0; e < count; ++e) {
          size_t at = bin_.offset();
          int64_t elemTag = 0;
          if (v41) {
            elemTag = static_cast<int64_t>(binSize("element tag"));
            for (int k = 0; k < et.nodes; ++k) tags[k] = binSize("node tag");
          } else {
            elemTag = bin_.read<int32_t>("element tag");
            for (int k = 0; k < et.nodes; ++k) {
              int32_t t = bin_.read<int32_t>("node tag");
              tags[k] = t < 0 ? std::numeric_limits<uint64_t>::max() : static_cast<uint64_t>(t);
            }
          }
          addElement(et, elemTag, tags, at);
        }
      } else {
        text_.checkFits(count, 2 * (1 + static_cast<uint64_t>(et.nodes)), "elements of the block");
        for (uint64_t e = 0; e < count; ++e) {
          int64_t elemTag = text_.integer("element tag");
          uint64_t line = text_.line();
          for (int k = 0; k < et.nodes; ++k) tags[k] = asciiTag("node tag");
          addElement(et, elemTag, tags, line);
        }
      }
      done += count;
    }
    if (binary_) toText();
    if (done != n)
      failAt(binary_ ? bin_.offset() : text_.line(), "the element blocks hold " + std::to_string(done) +
                                                       " elements, but the $Elements header says " +
                                                       std::to_string(n));
  }

  // ---- $NodeData --------------------------------------------------------------------

  void readNodeData(uint64_t where) {
    if (!haveNodes_) failAt(where, "$NodeData before $Nodes (expected the $Nodes section first)");
    ++nodeDataBlocks_;
    const uint64_t lineLimit = text_.remaining() / 2;  // each tag takes a line
    uint64_t nString = lineCount("the number of string tags", lineLimit);
    std::string name;
    for (uint64_t i = 0; i < nString; ++i) {
      std::string_view s = nextLine("a string tag").text;
      if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
      if (i == 0) name = std::string(s);
    }
    if (name.empty()) name = "NodeData" + std::to_string(nodeDataBlocks_);
    uint64_t nReal = lineCount("the number of real tags", lineLimit);
    for (uint64_t i = 0; i < nReal; ++i) nextLine("a real tag");
    Line intHeader{};
    uint64_t nInt = lineCount("the number of integer tags", lineLimit);
    int64_t ints[3] = {0, 0, 0};
    for (uint64_t i = 0; i < nInt; ++i) {
      Line l = nextLine("an integer tag");
      if (i == 0) intHeader = l;
      int64_t v = 0;
      if (!parseInt(l.text, v)) failAt(l.where, "expected an integer tag, found " + quoteToken(l.text));
      if (i < 3) ints[i] = v;
    }
    if (nInt < 3)
      failAt(intHeader.text.empty() ? where : intHeader.where,
             "$NodeData '" + name + "': expected at least 3 integer tags (time step, components, node count), found " +
                 std::to_string(nInt));
    const int64_t step = ints[0], comps = ints[1], count = ints[2];
    if (comps < 1 || comps > 9)
      failAt(intHeader.where, "$NodeData '" + name + "': expected 1 to 9 components, found " + std::to_string(comps));
    if (count < 0)
      failAt(intHeader.where, "$NodeData '" + name + "': expected a non-negative node count, found " +
                                  std::to_string(count));
    const int nc = static_cast<int>(comps);
    const uint64_t nValues = static_cast<uint64_t>(count);

    // Which group the block feeds, or none (another time step of a name already read).
    FieldGroup* group = nullptr;
    auto found = std::find_if(groups_.begin(), groups_.end(), [&](const FieldGroup& g) { return g.name == name; });
    if (found == groups_.end()) {
      groups_.emplace_back();
      group = &groups_.back();
      group->name = name;
      group->step = step;
      group->components = nc;
    } else if (found->step == step && found->components == nc) {
      group = &*found;
    } else {
      ++found->ignoredBlocks;
    }

    double v[9];
    auto store = [&](uint64_t tag, uint64_t at) {
      uint32_t idx = nodes_.find(tag);
      if (idx == NodeTagMap::kNone)
        failAt(at, "$NodeData '" + name + "': node tag " + std::to_string(tag) + " is not defined in $Nodes");
      if (!group) return;
      group->vertex.push_back(idx);
      group->values.insert(group->values.end(), v, v + nc);
    };
    if (binary_) {
      toBinary();
      bin_.checkFits(nValues, 4 + 8 * static_cast<uint64_t>(nc), "node values");
      for (uint64_t i = 0; i < nValues; ++i) {
        size_t at = bin_.offset();
        int32_t tag = bin_.read<int32_t>("node tag");
        for (int c = 0; c < nc; ++c) v[c] = binCoord("node value");
        store(tag < 0 ? std::numeric_limits<uint64_t>::max() : static_cast<uint64_t>(tag), at);
      }
      toText();
    } else {
      text_.checkFits(nValues, 2 * (1 + static_cast<uint64_t>(nc)), "node values");
      for (uint64_t i = 0; i < nValues; ++i) {
        uint64_t tag = asciiTag("node tag");
        uint64_t line = text_.line();
        for (int c = 0; c < nc; ++c) v[c] = text_.number("node value");
        store(tag, line);
      }
    }
    expectEnd("NodeData", " (more values than the node count says?)");
  }

  // ---- the end ----------------------------------------------------------------------

  void finish() {
    if (!haveNodes_) throw InputError::inFile(path_, "no $Nodes section");
    if (!haveElements_) throw InputError::inFile(path_, "no $Elements section");
    if (mesh_.tets.empty())
      throw InputError::inFile(path_, "no volume elements (tetrahedra, hexahedra, prisms or pyramids); the file has " +
                                          std::to_string(ignored_) + " surface/line/point elements");
    static const char* kOne[3] = {"hexahedron", "prism", "pyramid"};
    static const char* kMany[3] = {"hexahedra", "prisms", "pyramids"};
    for (int s = 0; s < 3; ++s)
      if (splitCells_[s])
        mesh_.notes.push_back("split " + std::to_string(splitCells_[s]) + " " +
                              (splitCells_[s] == 1 ? kOne[s] : kMany[s]) + " into " + std::to_string(splitTets_[s]) +
                              " tets");
    if (ignored_) mesh_.notes.push_back("ignored " + std::to_string(ignored_) + " surface/line/point elements");
    const size_t nv = mesh_.vertexCount();
    for (FieldGroup& g : groups_) {
      if (g.ignoredBlocks)
        mesh_.notes.push_back("field '" + g.name + "': kept time step " + std::to_string(g.step) + ", ignored " +
                              std::to_string(g.ignoredBlocks) + " other $NodeData block(s) of that name");
      std::vector<uint32_t> distinct = g.vertex;
      std::sort(distinct.begin(), distinct.end());
      const size_t covered = static_cast<size_t>(std::unique(distinct.begin(), distinct.end()) - distinct.begin());
      if (covered != nv) {
        mesh_.notes.push_back("skipped field '" + g.name + "': no value for " + std::to_string(nv - covered) +
                              " of " + std::to_string(nv) + " nodes");
        continue;
      }
      // The entry giving each vertex its value (a later one wins).
      std::vector<size_t> entry(nv);
      for (size_t e = 0; e < g.vertex.size(); ++e) entry[g.vertex[e]] = e;
      const size_t nc = static_cast<size_t>(g.components);
      for (size_t c = 0; c < nc; ++c) {
        RawField f;
        if (nc == 1)
          f.name = g.name;
        else if (nc == 3)
          f.name = g.name + "_" + "xyz"[c];
        else
          f.name = g.name + "_" + std::to_string(c);
        f.values.resize(nv);
        for (size_t i = 0; i < nv; ++i) f.values[i] = g.values[entry[i] * nc + c];
        mesh_.fields.push_back(std::move(f));
      }
      if (nc > 1) {
        std::string names;
        for (size_t c = 0; c < nc; ++c) names += (c ? ", " : "") + mesh_.fields[mesh_.fields.size() - nc + c].name;
        mesh_.notes.push_back("field '" + g.name + "' has " + std::to_string(nc) + " components: stored as " + names);
      }
    }
  }

  std::string path_;
  TextScanner text_;
  ByteReader bin_;
  bool binary_ = false;
  MshVersion version_ = MshVersion::V2;
  size_t sizeT_ = 8;  // width of size_t fields in binary MSH 4
  RawMesh mesh_;
  NodeTagMap nodes_;
  bool haveNodes_ = false, haveElements_ = false;
  uint64_t ignored_ = 0;
  uint64_t splitCells_[3] = {0, 0, 0}, splitTets_[3] = {0, 0, 0};  // hexahedra, prisms, pyramids
  std::vector<FieldGroup> groups_;
  int nodeDataBlocks_ = 0;
};

}  // namespace

RawMesh readGmsh(const std::string& path) {
  std::string data = readFileBytes(path);
  GmshReader reader(path, data);
  return reader.read();
}

}  // namespace photic
