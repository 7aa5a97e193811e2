// The VTK legacy reader: VTK-written files of every layout, hand-written grids, the shared
// data sets, and the broken-file corpus.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "mesh/io/mesh_io.h"
#include "mesh/io/vtk_common.h"
#include "vtk_test_mesh.h"

namespace photic {
namespace {

using test::allNotes;
using test::expectMixedMesh;
using test::fieldNames;
using test::totalVolume;
using test::writeTempFile;

class VtkLegacyMixed : public ::testing::TestWithParam<const char*> {};

TEST_P(VtkLegacyMixed, ReadsTheMixedMesh) {
  RawMesh m = readVtkLegacy(test::testDataDir() + "/vtk/" + GetParam());
  expectMixedMesh(m);
  EXPECT_NE(allNotes(m).find("ignored cell data (photic uses point data): cellId"), std::string::npos);
}

// Versions 4.2 ("CELLS n size") and 5.1 (OFFSETS + CONNECTIVITY), ASCII and BINARY; each
// holds dataset field data, FIELD point arrays and a string array to read past.
INSTANTIATE_TEST_SUITE_P(VtkWritten, VtkLegacyMixed,
                         ::testing::Values("mixed_42_ascii.vtk", "mixed_42_binary.vtk", "mixed_51_ascii.vtk",
                                           "mixed_51_binary.vtk"),
                         [](const auto& info) {
                           std::string s = info.param;
                           return s.substr(6, s.size() - 10);
                         });

TEST(VtkLegacy, AsciiLocationsAreLines) {
  RawMesh m = readVtkLegacy(test::testDataDir() + "/vtk/mixed_42_ascii.vtk");
  ASSERT_EQ(m.vertexLocation.size(), 16u);
  EXPECT_FALSE(m.locationIsByte);
  EXPECT_EQ(m.vertexLocation[0], 9u);  // POINTS is on line 8, three points a line
  EXPECT_EQ(m.vertexLocation[3], 10u);
  EXPECT_EQ(m.vertexLocation[15], 14u);
  ASSERT_EQ(m.tetLocation.size(), 18u);
  EXPECT_EQ(m.tetLocation[0], 16u);   // the hexahedron, first cell line
  EXPECT_EQ(m.tetLocation[17], 20u);  // the tetra, fifth cell
  EXPECT_NE(m.describeTet(17).find("mixed_42_ascii.vtk:20: tet 17"), std::string::npos);
}

TEST(VtkLegacy, BinaryLocationsAreByteOffsets) {
  RawMesh m = readVtkLegacy(test::testDataDir() + "/vtk/mixed_42_binary.vtk");
  EXPECT_TRUE(m.locationIsByte);
  ASSERT_EQ(m.vertexLocation.size(), 16u);
  EXPECT_EQ(m.vertexLocation[1] - m.vertexLocation[0], 24u);  // three big-endian doubles
  ASSERT_EQ(m.tetLocation.size(), 18u);
  EXPECT_GT(m.tetLocation[0], m.vertexLocation[15]);
  EXPECT_TRUE(std::is_sorted(m.tetLocation.begin(), m.tetLocation.end()));
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

TEST(VtkLegacy, StructuredPointsWithEveryAttributeKind) {
  // 3 x 2 x 2 points, spacing 0.5 1 2 from (1, 2, 3): two cells, 10 tets, volume 1 x 1 x 2.
  const std::string text =
      "# vtk DataFile Version 3.0\n"
      "hand-written: every attribute keyword once\n"
      "ASCII\n"
      "DATASET STRUCTURED_POINTS\n"
      "DIMENSIONS 3 2 2\n"
      "ORIGIN 1 2 3\n"
      "SPACING 0.5 1 2\n"
      "FIELD FieldData 1\n"
      "Time 1 1 float\n"
      "4.5\n"
      "POINT_DATA 12\n"
      "SCALARS my%20f float 1\n"
      "LOOKUP_TABLE mine\n"
      "0 1 2 3 4 5 6 7 8 9 10 11\n"
      "METADATA\n"
      "INFORMATION 0\n"
      "\n"
      "COLOR_SCALARS rgb 3\n" +
      repeat("0 ", 36) +
      "\n"
      "LOOKUP_TABLE mine 2\n"
      "0 0 0 1 1 1 1 1\n"
      "GLOBAL_IDS ids int\n"
      "0 1 2 3 4 5 6 7 8 9 10 11\n"
      "SCALARS pair double 2\n"
      "LOOKUP_TABLE default\n"
      "3 4 3 4 3 4 3 4 3 4 3 4 3 4 3 4 3 4 3 4 3 4 3 4\n"
      "TEXTURE_COORDINATES uv 2 float\n"
      "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
      "TENSORS6 t6 float\n" +
      repeat("1 ", 72) +
      "\nFIELD more 1\n"
      "bits 1 12 bit\n"
      "0 1 0 1 0 1 0 1 0 1 0 1\n"
      "CELL_DATA 2\n"
      "SCALARS c int\n"
      "LOOKUP_TABLE default\n"
      "7 8\n";
  RawMesh m = readVtkLegacy(writeTempFile("vtk_points", "grid.vtk", text));
  ASSERT_EQ(m.vertexCount(), 12u);
  ASSERT_EQ(m.tetCount(), 10u);
  EXPECT_NEAR(totalVolume(m), 2.0, 1e-12);
  // Vertex 5 is i=2, j=1, k=0.
  EXPECT_EQ(m.positions[15], 2.0);
  EXPECT_EQ(m.positions[16], 3.0);
  EXPECT_EQ(m.positions[17], 3.0);
  EXPECT_EQ(fieldNames(m),
            "my f pair_X pair_Y pair_Magnitude uv_X uv_Y uv_Magnitude t6_0 t6_1 t6_2 t6_3 t6_4 t6_5 "
            "t6_Magnitude");
  for (size_t v = 0; v < 12; ++v) {
    EXPECT_EQ(m.fields[0].values[v], double(v));
    EXPECT_EQ(m.fields[3].values[v], 5.0);  // |(3, 4)|
  }
  const std::string notes = allNotes(m);
  EXPECT_NE(notes.find("split 2 grid cells into 10 tets"), std::string::npos) << notes;
  EXPECT_NE(notes.find("ignored point array 'bits' (not numeric)"), std::string::npos) << notes;
  EXPECT_NE(notes.find("ignored cell data"), std::string::npos) << notes;
}

TEST(VtkLegacy, RectilinearAndStructuredGrids) {
  const std::string rect =
      "# vtk DataFile Version 2.0\nr\nASCII\nDATASET RECTILINEAR_GRID\nDIMENSIONS 3 2 2\n"
      "X_COORDINATES 3 float\n0 1 3\nY_COORDINATES 2 double\n-1 0\nZ_COORDINATES 2 int\n5 6\n"
      "POINT_DATA 12\nSCALARS s float\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7 8 9 10 11\n";
  RawMesh r = readVtkLegacy(writeTempFile("vtk_rect", "rect.vtk", rect));
  ASSERT_EQ(r.tetCount(), 10u);
  EXPECT_NEAR(totalVolume(r), 3.0, 1e-12);
  EXPECT_EQ(r.positions[3 * 11], 3.0);  // vertex 11 = (3, 0, 6)
  EXPECT_EQ(r.positions[3 * 11 + 1], 0.0);
  EXPECT_EQ(r.positions[3 * 11 + 2], 6.0);

  const std::string structured =
      "# vtk DataFile Version 2.0\ns\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS 2 2 2\nPOINTS 8 float\n"
      "0 0 0 2 0 0 0 2 0 2 2 0 0 0 2 2 0 2 0 2 2 2 2 2\n";
  RawMesh s = readVtkLegacy(writeTempFile("vtk_sgrid", "sgrid.vtk", structured));
  ASSERT_EQ(s.tetCount(), 5u);
  EXPECT_NEAR(totalVolume(s), 8.0, 1e-12);
  EXPECT_EQ(s.vertexLocation.size(), 8u);
}

TEST(VtkLegacy, StructuredSplitConforms) {
  RawMesh m;
  m.source = "grid";
  const uint32_t ni = 4, nj = 3, nk = 5;
  for (uint32_t k = 0; k < nk; ++k)
    for (uint32_t j = 0; j < nj; ++j)
      for (uint32_t i = 0; i < ni; ++i)
        m.positions.insert(m.positions.end(), {double(i), double(j), double(k)});
  appendStructuredGridTets(ni, nj, nk, m.tets);
  ASSERT_EQ(m.tetCount(), 5u * 3 * 2 * 4);
  EXPECT_NEAR(totalVolume(m), 3.0 * 2 * 4, 1e-12);
  TetMesh mesh = TetMesh::build(m);
  test::expectMeshInvariants(mesh);
  EXPECT_EQ(mesh.boundaryFaces.size(), 2u * 2 * (3 * 2 + 3 * 4 + 2 * 4));  // two triangles per boundary quad
}

TEST(VtkLegacy, NamesAndCellTypes) {
  EXPECT_EQ(decodeVtkName("my%20field%2"), "my field%2");
  EXPECT_EQ(decodeVtkName("%41b"), "Ab");
  EXPECT_STREQ(vtkCellTypeName(10), "VTK_TETRA");
  EXPECT_STREQ(vtkCellTypeName(42), "VTK_POLYHEDRON");
  EXPECT_STREQ(vtkCellTypeName(99), "unknown");
}

TEST(VtkLegacy, RefusesNonLinearVolumeCells) {
  const std::string text =
      "# vtk DataFile Version 2.0\nq\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 10 float\n"
      "0 0 0 1 0 0 0 1 0 0 0 1 .5 0 0 .5 .5 0 0 .5 0 0 0 .5 .5 0 .5 0 .5 .5\n"
      "CELLS 1 11\n10 0 1 2 3 4 5 6 7 8 9\nCELL_TYPES 1\n24\n";
  try {
    readVtkLegacy(writeTempFile("vtk_quadratic", "q.vtk", text));
    FAIL() << "read a quadratic tetra";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("q.vtk:8: cell 0 has VTK type 24 (VTK_QUADRATIC_TETRA)"),
              std::string::npos)
        << e.what();
  }
}

TEST(VtkLegacyBadFiles, EachGivesItsError) { test::expectBadFilesFail("vtk_", readVtkLegacy); }

// ---- the shared data sets ---------------------------------------------------------------

TEST(VtkLegacyDatasets, PostBinaryFieldPressure) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readVtkLegacy(dir + "/vtk_post/post.vtk");
  EXPECT_EQ(m.vertexCount(), 2288u);
  EXPECT_EQ(m.tetCount(), 8750u);
  ASSERT_EQ(fieldNames(m), "Pressure");  // the dataset-level FIELD "Properties" is no point field
  auto [lo, hi] = std::minmax_element(m.fields[0].values.begin(), m.fields[0].values.end());
  EXPECT_NEAR(*lo, 0.35537, 1e-5);
  EXPECT_NEAR(*hi, 1.64124, 1e-5);
  EXPECT_TRUE(m.locationIsByte);
}

TEST(VtkLegacyDatasets, TetraMeshAsciiScalars) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readVtkLegacy(dir + "/vtk_small/tetraMesh.vtk");
  EXPECT_EQ(m.vertexCount(), 55u);
  EXPECT_EQ(m.tetCount(), 160u);
  ASSERT_EQ(fieldNames(m), "scalars");
  for (double v : m.fields[0].values) EXPECT_TRUE(v == 0 || v == 4) << v;
}

