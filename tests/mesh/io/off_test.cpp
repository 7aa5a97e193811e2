// OFF tet reader and writer: hand-made files, the broken-file corpus, the data sets, and
// write/read round trips.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/io/mesh_io.h"
#include "test_support.h"

namespace photic {
namespace {

namespace fs = std::filesystem;

std::string offDir() { return test::testDataDir() + "/off/"; }

std::string writeTemp(const std::string& dir, const std::string& name, const std::string& text) {
  std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The message of the InputError that reading path throws ("" when it does not throw).
std::string offError(const std::string& path) {
  try {
    readOff(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expectTiny(const RawMesh& m) {
  ASSERT_EQ(m.vertexCount(), 5u);
  ASSERT_EQ(m.tetCount(), 2u);
  EXPECT_EQ(m.positions, (std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1}));
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{0, 1, 2, 3, 1, 2, 3, 4}));
  ASSERT_EQ(m.fields.size(), 1u);
  EXPECT_EQ(m.fields[0].name, "scalar");
  EXPECT_EQ(m.fields[0].values, (std::vector<double>{1, 2, 3, 4, 5.5}));
  EXPECT_EQ(m.vertexLocation.size(), 5u);
  EXPECT_EQ(m.tetLocation.size(), 2u);
  EXPECT_FALSE(m.locationIsByte);
}

TEST(OffRead, Tiny) {
  RawMesh m = readOff(offDir() + "tiny.off");
  expectTiny(m);
  EXPECT_EQ(m.source, offDir() + "tiny.off");
  EXPECT_EQ(m.vertexLocation, (std::vector<uint64_t>{2, 3, 4, 5, 6}));
  EXPECT_EQ(m.tetLocation, (std::vector<uint64_t>{7, 8}));
  EXPECT_NE(m.describeTet(1).find("tiny.off:8"), std::string::npos) << m.describeTet(1);
}

TEST(OffRead, KeywordCommentsAndBlankLines) {
  RawMesh m = readOff(offDir() + "keyword_comments.off");
  expectTiny(m);
  EXPECT_EQ(m.vertexLocation, (std::vector<uint64_t>{6, 7, 8, 10, 11}));
  EXPECT_EQ(m.tetLocation, (std::vector<uint64_t>{13, 14}));
}

TEST(OffRead, CrLfLineEnds) { expectTiny(readOff(offDir() + "crlf.off")); }

TEST(OffRead, NoScalarColumn) {
  RawMesh m = readOff(offDir() + "no_scalar.off");
  EXPECT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.tetCount(), 1u);
  EXPECT_TRUE(m.fields.empty());
}

TEST(OffRead, SeveralFieldColumns) {
  RawMesh m = readOff(offDir() + "two_fields.off");  // also: no newline at the end
  ASSERT_EQ(m.fields.size(), 2u);
  EXPECT_EQ(m.fields[0].name, "scalar0");
  EXPECT_EQ(m.fields[1].name, "scalar1");
  EXPECT_EQ(m.fields[0].values, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(m.fields[1].values, (std::vector<double>{-1, -2, -3e-2, 4.5e3}));
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{0, 1, 2, 3}));
}

TEST(OffRead, EmptyMeshIsSyntacticallyValid) {
  std::string dir = test::tempDir("off_empty_mesh");
  RawMesh m = readOff(writeTemp(dir, "e.off", "0 0\n"));
  EXPECT_EQ(m.vertexCount(), 0u);
  EXPECT_EQ(m.tetCount(), 0u);
}

TEST(OffRead, MissingFile) {
  std::string msg = offError("/nonexistent/photic/x.off");
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

// Every tests/data/bad/off_* file: InputError naming the file and holding the .expect text.
TEST(OffErrors, BrokenCorpus) {
  EXPECT_GE(test::expectCorpusErrors("off_", [](const std::string& f) { readOff(f); }), 15);
}

TEST(OffErrors, InlineCases) {
  std::string dir = test::tempDir("off_errors");
  struct Case {
    const char* text;
    const char* expect;
  } cases[] = {
      {"", "empty file"},
      {"# only a comment\n\n", "empty file"},
      {"OFF\n", "empty file"},
      {"4\n", "expected the tet count"},
      {"4\n1\n", "header 'nverts ntets' on one line"},
      {"-4 1\n", "non-negative"},
      {"4 1 0\n", "surface OFF"},
      {"4 1 x\n", "found also 'x'"},
      {"1.5 1\n", "(an integer)"},
      {"4294967296 1\n", "exceeds the limit"},
      {"4000000000 1\n0 0 0\n", "cannot fit"},
      {"1 4000000000\n0 0 0\n", "cannot fit"},
      {"3 0\n0 0 0\n0 0\n0 0 0\n    \n", ":3: vertex 1 has 2 value(s)"},
      {"3 0\n0 0 0\n0\n0 0 0\n  \n", ":3: vertex 1 has 1 value(s)"},
      {"2 0\n0 0 0\n0 0    \n", ":3: vertex 1: expected the z coordinate, found end of file"},
      {"2 0\n0 0 0 5\n0 0 0     \n", ":3: vertex 1: expected scalar 0, found end of file"},
      {"1 1\n0 0 0\n0 0 0 1\n", ":3: tet 0: vertex index 1 out of range (the file has 1 vertices"},
      {"1 1\n0 0 0\n0 0 0 0 # fine comment\n", ""},
      {"1 1\n0 0 0\n0 0 0\n0\n", ":3: tet 0 has 3 vertex indices"},
      {"1 1\n0 0 0\n0 0 0 99999999999999999999\n", "out-of-range integer"},
      {"1 1\n0 0 1e999\n0 0 0 0\n", "expected vertex z coordinate (a number), found '1e999'"},
      {"1 1\n0 0 0\n0 0 0 0 0\n", ":3: tet 0 has more than 4 vertex indices"},
      {"1 2\n# padding padding\n0 0 0\n0 0 0 0\n0 0",
       ":5: tet 1: expected 4 vertex indices, found end of file"},
      {"1 1\n0 0 0\n0 0 0 0\n0\n", ":4: unexpected '0' after the last of the 1 tets"},
      {"1 2\n0 0 0\n0 0 0 0\n              \n", "expected tet 1 of 2, found end of file"},
      {"1 2\n0 0 0\n0 0 0 0\n", "cannot fit"},
      {"OFF\nOFF\n", "expected the vertex count"},
  };
  int i = 0;
  for (const Case& c : cases) {
    std::string path = writeTemp(dir, "case" + std::to_string(i++) + ".off", c.text);
    std::string msg = offError(path);
    if (std::string(c.expect).empty()) {
      EXPECT_EQ(msg, "") << c.text;
      continue;
    }
    EXPECT_NE(msg.find(path), std::string::npos) << c.text << " -> " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos)
        << "'" << c.text << "' -> '" << msg << "', expected '" << c.expect << "'";
  }
}

TEST(OffErrors, WideFirstLineDoesNotAllocateFromTheCount) {
  // 100 columns on the first vertex line and 20 vertices announced: the field arrays
  // (20 x 97 values) are not sized before the file is known to hold them.
  std::string text = "20 0\n";
  for (int c = 0; c < 100; ++c) text += "1 ";
  text += "\n" + std::string(100, ' ') + "\n";
  std::string path = writeTemp(test::tempDir("off_wide"), "w.off", text);
  std::string msg = offError(path);
  EXPECT_NE(msg.find(":2: 19 further vertex lines cannot fit"), std::string::npos) << msg;
}

TEST(OffErrors, GarbageNeverCrashes) {
  // Random bytes and random cuts of a valid file: an InputError or a mesh, nothing else.
  std::string dir = test::tempDir("off_garbage");
  std::string valid = readFileBytes(offDir() + "keyword_comments.off");
  uint32_t state = 12345;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  for (int i = 0; i < 300; ++i) {
    std::string text;
    if (i % 3 == 0) {
      text = valid.substr(0, next() % valid.size());
    } else {
      text = valid;
      for (int k = 0; k < 3; ++k) text[next() % text.size()] = static_cast<char>(next() % 256);
    }
    std::string path = writeTemp(dir, "g.off", text);
    try {
      RawMesh m = readOff(path);
      for (uint32_t v : m.tets) EXPECT_LT(v, m.vertexCount());
    } catch (const InputError&) {
    }
  }
}

// --- writer

TEST(OffWrite, RoundTripFloat32Values) {
  RawMesh m;
  m.source = "memory";
  uint32_t state = 7;
  auto rnd = [&] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(static_cast<int32_t>(state)) * 1.2345e-7f;
  };
  for (int v = 0; v < 100; ++v)
    for (int c = 0; c < 3; ++c) m.positions.push_back(rnd());
  m.positions[0] = 1e-30f;  // tiny and huge magnitudes, integers, zero
  m.positions[1] = 3.0e+30f;
  m.positions[2] = 100;
  m.positions[3] = -0.0;
  RawField f{"density", {}}, g{"other", {}};
  for (int v = 0; v < 100; ++v) {
    f.values.push_back(rnd());
    g.values.push_back(v);
  }
  m.fields = {f, g};
  for (uint32_t t = 0; t < 30; ++t) m.tets.insert(m.tets.end(), {t, t + 1, t + 2, t + 3});
  std::string dir = test::tempDir("off_write");
  std::string path = dir + "/out.off";
  writeOff(m, path, "density");
  RawMesh back = readOff(path);
  ASSERT_EQ(back.vertexCount(), 100u);
  EXPECT_EQ(back.tets, m.tets);
  ASSERT_EQ(back.fields.size(), 1u);
  EXPECT_EQ(back.fields[0].name, "scalar");
  for (size_t i = 0; i < m.positions.size(); ++i)
    EXPECT_EQ(static_cast<float>(back.positions[i]), static_cast<float>(m.positions[i])) << i;
  for (size_t v = 0; v < 100; ++v) EXPECT_EQ(static_cast<float>(back.fields[0].values[v]), f.values[v]) << v;
  // %.9g like the data sets: 100 is written as "100", the header has no keyword.
  std::string text = readFileBytes(path);
  EXPECT_EQ(text.rfind("100 30\n1e-30 2.99999989e+30 100 ", 0), 0u) << text.substr(0, 80);
  EXPECT_FALSE(fs::exists(path + ".tmp" + std::to_string(::getpid())));

