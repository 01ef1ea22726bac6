// PatternAnimation (motion/animation.h): frames -> masks, as `chiaro animate` renders them.
#include <gtest/gtest.h>

#include "chiaro/core/error.h"
#include "chiaro/motion/animation.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/coverage.h"
#include "helpers.h"

using namespace chiaro;

namespace {

Pattern small_pattern() {
  PatternParams params;
  params.width = 64;
  params.height = 48;
  params.max_iterations = 10;
  PatternAssembly a = assemble_pattern(kBuiltinGuide, {kBuiltinLeaf}, params);
  PatternOptimizer opt(std::move(a.guide.image), std::move(a.shapes), a.params, test::context(1));
  const StopReason why = opt.run();
  return make_pattern(opt, a.guide.info, why);
}

SoftenParams small_soften() {
  SoftenParams s;
  s.plane_width = 2.0;
  s.layers = {{1.0, 0.5}, {3.0, 0.5}};
  return s;
}

MotionParams short_motion() {
  MotionParams m;
  m.frames = 60;
  m.length = 12;
  return m;
}

}  // namespace

TEST(PatternAnimation, FramesAreTheBreezeThroughTheSoftener) {
  const Pattern pattern = small_pattern();
  ASSERT_FALSE(pattern.instances.empty());
  ExecutionContext context(2);
  PatternAnimation animation(pattern, short_motion(), small_soften(), 64, 48, context);
  EXPECT_TRUE(animation.soft());
  EXPECT_EQ(animation.last_frame(), 12);
  EXPECT_EQ(animation.current_frame(), 0);
  EXPECT_EQ(animation.motion().fps, short_motion().fps);
  EXPECT_EQ(animation.motion().shot_length(), 12);
  // By hand, as the CLI did before: assign layers, move, soften.
  std::vector<ShapeInstance> base = pattern.instances;
  assign_layers_and_colours(base, small_soften(), pattern.params.seed);
  EXPECT_EQ(animation.base(), base);
  BreezeMotion breeze(base, 64.0 / 48.0, short_motion(), pattern.params.seed);
  Softener softener(small_soften(), 64, 48, context);
  EXPECT_EQ(animation.signal_names(), breeze.signal_names());
  for (int f = 1; f <= 6; ++f) {
    breeze.seek(f);
    const AnimationFrame frame = animation.frame(f);
    EXPECT_EQ(frame.number, f);
    EXPECT_EQ(frame.instances, breeze.instances());
    EXPECT_EQ(frame.excitations, breeze.signal_values());
    ASSERT_EQ(frame.mask.pixels, softener.render(pattern.shapes, breeze.instances(), pattern.params.shape_size).mask.pixels);
  }
  // Without the mask: the motion only.
  const AnimationFrame no_mask = animation.frame(8, false);
  EXPECT_TRUE(no_mask.mask.empty());
  breeze.seek(8);
  EXPECT_EQ(no_mask.instances, breeze.instances());
  EXPECT_EQ(animation.current_frame(), 8);
  EXPECT_EQ(animation.groups(), breeze.groups());
}

TEST(PatternAnimation, ACancelledJobStopsTheMaskNotTheMotion) {
  const Pattern pattern = small_pattern();
  ExecutionContext context(1);
  PatternAnimation animation(pattern, short_motion(), small_soften(), 64, 48, context);
  CancelToken token;
  token.request();
  Job job;
  job.cancel = &token;
  try {
    animation.frame(5, true, job);
    ADD_FAILURE() << "a cancelled job rendered a mask";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Interrupted);
  }
  EXPECT_EQ(animation.current_frame(), 5);  // the breeze moved; the next call renders frame 5 whole
  PatternAnimation fresh(pattern, short_motion(), small_soften(), 64, 48, context);
  EXPECT_EQ(animation.frame(5).mask.pixels, fresh.frame(5).mask.pixels);
  EXPECT_TRUE(animation.frame(6, false, job).mask.empty());  // no mask: nothing to cancel
}

