// Region optimisation (PatternOptimizer::set_region): outside the region nothing changes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/optimizer.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

constexpr int kW = 128, kH = 96;

PatternParams region_params() {
  PatternParams p;
  p.cell_size = 8.0 / kW;  // 8-px cells, as these tests were written for (the default: 2 px at 128)
  p.width = kW;
  p.height = kH;
  p.seed = 7;
  p.initial_instances = 0;
  return p;
}

/// An optimiser that has run `iterations` over the whole image (a pattern to re-optimise).
std::unique_ptr<PatternOptimizer> optimised(int iterations, int threads = 1) {
  auto opt = std::make_unique<PatternOptimizer>(builtin_guide(kW, kH), std::vector{builtin_leaf()}, region_params(), test::context(threads));
  for (int i = 0; i < iterations; ++i) opt->step();
  return opt;
}

/// Whether `sub` is a subsequence of `all` (the frozen instances stay, in order).
bool subsequence(const std::vector<ShapeInstance>& sub, const std::vector<ShapeInstance>& all) {
  std::size_t j = 0;
  for (const ShapeInstance& s : all) {
    if (j < sub.size() && s == sub[j]) ++j;
  }
  return j == sub.size();
}

}  // namespace

TEST(PatternRegion, OutsideTheRegionTheMaskIsTheSameBytes) {
  auto opt_ptr = optimised(15);
  PatternOptimizer& opt = *opt_ptr;
  const Image before = opt.reference_mask();
  opt.set_region(40, 24, 100, 80);
  std::vector<ShapeInstance> frozen;
  for (const ShapeInstance& s : opt.instances()) {
    if (!opt.inside_region(s)) frozen.push_back(s);
  }
  ASSERT_FALSE(frozen.empty());
  int accepted = 0;
  for (int i = 0; i < 40; ++i) accepted += opt.step().accepted ? 1 : 0;
  ASSERT_GT(accepted, 5);  // something did change inside
  const Image after = opt.reference_mask();
  int changed_inside = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= 40 && x < 100 && y >= 24 && y < 80;
      if (!inside) {
        ASSERT_EQ(after.at(x, y), before.at(x, y)) << "pixel " << x << "," << y << " outside the region changed";
      } else if (after.at(x, y) != before.at(x, y)) {
        ++changed_inside;
      }
    }
  }
  EXPECT_GT(changed_inside, 20);
  EXPECT_TRUE(subsequence(frozen, opt.instances()));  // frozen instances are neither deleted nor changed
  EXPECT_DOUBLE_EQ(opt.z(), opt.z_from_scratch());
}

TEST(PatternRegion, ZInsideTheRegionFalls) {
  auto opt_ptr = optimised(5);
  PatternOptimizer& opt = *opt_ptr;
  opt.set_region(16, 16, 80, 72);
  const double z0 = opt.z_in_region();
  double last = z0;
  for (int i = 0; i < 40; ++i) {
    opt.step();
    EXPECT_LE(opt.z_in_region(), last);
    last = opt.z_in_region();
  }
  EXPECT_LT(last, z0 - 0.02);
  // By hand: z over the region's pixels of the reference mask against the guide (quantised
  // to 16 bits as the optimiser does).
  const Image mask = opt.reference_mask(), guide = builtin_guide(kW, kH);
  double sum = 0;
  for (int y = 16; y < 72; ++y) {
    for (int x = 16; x < 80; ++x) {
      const double v = double(std::lround(std::clamp(guide.at(x, y), 0.0f, 1.0f) * 65535.0f)) / 65535.0;
      sum += std::abs(v - mask.at(x, y));
    }
  }
  EXPECT_NEAR(opt.z_in_region(), sum / (64.0 * 56.0), 1e-9);
}

TEST(PatternRegion, NoCandidateChangesAnythingOutside) {
  auto opt_ptr = optimised(10);
  PatternOptimizer& opt = *opt_ptr;
  Image grey(kW, kH, 1, 0.0f);
  for (int y = 0; y < kH; ++y) {  // a soft-edged disc: every value > 0 is inside
    for (int x = 0; x < kW; ++x) {
      const double d = std::hypot(x + 0.5 - 64, y + 0.5 - 48);
      grey.at(x, y) = float(std::clamp((36.0 - d) / 8.0, 0.0, 1.0));
    }
  }
  opt.set_region(grey);
  const Image region = opt.region();
  for (std::size_t i = 0; i < grey.pixels.size(); ++i) ASSERT_EQ(region.pixels[i], grey.pixels[i] > 0 ? 1.0f : 0.0f);
  int proposed = 0, changed_inside = 0;
  for (int it = 0; it < 15; ++it) {
    const std::vector<ShapeInstance> ref = opt.instances();
    for (std::size_t k = 0; k < std::size_t(opt.params().candidates); ++k) {
      const CandidateChanges c = opt.propose(k);
      for (std::uint32_t i : c.deleted) ASSERT_TRUE(opt.inside_region(ref[i]));
      for (const auto& [i, s] : c.modified) {
        ASSERT_TRUE(opt.inside_region(ref[i]));
        ASSERT_TRUE(opt.inside_region(s));
      }
      for (const ShapeInstance& s : c.created) ASSERT_TRUE(opt.inside_region(s));
      proposed += int(c.deleted.size() + c.modified.size() + c.created.size());
    }
    const Image before = opt.reference_mask();
    opt.step();
    const Image after = opt.reference_mask();
    for (std::size_t i = 0; i < before.pixels.size(); ++i) {
      if (!region.pixels[i]) ASSERT_EQ(after.pixels[i], before.pixels[i]);
      else if (after.pixels[i] != before.pixels[i]) ++changed_inside;
    }
  }
  EXPECT_GT(proposed, 50);
  EXPECT_GT(changed_inside, 0);
}

