// Gmsh .msh reader: hand-written ASCII files (tests/data/gmsh), binary files written here
// by a small writer, files written by Gmsh itself, and the broken-file corpus.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/io/cell_split.h"
#include "mesh/io/mesh_io.h"
#include "test_support.h"

namespace photic {
namespace {

namespace fs = std::filesystem;

std::string gmshDir() { return test::testDataDir() + "/gmsh/"; }

using test::errorOf;

std::string writeTemp(const std::string& name, const std::string& bytes) {
  static const std::string dir = test::tempDir("gmsh");
  std::string path = dir + "/" + name;
  writeFileAtomic(path, bytes);
  return path;
}

// ---- the model of tests/data/gmsh/mixed_*.msh, and a binary writer for it -------------

struct MNode {
  uint64_t tag;
  double x, y, z;
};
struct MElem {
  uint64_t tag;
  int type;
  std::vector<uint64_t> nodes;
};
struct MData {
  std::string name;
  int step;
  int comps;
  std::vector<std::pair<uint64_t, std::vector<double>>> values;
};
struct MModel {
  std::vector<MNode> nodes;
  std::vector<MElem> elems;
  std::vector<MData> data;
};

MModel mixedModel() {
  MModel m;
  m.nodes = {{10, 0, 0, 0},  {20, 1, 0, 0},       {30, 1, 1, 0}, {40, 0, 1, 0},  {50, 0, 0, 1},
             {60, 1, 0, 1},  {70, 1, 1, 1},       {80, 0, 1, 1}, {100, 1.5, 0.5, 0.5},
             {7, -1, 0, 0},  {200, 0, 0, 2},      {210, 1, 0, 2}, {220, 0, 1, 2}};
  m.elems = {{1, 15, {10}},
             {2, 1, {10, 20}},
             {3, 2, {10, 20, 30}},
             {4, 3, {10, 20, 30, 40}},
             {5, 2, {200, 210, 220}},
             {6, 5, {10, 20, 30, 40, 50, 60, 70, 80}},
             {7, 7, {20, 30, 70, 60, 100}},
             {8, 4, {10, 40, 50, 7}},
             {9, 6, {50, 60, 80, 200, 210, 220}}};
  MData temp{"temperature", 0, 1, {}}, vel{"velocity", 0, 3, {}}, later{"temperature", 1, 1, {}},
      pressure{"pressure", 0, 1, {}};
  for (const MNode& n : m.nodes) {
    temp.values.push_back({n.tag, {n.x + 10 * n.y + 100 * n.z}});
    vel.values.push_back({n.tag, {static_cast<double>(n.tag), n.x, -1}});
  }
  later.values = {{10, {7}}, {20, {7}}};
  pressure.values = {{10, {1}}, {20, {2}}};
  m.data = {temp, vel, later, pressure};
  return m;
}

// Appends values in a chosen byte order.
class Bytes {
 public:
  explicit Bytes(bool big) : big_(big) {}
  template <class T>
  void put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_ != (std::endian::native == std::endian::big))
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    s_.append(reinterpret_cast<const char*>(b), sizeof(T));
  }
  void size(uint64_t v, int sizeT) {
    if (sizeT == 4)
      put(static_cast<uint32_t>(v));
    else
      put(v);
  }
  void text(const std::string& t) { s_ += t; }
  std::string& str() { return s_; }

 private:
  bool big_;
  std::string s_;
};

void writeNodeDataBinary(Bytes& b, const MModel& m) {
  for (const MData& d : m.data) {
    b.text("$NodeData\n1\n\"" + d.name + "\"\n1\n0.0\n3\n" + std::to_string(d.step) + "\n" + std::to_string(d.comps) +
           "\n" + std::to_string(d.values.size()) + "\n");
    for (const auto& [tag, vals] : d.values) {
      b.put(static_cast<int32_t>(tag));  // Gmsh writes int node tags in NodeData, also in 4.1
      for (double v : vals) b.put(v);
    }
    b.text("\n$EndNodeData\n");
  }
}

// Runs of consecutive elements of one type, as Gmsh writes its element blocks.
std::vector<std::pair<size_t, size_t>> typeRuns(const MModel& m) {
  std::vector<std::pair<size_t, size_t>> runs;
  for (size_t i = 0; i < m.elems.size();) {
    size_t j = i;
    while (j < m.elems.size() && m.elems[j].type == m.elems[i].type) ++j;
    runs.push_back({i, j});
    i = j;
  }
  return runs;
}

