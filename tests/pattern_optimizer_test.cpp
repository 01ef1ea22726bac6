#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

// 32x32, cells of 8 px, squares of 8 px at scale 1.
PatternParams small_params() {
  PatternParams p;
  p.width = p.height = 32;
  p.cell_size = 0.25;  // 8 px at 32
  p.shape_size = 0.25;
  return p;
}

ShapeInstance at_pixel(double px, double py, double w = 32, double h = 32) {
  ShapeInstance s;
  s.x = px / w;
  s.y = py / h;
  return s;
}

}  // namespace

TEST(Optimizer, ZIsTheMeanAbsoluteValueDifference) {
  // One 8x8 square (64 px covered, V' = 0) on 32x32; guide V = 0.25 everywhere:
  // z = (64 * |0.25 - 0| + 960 * |0.25 - 1|) / 1024.
  PatternOptimizer opt(test::flat_guide(32, 32, 0.25f), {test::square_shape()}, small_params(), test::context(1));
  opt.set_instances({at_pixel(16, 16)});
  // The guide is quantised to 1/65535: 0.25 -> 16384/65535.
  EXPECT_NEAR(opt.z(), (64 * 0.25 + 960 * 0.75) / 1024.0, 1e-5);
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
  // Black guide, empty pattern: everything is wrong, z = 1.
  PatternOptimizer empty(test::flat_guide(32, 32, 0.0f), {test::square_shape()}, small_params(), test::context(1));
  EXPECT_DOUBLE_EQ(empty.z(), 1.0);
}

TEST(Optimizer, DifferenceIndexOfLatticeAndInstanceCells) {
  // Black guide (D = 1) and one square covering [12, 20)^2.
  PatternOptimizer opt(test::flat_guide(32, 32, 0.0f), {test::square_shape()}, small_params(), test::context(1));
  opt.set_instances({at_pixel(16, 16)});
  ASSERT_EQ(opt.lattice().size(), 16u);  // a 4x4 tiling
  const auto& g = opt.lattice_g();
  // Cell [16, 24)^2 holds 16 covered pixels: g = (64 - 16) / 64 = 0.75.
  EXPECT_DOUBLE_EQ(g[2 * 4 + 2], 0.75);
  EXPECT_DOUBLE_EQ(g[1 * 4 + 1], 0.75);  // [8, 16)^2, covered [12, 16)^2
  EXPECT_DOUBLE_EQ(g[0], 1.0);           // nothing covered: the guide wants shadow
  // The instance cell is centred on the instance: [12, 20)^2, all covered: g = 0.
  EXPECT_DOUBLE_EQ(opt.instance_g()[0], 0.0);

  // White guide (D = 0): the covered pixels are wrong, R = -1 there.
  PatternOptimizer white(test::flat_guide(32, 32, 1.0f), {test::square_shape()}, small_params(), test::context(1));
  white.set_instances({at_pixel(16, 16), at_pixel(2, 2)});
  EXPECT_DOUBLE_EQ(white.instance_g()[0], -1.0);
  // An instance at the corner: its cell is clipped to [0, 6)^2 (36 px), covered [0, 6)^2.
  EXPECT_DOUBLE_EQ(white.instance_g()[1], -1.0);
  EXPECT_EQ(white.instance_cell(at_pixel(2, 2)).pixels(), 36);
  EXPECT_DOUBLE_EQ(white.lattice_g()[0], -36.0 / 64.0);
}

