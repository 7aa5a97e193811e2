#include "mesh/io/surface_read.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/file_io.h"
#include "mesh/build/closed_surface.h"
#include "mesh/io/point_samples.h"
#include "test_support.h"

namespace photic {
namespace {

std::string surfaceFile(const std::string& name) { return test::testDataDir() + "/surfaces/" + name; }

// A closed surface of the expected size, bounding the expected volume once oriented.
void expectClosed(TriangleMesh s, size_t vertices, size_t triangles, double volume) {
  EXPECT_EQ(s.vertexCount(), vertices);
  EXPECT_EQ(s.triangleCount(), triangles);
  ClosedSurfaceReport report = prepareClosedSurface(s, "test");
  EXPECT_EQ(report.components, 1u);
  EXPECT_NEAR(enclosedVolume(s), volume, 1e-12);
}

template <class T>
void append(std::string& bytes, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  bytes.append(b, sizeof(T));
}

TEST(SurfaceRead, OffQuadsBecomeTriangleFans) { expectClosed(readSurface(surfaceFile("cube.off")), 8, 12, 1.0); }

TEST(SurfaceRead, ObjWithSlashesAndNegativeIndices) { expectClosed(readSurface(surfaceFile("cube.obj")), 8, 12, 1.0); }

TEST(SurfaceRead, PlyAsciiKeepsTheScalarColumns) {
  expectClosed(readSurface(surfaceFile("cube.ply")), 8, 12, 1.0);
  PlyVertices ply = readPlyVertices(surfaceFile("cube.ply"));
  ASSERT_EQ(ply.find("temperature"), 3);
  EXPECT_FLOAT_EQ(float(ply.columns[3][7]), 0.8f);
  PointSamples samples = readPointSamples(surfaceFile("cube.ply"));
  EXPECT_EQ(samples.valueName, "temperature");
  EXPECT_EQ(samples.count(), 8u);
}

TEST(SurfaceRead, PlyBinaryBigEndian) {
  // The tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1): float coordinates, uchar/int lists.
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n";
  auto bigFloat = [&](float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    append(bytes, __builtin_bswap32(u));
  };
  const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& v : p)
    for (float c : v) bigFloat(c);
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& t : f) {
    bytes.push_back(3);
    for (int i : t) append(bytes, __builtin_bswap32(uint32_t(i)));
  }
  std::string path = test::tempDir("ply_binary") + "/tetra.ply";
  writeFileAtomic(path, bytes);
  expectClosed(readSurface(path), 4, 4, 1.0 / 6.0);
}

TEST(SurfaceRead, StlAsciiAndBinaryWeldCorners) {
  TriangleMesh ascii = readSurface(surfaceFile("tetra.stl"));
  expectClosed(ascii, 4, 4, 1.0 / 6.0);
  // The same triangles as binary STL, whose 80-byte header may start with "solid" too.
  std::string bytes = "solid but binary";
  bytes.resize(80, ' ');
  append(bytes, uint32_t(ascii.triangleCount()));
  for (const glm::uvec3& t : ascii.triangles) {
    for (int k = 0; k < 3; ++k) append(bytes, 0.0f);
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) append(bytes, float(ascii.positions[t[k]][c]));
    append(bytes, uint16_t(0));
  }
  std::string path = test::tempDir("stl_binary") + "/tetra.stl";
  writeFileAtomic(path, bytes);
  TriangleMesh binary = readSurface(path);
  EXPECT_EQ(binary.positions, ascii.positions);
  EXPECT_EQ(binary.triangles, ascii.triangles);
}

TEST(SurfaceRead, UnknownExtensionIsAnInputError) {
  EXPECT_NE(test::errorOf([] { readSurface("mesh.xyz"); }).find("unknown surface format '.xyz'"), std::string::npos);
}

}  // namespace
}  // namespace photic
