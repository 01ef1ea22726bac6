// Stages on one ExecutionContext: cancellation from another thread, progress, and the
// threads chiaro starts (docs/threads.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/rng.h"
#include "chiaro/material/brightness.h"
#include "chiaro/material/mesh_colors.h"
#include "chiaro/material/shading_curve.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/soften/soften.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {

PatternParams pattern_params(int w, int h, int iterations) {
  PatternParams p;
  p.width = w;
  p.height = h;
  p.max_iterations = iterations;
  return p;
}

// The built-in scene plus a soup of `triangles` small random triangles (enough for Embree
// to build its BVH in parallel).
Scene big_scene(int triangles) {
  Scene s = builtin_scene();
  SceneObject soup;
  soup.name = "soup";
  soup.source = "primitive:soup";
  Rng rng(11);
  for (int t = 0; t < triangles; ++t) {
    const float x = float(rng.uniform() * 4 - 2), y = float(rng.uniform() * 2), z = float(rng.uniform() * 4 - 2);
    const auto base = std::uint32_t(soup.mesh.vertices.size());
    soup.mesh.vertices.push_back({x, y, z});
    soup.mesh.vertices.push_back({x + 0.02f, y, z});
    soup.mesh.vertices.push_back({x, y + 0.02f, z + 0.01f});
    soup.mesh.triangles.push_back({base, base + 1, base + 2});
  }
  ensure_normals(soup.mesh);
  s.objects.push_back(std::move(soup));
  return s;
}

RenderOptions small_render(int w, int h) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.spp = 1;
  return o;
}

bool monotonic_to_one(const std::vector<double>& f) {
  if (f.empty() || f.back() != 1.0) return false;
  for (std::size_t i = 1; i < f.size(); ++i) {
    if (f[i] < f[i - 1] || f[i] < 0.0 || f[i] > 1.0) return false;
  }
  return true;
}

// Samples the number of this process's threads (entries of /proc/self/task) every
// millisecond on a thread of its own, which is itself one of them.
class ThreadCounter {
 public:
  ThreadCounter() : thread_([this] {
    while (!stop_.load()) {
      peak_.store(std::max(peak_.load(), test::process_threads()));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }) {}
  ~ThreadCounter() { finish(); }
  int finish() {
    if (thread_.joinable()) {
      stop_.store(true);
      thread_.join();
    }
    return peak_.load();
  }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<int> peak_{0};
  std::thread thread_;
};

}  // namespace

// Another thread cancels while run() iterates: run() returns Interrupted within one
// iteration of the request, and the reference is complete and consistent.
TEST(Cancel, OptimiserStopsWithinOneIterationOfARequestFromAnotherThread) {
  PatternOptimizer opt(builtin_guide(96, 96), {test::square_shape()}, pattern_params(96, 96, 1000000),
                       test::context(2));
  CancelToken token;
  Job job;
  job.cancel = &token;
  std::atomic<int> iterations{0};
  std::atomic<int> at_request{-1};
  std::thread canceller([&] {
    while (iterations.load() < 5) std::this_thread::yield();
    at_request.store(iterations.load());  // iterations complete when the request is made
    token.request();
  });
  const StopReason why = opt.run([&](const IterationStats& s) { iterations.store(s.iteration); }, job);
  canceller.join();
  EXPECT_EQ(why, StopReason::Interrupted);
  EXPECT_GE(opt.iterations(), 5);
  // The iteration running when the request came finishes; no further one starts.
  EXPECT_LE(opt.iterations(), at_request.load() + 1);
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
}

TEST(Cancel, OptimiserCancelledBeforeRunDoesNoIteration) {
  PatternOptimizer opt(builtin_guide(64, 64), {test::square_shape()}, pattern_params(64, 64, 100), test::context(1));
  CancelToken token;
  token.request();
  Job job;
  job.cancel = &token;
  EXPECT_EQ(opt.run({}, job), StopReason::Interrupted);
  EXPECT_EQ(opt.iterations(), 0);
}

