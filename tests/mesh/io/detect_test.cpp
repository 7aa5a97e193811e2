// Format detection (content first, then extension) and readMesh dispatch errors.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "core/error.h"
#include "mesh/io/mesh_io.h"
#include "test_support.h"

namespace photic {
namespace {

std::string put(const std::string& dir, const std::string& name, const std::string& bytes) {
  std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(DetectFormat, ByContentWhateverTheExtension) {
  std::string d = test::tempDir("detect_content");
  EXPECT_EQ(detectFormat(put(d, "a.txt", "# vtk DataFile Version 3.0\nx\nASCII\n")), MeshFormat::VtkLegacy);
  EXPECT_EQ(detectFormat(put(d, "b.dat", "# VTK DATAFILE Version 2.0\n")), MeshFormat::VtkLegacy);
  EXPECT_EQ(detectFormat(put(d, "c.off", "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">")),
            MeshFormat::Vtu);
  EXPECT_EQ(detectFormat(put(d, "d", "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">")),
            MeshFormat::Vtu);
  EXPECT_EQ(detectFormat(put(d, "e.vtk", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")), MeshFormat::Gmsh);
  EXPECT_EQ(detectFormat(put(d, "f.bin", std::string("PHOTICTM\x01\x00\x00\x00", 12))),
            MeshFormat::PhoticBinary);
  EXPECT_EQ(detectFormat(put(d, "g.vtk", "4 1\n0 0 0\n")), MeshFormat::Off);
  EXPECT_EQ(detectFormat(put(d, "h", "# comment\n\n  40960   187395  \r\n0 0 0 1\n")), MeshFormat::Off);
  EXPECT_EQ(detectFormat(put(d, "i.mesh", "OFF\n4 1\n")), MeshFormat::Off);
  EXPECT_EQ(detectFormat(put(d, "j", "\xEF\xBB\xBF# vtk DataFile Version 3.0\n")), MeshFormat::VtkLegacy);
  EXPECT_EQ(detectFormat(put(d, "k", "  \n<?xml version=\"1.0\"?>")), MeshFormat::Vtu);
  EXPECT_EQ(detectFormat(put(d, "l", "4 1")), MeshFormat::Off);  // no newline at all
}

TEST(DetectFormat, NotOffByContent) {
  std::string d = test::tempDir("detect_not_off");
  EXPECT_EQ(detectFormat(put(d, "a", "4 1 0\n")), MeshFormat::Unknown);  // three numbers
  EXPECT_EQ(detectFormat(put(d, "b", "4 1.5\n")), MeshFormat::Unknown);
  EXPECT_EQ(detectFormat(put(d, "c", "-4 1\n")), MeshFormat::Unknown);
  EXPECT_EQ(detectFormat(put(d, "d", "OFFSET 4\n")), MeshFormat::Unknown);
  EXPECT_EQ(detectFormat(put(d, "e", std::string("\0\0\0\x28\0\0\0\x20", 8))), MeshFormat::Unknown);
  EXPECT_EQ(detectFormat(put(d, "f", "")), MeshFormat::Unknown);
  // TetGen headers can be two integers too ("ntets 4", "npoints 3"): the extension wins.
  EXPECT_EQ(detectFormat(put(d, "g.ele", "160 4\n0 1 2 3 4\n")), MeshFormat::TetGen);
  EXPECT_EQ(detectFormat(put(d, "h.node", "8 3\n")), MeshFormat::TetGen);
}

TEST(DetectFormat, ByExtension) {
  std::string d = test::tempDir("detect_ext");
  struct Case {
    const char* name;
    MeshFormat format;
  } cases[] = {
      {"a.vtk", MeshFormat::VtkLegacy}, {"a.VTK", MeshFormat::VtkLegacy}, {"a.vtu", MeshFormat::Vtu},
      {"a.msh", MeshFormat::Gmsh},      {"a.node", MeshFormat::TetGen},   {"a.ele", MeshFormat::TetGen},
      {"a.pts", MeshFormat::TetGen},    {"a.tet", MeshFormat::TetGen},    {"a.off", MeshFormat::Off},
      {"axyz.bin", MeshFormat::Plot3d}, {"a.xyz", MeshFormat::Plot3d},    {"a.x", MeshFormat::Plot3d},
      {"a.g", MeshFormat::Plot3d},      {"a.p3d", MeshFormat::Plot3d},    {"a.ptm", MeshFormat::PhoticBinary},
      {"a.stl", MeshFormat::Unknown},   {"noext", MeshFormat::Unknown},
  };
  for (const Case& c : cases) {
    // Content that tells nothing (binary zeros), and a file that does not exist.
    EXPECT_EQ(detectFormat(put(d, c.name, std::string(16, '\0'))), c.format) << c.name;
    EXPECT_EQ(detectFormat(d + "/missing_" + c.name), c.format) << c.name;
  }
}

TEST(DetectFormat, TetGenStem) {
  std::string d = test::tempDir("detect_stem");
  put(d, "mesh.node", "4 3 0 0\n");
  put(d, "mesh.ele", "1 4 0\n");
  put(d, "torso.pts", "0 0 0\n");
  EXPECT_EQ(detectFormat(d + "/mesh"), MeshFormat::TetGen);
  EXPECT_EQ(detectFormat(d + "/torso"), MeshFormat::TetGen);
  EXPECT_EQ(detectFormat(d + "/nothing"), MeshFormat::Unknown);
}

TEST(DetectFormat, Names) {
  EXPECT_STREQ(formatName(MeshFormat::Off), "OFF");
  EXPECT_STREQ(formatName(MeshFormat::Plot3d), "PLOT3D");
  EXPECT_STREQ(formatName(MeshFormat::VtkLegacy), "VTK legacy");
  EXPECT_STREQ(formatName(MeshFormat::Unknown), "unknown");
  for (MeshFormat f : {MeshFormat::Vtu, MeshFormat::Gmsh, MeshFormat::TetGen, MeshFormat::PhoticBinary})
    EXPECT_STRNE(formatName(f), "unknown");
}

TEST(DetectFormat, DatasetsFiles) {
  PHOTIC_REQUIRE_DATASETS(dir);
  struct Case {
    const char* file;
    MeshFormat format;
  } cases[] = {{"bluntfin/bluntfin.off", MeshFormat::Off},
               {"bluntfin/bluntfinxyz.bin", MeshFormat::Plot3d},
               {"oxygen_post/postxyz.bin", MeshFormat::Plot3d},
               {"vtk_post/post.vtk", MeshFormat::VtkLegacy},
               {"vtk_small/tetraMesh.vtk", MeshFormat::VtkLegacy},
               {"vtk_small/Tetrahedron.vtu", MeshFormat::Vtu},
               {"torso/torso.pts", MeshFormat::TetGen},
               {"torso/torso.tet", MeshFormat::TetGen},
               {"torso/heart_tmp.off", MeshFormat::Off},
               {"carotid/carotid.vtk", MeshFormat::VtkLegacy}};
  for (const Case& c : cases) EXPECT_EQ(detectFormat(dir + "/" + c.file), c.format) << c.file;
}

std::string readMeshError(const std::string& path) {
  try {
    readMesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DetectReadMesh, MissingFile) {
  std::string d = test::tempDir("detect_missing");
  std::string msg = readMeshError(d + "/none.off");
  EXPECT_NE(msg.find(d + "/none.off: cannot open"), std::string::npos) << msg;
  msg = readMeshError(d + "/none");
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
}

TEST(DetectReadMesh, DirectoryIsRefused) {
  std::string d = test::tempDir("detect_dir");
  EXPECT_NE(readMeshError(d).find("is a directory"), std::string::npos);
}

TEST(DetectReadMesh, UnknownFormatListsTheSupportedOnes) {
  std::string d = test::tempDir("detect_unknown");
  std::string path = put(d, "mesh.stl", "solid x\n");
  std::string msg = readMeshError(path);
  EXPECT_NE(msg.find(path + ": unknown mesh format"), std::string::npos) << msg;
  for (const char* f : {"VTK legacy", ".vtu", "Gmsh", "TetGen", "OFF", "PLOT3D", ".ptm"})
    EXPECT_NE(msg.find(f), std::string::npos) << f << " missing in: " << msg;
}

TEST(DetectReadMesh, PhoticBinaryIsNotReadHere) {
  std::string d = test::tempDir("detect_ptm");
  std::string path = put(d, "m.ptm", "PHOTICTM");
  try {
    readMesh(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    FAIL() << "an InputError, expected a plain photic::Error: " << e.what();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("binary"), std::string::npos) << e.what();
  }
}

TEST(DetectReadMesh, DispatchesOffByContent) {
  std::string d = test::tempDir("detect_dispatch");
  std::string path = put(d, "tets.txt", "4 1\n0 0 0 1\n1 0 0 2\n0 1 0 3\n0 0 1 4\n0 1 2 3\n");
  RawMesh m = readMesh(path);
  EXPECT_EQ(m.tetCount(), 1u);
  EXPECT_EQ(m.source, path);
}

}  // namespace
}  // namespace photic
