#include "core/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_lines.h"
#include "test_support.h"

namespace photic {
namespace {

// The message of the InputError that f throws; a test failure when there is none.
std::string inputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

std::string sceneError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return inputError([&] { parseSceneText(text, "scene.json", overrides); });
}

std::string jsonError(const std::string& text) {
  return inputError([&] { parseJsonWithLines(text, "f.json"); });
}

SceneDesc parse(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return parseSceneText(text, "scene.json", overrides);
}

// A scene with every section away from its defaults.
const char* kFullScene = R"({
  "mesh": {"file": "/data/torus.vtu", "field": "density", "solution": "/data/torus.q"},
  "transfer_function": {
    "points": [[0.0, 0, 0, 1, 0], [0.5, 0, 1, 0, 2.5], [1.0, 1, 0, 0, 8]],
    "colormap": "magma",
    "range": [-1, 2],
    "opacity": [[-1, 0], [2, 6]],
    "opacity_scale": 2.5,
    "samples": 32
  },
  "isosurfaces": [
    {"value": 0.25, "color": [1, 0.5, 0], "opacity": 0.5},
    {"value": 0.75}
  ],
  "lights": [
    {"type": "directional", "direction": [1, -1, -1], "color": [1, 0.9, 0.8], "intensity": 0.7},
    {"type": "point", "position": [2, 3, 4], "intensity": 2}
  ],
  "shading": {"ambient": 0.1, "diffuse": 0.6, "specular": 0.5, "shininess": 80},
  "camera": {
    "projection": "orthographic", "fov": 45, "target": [0.5, 0.5, 0.5], "up": [0, 1, 0],
    "azimuth": -60, "elevation": 10, "distance": 3.5, "fit_margin": 1.2, "ortho_height": 2
  },
  "image": {"width": 800, "height": 600, "background": [0, 0, 0, 0]},
  "render": {"integrator": "exact", "table_size": 256, "early_termination": 0.95, "volume": false,
             "tile_size": 32, "max_steps": 5000},
  "output": {"file": "/out/fig.png"}
})";

// ---- The JSON parser ----

TEST(SceneJson, RecordsTheLineOfEveryValue) {
  JsonSource src = parseJsonWithLines(R"({
  "camera": {
    "fov": 40,
    "up": [0,
           1, 0]
  },
  "a/b": {"c~d": "x"}
})",
                                      "f.json");
  EXPECT_EQ(src.value["camera"]["fov"], 40);
  EXPECT_EQ(src.line(""), 1u);
  EXPECT_EQ(src.line("/camera"), 2u);
  EXPECT_EQ(src.line("/camera/fov"), 3u);
  EXPECT_EQ(src.line("/camera/up"), 4u);
  EXPECT_EQ(src.line("/camera/up/0"), 4u);
  EXPECT_EQ(src.line("/camera/up/1"), 5u);
  EXPECT_EQ(src.line("/a~1b/c~0d"), 7u);
  // Unknown pointers fall back to their nearest recorded ancestor.
  EXPECT_EQ(src.line("/camera/fov/7"), 3u);
  EXPECT_EQ(jsonPointerChild("/a", "b/c~"), "/a/b~1c~0");
  EXPECT_EQ(jsonPointerTokens("/a~1b/c~0d/0"), (std::vector<std::string>{"a/b", "c~d", "0"}));
}

TEST(SceneJson, Values) {
  JsonSource src = parseJsonWithLines(
      R"([1, -2, 3.5, 1e2, -0, 18446744073709551615, "\u00e9\ud83d\ude00\n\"\/", true, false, null, {}, []])",
      "f.json");
  const nlohmann::json& v = src.value;
  ASSERT_EQ(v.size(), 12u);
  EXPECT_TRUE(v[0].is_number_integer());
  EXPECT_EQ(v[1], -2);
  EXPECT_TRUE(v[2].is_number_float());
  EXPECT_DOUBLE_EQ(v[3].get<double>(), 100.0);
  EXPECT_TRUE(v[5].is_number_unsigned());
  EXPECT_EQ(v[6], "\xC3\xA9\xF0\x9F\x98\x80\n\"/");
  EXPECT_EQ(v[7], true);
  EXPECT_TRUE(v[9].is_null());
  EXPECT_TRUE(v[10].is_object());
  EXPECT_TRUE(v[11].is_array());
}

