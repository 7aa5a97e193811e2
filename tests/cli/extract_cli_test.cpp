#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/file_io.h"
#include "render/image_output.h"
#include "test_support.h"

namespace photic {
namespace {

const char* kTorusScene = R"({
  "mesh": {"grid": {"points": [24, 24, 24], "fields": ["torus", "ramp"]}},
  "isosurfaces": [{"value": 0.0}],
  "camera": {"position": [2.2, -3.3, 2.2], "target": [0, 0, 0], "fov": 30},
  "image": {"width": 96, "height": 64}
})";

std::string writeScene(const std::string& dir) { return test::writeTextFile(dir + "/torus.json", kTorusScene); }

TEST(ExtractCli, WritesSurfaceLinesSvgAndLineImage) {
  std::string dir = test::tempDir("extract_cli");
  std::string scene = writeScene(dir);
  auto r = test::runPhotic("extract --scene " + scene + " -o " + dir + "/t.ply --lines " + dir + "/t.obj --svg " +
                           dir + "/t.svg --line-image " + dir + "/t.png --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["closed_manifold"].get<bool>());
  EXPECT_EQ(j["euler"].get<int>(), 0);
  EXPECT_GT(j["pel_lines"].get<int>(), 0);
  EXPECT_GT(j["line_pixels"].get<int>(), 20);
  EXPECT_EQ(readFileBytes(dir + "/t.ply").rfind("ply\nformat binary_little_endian", 0), 0u);
  const std::string obj = readFileBytes(dir + "/t.obj");
  EXPECT_NE(obj.find("\nl "), std::string::npos);
  EXPECT_NE(readFileBytes(dir + "/t.svg").find("<polyline points="), std::string::npos);
  ImageData png = readImage(dir + "/t.png");
  EXPECT_EQ(png.width, 96);
  EXPECT_EQ(png.height, 64);
  // The EXR line image carries the same lines as a pel.mask layer, which compare picks.
  r = test::runPhotic("extract --scene " + scene + " --line-image " + dir + "/t.exr -q");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  ImageData exr = readImage(dir + "/t.exr");
  EXPECT_NE(std::find(exr.channelNames.begin(), exr.channelNames.end(), "pel.mask"), exr.channelNames.end());
  r = test::runPhotic("compare " + dir + "/t.png " + dir + "/t.exr --min-f1 1 --max-rmse 0 --json");
  EXPECT_EQ(r.exitCode, 0) << r.out << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["lines"]["pixels_b"].get<int>(), j["line_pixels"].get<int>());
  // The CLI's field and iso override the scene's; ASCII PLY and OBJ surfaces.
  r = test::runPhotic("extract --scene " + scene + " --field ramp --iso 0.25 -o " + dir + "/ramp.ply --ascii -q");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readFileBytes(dir + "/ramp.ply").rfind("ply\nformat ascii 1.0", 0), 0u);
  r = test::runPhotic("extract --scene " + scene + " --normals mesh -o " + dir + "/t2.obj -q");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readFileBytes(dir + "/t2.obj").find("# photic isosurface"), 0u);
}

