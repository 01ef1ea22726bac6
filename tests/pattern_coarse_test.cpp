// Coarse to fine (docs/algorithms.md §1.9): above params.working_size, run() fits at the
// working size first, then refines at the full size; the same bytes on any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/shape.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

PatternParams coarse_params(int working_size) {
  PatternParams p;
  p.width = p.height = 256;
  p.candidates = 4;
  p.max_iterations = 20;
  p.working_size = working_size;
  return p;
}

}  // namespace

TEST(PatternCoarseToFine, TheSameBytesOnAnyThreadCountAndEveryIterationSeen) {
  test::SameForEveryThreadCount same;
  for (int threads : {1, 2}) {
    PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(threads));
    std::vector<int> seen;
    std::vector<std::size_t> widths;
    const StopReason why = opt.run([&](const IterationStats& s) {
      seen.push_back(s.iteration);
      EXPECT_EQ(opt.iterations(), s.iteration);  // the optimiser shows the stage that runs
      EXPECT_EQ(opt.instances().size(), s.instances);
      widths.push_back(std::size_t(opt.reference_mask().width));
    });
    EXPECT_EQ(why, StopReason::MaxIterations);
    ASSERT_EQ(seen.size(), 20u);
    for (int i = 0; i < 20; ++i) EXPECT_EQ(seen[std::size_t(i)], i + 1);
    for (std::size_t w : widths) EXPECT_EQ(w, 256u);  // the mask at the full size in both stages
    EXPECT_EQ(opt.iterations(), 20);
    EXPECT_EQ(opt.width(), 256);
    EXPECT_GT(opt.instances().size(), 50u);
    EXPECT_EQ(opt.z(), opt.z_from_scratch());  // the full-size reference is the result
    same.check(opt);
  }
}

TEST(PatternCoarseToFine, ItRunsAboveTheWorkingSizeOnly) {
  // 18 of 20 iterations at 128 px, then 2 at 256 px, from the coarse pattern: another
  // result than a whole run at 256 px (working_size 0 or >= 256), which are the same bytes.
  auto result = [](int working_size) {
    PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(working_size), test::context(2));
    opt.run();
    return opt.instances();
  };
  const auto off = result(0);
  EXPECT_EQ(result(256), off);
  EXPECT_EQ(result(1024), off);
  EXPECT_NE(result(128), off);
  // Its coarse stage is a run at 128 px on the guide averaged over 2x2 pixels (of its 16-bit
  // values): the same instances after iteration 18, from which the fine stage goes on.
  const Image g = builtin_guide(256, 256);
  auto q = [&](int x, int y) { return double(std::lround(std::clamp(g.at(x, y), 0.0f, 1.0f) * 65535.0f)); };
  Image half(128, 128, 1);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      const double top = 0.5 * q(2 * x, 2 * y) + 0.5 * q(2 * x + 1, 2 * y);
      const double bottom = 0.5 * q(2 * x, 2 * y + 1) + 0.5 * q(2 * x + 1, 2 * y + 1);
      half.at(x, y) = float((0.5 * top + 0.5 * bottom) / 65535.0);
    }
  }
  PatternParams p = coarse_params(0);
  p.width = p.height = 128;
  p.max_iterations = 18;
  PatternOptimizer small(half, {builtin_leaf()}, p, test::context(1));
  small.run();
  PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  std::vector<ShapeInstance> at18;
  opt.run([&](const IterationStats& s) {
    if (s.iteration == 18) at18 = opt.instances();
  });
  EXPECT_EQ(at18, small.instances());
  EXPECT_EQ(opt.iterations(), 20);
}

// Issue 26: the 8-bit mask written from the counts (chiaro pattern --mask) is the bytes of
// the float reference_mask() written at 8 bits, in the coarse stage (rendered at the full
// size) and in the fine one.
TEST(PatternCoarseToFine, TheEightBitMaskIsTheFloatMasksBytesInBothStages) {
  test::TempDir dir;
  PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  int compared = 0;
  const auto compare = [&](const std::string& name) {
    write_image(dir.file(name + "-float.png"), opt.reference_mask(), PixelDepth::UInt8);
    opt.write_reference_mask8(dir.file(name + ".png"));
    EXPECT_EQ(test::read_file(dir.file(name + ".png")), test::read_file(dir.file(name + "-float.png"))) << name;
    ++compared;
  };
  opt.run([&](const IterationStats& s) {
    if (s.iteration == 5) compare("coarse");
  });
  compare("fine");
  EXPECT_EQ(compared, 2);
}