TEST(SceneJson, SyntaxErrorsNameLineColumnAndWhatWasExpected) {
  EXPECT_EQ(jsonError("{\n  \"a\": 1,\n  \"b\" 2\n}"),
            "f.json:3:7: expected ':' after the key 'b', found '2'");
  EXPECT_EQ(jsonError("{\"a\": 1,}"),
            "f.json:1:9: expected another key after ',', found '}' (a trailing comma)");
  EXPECT_EQ(jsonError("[1, 2,]"),
            "f.json:1:7: expected another value after ',', found ']' (a trailing comma)");
  EXPECT_EQ(jsonError("{\"a\": [1 2]}"),
            "f.json:1:10: expected ',' or ']' after an element of the array, found '2'");
  EXPECT_EQ(jsonError("{\"a\": 1 \"b\": 2}"),
            "f.json:1:9: expected ',' or '}' after the value of 'a', found '\"'");
  EXPECT_EQ(jsonError(""), "f.json:1:1: expected a JSON value, found the end of the file");
  EXPECT_EQ(jsonError("{\"a\": 1} x"),
            "f.json:1:10: expected the end of the file after the top-level value, found 'x'");
  EXPECT_EQ(jsonError("{\"a\": tru}"),
            "f.json:1:7: expected a JSON value (object, array, string, number, true, false "
            "or null), found 'tru'");
  EXPECT_EQ(jsonError("{\"a\": 01}"), "f.json:1:8: numbers may not have leading zeros");
  EXPECT_EQ(jsonError("{\"a\": 1.}"), "f.json:1:9: expected a digit after the decimal point, found '}'");
  EXPECT_EQ(jsonError("{\"a\": NaN}"), "f.json:1:7: NaN and Infinity are not JSON numbers");
  EXPECT_EQ(jsonError("{\"a\": -Infinity}"), "f.json:1:8: NaN and Infinity are not JSON numbers");
  EXPECT_EQ(jsonError("{\"a\": 1e999}"), "f.json:1:7: number out of range: 1e999");
  EXPECT_EQ(jsonError("{'a': 1}"), "f.json:1:2: keys are written in double quotes, found '''");
  EXPECT_EQ(jsonError("{\"a\": \"x}"), "f.json:1:7: unterminated string (no closing '\"')");
  EXPECT_EQ(jsonError("{\"a\": \"x\n\"}"),
            "f.json:1:9: line break inside a string (missing the closing '\"'?)");
  EXPECT_EQ(
      jsonError("{\"a\": \"\\q\"}"),
      "f.json:1:8: invalid escape '\\q' in a string (valid: \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX)");
  EXPECT_EQ(jsonError("[\"\xff\"]"), "f.json:1:3: invalid UTF-8 in a string");
  EXPECT_EQ(jsonError("{\"a\": 1,\n \"a\": 2}"), "f.json:2:2: duplicate key 'a' (first at line 1)");
  // Columns count characters, not bytes.
  EXPECT_EQ(jsonError("[\"\xC3\xA9\" x]"),
            "f.json:1:6: expected ',' or ']' after an element of the array, found 'x'");
  EXPECT_EQ(jsonError(std::string(300, '[')), "f.json:1:258: nesting deeper than 256 levels");
}

TEST(SceneJson, LineCommentsAreAcceptedBlockCommentsAreNot) {
  JsonSource src = parseJsonWithLines(
      "// a scene\n{ \"fov\": 40, // degrees\n  \"url\": \"http://x\" }\n// end", "f.json");
  EXPECT_EQ(src.value["fov"], 40);
  EXPECT_EQ(src.value["url"], "http://x");
  EXPECT_EQ(src.line("/url"), 3u);
  EXPECT_EQ(
      jsonError("{\n  /* no */ \"a\": 1}"),
      "f.json:2:3: block comments /* ... */ are not supported; use // comments, which run to the end of the "
      "line");
}

TEST(SceneJson, DidYouMeanHints) {
  std::vector<std::string> keys{"projection", "fov", "position", "target", "up", "fit_margin"};
  EXPECT_EQ(editDistance("fvo", "fov"), 1u);
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(closestMatch("fvo", keys), "fov");
  EXPECT_EQ(closestMatch("FOV", keys), "fov");
  EXPECT_EQ(closestMatch("fitMargin", keys), "fit_margin");
  EXPECT_EQ(closestMatch("postion", keys), "position");
  EXPECT_EQ(closestMatch("zoom", keys), "");
  EXPECT_EQ(closestMatch("proj", keys), "projection");  // a prefix
  EXPECT_EQ(closestMatch("po", keys), "");              // too short to be a prefix hint
  EXPECT_EQ(closestMatch("xyz", keys), "");
}

// ---- Scenes ----

TEST(SceneParse, EmptyObjectGivesTheDefaults) {
  SceneDesc s = parse("{}");
  SceneDesc d;
  EXPECT_EQ(s.sourceFile, "scene.json");
  EXPECT_EQ(s.mesh.file, "");
  EXPECT_EQ(s.mesh.field, "");
  EXPECT_TRUE(s.transferFunction.points.empty());
  EXPECT_EQ(s.transferFunction.colormap, "viridis");
  EXPECT_FALSE(s.transferFunction.range.has_value());
  EXPECT_TRUE(s.transferFunction.opacity.empty());
  EXPECT_EQ(s.transferFunction.opacityScale, 4.0f);
  EXPECT_EQ(s.transferFunction.colormapSamples, 16);
  EXPECT_TRUE(s.isosurfaces.empty());
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].kind, LightKind::Headlight);
  EXPECT_EQ(s.shading.ambient, 0.15f);
  EXPECT_EQ(s.shading.shininess, 40.0f);
  EXPECT_EQ(s.camera.projection, Projection::Perspective);
  EXPECT_EQ(s.camera.fov, 30.0);
  EXPECT_FALSE(s.camera.position.has_value());
  EXPECT_FALSE(s.camera.target.has_value());
  EXPECT_EQ(s.camera.up, glm::dvec3(0, 0, 1));
  EXPECT_EQ(s.camera.azimuth, 30.0);
  EXPECT_EQ(s.camera.elevation, 25.0);
  EXPECT_FALSE(s.camera.distance.has_value());
  EXPECT_EQ(s.camera.fitMargin, 1.05);
  EXPECT_FALSE(s.camera.orthoHeight.has_value());
  EXPECT_EQ(s.image.width, 512);
  EXPECT_EQ(s.image.height, 512);
  EXPECT_EQ(s.image.background, glm::vec4(1.0f));
  EXPECT_EQ(s.render.integrator, Integrator::Table);
  EXPECT_EQ(s.render.tableSize, 512);
  EXPECT_EQ(s.render.earlyTermination, 0.99f);
  EXPECT_TRUE(s.render.volume);
  EXPECT_EQ(s.render.tileSize, 8);
  EXPECT_EQ(s.render.maxSteps, 1 << 20);
  EXPECT_EQ(s.output.file, "");
  EXPECT_EQ(sceneToJson(s), sceneToJson(d));
}