TEST(Progress, OptimiserFractionsRiseToOneOnTheCallingThread) {
  PatternOptimizer opt(builtin_guide(64, 64), {test::square_shape()}, pattern_params(64, 64, 20), test::context(2));
  std::vector<double> f;
  std::vector<std::string> messages;
  bool other_thread = false;
  const auto self = std::this_thread::get_id();
  Job job;
  job.progress = [&](double x, std::string_view m) {
    f.push_back(x);
    messages.emplace_back(m);
    other_thread |= std::this_thread::get_id() != self;
  };
  EXPECT_EQ(opt.run({}, job), StopReason::MaxIterations);
  ASSERT_EQ(f.size(), 21u);  // one per iteration, then the end
  EXPECT_TRUE(monotonic_to_one(f));
  EXPECT_DOUBLE_EQ(f[9], 10.0 / 20.0);  // after iteration 10 of 20
  EXPECT_EQ(messages[0].rfind("iteration 1 z=", 0), 0u) << messages[0];
  EXPECT_FALSE(other_thread);
}

// A render cancelled while it runs keeps the rows done: a prefix of rows equal to
// the full render's, the rest 0; rows_done says how many.
TEST(Cancel, RenderStopsWithinOneRowAndKeepsTheRowsDone) {
  const Scene scene = builtin_scene();
  Renderer r(scene, test::context(2));
  const RenderOptions o = small_render(128, 1000);
  const View view = camera_view(scene.cameras.front(), o.width, o.height);
  RenderStats full_stats;
  const Image full = r.render(view, o, nullptr, &full_stats);
  EXPECT_TRUE(full_stats.complete);
  EXPECT_EQ(full_stats.rows_done, o.height);

  // The request comes from the progress callback once 16 rows are reported (deterministic:
  // a separate cancelling thread could be starved on a loaded machine until the render ends).
  CancelToken token;
  std::atomic<int> at_request{-1};
  Job job;
  job.cancel = &token;
  job.progress = [&](double f, std::string_view) {
    const int reported = int(f * o.height + 0.5);
    if (reported >= 16 && at_request.load() < 0) {
      at_request.store(reported);
      token.request();
    }
  };
  RenderStats stats;
  const Image part = r.render(view, o, nullptr, &stats, job);
  EXPECT_FALSE(stats.complete);
  EXPECT_GE(stats.rows_done, at_request.load());
  // Rows under way when the request came finish (at most a band of 4 rows per thread
  // had started); none starts after it.
  EXPECT_LE(stats.rows_done, at_request.load() + 4 * 2);
  EXPECT_LT(stats.rows_done, o.height);
  const std::size_t row = std::size_t(o.width) * kAovChannels;
  const std::size_t kept = std::size_t(stats.rows_done) * row;
  ASSERT_EQ(part.pixels.size(), full.pixels.size());
  EXPECT_EQ(std::memcmp(part.pixels.data(), full.pixels.data(), kept * sizeof(float)), 0);
  for (std::size_t i = kept; i < part.pixels.size(); ++i) ASSERT_EQ(part.pixels[i], 0.0f) << i;
  EXPECT_LT(stats.primary_rays, full_stats.primary_rays);
}

// Requested on the calling thread after the first band: no row of the next band starts
// (each polls the token), so exactly the first band is kept.
TEST(Cancel, RenderCancelledInItsProgressCallbackKeepsExactlyTheRowsReported) {
  const Scene scene = builtin_scene();
  Renderer r(scene, test::context(2));
  const RenderOptions o = small_render(32, 100);
  CancelToken token;
  Job job;
  job.cancel = &token;
  int first = -1;
  job.progress = [&](double f, std::string_view) {
    if (first < 0) first = int(f * o.height + 0.5);
    token.request();
  };
  RenderStats stats;
  (void)r.render(camera_view(scene.cameras.front(), o.width, o.height), o, nullptr, &stats, job);
  EXPECT_EQ(first, 4 * 2);  // a band: 4 rows per thread
  EXPECT_EQ(stats.rows_done, first);
  EXPECT_FALSE(stats.complete);
  // Cancelled before it starts: nothing rendered, all zero.
  RenderStats none;
  const Image empty = r.render(camera_view(scene.cameras.front(), o.width, o.height), o, nullptr, &none, job);
  EXPECT_EQ(none.rows_done, 0);
  EXPECT_EQ(none.primary_rays, 0u);
  for (float v : empty.pixels) ASSERT_EQ(v, 0.0f);
}

