// The shot pull-back (render/shot.h) on the built-in demo scene: seconds for the scene,
// the BVH and the pull-back itself (issue 27: <= 1 s at 1920x1080, 1 spp).
//
//   shot_bench [--size WxH] [--spp N] [--mask N] [--threads N] [--repeat N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "chiaro/core/guide.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/render/shot.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

int main(int argc, char** argv) {
  int w = 1920, h = 1080, spp = 1, mask = 1024, threads = 0, repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--size")) std::sscanf(argv[i + 1], "%dx%d", &w, &h);
    else if (!std::strcmp(argv[i], "--spp")) spp = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--mask")) mask = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeat")) repeat = std::atoi(argv[i + 1]);
  }
  auto t = std::chrono::steady_clock::now();
  Scene scene = builtin_scene();
  const double load = seconds_since(t);
  ExecutionContext context(threads);
  t = std::chrono::steady_clock::now();
  Renderer renderer(scene, context);
  const double bvh = seconds_since(t);
  const Image painting = builtin_guide(w, h);
  ShotOptions o;
  o.mask_width = o.mask_height = mask;
  o.width = w;
  o.height = h;
  o.spp = spp;
  std::printf("shot_bench: built-in scene, camera %dx%d, %d spp, mask %dx%d, %d threads\n", w, h, spp, mask, mask,
              renderer.threads());
  std::printf("  scene %.4f s, BVH %.4f s\n", load, bvh);
  {  // for comparison: a render of the same view (the sun AOVs only), no mask
    RenderOptions ro;
    ro.width = w;
    ro.height = h;
    ro.spp = spp;
    ro.aovs = kAovsSun | kAovsSunUnmasked;
    double best = 1e9, cpu = 1e9;
    for (int r = 0; r < repeat; ++r) {
      t = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      (void)renderer.render(camera_view(scene.cameras.front(), w, h), ro, nullptr);
      cpu = std::min(cpu, double(std::clock() - c0) / CLOCKS_PER_SEC);
      best = std::min(best, seconds_since(t));
    }
    std::printf("  render (sun AOVs, for comparison): %.3f s wall, %.3f s CPU (best of %d)\n", best, cpu, repeat);
  }
  for (int framed = 0; framed < 2; ++framed) {
    scene.sun.plane_given = framed == 0;
    double best = 1e9, cpu = 1e9;
    std::size_t samples = 0;
    for (int r = 0; r < repeat; ++r) {
      t = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();  // CPU seconds of the process, all threads
      const ShotGuide g = shot_guide(renderer, scene.cameras.front(), painting, o);
      cpu = std::min(cpu, double(std::clock() - c0) / CLOCKS_PER_SEC);
      best = std::min(best, seconds_since(t));
      samples = g.samples;
    }
    std::printf("  pull-back (%s): %.3f s wall, %.3f s CPU (best of %d), %zu sunlit samples\n",
                framed == 0 ? "scene plane" : "framed on the camera", best, cpu, repeat, samples);
  }
  return 0;
}