TEST(Optimizer, RuleProbabilities) {
  EXPECT_DOUBLE_EQ(create_probability(0.6, 0.2), 0.5);
  EXPECT_DOUBLE_EQ(create_probability(0.1, 0.2), 0.0);
  EXPECT_DOUBLE_EQ(create_probability(1.0, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(delete_probability(-0.65, -0.3), 0.5);
  EXPECT_DOUBLE_EQ(delete_probability(-0.2, -0.3), 0.0);
  EXPECT_DOUBLE_EQ(delete_probability(-1.0, -0.3), 1.0);
}

TEST(Optimizer, CreateRuleFiresWithItsProbability) {
  // Grey guide V = 0.5, no instances: every lattice cell has g = 0.5, so with
  // lambda_create = 0.2 each cell creates with p = 0.3 / 0.8 = 0.375.
  PatternParams p = small_params();
  p.lambda_create = 0.2;
  PatternOptimizer opt(test::flat_guide(32, 32, 0.5f), {test::square_shape()}, p, test::context(1));
  const int candidates = 2000;
  std::size_t created = 0;
  for (int k = 0; k < candidates; ++k) {
    const CandidateChanges c = opt.propose(std::size_t(k));
    created += c.created.size();
    for (const ShapeInstance& s : c.created) {
      ASSERT_GE(s.scale, p.scale_min);
      ASSERT_LE(s.scale, p.scale_max);
      ASSERT_LE(std::abs(s.rot_x), p.tilt_max);
    }
  }
  const double n = 16.0 * candidates, rate = double(created) / n;
  EXPECT_NEAR(rate, 0.375, 4 * std::sqrt(0.375 * 0.625 / n));
}

TEST(Optimizer, DeleteRuleFiresWithItsProbability) {
  // White guide: a square covering a third of its cell... use a scaled square: scale 0.75
  // -> 6x6 = 36 covered pixels in its 8x8 cell: g = -36/64 = -0.5625.
  PatternParams p = small_params();
  p.lambda_delete = -0.3;
  p.lambda_reduce = -0.3;
  p.scale_min = 0.1;
  p.perturb_fraction = 0.0;
  p.adjust_fraction = 1.0;  // the seed's rule: every flagged instance is adjusted
  PatternOptimizer opt(test::flat_guide(32, 32, 1.0f), {test::square_shape()}, p, test::context(1));
  ShapeInstance s = at_pixel(16, 16);
  s.scale = 0.75;
  opt.set_instances({s});
  ASSERT_DOUBLE_EQ(opt.instance_g()[0], -0.5625);
  const double expected = delete_probability(-0.5625, -0.3);  // 0.375
  const int candidates = 4000;
  int deleted = 0, shrunk = 0;
  for (int k = 0; k < candidates; ++k) {
    const CandidateChanges c = opt.propose(std::size_t(k));
    deleted += int(c.deleted.size());
    if (!c.modified.empty()) {
      EXPECT_LT(c.modified[0].second.scale, 0.75);  // g < lambda_reduce: it shrinks
      ++shrunk;
    }
  }
  EXPECT_NEAR(double(deleted) / candidates, expected, 4 * std::sqrt(expected * (1 - expected) / candidates));
  EXPECT_EQ(deleted + shrunk, candidates);  // every candidate either deletes or shrinks it
}

TEST(Optimizer, IncreaseRuleGrowsAndDeadBandLeavesAlone) {
  PatternParams p = small_params();
  p.perturb_fraction = 0.0;
  p.adjust_fraction = 1.0;
  // Black guide, a small square: its cell is mostly uncovered, g > lambda_increase: it grows.
  PatternOptimizer grow(test::flat_guide(32, 32, 0.0f), {test::square_shape()}, p, test::context(1));
  ShapeInstance s = at_pixel(16, 16);
  s.scale = 0.5;
  grow.set_instances({s});
  const CandidateChanges c = grow.propose(0);
  ASSERT_EQ(c.modified.size(), 1u);
  EXPECT_GT(c.modified[0].second.scale, 0.5);
  EXPECT_LE(c.modified[0].second.scale, 0.5 + p.scale_step);
  // A square that matches its cell exactly (g = 0, inside the dead band) is left alone.
  PatternOptimizer keep(test::flat_guide(32, 32, 0.0f), {test::square_shape()}, p, test::context(1));
  keep.set_instances({at_pixel(16, 16)});
  EXPECT_TRUE(keep.propose(0).modified.empty());
  EXPECT_TRUE(keep.propose(0).deleted.empty());
}

TEST(Optimizer, PerturbationTouchesTheConfiguredShare) {
  PatternParams p = small_params();
  p.width = p.height = 128;
  p.perturb_fraction = 0.25;
  PatternOptimizer opt(test::flat_guide(128, 128, 0.0f), {test::square_shape()}, p, test::context(1));
  std::vector<ShapeInstance> grid;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) grid.push_back(at_pixel(8 * x + 4, 8 * y + 4, 128, 128));
  p.shape_size = 8.0 / 128;
  PatternOptimizer tiled(test::flat_guide(128, 128, 0.0f), {test::square_shape()}, p, test::context(1));
  tiled.set_instances(grid);  // a perfect tiling: every g = 0, only perturbation changes anything
  std::size_t modified = 0;
  for (int k = 0; k < 100; ++k) modified += tiled.propose(std::size_t(k)).modified.size();
  const double n = 256.0 * 100;
  EXPECT_NEAR(double(modified) / n, 0.25, 4 * std::sqrt(0.25 * 0.75 / n));
}

TEST(Optimizer, AdjustFractionAdjustsThatShareOfFlaggedInstances) {
  PatternParams p = small_params();
  p.width = p.height = 128;
  p.shape_size = 8.0 / 128;
  p.perturb_fraction = 0.0;
  p.adjust_fraction = 0.3;
  PatternOptimizer opt(test::flat_guide(128, 128, 0.0f), {test::square_shape()}, p, test::context(1));
  std::vector<ShapeInstance> grid;  // half-size squares on a black guide: every one is flagged to grow
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      grid.push_back(at_pixel(8 * x + 4, 8 * y + 4, 128, 128));
      grid.back().scale = 0.5;
    }
  opt.set_instances(grid);
  std::size_t modified = 0;
  for (int k = 0; k < 100; ++k) {
    for (const auto& [i, s] : opt.propose(std::size_t(k)).modified) {
      EXPECT_GT(s.scale, 0.5);
      ++modified;
    }
  }
  const double n = 256.0 * 100;
  EXPECT_NEAR(double(modified) / n, 0.3, 4 * std::sqrt(0.3 * 0.7 / n));
}

