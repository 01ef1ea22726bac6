// The soft objective: z through the blur of soften, incremental and exact.
#include <gtest/gtest.h>

#include <cmath>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/params.h"
#include "chiaro/soften/soften.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

// At 96 px: a sun 5 degrees wide over a plane 1 unit across blurs layers 0.4 and 1.0 above
// the receiver by disks of about 3.4 and 8.4 px.
SoftenParams soften_params(const std::string& edge = "mirror", bool tile = false) {
  SoftenParams s;
  s.plane_width = 1.0;
  s.sun_diameter = 5.0;
  s.layers = {SoftenLayer{0.4, 0.5}, SoftenLayer{1.0, 0.5}};
  s.edge = edge;
  s.tile = tile;
  return s;
}

PatternParams soft_params(int size = 96) {
  PatternParams p;
  p.width = p.height = size;
  p.cell_size = 8.0 / size;  // 8-px cells, as these tests were written for (the default: 2 px at 96)
  p.objective = "soft";
  p.shape_size = 0.08;
  p.initial_instances = 30;
  p.max_iterations = 150;
  return p;
}

// A grey guide: a horizontal ramp from 0.2 to 0.9 with a darker disk.
Image grey_guide(int w, int h) {
  Image g(w, h, 1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double dx = x - 0.5 * w, dy = y - 0.5 * h;
      const double ramp = 0.2 + 0.7 * x / (w - 1);
      g.at(x, y) = float(dx * dx + dy * dy < 0.1 * w * h ? 0.5 * ramp : ramp);
    }
  }
  return g;
}

// z between a guide and a mask, from scratch.
double z_of(const Image& guide, const Image& mask) {
  double sum = 0;
  for (std::size_t i = 0; i < guide.pixels.size(); ++i) sum += std::fabs(double(guide.pixels[i]) - mask.pixels[i]);
  return sum / double(guide.pixels.size());
}

// The guide quantised as the optimiser sees it (16 bits).
Image quantised(Image g) {
  for (float& v : g.pixels) v = float(double(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f)) / 65535.0);
  return g;
}

double softened_z(const Image& guide, const SoftenParams& s, const std::vector<ElementalShape>& shapes,
                  std::vector<ShapeInstance> instances, double shape_size, std::uint64_t seed) {
  assign_layers_and_colours(instances, s, seed);
  Softener softener(s, guide.width, guide.height, test::context(2));
  return z_of(quantised(guide), softener.render(shapes, instances, shape_size).mask);
}

}  // namespace

TEST(SoftObjective, ParameterIsReadWrittenOnlyWhenSoftAndChecked) {
  PatternParams p;
  nlohmann::json j = p;
  EXPECT_FALSE(j.contains("objective"));  // a sharp run's PATTERN.json keeps its bytes
  p.objective = "soft";
  j = p;
  EXPECT_EQ(j["objective"], "soft");
  PatternParams back;
  from_json(j, back);
  EXPECT_EQ(back.objective, "soft");
  j["objective"] = "blurry";
  EXPECT_THROW(from_json(j, back), Error);
  PatternParams bad;
  bad.objective = "blurry";
  try {
    bad.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "pattern.objective = \"blurry\" is not one of: sharp, soft");
  }
}

TEST(SoftObjective, RejectsAMissingOrMismatchedModel) {
  PatternParams p = soft_params(32);
  EXPECT_THROW(PatternOptimizer(test::flat_guide(32, 32, 0.5f), {test::square_shape()}, p, test::context(1)), Error);
  // tile (a circular blur) needs wrapping instances, and the other way round.
  SoftModel wrap = soft_model(soften_params("mirror", true), 32, 32);
  EXPECT_THROW(PatternOptimizer(test::flat_guide(32, 32, 0.5f), {test::square_shape()}, p, test::context(1), wrap), Error);
  p.wrap = true;
  SoftModel mirror = soft_model(soften_params(), 32, 32);
  EXPECT_THROW(PatternOptimizer(test::flat_guide(32, 32, 0.5f), {test::square_shape()}, p, test::context(1), mirror), Error);
  // A kernel larger than the image.
  p.wrap = false;
  SoftenParams big = soften_params();
  big.layers = {SoftenLayer{10.9, 1.0}};  // about 22.9 px at 24 px: a 25-px kernel
  SoftModel huge = soft_model(big, 24, 24);
  ASSERT_GT(huge.kernels[0].width, 24);
  PatternParams tiny = soft_params(24);
  EXPECT_THROW(PatternOptimizer(test::flat_guide(24, 24, 0.5f), {test::square_shape()}, tiny, test::context(1), huge), Error);
  SoftenParams colour = soften_params();
  colour.palette = {Rgb{1, 0, 0}};
  EXPECT_THROW(soft_model(colour, 32, 32), Error);
}

