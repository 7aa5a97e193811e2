#include "mesh/build/builders.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.h"

namespace photic {
namespace {

namespace fs = std::filesystem;

// tests/data/bad_surfaces/NAME with NAME.expect: the TetGen builder (the points builder for
// samples_*) refuses NAME with one InputError line naming the file and containing the text.
TEST(Builders, BadSurfacesAndSamplesAreRefusedNamingFileAndElement) {
  size_t checked = 0;
  for (const auto& entry : fs::directory_iterator(test::testDataDir() + "/bad_surfaces")) {
    if (entry.path().extension() != ".expect") continue;
    std::string file = (entry.path().parent_path() / entry.path().stem()).string();
    std::ifstream in(entry.path());
    std::string expected;
    std::getline(in, expected);
    std::string message = test::errorOf([&] {
      if (entry.path().stem().string().rfind("samples_", 0) == 0) {
        PointsBuildDesc desc;
        desc.file = file;
        buildFromDesc(desc);
      } else {
        TetgenBuildDesc desc;
        desc.surface = file;
        buildFromDesc(desc);
      }
    });
    EXPECT_NE(message.find(file), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << "'" << message << "' lacks '" << expected << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    ++checked;
  }
  EXPECT_GE(checked, 8u);
}

}  // namespace
}  // namespace photic
