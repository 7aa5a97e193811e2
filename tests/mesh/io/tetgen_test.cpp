// TetGen .node/.ele reader and the headerless .pts/.tet pairs: files written by TetGen 1.5
// and by hand (tests/data/tetgen), the shared torso and heart meshes, and the broken-file
// corpus (tests/data/bad/tetgen_*).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/pts_tet.h"
#include "test_support.h"

namespace photic {
namespace {

namespace fs = std::filesystem;

std::string tetgenDir() { return test::testDataDir() + "/tetgen/"; }

using test::errorOf;

double signedVolume(const RawMesh& m, size_t t) {
  const double* p[4];
  for (int k = 0; k < 4; ++k) p[k] = &m.positions[3 * m.tets[4 * t + k]];
  double a[3], b[3], c[3];
  for (int i = 0; i < 3; ++i) {
    a[i] = p[1][i] - p[0][i];
    b[i] = p[2][i] - p[0][i];
    c[i] = p[3][i] - p[0][i];
  }
  return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
          a[2] * (b[0] * c[1] - b[1] * c[0])) /
         6;
}

double totalVolume(const RawMesh& m) {
  double v = 0;
  for (size_t t = 0; t < m.tetCount(); ++t) v += std::abs(signedVolume(m, t));
  return v;
}

TEST(TetGen, CubeOneBasedWithAttributeAndMarkers) {
  const std::string ele = tetgenDir() + "cube.ele";
  RawMesh m = readTetGen(tetgenDir() + "cube.node");
  EXPECT_EQ(m.source, ele);
  ASSERT_EQ(m.vertexCount(), 9u);
  ASSERT_EQ(m.tetCount(), 12u);
  // Line 2 of cube.ele: "1  1 6 2 9" -> 0-based 0 5 1 8.
  EXPECT_EQ((std::vector<uint32_t>(m.tets.begin(), m.tets.begin() + 4)), (std::vector<uint32_t>{0, 5, 1, 8}));
  EXPECT_EQ((std::vector<uint32_t>(m.tets.end() - 4, m.tets.end())), (std::vector<uint32_t>{7, 3, 2, 8}));
  for (size_t t = 0; t < 12; ++t) {
    EXPECT_EQ(m.tetLocation[t], t + 2);
    EXPECT_EQ(m.tets[4 * t + 3], 8u);  // every tet holds the centre
  }
  EXPECT_TRUE(m.vertexLocation.empty());
  EXPECT_NEAR(totalVolume(m), 1.0, 1e-12);
  EXPECT_EQ(m.positions[3 * 8], 0.5);
  ASSERT_EQ(m.fields.size(), 1u);
  EXPECT_EQ(m.fields[0].name, "attribute0");
  for (size_t v = 0; v < 9; ++v) {
    const double* p = &m.positions[3 * v];
    EXPECT_EQ(m.fields[0].values[v], p[0] + 10 * p[1] + 100 * p[2]) << v;
  }
  EXPECT_EQ(m.notes, (std::vector<std::string>{"1-based indices (the first point index in " + tetgenDir() +
                                               "cube.node is 1)"}));
  EXPECT_EQ(m.describeTet(3), ele + ":5: tet 3");
}

TEST(TetGen, NodeEleOrStemGiveTheSameMesh) {
  RawMesh a = readTetGen(tetgenDir() + "cube.node");
  RawMesh b = readTetGen(tetgenDir() + "cube.ele");
  RawMesh c = readTetGen(tetgenDir() + "cube");
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.positions, c.positions);
  EXPECT_EQ(a.tets, c.tets);
  // And through the format dispatcher.
  RawMesh d = readMesh(tetgenDir() + "cube.ele");
  EXPECT_EQ(a.tets, d.tets);
}

