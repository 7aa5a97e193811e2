#include "mesh/build/cgal_points.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "build_checks.h"
#include "mesh/build/builders.h"

namespace photic {
namespace {

// Circumcentre of a tet: solves 2 (p_i - p_0) . c = |p_i|^2 - |p_0|^2.
glm::dvec3 circumcenter(const glm::dvec3 p[4]) {
  glm::dmat3 a(p[1] - p[0], p[2] - p[0], p[3] - p[0]);  // columns; the system uses the rows
  glm::dvec3 b(glm::dot(p[1], p[1]) - glm::dot(p[0], p[0]), glm::dot(p[2], p[2]) - glm::dot(p[0], p[0]),
               glm::dot(p[3], p[3]) - glm::dot(p[0], p[0]));
  return glm::inverse(glm::transpose(a) * 2.0) * b;
}

TEST(PointsBuilder, RandomPointsInACubeAreDelaunay) {
  std::string dir = test::tempDir("points");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::ofstream csv(dir + "/samples.csv");
  csv << "x,y,z,density\n";
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    double x = u(rng), y = u(rng), z = u(rng);
    csv << x << "," << y << "," << z << "," << x * y + z << "\n";
  }
  csv.close();
  PointsBuildDesc desc;
  desc.file = dir + "/samples.csv";
  RawMesh raw = buildFromDesc(desc);
  ASSERT_EQ(raw.vertexCount(), size_t(n));
  ASSERT_EQ(raw.fields.size(), 1u);
  EXPECT_EQ(raw.fields[0].name, "density");
  test::expectBuildSound(raw, "points");

  // Every 7th cell: no sample strictly inside its circumsphere (relative tolerance 1e-9).
  size_t checked = 0;
  for (size_t t = 0; t < raw.tetCount(); t += 7, ++checked) {
    glm::dvec3 p[4];
    for (int k = 0; k < 4; ++k) p[k] = glm::dvec3(raw.positions[3 * raw.tets[4 * t + k]], raw.positions[3 * raw.tets[4 * t + k] + 1],
                                                  raw.positions[3 * raw.tets[4 * t + k] + 2]);
    glm::dvec3 c = circumcenter(p);
    double r2 = glm::dot(p[0] - c, p[0] - c);
    for (size_t v = 0; v < raw.vertexCount(); ++v) {
      glm::dvec3 q(raw.positions[3 * v], raw.positions[3 * v + 1], raw.positions[3 * v + 2]);
      ASSERT_GE(glm::dot(q - c, q - c), r2 * (1 - 1e-9)) << "sample " << v << " inside the circumsphere of tet " << t;
    }
  }
  EXPECT_GT(checked, 100u);
}

}  // namespace
}  // namespace photic
