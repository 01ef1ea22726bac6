// Benchmark of `chiaro animate` (issue 4), Google Benchmark:
//   build/bin/animate_bench [--benchmark_repetitions=N]
// Frames per second at 1024^2 with 2 soft layers and 1000 instances: one frame = the
// breeze advanced one step + the soft mask rendered (masks only), and the same plus the
// frame written as an 8-bit PNG (end to end). The same at 4096^2 with 3600 instances (what
// a default pattern has at any size since cell_size, issue 26; targets there: >= 2 masks/s,
// >= 1 frame/s to PNG): --benchmark_filter=4096. MasksReused: the masks rendered into one
// SoftMask (Softener::render_into, no allocation per frame), as a host that keeps its
// frame's buffer gets them; its /1 run (one thread) against /2 shows the serial part.
// Every run renders one untimed frame first (the first frame of an animation); at 4096^2
// each run times 4 frames (one frame, 0.4-0.9 s, would be one sample), so a figure is a
// steady frame's.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "chiaro/core/image.h"
#include "chiaro/core/rng.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/soften/soften.h"

using namespace chiaro;

namespace {

struct Scene {
  std::vector<ShapeInstance> base;
  SoftenParams soften;
  MotionParams motion;
  explicit Scene(int instances) {
    soften.plane_width = 4.0;
    soften.layers = {{3.0, 1.0}, {8.0, 1.0}};
    Rng rng(5);
    for (int i = 0; i < instances; ++i) {
      ShapeInstance s;
      s.x = rng.uniform();
      s.y = rng.uniform();
      s.rot_z = rng.uniform(-180, 180);
      s.scale = rng.uniform(0.5, 2.0);
      base.push_back(s);
    }
    assign_layers_and_colours(base, soften, 1);
  }
};

void run(benchmark::State& state, bool png, int size = 1024, int instances = 1000, bool reuse = false) {
  Scene scene(instances);
  ExecutionContext context(int(state.range(0)));
  BreezeMotion breeze(scene.base, 1.0, scene.motion, 1);
  Softener softener(scene.soften, size, size, context);
  const std::vector<ElementalShape> shapes{builtin_leaf()};
  const auto dir = std::filesystem::temp_directory_path() / "chiaro-animate-bench";
  std::filesystem::create_directories(dir);
  SoftMask m;
  // One frame before the clock starts, as an animation's first frame: it touches the
  // Softener's scratch (the layers' counts) for the first time, which the frames after it
  // reuse. Without it a run of one iteration (what a 4096^2 frame gets) timed that frame.
  breeze.advance();
  m = softener.render(shapes, breeze.instances(), 0.04);
  for (auto _ : state) {
    breeze.advance();
    if (reuse) {
      softener.render_into(m, shapes, breeze.instances(), 0.04);
    } else {
      m = softener.render(shapes, breeze.instances(), 0.04);
    }
    if (png) write_image((dir / "frame.png").string(), m.mask);
    benchmark::DoNotOptimize(m.mask.pixels.data());
  }
  state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}

void BM_AnimateMasks1024(benchmark::State& state) { run(state, false); }
void BM_AnimateToPng1024(benchmark::State& state) { run(state, true); }
void BM_AnimateMasks4096(benchmark::State& state) { run(state, false, 4096, 3600); }
void BM_AnimateToPng4096(benchmark::State& state) { run(state, true, 4096, 3600); }
void BM_AnimateMasksReused4096(benchmark::State& state) { run(state, false, 4096, 3600, true); }

}  // namespace

BENCHMARK(BM_AnimateMasks1024)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_AnimateToPng1024)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_AnimateMasks4096)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);
BENCHMARK(BM_AnimateToPng4096)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);
BENCHMARK(BM_AnimateMasksReused4096)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);

BENCHMARK_MAIN();