TEST(SceneParse, FullScene) {
  SceneDesc s = parse(kFullScene);
  EXPECT_EQ(s.mesh.file, "/data/torus.vtu");
  EXPECT_EQ(s.mesh.field, "density");
  EXPECT_EQ(s.mesh.solution, "/data/torus.q");
  const TransferFunctionDesc& tf = s.transferFunction;
  ASSERT_EQ(tf.points.size(), 3u);
  EXPECT_EQ(tf.points[1].value, 0.5f);
  EXPECT_EQ(tf.points[1].color, glm::vec3(0, 1, 0));
  EXPECT_EQ(tf.points[1].attenuation, 2.5f);
  EXPECT_EQ(tf.colormap, "magma");
  ASSERT_TRUE(tf.range.has_value());
  EXPECT_EQ(*tf.range, glm::vec2(-1, 2));
  ASSERT_EQ(tf.opacity.size(), 2u);
  EXPECT_EQ(tf.opacity[1], glm::vec2(2, 6));
  EXPECT_EQ(tf.opacityScale, 2.5f);
  EXPECT_EQ(tf.colormapSamples, 32);
  ASSERT_EQ(s.isosurfaces.size(), 2u);
  EXPECT_EQ(s.isosurfaces[0].value, 0.25f);
  EXPECT_EQ(s.isosurfaces[0].color, glm::vec3(1, 0.5f, 0));
  EXPECT_EQ(s.isosurfaces[0].opacity, 0.5f);
  EXPECT_EQ(s.isosurfaces[1].value, 0.75f);
  EXPECT_EQ(s.isosurfaces[1].color, IsosurfaceDesc{}.color);  // defaults per element
  EXPECT_EQ(s.isosurfaces[1].opacity, 1.0f);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].kind, LightKind::Directional);
  EXPECT_EQ(s.lights[0].direction, glm::dvec3(1, -1, -1));
  EXPECT_EQ(s.lights[0].color, glm::vec3(1, 0.9f, 0.8f));
  EXPECT_EQ(s.lights[0].intensity, 0.7f);
  EXPECT_EQ(s.lights[1].kind, LightKind::Point);
  EXPECT_EQ(s.lights[1].position, glm::dvec3(2, 3, 4));
  EXPECT_EQ(s.lights[1].intensity, 2.0f);
  EXPECT_EQ(s.shading.ambient, 0.1f);
  EXPECT_EQ(s.shading.diffuse, 0.6f);
  EXPECT_EQ(s.shading.specular, 0.5f);
  EXPECT_EQ(s.shading.shininess, 80.0f);
  EXPECT_EQ(s.camera.projection, Projection::Orthographic);
  EXPECT_EQ(s.camera.fov, 45.0);
  EXPECT_FALSE(s.camera.position.has_value());
  EXPECT_EQ(s.camera.target, glm::dvec3(0.5));
  EXPECT_EQ(s.camera.up, glm::dvec3(0, 1, 0));
  EXPECT_EQ(s.camera.azimuth, -60.0);
  EXPECT_EQ(s.camera.elevation, 10.0);
  EXPECT_EQ(s.camera.distance, 3.5);
  EXPECT_EQ(s.camera.fitMargin, 1.2);
  EXPECT_EQ(s.camera.orthoHeight, 2.0);
  EXPECT_EQ(s.image.width, 800);
  EXPECT_EQ(s.image.height, 600);
  EXPECT_EQ(s.image.background, glm::vec4(0.0f));
  EXPECT_EQ(s.render.integrator, Integrator::Exact);
  EXPECT_EQ(s.render.tableSize, 256);
  EXPECT_EQ(s.render.earlyTermination, 0.95f);
  EXPECT_FALSE(s.render.volume);
  EXPECT_EQ(s.render.tileSize, 32);
  EXPECT_EQ(s.render.maxSteps, 5000);
  EXPECT_EQ(s.output.file, "/out/fig.png");
}

TEST(SceneParse, NullMeansAutomaticAndIntegralNumbersAreIntegers) {
  SceneDesc s = parse(R"({"camera": {"position": null, "distance": null, "ortho_height": null},
                          "transfer_function": {"range": null}, "image": {"width": 640.0}})");
  EXPECT_FALSE(s.camera.position.has_value());
  EXPECT_FALSE(s.camera.distance.has_value());
  EXPECT_FALSE(s.transferFunction.range.has_value());
  EXPECT_EQ(s.image.width, 640);
  EXPECT_TRUE(parse(R"({"lights": []})").lights.empty());
}

