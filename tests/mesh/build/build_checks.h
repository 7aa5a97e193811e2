#pragma once
// What every builder's output must satisfy: it passes TetMesh::build with no fix-ups, and
// reads back through the VTU and OFF readers identically.
#include <gtest/gtest.h>

#include <iomanip>

#include "mesh/io/mesh_io.h"
#include "mesh/tet_mesh.h"
#include "mesh/mesh_invariants.h"
#include "test_support.h"

namespace photic::test {

// Sum of the tets' signed volumes, data units.
inline double rawVolume(const RawMesh& raw) {
  double v = 0;
  for (size_t t = 0; t < raw.tetCount(); ++t) {
    const uint32_t* q = &raw.tets[4 * t];
    auto p = [&](int k) { return glm::dvec3(raw.positions[3 * q[k]], raw.positions[3 * q[k] + 1], raw.positions[3 * q[k] + 2]); };
    v += glm::dot(p(1) - p(0), glm::cross(p(2) - p(0), p(3) - p(0))) / 6.0;
  }
  return v;
}

// VTU (Float64) must give back every double; OFF (text) every value as TetMesh keeps it,
// a float: its writer prints float-exact doubles with 9 digits, which a double read does not
// give back bit for bit. OFF columns have no names.
inline void expectSameMesh(const RawMesh& a, const RawMesh& b, size_t fields, bool exact) {
  auto same = [exact](double x, double y) { return exact ? x == y : float(x) == float(y); };
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (size_t i = 0; i < a.positions.size(); ++i)
    ASSERT_TRUE(same(a.positions[i], b.positions[i])) << "coordinate " << i << std::setprecision(17) << ": "
                                                      << a.positions[i] << " vs " << b.positions[i];
  EXPECT_EQ(a.tets, b.tets);
  ASSERT_GE(b.fields.size(), fields);
  for (size_t f = 0; f < fields; ++f) {
    if (exact) {
      EXPECT_EQ(a.fields[f].name, b.fields[f].name);
    }
    ASSERT_EQ(a.fields[f].values.size(), b.fields[f].values.size());
    for (size_t v = 0; v < a.fields[f].values.size(); ++v)
      ASSERT_TRUE(same(a.fields[f].values[v], b.fields[f].values[v]))
          << a.fields[f].name << " at vertex " << v << std::setprecision(17) << ": " << a.fields[f].values[v] << " vs "
          << b.fields[f].values[v];
  }
}

inline TetMesh expectBuildSound(const RawMesh& raw, const std::string& name) {
  TetMesh mesh = TetMesh::build(raw);
  EXPECT_EQ(mesh.report.flippedTets, 0u);
  EXPECT_EQ(mesh.report.repeatedIndexTets + mesh.report.duplicateTets, 0u);
  EXPECT_EQ(mesh.report.zeroVolumeTets, 0u);
  EXPECT_EQ(mesh.report.unusedVertices, 0u);
  expectMeshInvariants(mesh);
  std::string dir = tempDir(name);
  SCOPED_TRACE(name);
  writeVtu(raw, dir + "/m.vtu");
  expectSameMesh(raw, readVtu(dir + "/m.vtu"), raw.fields.size(), true);
  SCOPED_TRACE("OFF");
  writeOff(raw, dir + "/m.off");
  expectSameMesh(raw, readOff(dir + "/m.off"), raw.fields.empty() ? 0 : 1, false);
  return mesh;
}

}  // namespace photic::test