TEST(Optimizer, RejectedIterationReusesItsCells) {
  // White guide, no instances: nothing can be created (g = 0 everywhere) and every
  // candidate equals the reference, so no candidate is strictly better: all rejected.
  PatternOptimizer opt(test::flat_guide(32, 32, 1.0f), {test::square_shape()}, small_params(), test::context(1));
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(opt.step().accepted);
  EXPECT_EQ(opt.cell_computations(), 1);
  // A black guide accepts at once; the cells are then recomputed for the new reference.
  PatternOptimizer dark(test::flat_guide(32, 32, 0.0f), {test::square_shape()}, small_params(), test::context(1));
  EXPECT_TRUE(dark.step().accepted);
  dark.step();
  EXPECT_EQ(dark.cell_computations(), 2);
}

TEST(Optimizer, ZFallsMonotonicallyAndReachesTargetOverSeeds) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    PatternParams p;
    p.width = p.height = 256;
    p.seed = seed;
    p.max_iterations = 300;
    p.target_z = 0.095;  // from z = 1 (empty pattern); the floor for this grey guide is ~0.055
    PatternOptimizer opt(builtin_guide(256, 256), {builtin_leaf()}, p, test::context(2));
    double last = opt.z();
    const StopReason why = opt.run([&](const IterationStats& s) {
      EXPECT_LE(s.z_reference, last);
      EXPECT_LE(s.z_min, s.z_max);
      if (s.accepted) {
        EXPECT_LE(s.z_reference, s.z_min);  // merging: never above the best candidate
      }
      last = s.z_reference;
    });
    EXPECT_EQ(why, StopReason::TargetZ);
    EXPECT_LT(opt.z(), 0.095);
    EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());  // incremental sums stay exact
  }
}