TEST(SceneParse, RelativePathsAreResolvedAgainstTheSceneFolder) {
  std::string dir = test::tempDir("scene_paths");
  std::filesystem::create_directories(dir + "/scenes");
  {
    std::ofstream out(dir + "/scenes/torus.json");
    out << R"({"mesh": {"file": "../meshes/torus.vtu", "solution": "/abs/q.q"}, "output": {"file": "fig.png"}})";
  }
  SceneDesc s = parseSceneFile(dir + "/scenes/torus.json");
  EXPECT_EQ(s.sourceFile, dir + "/scenes/torus.json");
  EXPECT_EQ(s.mesh.file, dir + "/meshes/torus.vtu");
  EXPECT_EQ(s.mesh.solution, "/abs/q.q");
  EXPECT_EQ(s.output.file, dir + "/scenes/fig.png");
  // A path given with --set is relative to the working directory, as on any command line.
  SceneDesc o = parseSceneFile(dir + "/scenes/torus.json", {"mesh.file=other.vtu"});
  EXPECT_EQ(o.mesh.file, "other.vtu");
  // A scene given as text without a folder keeps its paths as they are.
  EXPECT_EQ(parse(R"({"mesh": {"file": "a/b.vtu"}})").mesh.file, "a/b.vtu");
  // A missing scene file is an InputError naming it.
  EXPECT_NE(inputError([&] { parseSceneFile(dir + "/missing.json"); }).find("missing.json"),
            std::string::npos);
}

// ---- Errors ----

TEST(SceneErrors, UnknownKeyWithDidYouMean) {
  EXPECT_EQ(sceneError("{\n  \"camera\": {\n    \"fvo\": 40\n  }\n}"),
            "scene.json:3: unknown key 'fvo' in camera; did you mean 'fov'?");
  EXPECT_EQ(sceneError("{\n  \"camra\": {}\n}"),
            "scene.json:2: unknown key 'camra' in the scene; did you mean 'camera'?");
  EXPECT_EQ(sceneError("{\"isosurfaces\": [\n  {\"value\": 1},\n  {\"vale\": 2}\n]}"),
            "scene.json:3: unknown key 'vale' in isosurfaces.1; did you mean 'value'?");
  EXPECT_EQ(sceneError("{\"render\": {\"tableSize\": 64}}"),
            "scene.json:1: unknown key 'tableSize' in render; did you mean 'table_size'?");
  // The first unknown key in the file is the one reported.
  EXPECT_EQ(sceneError("{\"image\": {\n \"widht\": 1,\n \"hieght\": 2}}"),
            "scene.json:2: unknown key 'widht' in image; did you mean 'width'?");
}

TEST(SceneErrors, UnknownKeyWithoutCloseMatchListsTheValidKeys) {
  EXPECT_EQ(sceneError("{\"camera\": {\"zoom\": 2}}"),
            "scene.json:1: unknown key 'zoom' in camera; valid keys: projection, fov, position, target, up, "
            "azimuth, "
            "elevation, distance, fit_margin, ortho_height");
  EXPECT_EQ(sceneError("{\"pel\": {}}"),
            "scene.json:1: unknown key 'pel' in the scene; valid keys: mesh, transfer_function, isosurfaces, "
            "lights, "
            "shading, camera, image, render, output");
}

TEST(SceneErrors, WrongTypes) {
  EXPECT_EQ(sceneError("{\n\"camera\": {\n  \"fov\": \"wide\"}}"),
            "scene.json:3: expected a number for camera.fov, found a string");
  EXPECT_EQ(sceneError("{\"camera\": {\"fov\": null}}"),
            "scene.json:1: expected a number for camera.fov, found null");
  EXPECT_EQ(sceneError("{\"image\": {\"width\": 512.5}}"),
            "scene.json:1: expected an integer for image.width, found 512.5");
  EXPECT_EQ(sceneError("{\"render\": {\"volume\": \"yes\"}}"),
            "scene.json:1: expected true or false for render.volume, found a string");
  EXPECT_EQ(sceneError("{\"camera\": {\"position\": [1, 2]}}"),
            "scene.json:1: expected an array of 3 numbers for camera.position, found 2 elements");
  EXPECT_EQ(sceneError("{\"camera\": {\"position\": [1, \"2\", 3]}}"),
            "scene.json:1: expected a number for camera.position.1, found a string");
  EXPECT_EQ(sceneError("{\"camera\": 5}"), "scene.json:1: expected an object for camera, found a number");
  EXPECT_EQ(sceneError("{\"isosurfaces\": {\"value\": 1}}"),
            "scene.json:1: expected an array for isosurfaces, found an object");
  EXPECT_EQ(sceneError("{\"isosurfaces\": [0.5]}"),
            "scene.json:1: expected an object for isosurfaces.0, found a number");
  EXPECT_EQ(sceneError("{\"mesh\": {\"file\": 3}}"),
            "scene.json:1: expected a string for mesh.file, found a number");
  EXPECT_EQ(sceneError("{\"transfer_function\": {\"points\": [\n [0, 1, 1, 1]]}}"),
            "scene.json:2: expected [value, r, g, b, attenuation] for transfer_function.points.0, found 4 "
            "elements");
  EXPECT_EQ(sceneError("[]"),
            "scene.json:1: expected an object { ... } at the top of the scene, found an array");
  EXPECT_EQ(sceneError("{\"image\": {\"width\": 1e20}}"),
            "scene.json:1: image.width is out of the range of an integer, found 1e+20");
  EXPECT_EQ(sceneError("{\"shading\": {\"ambient\": 1e300}}"),
            "scene.json:1: shading.ambient is too large for a float, found 1e+300");
}

