// VTK XML unstructured grids (.vtu): reader and writer.
//
// Reader: DataArrays in every encoding VTK writes: format="ascii", format="binary" (inline
// base64) and format="appended" (AppendedData encoding "raw" or "base64"), each either
// plain or compressed with vtkZLibDataCompressor; header_type UInt32 (the default) or
// UInt64; either byte order; any integer or float type. Several Pieces are merged.
// Cells: see VtkCellCollector. Point data become fields (several components: one field
// each and a magnitude); cell data and field data are ignored. Locations kept for
// messages are lines: of each value for ascii arrays, of the DataArray element otherwise.
//
// Writer: one Piece, Float64 points and fields, Int64 connectivity and offsets, UInt8 types,
// header_type UInt64, the machine's byte order.
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>

#include "core/byte_reader.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/text_scanner.h"
#include "mesh/io/base64.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/vtk_common.h"

namespace photic {

namespace {

// ---- a small XML reader, enough for VTK's files ----------------------------------------

struct XmlNode {
  std::string_view name;
  std::vector<std::pair<std::string_view, std::string>> attributes;  // values with entities decoded
  size_t offset = 0;                                                 // of the '<' of the start tag
  std::vector<std::pair<size_t, size_t>> text;                       // character data right inside
  std::vector<size_t> children;                                      // indices into XmlDocument::nodes

  const std::string* attribute(std::string_view key) const {
    for (const auto& [k, v] : attributes)
      if (k == key) return &v;
    return nullptr;
  }
};

struct XmlDocument {
  std::vector<XmlNode> nodes;  // nodes[0] is the root element
  // The bytes after the '_' of <AppendedData>, up to its end tag (npos when absent).
  size_t appendedBegin = std::string_view::npos, appendedEnd = 0;
  std::string appendedEncoding;
};

class XmlParser {
 public:
  XmlParser(std::string_view data, const std::string& file) : d_(data), file_(file) {}

