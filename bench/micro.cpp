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
//   PelLineTest16/<scene> the same tests by PelDetector::evaluateAll, a tile's tests in one
//                        call with a PelHint per tile: in AVX-512 lanes, 16 at a time, where
//                        the CPU has them (as the packet walk runs them), else evaluate() one
//                        after another. "vector" is 1 where the lanes ran.
//   PelLocate/<scene>    point location (PelDetector::locate) one at a time, from each hit's
//                        tet to four points 4 insphere radii away along +-x and +-y: a
//                        stencil's walks without a hint, not interleaved.
//   ExitFace/<scene>     the walk's exit-face test alone (render/walk_kernel.h, as walkStep
//                        does it): the fourth vertex loaded and projected, the three edge
//                        tests with the tie rule, the exit face, its neighbour and the crossing
//                        point, then the ring passed on; along the rays of one in every 8x8
//                        16x16-pixel tiles of a 1024x1024 frame, in tile order (empty-space
//                        skipping off), each ray from its logged entries, following the
//                        neighbours as the walk does. Reported per step; "mismatched"
//                        counts exits other than the walk's own (its frame's origin is
//                        rebuilt from the log; 0 expected).
//   EntryRaster/<scene>  the frame's raster of entry faces (Renderer::entryRaster: the
//                        coverage blocks, each pixel's first face and its later ones) of
//                        a 1024x1024 frame, the scene's own view. Reported per raster;
//                        "pixels" counts those with a first face.
//   TableLookup/<scene>  PreIntegrator::segment along the same rays (each segment's scalars
//                        and length from the log, the TF piece carried from one segment to
//                        the next as the walk carries it), composited. Reported per segment;
//                        "one piece" is the share of segments within one piece of the TF.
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
#include "render/walk_kernel.h"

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

