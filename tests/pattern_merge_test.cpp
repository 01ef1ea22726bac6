// Merging the improving parts of all K candidates (PatternParams::merge).
#include <gtest/gtest.h>

#include <cmath>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

// Black and white: a black disc and a black bar on white (the shape of black-and-white
// guides, where the last gains are many small local fixes).
Image black_and_white(int w, int h) {
  Image g(w, h, 1, 1.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double dx = x + 0.5 - 0.35 * w, dy = y + 0.5 - 0.4 * h;
      const bool disc = dx * dx + dy * dy < 0.06 * w * w;
      const bool bar = x > 0.6 * w && x < 0.85 * w && y > 0.15 * h && y < 0.9 * h;
      if (disc || bar) g.at(x, y) = 0.0f;
    }
  }
  return g;
}

PatternParams params(bool merge, std::uint64_t seed) {
  PatternParams p;
  p.width = p.height = 128;
  p.seed = seed;
  p.merge = merge;
  return p;
}

}  // namespace

TEST(PatternMerge, TakesTheImprovingPartsOfEveryCandidateExactly) {
  // The merge is never worse than the best of the K candidates, usually better, and exact.
  PatternOptimizer merged(black_and_white(128, 128), {builtin_leaf()}, params(true, 3), test::context(2));
  for (int i = 0; i < 30; ++i) merged.step();
  int better = 0, steps = 0;
  for (int i = 0; i < 20; ++i) {
    const double before = merged.z();
    const IterationStats a = merged.step();
    EXPECT_LE(a.z_reference, before);
    if (a.accepted) {
      EXPECT_LE(a.z_reference, a.z_min);
    } else {
      EXPECT_GE(a.z_min, before);  // no candidate had an improving part: none improved
    }
    EXPECT_DOUBLE_EQ(merged.z(), merged.z_from_scratch());
    better += a.z_reference < a.z_min;
    ++steps;
  }
  EXPECT_GE(better, steps / 2) << "the merge beat the best candidate in " << better << " of " << steps << " iterations";
}

TEST(PatternMerge, OffIsTheSeedRule) {
  PatternOptimizer opt(black_and_white(128, 128), {builtin_leaf()}, params(false, 3), test::context(2));
  for (int i = 0; i < 40; ++i) {
    const double before = opt.z();
    const IterationStats s = opt.step();
    EXPECT_EQ(s.accepted, s.z_min < before);
    EXPECT_EQ(s.z_reference, s.accepted ? s.z_min : before);  // the best candidate, or nothing
  }
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
}

TEST(PatternMerge, ConvergesFasterOnBlackAndWhiteOverSeeds) {
  double ratio = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    double z[2];
    for (bool merge : {false, true}) {
      PatternParams p = params(merge, seed);
      p.max_iterations = 150;
      PatternOptimizer opt(black_and_white(128, 128), {builtin_leaf()}, p, test::context(2));
      opt.run();
      z[merge] = opt.z();
      EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
    }
    EXPECT_LT(z[1], z[0]) << "merged " << z[1] << ", seed rule " << z[0];
    ratio += z[1] / z[0] / 4;
  }
  EXPECT_LT(ratio, 0.95);  // the mean ratio over the 4 seeds
}

TEST(PatternMerge, SameBytesForAnyThreadCountWithRegionAndLocks) {
  PatternParams p = params(true, 11);
  p.max_iterations = 40;
  test::SameForEveryThreadCount first;
  for (int threads : {1, 2, 3, 8}) {
    SCOPED_TRACE(threads);
    PatternOptimizer opt(black_and_white(128, 128), {builtin_leaf(), test::square_shape()}, p, test::context(threads));
    for (int i = 0; i < 20; ++i) opt.step();
    std::vector<ShapeInstance> inst = opt.instances();
    for (std::size_t i = 0; i < inst.size(); i += 3) inst[i].locked = true;
    opt.set_instances(inst);
    opt.set_region(10, 10, 100, 90);
    opt.run();
    EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
    first.check(opt);
  }
}

TEST(PatternMerge, ParameterIsWrittenOnlyWhenOffAndRead) {
  PatternParams p;
  EXPECT_TRUE(p.merge);
  nlohmann::json j = p;
  EXPECT_FALSE(j.contains("merge"));  // a default run's PATTERN.json keeps its keys
  p.merge = false;
  j = p;
  EXPECT_EQ(j["merge"], false);
  PatternParams back;
  from_json(j, back);
  EXPECT_FALSE(back.merge);
  j["merge"] = 1;
  try {
    from_json(j, back);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pattern parameters: merge: expected true or false, got 1");
  }
  test::TempDir dir;
  const std::string path = dir.file("c.toml");
  test::write_file(path, "[pattern]\nmerge = false\n");
  PatternParams t;
  read_pattern_params(parse_config_file(path), path, t);
  EXPECT_FALSE(t.merge);
  test::write_file(path, "[pattern]\nmerge = \"no\"\n");
  try {
    read_pattern_params(parse_config_file(path), path, t);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pattern.merge"), std::string::npos) << e.what();
  }
}