std::string writeBinary22(const MModel& m, bool big) {
  Bytes b(big);
  b.text("$MeshFormat\n2.2 1 8\n");
  b.put(int32_t{1});
  b.text("\n$EndMeshFormat\n$Nodes\n" + std::to_string(m.nodes.size()) + "\n");
  for (const MNode& n : m.nodes) {
    b.put(static_cast<int32_t>(n.tag));
    b.put(n.x);
    b.put(n.y);
    b.put(n.z);
  }
  b.text("\n$EndNodes\n$Elements\n" + std::to_string(m.elems.size()) + "\n");
  for (auto [i, j] : typeRuns(m)) {
    b.put(static_cast<int32_t>(m.elems[i].type));
    b.put(static_cast<int32_t>(j - i));
    b.put(int32_t{2});
    for (size_t e = i; e < j; ++e) {
      b.put(static_cast<int32_t>(m.elems[e].tag));
      b.put(int32_t{1});  // physical
      b.put(int32_t{1});  // elementary
      for (uint64_t t : m.elems[e].nodes) b.put(static_cast<int32_t>(t));
    }
  }
  b.text("\n$EndElements\n");
  writeNodeDataBinary(b, m);
  return b.str();
}

// MSH 4.1 (v41) or 4.0 binary. The nodes go in two blocks, the second on a surface with
// parametric coordinates, as Gmsh writes them.
std::string writeBinary4(const MModel& m, bool big, int sizeT, bool v41) {
  Bytes b(big);
  b.text(std::string("$MeshFormat\n") + (v41 ? "4.1" : "4") + " 1 " + std::to_string(sizeT) + "\n");
  b.put(int32_t{1});
  b.text("\n$EndMeshFormat\n$Entities\n");
  // One volume; skipped by the reader, which scans to $EndEntities.
  b.size(0, sizeT);
  b.size(0, sizeT);
  b.size(0, sizeT);
  b.size(1, sizeT);
  b.put(int32_t{1});
  for (double v : {-1.0, 0.0, 0.0, 1.5, 1.0, 2.0}) b.put(v);
  b.size(0, sizeT);
  b.size(0, sizeT);
  b.text("\n$EndEntities\n$Nodes\n");
  const size_t split = m.nodes.size() - 3;
  b.size(2, sizeT);
  b.size(m.nodes.size(), sizeT);
  if (v41) {
    b.size(7, sizeT);
    b.size(220, sizeT);
  }
  for (int block = 0; block < 2; ++block) {
    size_t from = block == 0 ? 0 : split, to = block == 0 ? split : m.nodes.size();
    int dim = block == 0 ? 3 : 2, parametric = block;
    if (v41) {
      b.put(static_cast<int32_t>(dim));
      b.put(int32_t{1});
    } else {
      b.put(int32_t{1});
      b.put(static_cast<int32_t>(dim));
    }
    b.put(static_cast<int32_t>(parametric));
    b.size(to - from, sizeT);
    if (v41) {
      for (size_t i = from; i < to; ++i) b.size(m.nodes[i].tag, sizeT);
      for (size_t i = from; i < to; ++i) {
        for (double v : {m.nodes[i].x, m.nodes[i].y, m.nodes[i].z}) b.put(v);
        if (parametric)
          for (double v : {0.25, 0.75}) b.put(v);
      }
    } else {
      for (size_t i = from; i < to; ++i) {
        b.put(static_cast<int32_t>(m.nodes[i].tag));
        for (double v : {m.nodes[i].x, m.nodes[i].y, m.nodes[i].z}) b.put(v);
        if (parametric)
          for (double v : {0.25, 0.75}) b.put(v);
      }
    }
  }
  b.text("\n$EndNodes\n$Elements\n");
  auto runs = typeRuns(m);
  b.size(runs.size(), sizeT);
  b.size(m.elems.size(), sizeT);
  if (v41) {
    b.size(1, sizeT);
    b.size(9, sizeT);
  }
  for (auto [i, j] : runs) {
    b.put(int32_t{3});  // dim (4.1) / entity tag (4.0): not read
    b.put(int32_t{1});
    b.put(static_cast<int32_t>(m.elems[i].type));
    b.size(j - i, sizeT);
    for (size_t e = i; e < j; ++e) {
      if (v41) {
        b.size(m.elems[e].tag, sizeT);
        for (uint64_t t : m.elems[e].nodes) b.size(t, sizeT);
      } else {
        b.put(static_cast<int32_t>(m.elems[e].tag));
        for (uint64_t t : m.elems[e].nodes) b.put(static_cast<int32_t>(t));
      }
    }
  }
  b.text("\n$EndElements\n");
  writeNodeDataBinary(b, m);
  return b.str();
}

