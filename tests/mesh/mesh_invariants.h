#pragma once
// Invariants every TetMesh must satisfy, checked over generated and shared meshes.
#include <gtest/gtest.h>

#include "mesh/boundary.h"
#include "mesh/tet_mesh.h"

namespace photic::test {

inline void expectMeshInvariants(const TetMesh& mesh) {
  ASSERT_EQ(mesh.neighbors.size(), 4 * mesh.tetCount());
  size_t boundary = 0, asymmetric = 0, mismatchedFaces = 0;
  for (uint32_t t = 0; t < mesh.tetCount(); ++t)
    for (uint32_t i = 0; i < 4; ++i) {
      uint32_t c = mesh.neighbors[faceCode(t, i)];
      if (c == kBoundary) {
        ++boundary;
        continue;
      }
      // t == nb(nb(t, i), nbFace(t, i))
      if (mesh.neighbors[c] != faceCode(t, i)) ++asymmetric;
      // The two tets agree on the face's three vertices.
      auto faceSet = [&](uint32_t code) {
        const auto& fv = kFaceVertices[codeFace(code)];
        std::array<uint32_t, 3> s{mesh.tets[codeTet(code)][fv[0]], mesh.tets[codeTet(code)][fv[1]],
                                  mesh.tets[codeTet(code)][fv[2]]};
        std::sort(s.begin(), s.end());
        return s;
      };
      if (faceSet(c) != faceSet(faceCode(t, i))) ++mismatchedFaces;
    }
  EXPECT_EQ(asymmetric, 0u);
  EXPECT_EQ(mismatchedFaces, 0u);
  EXPECT_EQ(boundary, mesh.boundaryFaces.size());
  // Positive orientation except the zero-volume tets of the documented policy.
  size_t negative = 0;
  for (const glm::uvec4& q : mesh.tets) {
    glm::dvec3 p0(mesh.positions[q[0]]);
    double d = glm::dot(glm::dvec3(mesh.positions[q[1]]) - p0,
                        glm::cross(glm::dvec3(mesh.positions[q[2]]) - p0, glm::dvec3(mesh.positions[q[3]]) - p0));
    if (d < 0) ++negative;
  }
  EXPECT_EQ(negative, 0u);
  BoundaryTopology topo = analyzeBoundary(mesh);
  EXPECT_TRUE(topo.closed()) << topo.borderEdges << " open border edges in the boundary";
}

}  // namespace photic::test
