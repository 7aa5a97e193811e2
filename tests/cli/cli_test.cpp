#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace photic {
namespace {

std::string shipped() { return test::sourceDir() + "/datasets/meshes/torus_grid13.off"; }

TEST(Cli, VersionAndHelp) {
  auto r = test::runPhotic("--version");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("photic 0."), std::string::npos);
  r = test::runPhotic("--help");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("info"), std::string::npos);
  r = test::runPhotic("info --help");
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("--json"), std::string::npos);
}

TEST(Cli, UnknownCommandAndMissingArgumentsExit2) {
  EXPECT_EQ(test::runPhotic("frobnicate").exitCode, 2);
  EXPECT_EQ(test::runPhotic("info").exitCode, 2);
  EXPECT_EQ(test::runPhotic("").exitCode, 2);
  auto r = test::runPhotic("info /nonexistent/mesh.off");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("/nonexistent/mesh.off: cannot open"), std::string::npos) << r.err;
}

TEST(Cli, InfoOnShippedMesh) {
  auto r = test::runPhotic("info '" + shipped() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("bytes per tet"), std::string::npos);
  r = test::runPhotic("info --json '" + shipped() + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["tets"].get<int>(), 0);
  EXPECT_EQ(j["boundary_components"].get<int>(), 1);
  EXPECT_TRUE(j["boundary_closed"].get<bool>());
  EXPECT_LE(j["bytes_per_tet"].get<double>(), 100.0);
  r = test::runPhotic("info --field nosuch '" + shipped() + "'");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("no field named 'nosuch'"), std::string::npos) << r.err;
}

TEST(Cli, ConvertRoundTripsThroughEveryWriter) {
  std::string dir = test::tempDir("convert");
  auto base = test::runPhotic("info --json '" + shipped() + "'");
  ASSERT_EQ(base.exitCode, 0) << base.err;
  auto expected = nlohmann::json::parse(base.out);
  for (std::string out : {"m.ptm", "m.vtu", "m.off"}) {
    auto r = test::runPhotic("convert -q '" + shipped() + "' -o " + dir + "/" + out);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    r = test::runPhotic("info --json " + dir + "/" + out);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["tets"], expected["tets"]) << out;
    EXPECT_EQ(j["vertices"], expected["vertices"]) << out;
    EXPECT_EQ(j["boundary_faces"], expected["boundary_faces"]) << out;
  }
  auto r = test::runPhotic("convert '" + shipped() + "' -o " + dir + "/m.xyz");
  EXPECT_EQ(r.exitCode, 2);
}

}  // namespace
}  // namespace photic
