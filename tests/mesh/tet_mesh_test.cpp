#include "mesh/tet_mesh.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "mesh/boundary.h"
#include "mesh/build/grid.h"
#include "mesh_invariants.h"

namespace photic {
namespace {

RawMesh jitteredGrid(uint32_t n, double jitter, unsigned seed) {
  GridSpec spec;
  spec.points = {n, n + 1, n + 2};
  RawMesh raw = buildGrid(spec);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  double h = 2.0 / (n - 1);
  // Move interior vertices only, small enough to keep every tet positive.
  for (size_t v = 0; v < raw.vertexCount(); ++v)
    for (int k = 0; k < 3; ++k) {
      double x = raw.positions[3 * v + k];
      if (std::abs(std::abs(x) - 1.0) > 1e-9) raw.positions[3 * v + k] = x + u(rng) * h;
    }
  return raw;
}

TEST(TetMesh, GridCountsVolumeAndBoundary) {
  GridSpec spec;
  spec.points = {5, 6, 7};
  TetMesh mesh = TetMesh::build(buildGrid(spec));
  EXPECT_EQ(mesh.tetCount(), 6u * 4 * 5 * 6);
  EXPECT_EQ(mesh.report.flippedTets, 0u);
  EXPECT_EQ(mesh.report.zeroVolumeTets, 0u);
  EXPECT_EQ(mesh.boundaryComponents, 1u);
  // Each boundary quad is two triangles.
  EXPECT_EQ(mesh.boundaryFaces.size(), 2u * 2 * (4 * 5 + 5 * 6 + 4 * 6));
  BoundaryTopology topo = analyzeBoundary(mesh);
  EXPECT_TRUE(topo.manifold());
  EXPECT_EQ(topo.euler(), 2);
  test::expectMeshInvariants(mesh);
  // Normalised into the unit cube centred at the origin: the longest side (z) spans 1.
  EXPECT_NEAR(mesh.normalization.scale, 0.5, 1e-12);
}

TEST(TetMesh, FiveTetSplitIsConformingAndPositive) {
  GridSpec spec;
  spec.points = {4, 5, 3};
  spec.split = GridSplit::Five;
  TetMesh mesh = TetMesh::build(buildGrid(spec));
  EXPECT_EQ(mesh.tetCount(), 5u * 3 * 4 * 2);
  EXPECT_EQ(mesh.report.flippedTets, 0u);
  test::expectMeshInvariants(mesh);
  EXPECT_EQ(analyzeBoundary(mesh).euler(), 2);
}

TEST(TetMesh, GradientsExactForLinearField) {
  RawMesh raw = jitteredGrid(6, 0.2, 7);
  const glm::dvec3 a(0.3, -1.7, 2.5);
  RawField f{"linear", {}};
  for (size_t v = 0; v < raw.vertexCount(); ++v)
    f.values.push_back(0.25 + a.x * raw.positions[3 * v] + a.y * raw.positions[3 * v + 1] + a.z * raw.positions[3 * v + 2]);
  raw.fields.push_back(f);
  TetMesh mesh = TetMesh::build(raw);
  FieldGradients g = computeGradients(mesh, mesh.fieldIndex("linear"));
  // In unit-cube coordinates the gradient is scaled by 1 / scale.
  glm::dvec3 expected = a / mesh.normalization.scale;
  double tol = 2e-4 * glm::length(expected);
  for (const glm::vec3& gt : g.tetGradient) ASSERT_LT(glm::length(glm::dvec3(gt) - expected), tol);
  // Green-Gauss is exact for linear fields at every vertex (interior and boundary alike,
  // since it averages exact per-tet gradients).
  for (const glm::vec3& gv : g.vertexGradient) ASSERT_LT(glm::length(glm::dvec3(gv) - expected), tol);
}

TEST(TetMesh, BarycentricMatrixReproducesVertices) {
  TetMesh mesh = TetMesh::build(jitteredGrid(5, 0.25, 3));
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const glm::uvec4& q = mesh.tets[t];
    for (int k = 1; k < 4; ++k) {
      glm::vec3 l = mesh.barycentric[t] * (mesh.positions[q[k]] - mesh.positions[q[0]]);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(l[c], c == k - 1 ? 1.0 : 0.0, 1e-4);
    }
    glm::vec3 centroid = 0.25f * (mesh.positions[q[0]] + mesh.positions[q[1]] + mesh.positions[q[2]] + mesh.positions[q[3]]);
    glm::vec3 l = mesh.barycentric[t] * (centroid - mesh.positions[q[0]]);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(l[c], 0.25, 1e-4);
  }
}

TEST(TetMesh, InsphereRadiusOfRegularAndCornerTets) {
  // Corner tet of the unit cube: r = 1 / (3 + sqrt 3).
  RawMesh raw;
  raw.source = "corner";
  raw.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  raw.tets = {0, 1, 2, 3};
  TetMesh mesh = TetMesh::build(raw);
  // Normalisation scale is 1 here (extent 1).
  EXPECT_NEAR(mesh.insphere[0], 1.0 / (3.0 + std::sqrt(3.0)), 1e-6);
  // Regular tet: quality r / edge = 1 / (2 sqrt 6).
  raw.positions = {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1};  // edge 2 sqrt 2
  mesh = TetMesh::build(raw);
  QualityRange qr = tetQuality(mesh);
  EXPECT_NEAR(qr.min, 1.0 / (2.0 * std::sqrt(6.0)), 1e-6);
}

TEST(TetMesh, FixesOrientationAndCountsFlips) {
  GridSpec spec;
  spec.points = {3, 3, 3};
  RawMesh raw = buildGrid(spec);
  for (size_t t = 0; t < raw.tetCount(); t += 3) std::swap(raw.tets[4 * t], raw.tets[4 * t + 1]);
  TetMesh mesh = TetMesh::build(raw);
  EXPECT_EQ(mesh.report.flippedTets, (raw.tetCount() + 2) / 3);
  test::expectMeshInvariants(mesh);
}

TEST(TetMesh, DropsDuplicateAndRepeatedIndexTets) {
  GridSpec spec;
  spec.points = {3, 3, 3};
  RawMesh raw = buildGrid(spec);
  size_t m = raw.tetCount();
  // Same vertices, other order: a duplicate.
  raw.tets.insert(raw.tets.end(), {raw.tets[5], raw.tets[4], raw.tets[7], raw.tets[6]});
  raw.tets.insert(raw.tets.end(), {0, 0, 1, 3});
  TetMesh mesh = TetMesh::build(raw);
  EXPECT_EQ(mesh.tetCount(), m);
  EXPECT_EQ(mesh.report.duplicateTets, 1u);
  EXPECT_EQ(mesh.report.repeatedIndexTets, 1u);
  test::expectMeshInvariants(mesh);
}

TEST(TetMesh, CountsUnusedVertices) {
  RawMesh raw;
  raw.source = "unused";
  raw.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 5, 5, 5};
  raw.tets = {0, 1, 2, 3};
  raw.fields.push_back({"s", {1, 2, 3, 4, 5}});
  TetMesh mesh = TetMesh::build(raw);
  EXPECT_EQ(mesh.report.unusedVertices, 1u);
  FieldGradients g = computeGradients(mesh, 0);
  EXPECT_EQ(g.vertexGradient[4], glm::vec3(0.0f));
}