// The grids split by the reader are the derived .off files of the datasets folder: same
// points and scalars (to float precision, the .off has float32 values), same tets up to
// their order and orientation, which the .off has fixed.
void expectSameAsOff(const std::string& vtkPath, const std::string& offPath, double boxVolume) {
  RawMesh a = readVtkLegacy(vtkPath);
  RawMesh b = readOff(offPath);
  ASSERT_EQ(a.vertexCount(), b.vertexCount());
  ASSERT_EQ(a.tetCount(), b.tetCount());
  ASSERT_FALSE(a.fields.empty());
  ASSERT_EQ(b.fields.size(), 1u);
  size_t badPoints = 0, badScalars = 0;
  for (size_t i = 0; i < a.positions.size(); ++i)
    badPoints += static_cast<float>(a.positions[i]) != static_cast<float>(b.positions[i]);
  for (size_t v = 0; v < a.vertexCount(); ++v)
    badScalars += static_cast<float>(a.fields[0].values[v]) != static_cast<float>(b.fields[0].values[v]);
  EXPECT_EQ(badPoints, 0u);
  EXPECT_EQ(badScalars, 0u);
  // The same tets; the .off lists the cells k fastest, the reader i fastest as VTK does.
  auto tetSet = [](const RawMesh& m) {
    std::vector<std::array<uint32_t, 4>> s(m.tetCount());
    for (size_t t = 0; t < m.tetCount(); ++t) {
      std::copy_n(&m.tets[4 * t], 4, s[t].begin());
      std::sort(s[t].begin(), s[t].end());
    }
    std::sort(s.begin(), s.end());
    return s;
  };
  EXPECT_TRUE(tetSet(a) == tetSet(b));
  EXPECT_NEAR(totalVolume(a), boxVolume, 1e-9 * boxVolume);
}