TEST(SceneErrors, UnknownNamesOfChoices) {
  EXPECT_EQ(sceneError("{\"camera\": {\"projection\": \"persp\"}}"),
            "scene.json:1: unknown value 'persp' for camera.projection; did you mean 'perspective'?");
  EXPECT_EQ(
      sceneError("{\"lights\": [{\"type\": \"spot\"}]}"),
      "scene.json:1: unknown value 'spot' for lights.0.type; expected one of: headlight, directional, point");
  EXPECT_EQ(sceneError("{\"render\": {\"integrator\": 1}}"),
            "scene.json:1: expected a string (one of: table, exact) for render.integrator, found a number");
}

TEST(SceneErrors, ValuesOutOfRange) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"{\"image\": {\"width\": 0}}", "image.width must be in [1, 16384], found 0"},
      {"{\"image\": {\"height\": 16385}}", "image.height must be in [1, 16384], found 16385"},
      {"{\"image\": {\"background\": [0, 0, 0, 2]}}", "image.background.3 must be in [0, 1], found 2"},
      {"{\"camera\": {\"fov\": 180}}", "camera.fov must be in (0, 180), found 180"},
      {"{\"camera\": {\"fov\": 0}}", "camera.fov must be in (0, 180), found 0"},
      {"{\"camera\": {\"elevation\": 91}}", "camera.elevation must be in [-90, 90], found 91"},
      {"{\"camera\": {\"distance\": 0}}", "camera.distance must be > 0, found 0"},
      {"{\"camera\": {\"fit_margin\": -1}}", "camera.fit_margin must be > 0, found -1"},
      {"{\"camera\": {\"ortho_height\": 0}}", "camera.ortho_height must be > 0, found 0"},
      {"{\"camera\": {\"up\": [0, 0, 0]}}", "camera.up must not be the zero vector"},
      {"{\"render\": {\"early_termination\": 0}}", "render.early_termination must be in (0, 1], found 0"},
      {"{\"render\": {\"early_termination\": 1.01}}",
       "render.early_termination must be in (0, 1], found 1.01"},
      {"{\"render\": {\"table_size\": 8}}", "render.table_size must be in [16, 4096], found 8"},
      {"{\"render\": {\"table_size\": 8192}}", "render.table_size must be in [16, 4096], found 8192"},
      {"{\"render\": {\"tile_size\": 0}}", "render.tile_size must be in [1, 1024], found 0"},
      {"{\"render\": {\"max_steps\": 0}}", "render.max_steps must be in [1, 2147483647], found 0"},
      {"{\"render\": {\"packet_width\": 12}}",
       "render.packet_width must be 0 (the widest the CPU has), 8 or 16, found 12"},
      {"{\"isosurfaces\": [{\"opacity\": -0.5}]}", "isosurfaces.0.opacity must be in [0, 1], found -0.5"},
      {"{\"isosurfaces\": [{\"color\": [0, 1.5, 0]}]}", "isosurfaces.0.color.1 must be in [0, 1], found 1.5"},
      {"{\"lights\": [{\"intensity\": -1}]}", "lights.0.intensity must be >= 0, found -1"},
      {"{\"lights\": [{\"direction\": [0, 0, 0]}]}", "lights.0.direction must not be the zero vector"},
      {"{\"shading\": {\"specular\": -0.1}}", "shading.specular must be >= 0, found -0.1"},
      {"{\"transfer_function\": {\"points\": [[0, 0, 0, 2, 1]]}}",
       "transfer_function.points.0.3 must be in [0, 1], found 2"},
      {"{\"transfer_function\": {\"points\": [[0, 0, 0, 0, -1]]}}",
       "transfer_function.points.0.4 must be >= 0, found -1"},
      {"{\"transfer_function\": {\"points\": [[1, 0, 0, 0, 1], [0, 0, 0, 0, 1], [1, 1, 1, 1, 1]]}}",
       "transfer_function.points.2 has the same value (1) as transfer_function.points.0; control point "
       "values must "
       "differ"},
      {"{\"transfer_function\": {\"opacity\": [[0, -1]]}}",
       "transfer_function.opacity.0.1 must be >= 0, found -1"},
      {"{\"transfer_function\": {\"opacity\": [[0.5, 1], [0.5, 2]]}}",
       "transfer_function.opacity.1 has the same value (0.5) as transfer_function.opacity.0; control point "
       "values "
       "must differ"},
      {"{\"transfer_function\": {\"range\": [1, 0]}}",
       "transfer_function.range must be [lo, hi] with lo < hi, found [1, 0]"},
      {"{\"transfer_function\": {\"opacity_scale\": -2}}",
       "transfer_function.opacity_scale must be >= 0, found -2"},
      {"{\"transfer_function\": {\"samples\": 1}}",
       "transfer_function.samples must be in [2, 4096], found 1"},
  };
  for (const Case& c : cases)
    EXPECT_EQ(sceneError(c.text), std::string("scene.json:1: ") + c.message) << c.text;
  // The line is that of the offending value.
  EXPECT_EQ(sceneError("{\n\"image\": {\n\"width\": 64,\n\"background\": [0, 0, 0,\n  -1]}}"),
            "scene.json:5: image.background.3 must be in [0, 1], found -1");
  // The edges of the ranges are accepted.
  SceneDesc s = parse(R"({"image": {"width": 1, "height": 16384}, "render": {"early_termination": 1,
                          "table_size": 16}, "camera": {"elevation": -90}})");
  EXPECT_EQ(s.image.height, 16384);
  EXPECT_EQ(s.render.earlyTermination, 1.0f);
}

