// Benchmark of the interpolative material library (issue 7), Google Benchmark:
//   build/bin/material_bench [--benchmark_repetitions=N]
// On two copies of ../shared/data/meshes/odedstein_lionstatue.obj (the second translated
// by 1.5 bounding-box widths along x):
// - BM_BrushDab: one dab (radius 5% of one lion's bounding-box diagonal, alternately
//   increase and decrease, centres cycling over 64 sample positions) on ~1 M samples.
// - BM_BrightnessInit/T: f_s(n·l) for every sample (~1 M), a sun and a point light, no
//   occlusion (the visibility functor empty), T threads.
// - BM_BuildMeshColors: building the samples (welding, layout, positions, normals, grid).
// Every benchmark is skipped (with a message) when the data is absent.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "chiaro/core/mesh.h"
#include "chiaro/core/rng.h"
#include "chiaro/core/thread_pool.h"
#include "chiaro/material/brightness.h"
#include "chiaro/material/brush.h"
#include "chiaro/material/mesh_colors.h"
#include "chiaro/material/shading_curve.h"

using namespace chiaro;

namespace {

constexpr std::size_t kTargetSamples = 1'000'000;

struct Scene {
  TriangleMesh mesh;
  float diagonal = 0;  ///< of one lion
  float spacing = 0;
  std::unique_ptr<MeshColors> samples;
};

// nullptr when the data is absent.
const Scene* scene() {
  static std::unique_ptr<Scene> s = []() -> std::unique_ptr<Scene> {
    const std::string path = std::string(CHIARO_SHARED_DATA) + "/meshes/odedstein_lionstatue.obj";
    if (!std::filesystem::exists(path)) return nullptr;
    auto out = std::make_unique<Scene>();
    const TriangleMesh lion = load_mesh(path);
    Vec3 lo = lion.vertices[0], hi = lion.vertices[0];
    for (const Vec3& v : lion.vertices) {
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
    }
    out->diagonal = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    out->mesh = lion;
    const float shift = 1.5f * (hi[0] - lo[0]);
    const auto base = std::uint32_t(lion.vertices.size());
    for (Vec3 v : lion.vertices) out->mesh.vertices.push_back({v[0] + shift, v[1], v[2]});
    for (const auto& t : lion.triangles) out->mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    // A spacing giving about kTargetSamples samples: a first guess from the area, then
    // one correction by the square root of the ratio.
    float h = float(std::sqrt(out->mesh.area() * 1.6 / double(kTargetSamples)));
    for (int pass = 0; pass < 2; ++pass) {
      const MeshColors trial = MeshColors::from_spacing(out->mesh, h);
      const double ratio = double(trial.sample_count()) / double(kTargetSamples);
      if (std::abs(ratio - 1.0) < 0.15) break;
      h *= float(std::sqrt(ratio));
    }
    out->spacing = h;
    out->samples = std::make_unique<MeshColors>(MeshColors::from_spacing(out->mesh, h));
    return out;
  }();
  return s.get();
}

Lighting sun_and_lamp(const Scene& s) {
  Lighting l;
  l.directional.push_back({{-0.3f, -1.0f, -0.4f}, 0.9f, {}});
  l.points.push_back({{0.0f, s.diagonal, s.diagonal}, 0.5f * s.diagonal * s.diagonal, true});
  return l;
}

}  // namespace

static void BM_BrushDab(benchmark::State& state) {
  const Scene* s = scene();
  if (!s) {
    state.SkipWithError("../shared/data/meshes/odedstein_lionstatue.obj not found: skipped");
    return;
  }
  MeshColors mc = *s->samples;
  std::fill(mc.values().begin(), mc.values().end(), 0.5f);
  Rng rng(1);
  std::vector<Vec3> centres;
  for (int i = 0; i < 64; ++i) centres.push_back(mc.positions()[rng.uniform_int(mc.sample_count())]);
  const float radius = 0.05f * s->diagonal;
  std::size_t k = 0, touched = 0;
  for (auto _ : state) {
    const BrushMode mode = (k / centres.size()) % 2 == 0 ? BrushMode::Increase : BrushMode::Decrease;
    touched += apply_dab(mc, {}, centres[k % centres.size()], radius, mode, 0.1f, 0.5f);
    ++k;
  }
  state.counters["samples"] = double(mc.sample_count());
  state.counters["triangles"] = double(s->mesh.triangles.size());
  state.counters["changed_per_dab"] = double(touched) / double(std::max<std::size_t>(k, 1));
}
BENCHMARK(BM_BrushDab)->Unit(benchmark::kMicrosecond)->UseRealTime();

static void BM_BrightnessInit(benchmark::State& state) {
  const Scene* s = scene();
  if (!s) {
    state.SkipWithError("../shared/data/meshes/odedstein_lionstatue.obj not found: skipped");
    return;
  }
  ThreadPool pool(int(state.range(0)));
  const Lighting light = sun_and_lamp(*s);
  const ShadingCurve curve = ShadingCurve::smooth();
  for (auto _ : state) {
    std::vector<float> v = initialise_brightness(*s->samples, curve, light, pool);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["samples"] = double(s->samples->sample_count());
}
BENCHMARK(BM_BrightnessInit)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_BuildMeshColors(benchmark::State& state) {
  const Scene* s = scene();
  if (!s) {
    state.SkipWithError("../shared/data/meshes/odedstein_lionstatue.obj not found: skipped");
    return;
  }
  std::size_t n = 0;
  for (auto _ : state) {
    MeshColors mc = MeshColors::from_spacing(s->mesh, s->spacing);
    n = mc.sample_count();
    benchmark::DoNotOptimize(mc.values().data());
  }
  state.counters["samples"] = double(n);
  state.counters["spacing"] = double(s->spacing);
}
BENCHMARK(BM_BuildMeshColors)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
