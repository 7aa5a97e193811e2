// The VTU reader (every encoding VTK writes), the VTU writer (round trips in each of its
// encodings), base64, the shared data set and the broken-file corpus.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "mesh/io/base64.h"
#include "mesh/io/mesh_io.h"
#include "mesh/io/vtk_common.h"
#include "vtk_test_mesh.h"

namespace photic {
namespace {

using test::expectMixedMesh;
using test::totalVolume;
using test::writeTempFile;

class VtuMixed : public ::testing::TestWithParam<const char*> {};

TEST_P(VtuMixed, ReadsTheMixedMesh) { expectMixedMesh(readVtu(test::testDataDir() + "/vtk/" + GetParam())); }

// Written by VTK 9.1: inline ascii and base64, appended raw and base64, zlib blocks of 64
// bytes (several per array), UInt32 and UInt64 headers, both byte orders, Int32 and Int64 ids.
INSTANTIATE_TEST_SUITE_P(VtkWritten, VtuMixed,
                         ::testing::Values("mixed_ascii.vtu", "mixed_base64.vtu", "mixed_base64_zlib.vtu",
                                           "mixed_appended.vtu", "mixed_appended_zlib.vtu",
                                           "mixed_appended_base64.vtu",
                                           "mixed_appended_base64_zlib_uint32.vtu",
                                           "mixed_appended_uint32_bigendian_int32.vtu",
                                           "mixed_base64_zlib_uint32_bigendian.vtu"),
                         [](const auto& info) {
                           std::string s = info.param;
                           return s.substr(6, s.size() - 10);
                         });

TEST(Vtu, AsciiLocationsAreLines) {
  RawMesh m = readVtu(test::testDataDir() + "/vtk/mixed_ascii.vtu");
  EXPECT_FALSE(m.locationIsByte);
  ASSERT_EQ(m.vertexLocation.size(), 16u);
  EXPECT_EQ(m.vertexLocation[0], 52u);  // the Points DataArray opens on line 51, two points a line
  EXPECT_EQ(m.vertexLocation[2], 53u);
  ASSERT_EQ(m.tetLocation.size(), 18u);
  EXPECT_EQ(m.tetLocation[0], 72u);  // connectivity opens on line 71
}

TEST(Vtu, BinaryLocationsAreTheDataArrayLine) {
  RawMesh m = readVtu(test::testDataDir() + "/vtk/mixed_appended.vtu");
  ASSERT_EQ(m.tetLocation.size(), 18u);
  EXPECT_FALSE(m.locationIsByte);
  EXPECT_GT(m.tetLocation[0], 1u);
  EXPECT_EQ(m.tetLocation[0], m.tetLocation[17]);
}

TEST(Vtu, MergesPieces) {
  // Two pieces of one tet each; indices are local to the piece. "b" is only in piece 0.
  const std::string text = R"(<?xml version="1.0"?>
<!-- hand-written -->
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
  <UnstructuredGrid>
    <Piece NumberOfPoints="4" NumberOfCells="1">
      <PointData Scalars="a">
        <DataArray type="Float32" Name="a" format="ascii">1 2 3 4</DataArray>
        <DataArray type="Float32" Name="b" format="ascii">0 0 0 0</DataArray>
      </PointData>
      <Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>
      <Cells>
        <DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3</DataArray>
        <DataArray type="Int32" Name="offsets" format="ascii">4</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">10</DataArray>
      </Cells>
    </Piece>
    <Piece NumberOfPoints="4" NumberOfCells="2">
      <PointData>
        <DataArray type="Float64" Name="a" format="ascii">5 6 7 8</DataArray>
      </PointData>
      <Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 2 0 0 0 2 0 0 0 2</DataArray></Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">3 2 1 0 0 1</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">4 6</DataArray>
        <DataArray type="Int32" Name="types" format="ascii">10 3</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
)";
  RawMesh m = readVtu(writeTempFile("vtu_pieces", "pieces.vtu", text));
  ASSERT_EQ(m.vertexCount(), 8u);
  ASSERT_EQ(m.tetCount(), 2u);
  EXPECT_EQ(std::vector<uint32_t>(m.tets.begin() + 4, m.tets.end()), (std::vector<uint32_t>{7, 6, 5, 4}));
  EXPECT_NEAR(totalVolume(m), 1.0 / 6 + 8.0 / 6, 1e-12);
  ASSERT_EQ(test::fieldNames(m), "a");
  EXPECT_EQ(m.fields[0].values, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_NE(test::allNotes(m).find("ignored point array 'b' (not in every piece)"), std::string::npos);
}

TEST(Vtu, RefusesPolyhedraAndOtherFileTypes) {
  const std::string poly = R"(<VTKFile type="UnstructuredGrid">
<UnstructuredGrid><Piece NumberOfPoints="4" NumberOfCells="1">
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0 0 0 1</DataArray></Points>
<Cells>
<DataArray type="Int32" Name="connectivity" format="ascii">0 1 2 3</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">4</DataArray>
<DataArray type="UInt8" Name="types" format="ascii">42</DataArray>
</Cells></Piece></UnstructuredGrid></VTKFile>)";
  EXPECT_THROW(
      {
        try {
          readVtu(writeTempFile("vtu_poly", "poly.vtu", poly));
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("poly.vtu:5: cell 0 has VTK type 42 (VTK_POLYHEDRON)"),
                    std::string::npos)
              << e.what();
          throw;
        }
      },
      InputError);
}