TEST(SceneErrors, ConflictingCameraKeys) {
  EXPECT_EQ(sceneError("{\"camera\": {\n\"position\": [1, 2, 3],\n\"target\": [1, 2, 3]}}"),
            "scene.json:2: camera.position is the same point as camera.target");
  EXPECT_EQ(
      sceneError("{\"camera\": {\"position\": [1, 2, 3],\n\"distance\": 4}}"),
      "scene.json:2: camera.distance places an orbit camera and cannot be combined with camera.position; "
      "remove one");
}

TEST(SceneErrors, SyntaxErrorsNameTheSceneFile) {
  EXPECT_EQ(sceneError("{\n  \"camera\": {\"fov\": 40,}\n}"),
            "scene.json:2:24: expected another key after ',', found '}' (a trailing comma)");
  EXPECT_EQ(inputError([] { parseSceneText("{", ""); }),
            "<scene>:1:2: expected a key in double quotes, found the end of the file");
}

TEST(SceneErrors, UnknownColourMap) {
  std::string e = sceneError("{\"transfer_function\": {\"colormap\": \"viridiss\"}}");
  EXPECT_EQ(
      e,
      "scene.json:1: unknown colour map 'viridiss' for transfer_function.colormap; did you mean 'viridis'?");
}

// ---- Overrides ----

TEST(SceneOverrides, Scalars) {
  EXPECT_EQ(parse(R"({"camera": {"fov": 40}})", {"camera.fov=50"}).camera.fov, 50.0);
  // Sections missing from the file are created.
  EXPECT_EQ(parse("{}", {"camera.fov=20"}).camera.fov, 20.0);
  EXPECT_EQ(parse("{}", {"image.width=64", "image.height=32"}).image.height, 32);
  // Applied in order: the last one wins.
  EXPECT_EQ(parse("{}", {"camera.fov=50", "camera.fov=60"}).camera.fov, 60.0);
  EXPECT_FALSE(parse("{}", {"render.volume=false"}).render.volume);
  // A value that is not JSON is a bare string.
  EXPECT_EQ(parse("{}", {"camera.projection=orthographic"}).camera.projection, Projection::Orthographic);
  EXPECT_EQ(parse("{}", {"mesh.field=temperature"}).mesh.field, "temperature");
  EXPECT_EQ(parse("{}", {"mesh.field=\"42\""}).mesh.field, "42");
  EXPECT_EQ(parse("{}", {"output.file=a=b.png"}).output.file, "a=b.png");
  // null goes back to automatic.
  EXPECT_FALSE(parse(R"({"camera": {"distance": 3}})", {"camera.distance=null"}).camera.distance.has_value());
}