TEST(ExtractCli, RemeshAndSmoothKeepTheTopologyAndAreDeterministic) {
  std::string dir = test::tempDir("extract_cli_remesh");
  std::string scene = writeScene(dir);
  auto plain = test::runPhotic("extract --scene " + scene + " --json");
  ASSERT_EQ(plain.exitCode, 0) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_FALSE(p.contains("processing"));
  EXPECT_LT(p["min_angle"].get<double>(), 5.0);  // marching tets' slivers
  const std::string args =
      "extract --scene " + scene + " --remesh auto --smooth 3 --lines " + dir + "/l.obj --json -o " + dir;
  auto r = test::runPhotic(args + "/a.ply");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["closed_manifold"].get<bool>());
  EXPECT_EQ(j["euler"].get<int>(), 0);
  EXPECT_NEAR(j["area"].get<double>(), p["area"].get<double>(), 0.01 * p["area"].get<double>());
  EXPECT_GT(j["min_angle"].get<double>(), 15.0);
  EXPECT_GT(j["pel_lines"].get<int>(), 0);
  const auto& q = j["processing"];
  EXPECT_EQ(q["triangles_before"], p["triangles"]);
  EXPECT_EQ(q["vertices_before"], p["vertices"]);
  EXPECT_DOUBLE_EQ(q["remesh_edge_length"].get<double>(), p["mean_edge_length"].get<double>());
  EXPECT_NEAR(j["mean_edge_length"].get<double>(), p["mean_edge_length"].get<double>(),
              0.2 * p["mean_edge_length"].get<double>());
  EXPECT_EQ(q["smooth_iterations"].get<int>(), 3);
  EXPECT_EQ(q["smooth_method"].get<std::string>(), "angle");
  // Same input, same bytes.
  r = test::runPhotic(args + "/b.ply");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readFileBytes(dir + "/a.ply"), readFileBytes(dir + "/b.ply"));
}

TEST(ExtractCli, RemeshSummaryMeshNormalsAndAnOpenSurface) {
  std::string dir = test::tempDir("extract_cli_remesh_open");
  std::string scene = writeScene(dir);
  // The summary line, an absolute length, tangential relaxation, mesh normals.
  auto r = test::runPhotic("extract --scene " + scene +
                           " --remesh 0.1 --remesh-iterations 2 --smooth 2 --smooth-method tangential --normals mesh");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("processed  remeshed to edge 0.1 (2 iterations), smoothed (tangential, 2 iterations): "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(" triangles, angles "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("closed manifold, Euler characteristic 0"), std::string::npos) << r.out;
  // An open surface (the ramp's plane ends at the grid's faces) stays open, Euler 1.
  r = test::runPhotic("extract --scene " + scene + " --field ramp --iso 0.25 --remesh 1.5x --smooth 2 --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto o = nlohmann::json::parse(r.out);
  EXPECT_EQ(o["euler"].get<int>(), 1);
  EXPECT_GT(o["boundary_edges"].get<int>(), 0);
  EXPECT_EQ(o["nonmanifold_edges"].get<int>(), 0);
}

TEST(ExtractCli, BadInputExitsTwoAndWritesNothing) {
  std::string dir = test::tempDir("extract_cli_bad");
  std::string scene = writeScene(dir);
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"--field nope -o " + dir + "/a.ply", "nope"},
      {"--iso 7 -o " + dir + "/a.ply", "outside the range"},
      {"-o " + dir + "/missing/a.ply", "does not exist"},
      {"-o " + dir + "/a.stl", "expects .ply, .obj"},
      {"--lines " + dir + "/a.txt", "--lines expects .obj"},
      {"--normals bent -o " + dir + "/a.ply", "--normals"},
      {"--remesh -0.1 -o " + dir + "/a.ply", "--remesh: expected a positive edge length"},
      {"--remesh 2y -o " + dir + "/a.ply", "found '2y'"},
      {"--remesh 0.001x -o " + dir + "/a.ply", "triangles (at most 5e7)"},
      {"--remesh auto --remesh-iterations 0 -o " + dir + "/a.ply", "--remesh-iterations: expected a whole number"},
      {"--smooth 2.5 -o " + dir + "/a.ply", "--smooth: expected a whole number from 0 to 1000, found '2.5'"},
      {"--smooth 3 --smooth-method laplace -o " + dir + "/a.ply", "--smooth-method: expected angle or tangential"},
  };
  for (const Case& c : cases) {
    auto r = test::runPhotic("extract --scene " + scene + " " + c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  auto r = test::runPhotic("extract " + dir + "/no_such_mesh.off --iso 0 -o " + dir + "/a.ply");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("no_such_mesh.off"), std::string::npos) << r.err;
  r = test::runPhotic("extract --scene " + scene + " --iso 0");
  EXPECT_EQ(r.exitCode, 0) << r.err;  // nothing asked to be written: statistics only
  // Nothing but the scene was written (no temporary files either).
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

}  // namespace
}  // namespace photic
