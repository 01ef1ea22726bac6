// Locked instances (ShapeInstance::locked) and continuing an optimisation
// (PatternOptimizer::set_iterations, assembly.h assemble_continuation / continue_pattern).
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

constexpr int kW = 128, kH = 96;

PatternParams lock_params() {
  PatternParams p;
  p.width = kW;
  p.height = kH;
  p.seed = 11;
  p.cell_size = 8.0 / kW;  // 8-px cells, as these tests were written for (the default: 2 px at 128)
  // Every instance is perturbed in every candidate and every flagged one adjusted (the
  // seed's behaviour): a lock that leaked would show at once.
  p.perturb_fraction = 1.0;
  p.adjust_fraction = 1.0;
  return p;
}

std::unique_ptr<PatternOptimizer> make_optimiser(int threads, const PatternParams& p = lock_params()) {
  return std::make_unique<PatternOptimizer>(builtin_guide(kW, kH), std::vector{builtin_leaf()}, p, test::context(threads));
}

/// The pattern after 25 iterations with every third instance locked.
std::vector<ShapeInstance> partly_locked() {
  auto opt = make_optimiser(1);
  for (int i = 0; i < 25; ++i) opt->step();
  std::vector<ShapeInstance> v = opt->instances();
  for (std::size_t i = 0; i < v.size(); i += 3) v[i].locked = true;
  return v;
}

std::vector<ShapeInstance> locked_of(const std::vector<ShapeInstance>& v) {
  std::vector<ShapeInstance> out;
  std::copy_if(v.begin(), v.end(), std::back_inserter(out), [](const ShapeInstance& s) { return s.locked; });
  return out;
}

}  // namespace

TEST(PatternLock, LockedInstancesSurvive200IterationsBitIdentical) {
  const std::vector<ShapeInstance> start = partly_locked();
  const std::vector<ShapeInstance> locked = locked_of(start);
  ASSERT_GE(locked.size(), 5u);
  ASSERT_GT(start.size(), locked.size() + 5);
  auto opt_ptr = make_optimiser(1);
  PatternOptimizer& opt = *opt_ptr;
  opt.set_instances(start);
  const double z0 = opt.z();
  double last = z0;
  int accepted = 0;
  for (int i = 0; i < 200; ++i) {
    const IterationStats s = opt.step();
    accepted += s.accepted ? 1 : 0;
    EXPECT_LE(s.z_reference, last);
    last = s.z_reference;
  }
  EXPECT_GT(accepted, 20);
  EXPECT_LT(opt.z(), z0);  // z still falls
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
  // Every locked instance is there, bit-identical, in its order; no other is locked.
  EXPECT_EQ(locked_of(opt.instances()), locked);
  // The unlocked ones changed: none of them is still there as it was.
  int unlocked_unchanged = 0, unlocked = 0;
  for (const ShapeInstance& s : start) {
    if (s.locked) continue;
    ++unlocked;
    if (std::find(opt.instances().begin(), opt.instances().end(), s) != opt.instances().end()) ++unlocked_unchanged;
  }
  EXPECT_LT(unlocked_unchanged, unlocked / 4) << unlocked_unchanged << " of " << unlocked;
}

TEST(PatternLock, NoCandidateTouchesALockedInstance) {
  auto opt_ptr = make_optimiser(1);
  PatternOptimizer& opt = *opt_ptr;
  opt.set_instances(partly_locked());
  int touched_unlocked = 0;
  for (int it = 0; it < 10; ++it) {
    const std::vector<ShapeInstance> ref = opt.instances();
    for (std::size_t k = 0; k < std::size_t(opt.params().candidates); ++k) {
      const CandidateChanges c = opt.propose(k);
      for (std::uint32_t i : c.deleted) ASSERT_FALSE(ref[i].locked);
      for (const auto& [i, s] : c.modified) {
        ASSERT_FALSE(ref[i].locked);
        ASSERT_FALSE(s.locked);
      }
      for (const ShapeInstance& s : c.created) ASSERT_FALSE(s.locked);
      touched_unlocked += int(c.deleted.size() + c.modified.size());
    }
    opt.step();
  }
  EXPECT_GT(touched_unlocked, 100);
}

TEST(PatternLock, SameBytesForOneAndTwoThreads) {
  const std::vector<ShapeInstance> start = partly_locked();
  test::SameForEveryThreadCount first;
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    auto opt = make_optimiser(threads);
    opt->set_instances(start);
    for (int i = 0; i < 60; ++i) opt->step();
    first.check(*opt);
  }
}

