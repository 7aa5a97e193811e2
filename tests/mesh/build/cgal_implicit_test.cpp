#include "mesh/build/cgal_implicit.h"

#include <gtest/gtest.h>

#include <cmath>

#include "build_checks.h"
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

}  // namespace
}  // namespace photic