TEST(Optimizer, StopCriteria) {
  PatternParams p;
  p.width = p.height = 64;
  p.max_iterations = 7;
  PatternOptimizer a(builtin_guide(64, 64), {builtin_leaf()}, p, test::context(1));
  EXPECT_EQ(a.run(), StopReason::MaxIterations);
  EXPECT_EQ(a.iterations(), 7);
  p.max_iterations = 0;
  p.time_limit = 0.05;
  PatternOptimizer b(builtin_guide(64, 64), {builtin_leaf()}, p, test::context(1));
  EXPECT_EQ(b.run(), StopReason::TimeLimit);
  EXPECT_GE(b.elapsed_s(), 0.05);
  p.time_limit = 0;
  PatternOptimizer c(builtin_guide(64, 64), {builtin_leaf()}, p, test::context(1));
  int calls = 0;
  chiaro::CancelToken token;
  chiaro::Job job;
  job.cancel = &token;
  EXPECT_EQ(c.run([&](const IterationStats&) { if (++calls >= 3) token.request(); }, job), StopReason::Interrupted);
  EXPECT_EQ(c.iterations(), 3);
}

TEST(Optimizer, SameBytesForAnyThreadCount) {
  PatternParams p;
  p.width = 160;
  p.height = 120;
  p.max_iterations = 40;
  p.seed = 99;
  test::SameForEveryThreadCount first;
  for (int threads : {1, 2, 3, 8}) {
    SCOPED_TRACE(threads);
    PatternOptimizer opt(builtin_guide(160, 120), {builtin_leaf(), test::square_shape()}, p, test::context(threads));
    opt.run();
    ASSERT_FALSE(opt.instances().empty());
    first.check(opt);
  }
}

TEST(Optimizer, WrapAroundPatternStaysExact) {
  PatternParams p;
  p.width = 128;
  p.height = 96;
  p.max_iterations = 40;
  p.wrap = true;
  PatternOptimizer opt(builtin_guide(128, 96), {builtin_leaf()}, p, test::context(2));
  opt.run();
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
  // The coverage wraps: the mask is what a wrapping render of the instances gives.
  EXPECT_EQ(opt.reference_mask().pixels, render_mask(opt.shapes(), opt.instances(), PlaneFrame{128, 96, p.shape_size, true}).pixels);
}

TEST(Optimizer, SeveralShapesAreAllUsed) {
  PatternParams p;
  p.width = p.height = 96;
  p.max_iterations = 10;
  PatternOptimizer opt(builtin_guide(96, 96), {builtin_leaf(), test::square_shape()}, p, test::context(2));
  opt.run();
  int used[2] = {0, 0};
  for (const ShapeInstance& s : opt.instances()) ++used[s.shape];
  EXPECT_GT(used[0], 10);
  EXPECT_GT(used[1], 10);
}

TEST(Optimizer, RejectsBadSetup) {
  PatternParams p = small_params();
  EXPECT_THROW(PatternOptimizer(test::flat_guide(32, 32, 0.f), {}, p, test::context(1)), Error);
  EXPECT_THROW(PatternOptimizer(Image(), {builtin_leaf()}, p, test::context(1)), Error);
  p.lambda_create = 0.01;
  p.lambda_increase = 0.02;
  EXPECT_THROW(PatternOptimizer(test::flat_guide(32, 32, 0.f), {builtin_leaf()}, p, test::context(1)), Error);
  PatternOptimizer ok(test::flat_guide(32, 32, 0.f), {builtin_leaf()}, small_params(), test::context(1));
  ShapeInstance bad;
  bad.shape = 3;
  EXPECT_THROW(ok.set_instances({bad}), Error);
}

TEST(Optimizer, RealLeavesOptimize) {
  const std::string root = CHIARO_SHARED_DATA;
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "../shared/data not found: real-input test skipped";
  PatternParams p;
  p.width = p.height = 128;
  p.max_iterations = 60;
  for (const char* f : {"/leaves/helios_bean_leaf/BeanLeaf_unifoliate.obj",
                        "/leaves/helios_strawberry_leaf/StrawberryLeaf.obj", "/meshes/assimp_spider.fbx"}) {
    SCOPED_TRACE(f);
    PatternOptimizer opt(builtin_guide(128, 128), {load_shape(root + f, true)}, p, test::context(2));
    const double z0 = opt.z();
    opt.run();
    EXPECT_LT(opt.z(), 0.5 * z0);
    EXPECT_GT(opt.instances().size(), 20u);
  }
}
