#include "mesh/marching_tets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>

#include "core/file_io.h"
#include "analytic_surface.h"
#include "mesh/io/surface_write.h"
#include "mesh/surface_stats.h"
#include "test_support.h"

namespace photic {
namespace {

constexpr double kPi = 3.14159265358979323846;

TetMesh gridMesh(uint32_t n, const std::string& name, const ScalarFunction& f, GridSplit split = GridSplit::Six) {
  return test::gridMesh(n, name, f, 1.0, split);
}

TriangleMesh extract(const TetMesh& mesh, float iso, NormalSource normals = NormalSource::Gradient,
                     IsoStats* stats = nullptr) {
  FieldGradients g = computeGradients(mesh, 0);
  return marchingTets(mesh, 0, g, iso, normals, stats);
}

TEST(MarchingTets, SphereIsAClosedManifoldThatConverges) {
  double lastAreaError = 1e9, lastVolumeError = 1e9;
  const double r = 0.6, area = 4 * kPi * r * r, volume = 4.0 / 3.0 * kPi * r * r * r;
  for (uint32_t n : {12u, 24u, 48u}) {
    TetMesh mesh = gridMesh(n, "sphere", analyticField("sphere"));
    TriangleMesh s = extract(mesh, 0.0f);
    SurfaceStats st = surfaceStats(s);
    EXPECT_TRUE(st.closedManifold()) << n << ": boundary " << st.boundaryEdges << ", non-manifold "
                                     << st.nonManifoldEdges << ", misoriented " << st.misorientedEdges;
    EXPECT_EQ(st.euler(), 2) << n;
    EXPECT_EQ(st.isolatedVertices, 0u);
    // Larger values lie outside: the normals point out, the enclosed volume is positive.
    EXPECT_GT(st.signedVolume, 0);
    const double areaError = std::abs(st.area - area) / area, volumeError = std::abs(st.signedVolume - volume) / volume;
    EXPECT_LT(areaError, lastAreaError) << n;
    EXPECT_LT(volumeError, lastVolumeError) << n;
    lastAreaError = areaError;
    lastVolumeError = volumeError;
    for (const glm::dvec3& p : s.positions) EXPECT_NEAR(glm::length(p), r, 0.3 * 2.0 / (n - 1)) << n;
  }
  EXPECT_LT(lastAreaError, 0.01);
  EXPECT_LT(lastVolumeError, 0.01);
}

TEST(MarchingTets, TorusHasEulerZeroOnBothSplits) {
  for (GridSplit split : {GridSplit::Six, GridSplit::Five}) {
    TriangleMesh s = extract(gridMesh(28, "torus", analyticField("torus"), split), 0.0f);
    SurfaceStats st = surfaceStats(s);
    EXPECT_TRUE(st.closedManifold());
    EXPECT_EQ(st.euler(), 0);
  }
}

TEST(MarchingTets, WeldedPointsAreUniqueAndOnTheLinearIsosurface) {
  // A linear field: the crossings lie exactly on the plane x + 2y - z = 0.3 (float error).
  TetMesh mesh = gridMesh(9, "lin", [](const glm::dvec3& p) { return p.x + 2 * p.y - p.z; });
  TriangleMesh s = extract(mesh, 0.3f);
  ASSERT_GT(s.triangleCount(), 50u);
  std::set<std::array<double, 3>> seen;
  for (const glm::dvec3& p : s.positions) {
    EXPECT_NEAR(p.x + 2 * p.y - p.z, 0.3, 2e-6);
    EXPECT_TRUE(seen.insert({p.x, p.y, p.z}).second) << "two output vertices at the same point";
  }
  SurfaceStats st = surfaceStats(s);
  EXPECT_EQ(st.nonManifoldEdges, 0u);
  EXPECT_EQ(st.misorientedEdges, 0u);
  EXPECT_EQ(st.euler(), 1);  // an open disc
  // Normals (gradient and mesh) and triangle orientation agree with the gradient (1, 2, -1).
  const glm::dvec3 g = glm::normalize(glm::dvec3(1, 2, -1));
  for (NormalSource ns : {NormalSource::Gradient, NormalSource::Mesh}) {
    TriangleMesh t = extract(mesh, 0.3f, ns);
    for (const glm::vec3& n : t.normals) EXPECT_NEAR(glm::dot(glm::dvec3(n), g), 1.0, 1e-5);
  }
  for (const glm::uvec3& t : s.triangles) {
    glm::dvec3 n = glm::cross(s.positions[t.y] - s.positions[t.x], s.positions[t.z] - s.positions[t.x]);
    EXPECT_GT(glm::dot(n, g), 0);
  }
}

TEST(MarchingTets, NormalsPointTowardsLargerValuesOnTheSphere) {
  TriangleMesh s = extract(gridMesh(16, "sphere", analyticField("sphere")), 0.0f);
  for (size_t i = 0; i < s.vertexCount(); ++i) EXPECT_GT(glm::dot(glm::dvec3(s.normals[i]), s.positions[i]), 0);
  for (const glm::uvec3& t : s.triangles) {
    glm::dvec3 c = (s.positions[t.x] + s.positions[t.y] + s.positions[t.z]) / 3.0;
    EXPECT_GT(glm::dot(glm::cross(s.positions[t.y] - s.positions[t.x], s.positions[t.z] - s.positions[t.x]), c), 0);
  }
}

TEST(MarchingTets, IsovalueAtVertexValuesGivesNoHolesOrDoubles) {
  // max(|x|, |y|, |z|) = 0.5 on a grid through the planes |x| = 0.5: the surface runs through
  // mesh vertices, edges and faces (the linear interpolant cuts the cube's edges and corners).
  auto cube = [](const glm::dvec3& p) { return std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}); };
  for (GridSplit split : {GridSplit::Six, GridSplit::Five}) {
    IsoStats stats;
    TriangleMesh s = extract(gridMesh(9, "cube", cube, split), 0.5f, NormalSource::Gradient, &stats);
    SurfaceStats st = surfaceStats(s);
    EXPECT_TRUE(st.closedManifold()) << "boundary " << st.boundaryEdges << ", non-manifold " << st.nonManifoldEdges;
    EXPECT_EQ(st.euler(), 2);
    EXPECT_EQ(st.isolatedVertices, 0u);
    EXPECT_GT(stats.verticesAtIso, 0u);
    EXPECT_GT(stats.degenerateTriangles, 0u);
  }
  // The plane x = 0.5 through a layer of vertices: exactly the mesh faces there, area 4, once.
  for (GridSplit split : {GridSplit::Six, GridSplit::Five}) {
    TriangleMesh s = extract(gridMesh(9, "x", [](const glm::dvec3& p) { return p.x; }, split), 0.5f);
    SurfaceStats st = surfaceStats(s);
    EXPECT_NEAR(st.area, 4.0, 1e-12);
    EXPECT_EQ(st.nonManifoldEdges, 0u);
    EXPECT_EQ(st.misorientedEdges, 0u);
    EXPECT_EQ(st.boundaryEdges, 4u * 8);  // the square's perimeter, 8 edges a side
    EXPECT_EQ(st.euler(), 1);
    for (const glm::dvec3& p : s.positions) EXPECT_EQ(p.x, 0.5);
  }
  // A sheet at the isovalue with smaller values on both sides: the two sides cancel.
  IsoStats stats;
  TriangleMesh sheet =
      extract(gridMesh(9, "ridge", [](const glm::dvec3& p) { return -std::abs(p.x); }), 0.0f, NormalSource::Mesh, &stats);
  EXPECT_EQ(sheet.triangleCount(), 0u);
  EXPECT_GT(stats.cancelledPairs, 0u);
}