// ---- what every reading of the mixed mesh must give ------------------------------------

std::vector<uint32_t> expectedMixedTets() {
  // Vertices are numbered by appearance: tag 10 -> 0, 20 -> 1, ..., 100 -> 8, 7 -> 9, 200 -> 10.
  std::vector<uint32_t> t;
  const uint32_t hex[8] = {0, 1, 2, 3, 4, 5, 6, 7}, pyr[5] = {1, 2, 6, 5, 8}, wedge[6] = {4, 5, 7, 10, 11, 12};
  splitCell(CellShape::Hexahedron, hex, t);
  splitCell(CellShape::Pyramid, pyr, t);
  t.insert(t.end(), {0, 3, 4, 9});
  splitCell(CellShape::Wedge, wedge, t);
  return t;
}

void expectMixedContent(const RawMesh& m) {
  MModel model = mixedModel();
  ASSERT_EQ(m.vertexCount(), 13u);
  ASSERT_EQ(m.tetCount(), 12u);
  for (size_t i = 0; i < 13; ++i) {
    EXPECT_EQ(m.positions[3 * i], model.nodes[i].x) << i;
    EXPECT_EQ(m.positions[3 * i + 1], model.nodes[i].y) << i;
    EXPECT_EQ(m.positions[3 * i + 2], model.nodes[i].z) << i;
  }
  EXPECT_EQ(m.tets, expectedMixedTets());
  ASSERT_EQ(m.fields.size(), 4u);
  EXPECT_EQ(m.fields[0].name, "temperature");
  EXPECT_EQ(m.fields[1].name, "velocity_x");
  EXPECT_EQ(m.fields[2].name, "velocity_y");
  EXPECT_EQ(m.fields[3].name, "velocity_z");
  for (size_t i = 0; i < 13; ++i) {
    const MNode& n = model.nodes[i];
    EXPECT_EQ(m.fields[0].values[i], n.x + 10 * n.y + 100 * n.z) << i;
    EXPECT_EQ(m.fields[1].values[i], static_cast<double>(n.tag)) << i;
    EXPECT_EQ(m.fields[2].values[i], n.x) << i;
    EXPECT_EQ(m.fields[3].values[i], -1.0) << i;
  }
  std::vector<std::string> notes = {"split 1 hexahedron into 6 tets",
                                    "split 1 prism into 3 tets",
                                    "split 1 pyramid into 2 tets",
                                    "ignored 5 surface/line/point elements",
                                    "field 'temperature': kept time step 0, ignored 1 other $NodeData block(s) of "
                                    "that name",
                                    "field 'velocity' has 3 components: stored as velocity_x, velocity_y, velocity_z",
                                    "skipped field 'pressure': no value for 11 of 13 nodes"};
  EXPECT_EQ(m.notes, notes);
  EXPECT_EQ(m.vertexLocation.size(), 13u);
  EXPECT_EQ(m.tetLocation.size(), 12u);
}

TEST(Gmsh, Ascii22HandChecked) {
  std::string path = gmshDir() + "mixed_22.msh";
  RawMesh m = readGmsh(path);
  expectMixedContent(m);
  EXPECT_EQ(m.source, path);
  EXPECT_FALSE(m.locationIsByte);
  // Nodes are on lines 11..23; the hexahedron on line 32 (6 tets), the pyramid on 33, the
  // tet on 34, the prism on 35.
  for (size_t i = 0; i < 13; ++i) EXPECT_EQ(m.vertexLocation[i], 11 + i);
  std::vector<uint64_t> lines = {32, 32, 32, 32, 32, 32, 33, 33, 34, 35, 35, 35};
  EXPECT_EQ(m.tetLocation, lines);
  EXPECT_EQ(m.describeTet(8), path + ":34: tet 8");
}