// The same with a subset of the AOVs (5 channels a pixel, not kAovChannels): the rows after
// the band are cleared within the image, and the band kept is the full subset render's. (The
// clearing once counted kAovChannels a pixel: 8 rows of 25 floats start past the end of 16
// rows of 5, and it wrote out of bounds.)
TEST(Cancel, RenderOfAnAovSubsetCancelledInItsProgressCallbackClearsWithinTheImage) {
  const Scene scene = builtin_scene();
  Renderer r(scene, test::context(2));
  RenderOptions o = small_render(32, 16);
  o.aovs = kAovsBeauty | kAovsDepth;
  const View view = camera_view(scene.cameras.front(), o.width, o.height);
  const Image full = r.render(view, o, nullptr);
  ASSERT_EQ(full.channels, 5);
  CancelToken token;
  Job job;
  job.cancel = &token;
  job.progress = [&](double, std::string_view) { token.request(); };
  RenderStats stats;
  const Image part = r.render(view, o, nullptr, &stats, job);
  EXPECT_EQ(stats.rows_done, 4 * 2);  // the first band: 4 rows per thread
  EXPECT_FALSE(stats.complete);
  ASSERT_EQ(part.channels, 5);
  ASSERT_EQ(part.pixels.size(), full.pixels.size());
  const std::size_t kept = std::size_t(stats.rows_done) * std::size_t(o.width) * 5;
  bool lit = false;
  for (std::size_t i = 0; i < kept; ++i) {
    ASSERT_EQ(part.pixels[i], full.pixels[i]) << i;
    lit = lit || part.pixels[i] != 0.0f;
  }
  EXPECT_TRUE(lit);  // the band kept was rendered
  for (std::size_t i = kept; i < part.pixels.size(); ++i) ASSERT_EQ(part.pixels[i], 0.0f) << i;
}

TEST(Progress, RenderFractionsRiseToOne) {
  const Scene scene = builtin_scene();
  Renderer r(scene, test::context(2));
  const RenderOptions o = small_render(16, 50);
  std::vector<double> f;
  std::string last;
  Job job;
  job.progress = [&](double x, std::string_view m) {
    f.push_back(x);
    last = std::string(m);
  };
  RenderStats stats;
  (void)r.render(camera_view(scene.cameras.front(), o.width, o.height), o, nullptr, &stats, job);
  EXPECT_TRUE(monotonic_to_one(f));
  EXPECT_EQ(f.size(), 7u);  // bands of 8 rows: 8, 16, ..., 48, 50
  EXPECT_EQ(last, "row 50/50");
  EXPECT_TRUE(stats.complete);
}

TEST(Progress, SoftenFractionsRiseToOneAndCancelThrowsInterrupted) {
  SoftenParams p;
  p.layers = {{0.0, 1.0}, {0.5, 1.0}};
  Softener soft(p, 64, 64, test::context(2));
  ShapeInstance s;
  s.x = s.y = 0.5;
  s.layer = 1;
  std::vector<double> f;
  Job job;
  job.progress = [&](double x, std::string_view) { f.push_back(x); };
  const SoftMask plain = soft.render({test::square_shape()}, {s}, 0.25);
  const SoftMask watched = soft.render({test::square_shape()}, {s}, 0.25, false, job);
  EXPECT_EQ(watched.mask.pixels, plain.mask.pixels);
  EXPECT_TRUE(monotonic_to_one(f));
  EXPECT_EQ(f.size(), 3u);  // sharp layers, then one blur per layer
  CancelToken token;
  job.cancel = &token;
  job.progress = [&](double, std::string_view) { token.request(); };  // after the sharp layers
  try {
    (void)soft.render({test::square_shape()}, {s}, 0.25, false, job);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Interrupted);
    EXPECT_STREQ(e.what(), "soften: interrupted");
  }
  token.reset();
  job.progress = {};
  EXPECT_EQ(soft.render({test::square_shape()}, {s}, 0.25, false, job).mask.pixels, plain.mask.pixels);  // still usable
}