TEST(TetGen, QuadraticZeroBasedKeepsCorners) {
  // tetgen -Qzo2: 0-based, 10 nodes per tet; the first 4 are the corners.
  RawMesh m = readTetGen(tetgenDir() + "cube_o2.ele");
  ASSERT_EQ(m.vertexCount(), 35u);
  ASSERT_EQ(m.tetCount(), 12u);
  EXPECT_EQ((std::vector<uint32_t>(m.tets.begin(), m.tets.begin() + 4)), (std::vector<uint32_t>{0, 5, 1, 8}));
  for (uint32_t v : m.tets) EXPECT_LT(v, 9u);  // corners are the first 9 points
  EXPECT_NEAR(totalVolume(m), 1.0, 1e-12);
  ASSERT_EQ(m.fields.size(), 1u);
  // Midpoints carry interpolated attributes: still x + 10y + 100z.
  for (size_t v = 0; v < 35; ++v) {
    const double* p = &m.positions[3 * v];
    EXPECT_NEAR(m.fields[0].values[v], p[0] + 10 * p[1] + 100 * p[2], 1e-9) << v;
  }
  ASSERT_EQ(m.notes.size(), 2u);
  EXPECT_EQ(m.notes[0], "0-based indices (the first point index in " + tetgenDir() + "cube_o2.node is 0)");
  EXPECT_EQ(m.notes[1], "kept the 4 corner nodes of 12 quadratic (10-node) tetrahedra; 26 points used only as mid-edge "
                        "nodes stay unused");
}

TEST(TetGen, RegionAttributesIgnoredWithNote) {
  RawMesh m = readTetGen(tetgenDir() + "box_region.ele");
  EXPECT_EQ(m.vertexCount(), 8u);
  EXPECT_EQ(m.tetCount(), 6u);
  EXPECT_TRUE(m.fields.empty());
  EXPECT_NEAR(totalVolume(m), 2.0, 1e-12);
  EXPECT_EQ(m.notes.back(), "ignored 1 region attribute(s) per tetrahedron");
}

TEST(TetGen, HeaderDefaultsCommentsAndNoFinalNewline) {
  std::string dir = test::tempDir("tetgen_defaults");
  // Only the point count on the header line; comments everywhere; no newline at the end.
  writeFileAtomic(dir + "/m.node", "# points\n4 # count only\n\n1 0 0 0 # first\n2 1 0 0\n3 0 1 0\n4 0 0 1");
  writeFileAtomic(dir + "/m.ele", "1\n# one tet\n1 1 2 3 4");
  RawMesh m = readTetGen(dir + "/m");
  EXPECT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.tetLocation, (std::vector<uint64_t>{3}));
  EXPECT_NEAR(totalVolume(m), 1.0 / 6, 1e-15);
}

TEST(TetGen, MissingFilesNamed) {
  std::string dir = test::tempDir("tetgen_missing");
  writeFileAtomic(dir + "/only.node", "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n");
  std::string msg = errorOf([&] { readTetGen(dir + "/only.node"); });
  EXPECT_EQ(msg.rfind(dir + "/only.ele: cannot open", 0), 0u) << msg;
  msg = errorOf([&] { readTetGen(dir + "/nothing"); });
  EXPECT_EQ(msg.rfind(dir + "/nothing.node: cannot open", 0), 0u) << msg;
}

TEST(TetGen, PtsTetOneBased) {
  RawMesh m = readTetGen(tetgenDir() + "tiny.pts");
  EXPECT_EQ(m.source, tetgenDir() + "tiny.tet");
  EXPECT_EQ(m.vertexCount(), 5u);
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{0, 1, 2, 3, 1, 2, 3, 4}));
  EXPECT_EQ(m.tetLocation, (std::vector<uint64_t>{1, 2}));
  EXPECT_EQ(m.notes, (std::vector<std::string>{"1-based vertex indices in " + tetgenDir() +
                                               "tiny.tet (no index 0 appears)"}));
  // readPtsTet is the same reader, by .tet path or stem.
  EXPECT_EQ(readPtsTet(tetgenDir() + "tiny.tet").tets, m.tets);
  EXPECT_EQ(readPtsTet(tetgenDir() + "tiny").tets, m.tets);
  EXPECT_EQ(readTetGen(tetgenDir() + "tiny").tets, m.tets);
}