  writeOff(m, path, "other");
  EXPECT_EQ(readOff(path).fields[0].values, g.values);
  writeOff(m, path);  // the first field by default
  EXPECT_EQ(static_cast<float>(readOff(path).fields[0].values[5]), f.values[5]);
}

TEST(OffWrite, DoublesAreNotRounded) {
  RawMesh m;
  m.positions = {0.1, 1.0 / 3.0, 2e-300, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.tets = {0, 1, 2, 3};
  std::string path = test::tempDir("off_write_double") + "/d.off";
  writeOff(m, path);
  RawMesh back = readOff(path);
  EXPECT_EQ(back.positions, m.positions);  // exact: the shortest round-trip text
  EXPECT_TRUE(back.fields.empty());        // no field: 3 columns
  EXPECT_EQ(readFileBytes(path).substr(0, 13), "4 1\n0.1 0.333");
}

TEST(OffWrite, UnknownFieldIsAnInputError) {
  RawMesh m;
  m.source = "src.off";
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.tets = {0, 1, 2, 3};
  m.fields = {{"a", {1, 2, 3, 4}}};
  std::string path = test::tempDir("off_write_field") + "/x.off";
  try {
    writeOff(m, path, "b");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no such field (fields: a)"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(OffWrite, UnwritablePathIsAnInputError) {
  RawMesh m;
  m.positions = {0, 0, 0};
  EXPECT_THROW(writeOff(m, "/nonexistent/photic/dir/x.off"), InputError);
}

// --- the data sets

TEST(OffDatasets, CountsOfEveryDerivedFile) {
  PHOTIC_REQUIRE_DATASETS(dir);
  struct Expect {
    const char* file;
    size_t verts, tets;
  } sets[] = {{"bluntfin/bluntfin.off", 40960, 187395},  {"oxygen_post/post.off", 109744, 513375},
              {"combustor/comb.off", 47025, 215040},     {"rectgrid2/RectGrid2.off", 17061, 73600},
              {"carotid/carotid.off", 167580, 792000},   {"disk_out_ref/disk_out_ref.off", 8499, 44832},
              {"torso/torso_laplace.off", 12207, 71381}, {"torso/torso_skin_harmonic.off", 12207, 71381},
              {"torso/heart_tmp.off", 2001, 8144}};
  for (const Expect& e : sets) {
    RawMesh m = readOff(dir + "/" + e.file);
    EXPECT_EQ(m.vertexCount(), e.verts) << e.file;
    EXPECT_EQ(m.tetCount(), e.tets) << e.file;
    ASSERT_EQ(m.fields.size(), 1u) << e.file;
  }
}

TEST(OffDatasets, OxygenPostScalarRange) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readOff(dir + "/oxygen_post/post.off");
  double lo = 1e300, hi = -1e300;
  for (double v : m.fields[0].values) lo = std::min(lo, v), hi = std::max(hi, v);
  EXPECT_NEAR(lo, -0.5415, 1e-4);
  EXPECT_NEAR(hi, 4.3958, 1e-4);
  EXPECT_EQ(m.tetLocation.back(), 1u + 109744u + 513375u);
}

TEST(OffDatasets, ReadThenWriteReproducesTheFile) {
  // %.9g text read into doubles and written again is byte-identical.
  PHOTIC_REQUIRE_DATASETS(dir);
  for (const char* file : {"bluntfin/bluntfin.off", "torso/heart_tmp.off", "carotid/carotid.off"}) {
    std::string in = dir + "/" + file;
    RawMesh m = readOff(in);
    std::string out = test::tempDir("off_rewrite") + "/x.off";
    writeOff(m, out);
    EXPECT_TRUE(readFileBytes(out) == readFileBytes(in)) << file;
  }
}

}  // namespace
}  // namespace photic