TEST(TetMesh, ZeroVolumeTetsAreKeptWithZeroWeight) {
  // Two tets glued through a flat tet: the flat one keeps the adjacency conforming.
  RawMesh raw;
  raw.source = "flat";
  // Square 0-1-2-3 in z=0: the tets above use the diagonal 0-2, those below the diagonal 1-3,
  // and the flat tet 0-1-2-3 (whose faces are all four triangles) glues the two sides.
  raw.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1, 0.5, 0.5, -1};
  raw.tets = {0, 1, 2, 4, 0, 2, 3, 4, 0, 3, 1, 5, 1, 3, 2, 5, 0, 1, 2, 3};
  raw.fields.push_back({"z", {0, 0, 0, 0, 1, -1}});
  TetMesh mesh = TetMesh::build(raw);
  EXPECT_EQ(mesh.report.zeroVolumeTets, 1u);
  EXPECT_EQ(mesh.insphere[4], 0.0f);
  EXPECT_EQ(mesh.barycentric[4], glm::mat3(0.0f));
  FieldGradients g = computeGradients(mesh, 0);
  EXPECT_EQ(g.tetGradient[4], glm::vec3(0.0f));
  // The flat tet's four faces are all interior: it is glued to the four real tets.
  for (uint32_t i = 0; i < 4; ++i) EXPECT_NE(mesh.neighbors[faceCode(4, i)], kBoundary);
  for (uint32_t t = 0; t < mesh.tetCount(); ++t)
    for (uint32_t i = 0; i < 4; ++i) {
      uint32_t c = mesh.neighbors[faceCode(t, i)];
      if (c != kBoundary) {
        EXPECT_EQ(mesh.neighbors[c], faceCode(t, i));
      }
    }
}