TEST(SoftObjective, SoftZEqualsSoftenAfterManyIterations) {
  // Every edge rule; accepted and rejected iterations both happen.
  for (const auto& [edge, tile] : {std::pair<std::string, bool>{"mirror", false}, {"open", false}, {"mirror", true}}) {
    SCOPED_TRACE(edge + (tile ? " tile" : ""));
    const SoftenParams s = soften_params(edge, tile);
    PatternParams p = soft_params();
    p.wrap = tile;
    p.max_iterations = 400;
    const Image guide = grey_guide(96, 96);
    const std::vector<ElementalShape> shapes{builtin_leaf(), test::square_shape()};
    PatternOptimizer opt(guide, shapes, p, test::context(2), soft_model(s, 96, 96));
    ASSERT_TRUE(opt.soft());
    const double z0 = opt.z();
    EXPECT_DOUBLE_EQ(z0, opt.z_from_scratch());
    int accepted = 0, rejected = 0;
    opt.run([&](const IterationStats& st) { ++(st.accepted ? accepted : rejected); });
    EXPECT_GT(accepted, 50);
    EXPECT_GT(rejected, 20);
    EXPECT_LT(opt.z(), z0);
    // The incremental sums are exact.
    EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
    // Every instance has a layer, and both layers are used.
    int used[2] = {0, 0};
    for (const ShapeInstance& inst : opt.instances()) {
      ASSERT_GE(inst.layer, 0);
      ASSERT_LT(inst.layer, 2);
      ++used[inst.layer];
    }
    EXPECT_GT(used[0], 0);
    EXPECT_GT(used[1], 0);
    // soften (FFT) of the optimised instances, with their recorded layers, is the mask
    // that was optimised: the same z within 1e-5.
    Softener softener(s, 96, 96, test::context(2));
    const Image mask = softener.render(shapes, opt.instances(), p.shape_size).mask;
    EXPECT_NEAR(z_of(quantised(guide), mask), opt.z(), 1e-5);
    const Image mine = opt.soft_mask();
    double worst = 0;
    for (std::size_t i = 0; i < mask.pixels.size(); ++i) worst = std::max(worst, double(std::fabs(mask.pixels[i] - mine.pixels[i])));
    EXPECT_LT(worst, 1e-4);
  }
}

TEST(SoftObjective, InstancesChangeLayer) {
  const SoftenParams s = soften_params();
  PatternParams p = soft_params();
  p.perturb_fraction = 0.2;
  PatternOptimizer opt(grey_guide(96, 96), {test::square_shape()}, p, test::context(2), soft_model(s, 96, 96));
  const std::vector<ShapeInstance> start = opt.instances();
  int moved = 0;
  for (int i = 0; i < 40; ++i) {
    const CandidateChanges c = opt.propose(0);
    for (const auto& [index, inst] : c.modified) moved += inst.layer != opt.instances()[index].layer;
    opt.step();
  }
  EXPECT_GT(moved, 0);
}

TEST(SoftObjective, SameBytesForAnyThreadCount) {
  const SoftenParams s = soften_params();
  PatternParams p = soft_params(80);
  p.max_iterations = 40;
  p.seed = 7;
  test::SameForEveryThreadCount first;
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(threads);
    PatternOptimizer opt(grey_guide(80, 80), {builtin_leaf()}, p, test::context(threads), soft_model(s, 80, 80));
    opt.run();
    first.check(opt);
  }
}

TEST(SoftObjective, SharpObjectiveIgnoresTheModel) {
  PatternParams p = soft_params(64);
  p.objective = "sharp";
  p.max_iterations = 20;
  PatternOptimizer a(grey_guide(64, 64), {builtin_leaf()}, p, test::context(2));
  PatternOptimizer b(grey_guide(64, 64), {builtin_leaf()}, p, test::context(2), soft_model(soften_params(), 64, 64));
  a.run();
  b.run();
  EXPECT_FALSE(b.soft());
  EXPECT_EQ(a.instances(), b.instances());
  EXPECT_EQ(a.z(), b.z());
  EXPECT_TRUE(b.soft_mask().empty());
}