// A tiny reader of what surface_write writes, for the round trip.
TriangleMesh readPly(const std::string& bytes) {
  TriangleMesh m;
  std::istringstream in(bytes);
  std::string line, format;
  size_t nv = 0, nf = 0;
  int props = 0;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string w, kind;
    ls >> w;
    if (w == "format") ls >> format;
    if (w == "element") {
      ls >> kind;
      (kind == "vertex" ? nv : nf) = 0;
      ls >> (kind == "vertex" ? nv : nf);
    }
    if (w == "property" && line.find("list") == std::string::npos) ++props;
  }
  std::vector<float> row(static_cast<size_t>(props));
  for (size_t i = 0; i < nv; ++i) {
    for (float& v : row) {
      if (format == "ascii") in >> v;
      else in.read(reinterpret_cast<char*>(&v), 4);
    }
    m.positions.emplace_back(row[0], row[1], row[2]);
    if (props >= 6) m.normals.emplace_back(row[3], row[4], row[5]);
  }
  for (size_t i = 0; i < nf; ++i) {
    glm::uvec3 t;
    if (format == "ascii") {
      int n;
      in >> n >> t.x >> t.y >> t.z;
    } else {
      uint8_t n;
      int32_t idx[3];
      in.read(reinterpret_cast<char*>(&n), 1);
      in.read(reinterpret_cast<char*>(idx), 12);
      t = glm::uvec3(idx[0], idx[1], idx[2]);
    }
    m.triangles.push_back(t);
  }
  return m;
}