TEST(PatternCoarseToFine, ACancelInTheCoarseStageKeepsAFullSizePattern) {
  CancelToken cancel;
  Job job;
  job.cancel = &cancel;
  int reports = 0;
  double last = 0;
  job.progress = [&](double f, std::string_view) {
    EXPECT_GE(f, last);  // progress never goes back, through both stages
    last = f;
    if (++reports == 5) cancel.request();  // in the coarse stage (18 of 20 iterations)
  };
  PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  EXPECT_EQ(opt.run({}, job), StopReason::Interrupted);
  EXPECT_EQ(opt.iterations(), 5);
  EXPECT_GT(opt.instances().size(), 0u);
  EXPECT_EQ(opt.z(), opt.z_from_scratch());  // a valid full-size reference
  EXPECT_EQ(opt.reference_mask().width, 256);
  EXPECT_LT(last, 1.0);
}

TEST(PatternCoarseToFine, RepeatedStepsGiveTheBytesOfRunOnAnyThreadCount) {
  // The stage is the stepping state's: a driver of step() (Python, the studio) under an
  // iteration budget gets run()'s bytes; the handover follows the step that spends the share.
  PatternOptimizer by_run(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  EXPECT_EQ(by_run.run(), StopReason::MaxIterations);
  for (int threads : {1, 2}) {
    PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(threads));
    EXPECT_FALSE(opt.coarse_stage());  // decided at the first step
    while (opt.iterations() < 20) {
      const IterationStats s = opt.step();
      EXPECT_EQ(s.iteration, opt.iterations());
      EXPECT_EQ(opt.coarse_stage(), s.iteration < 18) << s.iteration;  // 18 = int(0.9 * 20) at 128 px
    }
    EXPECT_EQ(opt.instances(), by_run.instances());
    EXPECT_EQ(opt.z(), by_run.z());
    EXPECT_EQ(opt.z(), opt.z_from_scratch());
  }
}

TEST(PatternCoarseToFine, AnAbandonedStepKeepsTheCoarseStageGoing) {
  PatternOptimizer by_run(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  by_run.run();
  PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  CancelToken cancel;
  cancel.request();
  Job job;
  job.cancel = &cancel;
  for (int i = 0; i < 5; ++i) opt.step();
  EXPECT_FALSE(opt.step(job).has_value());  // a pause: nothing changes, the stage stays
  EXPECT_TRUE(opt.coarse_stage());
  EXPECT_EQ(opt.iterations(), 5);
  while (opt.iterations() < 20) opt.step();
  EXPECT_EQ(opt.instances(), by_run.instances());
}

TEST(PatternCoarseToFine, AnEditOrEndStageGoesOnAtTheFullSize) {
  PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  for (int i = 0; i < 4; ++i) opt.step();
  ASSERT_TRUE(opt.coarse_stage());
  std::vector<ShapeInstance> edited = opt.instances();
  ASSERT_GT(edited.size(), 1u);
  edited.pop_back();
  opt.set_instances(edited);  // the studio's leaf edit: the full size from here, iteration 4
  EXPECT_FALSE(opt.coarse_stage());
  EXPECT_EQ(opt.iterations(), 4);
  EXPECT_EQ(opt.instances(), edited);
  EXPECT_EQ(opt.step().iteration, 5);
  EXPECT_FALSE(opt.coarse_stage());

  PatternOptimizer other(builtin_guide(256, 256), {builtin_leaf()}, coarse_params(128), test::context(2));
  for (int i = 0; i < 4; ++i) other.step();
  const std::vector<ShapeInstance> coarse = other.instances();
  other.end_stage();  // a driver's run ends: the coarse pattern at the full size
  EXPECT_FALSE(other.coarse_stage());
  EXPECT_EQ(other.instances(), coarse);
  EXPECT_EQ(other.iterations(), 4);
  EXPECT_EQ(other.z(), other.z_from_scratch());
}
