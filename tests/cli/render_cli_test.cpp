#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "render/image_output.h"
#include "test_support.h"

namespace photic {
namespace {

std::string writeScene(const std::string& dir, const std::string& text) {
  return test::writeTextFile(dir + "/scene.json", text);
}

const char* kSmallScene = R"({
  "mesh": {"grid": {"points": [12, 12, 12], "fields": ["sphere", "ramp"]}},
  "transfer_function": {"colormap": "viridis", "opacity": [[-0.6, 0.0], [1.0, 3.0]]},
  "isosurfaces": [{"value": 0.0, "color": [0.9, 0.5, 0.3]}],
  "image": {"width": 40, "height": 30}
})";

TEST(RenderCli, ImageModuleLoadsOnlyForImagesAndFailsClearly) {
  // OpenImageIO is a module opened on first use (render/image_backend.h): a run that writes
  // no image, or a PNG (libpng, render/png_io.h), never opens it; one that needs it and
  // cannot find it says so and leaves no file.
  std::string dir = test::tempDir("render_cli_module");
  std::string scene = writeScene(dir, kSmallScene);
  const std::string missing = "PHOTIC_IMAGE_MODULE=" + dir + "/no_such_module.so ";
  auto r = test::runCommand(missing + test::photicBinary() + " --version");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  r = test::runCommand(missing + test::photicBinary() + " render -q " + scene + " -o " + dir + "/a.png");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const ImageData png = readImage(dir + "/a.png");  // through the module: OpenImageIO reads it
  EXPECT_EQ(png.width, 40);
  EXPECT_EQ(png.channels, 4);
  EXPECT_NE(png.sceneJson.find("\"isosurfaces\""), std::string::npos);
  r = test::runCommand(missing + test::photicBinary() + " render -q " + scene + " -o " + dir + "/a.exr");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("cannot load photic's image module (OpenImageIO): " + dir + "/no_such_module.so: not found"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::ifstream(dir + "/a.exr").good());
  // Named explicitly, the built module is the one used.
  r = test::runCommand("PHOTIC_IMAGE_MODULE=" + std::string(PHOTIC_IMAGE_MODULE_FOR_TESTS) + " " +
                       test::photicBinary() + " render -q " + scene + " -o " + dir + "/b.exr");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(readImage(dir + "/b.exr").channels, 9);
}

TEST(RenderCli, WritesPngAndExrWithLayersAndMetadata) {
  std::string dir = test::tempDir("render_cli");
  std::string scene = writeScene(dir, kSmallScene);
  auto r = test::runPhotic("render -q " + scene + " -o " + dir + "/a.png");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  ImageData png = readImage(dir + "/a.png");
  EXPECT_EQ(png.width, 40);
  EXPECT_EQ(png.height, 30);
  EXPECT_NE(png.sceneJson.find("\"isosurfaces\""), std::string::npos);
  r = test::runPhotic("render -q " + scene + " -o " + dir + "/a.exr");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  ImageData exr = readImage(dir + "/a.exr");
  ASSERT_EQ(exr.channels, 9);
  // EXR keeps channels sorted by name: find them.
  auto channel = [&](const std::string& name) {
    for (int c = 0; c < exr.channels; ++c)
      if (exr.channelNames[size_t(c)] == name) return c;
    ADD_FAILURE() << "no channel " << name;
    return 0;
  };
  const int z = channel("Z"), iso = channel("isoId"), red = channel("R");
  for (const char* name : {"G", "B", "A", "N.X", "N.Y", "N.Z"}) channel(name);
  // The centre pixel looks at the sphere: isosurface 0 at a finite depth.
  const size_t centre = (size_t(15) * 40 + 20) * 9;
  EXPECT_EQ(exr.pixels[centre + iso], 0.0f);
  EXPECT_TRUE(std::isfinite(exr.pixels[centre + z]));
  // A corner pixel misses everything: no isosurface, infinite depth, the white background.
  EXPECT_EQ(exr.pixels[size_t(iso)], -1.0f);
  EXPECT_FALSE(std::isfinite(exr.pixels[size_t(z)]));
  EXPECT_FLOAT_EQ(exr.pixels[size_t(red)], 1.0f);
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.path().filename().string()[0] == '.';
  EXPECT_EQ(files, 0);
}

TEST(RenderCli, StatsJsonOverridesAndPixelTrace) {
  std::string dir = test::tempDir("render_cli2");
  std::string scene = writeScene(dir, kSmallScene);
  auto r = test::runPhotic("render " + scene + " -o " + dir + "/b.png --json --set mesh.field=ramp --size 20x10");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rays"].get<int>(), 200);
  EXPECT_GT(j["cell_steps"].get<int>(), 0);
  EXPECT_EQ(j["step_cap_rays"].get<int>(), 0);
  r = test::runPhotic("render " + scene + " --pixel 20,15");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("pixel 20,15:"), std::string::npos);
  EXPECT_NE(r.out.find("t_in"), std::string::npos);
}

TEST(RenderCli, BadInputExits2WithOneLine) {
  std::string dir = test::tempDir("render_cli3");
  std::string scene = writeScene(dir, "{\n  \"camera\": {\"fvo\": 30}\n}\n");
  auto r = test::runPhotic("render " + scene + " -o " + dir + "/c.png");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("scene.json:2: unknown key 'fvo' in camera; did you mean 'fov'?"), std::string::npos) << r.err;
  scene = writeScene(dir, kSmallScene);
  r = test::runPhotic("render " + scene + " -o " + dir + "/c.png --set camera.fvo=3");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--set camera.fvo=3"), std::string::npos) << r.err;
  r = test::runPhotic("render " + scene + " -o " + dir + "/c.png --size 10by10");
  EXPECT_EQ(r.exitCode, 2);
  r = test::runPhotic("render " + scene + " --pixel 99,99");
  EXPECT_EQ(r.exitCode, 2);
  r = test::runPhotic("render " + scene + " -o " + dir + "/c.nosuchformat");
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_FALSE(std::filesystem::exists(dir + "/c.png"));
}

}  // namespace
}  // namespace photic