TEST(Gmsh, Ascii41HandChecked) {
  RawMesh m = readGmsh(gmshDir() + "mixed_41.msh");
  expectMixedContent(m);
  // 4.1 puts the coordinates after the tags of their block: node 10 at line 14.
  EXPECT_EQ(m.vertexLocation[0], 14u);
  EXPECT_EQ(m.vertexLocation[9], 32u);
  EXPECT_EQ(m.tetLocation[0], 53u);
  EXPECT_EQ(m.tetLocation[8], 57u);
  EXPECT_EQ(m.tetLocation[11], 59u);
}

TEST(Gmsh, Ascii40HandChecked) {
  RawMesh m = readGmsh(gmshDir() + "mixed_40.msh");
  expectMixedContent(m);
  EXPECT_EQ(m.vertexLocation[0], 7u);
  EXPECT_EQ(m.tetLocation[8], 38u);
}

// The element record at a tet's byte location starts with the element's tag.
void expectByteLocations(const RawMesh& m, const std::string& bytes, int tagBytes, bool big) {
  ASSERT_TRUE(m.locationIsByte);
  const uint64_t tagOf[12] = {6, 6, 6, 6, 6, 6, 7, 7, 8, 9, 9, 9};
  for (size_t t = 0; t < 12; ++t) {
    uint64_t at = m.tetLocation[t];
    ASSERT_LE(at + tagBytes, bytes.size());
    unsigned char b[8] = {};
    std::memcpy(b, bytes.data() + at, tagBytes);
    uint64_t v = 0;
    for (int i = 0; i < tagBytes; ++i) v |= static_cast<uint64_t>(b[big ? tagBytes - 1 - i : i]) << (8 * i);
    EXPECT_EQ(v, tagOf[t]) << "tet " << t;
  }
}

TEST(Gmsh, Binary22LittleEndian) {
  std::string bytes = writeBinary22(mixedModel(), false);
  RawMesh m = readGmsh(writeTemp("b22le.msh", bytes));
  expectMixedContent(m);
  expectByteLocations(m, bytes, 4, false);
  // The first node record follows "$MeshFormat\n2.2 1 8\n" + 4 bytes + "\n$EndMeshFormat\n$Nodes\n13\n".
  EXPECT_EQ(m.vertexLocation[0], 20u + 4 + 16 + 7 + 3);
}

TEST(Gmsh, Binary22BigEndian) {
  std::string bytes = writeBinary22(mixedModel(), true);
  RawMesh m = readGmsh(writeTemp("b22be.msh", bytes));
  expectMixedContent(m);
  expectByteLocations(m, bytes, 4, true);
}

TEST(Gmsh, Binary41SizeT8LittleEndian) {
  std::string bytes = writeBinary4(mixedModel(), false, 8, true);
  RawMesh m = readGmsh(writeTemp("b41le.msh", bytes));
  expectMixedContent(m);
  expectByteLocations(m, bytes, 8, false);
}

TEST(Gmsh, Binary41SizeT4BigEndian) {
  std::string bytes = writeBinary4(mixedModel(), true, 4, true);
  RawMesh m = readGmsh(writeTemp("b41be4.msh", bytes));
  expectMixedContent(m);
  expectByteLocations(m, bytes, 4, true);
}

TEST(Gmsh, Binary40) {
  std::string bytes = writeBinary4(mixedModel(), false, 8, false);
  RawMesh m = readGmsh(writeTemp("b40.msh", bytes));
  expectMixedContent(m);
  expectByteLocations(m, bytes, 4, false);
}

TEST(Gmsh, RealGmshHybrid22Binary) {
  // Written by Gmsh 4.8.4: 1 hexahedron, 1 pyramid, 24 tets, 69 lower-dimensional elements.
  RawMesh m = readGmsh(gmshDir() + "real_hybrid_22_bin.msh");
  EXPECT_EQ(m.vertexCount(), 22u);
  EXPECT_EQ(m.tetCount(), 24u + 6 + 2);
  std::vector<std::string> notes = {"split 1 hexahedron into 6 tets", "split 1 pyramid into 2 tets",
                                    "ignored 69 surface/line/point elements"};
  EXPECT_EQ(m.notes, notes);
  EXPECT_TRUE(m.locationIsByte);
  for (uint32_t v : m.tets) EXPECT_LT(v, 22u);
  // The geometry: two unit cubes on top of each other.
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    EXPECT_GE(m.positions[3 * i + 2], -1e-12);
    EXPECT_LE(m.positions[3 * i + 2], 2 + 1e-12);
  }
}

