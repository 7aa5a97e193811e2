// Marching tetrahedra on the shared data sets: isosurfaces are manifold and open only where
// they meet the mesh boundary, also when the isovalue passes exactly through vertices.
#include <gtest/gtest.h>

#include <map>

#include "core/error.h"
#include "mesh/build/cgal_surface_processing.h"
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

TEST(ExtractDatasets, TorsoSurfacesRemeshedAndSmoothedKeepTheirTopologyWithoutFolds) {
  // Angle smoothing straight on marching tets' slivers folds some over (CGAL stops there);
  // processSurface undoes those moves.
  PHOTIC_REQUIRE_DATASETS(dir);
  for (const auto& [file, iso] : {std::pair{"torso_skin_harmonic.off", 0.0f}, std::pair{"torso_laplace.off", 0.5f}}) {
    TetMesh mesh = loadMesh(dir + "/torso/" + file);
    const TriangleMesh s = isosurface(mesh, iso);
    const SurfaceStats before = surfaceStats(s);
    for (int variant = 0; variant < 3; ++variant) {
      SurfaceProcessing options;
      options.smoothIterations = 5;
      options.smoothMethod = variant == 1 ? SmoothMethod::Tangential : SmoothMethod::Angle;
      if (variant == 2) options.remeshEdgeLength = before.meanEdgeLength;
      const ProcessedSurface p = processSurface(s, options, file);
      const SurfaceStats st = surfaceStats(p.surface);
      EXPECT_EQ(p.selfIntersections, 0u) << file << " " << variant;
      EXPECT_EQ(p.smoothIterationsDone, 5u) << file << " " << variant;
      EXPECT_EQ(st.euler(), before.euler()) << file << " " << variant;
      EXPECT_EQ(st.nonManifoldEdges + st.misorientedEdges, 0u) << file << " " << variant;
      EXPECT_EQ(st.boundaryEdges == 0, before.boundaryEdges == 0) << file << " " << variant;
      EXPECT_LT(st.angleDeviation, before.angleDeviation) << file << " " << variant;
      EXPECT_NEAR(st.area, before.area, 0.01 * before.area) << file << " " << variant;
    }
  }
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
