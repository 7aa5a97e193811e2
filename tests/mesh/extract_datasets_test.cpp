// Marching tetrahedra on the shared data sets: isosurfaces are manifold and open only where
// they meet the mesh boundary, also when the isovalue passes exactly through vertices.
#include <gtest/gtest.h>

#include <map>

#include "mesh/load.h"
#include "mesh/marching_tets.h"
#include "mesh/surface_stats.h"
#include "test_support.h"

namespace photic {
namespace {

TriangleMesh isosurface(const TetMesh& mesh, float iso, IsoStats* stats = nullptr) {
  return marchingTets(mesh, 0, computeGradients(mesh, 0), iso, NormalSource::Gradient, stats);
}

TEST(ExtractDatasets, TorsoShellIsClosed) {
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/torso/torso_laplace.off");
  SurfaceStats st = surfaceStats(isosurface(mesh, 0.5f));
  EXPECT_TRUE(st.closedManifold());
  EXPECT_EQ(st.euler(), 2);
  EXPECT_LT(st.signedVolume, 0);  // larger values inside (1 at the heart cavity)
}

TEST(ExtractDatasets, CarotidAtAnIntegerIsovalueHasNoHoles) {
  // The carotid's values are integers: iso 190 runs through vertices, 190.5 does not. Both
  // surfaces may end only on the boundary of the box the mesh fills.
  PHOTIC_REQUIRE_DATASETS(dir);
  TetMesh mesh = loadMesh(dir + "/carotid/carotid.off");
  for (float iso : {190.0f, 190.5f}) {
    IsoStats stats;
    TriangleMesh s = isosurface(mesh, iso, &stats);
    SurfaceStats st = surfaceStats(s);
    EXPECT_EQ(st.nonManifoldEdges, 0u) << iso;
    EXPECT_EQ(st.misorientedEdges, 0u) << iso;
    EXPECT_EQ(st.isolatedVertices, 0u) << iso;
    if (iso == 190.0f) {
      EXPECT_GT(stats.verticesAtIso, 0u);
    }
    // Every boundary edge of the surface lies on a face of the box.
    const glm::dvec3 lo = mesh.dataMin, hi = mesh.dataMax, eps = 1e-6 * (hi - lo);
    auto onBox = [&](const glm::dvec3& p) {
      for (int c = 0; c < 3; ++c)
        if (std::abs(p[c] - lo[c]) <= eps[c] || std::abs(p[c] - hi[c]) <= eps[c]) return true;
      return false;
    };
    size_t interiorBoundaryVertices = 0;
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (const glm::uvec3& t : s.triangles)
      for (int k = 0; k < 3; ++k) ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    for (const auto& [e, n] : edges)
      if (n == 1) interiorBoundaryVertices += !onBox(s.positions[e.first]) + !onBox(s.positions[e.second]);
    EXPECT_EQ(interiorBoundaryVertices, 0u) << iso;
  }
}

}  // namespace
}  // namespace photic