  XmlDocument parse() {
    XmlDocument doc;
    std::vector<size_t> open;
    size_t pos = 0;
    if (d_.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;  // UTF-8 byte order mark
    while (true) {
      size_t lt = d_.find('<', pos);
      if (lt == std::string_view::npos) lt = d_.size();
      if (lt > pos) {
        if (!open.empty())
          doc.nodes[open.back()].text.emplace_back(pos, lt);
        else if (d_.substr(pos, lt - pos).find_first_not_of(" \t\r\n") != std::string_view::npos)
          fail(pos + d_.substr(pos, lt - pos).find_first_not_of(" \t\r\n"),
               doc.nodes.empty() ? "expected an XML document (<VTKFile ...>)"
                                 : "text after the end of <VTKFile>");
      }
      if (lt == d_.size()) break;
      pos = lt;
      if (startsWith(pos, "<?")) {
        pos = skipPast(pos, "?>", "the end '?>' of the XML declaration");
      } else if (startsWith(pos, "<!--")) {
        pos = skipPast(pos, "-->", "the end '-->' of a comment");
      } else if (startsWith(pos, "<![CDATA[")) {
        size_t end = skipPast(pos, "]]>", "the end ']]>' of a CDATA section");
        if (open.empty()) fail(pos, "CDATA outside of any element");
        doc.nodes[open.back()].text.emplace_back(pos + 9, end - 3);
        pos = end;
      } else if (startsWith(pos, "<!")) {
        pos = skipPast(pos, ">", "'>'");
      } else if (startsWith(pos, "</")) {
        size_t p = pos + 2;
        std::string_view name = readName(p);
        skipSpace(p);
        if (p >= d_.size() || d_[p] != '>') fail(p, "expected '>' to close </" + std::string(name));
        if (open.empty()) fail(pos, "end tag </" + std::string(name) + "> without a start tag");
        const XmlNode& top = doc.nodes[open.back()];
        if (name != top.name)
          fail(pos, "end tag </" + std::string(name) + "> does not match <" + std::string(top.name) +
                        "> opened on line " + std::to_string(lineAt(top.offset)));
        open.pop_back();
        pos = p + 1;
      } else {
        if (open.empty() && !doc.nodes.empty())
          fail(pos, "a second root element after </" + std::string(doc.nodes[0].name) + ">");
        XmlNode node;
        node.offset = pos;
        size_t p = pos + 1;
        node.name = readName(p);
        bool selfClosing = false;
        while (true) {
          skipSpace(p);
          if (p >= d_.size()) fail(pos, "the start tag <" + std::string(node.name) + " never ends");
          if (d_[p] == '>') {
            ++p;
            break;
          }
          if (d_[p] == '/' && p + 1 < d_.size() && d_[p + 1] == '>') {
            p += 2;
            selfClosing = true;
            break;
          }
          std::string_view key = readName(p);
          skipSpace(p);
          if (p >= d_.size() || d_[p] != '=') fail(p, "expected '=' after the attribute " + std::string(key));
          ++p;
          skipSpace(p);
          if (p >= d_.size() || (d_[p] != '"' && d_[p] != '\'')) fail(p, "expected a quoted attribute value");
          const char quote = d_[p];
          size_t end = d_.find(quote, p + 1);
          if (end == std::string_view::npos)
            fail(p, "attribute " + std::string(key) + " has no closing quote");
          node.attributes.emplace_back(key, decodeEntities(d_.substr(p + 1, end - p - 1), p + 1));
          p = end + 1;
        }
        const size_t index = doc.nodes.size();
        if (!open.empty()) doc.nodes[open.back()].children.push_back(index);
        doc.nodes.push_back(std::move(node));
        pos = p;
        if (selfClosing) continue;
        open.push_back(index);
        if (doc.nodes[index].name == "AppendedData") pos = readAppended(doc, index, pos);
      }
    }
    if (doc.nodes.empty())
      fail(0, d_.empty() ? "empty file, expected <VTKFile ...>" : "expected <VTKFile ...>");
    if (!open.empty()) {
      const XmlNode& top = doc.nodes[open.back()];
      fail(d_.size(), "the file ends inside <" + std::string(top.name) + "> opened on line " +
                          std::to_string(lineAt(top.offset)) + " (truncated file?)");
    }
    return doc;
  }

  uint64_t lineAt(size_t offset) const {
    if (newlines_.empty() && !indexed_) {
      const size_t end = std::min(d_.size(), limit_);
      for (size_t i = 0; i < end; ++i)
        if (d_[i] == '\n') newlines_.push_back(i);
      indexed_ = true;
    }
    return 1 + static_cast<uint64_t>(std::lower_bound(newlines_.begin(), newlines_.end(), offset) -
                                     newlines_.begin());
  }

  [[noreturn]] void fail(size_t offset, const std::string& message) const {
    throw InputError::atLine(file_, lineAt(offset), message);
  }

 private:
  bool startsWith(size_t pos, std::string_view s) const { return d_.substr(pos, s.size()) == s; }

  size_t skipPast(size_t pos, std::string_view end, const char* what) const {
    size_t e = d_.find(end, pos);
    if (e == std::string_view::npos) fail(pos, std::string("expected ") + what + ", found end of file");
    return e + end.size();
  }

  void skipSpace(size_t& p) const {
    while (p < d_.size() && (d_[p] == ' ' || d_[p] == '\t' || d_[p] == '\n' || d_[p] == '\r')) ++p;
  }

  std::string_view readName(size_t& p) const {
    const size_t start = p;
    while (p < d_.size()) {
      const unsigned char c = static_cast<unsigned char>(d_[p]);
      if (std::isalnum(c) || c == '_' || c == ':' || c == '-' || c == '.' || c >= 0x80)
        ++p;
      else
        break;
    }
    if (p == start)
      fail(p, "expected an XML name, found " + quoteToken(d_.substr(p, std::min<size_t>(d_.size() - p, 20))));
    return d_.substr(start, p - start);
  }

  std::string decodeEntities(std::string_view s, size_t at) const {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i] != '&') {
        out += s[i];
        continue;
      }
      size_t semi = s.find(';', i);
      if (semi == std::string_view::npos) fail(at + i, "'&' without ';' in an attribute value");
      std::string_view e = s.substr(i + 1, semi - i - 1);
      if (e == "lt")
        out += '<';
      else if (e == "gt")
        out += '>';
      else if (e == "amp")
        out += '&';
      else if (e == "quot")
        out += '"';
      else if (e == "apos")
        out += '\'';
      else if (!e.empty() && e[0] == '#') {
        unsigned code = 0;
        const bool hex = e.size() > 1 && (e[1] == 'x' || e[1] == 'X');
        std::string_view digits = e.substr(hex ? 2 : 1);
        auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), code, hex ? 16 : 10);
        if (ec != std::errc() || p != digits.data() + digits.size() || code == 0 || code > 0x10FFFF)
          fail(at + i, "bad character reference &" + std::string(e) + ";");
        appendUtf8(out, code);
      } else {
        fail(at + i, "unknown entity &" + std::string(e) + ";");
      }
      i = semi;
    }
    return out;
  }


  // Raw appended data may hold any byte, '<' included: it runs from the '_' to the last
  // </AppendedData> of the file.
  size_t readAppended(XmlDocument& doc, size_t index, size_t pos) {
    const XmlNode& node = doc.nodes[index];
    const std::string* encoding = node.attribute("encoding");
    doc.appendedEncoding = encoding ? *encoding : "raw";
    skipSpace(pos);
    if (pos >= d_.size() || d_[pos] != '_') fail(pos, "expected '_' at the start of the AppendedData");
    const size_t end = d_.rfind("</AppendedData>");
    if (end == std::string_view::npos || end < pos) fail(pos, "no </AppendedData> after the appended data");
    limit_ = pos;  // line numbers mean nothing inside raw bytes
    doc.appendedBegin = pos + 1;
    doc.appendedEnd = end;
    return end;
  }

  std::string_view d_;
  const std::string& file_;
  size_t limit_ = std::string_view::npos;
  mutable std::vector<size_t> newlines_;
  mutable bool indexed_ = false;
};

