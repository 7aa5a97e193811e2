// Every shared data set loads with the counts its README states and satisfies the mesh
// invariants (adjacency symmetric, positive orientation, closed boundary).
#include <gtest/gtest.h>

#include "core/timer.h"
#include "mesh/boundary.h"
#include "mesh/load.h"
#include "mesh_invariants.h"
#include "test_support.h"

namespace photic {
namespace {

struct DatasetCase {
  const char* path;
  uint64_t vertices, tets, boundaryFaces;  // boundaryFaces 0: not stated in the README
  uint32_t components;
  uint64_t zeroVolume;
};

const DatasetCase kCases[] = {
    {"bluntfin/bluntfin.off", 40960, 187395, 13516, 1, 77},
    {"oxygen_post/post.off", 109744, 513375, 27676, 1, 0},
    {"combustor/comb.off", 47025, 215040, 15616, 1, 0},
    {"rectgrid2/RectGrid2.off", 17061, 73600, 9008, 1, 0},
    {"carotid/carotid.off", 167580, 792000, 0, 1, 0},
    {"disk_out_ref/disk_out_ref.off", 8499, 44832, 3976, 1, 0},
    {"torso/torso_laplace.off", 12207, 71381, 4386, 2, 0},
    {"torso/torso_skin_harmonic.off", 12207, 71381, 4386, 2, 0},
    {"torso/heart_tmp.off", 2001, 8144, 0, 1, 0},
    {"torso/torso.tet", 12207, 71381, 4386, 2, 0},
    {"torso/heart.tet", 2001, 8144, 0, 1, 0},
    {"torso/body.tet", 12786, 79525, 1538, 1, 0},
    {"vtk_post/post.vtk", 2288, 8750, 1980, 1, 0},
    {"vtk_small/tetraMesh.vtk", 55, 160, 0, 1, 0},
    {"vtk_small/Tetrahedron.vtu", 35, 96, 0, 1, 0},
    {"rectgrid2/RectGrid2.vtk", 17061, 73600, 9008, 1, 0},
    {"carotid/carotid.vtk", 167580, 792000, 0, 1, 0},
    {"bluntfin/bluntfinxyz.bin", 40960, 187395, 13516, 1, 77},
    {"oxygen_post/postxyz.bin", 109744, 513375, 27676, 1, 0},
    {"combustor/combxyz.bin", 47025, 215040, 15616, 1, 0},
};

class Datasets : public ::testing::TestWithParam<DatasetCase> {};

TEST_P(Datasets, CountsAndInvariants) {
  PHOTIC_REQUIRE_DATASETS(dir);
  const DatasetCase& c = GetParam();
  Timer timer;
  TetMesh mesh = loadMesh(dir + "/" + c.path);
  RecordProperty("load_seconds", std::to_string(timer.seconds()));
  EXPECT_EQ(mesh.vertexCount(), c.vertices);
  EXPECT_EQ(mesh.tetCount(), c.tets);
  if (c.boundaryFaces) {
    EXPECT_EQ(mesh.boundaryFaces.size(), c.boundaryFaces);
  }
  EXPECT_EQ(mesh.boundaryComponents, c.components);
  EXPECT_EQ(mesh.report.zeroVolumeTets, c.zeroVolume);
  EXPECT_EQ(mesh.report.duplicateTets, 0u);
  EXPECT_EQ(mesh.report.unusedVertices, 0u);
  test::expectMeshInvariants(mesh);
}

std::string caseName(const ::testing::TestParamInfo<DatasetCase>& info) { return test::testName(info.param.path); }

INSTANTIATE_TEST_SUITE_P(Shared, Datasets, ::testing::ValuesIn(kCases), caseName);

TEST(DatasetsTopology, BoundaryEulerCharacteristics) {
  PHOTIC_REQUIRE_DATASETS(dir);
  // Sphere-like boundaries have chi 2 each.
  BoundaryTopology fin = analyzeBoundary(loadMesh(dir + "/bluntfin/bluntfin.off"));
  EXPECT_TRUE(fin.manifold());
  EXPECT_EQ(fin.euler(), 2);
  EXPECT_EQ(analyzeBoundary(loadMesh(dir + "/vtk_small/Tetrahedron.vtu")).euler(), 2);
  // The torso: skin and heart cavity, two spheres (chi 4), but the cavity's surface touches
  // itself along a chain of 3 edges (4 boundary faces each, 4 vertices): counted once, they
  // lower chi by 4 - 3 = 1. Watertight all the same.
  BoundaryTopology torso = analyzeBoundary(loadMesh(dir + "/torso/torso_laplace.off"));
  EXPECT_TRUE(torso.closed());
  EXPECT_EQ(torso.nonManifoldEdges, 3u);
  EXPECT_EQ(torso.euler(), 3);
}

}  // namespace
}  // namespace photic