// ---- the writer ---------------------------------------------------------------------------

// A mesh whose values only survive exactly if every digit and bit is kept.
RawMesh awkwardMesh() {
  RawMesh m = readVtkLegacy(test::testDataDir() + "/vtk/mixed_42_ascii.vtk");
  m.notes.clear();
  m.vertexLocation.clear();
  m.tetLocation.clear();
  m.locationIsByte = false;
  for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = m.positions[i] / 3.0 + 1e-7 * double(i);
  RawField f{"odd <name> & \"quotes\" 'here'", {}};
  const double values[] = {3.141592653589793, 1e-300, -0.0, 1.0 / 3.0, 1e300, -2.5e-8, 4.9e-324, 123456789.0};
  for (size_t v = 0; v < m.vertexCount(); ++v) f.values.push_back(values[v % 8] * (v < 8 ? 1 : -1));
  m.fields.push_back(f);
  return m;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expectSameMesh(const RawMesh& a, const RawMesh& b) {
  EXPECT_TRUE(sameBits(a.positions, b.positions));
  EXPECT_EQ(a.tets, b.tets);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (size_t f = 0; f < a.fields.size(); ++f) {
    EXPECT_EQ(a.fields[f].name, b.fields[f].name);
    EXPECT_TRUE(sameBits(a.fields[f].values, b.fields[f].values)) << a.fields[f].name;
  }
}

class VtuRoundTrip : public ::testing::TestWithParam<VtuEncoding> {};

TEST_P(VtuRoundTrip, KeepsEveryBit) {
  const RawMesh m = awkwardMesh();
  const std::string dir = test::tempDir("vtu_round_trip");
  const std::string path = dir + "/out.vtu";
  writeVtu(m, path, GetParam());
  RawMesh back = readVtu(path);
  expectSameMesh(m, back);
  // Nothing but the file itself is left (the temporary name was renamed).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()),
            1);
}

TEST_P(VtuRoundTrip, SeveralCompressionBlocks) {
  // 20^3 points: each Float64 array spans several 32 KiB blocks.
  RawMesh m;
  m.source = "grid";
  const uint32_t n = 20;
  RawField f{"f", {}};
  for (uint32_t k = 0; k < n; ++k)
    for (uint32_t j = 0; j < n; ++j)
      for (uint32_t i = 0; i < n; ++i) {
        m.positions.insert(m.positions.end(), {i / 7.0, j / 11.0, k / 13.0});
        f.values.push_back(std::sin(i + 0.1 * j) * std::exp(k / 10.0));
      }
  m.fields.push_back(f);
  appendStructuredGridTets(n, n, n, m.tets);
  const std::string path = test::tempDir("vtu_blocks") + "/grid.vtu";
  writeVtu(m, path, GetParam());
  expectSameMesh(m, readVtu(path));
}