// ---- DataArrays --------------------------------------------------------------------------

struct TypeName {
  const char* name;
  VtkValueType type;
};
constexpr TypeName kTypeNames[] = {
    {"Int8", VtkValueType::Int8},       {"UInt8", VtkValueType::UInt8},   {"Int16", VtkValueType::Int16},
    {"UInt16", VtkValueType::UInt16},   {"Int32", VtkValueType::Int32},   {"UInt32", VtkValueType::UInt32},
    {"Int64", VtkValueType::Int64},     {"UInt64", VtkValueType::UInt64}, {"Float32", VtkValueType::Float32},
    {"Float64", VtkValueType::Float64},
};

constexpr uint64_t kMaxVertices = UINT32_MAX;
// zlib cannot expand data by more than about 1032:1; a block header claiming more is broken
// (and must not make us allocate what the file cannot hold).
constexpr uint64_t kMaxZlibRatio = 1032;

class VtuReader {
 public:
  explicit VtuReader(const std::string& path) : data_(readFileBytes(path)), xml_(data_, path) {
    mesh_.source = path;
  }

  RawMesh read() {
    doc_ = xml_.parse();
    const XmlNode& root = doc_.nodes[0];
    if (root.name != "VTKFile") failAt(root, "expected <VTKFile>, found <" + std::string(root.name) + ">");
    const std::string* type = root.attribute("type");
    if (!type) failAt(root, "<VTKFile> has no type attribute");
    if (*type != "UnstructuredGrid")
      failAt(root, "VTKFile type '" + *type + "' is not read by photic; expected UnstructuredGrid (.vtu)");
    const std::string* order = root.attribute("byte_order");
    bigEndian_ = order && *order == "BigEndian";
    if (order && *order != "BigEndian" && *order != "LittleEndian")
      failAt(root, "byte_order '" + *order + "', expected LittleEndian or BigEndian");
    if (const std::string* h = root.attribute("header_type")) {
      if (*h == "UInt64")
        headerBytes_ = 8;
      else if (*h != "UInt32")
        failAt(root, "header_type '" + *h + "', expected UInt32 or UInt64");
    }
    if (const std::string* c = root.attribute("compressor")) {
      if (*c == "vtkZLibDataCompressor")
        zlib_ = true;
      else if (!c->empty())
        failAt(root, "compressor '" + *c + "' is not supported; photic reads vtkZLibDataCompressor or none");
    }
    collectAppendedOffsets();

    const XmlNode* grid = child(root, "UnstructuredGrid");
    if (!grid) failAt(root, "<VTKFile> has no <UnstructuredGrid>");
    std::vector<const XmlNode*> pieces = children(*grid, "Piece");
    if (pieces.empty()) failAt(*grid, "<UnstructuredGrid> has no <Piece>");

    uint64_t totalPoints = 0;
    for (const XmlNode* piece : pieces) {
      totalPoints += std::min(countAttribute(*piece, "NumberOfPoints"), kMaxVertices + 1);
      if (totalPoints > kMaxVertices) failAt(*piece, "more than " + std::to_string(kMaxVertices) + " points");
    }
    VtkCellCollector cells(mesh_, totalPoints);
    std::vector<PointArray> arrays;
    for (size_t p = 0; p < pieces.size(); ++p) readPiece(*pieces[p], p, cells, arrays);
    cells.finish();
    for (PointArray& a : arrays) {
      if (a.pieces != pieces.size()) {
        mesh_.notes.push_back("ignored point array '" + a.name + "' (not in every piece)");
        continue;
      }
      addVtkPointArray(mesh_, a.name, a.components, std::move(a.values));
    }
    if (ignoredCellArrays_ > 0)
      mesh_.notes.push_back("ignored " + std::to_string(ignoredCellArrays_) +
                            " cell data array(s) (photic uses point data)");
    return std::move(mesh_);
  }

 private:
  struct PointArray {
    std::string name;
    uint64_t components;
    std::vector<double> values;
    size_t pieces = 0;  // in how many pieces it was found
  };

  struct ArrayInfo {
    const XmlNode* node;
    std::string name;
    VtkValueType type;
    int bytes;  // per value
    uint64_t components;
    enum class Format { Ascii, Binary, Appended } format;
    uint64_t offset;  // appended only
  };

  const std::string& file() const { return mesh_.source; }

  [[noreturn]] void failAt(const XmlNode& node, const std::string& message) const {
    xml_.fail(node.offset, message);
  }

  uint64_t lineOf(const XmlNode& node) const { return xml_.lineAt(node.offset); }

