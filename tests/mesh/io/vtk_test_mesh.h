#pragma once
// What the VTK readers share in their tests: the mixed-cell mesh of tests/data/vtk (see
// make_vtk_test_files.py there), which every VTK file of that folder holds, and the
// broken-file corpus check.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "../mesh_invariants.h"
#include "core/error.h"
#include "mesh/raw_mesh.h"
#include "mesh/tet_mesh.h"
#include "test_support.h"

namespace photic::test {

inline double signedVolume(const RawMesh& m, size_t t) {
  const double* p[4];
  for (int i = 0; i < 4; ++i) p[i] = &m.positions[3 * m.tets[4 * t + i]];
  double a[3], b[3], c[3];
  for (int k = 0; k < 3; ++k) a[k] = p[1][k] - p[0][k], b[k] = p[2][k] - p[0][k], c[k] = p[3][k] - p[0][k];
  return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
          a[2] * (b[0] * c[1] - b[1] * c[0])) /
         6.0;
}

inline double totalVolume(const RawMesh& m) {
  double v = 0;
  for (size_t t = 0; t < m.tetCount(); ++t) v += std::abs(signedVolume(m, t));
  return v;
}

inline std::string fieldNames(const RawMesh& m) {
  std::string s;
  for (const RawField& f : m.fields) s += (s.empty() ? "" : " ") + f.name;
  return s;
}

inline std::string allNotes(const RawMesh& m) {
  std::string s;
  for (const std::string& n : m.notes) s += n + "\n";
  return s;
}

// The lattice points i + 3j + 6k of x in {0,1,2}, y, z in {0,1}, then four more.
inline std::vector<double> mixedMeshPositions() {
  std::vector<double> p;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) p.insert(p.end(), {double(i), double(j), double(k)});
  p.insert(p.end(), {0.5, 0.5, 1.5, 1.5, 0, 2, 1.5, 1, 2, -0.5, 0.5, 0.5});
  return p;
}

// Hexahedron + voxel + pyramid + wedge + tetra (6 + 6 + 2 + 3 + 1 tets, volume
// 1 + 1 + 1/6 + 1/2 + 1/12); a triangle, a line and a vertex are ignored. Fields: s = x + 2y
// + 3z, the vector v = (x, y, z) as v_X, v_Y, v_Z, v_Magnitude, temperature = 100 + x.
inline void expectMixedMesh(const RawMesh& m) {
  ASSERT_EQ(m.vertexCount(), 16u);
  ASSERT_EQ(m.tetCount(), 18u);
  EXPECT_EQ(m.positions, mixedMeshPositions());
  EXPECT_NEAR(totalVolume(m), 2.75, 1e-12);
  for (size_t t = 0; t < m.tetCount(); ++t) EXPECT_GT(std::abs(signedVolume(m, t)), 1e-3) << "tet " << t;
  EXPECT_EQ(fieldNames(m), "s v_X v_Y v_Z v_Magnitude temperature");
  if (m.fields.size() == 6) {
    for (size_t v = 0; v < 16; ++v) {
      const double x = m.positions[3 * v], y = m.positions[3 * v + 1], z = m.positions[3 * v + 2];
      EXPECT_EQ(m.fields[0].values[v], x + 2 * y + 3 * z) << "vertex " << v;
      EXPECT_EQ(m.fields[1].values[v], x);
      EXPECT_EQ(m.fields[2].values[v], y);
      EXPECT_EQ(m.fields[3].values[v], z);
      EXPECT_NEAR(m.fields[4].values[v], std::sqrt(x * x + y * y + z * z), 1e-12);
      EXPECT_EQ(m.fields[5].values[v], 100 + x);
    }
  }
  const std::string notes = allNotes(m);
  EXPECT_NE(notes.find("split 1 VTK_VOXEL, 1 VTK_HEXAHEDRON, 1 VTK_WEDGE, 1 VTK_PYRAMID into 17 tets"),
            std::string::npos)
      << notes;
  EXPECT_NE(notes.find("ignored 1 VTK_VERTEX, 1 VTK_LINE, 1 VTK_TRIANGLE"), std::string::npos) << notes;
  EXPECT_TRUE(m.tetLocation.empty() || m.tetLocation.size() == m.tetCount());
  EXPECT_TRUE(m.vertexLocation.empty() || m.vertexLocation.size() == m.vertexCount());
  // The splits conform: a closed boundary of 28 triangles, adjacency symmetric.
  TetMesh mesh = TetMesh::build(m);
  expectMeshInvariants(mesh);
  EXPECT_EQ(mesh.boundaryFaces.size(), 28u);
}

inline std::string slurpFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every tests/data/bad/<prefix>* file (but the .expect ones) makes read throw an
// InputError of one line naming the file and holding the substring of <file>.expect.
inline void expectBadFilesFail(const std::string& prefix,
                               const std::function<RawMesh(const std::string&)>& read) {
  namespace fs = std::filesystem;
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(testDataDir() + "/bad")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || entry.path().extension() == ".expect") continue;
    std::string expect = slurpFile(entry.path().string() + ".expect");
    while (!expect.empty() && (expect.back() == '\n' || expect.back() == '\r')) expect.pop_back();
    ASSERT_FALSE(expect.empty()) << name << ".expect is missing or empty";
    ++checked;
    try {
      read(entry.path().string());
      ADD_FAILURE() << name << ": read without an error";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(entry.path().string()), std::string::npos) << name << ": " << what;
      EXPECT_NE(what.find(expect), std::string::npos)
          << name << ": '" << what << "' lacks '" << expect << "'";
      EXPECT_EQ(what.find('\n'), std::string::npos) << name << ": more than one line: " << what;
    }
  }
  EXPECT_GE(checked, 10) << "broken-file corpus " << prefix << "* not found";
}

// Writes text to a new file in a fresh temporary folder and returns its path.
inline std::string writeTempFile(const std::string& folder, const std::string& name,
                                 const std::string& text) {
  std::string path = tempDir(folder) + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace photic::test