TEST(TetMesh, RejectsFaceSharedByThreeTets) {
  RawMesh raw;
  raw.source = "three.off";
  raw.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0.2, 0.2, 0.5};
  raw.tets = {0, 1, 2, 3, 0, 2, 1, 4, 0, 1, 2, 5};
  raw.tetLocation = {12, 13, 14};
  try {
    TetMesh::build(raw);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("face (0 1 2) is shared by 3 tets"), std::string::npos) << msg;
    EXPECT_NE(msg.find("three.off:14: tet 2"), std::string::npos) << msg;
  }
}

TEST(TetMesh, RejectsBadIndicesAndNonFiniteValues) {
  RawMesh raw;
  raw.source = "bad.off";
  raw.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  raw.tets = {0, 1, 2, 4};
  raw.tetLocation = {6};
  EXPECT_THROW(
      {
        try {
          TetMesh::build(raw);
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("bad.off:6: tet 0: vertex index 4 out of range"), std::string::npos)
              << e.what();
          throw;
        }
      },
      InputError);
  raw.tets = {0, 1, 2, 3};
  raw.positions[4] = std::nan("");
  raw.vertexLocation = {2, 3, 4, 5};
  try {
    TetMesh::build(raw);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.off:3: vertex 1: coordinate is NaN or Inf"), std::string::npos) << e.what();
  }
  raw.positions[4] = 0;
  raw.fields.push_back({"s", {0, 1, INFINITY, 2}});
  try {
    TetMesh::build(raw);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 2: value of field 's' is NaN or Inf"), std::string::npos) << e.what();
  }
}

TEST(TetMesh, FieldSelectionByName) {
  RawMesh raw;
  raw.source = "f";
  raw.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  raw.tets = {0, 1, 2, 3};
  raw.fields = {{"a", {0, 1, 2, 3}}, {"b", {3, 2, 1, 0}}};
  TetMesh mesh = TetMesh::build(raw);
  EXPECT_EQ(mesh.fieldIndex(""), 0);
  EXPECT_EQ(mesh.fieldIndex("b"), 1);
  EXPECT_EQ(mesh.fields[1].maxValue, 3.0f);
  try {
    mesh.fieldIndex("c");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the fields are: a, b"), std::string::npos);
  }
}

TEST(TetMesh, FootprintUnderBudget) {
  GridSpec spec;
  spec.points = {20, 20, 20};
  TetMesh mesh = TetMesh::build(buildGrid(spec));
  MemoryFootprint f = renderFootprint(mesh);
  // 72 per tet, 48 per vertex (8,000 over 41,154 tets), 16 per boundary face (4,332): 83.0.
  EXPECT_LE(f.bytesPerTet, 100.0);
  EXPECT_NEAR(f.bytesPerTet, 72.0 + 48.0 * 8000 / 41154 + 16.0 * 4332 / 41154, 0.01);
}

}  // namespace
}  // namespace photic
