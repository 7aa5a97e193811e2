#include "mesh/build/grid.h"

#include <gtest/gtest.h>

#include "build_checks.h"
#include "mesh/build/builders.h"

namespace photic {
namespace {

TEST(GridBuilder, SixTetsPerCellConformingAndFillsTheBox) {
  for (int n : {2, 5, 9}) {
    GridBuildDesc desc;
    desc.points = glm::ivec3(n);
    desc.lo = glm::dvec3(-1, 0, 2);
    desc.hi = glm::dvec3(2, 0.5, 3);
    desc.fields = {"torus", "ramp"};
    RawMesh raw = buildFromDesc(desc);
    EXPECT_EQ(raw.tetCount(), size_t(6 * (n - 1) * (n - 1) * (n - 1)));
    TetMesh mesh = test::expectBuildSound(raw, "grid" + std::to_string(n));
    // Conforming: each cell face is two triangles, and only the box's faces are boundary.
    EXPECT_EQ(mesh.boundaryFaces.size(), size_t(6 * 2 * (n - 1) * (n - 1)));
    EXPECT_NEAR(test::rawVolume(raw), 3.0 * 0.5 * 1.0, 1e-12);
    ASSERT_EQ(raw.fields.size(), 2u);
    EXPECT_EQ(raw.fields[1].name, "ramp");
  }
}

}  // namespace
}  // namespace photic