TEST(PatternLock, LockedInsideARegionStaysAndOutsideTheMaskIsTheSameBytes) {
  auto opt_ptr = make_optimiser(1);
  PatternOptimizer& opt = *opt_ptr;
  opt.set_instances(partly_locked());
  opt.set_region(20, 16, 110, 84);
  const Image before = opt.reference_mask();
  std::vector<ShapeInstance> frozen;  // locked, or not inside: each stays, in order
  int locked_inside = 0;
  for (const ShapeInstance& s : opt.instances()) {
    if (s.locked || !opt.inside_region(s)) frozen.push_back(s);
    if (s.locked && opt.inside_region(s)) ++locked_inside;
  }
  ASSERT_GT(locked_inside, 0);
  for (int i = 0; i < 60; ++i) opt.step();
  const Image after = opt.reference_mask();
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      if (x < 20 || x >= 110 || y < 16 || y >= 84) {
        ASSERT_EQ(after.at(x, y), before.at(x, y)) << x << "," << y;
      }
    }
  }
  std::size_t j = 0;
  for (const ShapeInstance& s : opt.instances()) {
    if (j < frozen.size() && s == frozen[j]) ++j;
  }
  EXPECT_EQ(j, frozen.size());
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
}

TEST(PatternLock, UnlockedEverywhereIsTheSameAsNoLocks) {
  // Clearing every lock gives back exactly the unlocked optimisation.
  std::vector<ShapeInstance> start = partly_locked();
  for (ShapeInstance& s : start) s.locked = false;
  auto a = make_optimiser(1), b = make_optimiser(1);
  a->set_instances(start);
  b->set_instances(partly_locked());
  b->set_instances(start);
  for (int i = 0; i < 20; ++i) {
    a->step();
    b->step();
  }
  EXPECT_EQ(a->instances(), b->instances());
}

// --- continuing --------------------------------------------------------------------

TEST(PatternContinue, SetIterationsContinuesTheRandomStreams) {
  PatternParams p = lock_params();
  p.perturb_fraction = 0.01;  // the defaults
  p.adjust_fraction = 0.05;
  p.max_iterations = 50;
  auto a = make_optimiser(2, p);
  EXPECT_EQ(a->run(), StopReason::MaxIterations);
  ASSERT_EQ(a->iterations(), 50);
  // An edit between iterations: delete one, move one, lock one, add one.
  std::vector<ShapeInstance> edited = a->instances();
  ASSERT_GE(edited.size(), 10u);
  edited.erase(edited.begin() + 3);
  edited[5].x = 0.25;
  edited[5].rot_z = 10.0;
  edited[7].locked = true;
  ShapeInstance added;
  added.x = 0.6;
  added.y = 0.4;
  added.scale = 1.5;
  edited.push_back(added);
  a->set_instances(edited);  // nothing else carries over (optimizer.h, "Continuing")

  auto b = make_optimiser(1, p);
  for (int i = 0; i < 3; ++i) b->step();  // whatever it did before is forgotten
  b->set_instances(edited);
  b->set_iterations(50);
  EXPECT_EQ(b->iterations(), 50);

  PatternParams to100 = p;
  to100.max_iterations = 100;
  auto c = std::make_unique<PatternOptimizer>(builtin_guide(kW, kH), std::vector{builtin_leaf()}, to100, test::context(2));
  c->set_instances(edited);
  c->set_iterations(50);
  EXPECT_EQ(c->run(), StopReason::MaxIterations);  // max_iterations counts the total
  EXPECT_EQ(c->iterations(), 100);

  for (int i = 50; i < 100; ++i) {
    const IterationStats sa = a->step(), sb = b->step();
    ASSERT_EQ(sa.iteration, sb.iteration);
    ASSERT_EQ(sa.z_reference, sb.z_reference) << "iteration " << sa.iteration;
    ASSERT_EQ(sa.z_min, sb.z_min);
    ASSERT_EQ(sa.accepted, sb.accepted);
  }
  EXPECT_EQ(a->iterations(), 100);
  EXPECT_EQ(a->instances(), b->instances());
  EXPECT_EQ(a->z(), b->z());
  EXPECT_EQ(c->instances(), a->instances());
  EXPECT_EQ(c->z(), a->z());
  EXPECT_TRUE(std::find(a->instances().begin(), a->instances().end(), edited[7]) != a->instances().end());
}

TEST(PatternContinue, SetIterationsRefusesANegativeCount) {
  auto opt = make_optimiser(1);
  EXPECT_EQ(test::error_of([&] { opt->set_iterations(-1); }), "pattern: the iteration count -1 is negative");
  opt->set_iterations(0);
  EXPECT_EQ(opt->iterations(), 0);
  EXPECT_EQ(opt->step().iteration, 1);
}

