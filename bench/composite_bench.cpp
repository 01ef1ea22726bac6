// Benchmark of the composite stage (issue 6), Google Benchmark:
//   build/bin/composite_bench [--benchmark_repetitions=N]
// Five synthetic 4000x3000 RGB float exposures (12 MP each, in memory: no file I/O, no
// sRGB decoding) blended into one 12 MP image. Counters: MP/s = output megapixels per
// second (12 / time), input_MP/s = exposure megapixels per second (60 / time).
// - BM_Pyramid<regions>/T: an index mask's one-hot weights (5 irregular painted regions,
//   as `chiaro composite --mask` makes them), T threads.
// - BM_Pyramid<smooth>/T: smooth grey weights, every exposure non-zero everywhere (the
//   worst case: no row of any exposure can be skipped).
// - BM_Alpha<regions>/T: plain alpha blending of the same.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "chiaro/composite/blend.h"

using namespace chiaro;

namespace {

constexpr int kW = 4000, kH = 3000, kN = 5;

float hash01(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return float(x >> 8) * (1.0f / 16777216.0f);
}

struct Stack {
  std::vector<Image> exposures, regions, smooth;
};

const Stack& stack() {
  static const Stack s = [] {
    Stack st;
    for (int i = 0; i < kN; ++i) {
      Image e(kW, kH, 3);
      const float gain = 0.25f * float(1 << i) / 4.0f;
      for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
          const float base = 0.5f + 0.4f * std::sin(float(x) * 0.01f) * std::cos(float(y) * 0.013f);
          for (int c = 0; c < 3; ++c) {
            const std::uint32_t k = std::uint32_t((y * kW + x) * 3 + c) * 2654435761U + std::uint32_t(i);
            e.at(x, y, c) = gain * (base + 0.1f * hash01(k));
          }
        }
      }
      st.exposures.push_back(std::move(e));
    }
    // Painted regions: the exposure whose smooth "field" is largest.
    st.regions.assign(kN, Image(kW, kH, 1, 0.0f));
    st.smooth.assign(kN, Image(kW, kH, 1, 0.0f));
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        int best = 0;
        float best_v = -1e9f, sum = 0.0f, f[kN];
        for (int i = 0; i < kN; ++i) {
          f[i] = std::sin(float(x) * (0.0011f + 0.0003f * float(i)) + float(i)) +
                 std::cos(float(y) * (0.0013f + 0.0002f * float(i)) + 2.0f * float(i));
          if (f[i] > best_v) best_v = f[i], best = i;
          sum += f[i] = 0.05f + std::exp(f[i]);
        }
        st.regions[std::size_t(best)].at(x, y) = 1.0f;
        for (int i = 0; i < kN; ++i) st.smooth[std::size_t(i)].at(x, y) = f[i] / sum;
      }
    }
    return st;
  }();
  return s;
}

void run(benchmark::State& state, BlendMode mode, bool smooth) {
  const Stack& s = stack();
  ThreadPool pool(int(state.range(0)));
  const std::vector<Image>& weights = smooth ? s.smooth : s.regions;
  for (auto _ : state) {
    auto blender = make_blender(mode, kW, kH, 3, pool);
    for (int i = 0; i < kN; ++i) blender->add(s.exposures[std::size_t(i)], weights[std::size_t(i)]);
    Image out = blender->finish();
    benchmark::DoNotOptimize(out.pixels.data());
  }
  const double mp = double(kW) * kH / 1e6;
  state.counters["MP/s"] = benchmark::Counter(mp, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["input_MP/s"] = benchmark::Counter(mp * kN, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_PyramidRegions(benchmark::State& state) { run(state, BlendMode::Pyramid, false); }
void BM_PyramidSmooth(benchmark::State& state) { run(state, BlendMode::Pyramid, true); }
void BM_AlphaRegions(benchmark::State& state) { run(state, BlendMode::Alpha, false); }

}  // namespace

BENCHMARK(BM_PyramidRegions)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PyramidSmooth)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_AlphaRegions)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