  const XmlNode* child(const XmlNode& parent, std::string_view name) const {
    for (size_t c : parent.children)
      if (doc_.nodes[c].name == name) return &doc_.nodes[c];
    return nullptr;
  }
  std::vector<const XmlNode*> children(const XmlNode& parent, std::string_view name) const {
    std::vector<const XmlNode*> out;
    for (size_t c : parent.children)
      if (doc_.nodes[c].name == name) out.push_back(&doc_.nodes[c]);
    return out;
  }

  uint64_t countAttribute(const XmlNode& node, const char* key, bool required = true,
                          uint64_t otherwise = 0) const {
    const std::string* v = node.attribute(key);
    if (!v) {
      if (required) failAt(node, "<" + std::string(node.name) + "> has no " + key + " attribute");
      return otherwise;
    }
    uint64_t n = 0;
    auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), n);
    if (ec != std::errc() || p != v->data() + v->size())
      failAt(node, std::string(key) + "=\"" + *v + "\", expected a non-negative integer");
    return n;
  }

  // Offsets of every appended array, so that a base64 one knows where the next starts.
  void collectAppendedOffsets() {
    for (const XmlNode& n : doc_.nodes) {
      const std::string* format = n.attribute("format");
      if (!format || *format != "appended") continue;  // DataArray, or Array of strings
      appendedOffsets_.push_back(countAttribute(n, "offset"));
    }
    std::sort(appendedOffsets_.begin(), appendedOffsets_.end());
  }

  ArrayInfo arrayInfo(const XmlNode& node, const char* role) const {
    ArrayInfo a{&node, "", VtkValueType::Float32, 4, 1, ArrayInfo::Format::Ascii, 0};
    const std::string* name = node.attribute("Name");
    a.name = name ? *name : role;
    const std::string* type = node.attribute("type");
    if (!type) failAt(node, "DataArray '" + a.name + "' has no type attribute");
    const TypeName* k = nullptr;
    for (const TypeName& t : kTypeNames)
      if (*type == t.name) k = &t;
    if (!k)
      failAt(node,
             "DataArray '" + a.name + "' has type '" + *type +
                 "'; expected Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32 or Float64");
    a.type = k->type;
    a.bytes = vtkValueBytes(k->type);
    a.components = countAttribute(node, "NumberOfComponents", false, 1);
    if (a.components == 0 || a.components > (1 << 16))
      failAt(node, "DataArray '" + a.name + "' has NumberOfComponents=" + std::to_string(a.components));
    const std::string* format = node.attribute("format");
    if (!format) failAt(node, "DataArray '" + a.name + "' has no format attribute");
    if (*format == "ascii") {
      a.format = ArrayInfo::Format::Ascii;
    } else if (*format == "binary") {
      a.format = ArrayInfo::Format::Binary;
    } else if (*format == "appended") {
      a.format = ArrayInfo::Format::Appended;
      a.offset = countAttribute(node, "offset");
      if (doc_.appendedBegin == std::string_view::npos)
        failAt(node, "DataArray '" + a.name + "' is appended, but the file has no <AppendedData>");
    } else {
      failAt(node,
             "DataArray '" + a.name + "' has format '" + *format + "', expected ascii, binary or appended");
    }
    return a;
  }

  // The one stretch of character data of an element (empty if it has none).
  std::pair<size_t, size_t> textOf(const ArrayInfo& a) const {
    std::pair<size_t, size_t> found{0, 0};
    bool have = false;
    for (auto [b, e] : a.node->text) {
      if (std::string_view(data_).substr(b, e - b).find_first_not_of(" \t\r\n") == std::string_view::npos)
        continue;
      if (have) failAt(*a.node, "DataArray '" + a.name + "' has its data in more than one place");
      found = {b, e};
      have = true;
    }
    return found;
  }

  std::string context(const ArrayInfo& a, const char* how) const {
    return file() + ":" + std::to_string(lineOf(*a.node)) + ": DataArray '" + a.name + "' (" + how + ")";
  }

  uint64_t readHeaderWord(ByteReader& r) {
    return headerBytes_ == 8 ? r.read<uint64_t>("the array header") : r.read<uint32_t>("the array header");
  }

  // A reader positioned at the array's bytes after its header, decompressed if need be;
  // storage keeps decoded bytes alive.
  ByteReader openBinary(const ArrayInfo& a, uint64_t expectedBytes, std::string& storage,
                        std::string& scratch) {
    const bool appended = a.format == ArrayInfo::Format::Appended;
    const bool base64 = !appended || doc_.appendedEncoding == "base64";
    if (appended && !base64 && doc_.appendedEncoding != "raw")
      failAt(*a.node, "AppendedData encoding '" + doc_.appendedEncoding + "', expected raw or base64");
    std::string& encoded = zlib_ ? scratch : storage;
    ByteReader in(std::string_view(data_).substr(0, doc_.appendedEnd), file(), bigEndian_);
    std::string ctx = file();
    if (base64) {
      size_t begin, end;
      if (appended) {
        begin = doc_.appendedBegin + a.offset;
        auto next = std::upper_bound(appendedOffsets_.begin(), appendedOffsets_.end(), a.offset);
        end = next == appendedOffsets_.end() ? doc_.appendedEnd : doc_.appendedBegin + *next;
        if (begin > doc_.appendedEnd)
          failAt(*a.node, "DataArray '" + a.name + "' offset " + std::to_string(a.offset) +
                              " lies beyond the end of the appended data");
      } else {
        std::tie(begin, end) = textOf(a);
      }
      size_t bad = base64Decode(std::string_view(data_).substr(begin, end - begin), encoded);
      if (bad != std::string_view::npos) {
        if (appended)
          throw InputError::atByte(file(), begin + bad, "DataArray '" + a.name + "': expected base64 data");
        xml_.fail(begin + bad, "DataArray '" + a.name + "': expected base64 data, found " +
                                   quoteToken(std::string_view(data_).substr(begin + bad, 1)));
      }
      ctx = context(a, "base64 decoded");
      in = ByteReader(encoded, ctx, bigEndian_);
    } else {
      const uint64_t start = doc_.appendedBegin + a.offset;
      if (a.offset > doc_.appendedEnd - doc_.appendedBegin)
        failAt(*a.node, "DataArray '" + a.name + "' offset " + std::to_string(a.offset) +
                            " lies beyond the end of the appended data");
      in.seek(start);
    }
    if (!zlib_) {
      const uint64_t headerAt = in.offset();
      const uint64_t n = readHeaderWord(in);
      if (n != expectedBytes)
        in.failAt(headerAt, "DataArray '" + a.name + "' holds " + std::to_string(n) + " bytes, expected " +
                                std::to_string(expectedBytes) + " (count x components x " +
                                std::to_string(a.bytes) + " bytes)");
      in.require(n, "the array data");
      return in;
    }
    // Compressed: [blocks, block size, last block size, compressed size of each block].
    const uint64_t headerAt = in.offset();
    const uint64_t blocks = readHeaderWord(in);
    const uint64_t blockSize = readHeaderWord(in);
    const uint64_t lastSize = readHeaderWord(in);
    in.checkFits(blocks, static_cast<uint64_t>(headerBytes_), "compressed block sizes");
    std::vector<uint64_t> sizes(blocks);
    for (uint64_t& s : sizes) s = readHeaderWord(in);
    auto blockBytes = [&](uint64_t b) { return b + 1 == blocks && lastSize != 0 ? lastSize : blockSize; };
    uint64_t total = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
      const uint64_t size = blockBytes(b);
      if (size > expectedBytes - total)
        in.failAt(headerAt, "DataArray '" + a.name + "': the compressed blocks hold more than the " +
                                std::to_string(expectedBytes) + " bytes expected");
      if (size > kMaxZlibRatio * sizes[b] + 1024)
        in.failAt(headerAt, "DataArray '" + a.name + "': block " + std::to_string(b) + " claims " +
                                std::to_string(size) + " bytes from " + std::to_string(sizes[b]) +
                                " compressed ones, more than zlib can give");
      total += size;
    }
    if (total != expectedBytes)
      in.failAt(headerAt, "DataArray '" + a.name + "' holds " + std::to_string(total) + " bytes, expected " +
                              std::to_string(expectedBytes));
    std::string out(expectedBytes, '\0');
    uint64_t at = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
      const uint64_t blockAt = in.offset();
      in.require(sizes[b], "a compressed block");
      uLongf produced = static_cast<uLongf>(blockBytes(b));
      int rc = uncompress(reinterpret_cast<Bytef*>(out.data() + at), &produced,
                          reinterpret_cast<const Bytef*>(in.data().data() + in.offset()),
                          static_cast<uLong>(sizes[b]));
      if (rc != Z_OK || produced != blockBytes(b))
        in.failAt(blockAt, "DataArray '" + a.name + "': compressed block " + std::to_string(b) +
                               " does not inflate to " + std::to_string(blockBytes(b)) +
                               " bytes (zlib: " + (rc == Z_OK ? "short block" : zError(rc)) + ")");
      in.skip(sizes[b], "a compressed block");
      at += produced;
    }
    storage = std::move(out);
    return ByteReader(storage, context(a, "zlib decompressed"), bigEndian_);
  }

  // Value indices whose lines a caller wants: every stride-th value, or those listed (sorted).
  // (A constructor, not member initialisers: Clang 14 cannot take those as the default
  // argument of readValues, inside the enclosing class.)
  struct Marks {
    uint64_t stride;
    const std::vector<uint64_t>* list;
    Marks(uint64_t stride = 0, const std::vector<uint64_t>* list = nullptr) : stride(stride), list(list) {}
  };

  // Reads n values of an array (U: double, or int64_t for index arrays). lines, when
  // given, gets the line of each marked value.
  template <class U>
  void readValues(const ArrayInfo& a, uint64_t n, std::vector<U>& out, Marks marks = Marks(),
                  std::vector<uint64_t>* lines = nullptr) {
    constexpr bool isFloat = std::is_floating_point_v<U>;
    if (!isFloat && isFloatType(a.type))
      failAt(*a.node, "DataArray '" + a.name + "' must have an integer type, not Float");
    const std::string what = "values of DataArray '" + a.name + "'";
    if (a.format == ArrayInfo::Format::Ascii) {
      auto [begin, end] = textOf(a);
      if (begin == end) begin = end = a.node->offset;
      if (n > end - begin)  // each value takes at least one character
        failAt(*a.node, "DataArray '" + a.name + "' cannot hold the " + std::to_string(n) +
                            " values expected in its " + std::to_string(end - begin) + " characters");
      TextScanner s(std::string_view(data_).substr(0, end), file());
      s.seek(begin);
      out.resize(n);
      size_t m = 0;
      for (uint64_t i = 0; i < n; ++i) {
        if constexpr (isFloat)
          out[i] = s.number(what.c_str());
        else
          out[i] = s.integer(what.c_str());
        if (!lines) continue;
        if (marks.stride) {
          if (i % marks.stride == 0) lines->push_back(s.line());
        } else {
          while (m < marks.list->size() && (*marks.list)[m] == i) lines->push_back(s.line()), ++m;
        }
      }
      if (!s.atEnd())
        s.fail("DataArray '" + a.name + "' holds more than the " + std::to_string(n) +
               " values expected, found " + quoteToken(s.tryToken()));
      if (lines && !marks.stride)  // cells without nodes at the very end
        lines->resize(marks.list->size(), lines->empty() ? lineOf(*a.node) : lines->back());
      return;
    }
    if (n > (uint64_t{1} << 62) / static_cast<uint64_t>(a.bytes))
      failAt(*a.node, "DataArray '" + a.name + "' is too large");
    std::string storage, scratch;
    ByteReader r = openBinary(a, n * static_cast<uint64_t>(a.bytes), storage, scratch);
    out.resize(n);
    readVtkValues(r, a.type, out.data(), n, what.c_str());
    if constexpr (isFloat) {
      for (uint64_t i = 0; i < n; ++i)
        if (!std::isfinite(out[i]))
          failAt(*a.node, "DataArray '" + a.name + "' value " + std::to_string(i) + " (tuple " +
                              std::to_string(i / a.components) + ") is " +
                              (std::isnan(out[i]) ? "NaN" : "infinite") + ", expected a finite number");
    }
    if (lines) lines->assign(marks.stride ? n / marks.stride : marks.list->size(), lineOf(*a.node));
  }

  const XmlNode& onlyArray(const XmlNode& parent, const char* what) const {
    std::vector<const XmlNode*> arrays = children(parent, "DataArray");
    if (arrays.size() != 1) failAt(parent, std::string("<") + what + "> must hold exactly one DataArray");
    return *arrays[0];
  }

  const XmlNode& namedArray(const XmlNode& cells, const char* name) const {
    for (const XmlNode* n : children(cells, "DataArray"))
      if (const std::string* v = n->attribute("Name"); v && *v == name) return *n;
    failAt(cells, std::string("<Cells> has no DataArray named '") + name + "'");
  }

  static std::string pieceName(size_t pieceIndex) {
    return pieceIndex ? " of piece " + std::to_string(pieceIndex) : "";
  }

  void readPiece(const XmlNode& piece, size_t pieceIndex, VtkCellCollector& cells,
                 std::vector<PointArray>& arrays) {
    const uint64_t points = countAttribute(piece, "NumberOfPoints");
    const uint64_t cellCount = countAttribute(piece, "NumberOfCells");
    const uint64_t base = mesh_.vertexCount();

    // Points
    const XmlNode* pointsNode = child(piece, "Points");
    if (!pointsNode && points > 0) failAt(piece, "<Piece> has no <Points>");
    if (pointsNode) {
      ArrayInfo a = arrayInfo(onlyArray(*pointsNode, "Points"), "Points");
      if (a.components != 3) failAt(*a.node, "the Points DataArray must have NumberOfComponents=\"3\"");
      std::vector<double> xyz;
      std::vector<uint64_t> lines;
      readValues(a, 3 * points, xyz, {3, nullptr}, &lines);
      if (mesh_.positions.empty()) {  // one piece: no copy
        mesh_.positions = std::move(xyz);
        mesh_.vertexLocation = std::move(lines);
      } else {
        mesh_.positions.insert(mesh_.positions.end(), xyz.begin(), xyz.end());
        mesh_.vertexLocation.insert(mesh_.vertexLocation.end(), lines.begin(), lines.end());
      }
    }

    // Cells: offsets[c] is where cell c ends in connectivity.
    const XmlNode* cellsNode = child(piece, "Cells");
    if (!cellsNode && cellCount > 0) failAt(piece, "<Piece> has no <Cells>");
    if (cellsNode && cellCount > 0) {
      ArrayInfo offA = arrayInfo(namedArray(*cellsNode, "offsets"), "offsets");
      ArrayInfo connA = arrayInfo(namedArray(*cellsNode, "connectivity"), "connectivity");
      ArrayInfo typeA = arrayInfo(namedArray(*cellsNode, "types"), "types");
      std::vector<int64_t> offsets, conn, types;
      readValues(offA, cellCount, offsets);
      std::vector<uint64_t> starts(cellCount), lines;
      for (uint64_t c = 0; c < cellCount; ++c) {
        const int64_t prev = c ? offsets[c - 1] : 0;
        if (offsets[c] < prev)
          failAt(*offA.node, "cell offsets must not decrease: offset " + std::to_string(c) + " is " +
                                 std::to_string(offsets[c]) + " after " + std::to_string(prev));
        starts[c] = static_cast<uint64_t>(prev);
      }
      readValues(connA, static_cast<uint64_t>(offsets.back()), conn, {0, &starts}, &lines);
      readValues(typeA, cellCount, types);
      std::vector<uint32_t> nodes;
      for (uint64_t c = 0; c < cellCount; ++c) {
        const uint64_t begin = starts[c], end = static_cast<uint64_t>(offsets[c]);
        nodes.clear();
        for (uint64_t j = begin; j < end; ++j) {
          if (conn[j] < 0 || static_cast<uint64_t>(conn[j]) >= points)
            throw InputError::atLine(file(), lines[c],
                                     "cell " + std::to_string(c) + pieceName(pieceIndex) + " uses vertex " +
                                         std::to_string(conn[j]) + ", out of range (" +
                                         std::to_string(points) + " points)");
          nodes.push_back(static_cast<uint32_t>(base + static_cast<uint64_t>(conn[j])));
        }
        std::string problem = cells.add(types[c], nodes.data(), nodes.size(), lines[c]);
        if (!problem.empty())
          throw InputError::atLine(file(), lines[c],
                                   "cell " + std::to_string(c) + pieceName(pieceIndex) + " " + problem);
      }
    }

    // Point data
    if (const XmlNode* pd = child(piece, "PointData")) {
      for (const XmlNode* n : children(*pd, "DataArray")) {
        const std::string* type = n->attribute("type");
        if (type && *type == "String") {
          mesh_.notes.push_back("ignored point array of strings");
          continue;
        }
        ArrayInfo a = arrayInfo(*n, "unnamed");
        std::vector<double> values;
        readValues(a, points * a.components, values);
        auto same =
            std::find_if(arrays.begin(), arrays.end(), [&](const PointArray& p) { return p.name == a.name; });
        if (pieceIndex == 0 && same == arrays.end()) {
          arrays.push_back({a.name, a.components, std::move(values), 1});
        } else if (same != arrays.end() && same->pieces == pieceIndex && same->components == a.components) {
          same->values.insert(same->values.end(), values.begin(), values.end());
          ++same->pieces;
        } else if (same == arrays.end()) {
          mesh_.notes.push_back("ignored point array '" + a.name + "' (not in every piece)");
        }
      }
    }
    if (const XmlNode* cd = child(piece, "CellData")) ignoredCellArrays_ += children(*cd, "DataArray").size();
  }

  std::string data_;
  XmlParser xml_;
  XmlDocument doc_;
  RawMesh mesh_;
  bool bigEndian_ = false, zlib_ = false;
  int headerBytes_ = 4;
  std::vector<uint64_t> appendedOffsets_;
  size_t ignoredCellArrays_ = 0;
};