TEST(SceneOverrides, ArraysAndObjects) {
  SceneDesc s = parse(R"({"camera": {"target": [0, 0, 0]}})",
                      {"image.background=[0,0,0,1]", "camera.position=[1, 2, 3]", "camera.target.2=7"});
  EXPECT_EQ(s.image.background, glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(s.camera.position, glm::dvec3(1, 2, 3));
  EXPECT_EQ(s.camera.target, glm::dvec3(0, 0, 7));
}

TEST(SceneOverrides, ElementsOfArrays) {
  SceneDesc s = parse(R"({"image": {"background": [1, 1, 1, 1]}})", {"image.background.3=0.5"});
  EXPECT_EQ(s.image.background, glm::vec4(1, 1, 1, 0.5f));
  SceneDesc m = parse("{}", {"mesh={\"file\": \"/m.vtu\", \"field\": \"rho\"}"});
  EXPECT_EQ(m.mesh.file, "/m.vtu");
  EXPECT_EQ(m.mesh.field, "rho");
}

TEST(SceneOverrides, AppendAnIsosurface) {
  const char* file = R"({"isosurfaces": [{"value": 0.25, "color": [1, 0, 0]}]})";
  SceneDesc s =
      parse(file, {"isosurfaces.1.value=0.75", "isosurfaces.1.opacity=0.5", "isosurfaces.0.value=0.3"});
  ASSERT_EQ(s.isosurfaces.size(), 2u);
  EXPECT_EQ(s.isosurfaces[0].value, 0.3f);
  EXPECT_EQ(s.isosurfaces[0].color, glm::vec3(1, 0, 0));
  EXPECT_EQ(s.isosurfaces[1].value, 0.75f);
  EXPECT_EQ(s.isosurfaces[1].opacity, 0.5f);
  EXPECT_EQ(s.isosurfaces[1].color, IsosurfaceDesc{}.color);
  // Without isosurfaces in the file, index 0 appends the first one.
  SceneDesc t = parse("{}", {"isosurfaces.0.value=0.5"});
  ASSERT_EQ(t.isosurfaces.size(), 1u);
  EXPECT_EQ(t.isosurfaces[0].value, 0.5f);
  // A whole element as JSON.
  SceneDesc u = parse(file, {"isosurfaces.1={\"value\": 0.9}"});
  ASSERT_EQ(u.isosurfaces.size(), 2u);
  EXPECT_EQ(u.isosurfaces[1].value, 0.9f);
  // Missing arrays start from their defaults: lights.1 is a light after the default headlight.
  SceneDesc l = parse("{}", {"lights.1.type=point", "lights.1.position=[1,1,1]", "lights.0.intensity=0.5"});
  ASSERT_EQ(l.lights.size(), 2u);
  EXPECT_EQ(l.lights[0].kind, LightKind::Headlight);
  EXPECT_EQ(l.lights[0].intensity, 0.5f);
  EXPECT_EQ(l.lights[1].kind, LightKind::Point);
  EXPECT_EQ(l.lights[1].position, glm::dvec3(1));
  // Points of the transfer function: append one.
  SceneDesc p = parse(R"({"transfer_function": {"points": [[0, 0, 0, 0, 0]]}})",
                      {"transfer_function.points.1=[1, 1, 1, 1, 5]"});
  ASSERT_EQ(p.transferFunction.points.size(), 2u);
  EXPECT_EQ(p.transferFunction.points[1].attenuation, 5.0f);
}

TEST(SceneOverrides, UnknownKeysNameTheOverride) {
  EXPECT_EQ(sceneError("{}", {"camera.fvo=40"}),
            "--set camera.fvo=40: unknown key 'fvo' in camera; did you mean 'fov'?");
  EXPECT_EQ(sceneError(R"({"camera": {"fov": 30}})", {"camera.fvo=40"}),
            "--set camera.fvo=40: unknown key 'fvo' in camera; did you mean 'fov'?");
  EXPECT_EQ(sceneError("{}", {"camra.fov=40"}),
            "--set camra.fov=40: unknown key 'camra' in the scene; did you mean 'camera'?");
  EXPECT_EQ(sceneError("{}", {"isosurfaces.0.vaule=1"}),
            "--set isosurfaces.0.vaule=1: unknown key 'vaule' in isosurfaces.0; did you mean 'value'?");
}

TEST(SceneOverrides, BadOverrides) {
  EXPECT_EQ(sceneError("{}", {"camera.fov=wide"}),
            "--set camera.fov=wide: expected a number for camera.fov, found a string");
  EXPECT_EQ(sceneError("{}", {"camera.fov=200"}),
            "--set camera.fov=200: camera.fov must be in (0, 180), found 200");
  EXPECT_EQ(sceneError("{}", {"camerafov"}), "--set camerafov: expected KEY=VALUE, e.g. camera.fov=40");
  EXPECT_EQ(sceneError("{}", {"=3"}), "--set =3: expected KEY=VALUE, e.g. camera.fov=40");
  EXPECT_EQ(sceneError("{}", {"camera..fov=1"}), "--set camera..fov=1: empty part in the key 'camera..fov'");
  EXPECT_EQ(sceneError("{}", {"camera.fov.x=1"}),
            "--set camera.fov.x=1: camera.fov is a number, which has no member 'x'");
  EXPECT_EQ(sceneError("{}", {"camera.target.2=7"}),
            "--set camera.target.2=7: camera.target is null, which has no member '2'");
  EXPECT_EQ(
      sceneError(R"({"isosurfaces": [{"value": 1}]})", {"isosurfaces.5.value=1"}),
      "--set isosurfaces.5.value=1: index 5 is past the end of isosurfaces, which has 1 element (index 1 "
      "appends one)");
  EXPECT_EQ(
      sceneError("{}", {"isosurfaces.first.value=1"}),
      "--set isosurfaces.first.value=1: isosurfaces is an array: expected an element index, found 'first'");
  EXPECT_EQ(sceneError("{}", {"camera.position=[1,2"}),
            "--set camera.position=[1,2: the value is not valid JSON (value:1:5: expected ',' or ']' after "
            "an element "
            "of the array, found the end of the file)");
  EXPECT_EQ(
      sceneError("{}", {"isosurfaces.0.color=[1, 0]"}),
      "--set isosurfaces.0.color=[1, 0]: expected an array of 3 numbers for isosurfaces.0.color, found 2 "
      "elements");
  // An error in the file is still reported at its line when overrides are given.
  EXPECT_EQ(sceneError("{\n\"image\": {\"width\": 0}}", {"camera.fov=40"}),
            "scene.json:2: image.width must be in [1, 16384], found 0");
  // ... and an override that replaces the bad value fixes it.
  EXPECT_EQ(parse("{\n\"image\": {\"width\": 0}}", {"image.width=8"}).image.width, 8);
}

// ---- Writing ----

void expectRoundTrip(const SceneDesc& s) {
  std::string text = sceneToJson(s);
  SceneDesc back = parseSceneText(text, "metadata.json");
  EXPECT_EQ(sceneToJson(back), text);
}

TEST(SceneRoundTrip, DefaultsAndFullScene) {
  expectRoundTrip(SceneDesc{});
  SceneDesc full = parse(kFullScene);
  expectRoundTrip(full);
  SceneDesc back = parseSceneText(sceneToJson(full), "metadata.json");
  EXPECT_EQ(back.shading.diffuse, full.shading.diffuse);
  EXPECT_EQ(back.lights[0].color, full.lights[0].color);
  EXPECT_EQ(back.transferFunction.points[2].attenuation, 8.0f);
  EXPECT_EQ(back.camera.target, full.camera.target);
  EXPECT_EQ(back.camera.orthoHeight, 2.0);
  // Every value is written, defaults and automatic (null) ones included.
  nlohmann::json j = nlohmann::json::parse(sceneToJson(SceneDesc{}));
  EXPECT_EQ(j["camera"]["fov"], 30.0);
  EXPECT_TRUE(j["camera"]["position"].is_null());
  EXPECT_EQ(j["lights"][0]["type"], "headlight");
  EXPECT_EQ(j["render"]["max_steps"], 1 << 20);
  EXPECT_EQ(j["shading"]["ambient"].get<double>(), 0.15);  // floats written as their shortest decimal
}

TEST(SceneRoundTrip, ExactFloatsAndDoubles) {
  SceneDesc s;
  s.mesh.file = "/data/m\xC3\xA9sh \"q\".vtu";
  s.transferFunction.points = {{-1e-7f, {0.1f, 0.2f, 0.3f}, 3.4e38f},
                               {std::nextafter(1.0f, 2.0f), {1.0f / 3.0f, 0.0f, 1.0f}, 1e-30f}};
  s.transferFunction.range = glm::vec2(-0.1f, 7.25f);
  s.transferFunction.opacity = {{0.0f, 0.0f}, {0.7f, 12.5f}};
  s.isosurfaces = {IsosurfaceDesc{0.1f, {0.3f, 0.6f, 0.9f}, 0.33f, {}}};
  s.camera.position = glm::dvec3(0.1, 1.0 / 3.0, -1e-300);
  s.camera.fov = 33.333333333333336;
  s.camera.orthoHeight = 1e10;
  s.image.width = 17;
  s.render.integrator = Integrator::Exact;
  SceneDesc back = parseSceneText(sceneToJson(s), "metadata.json");
  ASSERT_EQ(back.transferFunction.points.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.transferFunction.points[i].value, s.transferFunction.points[i].value);
    EXPECT_EQ(back.transferFunction.points[i].color, s.transferFunction.points[i].color);
    EXPECT_EQ(back.transferFunction.points[i].attenuation, s.transferFunction.points[i].attenuation);
  }
  EXPECT_EQ(back.mesh.file, s.mesh.file);
  EXPECT_EQ(back.transferFunction.range, s.transferFunction.range);
  EXPECT_EQ(back.transferFunction.opacity, s.transferFunction.opacity);
  EXPECT_EQ(back.isosurfaces[0].color, s.isosurfaces[0].color);
  EXPECT_EQ(back.isosurfaces[0].opacity, s.isosurfaces[0].opacity);
  EXPECT_EQ(back.camera.position, s.camera.position);
  EXPECT_EQ(back.camera.fov, s.camera.fov);
  EXPECT_EQ(back.camera.orthoHeight, s.camera.orthoHeight);
  EXPECT_EQ(back.render.integrator, Integrator::Exact);
  expectRoundTrip(s);
}

