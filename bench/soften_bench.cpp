// Benchmark of the soften stage (issue 3), Google Benchmark:
//   build/bin/soften_bench [--benchmark_repetitions=N]
// - BM_ConvolveLayer/N: one N x N layer convolved with a precomputed kernel spectrum
//   (plans and spectrum made once, as in an animation), zero-padded edges, disk of 21 px.
// - BM_ThreeLayerMask1024: a 3-layer 1024^2 mask end to end from a 3000-instance pattern:
//   render of the sharp layers + convolution + combine.
#include <benchmark/benchmark.h>

#include "chiaro/core/rng.h"
#include "chiaro/soften/convolver.h"
#include "chiaro/soften/kernel.h"
#include "chiaro/soften/soften.h"

using namespace chiaro;

static void BM_ConvolveLayer(benchmark::State& state) {
  const int n = int(state.range(0));
  ThreadPool pool(int(state.range(1)));
  Convolver conv(n, n, disk_kernel(21.0), EdgeMode::Zero, pool);
  std::vector<float> img(std::size_t(n) * n);
  Rng rng(1);
  for (float& v : img) v = rng.uniform() < 0.5 ? 0.0f : 1.0f;
  std::vector<float> out(img.size());
  for (auto _ : state) {
    conv.convolve(img.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["fft_size"] = conv.padded_width();
}
BENCHMARK(BM_ConvolveLayer)->Args({512, 2})->Args({1024, 2})->Args({2048, 2})->Args({1024, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_ThreeLayerMask1024(benchmark::State& state) {
  ExecutionContext context(int(state.range(0)));
  SoftenParams p;
  p.plane_width = 4.0;
  p.layers = {{2.0, 1.0}, {5.0, 1.0}, {9.0, 1.0}};  // kernels of 11, 28 and 50 px at 1024
  std::vector<ShapeInstance> inst;
  Rng rng(2);
  for (int i = 0; i < 3000; ++i) {
    ShapeInstance s;
    s.x = rng.uniform();
    s.y = rng.uniform();
    s.rot_z = rng.uniform(-180, 180);
    s.rot_x = rng.uniform(-30, 30);
    s.scale = rng.uniform(0.5, 2.0);
    inst.push_back(s);
  }
  assign_layers_and_colours(inst, p, 1);
  Softener softener(p, 1024, 1024, context);
  const std::vector<ElementalShape> shapes{builtin_leaf()};
  for (auto _ : state) {
    SoftMask m = softener.render(shapes, inst, 0.04);
    benchmark::DoNotOptimize(m.mask.pixels.data());
  }
}
BENCHMARK(BM_ThreeLayerMask1024)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
