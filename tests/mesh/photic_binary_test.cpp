#include "mesh/io/photic_binary.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/build/grid.h"
#include "mesh/io/mesh_io.h"
#include "mesh_invariants.h"
#include "test_support.h"

namespace photic {
namespace {

TetMesh sampleMesh() {
  GridSpec spec;
  spec.points = {6, 5, 4};
  spec.split = GridSplit::Five;
  return TetMesh::build(buildGrid(spec, {{"x2", [](const glm::dvec3& p) { return p.x * p.x; }},
                                         {"yz", [](const glm::dvec3& p) { return p.y * p.z; }}}));
}

TEST(PhoticBinary, RoundTripIsExact) {
  TetMesh a = sampleMesh();
  std::string path = test::tempDir("ptm") + "/a.ptm";
  writePhoticBinary(a, path);
  EXPECT_EQ(detectFormat(path), MeshFormat::PhoticBinary);
  TetMesh b = readPhoticBinary(path);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.neighbors, b.neighbors);
  EXPECT_EQ(a.boundaryFaces, b.boundaryFaces);
  EXPECT_EQ(a.boundaryComponents, b.boundaryComponents);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (size_t i = 0; i < a.fields.size(); ++i) {
    EXPECT_EQ(a.fields[i].name, b.fields[i].name);
    EXPECT_EQ(a.fields[i].values, b.fields[i].values);
  }
  EXPECT_EQ(a.normalization.center, b.normalization.center);
  EXPECT_EQ(a.normalization.scale, b.normalization.scale);
  EXPECT_EQ(a.report.inputTets, b.report.inputTets);
  EXPECT_EQ(a.barycentric, b.barycentric);
  EXPECT_EQ(a.insphere, b.insphere);
  test::expectMeshInvariants(b);
}

TEST(PhoticBinary, DamagedFilesAreInputErrors) {
  TetMesh a = sampleMesh();
  std::string dir = test::tempDir("ptm_bad");
  writePhoticBinary(a, dir + "/good.ptm");
  std::string bytes = readFileBytes(dir + "/good.ptm");
  auto expectError = [&](const std::string& data, const std::string& substring) {
    std::string path = dir + "/bad.ptm";
    writeFileAtomic(path, data);
    try {
      readPhoticBinary(path);
      ADD_FAILURE() << "no error for " << substring;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(substring), std::string::npos) << e.what();
    }
  };
  expectError(bytes.substr(0, bytes.size() / 2), "bad.ptm: byte");
  expectError(bytes.substr(0, 5), "PHOTICTM");
  std::string wrongVersion = bytes;
  wrongVersion[8] = 9;
  expectError(wrongVersion, "unsupported .ptm version 9");
  // A huge vertex count must not allocate.
  std::string huge = bytes;
  uint64_t n = 1ull << 60;
  std::memcpy(&huge[16], &n, 8);
  expectError(huge, "vertex positions");
  // A neighbour code pointing nowhere.
  std::string corrupt = bytes;
  size_t fieldsBytes = 0;
  for (const Field& f : a.fields) fieldsBytes += 4 + f.name.size() + 8 + 4 * f.values.size();
  size_t nbEnd = bytes.size() - 8 - fieldsBytes - 4 * a.boundaryFaces.size();
  uint32_t bogus = 0x12345678;
  std::memcpy(&corrupt[nbEnd - 4 * 7], &bogus, 4);
  expectError(corrupt, "inconsistent");
}

}  // namespace
}  // namespace photic