// Every key that sceneToJson writes is documented in docs/scene.md: a section as a heading
// "### camera", a key as `camera.fov` or, in elements of arrays, `isosurfaces[].value`.
void collectKeys(const nlohmann::json& j, const std::string& path, std::vector<std::string>& keys) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      std::string key = path.empty() ? it.key() : path + "." + it.key();
      keys.push_back(key);
      collectKeys(*it, key, keys);
    }
  } else if (j.is_array() && !j.empty() && j[0].is_object()) {
    collectKeys(j[0], path + "[]", keys);
  }
}

TEST(SceneDocs, EveryKeyIsDocumented) {
  std::string doc = readFileBytes(test::sourceDir() + "/docs/scene.md");
  SceneDesc s;
  s.isosurfaces.emplace_back();
  std::vector<std::string> keys;
  collectKeys(nlohmann::json::parse(sceneToJson(s)), "", keys);
  EXPECT_GT(keys.size(), 40u);
  for (const std::string& key : keys) {
    // Sections are headings, keys rows of their tables.
    bool section = key.find_first_of(".[") == std::string::npos;
    std::string entry = section ? "\n### " + key + "\n" : "`" + key + "`";
    EXPECT_NE(doc.find(entry), std::string::npos) << key << " is not documented in docs/scene.md";
  }
}

}  // namespace
}  // namespace photic
