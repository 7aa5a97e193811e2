// photic_micro: Google Benchmark micro-benchmarks of the renderer's inner loops, apart from the
// rest of a frame (docs/performance.md says what they measured). Run from anywhere:
//   build/photic_micro                        all of them
//   build/photic_micro --benchmark_filter=Pel --benchmark_repetitions=5
// The scenes are the shipped ones (datasets/scenes), prepared once per process.
//
//   PelLineTest/<scene>  the line test (PelDetector::evaluate) at every pixel of a 1024x1024
//                        frame where the walk ran it, tile by tile (16x16, as the renderer's
//                        tiles) in pixel order, as the one-ray walk tests them, with a PelHint
//                        per tile. Reported per test.
//                        PHOTIC_MICRO_DUMP=FILE writes every test's result to FILE.<scene>
//                        first, to compare two builds test by test.
//   PelLocate/<scene>    point location (PelDetector::locate) one at a time, from each hit's
//                        tet to four points 4 insphere radii away along +-x and +-y: a
//                        stencil's walks without a hint, not interleaved.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli/scene_setup.h"
#include "core/error.h"

namespace photic {
namespace {

// The line tests of one frame, as the renderer ran them.
struct LineTests {
  std::unique_ptr<cli::PreparedScene> prepared;
  PelSpec spec;
  glm::vec3 eye{0.0f};
  std::vector<glm::vec3> x;
  std::vector<uint32_t> tet;
  std::vector<float> pixelSize;
  std::vector<size_t> tileStart;  // index of each tile's first test
  size_t dropped = 0;             // tested pixels whose walk log shows no crossing (none expected)
};

const LineTests& lineTests(const std::string& name) {
  static std::map<std::string, std::unique_ptr<LineTests>> cache;
  std::unique_ptr<LineTests>& slot = cache[name];
  if (slot) return *slot;
  slot = std::make_unique<LineTests>();
  LineTests& L = *slot;
  // PHOTIC_MICRO_SIZE: another frame size (a smaller one for valgrind).
  const char* size = std::getenv("PHOTIC_MICRO_SIZE");
  const int kSize = size ? std::max(16, std::atoi(size)) : 1024;
  constexpr int kTile = 16;
  std::vector<std::string> overrides = {"image.width=" + std::to_string(kSize),
                                        "image.height=" + std::to_string(kSize),
                                        "isosurfaces.0.pel.enabled=true", "render.style=lines"};
  const SceneDesc scene =
      parseSceneFile(std::string(PHOTIC_SOURCE_DIR) + "/datasets/scenes/" + name + ".json", overrides);
  L.prepared = cli::prepareScene(scene);
  const TetMesh& mesh = L.prepared->mesh;
  const Camera camera = cli::sceneCamera(scene, mesh);
  const RenderSettings settings = makeRenderSettings(scene, mesh.normalization);
  L.spec = settings.isosurfaces.at(0).pel;
  L.eye = glm::vec3(camera.eye());
  RenderStats stats;
  const Frame frame = L.prepared->renderer->render(camera, settings, stats);
  // Each tested pixel's hit from its depth, in the first cell of its walk that holds the
  // isovalue (the lines style walks only the tets that do).
  const float iso = settings.isosurfaces[0].value;
  std::vector<TraceStep> steps;
  // The frame's raster of entry faces, once (tracePixel would make it per call).
  const EntryScene::Coverage raster = L.prepared->renderer->entryRaster(camera, settings);
  const float perDistance = static_cast<float>(camera.pixelSize(1.0));
  const float scale = static_cast<float>(mesh.normalization.scale);
  for (int ty = 0; ty < kSize; ty += kTile)
    for (int tx = 0; tx < kSize; tx += kTile) {
      L.tileStart.push_back(L.x.size());
      for (int y = ty; y < ty + kTile; ++y)
        for (int x = tx; x < tx + kTile; ++x) {
          const size_t i = size_t(y) * kSize + size_t(x);
          if (frame.lineStrength.empty() || std::isnan(frame.lineStrength[i])) continue;
          const Ray ray = camera.ray(x + 0.5, y + 0.5);
          const glm::vec3 p = ray.origin + frame.depth[i] * scale * ray.direction;
          steps.clear();
          L.prepared->renderer->tracePixel(camera, settings, x, y, steps, &raster);
          uint32_t t = kBoundary;
          for (const TraceStep& st : steps)
            if ((st.sIn - iso) * (st.sOut - iso) <= 0.0f) {
              t = st.tet;
              break;
            }
          if (t == kBoundary) {
            ++L.dropped;
            continue;
          }
          L.x.push_back(p);
          L.tet.push_back(t);
          L.pixelSize.push_back(perDistance * glm::length(p - L.eye));
        }
    }
  L.tileStart.push_back(L.x.size());
  if (L.x.empty()) throw Error(name + ": no line tests in the frame");
  return L;
}

void PelLineTest(benchmark::State& state, const std::string& name) {
  const LineTests& L = lineTests(name);
  const PelDetector& pel = L.prepared->renderer->pelDetector();
  PelStats stats;
  uint64_t lines = 0;
  // PHOTIC_MICRO_DUMP=FILE: every test's result (valid, line, strength, scaled) written once,
  // as text, so that two builds can be compared test by test.
  if (const char* dump = std::getenv("PHOTIC_MICRO_DUMP")) {
    std::FILE* f = std::fopen((std::string(dump) + "." + name).c_str(), "w");
    if (!f) throw Error(std::string(dump) + ": cannot write");
    for (size_t tile = 0; tile + 1 < L.tileStart.size(); ++tile) {
      PelHint hint;
      PelStats none;
      for (size_t i = L.tileStart[tile]; i < L.tileStart[tile + 1]; ++i) {
        const PelResult r = pel.evaluate(L.x[i], L.tet[i], L.eye, L.pixelSize[i], L.spec, none, &hint);
        std::fprintf(f, "%zu %d %d %a %a\n", i, int(r.valid), int(r.line), r.strength, r.scaled);
      }
    }
    std::fclose(f);
  }
  for (auto _ : state) {
    for (size_t tile = 0; tile + 1 < L.tileStart.size(); ++tile) {
      PelHint hint;
      for (size_t i = L.tileStart[tile]; i < L.tileStart[tile + 1]; ++i) {
        const PelResult r = pel.evaluate(L.x[i], L.tet[i], L.eye, L.pixelSize[i], L.spec, stats, &hint);
        lines += r.line;
      }
    }
  }
  const double tests = double(state.iterations()) * double(L.x.size());
  state.SetItemsProcessed(int64_t(tests));
  state.counters["tests"] = double(L.x.size());
  state.counters["dropped"] = double(L.dropped);
  state.counters["lines"] = double(lines) / double(state.iterations());
  state.counters["locates/test"] = double(stats.locates) / tests;
  state.counters["steps/locate"] = double(stats.locateSteps) / double(stats.locates);
  state.counters["ns/test"] =
      benchmark::Counter(tests * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void PelLocate(benchmark::State& state, const std::string& name) {
  const LineTests& L = lineTests(name);
  const PelDetector& pel = L.prepared->renderer->pelDetector();
  // Four points around each hit, 4 insphere radii (alpha's default) away.
  std::vector<glm::vec3> points;
  std::vector<uint32_t> starts;
  const TetMesh& mesh = L.prepared->mesh;
  for (size_t i = 0; i < L.x.size(); ++i) {
    const float r = 4.0f * mesh.insphere[L.tet[i]];
    for (const glm::vec3& d :
         {glm::vec3(r, 0, 0), glm::vec3(-r, 0, 0), glm::vec3(0, r, 0), glm::vec3(0, -r, 0)}) {
      points.push_back(L.x[i] + d);
      starts.push_back(L.tet[i]);
    }
  }
  PelStats stats;
  glm::vec3 grad;
  uint64_t found = 0;
  for (auto _ : state)
    for (size_t i = 0; i < points.size(); ++i)
      found += pel.locate(points[i], starts[i], grad, stats) != kBoundary;
  benchmark::DoNotOptimize(found);
  const double n = double(state.iterations()) * double(points.size());
  state.SetItemsProcessed(int64_t(n));
  state.counters["steps/locate"] = double(stats.locateSteps) / double(stats.locates);
  state.counters["ns/locate"] =
      benchmark::Counter(n * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace
}  // namespace photic

int main(int argc, char** argv) {
  using namespace photic;
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  for (const char* scene : {"torso_pel", "oxygen_post"}) {
    benchmark::RegisterBenchmark((std::string("PelLineTest/") + scene).c_str(), PelLineTest,
                                 std::string(scene))
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("PelLocate/") + scene).c_str(), PelLocate, std::string(scene))
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  try {
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "photic_micro: %s\n", e.what());
    return 2;
  }
  benchmark::Shutdown();
  return 0;
}