// ---- writer ------------------------------------------------------------------------------

constexpr uint64_t kBlockSize = 32768;  // VTK's default compression block

std::string xmlEscape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

template <class T>
void appendRaw(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

// One array to write: its values as bytes in the machine's order.
struct OutArray {
  std::string xmlStart;  // "<DataArray type=... Name=... " without format and offset
  std::string bytes;
  int wordBytes;
  bool isFloat;
};

// Header plus data, as appended or inline binary DataArrays hold them.
std::string binaryBlock(const OutArray& a, bool compress, const std::string& path) {
  std::string out;
  if (!compress) {
    appendRaw<uint64_t>(out, a.bytes.size());
    out += a.bytes;
    return out;
  }
  const uint64_t n = a.bytes.size();
  const uint64_t blocks = (n + kBlockSize - 1) / kBlockSize;
  std::vector<std::string> packed(blocks);
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint64_t size = std::min(kBlockSize, n - b * kBlockSize);
    uLongf len = compressBound(static_cast<uLong>(size));
    packed[b].resize(len);
    if (compress2(reinterpret_cast<Bytef*>(packed[b].data()), &len,
                  reinterpret_cast<const Bytef*>(a.bytes.data() + b * kBlockSize), static_cast<uLong>(size),
                  Z_DEFAULT_COMPRESSION) != Z_OK)
      throw Error("zlib compress2 failed while writing " + path);
    packed[b].resize(len);
  }
  appendRaw<uint64_t>(out, blocks);
  appendRaw<uint64_t>(out, kBlockSize);
  appendRaw<uint64_t>(out, n % kBlockSize);
  for (const std::string& p : packed) appendRaw<uint64_t>(out, p.size());
  for (const std::string& p : packed) out += p;
  return out;
}

