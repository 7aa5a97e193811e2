// photic extract MESH --field F --iso V: the isosurface by marching tetrahedra (PLY/OBJ),
// optionally remeshed and smoothed (CGAL), its object-space photic extremum lines (OBJ lines,
// SVG) and their line image through the scene's camera, hidden parts removed.
#include <cmath>
#include <cstdio>
#include <cstdlib>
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
#include "mesh/build/cgal_surface_processing.h"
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
  std::string remesh, smoothMethod = "angle", remeshIterations = "3", smoothIterations = "0";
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

// --remesh: "auto" (the mean edge length of the extracted surface), "Fx" (F times it) or an
// absolute length in data units.
struct RemeshTarget {
  bool enabled = false, relative = false;
  double value = 0;
};

RemeshTarget parseRemesh(const std::string& text) {
  RemeshTarget target;
  if (text.empty()) return target;
  target.enabled = true;
  if (text == "auto") {
    target.relative = true;
    target.value = 1.0;
    return target;
  }
  std::string number = text;
  if (!number.empty() && number.back() == 'x') {
    target.relative = true;
    number.pop_back();
  }
  char* end = nullptr;
  target.value = number.empty() ? 0.0 : std::strtod(number.c_str(), &end);
  if (number.empty() || *end != '\0' || !std::isfinite(target.value) || !(target.value > 0))
    throw InputError("--remesh: expected a positive edge length in data units, a multiple of the mean edge length "
                     "(e.g. 1.5x) or auto, found '" + text + "'");
  return target;
}