TEST(Gmsh, RealGmshPrism41BinaryWithField) {
  // Written by Gmsh 4.8.4 with a view temp = x + 10y + 100z (time step 0) and 7 (step 1).
  RawMesh m = readGmsh(gmshDir() + "real_prism_41_bin.msh");
  EXPECT_EQ(m.vertexCount(), 12u);
  EXPECT_EQ(m.tetCount(), 12u);
  ASSERT_EQ(m.fields.size(), 1u);
  EXPECT_EQ(m.fields[0].name, "temp");
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    const double* p = &m.positions[3 * i];
    EXPECT_NEAR(m.fields[0].values[i], p[0] + 10 * p[1] + 100 * p[2], 1e-9) << i;
  }
  EXPECT_NE(std::find(m.notes.begin(), m.notes.end(), "split 4 prisms into 12 tets"), m.notes.end());
}

TEST(Gmsh, SparseHugeNodeTags) {
  // 4.1 node tags are size_t and may be far apart: the sorted lookup handles them.
  std::string text =
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 5 9000000000000000000\n3 1 0 4\n"
      "9000000000000000000\n5\n123456789012\n77\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n"
      "$Elements\n1 1 1 1\n3 1 4 1\n1 77 123456789012 5 9000000000000000000\n$EndElements\n";
  RawMesh m = readGmsh(writeTemp("sparse.msh", text));
  ASSERT_EQ(m.tetCount(), 1u);
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{3, 2, 1, 0}));
}

TEST(Gmsh, UnknownNodeTagNamesElementAndLine) {
  std::string text =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n"
      "$Elements\n2\n11 4 0 1 2 3 4\n12 4 0 1 2 3 99\n$EndElements\n";
  std::string path = writeTemp("unknown_tag.msh", text);
  std::string msg = errorOf([&] { readGmsh(path); });
  EXPECT_EQ(msg, path + ":14: element 12: node tag 99 is not defined in $Nodes");
}

TEST(Gmsh, HigherOrderRefusedWithTypeAndElement) {
  std::string text =
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
      "$EndNodes\n$Elements\n1 1 42 42\n3 1 11 1\n42 1 2 3 4 1 2 3 4 1 2\n$EndElements\n";
  std::string path = writeTemp("order2.msh", text);
  std::string msg = errorOf([&] { readGmsh(path); });
  EXPECT_NE(msg.find(path + ":19: element 42: higher-order element type 11 (10-node second-order tetrahedron)"),
            std::string::npos)
      << msg;
}

TEST(Gmsh, MissingFile) {
  std::string msg = errorOf([] { readGmsh("/nonexistent/photic/x.msh"); });
  EXPECT_NE(msg.find("/nonexistent/photic/x.msh"), std::string::npos);
}

// Every prefix of a binary file and every single-byte corruption: an InputError or a mesh,
// never a crash or another exception.
void fuzz(const std::string& name, const std::string& bytes) {
  size_t refused = 0, total = 0;
  auto attempt = [&](const std::string& data) {
    ++total;
    std::string path = writeTemp(name, data);
    try {
      RawMesh m = readGmsh(path);
      for (uint32_t v : m.tets) ASSERT_LT(v, m.vertexCount());
      for (const RawField& f : m.fields) ASSERT_EQ(f.values.size(), m.vertexCount());
    } catch (const InputError&) {
      ++refused;
    }
  };
  for (size_t n = 0; n < bytes.size(); ++n) attempt(bytes.substr(0, n));
  for (size_t i = 0; i < bytes.size(); i += 3) {
    std::string b = bytes;
    b[i] = static_cast<char>(b[i] ^ 0xA5);
    attempt(b);
  }
  EXPECT_GT(refused, total / 2);
}

TEST(Gmsh, FuzzBinary22) { fuzz("fuzz22.msh", writeBinary22(mixedModel(), false)); }
TEST(Gmsh, FuzzBinary41) { fuzz("fuzz41.msh", writeBinary4(mixedModel(), true, 8, true)); }
TEST(Gmsh, FuzzAscii41) { fuzz("fuzz41a.msh", readFileBytes(gmshDir() + "mixed_41.msh")); }

// tests/data/bad/gmsh_*: each file beside its .expect gives one InputError, one line, naming
// the file and containing the expected substring.
TEST(Gmsh, BrokenFileCorpus) {
  EXPECT_GE(test::expectCorpusErrors("gmsh_", [](const std::string& f) { readGmsh(f); }), 20);
}

}  // namespace
}  // namespace photic