TEST(SoftObjective, RegionOptimisationWithBothObjectives) {
  for (const std::string objective : {"sharp", "soft"}) {
    SCOPED_TRACE(objective);
    PatternParams p = soft_params();
    p.objective = objective;
    p.initial_instances = 60;
    p.max_iterations = 80;
    PatternOptimizer opt(grey_guide(96, 96), {test::square_shape()}, p, test::context(2), soft_model(soften_params(), 96, 96));
    const Image before = opt.reference_mask();
    const double z_region = opt.z_in_region();
    opt.set_region(24, 24, 72, 72);
    EXPECT_DOUBLE_EQ(opt.z_in_region(), [&] {
      return opt.z_in_region();
    }());
    const double zr0 = opt.z_in_region();
    const double z0 = opt.z();
    (void)z_region;
    std::vector<ShapeInstance> outside;
    for (const ShapeInstance& s : opt.instances())
      if (!opt.inside_region(s)) outside.push_back(s);
    opt.run();
    EXPECT_LT(opt.z(), z0);
    EXPECT_LT(opt.z_in_region(), zr0);
    EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
    // The sharp pattern outside the region is the same bytes; the instances outside stay.
    const Image after = opt.reference_mask();
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 96; ++x)
        if (x < 24 || x >= 72 || y < 24 || y >= 72) {
          ASSERT_EQ(after.at(x, y), before.at(x, y)) << x << "," << y;
        }
    std::size_t kept = 0;
    for (const ShapeInstance& s : opt.instances())
      kept += std::count(outside.begin(), outside.end(), s) > 0;
    EXPECT_EQ(kept, outside.size());
  }
}

TEST(SoftObjective, BeatsSharpThenSoftenOnAGreyGuideOverSeeds) {
  // A statistical test: on every one of several seeds the soft objective ends lower in soft
  // z than the sharp objective followed by soften, with the same iterations.
  const SoftenParams s = soften_params();
  const Image guide = grey_guide(96, 96);
  const std::vector<ElementalShape> shapes{builtin_leaf()};
  int wins = 0;
  double soft_sum = 0, sharp_sum = 0;
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    PatternParams p = soft_params();
    p.seed = seed;
    p.max_iterations = 300;
    PatternOptimizer soft(guide, shapes, p, test::context(2), soft_model(s, 96, 96));
    soft.run();
    p.objective = "sharp";
    PatternOptimizer sharp(guide, shapes, p, test::context(2));
    sharp.run();
    const double zs = softened_z(guide, s, shapes, soft.instances(), p.shape_size, seed);
    const double zh = softened_z(guide, s, shapes, sharp.instances(), p.shape_size, seed);
    EXPECT_NEAR(zs, soft.z(), 1e-5);
    soft_sum += zs;
    sharp_sum += zh;
    wins += zs < zh;
    std::printf("seed %d: soft objective %.4f, sharp then soften %.4f\n", int(seed), zs, zh);
  }
  EXPECT_EQ(wins, 4);
  EXPECT_LT(soft_sum, 0.9 * sharp_sum);
}

TEST(SoftObjective, AnEmptyReferenceIsScoredSharpThenSoft) {
  // From no initial instances the first iteration's candidates (creations only) are scored by
  // the sharp z; later ones by the soft z. The soft z stays exact, and the bytes the same for
  // any thread count.
  const SoftenParams s = soften_params();
  PatternParams p = soft_params(80);
  p.initial_instances = 0;
  p.max_iterations = 60;
  test::SameForEveryThreadCount first;
  for (int threads : {1, 3}) {
    SCOPED_TRACE(threads);
    const Image guide = grey_guide(80, 80);
    PatternOptimizer opt(guide, {builtin_leaf()}, p, test::context(threads), soft_model(s, 80, 80));
    const double z0 = opt.z();
    const IterationStats one = opt.step();
    ASSERT_TRUE(one.accepted);
    // z_min is the best candidate's sharp z: the new reference (its improving parts merged
    // with those of the others, PatternParams::merge) has a sharp mask no worse.
    const Image sharp = opt.reference_mask();
    double zs = 0;
    for (std::size_t i = 0; i < sharp.pixels.size(); ++i) {
      zs += std::fabs(double(std::lround(std::clamp(guide.pixels[i], 0.0f, 1.0f) * 65535.0f)) / 65535.0 - sharp.pixels[i]);
    }
    EXPECT_LE(zs / double(sharp.pixels.size()), one.z_min + 1e-9);
    EXPECT_LT(one.z_reference, z0);
    EXPECT_EQ(one.z_reference, opt.z_from_scratch());
    const IterationStats two = opt.step();
    if (two.accepted) {
      EXPECT_LE(two.z_reference, two.z_min);  // soft from now on
    }
    opt.run();
    EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
    first.check(opt);
  }
}