// An iteration count in [lo, hi], or InputError naming the option (one line, unlike CLI11's).
unsigned parseCount(const std::string& text, const char* option, unsigned lo, unsigned hi) {
  char* end = nullptr;
  const long value = text.empty() || text[0] == '-' ? -1 : std::strtol(text.c_str(), &end, 10);
  if (value < long(lo) || value > long(hi) || *end != '\0')
    throw InputError(std::string(option) + ": expected a whole number from " + std::to_string(lo) + " to " +
                     std::to_string(hi) + ", found '" + text + "'");
  return unsigned(value);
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
  const RemeshTarget remesh = parseRemesh(args.remesh);
  const unsigned remeshIterations = parseCount(args.remeshIterations, "--remesh-iterations", 1, 100);
  const unsigned smoothIterations = parseCount(args.smoothIterations, "--smooth", 0, 1000);
  if (args.smoothMethod != "angle" && args.smoothMethod != "tangential")
    throw InputError("--smooth-method: expected angle or tangential, found '" + args.smoothMethod + "'");
  const bool process = remesh.enabled || smoothIterations > 0;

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
  const NormalSource normals = args.normals == "mesh" ? NormalSource::Mesh : NormalSource::Gradient;
  std::vector<glm::dvec3> isoGradients;
  TriangleMesh surface =
      marchingTets(mesh, field, gradients, iso, normals, &isoStats, process ? &isoGradients : nullptr);
  const double isoSeconds = stage.seconds();
  const SurfaceStats isoSt = surfaceStats(surface);

  // Remeshing and smoothing (CGAL) keep every vertex on the extracted surface; the normals
  // are computed again: Green-Gauss gradients interpolated at the new vertices' places on the
  // old surface (the same values the ray caster blends there), or the new mesh's own.
  SurfaceProcessing processing;
  double processSeconds = 0;
  ProcessedSurface report;  // what processSurface did (its surface moves into `surface`)
  if (process) {
    stage.reset();
    if (remesh.enabled) {
      processing.remeshEdgeLength = remesh.relative ? remesh.value * isoSt.meanEdgeLength : remesh.value;
      processing.remeshIterations = remeshIterations;
      // An equilateral triangle of edge L has area L^2 sqrt(3) / 4.
      const double estimate = isoSt.area / (processing.remeshEdgeLength * processing.remeshEdgeLength * 0.4330127);
      if (estimate > 5e7) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "--remesh %s: an edge length of %g would make about %.3g triangles (at most 5e7)",
                      args.remesh.c_str(), processing.remeshEdgeLength, estimate);
        throw InputError(buf);
      }
    }
    processing.smoothIterations = smoothIterations;
    processing.smoothMethod = args.smoothMethod == "angle" ? SmoothMethod::Angle : SmoothMethod::Tangential;
    report = processSurface(surface, processing, mesh.source);
    TriangleMesh& out = report.surface;
    out.values.assign(out.vertexCount(), iso);
    out.normals = normals == NormalSource::Gradient
                      ? gradientNormals(out, resampleOnInput(isoGradients, surface, report.origins))
                      : areaWeightedNormals(out);
    surface = std::move(out);
    report.origins.clear();
    processSeconds = stage.seconds();
  }
  const SurfaceStats st = process ? surfaceStats(surface) : isoSt;
  if (process && (st.euler() != isoSt.euler() || (st.boundaryEdges == 0) != (isoSt.boundaryEdges == 0) ||
                  st.nonManifoldEdges != 0 || st.misorientedEdges != 0))
    throw Error("surface processing changed the topology: Euler characteristic " + std::to_string(isoSt.euler()) +
                " -> " + std::to_string(st.euler()) + ", boundary edges " + std::to_string(isoSt.boundaryEdges) +
                " -> " + std::to_string(st.boundaryEdges));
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
                        {"mean_edge_length", st.meanEdgeLength},
                        {"min_angle", st.minAngle},
                        {"max_angle", st.maxAngle},
                        {"angle_deviation", st.angleDeviation},
                        {"crossed_tets", isoStats.crossedTets},
                        {"degenerate_triangles", isoStats.degenerateTriangles},
                        {"cancelled_pairs", isoStats.cancelledPairs},
                        {"vertices_at_iso", isoStats.verticesAtIso},
                        {"pel_segments", pels.segments},
                        {"pel_lines", pels.lines.size()},
                        {"pel_dropped_lines", pels.droppedLines},
                        {"line_pixels", linePixels},
                        {"times",
                         {{"marching_tets", isoSeconds},
                          {"processing", processSeconds},
                          {"pels", pelSeconds},
                          {"total", total.seconds()}}}};
    if (process)
      j["processing"] = {{"remesh_edge_length", processing.remeshEdgeLength},
                         {"remesh_iterations", remesh.enabled ? processing.remeshIterations : 0u},
                         {"smooth_iterations", processing.smoothIterations},
                         {"smooth_iterations_done", report.smoothIterationsDone},
                         {"smooth_method", processing.smoothIterations ? args.smoothMethod : "none"},
                         {"smooth_held_back_vertices", report.heldBackVertices},
                         {"degenerate_removed", report.degenerateRemoved},
                         {"self_intersections_before", report.inputSelfIntersections},
                         {"self_intersections", report.selfIntersections},
                         {"vertices_before", isoSt.vertices},
                         {"triangles_before", isoSt.triangles},
                         {"min_angle_before", isoSt.minAngle},
                         {"max_angle_before", isoSt.maxAngle},
                         {"angle_deviation_before", isoSt.angleDeviation},
                         {"mean_edge_length_before", isoSt.meanEdgeLength},
                         {"area_before", isoSt.area},
                         {"seconds",
                          {{"remesh", report.remeshSeconds},
                           {"project", report.projectSeconds},
                           {"smooth", report.smoothSeconds},
                           {"self_intersection_tests", report.checkSeconds}}}};
    std::printf("%s\n", j.dump().c_str());
  } else if (!args.quiet) {
    std::printf("isosurface %g of '%s': %llu vertices, %llu triangles (%llu crossed tets, %llu degenerate dropped)\n",
                double(iso), f.name.c_str(), (unsigned long long)isoSt.vertices, (unsigned long long)isoSt.triangles,
                (unsigned long long)isoStats.crossedTets, (unsigned long long)isoStats.degenerateTriangles);
    if (process) {
      std::string what;
      char buf[160];
      if (remesh.enabled) {
        if (remesh.relative)
          std::snprintf(buf, sizeof buf, "remeshed to edge %.4g = %gx the mean (%u iterations)",
                        processing.remeshEdgeLength, remesh.value, processing.remeshIterations);
        else
          std::snprintf(buf, sizeof buf, "remeshed to edge %.4g (%u iterations)", processing.remeshEdgeLength,
                        processing.remeshIterations);
        what = buf;
      }
      if (processing.smoothIterations) {
        if (report.smoothStopped)
          std::snprintf(buf, sizeof buf,
                        "smoothed (%s, %u of %u iterations: the next folded the surface beyond undoing)",
                        args.smoothMethod.c_str(), report.smoothIterationsDone, processing.smoothIterations);
        else
          std::snprintf(buf, sizeof buf, "smoothed (%s, %u iterations)", args.smoothMethod.c_str(),
                        processing.smoothIterations);
        what += (what.empty() ? "" : ", ") + std::string(buf);
        if (report.heldBackVertices) what += ", " + std::to_string(report.heldBackVertices) + " folding moves undone";
        if (report.degenerateRemoved)
          what += ", " + std::to_string(report.degenerateRemoved) + " degenerate triangles removed first";
      }
      if (report.selfIntersections || report.inputSelfIntersections)
        what += ", self-intersecting triangle pairs " + std::to_string(report.inputSelfIntersections) + " -> " +
                std::to_string(report.selfIntersections);
      std::printf("processed  %s: %llu -> %llu vertices, %llu -> %llu triangles, angles %.1f..%.1f -> %.1f..%.1f deg, "
                  "%.2f s\n",
                  what.c_str(), (unsigned long long)isoSt.vertices, (unsigned long long)st.vertices,
                  (unsigned long long)isoSt.triangles, (unsigned long long)st.triangles, isoSt.minAngle, isoSt.maxAngle,
                  st.minAngle, st.maxAngle, processSeconds);
    }
    std::printf("topology   %s, Euler characteristic %lld; area %.6g, enclosed volume %.6g (data units)\n",
                st.closedManifold() ? "closed manifold"
                                    : (st.nonManifoldEdges ? "non-manifold" : "open (ends at the mesh boundary)"),
                (long long)st.euler(), st.area, st.signedVolume);
    if (wantLines)
      std::printf("PELs       %zu segments, %zu polylines (%zu below --pel-min-strength)%s\n", pels.segments,
                  pels.lines.size(), pels.droppedLines,
                  args.lineImage.empty() ? "" : (", " + std::to_string(linePixels) + " line pixels").c_str());
    char processTime[64] = "";
    if (process) std::snprintf(processTime, sizeof processTime, "processing %.3f s, ", processSeconds);
    std::printf("time       %.2f s (marching tets %.3f s, %sPELs %.3f s)\n", total.seconds(), isoSeconds, processTime,
                pelSeconds);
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
  cmd->add_option("--remesh", args->remesh,
                  "Isotropic remeshing (CGAL) to this edge length: data units, Fx (F times the mean edge length of "
                  "the extracted surface) or auto (1x)");
  cmd->add_option("--remesh-iterations", args->remeshIterations, "Iterations of --remesh, 1 to 100 (default 3)");
  cmd->add_option("--smooth", args->smoothIterations,
                  "Smoothing iterations (CGAL) after any remeshing, 0 to 1000 (default 0)");
  cmd->add_option("--smooth-method", args->smoothMethod,
                  "angle (CGAL angle smoothing, default) or tangential (CGAL tangential relaxation)");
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