void appendAsciiValues(const OutArray& a, std::string& out) {
  const size_t count = a.bytes.size() / static_cast<size_t>(a.wordBytes);
  char buf[32];
  for (size_t i = 0; i < count; ++i) {
    char* end;
    if (a.isFloat) {
      double v;
      std::memcpy(&v, a.bytes.data() + i * 8, 8);
      end = std::to_chars(buf, buf + sizeof buf, v).ptr;  // shortest text that reads back the same double
    } else if (a.wordBytes == 8) {
      int64_t v;
      std::memcpy(&v, a.bytes.data() + i * 8, 8);
      end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    } else {
      end = std::to_chars(buf, buf + sizeof buf, static_cast<unsigned>(static_cast<uint8_t>(a.bytes[i]))).ptr;
    }
    out += (i % 6 == 0) ? "\n          " : " ";
    out.append(buf, end);
  }
  out += "\n        ";
}

}  // namespace

RawMesh readVtu(const std::string& path) { return VtuReader(path).read(); }

void writeVtu(const RawMesh& mesh, const std::string& path, VtuEncoding encoding) {
  const size_t nv = mesh.vertexCount(), nt = mesh.tetCount();
  if (mesh.positions.size() != 3 * nv || mesh.tets.size() != 4 * nt)
    throw Error("writeVtu: positions or tets are not whole vertices / tets");
  for (const RawField& f : mesh.fields)
    if (f.values.size() != nv)
      throw Error("writeVtu: field '" + f.name + "' does not have one value per vertex");

  auto doubles = [](const std::vector<double>& v) {
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  };
  std::vector<OutArray> pointData;
  for (const RawField& f : mesh.fields)
    pointData.push_back(
        {"<DataArray type=\"Float64\" Name=\"" + xmlEscape(f.name) + "\"", doubles(f.values), 8, true});
  OutArray points{"<DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"",
                  doubles(mesh.positions), 8, true};
  OutArray conn{"<DataArray type=\"Int64\" Name=\"connectivity\"", "", 8, false};
  OutArray offsets{"<DataArray type=\"Int64\" Name=\"offsets\"", "", 8, false};
  OutArray types{"<DataArray type=\"UInt8\" Name=\"types\"", std::string(nt, static_cast<char>(10)), 1,
                 false};
  conn.bytes.reserve(nt * 32);
  offsets.bytes.reserve(nt * 8);
  for (size_t i = 0; i < mesh.tets.size(); ++i) appendRaw<int64_t>(conn.bytes, mesh.tets[i]);
  for (size_t t = 1; t <= nt; ++t) appendRaw<int64_t>(offsets.bytes, static_cast<int64_t>(4 * t));

  const bool appended = encoding == VtuEncoding::Appended || encoding == VtuEncoding::Zlib;
  const bool compress = encoding == VtuEncoding::Zlib;
  std::vector<std::string> blocks;  // appended payloads, in file order
  uint64_t offset = 0;
  auto arrayXml = [&](const OutArray& a) {
    std::string s = "        " + a.xmlStart;
    if (encoding == VtuEncoding::Ascii) {
      s += " format=\"ascii\">";
      appendAsciiValues(a, s);
      s += "</DataArray>\n";
    } else if (encoding == VtuEncoding::Base64) {
      s += " format=\"binary\">\n          ";
      base64Append(binaryBlock(a, false, path), s);
      s += "\n        </DataArray>\n";
    } else {
      s += " format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
      blocks.push_back(binaryBlock(a, compress, path));
      offset += blocks.back().size();
    }
    return s;
  };

  std::string xml =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"";
  xml += std::endian::native == std::endian::big ? "BigEndian" : "LittleEndian";
  xml += "\" header_type=\"UInt64\"";
  if (compress) xml += " compressor=\"vtkZLibDataCompressor\"";
  xml += ">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" + std::to_string(nv) +
         "\" NumberOfCells=\"" + std::to_string(nt) + "\">\n      <PointData";
  if (!mesh.fields.empty()) xml += " Scalars=\"" + xmlEscape(mesh.fields[0].name) + "\"";
  xml += ">\n";
  for (const OutArray& a : pointData) xml += arrayXml(a);
  xml += "      </PointData>\n      <CellData>\n      </CellData>\n      <Points>\n";
  xml += arrayXml(points);
  xml += "      </Points>\n      <Cells>\n";
  xml += arrayXml(conn);
  xml += arrayXml(offsets);
  xml += arrayXml(types);
  xml += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n";

  AtomicFile out(path);
  out.write(xml);
  if (appended) {
    out.write("  <AppendedData encoding=\"raw\">\n   _");
    for (const std::string& b : blocks) out.write(b);
    out.write("\n  </AppendedData>\n");
  }
  out.write("</VTKFile>\n");
  out.commit();
}

}  // namespace photic
