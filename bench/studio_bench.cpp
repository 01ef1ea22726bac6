// The studio's model against the library it drives (bench/RESULTS.md, "Issue 13 — studio").
//
//   studio_bench [--threads N] [--rounds R]
//
// 1. Optimiser iterations/s: the same optimisation (built-in guide, 512x512, defaults, 400
//    iterations) run by PatternOptimizer::run directly and by an interactive Studio (its
//    worker thread, publishing the document at 60 Hz, and a thread standing for the UI that
//    takes a snapshot every 1/60 s), alternately A B A B, R rounds; wall time from the start
//    (guide, shapes, optimiser construction) to the last iteration.
// 2. Guide stroke -> re-optimised light in that region: a stroke with "reoptimise": 30 on
//    a 512x512 project, from submit() to the end of its run (median of 10 strokes).
// 3. Soft preview: the soft mask of the pattern at 1024x1024 after a [soften] change, by a
//    new Softener and by one kept and given the change (Softener::set_params, as the app's
//    preview does), alternately, median of 5 each.
// 4. Breeze playback: soft 512x512 frames per second of PatternAnimation (96 frames).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/core/context.h"
#include "chiaro/motion/animation.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/soften/outputs.h"
#include "chiaro/soften/soften.h"
#include "chiaro/studio/studio.h"

using namespace chiaro;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

constexpr int kIterations = 400;

double direct_run(ExecutionContext& ctx) {
  PatternParams params;
  params.max_iterations = kIterations;
  const double t0 = now_s();
  PatternAssembly a = assemble_pattern(kBuiltinGuide, {kBuiltinLeaf}, params);
  PatternOptimizer opt(std::move(a.guide.image), std::move(a.shapes), a.params, ctx);
  opt.run();
  return kIterations / (now_s() - t0);
}

double studio_run(ExecutionContext& ctx, const std::string& dir) {
  fs::remove_all(dir);
  studio::Studio s(dir, ctx);
  s.submit({{"do", "load_guide"}, {"path", kBuiltinGuide}});
  s.submit({{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", kIterations}});
  s.wait_idle();
  std::atomic<bool> done{false};
  std::thread ui([&] {
    studio::Document d;
    while (!done) {
      s.snapshot(d);
      std::this_thread::sleep_for(std::chrono::microseconds(16667));
    }
  });
  const double t0 = now_s();
  s.submit({{"do", "start"}});
  s.wait_idle();
  const double rate = kIterations / (now_s() - t0);
  done = true;
  ui.join();
  return rate;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, rounds = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--threads") threads = std::atoi(argv[i + 1]);
    if (a == "--rounds") rounds = std::atoi(argv[i + 1]);
  }
  ExecutionContext ctx(threads);
  const std::string dir = (fs::temp_directory_path() / "chiaro-studio-bench").string();
  std::printf("threads %d\n", ctx.threads());

  std::vector<double> direct, studio;
  for (int r = 0; r < rounds; ++r) {
    direct.push_back(direct_run(ctx));
    studio.push_back(studio_run(ctx, dir));
    std::printf("round %d: PatternOptimizer::run %.1f it/s, Studio %.1f it/s\n", r + 1, direct.back(), studio.back());
  }
  std::printf("iterations/s median: direct %.1f, studio %.1f (studio/direct %.3f)\n", median(direct), median(studio),
              median(studio) / median(direct));

  // 2. Stroke -> re-optimised region.
  {
    fs::remove_all(dir);
    studio::Studio s(dir, ctx);
    s.submit({{"do", "load_guide"}, {"path", kBuiltinGuide}});
    s.submit({{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 200}});
    s.submit({{"do", "start"}});
    s.wait_idle();
    std::vector<double> t;
    for (int i = 0; i < 10; ++i) {
      const double x = 100 + 30 * i;
      const double t0 = now_s();
      s.submit({{"do", "stroke"}, {"points", {{x, 300}, {x + 20, 340}}}, {"size", 40}, {"value", i % 2 ? 1.0 : 0.0},
                {"reoptimise", 30}});
      s.wait_idle();
      t.push_back(now_s() - t0);
    }
    s.submit({{"do", "save"}});
    s.wait_idle();
    studio::Document d;
    s.snapshot(d);
    std::printf("stroke -> re-optimised region (30 iterations, 512x512): median %.3f s, max %.3f s%s\n", median(t),
                *std::max_element(t.begin(), t.end()), d.message.empty() ? "" : (" [" + d.message + "]").c_str());
  }

  // 3. Soft preview at 1024^2 and 4. breeze playback at 512^2, of the pattern just made.
  {
    const Pattern p = load_pattern(studio::ProjectPaths(dir).pattern);
    std::vector<double> fresh, kept;
    SoftenParams sp;
    Softener softener(sp, 1024, 1024, ctx);  // the app's preview keeps one (apps/studio/workers.cpp)
    for (int i = 0; i < 5; ++i) {
      for (int k = 0; k < 2; ++k) {  // alternately: a new Softener, then the kept one
        sp.sun_diameter = 0.5 + 0.01 * (2 * i + k);  // a [soften] change
        std::vector<ShapeInstance> inst = p.instances;
        const double t0 = now_s();
        if (k == 0) {
          (void)soften_pattern(sp, p, inst, 1024, 1024, ctx);
        } else {
          softener.set_params(sp);
          (void)soften_pattern(softener, p, inst);
        }
        (k == 0 ? fresh : kept).push_back(now_s() - t0);
      }
    }
    std::printf("soft preview 1024x1024 (%zu instances, 2 layers): median %.3f s with a new Softener, %.3f s with the "
                "kept one (set_params)\n",
                p.instances.size(), median(fresh), median(kept));

    MotionParams mp;
    PatternAnimation anim(p, mp, sp, 512, 512, ctx);
    const double t0 = now_s();
    for (int f = 1; f <= 96; ++f) anim.frame(f);
    std::printf("breeze playback 512x512 soft: %.1f frames/s\n", 96 / (now_s() - t0));
  }
  fs::remove_all(dir);
  return 0;
}
