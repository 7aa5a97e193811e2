// photic render scene.json -o out.png: one frame of a scene.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "cli/scene_setup.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/scene.h"
#include "core/timer.h"
#include "render/image_output.h"
#include "render/renderer.h"

namespace photic::cli {

namespace {

struct RenderArgs : SceneArgs {
  std::string output, pixel, integrator;
  bool quiet = false, stats = false, json = false;
};

void runRender(const RenderArgs& args) {
  Timer total;
  std::vector<std::string> overrides = args.overrides();
  if (!args.integrator.empty()) overrides.push_back("render.integrator=\"" + args.integrator + "\"");
  SceneDesc scene = parseSceneFile(args.scene, overrides);
  std::string output = args.output.empty() ? scene.output.file : args.output;
  if (output.empty() && args.pixel.empty()) throw InputError("no output file: give -o FILE or output.file in the scene");
  std::unique_ptr<tbb::global_control> threads = args.limitThreads();

  std::unique_ptr<PreparedScene> prepared = prepareScene(scene);
  const TetMesh& mesh = prepared->mesh;
  const Renderer& renderer = *prepared->renderer;
  const StageSeconds& times = prepared->times;
  Camera camera = sceneCamera(scene, mesh);
  RenderSettings settings = frameSettings(scene, mesh, output);

  if (!args.pixel.empty()) {
    int x = -1, y = -1;
    char extra = 0;
    if (std::sscanf(args.pixel.c_str(), "%d,%d%c", &x, &y, &extra) != 2 || x < 0 || y < 0 || x >= camera.width() ||
        y >= camera.height())
      throw InputError("--pixel: expected x,y inside the " + std::to_string(camera.width()) + "x" +
                       std::to_string(camera.height()) + " image, found '" + args.pixel + "'");
    std::vector<TraceStep> steps;
    glm::vec4 c = renderer.tracePixel(camera, settings, x, y, steps);
    std::printf("pixel %d,%d: %zu cells, colour %.4f %.4f %.4f alpha %.4f\n", x, y, steps.size(), c.r, c.g, c.b, c.a);
    std::printf("%8s %10s %5s %5s %12s %12s %12s %12s\n", "step", "tet", "in", "out", "t_in", "t_out", "s_in", "s_out");
    for (size_t i = 0; i < steps.size(); ++i) {
      const TraceStep& s = steps[i];
      std::printf("%8zu %10u %5d %5d %12.7g %12.7g %12.7g %12.7g%s\n", i, s.tet, s.entryFace, s.exitFace, s.tIn, s.tOut,
                  s.sIn, s.sOut, s.reentry ? "  (entered again)" : "");
    }
    return;
  }

  ProgressBar bar("rendering", !args.quiet);
  Renderer::Progress progress = [&](int done, int total) { bar.update(double(done) / total); };
  RenderStats stats;
  Frame frame = renderer.render(camera, settings, stats, bar.enabled() ? progress : Renderer::Progress());
  bar.clear();
  Timer stage;
  ImageMetadata meta;
  meta.sceneJson = sceneToJson(scene);
  writeFrame(output, frame, meta);
  const double writeSeconds = stage.seconds();

  const double threadsUsed = args.threads > 0 ? args.threads : tbb::info::default_concurrency();
  if (args.json) {
    nlohmann::json j = {{"output", output},
                        {"width", camera.width()},
                        {"height", camera.height()},
                        {"rays", stats.rays},
                        {"rays_in_mesh", stats.raysInMesh},
                        {"cell_steps", stats.cellSteps},
                        {"packet_steps", stats.packetSteps},
                        {"packet_width", stats.packetWidth},
                        {"iso_hits", stats.isoHits},
                        {"entry_queries", stats.entryQueries},
                        {"reentries", stats.reentries},
                        {"ambiguous_exits", stats.ambiguousExits},
                        {"step_cap_rays", stats.stepCapRays},
                        {"pel_evaluations", stats.pel.evaluations},
                        {"line_pixels", stats.pel.lines},
                        {"pel_locates", stats.pel.locates},
                        {"pel_locate_steps", stats.pel.locateSteps},
                        {"threads", threadsUsed},
                        {"times",
                         {{"load", times.load},
                          {"gradients", times.gradients},
                          {"table", times.table},
                          {"embree", times.embree},
                          {"region", times.region},
                          {"first_ray", times.firstRay},
                          {"render", stats.seconds},
                          {"write", writeSeconds},
                          {"total", total.seconds()}}}};
    std::printf("%s\n", j.dump().c_str());
  } else if (args.stats) {
    std::printf("image       %s (%dx%d)\n", output.c_str(), camera.width(), camera.height());
    std::printf("rays        %llu (%llu entered the mesh, %llu re-entries)\n", (unsigned long long)stats.rays,
                (unsigned long long)stats.raysInMesh, (unsigned long long)stats.reentries);
    const double stepRate = stats.seconds > 0 ? double(stats.cellSteps) / stats.seconds / threadsUsed / 1e6 : 0.0;
    if (stats.packetWidth > 0)
      std::printf("cell steps  %llu (%.1f M per second per thread; %.1f %% in %d-ray packets)\n",
                  (unsigned long long)stats.cellSteps, stepRate,
                  stats.cellSteps ? 100.0 * double(stats.packetSteps) / double(stats.cellSteps) : 0.0,
                  stats.packetWidth);
    else
      std::printf("cell steps  %llu (%.1f M per second per thread; one ray at a time)\n",
                  (unsigned long long)stats.cellSteps, stepRate);
    std::printf("iso hits    %llu; ambiguous exits %llu; early terminated %llu\n", (unsigned long long)stats.isoHits,
                (unsigned long long)stats.ambiguousExits, (unsigned long long)stats.earlyTerminated);
    if (stats.pel.evaluations)
      std::printf("lines       %llu line hits of %llu tested; %llu point locations, %.2f cells each, %llu outside\n",
                  (unsigned long long)stats.pel.lines, (unsigned long long)stats.pel.evaluations,
                  (unsigned long long)stats.pel.locates,
                  stats.pel.locates ? double(stats.pel.locateSteps) / double(stats.pel.locates) : 0.0,
                  (unsigned long long)stats.pel.outside);
    std::printf("times       load %.3f s, gradients %.3f s, table %.3f s, embree %.3f s, region %.3f s, render %.3f s, "
                "write %.3f s\n",
                times.load, times.gradients, times.table, times.embree, times.region, stats.seconds, writeSeconds);
  } else if (!args.quiet) {
    std::printf("wrote %s (%dx%d) in %.2f s\n", output.c_str(), camera.width(), camera.height(), total.seconds());
  }
  reportStepCap(stats, "");
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene to an image (PNG, EXR with layers, ...)");
  addSceneOptions(cmd, *args, "");
  cmd->add_option("-o,--output", args->output, "Output image (default: output.file of the scene)");
  cmd->add_option("--integrator", args->integrator, "table (pre-integrated, default) or exact (reference)");
  cmd->add_option("--pixel", args->pixel, "Trace the ray of pixel x,y and print every cell it crosses");
  cmd->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
  cmd->add_flag("--stats", args->stats, "Print rays, cell steps and stage times");
  cmd->add_flag("--json", args->json, "Print the frame's stats as one JSON line");
  cmd->callback([args] { runRender(*args); });
}

}  // namespace photic::cli