TEST(VtkLegacyDatasets, RectGrid2IsTheDerivedOff) {
  PHOTIC_REQUIRE_DATASETS(dir);
  RawMesh m = readVtkLegacy(dir + "/rectgrid2/RectGrid2.vtk");
  EXPECT_EQ(m.vertexCount(), 17061u);
  EXPECT_EQ(m.tetCount(), 73600u);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t i = 0; i < m.positions.size(); ++i)
    lo[i % 3] = std::min(lo[i % 3], m.positions[i]), hi[i % 3] = std::max(hi[i % 3], m.positions[i]);
  // scalars = |vectors|, and the reader's vectors_Magnitude says the same.
  ASSERT_GE(m.fields.size(), 5u);
  EXPECT_EQ(m.fields[4].name, "vectors_Magnitude");
  for (size_t v = 0; v < m.vertexCount(); ++v)  // six digits a value in the file
    EXPECT_NEAR(m.fields[0].values[v], m.fields[4].values[v], 1e-5 * (1 + m.fields[0].values[v]));
  expectSameAsOff(dir + "/rectgrid2/RectGrid2.vtk", dir + "/rectgrid2/RectGrid2.off",
                  (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]));
}

TEST(VtkLegacyDatasets, CarotidIsTheDerivedOff) {
  PHOTIC_REQUIRE_DATASETS(dir);
  // STRUCTURED_POINTS 76 x 49 x 45, spacing 1: 792,000 tets filling 75 x 48 x 44.
  expectSameAsOff(dir + "/carotid/carotid.vtk", dir + "/carotid/carotid.off", 75.0 * 48 * 44);
}

}  // namespace
}  // namespace photic
