// photic_profile_frame scene.json [WxH] [frames] [threads]: renders a scene's frame(s) on one
// thread (or on as many as given, for ThreadSanitizer builds) and prints the counts and
// times, for valgrind --tool=callgrind, with no image output at all (the photic binary runs
// under valgrind too when it writes PNG, which needs no OpenImageIO; once it loads the image
// module, OpenImageIO pulls in libhwy, whose start-up uses rdtscp, which valgrind 3.19 does not
// decode).
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "cli/scene_setup.h"
#include "core/error.h"

int main(int argc, char** argv) {
  using namespace photic;
  if (argc < 2) {
    std::fprintf(stderr, "usage: photic_profile_frame scene.json [WxH] [frames] [threads]\n");
    return 2;
  }
  try {
    std::vector<std::string> overrides;
    if (argc > 2) cli::appendSizeOverrides(argv[2], overrides);
    const int frames = argc > 3 ? std::stoi(argv[3]) : 1;
    const int threads = argc > 4 ? std::stoi(argv[4]) : 1;
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(std::max(1, threads)));
    SceneDesc scene = parseSceneFile(argv[1], overrides);
    auto prepared = cli::prepareScene(scene);
    const Camera camera = cli::sceneCamera(scene, prepared->mesh);
    const RenderSettings settings = makeRenderSettings(scene, prepared->mesh.normalization);
    for (int f = 0; f < frames; ++f) {
      RenderStats stats;
      prepared->renderer->render(camera, settings, stats);
      std::printf("rays %llu cell_steps %llu iso_hits %llu render %.3f s\n", (unsigned long long)stats.rays,
                  (unsigned long long)stats.cellSteps, (unsigned long long)stats.isoHits, stats.seconds);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "photic_profile_frame: %s\n", e.what());
    return 2;
  }
  return 0;
}
