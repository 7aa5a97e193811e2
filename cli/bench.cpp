// photic bench scene.json: times the renderer on a scene, optionally against variants of it
// (`--variant "NAME: key=value; key=value"`), each prepared once and rendered in turns
// A B A B ... so that the machine's drift hits every variant alike.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/huge_pages.h"
#include "cli/scene_setup.h"
#include "core/error.h"

namespace photic::cli {

namespace {

struct BenchArgs : SceneArgs {
  std::vector<std::string> variants;
  int runs = 5, warmup = 1;
  bool json = false;
};

struct Variant {
  std::string name;
  std::vector<std::string> sets;  // the variant's own overrides, after the command line's
  SceneDesc scene;
  const PreparedScene* prepared = nullptr;
  std::unique_ptr<Camera> camera;
  RenderSettings settings;
  std::vector<double> seconds;  // per timed run
  std::vector<double> cpuSeconds;  // CPU time of the process during each timed run (all threads)
  std::vector<RenderStats> stats;
};

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// "NAME: k=v; k=v" (the list may be empty: "plain:").
void parseVariant(const std::string& text, Variant& v) {
  const size_t colon = text.find(':');
  v.name = trim(text.substr(0, colon));
  if (colon == std::string::npos || v.name.empty())
    throw InputError("--variant '" + text + "': expected \"NAME: key=value; key=value\"");
  const std::string rest = text.substr(colon + 1);
  for (size_t start = 0; start <= rest.size();) {
    size_t end = rest.find(';', start);
    if (end == std::string::npos) end = rest.size();
    std::string set = trim(rest.substr(start, end - start));
    if (!set.empty()) v.sets.push_back(set);
    start = end + 1;
  }
}

// Variants that agree on what setting up costs (mesh, field, transfer function, table size)
// share one prepared scene.
std::string preparationKey(const SceneDesc& scene) {
  const nlohmann::json j = nlohmann::json::parse(sceneToJson(scene));
  nlohmann::json key = {{"mesh", j.at("mesh")}, {"transfer_function", j.at("transfer_function")}};
  if (j.contains("render") && j.at("render").contains("table_size")) key["table_size"] = j.at("render").at("table_size");
  return key.dump();
}

bool sameCounts(const RenderStats& a, const RenderStats& b) {
  return a.rays == b.rays && a.raysInMesh == b.raysInMesh && a.cellSteps == b.cellSteps && a.isoHits == b.isoHits &&
         a.entryQueries == b.entryQueries && a.reentries == b.reentries && a.earlyTerminated == b.earlyTerminated &&
         a.stepCapRays == b.stepCapRays;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// CPU seconds of the process so far, all threads: unlike wall time, not inflated while other
// programs hold the cores (the machine is shared).
double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

void runBench(const BenchArgs& args) {
  if (args.runs < 1) throw InputError("--runs: expected at least 1, found " + std::to_string(args.runs));
  if (args.warmup < 0) throw InputError("--warmup: expected 0 or more, found " + std::to_string(args.warmup));
  std::vector<std::string> base = args.overrides();

  // Every variant's scene is parsed, and so checked, before anything is loaded or rendered.
  std::vector<Variant> variants(std::max<size_t>(1, args.variants.size()));
  if (args.variants.empty()) variants[0].name = "scene";
  for (size_t i = 0; i < args.variants.size(); ++i) parseVariant(args.variants[i], variants[i]);
  for (Variant& v : variants) {
    std::vector<std::string> overrides = base;
    overrides.insert(overrides.end(), v.sets.begin(), v.sets.end());
    try {
      v.scene = parseSceneFile(args.scene, overrides);
    } catch (const InputError& e) {
      if (args.variants.empty()) throw;
      throw InputError("--variant " + v.name + ": " + e.what());
    }
  }
  std::unique_ptr<tbb::global_control> threads = args.limitThreads();
  const int threadCount = args.threads > 0 ? args.threads : tbb::info::default_concurrency();

  std::map<std::string, std::unique_ptr<PreparedScene>> prepared;
  for (Variant& v : variants) {
    std::unique_ptr<PreparedScene>& p = prepared[preparationKey(v.scene)];
    if (!p) p = prepareScene(v.scene);
    v.prepared = p.get();
    v.camera = std::make_unique<Camera>(sceneCamera(v.scene, p->mesh));
    v.settings = makeRenderSettings(v.scene, p->mesh.normalization);
  }

  // Warm-up rounds, then the timed rounds, each rendering every variant once in turn.
  for (int round = 0; round < args.warmup + args.runs; ++round) {
    for (Variant& v : variants) {
      RenderStats stats;
      const double cpu0 = processCpuSeconds();
      v.prepared->renderer->render(*v.camera, v.settings, stats);
      const double cpu = processCpuSeconds() - cpu0;
      if (round < args.warmup) continue;
      v.seconds.push_back(stats.seconds);
      v.cpuSeconds.push_back(cpu);
      v.stats.push_back(stats);
    }
  }
  const double rss = residentBytes();
  const double tets = double(variants[0].prepared->mesh.tetCount());

  nlohmann::json out = {{"scene", args.scene},
                        {"width", variants[0].camera->width()},
                        {"height", variants[0].camera->height()},
                        {"threads", threadCount},
                        {"runs", args.runs},
                        {"warmup", args.warmup},
                        {"tets", variants[0].prepared->mesh.tetCount()},
                        {"vertices", variants[0].prepared->mesh.vertexCount()},
                        {"rss_bytes", rss},
                        {"rss_bytes_per_tet", tets > 0 ? rss / tets : 0.0},
                        {"variants", nlohmann::json::array()}};
  const double firstMedian = median(variants[0].seconds);
  RenderStats stepCaps;
  std::string stepCapWhere;  // the first step-capped ray of all variants, and their count
  for (const Variant& v : variants) {
    const RenderStats& s = v.stats.front();
    bool stable = true;
    for (const RenderStats& r : v.stats) stable = stable && sameCounts(r, s);
    if (s.stepCapRays && !stepCaps.stepCapRays) stepCapWhere = "variant " + v.name;
    stepCaps.add(s);
    const double med = median(v.seconds), cpuMed = median(v.cpuSeconds);
    const StageSeconds& t = v.prepared->times;
    out["variants"].push_back({{"name", v.name},
                               {"sets", v.sets},
                               {"rays", s.rays},
                               {"rays_in_mesh", s.raysInMesh},
                               {"cell_steps", s.cellSteps},
                               {"packet_steps", s.packetSteps},
                               {"packet_width", s.packetWidth},
                               {"iso_hits", s.isoHits},
                               {"entry_queries", s.entryQueries},
                               {"reentries", s.reentries},
                               {"early_terminated", s.earlyTerminated},
                               {"step_cap_rays", s.stepCapRays},
                               {"counts_equal_across_runs", stable},
                               {"render",
                                {{"median", med},
                                 {"min", *std::min_element(v.seconds.begin(), v.seconds.end())},
                                 {"max", *std::max_element(v.seconds.begin(), v.seconds.end())},
                                 {"runs", v.seconds}}},
                               {"cell_steps_per_second_per_thread", med > 0 ? double(s.cellSteps) / med / threadCount : 0.0},
                               {"cpu", {{"median", cpuMed}, {"runs", v.cpuSeconds}}},
                               {"cell_steps_per_cpu_second", cpuMed > 0 ? double(s.cellSteps) / cpuMed : 0.0},
                               {"stages",
                                {{"load", t.load},
                                 {"gradients", t.gradients},
                                 {"table", t.table},
                                 {"embree", t.embree},
                                 {"region", t.region},
                                 {"first_ray", t.firstRay}}},
                               {"tets", v.prepared->mesh.tetCount()},
                               {"bytes_per_tet", v.prepared->bytesPerTet()},
                               {"ratio", firstMedian > 0 ? med / firstMedian : 0.0}});
    if (!stable) std::fprintf(stderr, "photic: warning: variant %s: counts differ between runs\n", v.name.c_str());
  }

  if (args.json) {
    std::printf("%s\n", out.dump().c_str());
  } else {
    std::printf("bench  %s  %dx%d, %d threads, %d timed runs after %d warm-up, variants in turns\n", args.scene.c_str(),
                out["width"].get<int>(), out["height"].get<int>(), threadCount, args.runs, args.warmup);
    std::printf("%-16s %9s %12s %9s %9s %9s %9s %14s %7s %14s\n", "variant", "rays", "cell steps", "iso hits",
                "median s", "min s", "max s", "M steps/s/thr", "ratio", "M steps/cpu-s");
    for (const auto& v : out["variants"])
      std::printf("%-16s %9llu %12llu %9llu %9.3f %9.3f %9.3f %14.1f %7.3f %14.1f\n", v["name"].get<std::string>().c_str(),
                  v["rays"].get<unsigned long long>(), v["cell_steps"].get<unsigned long long>(),
                  v["iso_hits"].get<unsigned long long>(), v["render"]["median"].get<double>(),
                  v["render"]["min"].get<double>(), v["render"]["max"].get<double>(),
                  v["cell_steps_per_second_per_thread"].get<double>() / 1e6, v["ratio"].get<double>(),
                  v["cell_steps_per_cpu_second"].get<double>() / 1e6);
    std::printf("%-16s %9s %9s %9s %9s %9s %10s %14s %10s\n", "stages (s)", "load", "gradients", "table", "embree",
                "region", "first ray", "per M tets", "bytes/tet");
    for (const auto& v : out["variants"]) {
      const auto& st = v["stages"];
      const double mt = v["tets"].get<double>() / 1e6;
      std::printf("%-16s %9.3f %9.3f %9.3f %9.3f %9.3f %10.3f %14.3f %10.1f\n", v["name"].get<std::string>().c_str(),
                  st["load"].get<double>(), st["gradients"].get<double>(), st["table"].get<double>(),
                  st["embree"].get<double>(), st["region"].get<double>(), st["first_ray"].get<double>(),
                  mt > 0 ? st["first_ray"].get<double>() / mt : 0.0, v["bytes_per_tet"].get<double>());
    }
    std::printf("resident    %.0f MB in all, %.1f bytes per tet (the process: binary, libraries, frames)\n", rss / 1e6,
                out["rss_bytes_per_tet"].get<double>());
  }
  reportStepCap(stepCaps, stepCapWhere);
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Time the renderer on a scene, and variants of it, frame after frame");
  addSceneOptions(cmd, *args, "for every variant");
  cmd->add_option("--runs", args->runs, "Timed frames per variant (default 5)");
  cmd->add_option("--warmup", args->warmup, "Untimed frames per variant first (default 1)");
  cmd->add_option("--variant", args->variants,
                  "\"NAME: key=value; key=value\": a variant of the scene, timed in turns with the others; "
                  "ratios are to the first (repeatable)");
  cmd->add_flag("--json", args->json, "Print the results as one JSON object");
  cmd->callback([args] { runBench(*args); });
}

}  // namespace photic::cli
