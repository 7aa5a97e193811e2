// photic extract MESH --field F --iso V: the isosurface by marching tetrahedra (PLY/OBJ), its
// object-space photic extremum lines (OBJ lines, SVG) and their line image through the
// scene's camera, hidden parts removed.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/scene_setup.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/scene.h"
#include "core/scene_camera.h"
#include "core/timer.h"
#include "mesh/io/surface_write.h"
#include "mesh/load.h"
#include "mesh/marching_tets.h"
#include "mesh/surface_pel.h"
#include "mesh/surface_stats.h"
#include "render/image_output.h"
#include "render/line_raster.h"

namespace photic::cli {

namespace {

struct ExtractArgs {
  std::string mesh, scene, field, normals = "gradient", surface, lines, svg, lineImage, size;
  std::vector<std::string> sets;
  std::optional<double> iso;
  double minGradient = 0, minStrength = 0.1, depthTolerance = 1.0, lineWidth = 1.0;
  bool ascii = false, showHidden = false, json = false, quiet = false;
};

// Fails early (before any work) on an output that cannot be written: wrong extension or a
// missing folder. The write itself is atomic.
void checkOutput(const std::string& path, const std::vector<std::string>& extensions, const char* option) {
  if (path.empty()) return;
  const std::string ext = lowerExtension(path);
  bool ok = false;
  std::string list;
  for (const std::string& e : extensions) {
    ok = ok || ext == e;
    list += (list.empty() ? "" : ", ") + e;
  }
  if (!ok) throw InputError(path + ": " + option + " expects " + list);
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    throw InputError(path + ": cannot write: folder '" + parent.string() + "' does not exist");
}

void runExtract(const ExtractArgs& args) {
  Timer total;
  checkOutput(args.surface, {".ply", ".obj"}, "-o");
  checkOutput(args.lines, {".obj"}, "--lines");
  checkOutput(args.svg, {".svg"}, "--svg");
  checkOutput(args.lineImage, {".png", ".exr", ".tif", ".tiff"}, "--line-image");
  if (args.normals != "gradient" && args.normals != "mesh")
    throw InputError("--normals: expected gradient or mesh, found '" + args.normals + "'");
  if (args.mesh.empty() && args.scene.empty()) throw InputError("give a MESH or --scene SCENE");

  std::vector<std::string> overrides = args.sets;
  appendSizeOverrides(args.size, overrides);
  // Without a scene: the defaults of docs/scene.md (a fitted orbit camera, 512x512).
  SceneDesc scene = args.scene.empty() ? parseSceneText("{}", "(defaults)", overrides)
                                       : parseSceneFile(args.scene, overrides);
  TetMesh mesh = args.mesh.empty() ? loadMesh(scene.mesh) : loadMesh(args.mesh);
  const int field = mesh.fieldIndex(args.field.empty() && args.mesh.empty() ? scene.mesh.field : args.field);
  const Field& f = mesh.fields[size_t(field)];
  float iso = 0;
  if (args.iso) iso = float(*args.iso);
  else if (!args.scene.empty() && !scene.isosurfaces.empty()) iso = scene.isosurfaces[0].value;
  else throw InputError("no isovalue: give --iso V (or a scene with an isosurface)");
  // An isovalue outside the field's range has an empty isosurface: refused, not silently empty.
  if (!(iso >= f.minValue && iso <= f.maxValue)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "--iso %g is outside the range [%g, %g] of field '%s'", double(iso),
                  double(f.minValue), double(f.maxValue), f.name.c_str());
    throw InputError(mesh.source + ": " + buf);
  }

  FieldGradients gradients = computeGradients(mesh, field);
  IsoStats isoStats;
  Timer stage;
  TriangleMesh surface = marchingTets(mesh, field, gradients, iso,
                                      args.normals == "mesh" ? NormalSource::Mesh : NormalSource::Gradient, &isoStats);
  const double isoSeconds = stage.seconds();
  const SurfaceStats st = surfaceStats(surface);
  if (!args.surface.empty()) writeSurface(args.surface, surface, args.ascii);

  SurfacePels pels;
  size_t linePixels = 0;
  double pelSeconds = 0;
  const bool wantLines = !args.lines.empty() || !args.svg.empty() || !args.lineImage.empty();
  if (wantLines) {
    const Camera camera = makeCamera(scene.camera, scene.image, mesh.dataMin, mesh.dataMax,
                                     mesh.normalization.center, mesh.normalization.scale);
    stage.reset();
    const TriangleMesh unit = toUnitCube(surface, mesh.normalization);
    SurfacePelOptions options;
    options.light = camera.eye();
    options.minGradient = args.minGradient;
    options.minStrength = args.minStrength;
    pels = surfacePels(unit, options);
    pelSeconds = stage.seconds();
    if (!args.lines.empty()) {
      char comment[300];
      std::snprintf(comment, sizeof comment,
                    "photic extract: object-space PELs of %s, field '%s', iso %g (data coordinates)\n"
                    "light at the camera's eye; --pel-min-gradient %g --pel-min-strength %g",
                    mesh.source.c_str(), f.name.c_str(), double(iso), args.minGradient, args.minStrength);
      writeFileAtomic(args.lines, polylinesToObj(toData(pels.lines, mesh.normalization), comment));
    }
    if (!args.svg.empty() || !args.lineImage.empty()) {
      std::unique_ptr<SurfaceOcclusion> occlusion;
      if (!args.showHidden) occlusion = std::make_unique<SurfaceOcclusion>(unit);
      LineDrawOptions draw;
      draw.depthTolerance = args.depthTolerance;
      draw.width = args.lineWidth;
      if (!args.svg.empty()) writeFileAtomic(args.svg, linesToSvg(pels.lines, camera, occlusion.get(), draw));
      if (!args.lineImage.empty()) {
        const std::vector<uint8_t> mask = rasterizeLines(pels.lines, camera, occlusion.get(), draw);
        std::vector<glm::vec4> px(mask.size());
        ImageLayer layer{"pel.mask", std::vector<float>(mask.size())};
        for (size_t i = 0; i < mask.size(); ++i) {
          px[i] = mask[i] ? glm::vec4(0, 0, 0, 1) : glm::vec4(1, 1, 1, 1);
          layer.values[i] = mask[i];
          linePixels += mask[i];
        }
        ImageMetadata meta;
        meta.sceneJson = sceneToJson(scene);
        meta.extra = {{"photic:extract", "object-space PELs of iso " + std::to_string(iso)}};
        writeFrame(args.lineImage, colorFrame(camera.width(), camera.height(), std::move(px)), meta, {layer});
      }
    }
  }