TEST(PatternAnimation, AnyOrderGivesTheSameFrames) {
  const Pattern pattern = small_pattern();
  ExecutionContext one(1), two(2);
  PatternAnimation forward(pattern, short_motion(), small_soften(), 64, 48, one);
  PatternAnimation jumping(pattern, short_motion(), small_soften(), 64, 48, two);
  const Image f9 = jumping.frame(9).mask;
  const Image f3 = jumping.frame(3).mask;  // back: the breeze restarts
  EXPECT_EQ(forward.frame(3).mask.pixels, f3.pixels);
  EXPECT_EQ(forward.frame(9).mask.pixels, f9.pixels);
  EXPECT_EQ(jumping.frame(0).instances, jumping.base());  // frame 0: at rest
}

TEST(PatternAnimation, SharpMasksAndBadInput) {
  const Pattern pattern = small_pattern();
  ExecutionContext pool(1);
  PatternAnimation sharp(pattern, short_motion(), std::nullopt, 32, 24, pool);
  EXPECT_FALSE(sharp.soft());
  EXPECT_EQ(sharp.base(), pattern.instances);  // no layers assigned
  const AnimationFrame f = sharp.frame(4);
  EXPECT_EQ(f.mask.pixels,
            render_mask(pattern.shapes, f.instances, PlaneFrame{32, 24, pattern.params.shape_size, pattern.params.wrap}).pixels);
  EXPECT_THROW(sharp.frame(-1), Error);
  EXPECT_THROW(PatternAnimation(pattern, short_motion(), std::nullopt, 0, 24, pool), Error);
  MotionParams bad = short_motion();
  bad.fps = -1;
  EXPECT_THROW(PatternAnimation(pattern, bad, std::nullopt, 32, 24, pool), Error);
  SoftenParams huge = small_soften();
  huge.layers = {{1000.0, 1.0}};  // a kernel larger than the mask
  EXPECT_THROW(PatternAnimation(pattern, short_motion(), huge, 32, 24, pool), Error);
}

TEST(PatternAnimation, TheLoopReportsProgressAndStopsWhenCancelled) {
  const Pattern pattern = small_pattern();
  ExecutionContext context(2);
  PatternAnimation animation(pattern, short_motion(), small_soften(), 32, 24, context);
  PatternAnimation reference(pattern, short_motion(), small_soften(), 32, 24, context);
  std::vector<std::pair<double, std::string>> reports;
  Job job;
  job.progress = [&](double f, std::string_view m) { reports.emplace_back(f, std::string(m)); };
  std::vector<int> seen;
  const std::vector<int> frames{1, 2, 4, 7};
  const std::size_t n = animate_frames(
      animation, frames,
      [&](const AnimationFrame& f) {
        seen.push_back(f.number);
        EXPECT_EQ(f.mask.empty(), f.number == 4);
        if (!f.mask.empty()) {
          EXPECT_EQ(f.mask.pixels, reference.frame(f.number).mask.pixels);
        }
      },
      [](int f) { return f != 4; }, job);
  EXPECT_EQ(n, 4u);
  EXPECT_EQ(seen, frames);
  ASSERT_EQ(reports.size(), 4u);
  EXPECT_EQ(reports[0], std::make_pair(0.25, std::string("frame 1")));
  EXPECT_EQ(reports[3], std::make_pair(1.0, std::string("frame 7")));
  // Cancelled during frame 2: frames 1 and 2 are complete, nothing after.
  CancelToken cancel;
  Job cancellable;
  cancellable.cancel = &cancel;
  PatternAnimation again(pattern, short_motion(), std::nullopt, 32, 24, context);
  seen.clear();
  const std::size_t m = animate_frames(again, {1, 2, 3, 4}, [&](const AnimationFrame& f) {
    seen.push_back(f.number);
    if (f.number == 2) cancel.request();
  }, {}, cancellable);
  EXPECT_EQ(m, 2u);
  EXPECT_EQ(seen, (std::vector<int>{1, 2}));
  // Cancelled before it starts: nothing; no frames: 1.0 reported.
  EXPECT_EQ(animate_frames(again, {5}, [&](const AnimationFrame&) { ADD_FAILURE(); }, {}, cancellable), 0u);
  reports.clear();
  EXPECT_EQ(animate_frames(again, {}, {}, {}, job), 0u);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].first, 1.0);
}