TriangleMesh readObj(const std::string& bytes) {
  TriangleMesh m;
  std::istringstream in(bytes);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "v") {
      glm::dvec3 p;
      ls >> p.x >> p.y >> p.z;
      m.positions.push_back(p);
    } else if (w == "vn") {
      glm::vec3 n;
      ls >> n.x >> n.y >> n.z;
      m.normals.push_back(n);
    } else if (w == "f") {
      glm::uvec3 t;
      for (int k = 0; k < 3; ++k) {
        std::string c;
        ls >> c;
        t[k] = uint32_t(std::stoul(c)) - 1;
      }
      m.triangles.push_back(t);
    }
  }
  return m;
}

TEST(SurfaceWrite, PlyAndObjRoundTrip) {
  TriangleMesh s = extract(gridMesh(10, "sphere", analyticField("sphere")), 0.0f);
  std::string dir = test::tempDir("surface_write");
  for (const char* name : {"s.ply", "a.ply", "s.obj"}) {
    const std::string path = dir + "/" + name;
    writeSurface(path, s, std::string(name) == "a.ply");
    const std::string bytes = readFileBytes(path);
    TriangleMesh r = lowerExtension(path) == ".ply" ? readPly(bytes) : readObj(bytes);
    ASSERT_EQ(r.vertexCount(), s.vertexCount()) << name;
    ASSERT_EQ(r.triangles, s.triangles) << name;
    ASSERT_EQ(r.normals.size(), s.normals.size()) << name;
    const double tol = lowerExtension(path) == ".ply" ? 1e-7 : 0.0;  // PLY stores float
    for (size_t i = 0; i < s.vertexCount(); ++i) {
      EXPECT_NEAR(r.positions[i].x, s.positions[i].x, tol) << name;
      EXPECT_NEAR(r.positions[i].z, s.positions[i].z, tol) << name;
      EXPECT_NEAR(r.normals[i].y, s.normals[i].y, 1e-7) << name;
    }
  }
  EXPECT_NE(test::errorOf([&] { writeSurface(dir + "/s.stl", s); }).find("s.stl"), std::string::npos);
  EXPECT_NE(test::errorOf([&] { writeSurface(dir + "/no/such/dir/s.ply", s); }), "");
}

TEST(SurfaceWrite, PolylinesAsObjLines) {
  std::string obj = polylinesToObj({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{2, 2, 2}, {3, 3, 3}}}, "two lines");
  EXPECT_NE(obj.find("# two lines\n"), std::string::npos);
  EXPECT_NE(obj.find("\nl 1 2 3\n"), std::string::npos);
  EXPECT_NE(obj.find("\nl 4 5\n"), std::string::npos);
}

}  // namespace
}  // namespace photic