  if (args.json) {
    nlohmann::json j = {{"mesh", mesh.source},
                        {"field", f.name},
                        {"iso", iso},
                        {"vertices", st.vertices},
                        {"triangles", st.triangles},
                        {"closed_manifold", st.closedManifold()},
                        {"boundary_edges", st.boundaryEdges},
                        {"nonmanifold_edges", st.nonManifoldEdges},
                        {"euler", st.euler()},
                        {"area", st.area},
                        {"volume", st.signedVolume},
                        {"crossed_tets", isoStats.crossedTets},
                        {"degenerate_triangles", isoStats.degenerateTriangles},
                        {"cancelled_pairs", isoStats.cancelledPairs},
                        {"vertices_at_iso", isoStats.verticesAtIso},
                        {"pel_segments", pels.segments},
                        {"pel_lines", pels.lines.size()},
                        {"pel_dropped_lines", pels.droppedLines},
                        {"line_pixels", linePixels},
                        {"times", {{"marching_tets", isoSeconds}, {"pels", pelSeconds}, {"total", total.seconds()}}}};
    std::printf("%s\n", j.dump().c_str());
  } else if (!args.quiet) {
    std::printf("isosurface %g of '%s': %llu vertices, %llu triangles (%llu crossed tets, %llu degenerate dropped)\n",
                double(iso), f.name.c_str(), (unsigned long long)st.vertices, (unsigned long long)st.triangles,
                (unsigned long long)isoStats.crossedTets, (unsigned long long)isoStats.degenerateTriangles);
    std::printf("topology   %s, Euler characteristic %lld; area %.6g, enclosed volume %.6g (data units)\n",
                st.closedManifold() ? "closed manifold"
                                    : (st.nonManifoldEdges ? "non-manifold" : "open (ends at the mesh boundary)"),
                (long long)st.euler(), st.area, st.signedVolume);
    if (wantLines)
      std::printf("PELs       %zu segments, %zu polylines (%zu below --pel-min-strength)%s\n", pels.segments,
                  pels.lines.size(), pels.droppedLines,
                  args.lineImage.empty() ? "" : (", " + std::to_string(linePixels) + " line pixels").c_str());
    std::printf("time       %.2f s (marching tets %.3f s, PELs %.3f s)\n", total.seconds(), isoSeconds, pelSeconds);
  }
}

}  // namespace

void addExtractCommand(CLI::App& app) {
  auto args = std::make_shared<ExtractArgs>();
  CLI::App* cmd = app.add_subcommand(
      "extract", "Isosurface by marching tetrahedra, its object-space PELs (OBJ, SVG) and their line image");
  cmd->add_option("mesh", args->mesh, "Mesh file (default: the mesh of --scene)");
  cmd->add_option("--scene", args->scene, "Scene file: mesh, field, isovalue (its first isosurface) and camera");
  cmd->add_option("--set", args->sets, "Override a scene key, as in photic render (repeatable)");
  cmd->add_option("--field", args->field, "Field name (default: the scene's, else the first)");
  cmd->add_option("--iso", args->iso, "Isovalue (default: the scene's first isosurface)");
  cmd->add_option("-o,--output", args->surface, "Write the isosurface: .ply (binary; --ascii) or .obj");
  cmd->add_option("--normals", args->normals, "Vertex normals: gradient (Green-Gauss, default) or mesh");
  cmd->add_flag("--ascii", args->ascii, "ASCII PLY");
  cmd->add_option("--lines", args->lines, "Write the object-space PELs as OBJ polylines (data coordinates)");
  cmd->add_option("--svg", args->svg, "Write the visible PELs projected through the camera as SVG");
  cmd->add_option("--line-image", args->lineImage,
                  "Write the visible PELs as a line image (black on white; EXR adds a pel.mask layer)");
  cmd->add_option("--size", args->size, "Image size WxH of the SVG and line image (default: the scene's)");
  cmd->add_option("--pel-min-gradient", args->minGradient, "Keep crossings where |grad I| exceeds this (1/unit length)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--pel-min-strength", args->minStrength, "Keep polylines whose integral of |grad I| reaches this (default 0.1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--depth-tolerance", args->depthTolerance, "Hidden-line depth tolerance in pixels (default 1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--line-width", args->lineWidth, "Line width in pixels of the line image and SVG (default 1)")
      ->check(CLI::Range(1.0, 64.0));
  cmd->add_flag("--show-hidden", args->showHidden, "Draw hidden lines too");
  cmd->add_flag("--json", args->json, "Print the statistics as one JSON line");
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  cmd->callback([args] { runExtract(*args); });
}

}  // namespace photic::cli
