// Weights in the optimiser (PatternOptimizer::set_weight): z = sum W |V - V'| / sum W.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/soften/soften.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

constexpr int kW = 96, kH = 64;

PatternParams weight_params() {
  PatternParams p;
  p.width = kW;
  p.height = kH;
  p.cell_size = 8.0 / kW;
  p.seed = 11;
  p.candidates = 4;
  p.initial_instances = 10;
  return p;
}

/// A weight growing from 0.5 on the left to 4 on the right, 0 in a band.
Image ramp_weight(int w, int h) {
  Image m(w, h, 1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) m.at(x, y) = (y >= 20 && y < 28) ? 0.0f : float(0.5 + 3.5 * x / (w - 1));
  }
  return m;
}

std::vector<ShapeInstance> run(const Image& guide, const Image* weight, int iterations, int threads = 1,
                               PatternParams p = weight_params()) {
  PatternOptimizer opt(guide, {builtin_leaf()}, p, test::context(threads));
  if (weight) opt.set_weight(*weight);
  for (int i = 0; i < iterations; ++i) opt.step();
  return opt.instances();
}

}  // namespace

TEST(PatternWeight, QuantiserHandComputed) {
  Image w(5, 1, 1);
  w.pixels = {0.0f, 1.0f, 2.0f, 4.0f, 1e-6f};
  double scale = 0;
  const std::vector<std::uint8_t> q = quantise_weight(w, "the weight map", &scale);
  // max 4 -> 255: 1 -> lround(63.75) = 64, 2 -> lround(127.5) = 128; a tiny positive weight -> 1, never 0.
  EXPECT_EQ(q, (std::vector<std::uint8_t>{0, 64, 128, 255, 1}));
  EXPECT_DOUBLE_EQ(scale, 4.0 / 255.0);
  // Huge weights quantise the same (only ratios count): no value can reach past kWeightLevels.
  Image big(3, 1, 1);
  big.pixels = {std::ldexp(1.0f, 126), std::ldexp(1.0f, 125), 0.0f};  // 2^126 -> 255, 2^125 -> lround(127.5) = 128
  EXPECT_EQ(quantise_weight(big), (std::vector<std::uint8_t>{255, 128, 0}));
}

TEST(PatternWeight, QuantiserRefusesBadMaps) {
  Image w(3, 2, 1, 1.0f);
  w.at(2, 1) = -0.5f;
  try {
    quantise_weight(w, "the weight map");
    FAIL() << "a negative weight was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(2, 1)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("negative"), std::string::npos) << e.what();
  }
  w.at(2, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(quantise_weight(w), Error);
  w.at(2, 1) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(quantise_weight(w), Error);
  EXPECT_THROW(quantise_weight(Image(3, 2, 1, 0.0f)), Error);  // all zero
  PatternOptimizer opt(builtin_guide(kW, kH), {builtin_leaf()}, weight_params(), test::context(1));
  EXPECT_THROW(opt.set_weight(Image(kW + 1, kH, 1, 1.0f)), Error);  // not the optimisation size
  EXPECT_THROW(opt.set_weight(Image(kW, kH, 2, 1.0f)), Error);
  EXPECT_FALSE(opt.has_weight());
}

TEST(PatternWeight, AConstantWeightIsTheSameBytesAsNone) {
  const Image guide = builtin_guide(kW, kH);
  const std::vector<ShapeInstance> none = run(guide, nullptr, 25);
  const Image one(kW, kH, 1, 1.0f), three(kW, kH, 1, 3.0f);
  EXPECT_EQ(run(guide, &one, 25), none);
  EXPECT_EQ(run(guide, &three, 25), none);
  PatternOptimizer opt(guide, {builtin_leaf()}, weight_params(), test::context(1));
  opt.set_weight(three);
  EXPECT_FALSE(opt.has_weight());  // a constant map is no weight: today's code path
  EXPECT_TRUE(opt.weight().empty());
  // Set and cleared again: none.
  opt.set_weight(ramp_weight(kW, kH));
  EXPECT_TRUE(opt.has_weight());
  opt.clear_weight();
  for (int i = 0; i < 25; ++i) opt.step();
  EXPECT_EQ(opt.instances(), none);
}

TEST(PatternWeight, ZIsTheWeightedMeanAndTheIncrementalSumsAreExact) {
  const Image guide = builtin_guide(kW, kH), weight = ramp_weight(kW, kH);
  PatternOptimizer opt(guide, {builtin_leaf()}, weight_params(), test::context(2));
  opt.set_weight(weight);
  ASSERT_TRUE(opt.has_weight());
  const double z0 = opt.z();
  for (int i = 0; i < 30; ++i) opt.step();
  EXPECT_LT(opt.z(), z0);
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
  const auto [lattice, instance] = opt.cells_from_scratch();
  EXPECT_EQ(opt.lattice_g(), lattice);
  EXPECT_EQ(opt.instance_g(), instance);
  // z by hand from the mask, the (quantised) weight and the guide.
  const Image w = opt.weight(), mask = opt.reference_mask();
  double num = 0, den = 0;
  for (std::size_t i = 0; i < w.pixels.size(); ++i) {
    const double v = double(std::lround(std::clamp(guide.pixels[i], 0.0f, 1.0f) * 65535.0)) / 65535.0;
    num += double(w.pixels[i]) * std::fabs(v - mask.pixels[i]);
    den += double(w.pixels[i]);
  }
  EXPECT_NEAR(opt.z(), num / den, 1e-9);
  EXPECT_NEAR(w.at(kW - 1, 0), 4.0, 1e-6);  // the largest weight comes back as given
  EXPECT_EQ(w.at(5, 22), 0.0f);
}

TEST(PatternWeight, ZeroWeightOnTheLeftHalfLeavesItFree) {
  // With W = 0 on the left half, nothing there (guide or pattern) changes a byte of the result,
  // and z is the right half's.
  Image weight(kW, kH, 1, 0.0f);
  for (int y = 0; y < kH; ++y)
    for (int x = kW / 2; x < kW; ++x) weight.at(x, y) = 1.0f;
  Image a = builtin_guide(kW, kH), b = a;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW / 2; ++x) b.at(x, y) = float((x * 7 + y * 3) % 5) / 4.0f;  // another left half
  const std::vector<ShapeInstance> ra = run(a, &weight, 40), rb = run(b, &weight, 40);
  EXPECT_EQ(ra, rb);
  PatternOptimizer opt(a, {builtin_leaf()}, weight_params(), test::context(1));
  opt.set_weight(weight);
  const double z0 = opt.z();
  for (int i = 0; i < 40; ++i) opt.step();
  EXPECT_LT(opt.z(), 0.8 * z0);  // the right half is fitted
  const Image mask = opt.reference_mask();
  double right = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = kW / 2; x < kW; ++x) {
      right += std::fabs(double(std::lround(a.at(x, y) * 65535.0)) / 65535.0 - mask.at(x, y));
    }
  }
  EXPECT_NEAR(opt.z(), right / (kW / 2 * kH), 1e-9);
  // A cell wholly in the left half has g = 0: no creation is asked there.
  const auto& g = opt.lattice_g();
  for (std::size_t j = 0; j < opt.lattice().size(); ++j) {
    if (opt.lattice()[j].x1 <= kW / 2) {
      EXPECT_EQ(g[j], 0.0);
    }
  }
}