TEST(Progress, BrightnessFractionsRiseToOneAndCancelThrowsInterrupted) {
  TriangleMesh mesh = primitive_mesh("sphere");
  ensure_normals(mesh);
  const MeshColors samples = MeshColors::from_spacing(mesh, 0.004f);
  ASSERT_GT(samples.sample_count(), 4096u * 16 * 2);  // more than two bands of a 2-thread pool
  Lighting light;
  light.directional.push_back({});
  const ShadingCurve curve;
  std::vector<double> f;
  Job job;
  job.progress = [&](double x, std::string_view) { f.push_back(x); };
  const std::vector<float> plain = initialise_brightness(samples, curve, light, test::context(2).pool());
  EXPECT_EQ(initialise_brightness(samples, curve, light, test::context(2).pool(), job), plain);
  EXPECT_TRUE(monotonic_to_one(f));
  EXPECT_GE(f.size(), 3u);
  CancelToken token;
  job.cancel = &token;
  job.progress = [&](double, std::string_view) { token.request(); };
  EXPECT_THROW(initialise_brightness(samples, curve, light, test::context(2).pool(), job), Error);
}

// The thread-count contract (docs/threads.md). Counted: the entries of /proc/self/task,
// sampled every millisecond while the stages work. Allowed: the threads that existed
// before (the test binary's, shared test contexts included), the new context's
// threads() - 1 pool workers, the two host threads that drive the stages, and the
// counting thread itself. Embree's BVH build of 200,000 triangles and TBB add none.
TEST(Threads, TwoStagesOnOneTwoThreadContextStartNoMoreThreadsThanTheContextHas) {
  const Scene scene = big_scene(200000);
  const int before = test::process_threads();
  ThreadCounter counter;
  {
    ExecutionContext context(2);
    EXPECT_EQ(test::process_threads(), before + 1 + 1);  // its one worker, and the counter
    std::vector<ShapeInstance> concurrent_pattern, alone_pattern;
    Image concurrent_image, alone_image;
    auto optimise = [&](ExecutionContext& c, std::vector<ShapeInstance>& out) {
      PatternOptimizer opt(builtin_guide(128, 128), {test::square_shape()}, pattern_params(128, 128, 30), c);
      opt.run();
      out = opt.instances();
    };
    auto render_scene = [&](ExecutionContext& c, Image& out) {
      Renderer r(scene, c);
      const RenderOptions o = small_render(48, 48);
      out = r.render(camera_view(scene.cameras.front(), o.width, o.height), o, nullptr);
    };
    std::thread a([&] { optimise(context, concurrent_pattern); });
    std::thread b([&] { render_scene(context, concurrent_image); });
    a.join();
    b.join();
    const int peak = counter.finish();
    EXPECT_LE(peak, before + (context.threads() - 1) + 2 + 1);
    EXPECT_GE(peak, before + (context.threads() - 1) + 1);  // the counter saw the worker
    // Sharing a context changes no result.
    optimise(test::context(1), alone_pattern);
    render_scene(test::context(1), alone_image);
    ASSERT_EQ(concurrent_pattern.size(), alone_pattern.size());
    for (std::size_t i = 0; i < alone_pattern.size(); ++i) {
      EXPECT_EQ(concurrent_pattern[i].x, alone_pattern[i].x);
      EXPECT_EQ(concurrent_pattern[i].y, alone_pattern[i].y);
    }
    EXPECT_EQ(concurrent_image.pixels, alone_image.pixels);
  }
  // The context's worker is gone with it; nothing chiaro started stays behind.
  EXPECT_EQ(test::process_threads(), before);
}