TEST(PatternContinue, ASavedPatternContinuesAsIfNeverStopped) {
  PatternParams p;
  p.width = 96;
  p.height = 64;
  p.seed = 3;
  p.max_iterations = 100;
  PatternOptimizer whole(builtin_guide(96, 64), {builtin_leaf(), test::square_shape()}, p, test::context(1));
  whole.run();

  PatternParams first = p;
  first.max_iterations = 40;
  PatternOptimizer part(builtin_guide(96, 64), {builtin_leaf(), test::square_shape()}, first, test::context(2));
  const StopReason why = part.run();
  const GuideInfo info{kBuiltinGuide, kBuiltinGuideSize, kBuiltinGuideSize, ""};
  // Through the file's text, as the CLI and the studio read it.
  const Pattern saved = pattern_from_json(pattern_to_json(make_pattern(part, info, why)), "p.json");
  ASSERT_EQ(saved.iterations, 40);

  PatternParams params = saved.params;
  params.max_iterations = 100;
  PatternAssembly a = assemble_continuation(saved, params, "", "p.json");
  EXPECT_EQ(a.guide.info.source, kBuiltinGuide);
  EXPECT_EQ(a.params.width, 96);
  EXPECT_EQ(a.params.height, 64);
  ASSERT_EQ(a.shapes.size(), 2u);
  EXPECT_EQ(a.shapes[1].vertices, test::square_shape().vertices);
  PatternOptimizer on(std::move(a.guide.image), std::move(a.shapes), a.params, test::context(2));
  continue_pattern(on, saved, "p.json");
  EXPECT_EQ(on.iterations(), 40);
  EXPECT_EQ(on.instances(), saved.instances);
  EXPECT_EQ(on.run(), StopReason::MaxIterations);
  EXPECT_EQ(on.iterations(), 100);
  EXPECT_EQ(on.instances(), whole.instances());
  EXPECT_EQ(on.z(), whole.z());
  EXPECT_EQ(pattern_to_json(make_pattern(on, info, StopReason::MaxIterations), false),
            pattern_to_json(make_pattern(whole, info, StopReason::MaxIterations), false));

  // The same with the guide in memory.
  PatternAssembly m = assemble_continuation(saved, builtin_guide(96, 64), params, "", "p.json");
  EXPECT_EQ(m.guide.info.source, kBuiltinGuide);  // the recorded source
  EXPECT_EQ(m.guide.image.pixels, builtin_guide(96, 64).pixels);
}

TEST(PatternContinue, WrongSizesAndGuidesAreRefused) {
  PatternParams p;
  p.width = 96;
  p.height = 64;
  p.max_iterations = 5;
  PatternOptimizer opt(builtin_guide(96, 64), {builtin_leaf()}, p, test::context(1));
  opt.run();
  Pattern saved = make_pattern(opt, {kBuiltinGuide, kBuiltinGuideSize, kBuiltinGuideSize, ""}, StopReason::MaxIterations);
  PatternParams other = saved.params;
  other.width = 128;
  EXPECT_EQ(test::error_of([&] { assemble_continuation(saved, other, "", "p.json"); }),
            "p.json: the size 128x64 is not the pattern's optimisation size 96x64 (a pattern continues at the size it "
            "was optimised at)");
  other = saved.params;
  other.height = 0;  // the pattern's height
  EXPECT_EQ(assemble_continuation(saved, other, "", "p.json").params.height, 64);
  EXPECT_TRUE(test::error_of([&] { assemble_continuation(saved, saved.params, "/nonexistent/g.png", "p.json"); })
                  .find("/nonexistent/g.png") != std::string::npos);
  saved.guide.source = "memory";
  EXPECT_EQ(test::error_of([&] { assemble_continuation(saved, saved.params, "", "p.json"); }),
            "p.json: its guide was given in memory (guide.source \"memory\"): name the guide to continue with");
  PatternOptimizer small(builtin_guide(48, 32), {builtin_leaf()}, PatternParams{}, test::context(1));
  EXPECT_EQ(test::error_of([&] { continue_pattern(small, saved, "p.json"); }),
            "p.json: the optimiser's size 48x32 is not the pattern's optimisation size 96x64");
  saved.instances.at(0).shape = 4;
  EXPECT_TRUE(test::error_of([&] { continue_pattern(opt, saved, "p.json"); }).rfind("p.json: pattern: instance refers to shape 4", 0) == 0);
}