TEST(PatternWeight, TheSameBytesOnAnyThreadCount) {
  const Image guide = builtin_guide(kW, kH), weight = ramp_weight(kW, kH);
  for (bool merge : {true, false}) {
    PatternParams p = weight_params();
    p.merge = merge;
    EXPECT_EQ(run(guide, &weight, 20, 1, p), run(guide, &weight, 20, 2, p)) << "merge " << merge;
  }
}

TEST(PatternWeight, TheLargestWeightsDoNotOverflowATile) {
  // Guide 0 everywhere and no instance: every pixel costs the most (65535 per unit weight), every
  // tile the most at the largest quantised weight (255): z = 1 exactly, and every g = 1.
  PatternParams p = weight_params();
  p.width = p.height = 64;
  p.initial_instances = 0;
  PatternOptimizer opt(Image(64, 64, 1, 0.0f), {builtin_leaf()}, p, test::context(1));
  Image weight(64, 64, 1, 3e38f);
  weight.at(0, 0) = 1e36f;  // not constant: the weighted code path
  opt.set_weight(weight);
  ASSERT_TRUE(opt.has_weight());
  EXPECT_EQ(opt.z(), 1.0);
  EXPECT_EQ(opt.z_from_scratch(), 1.0);
  for (double g : opt.lattice_g()) EXPECT_EQ(g, 1.0);
}

TEST(PatternWeight, SoftObjectiveWeighted) {
  SoftenParams s;
  s.plane_width = 1.0;
  s.sun_diameter = 5.0;
  s.layers = {SoftenLayer{0.4, 0.5}, SoftenLayer{1.0, 0.5}};
  PatternParams p = weight_params();
  p.objective = "soft";
  p.shape_size = 0.08;
  p.initial_instances = 30;
  const Image guide = builtin_guide(kW, kH), weight = ramp_weight(kW, kH);
  std::vector<ShapeInstance> first;
  for (int threads : {1, 2}) {
    PatternOptimizer opt(guide, {builtin_leaf()}, p, test::context(threads), soft_model(s, kW, kH));
    opt.set_weight(weight);
    const double z0 = opt.z();
    for (int i = 0; i < 15; ++i) opt.step();
    EXPECT_LT(opt.z(), z0);
    EXPECT_NEAR(opt.z(), opt.z_from_scratch(), 1e-12);
    if (first.empty()) {
      first = opt.instances();
    } else {
      EXPECT_EQ(opt.instances(), first);
    }
  }
}

TEST(PatternWeight, CoarseToFineTakesTheWeight) {
  PatternParams p = weight_params();
  p.width = p.height = 128;
  p.working_size = 64;
  p.max_iterations = 20;
  const Image guide = builtin_guide(128, 128), weight = ramp_weight(128, 128);
  std::vector<ShapeInstance> first;
  for (int threads : {1, 2}) {
    PatternOptimizer opt(guide, {builtin_leaf()}, p, test::context(threads));
    opt.set_weight(weight);
    bool coarse = false;
    opt.run([&](const IterationStats&) { coarse = coarse || opt.coarse_stage(); });
    EXPECT_TRUE(coarse);
    EXPECT_TRUE(opt.has_weight());
    EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
    if (first.empty()) {
      first = opt.instances();
    } else {
      EXPECT_EQ(opt.instances(), first);
    }
  }
}