TEST(PatternRegion, ALeavingCreationIsDropped) {
  // A 32x32 black guide wants shadow everywhere; the region is the 12x12 square
  // [10, 22)^2, squares are 8 px: only instances whose centre pixel and every covered
  // pixel lie inside may appear; with the region smaller than two squares, every created
  // instance centre lies within 4 px of the region's middle.
  PatternParams p;
  p.width = p.height = 32;
  p.cell_size = 0.25;  // 8 px at 32
  p.shape_size = 0.25;
  p.scale_min = p.scale_max = 1.0;
  p.tilt_max = 0;
  PatternOptimizer opt(test::flat_guide(32, 32, 0.0f), {test::square_shape()}, p, test::context(1));
  opt.set_region(10, 10, 22, 22);
  for (int i = 0; i < 30; ++i) opt.step();
  ASSERT_FALSE(opt.instances().empty());
  const Image mask = opt.reference_mask();
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      if (x < 10 || x >= 22 || y < 10 || y >= 22) {
        ASSERT_EQ(mask.at(x, y), 1.0f) << x << "," << y;
      }
    }
  }
  for (const ShapeInstance& s : opt.instances()) EXPECT_TRUE(opt.inside_region(s));
  EXPECT_LT(mask.at(16, 16), 1.0f);  // the square under the region's middle is shadow
}

TEST(PatternRegion, SameBytesForOneAndTwoThreads) {
  test::SameForEveryThreadCount first;
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    auto opt_ptr = optimised(10, threads);
  PatternOptimizer& opt = *opt_ptr;
    opt.set_region(20, 10, 90, 70);
    for (int i = 0; i < 20; ++i) opt.step();
    opt.clear_region();  // then the whole image again
    for (int i = 0; i < 5; ++i) opt.step();
    first.check(opt);
  }
}

TEST(PatternRegion, ClearedRegionIsTheWholeImage) {
  // A region set and cleared before any step changes nothing: the same bytes as never.
  auto plain_ptr = optimised(0), cleared_ptr = optimised(0);
  PatternOptimizer &plain = *plain_ptr, &cleared = *cleared_ptr;
  cleared.set_region(0, 0, 10, 10);
  EXPECT_TRUE(cleared.has_region());
  cleared.clear_region();
  EXPECT_FALSE(cleared.has_region());
  EXPECT_TRUE(cleared.region().empty());
  for (int i = 0; i < 10; ++i) {
    plain.step();
    cleared.step();
  }
  EXPECT_EQ(plain.instances(), cleared.instances());
  EXPECT_EQ(plain.z_in_region(), plain.z());
  // A region covering the whole image restricts only what would leave the image.
  auto whole_ptr = optimised(0);
  PatternOptimizer& whole = *whole_ptr;
  whole.set_region(-5, -5, kW + 5, kH + 5);
  EXPECT_EQ(whole.region().pixels, Image(kW, kH, 1, 1.0f).pixels);
}

TEST(PatternRegion, BadRegionsAreRefused) {
  auto opt_ptr = optimised(0);
  PatternOptimizer& opt = *opt_ptr;
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { opt.set_region(10, 10, 10, 20); }).find("empty"), std::string::npos);
  EXPECT_NE(message([&] { opt.set_region(kW, 0, kW + 4, 4); }).find("empty"), std::string::npos);
  EXPECT_NE(message([&] { opt.set_region(Image(kW, kH + 1, 1, 1.0f)); }).find("128x96"), std::string::npos);
  EXPECT_NE(message([&] { opt.set_region(Image(kW, kH, 3, 1.0f)); }).find("1-channel"), std::string::npos);
  EXPECT_NE(message([&] { opt.set_region(Image(kW, kH, 1, 0.0f)); }).find("no pixel inside"), std::string::npos);
  Image bad(kW, kH, 1, 1.0f);
  bad.at(3, 4) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(message([&] { opt.set_region(bad); }).find("(3, 4)"), std::string::npos);
  bad.at(3, 4) = 1.5f;
  EXPECT_NE(message([&] { opt.set_region(bad); }).find("not in [0, 1]"), std::string::npos);
  bad.at(3, 4) = -0.5f;
  EXPECT_THROW(opt.set_region(bad), Error);
  EXPECT_FALSE(opt.has_region());  // a refused region leaves none
}
