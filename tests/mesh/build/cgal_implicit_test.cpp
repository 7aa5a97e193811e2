#include "mesh/build/cgal_implicit.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "build_checks.h"
#include "mesh/build/analytic_fields.h"
#include "mesh/build/builders.h"

namespace photic {
namespace {

TEST(ImplicitBuilder, TorusVolumeConvergesAsTheCriteriaTighten) {
  const double R = 0.6, r = 0.25, exact = 2 * M_PI * M_PI * R * r * r;  // analytic_fields.h's torus
  double errors[2];
  for (int level = 0; level < 2; ++level) {
    ImplicitBuildDesc desc;
    desc.facetSize = level == 0 ? 0.12 : 0.05;
    desc.facetDistance = level == 0 ? 0.02 : 0.004;
    desc.cellSize = level == 0 ? 0.15 : 0.08;
    RawMesh raw = buildFromDesc(desc);
    test::expectBuildSound(raw, "implicit" + std::to_string(level));
    ASSERT_EQ(raw.fields.size(), 1u);
    EXPECT_EQ(raw.fields[0].name, "torus");
    errors[level] = std::abs(test::rawVolume(raw) - exact) / exact;
  }
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[1], 0.02);
}

// make_mesh_3 gives exudation as much time as the refinement took unless told otherwise, and
// the default torus's exudation takes longer than that: the mesh then depended on the
// machine's speed and load (`photic build implicit --function torus` gave other bytes beside a
// busy process on the same core). Here the refinement is made slower by a slower oracle with
// the same values; the mesh must not change.
TEST(ImplicitBuilder, TheMeshDoesNotDependOnHowLongTheRefinementTook) {
  const ScalarFunction torus = analyticField("torus");
  const ScalarFunction slowTorus = [&torus](const glm::dvec3& p) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(2);
    while (std::chrono::steady_clock::now() < until) {
    }
    return torus(p);
  };
  const ImplicitOptions options;  // the builder's defaults, as `photic build implicit` has them
  const RawMesh fast = meshImplicit(torus, options), slow = meshImplicit(slowTorus, options);
  ASSERT_GT(fast.tets.size(), 0u);
  EXPECT_EQ(fast.positions, slow.positions);
  EXPECT_EQ(fast.tets, slow.tets);
}

}  // namespace
}  // namespace photic