std::string encodingName(const ::testing::TestParamInfo<VtuEncoding>& info) {
  static const char* const kNames[] = {"Ascii", "Base64", "Appended", "Zlib"};
  return kNames[static_cast<int>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(Encodings, VtuRoundTrip,
                         ::testing::Values(VtuEncoding::Ascii, VtuEncoding::Base64, VtuEncoding::Appended,
                                           VtuEncoding::Zlib),
                         encodingName);

TEST(VtuWriter, SaysWhatItWrote) {
  RawMesh m = awkwardMesh();
  const std::string path = test::tempDir("vtu_header") + "/h.vtu";
  writeVtu(m, path, VtuEncoding::Zlib);
  const std::string text = test::slurpFile(path);
  EXPECT_NE(text.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(text.find("header_type=\"UInt64\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"odd &lt;name&gt; &amp; &quot;quotes&quot; &apos;here&apos;\""),
            std::string::npos);
  EXPECT_NE(text.find("NumberOfPoints=\"16\" NumberOfCells=\"18\""), std::string::npos);
}

TEST(VtuWriter, NoFieldsAndNoTets) {
  RawMesh m;
  m.source = "empty";
  m.positions = {0, 0, 0};
  const std::string path = test::tempDir("vtu_empty") + "/e.vtu";
  writeVtu(m, path, VtuEncoding::Appended);
  // Valid XML that the reader parses, and refuses as a mesh without volume cells.
  try {
    readVtu(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has no cells"), std::string::npos) << e.what();
  }
}

TEST(VtuWriter, UnwritablePathLeavesNothing) {
  const std::string dir = test::tempDir("vtu_unwritable");
  EXPECT_THROW(writeVtu(awkwardMesh(), dir + "/missing/sub/x.vtu"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/missing"));
}

// ---- base64 -------------------------------------------------------------------------------

TEST(Base64, RoundTripsEveryLength) {
  for (size_t n = 0; n < 40; ++n) {
    std::string bytes;
    for (size_t i = 0; i < n; ++i) bytes += static_cast<char>((i * 97 + 13) & 0xff);
    std::string text, back;
    base64Append(bytes, text);
    EXPECT_EQ(text.size(), (n + 2) / 3 * 4);
    EXPECT_EQ(base64Decode(text, back), std::string_view::npos);
    EXPECT_EQ(back, bytes);
  }
}

TEST(Base64, KnownTextsSegmentsAndErrors) {
  std::string out;
  EXPECT_EQ(base64Decode("TWFu", out), std::string_view::npos);
  EXPECT_EQ(out, "Man");
  out.clear();
  // Two padded segments back to back, with whitespace: how VTK writes a compressed header
  // and its blocks.
  EXPECT_EQ(base64Decode(" TQ==\n  TWE=\tTWFu ", out), std::string_view::npos);
  EXPECT_EQ(out, "MMaMan");
  out.clear();
  EXPECT_EQ(base64Decode("TWE", out), std::string_view::npos);  // unpadded end
  EXPECT_EQ(out, "Ma");
  out.clear();
  EXPECT_EQ(base64Decode("TW!u", out), 2u);
  EXPECT_EQ(base64Decode("TWFuT", out), 4u);  // a lone character is no group
  EXPECT_EQ(base64Decode("T===", out), 1u);   // padding too early
  EXPECT_EQ(base64Decode("TQ=x", out), 3u);   // data after padding inside a group
}

// ---- the shared data set and the corpus ---------------------------------------------------

TEST(VtuDatasets, TetrahedronCube) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readVtu(dir + "/vtk_small/Tetrahedron.vtu");
  EXPECT_EQ(m.vertexCount(), 35u);
  EXPECT_EQ(m.tetCount(), 96u);
  EXPECT_NEAR(totalVolume(m), 8.0, 1e-5);  // the cube [0,2]^3, Float32 points
  ASSERT_EQ(test::fieldNames(m), "DistanceToCenter Polynomial");
  auto [lo, hi] = std::minmax_element(m.fields[1].values.begin(), m.fields[1].values.end());
  EXPECT_EQ(*lo, 1.0);
  EXPECT_EQ(*hi, 7.0);
  auto [dlo, dhi] = std::minmax_element(m.fields[0].values.begin(), m.fields[0].values.end());
  EXPECT_EQ(*dlo, 0.0);
  EXPECT_NEAR(*dhi, 1.7320508, 1e-6);
}

TEST(VtuBadFiles, EachGivesItsError) { test::expectBadFilesFail("vtu_", readVtu); }

}  // namespace
}  // namespace photic