// The line-test benchmarks' counters: tests per pass, line pixels per pass, locations per
// test and cells per location, and the time per test.
void reportLineTests(benchmark::State& state, const LineTests& L, const PelStats& stats, double lines) {
  const double tests = double(state.iterations()) * double(L.x.size());
  state.SetItemsProcessed(int64_t(tests));
  state.counters["tests"] = double(L.x.size());
  state.counters["lines"] = lines;
  state.counters["locates/test"] = double(stats.locates) / tests;
  state.counters["steps/locate"] = double(stats.locateSteps) / double(stats.locates);
  state.counters["ns/test"] =
      benchmark::Counter(tests * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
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
  reportLineTests(state, L, stats, double(lines) / double(state.iterations()));
  state.counters["dropped"] = double(L.dropped);
}

void PelLineTest16(benchmark::State& state, const std::string& name) {
  const LineTests& L = lineTests(name);
  const PelDetector& pel = L.prepared->renderer->pelDetector();
  PelStats stats;
  std::vector<PelQuery> q;
  for (size_t i = 0; i < L.x.size(); ++i) q.push_back(PelQuery{L.x[i], L.tet[i], L.pixelSize[i]});
  std::vector<PelResult> out(q.size());
  for (auto _ : state) {
    for (size_t tile = 0; tile + 1 < L.tileStart.size(); ++tile) {
      PelHint hint;
      const size_t first = L.tileStart[tile], n = L.tileStart[tile + 1] - first;
      pel.evaluateAll(q.data() + first, n, L.eye, L.spec, stats, &hint, out.data() + first);
    }
  }
  // Every pass gives the same results: their lines counted once, outside the timed loop.
  const auto lines = std::count_if(out.begin(), out.end(), [](const PelResult& r) { return r.line; });
  reportLineTests(state, L, stats, double(lines));
  state.counters["vector"] = PelDetector::vectorTestsAvailable() ? 1.0 : 0.0;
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

// The rays of a sample of a frame's pixels, as tracePixel logs their walks (one-ray walk,
// empty-space skipping off, so that a chord ends only at the mesh's boundary).
struct WalkRays {
  std::unique_ptr<cli::PreparedScene> prepared;
  std::vector<walk::RayFrame> frames;  // per ray, the walk's frame (origin at its first entry)
  std::vector<size_t> first;           // per ray, its first step; first.back(): the end
  std::vector<TraceStep> steps;
};

const WalkRays& walkRays(const std::string& file) {
  static std::map<std::string, std::unique_ptr<WalkRays>> cache;
  std::unique_ptr<WalkRays>& slot = cache[file];
  if (slot) return *slot;
  slot = std::make_unique<WalkRays>();
  WalkRays& W = *slot;
  // The 16x16 tiles of one in every 8x8 tiles: neighbouring rays walk the same cells in
  // turn, as the renderer's tiles do (the caches and the branch predictor see what they see
  // in a frame), on a 64th of the pixels.
  constexpr int kSize = 1024, kTile = 16, kEvery = 8 * kTile;
  const SceneDesc scene = parseSceneFile(std::string(PHOTIC_SOURCE_DIR) + "/" + file,
                                         {"image.width=1024", "image.height=1024", "isosurfaces=[]",
                                          "render.skip_empty=false", "render.packets=false"});
  W.prepared = cli::prepareScene(scene);
  const Camera camera = cli::sceneCamera(scene, W.prepared->mesh);
  const RenderSettings settings = makeRenderSettings(scene, W.prepared->mesh.normalization);
  const EntryScene::Coverage raster = W.prepared->renderer->entryRaster(camera, settings);
  std::vector<TraceStep> log;
  for (int ty = 0; ty < kSize; ty += kEvery)
    for (int tx = 0; tx < kSize; tx += kEvery)
      for (int y = ty; y < ty + kTile; ++y)
        for (int x = tx; x < tx + kTile; ++x) {
          log.clear();
          W.prepared->renderer->tracePixel(camera, settings, x, y, log, &raster);
          if (log.empty()) continue;
          // TraceStep's t is measured from the eye: the first entry is at ray.origin + tIn d.
          const Ray ray = camera.ray(x + 0.5, y + 0.5);
          W.frames.emplace_back(Ray{ray.origin + log.front().tIn * ray.direction, ray.direction});
          W.first.push_back(W.steps.size());
          W.steps.insert(W.steps.end(), log.begin(), log.end());
        }
  W.first.push_back(W.steps.size());
  if (W.frames.empty()) throw Error(file + ": no ray enters the mesh");
  return W;
}

void ExitFace(benchmark::State& state, const std::string& file) {
  const WalkRays& W = walkRays(file);
  const glm::uvec4* const cells = W.prepared->renderer->cellWords();
  const glm::vec4* const vertices = W.prepared->renderer->vertexRecords();
  uint64_t mismatched = 0;
  float sum = 0.0f;
  for (auto _ : state) {
    mismatched = 0;
    for (size_t ray = 0; ray + 1 < W.first.size(); ++ray) {
      const walk::RayFrame& frame = W.frames[ray];
      walk::RayVertex r[3];
      float e[3];
      uint32_t tet = 0;
      int face = 0;
      bool lost = true;  // the ring from the log: at the ray's start, a re-entry, or a mismatch
      for (size_t i = W.first[ray]; i < W.first[ray + 1]; ++i) {
        const TraceStep& logged = W.steps[i];
        if (lost || logged.reentry || logged.tet != tet) {
          tet = logged.tet;
          face = logged.entryFace;
          walk::enterRing(vertices, frame, cells[Renderer::kCellWords * tet], kFaceVertices[size_t(face)].data(), r, e);
        }
        const glm::uvec4 q = cells[Renderer::kCellWords * tet];
        const walk::RayVertex v = walk::loadVertex(vertices, frame, q[face]);
        float d[3], wt[3], tOut, sOut;
        int which;
        walk::exitCase(v, r, d, which);
        const walk::ExitIndices x = walk::exitIndices(which);
        const int exit = walk::localIndex(q, r[x.io].id);
        const uint32_t nb = (&cells[Renderer::kCellWords * tet + 1].x)[exit];
        walk::crossing(v, r[x.ix], r[x.iy], d[x.ix], -e[x.iy], -d[x.iy], wt, tOut, sOut);
        sum += tOut;
        lost = exit != logged.exitFace || nb == kBoundary;
        mismatched += exit != logged.exitFace;
        if (nb == kBoundary) continue;
        walk::passFace(r, e, d, v, x);
        tet = codeTet(nb);
        face = int(codeFace(nb));
      }
    }
  }
  benchmark::DoNotOptimize(sum);
  const double n = double(state.iterations()) * double(W.steps.size());
  state.SetItemsProcessed(int64_t(n));
  state.counters["rays"] = double(W.frames.size());
  state.counters["steps"] = double(W.steps.size());
  state.counters["mismatched"] = double(mismatched);
  state.counters["ns/step"] = benchmark::Counter(n * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void TableLookup(benchmark::State& state, const std::string& file) {
  const WalkRays& W = walkRays(file);
  const PreIntegrator& pre = *W.prepared->pre;
  uint64_t onePiece = 0;
  for (const TraceStep& s : W.steps) onePiece += pre.pieceOf(s.sIn) == pre.pieceOf(s.sOut);
  float sum = 0.0f;
  for (auto _ : state) {
    for (size_t ray = 0; ray + 1 < W.first.size(); ++ray) {
      glm::vec4 acc(0.0f);
      int piece = -1;
      for (size_t i = W.first[ray]; i < W.first[ray + 1]; ++i) {
        const TraceStep& s = W.steps[i];
        if (s.reentry) piece = -1;  // as the walk does after a gap
        acc += (1.0f - acc.a) * pre.segment(s.sIn, s.sOut, s.tOut - s.tIn, piece);
      }
      sum += acc.r + acc.a;
    }
  }
  benchmark::DoNotOptimize(sum);
  const double n = double(state.iterations()) * double(W.steps.size());
  state.SetItemsProcessed(int64_t(n));
  state.counters["segments"] = double(W.steps.size());
  state.counters["one piece"] = double(onePiece) / double(W.steps.size());
  state.counters["ns/segment"] =
      benchmark::Counter(n * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void EntryRaster(benchmark::State& state, const std::string& file) {
  const SceneDesc scene =
      parseSceneFile(std::string(PHOTIC_SOURCE_DIR) + "/" + file, {"image.width=1024", "image.height=1024"});
  const std::unique_ptr<cli::PreparedScene> prepared = cli::prepareScene(scene);
  const Camera camera = cli::sceneCamera(scene, prepared->mesh);
  const RenderSettings settings = makeRenderSettings(scene, prepared->mesh.normalization);
  for (auto _ : state) {
    const EntryScene::Coverage raster = prepared->renderer->entryRaster(camera, settings);
    benchmark::DoNotOptimize(raster.entries.data());
  }
  // Counted once, outside the timed loop.
  const EntryScene::Coverage raster = prepared->renderer->entryRaster(camera, settings);
  state.counters["pixels"] = double(
      std::count_if(raster.entries.begin(), raster.entries.end(), [](uint32_t f) { return f != kBoundary; }));
}

}  // namespace
}  // namespace photic

int main(int argc, char** argv) {
  using namespace photic;
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  for (const char* scene : {"torso_pel", "oxygen_post", "bluntfin"}) {
    benchmark::RegisterBenchmark((std::string("PelLineTest/") + scene).c_str(), PelLineTest,
                                 std::string(scene))
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("PelLineTest16/") + scene).c_str(), PelLineTest16,
                                 std::string(scene))
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("PelLocate/") + scene).c_str(), PelLocate, std::string(scene))
        ->Unit(benchmark::kMillisecond);
  }
  for (const char* file : {"bench/torus64.json", "datasets/scenes/torso.json", "datasets/scenes/oxygen_post.json"}) {
    std::string name = file;
    name = name.substr(name.rfind('/') + 1);
    name = name.substr(0, name.size() - 5);
    benchmark::RegisterBenchmark(("ExitFace/" + name).c_str(), ExitFace, std::string(file))->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("TableLookup/" + name).c_str(), TableLookup, std::string(file))
        ->Unit(benchmark::kMillisecond);
  }
  for (const char* file :
       {"datasets/scenes/torso.json", "datasets/scenes/bluntfin.json", "datasets/scenes/oxygen_post.json"}) {
    const std::string name = std::string(file).substr(std::string(file).rfind('/') + 1);
    benchmark::RegisterBenchmark(("EntryRaster/" + name).c_str(), EntryRaster, std::string(file))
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