TEST(TetGen, PtsTetZeroBased) {
  RawMesh m = readTetGen(tetgenDir() + "tiny0.tet");
  EXPECT_EQ(m.tets, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.positions[3], 1.5);
  EXPECT_NEAR(totalVolume(m), 1.5 * 1.5 * 1.5 / 6, 1e-15);
  EXPECT_EQ(m.notes[0], "0-based vertex indices in " + tetgenDir() + "tiny0.tet (index 0 appears)");
}

TEST(TetGen, TorsoDataset) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readTetGen(dir + "/torso/torso.tet");
  EXPECT_EQ(m.vertexCount(), 12207u);
  EXPECT_EQ(m.tetCount(), 71381u);
  EXPECT_EQ(m.notes[0], "1-based vertex indices in " + dir + "/torso/torso.tet (no index 0 appears)");
  // Line 1 of torso.tet: "792 3819 2186 4589"; line 1 of torso.pts: "-38.600000 126.100000 356.400000".
  EXPECT_EQ((std::vector<uint32_t>(m.tets.begin(), m.tets.begin() + 4)),
            (std::vector<uint32_t>{791, 3818, 2185, 4588}));
  EXPECT_EQ(m.positions[0], -38.6);
  EXPECT_EQ(m.positions[2], 356.4);
  EXPECT_EQ(m.tetLocation.back(), 71381u);
  // Every tet of the torso is positively oriented with a non-zero volume.
  size_t positive = 0;
  for (size_t t = 0; t < m.tetCount(); ++t) positive += signedVolume(m, t) > 0;
  EXPECT_EQ(positive, m.tetCount());
}

TEST(TetGen, HeartDataset) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readTetGen(dir + "/torso/heart.pts");
  EXPECT_EQ(m.vertexCount(), 2001u);
  EXPECT_EQ(m.tetCount(), 8144u);
  EXPECT_EQ(m.notes[0], "0-based vertex indices in " + dir + "/torso/heart.tet (index 0 appears)");
  // Line 1 of heart.tet: "54 653 64 1906" (0-based).
  EXPECT_EQ((std::vector<uint32_t>(m.tets.begin(), m.tets.begin() + 4)), (std::vector<uint32_t>{54, 653, 64, 1906}));
  // The stem works too.
  EXPECT_EQ(readTetGen(dir + "/torso/heart").tetCount(), 8144u);
}

// Every prefix of either file: an InputError, or (when only the trailing comment was cut)
// the whole mesh; never a crash or a partial mesh.
TEST(TetGen, TruncationNeverCrashes) {
  std::string dir = test::tempDir("tetgen_fuzz");
  const std::string node = readFileBytes(tetgenDir() + "cube_o2.node");
  const std::string ele = readFileBytes(tetgenDir() + "cube_o2.ele");
  size_t refused = 0, attempts = 0;
  auto attempt = [&](const std::string& file, const std::string& bytes) {
    ++attempts;
    writeFileAtomic(dir + file, bytes);
    try {
      RawMesh m = readTetGen(dir + "/f.ele");
      EXPECT_EQ(m.vertexCount(), 35u);
      EXPECT_EQ(m.tetCount(), 12u);
    } catch (const InputError&) {
      ++refused;
    }
  };
  writeFileAtomic(dir + "/f.node", node);
  for (size_t n = 0; n < ele.size(); ++n) attempt("/f.ele", ele.substr(0, n));
  writeFileAtomic(dir + "/f.ele", ele);
  for (size_t n = 0; n < node.size(); ++n) attempt("/f.node", node.substr(0, n));
  EXPECT_GT(refused, attempts * 9 / 10);
}

// tests/data/bad/tetgen_*: the file beside each .expect gives one InputError, on one line,
// naming that file and containing the expected substring.
TEST(TetGen, BrokenFileCorpus) {
  EXPECT_GE(test::expectCorpusErrors("tetgen_", [](const std::string& f) { readTetGen(f); }), 30);
}

}  // namespace
}  // namespace photic
