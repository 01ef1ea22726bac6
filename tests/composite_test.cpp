// Unit tests of the composite stage (docs/algorithms.md §6): pyramid operations, weight maps from
// masks, blending invariants, linear light, determinism, and a real exposure stack.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "chiaro/composite/blend.h"
#include "chiaro/composite/composite.h"
#include "chiaro/composite/exif.h"
#include "chiaro/composite/linear_image.h"
#include "chiaro/composite/weights.h"
#include "chiaro/core/error.h"
#include "chiaro/core/rng.h"
#include "helpers.h"
#include "progress_log.h"

using namespace chiaro;

namespace {

Image noise_image(int w, int h, int c, std::uint64_t seed, float lo = 0.0f, float hi = 1.0f) {
  Rng rng(seed);
  Image im(w, h, c);
  for (float& v : im.pixels) v = float(rng.uniform(lo, hi));
  return im;
}

// An 8-bit-exact random image (values k/255), as a PNG or JPEG file would hold.
Image byte_image(int w, int h, int c, std::uint64_t seed) {
  Rng rng(seed);
  Image im(w, h, c);
  for (float& v : im.pixels) v = float(std::min(255, int(rng.uniform() * 256.0))) / 255.0f;
  return im;
}

Image solid(int w, int h, const Rgb& colour) {
  Image m(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) m.at(x, y, c) = colour[std::size_t(c)];
  return m;
}

float max_abs_diff(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  float d = 0.0f;
  for (std::size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i) {
    d = std::max(d, std::fabs(a.pixels[i] - b.pixels[i]));
  }
  return d;
}

// The largest difference of two images in 8-bit levels.
long max_byte_diff(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  long d = 0;
  for (std::size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i) {
    d = std::max(d, std::labs(std::lround(a.pixels[i] * 255.0f) - std::lround(b.pixels[i] * 255.0f)));
  }
  return d;
}

bool same_bytes(const Image& a, const Image& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

// Mean |a - b| over the box [x0, x1) x [y0, y1), all channels.
double mean_abs_diff(const Image& a, const Image& b, int x0, int x1, int y0, int y1) {
  double s = 0.0;
  long n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < a.channels; ++c, ++n) s += std::fabs(double(a.at(x, y, c)) - double(b.at(x, y, c)));
  return s / double(n);
}

const Rgb kMagenta{1.0f, 0.0f, 1.0f}, kYellow{1.0f, 1.0f, 0.6f}, kCyan{0.0f, 1.0f, 1.0f};

using test::error_of;

}  // namespace

// ---- pyramid operations ----------------------------------------------------------------

TEST(CompositePyramid, ReduceAndExpandKeepConstantsAndSizes) {
  ThreadPool pool(2);
  for (auto [w, h] : {std::pair{37, 23}, std::pair{64, 64}, std::pair{1, 5}, std::pair{2, 1}}) {
    const Image c(w, h, 3, 0.375f);
    const Image r = pyramid_reduce(c, pool);
    EXPECT_EQ(r.width, (w + 1) / 2);
    EXPECT_EQ(r.height, (h + 1) / 2);
    for (float v : r.pixels) ASSERT_EQ(v, 0.375f);
    const Image e = pyramid_expand(r, w, h, pool);
    EXPECT_EQ(e.width, w);
    EXPECT_EQ(e.height, h);
    for (float v : e.pixels) ASSERT_EQ(v, 0.375f);
  }
}

TEST(CompositePyramid, ReduceIsTheBinomialFilter) {
  // A delta at (8, 8) of a 17x17 image: the reduced value at (4, 4) is the centre tap
  // 6/16 * 6/16; at (3, 4) the tap two pixels away, 1/16 * 6/16.
  ThreadPool pool(1);
  Image d(17, 17, 1, 0.0f);
  d.at(8, 8) = 1.0f;
  const Image r = pyramid_reduce(d, pool);
  EXPECT_FLOAT_EQ(r.at(4, 4), 36.0f / 256.0f);
  EXPECT_FLOAT_EQ(r.at(3, 4), 6.0f / 256.0f);
  EXPECT_FLOAT_EQ(r.at(3, 3), 1.0f / 256.0f);
  EXPECT_FLOAT_EQ(r.at(2, 4), 0.0f);
  // Expand of a delta: even neighbours get 6/8, odd ones 1/2 (per dimension).
  Image s(9, 9, 1, 0.0f);
  s.at(4, 4) = 1.0f;
  const Image e = pyramid_expand(s, 17, 17, pool);
  EXPECT_FLOAT_EQ(e.at(8, 8), 36.0f / 64.0f);
  EXPECT_FLOAT_EQ(e.at(9, 8), 0.5f * 6.0f / 8.0f);
  EXPECT_FLOAT_EQ(e.at(10, 8), 1.0f / 8.0f * 6.0f / 8.0f);
  EXPECT_FLOAT_EQ(e.at(11, 8), 0.0f);
}

TEST(CompositePyramid, OneExposureOfWeightOneIsReconstructed) {
  ThreadPool pool(2);
  const Image e = noise_image(101, 67, 3, 5);
  PyramidBlender b(e.width, e.height, 3, pool);
  EXPECT_EQ(b.levels(), auto_pyramid_levels(101, 67));
  EXPECT_EQ(b.levels(), 2);  // 101x67 -> 51x34 -> 26x17 (next 13x9 is below 12)
  b.add(e, Image(e.width, e.height, 1, 1.0f));
  EXPECT_LT(max_abs_diff(b.finish(), e), 1e-5f);
  EXPECT_EQ(auto_pyramid_levels(4000, 3000), 8);
  EXPECT_EQ(auto_pyramid_levels(1080, 720), 6);
}

// ---- blending invariants ---------------------------------------------------------------

TEST(CompositeBlend, WeightsSummingToOnePreserveAConstantImage) {
  ThreadPool pool(2);
  const int w = 90, h = 70;
  const Image c(w, h, 3, 0.42f);
  // Random per-pixel weights of three exposures, normalised.
  std::vector<Image> weights{noise_image(w, h, 1, 1), noise_image(w, h, 1, 2), noise_image(w, h, 1, 3)};
  normalise_weights(weights, "test");
  for (std::size_t i = 0; i < weights[0].pixels.size(); ++i) {
    ASSERT_NEAR(weights[0].pixels[i] + weights[1].pixels[i] + weights[2].pixels[i], 1.0f, 1e-6f);
  }
  for (BlendMode mode : {BlendMode::Pyramid, BlendMode::Alpha}) {
    const Image out = blend_exposures({c, c, c}, weights, mode, pool);
    EXPECT_LT(max_abs_diff(out, c), 1e-5f) << int(mode);
  }
  // Feathered weights still sum to one.
  for (Image& wm : weights) gaussian_blur(wm, 3.0, pool);
  EXPECT_LT(max_abs_diff(blend_exposures({c, c, c}, weights, BlendMode::Pyramid, pool), c), 1e-5f);
}

TEST(CompositeBlend, PyramidSeamHasNoOvershootAndASmallerGradientThanAlpha) {
  ThreadPool pool(2);
  const int w = 256, h = 64;
  const Image dark(w, h, 3, 0.2f), light(w, h, 3, 0.8f);
  Image left(w, h, 1, 0.0f), right(w, h, 1, 0.0f);  // a hard mask edge at x = 128
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) (x < w / 2 ? left : right).at(x, y) = 1.0f;
  auto max_gradient = [](const Image& im) {
    float g = 0.0f;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x + 1 < im.width; ++x) g = std::max(g, std::fabs(im.at(x + 1, y) - im.at(x, y)));
    return g;
  };
  const Image pyr = blend_exposures({dark, light}, {left, right}, BlendMode::Pyramid, pool);
  const Image alpha = blend_exposures({dark, light}, {left, right}, BlendMode::Alpha, pool);
  const auto [lo, hi] = std::minmax_element(pyr.pixels.begin(), pyr.pixels.end());
  EXPECT_GE(*lo, 0.2f - 1e-4f);
  EXPECT_LE(*hi, 0.8f + 1e-4f);
  // Far from the seam each side keeps its exposure.
  EXPECT_NEAR(pyr.at(2, 30), 0.2f, 0.01f);
  EXPECT_NEAR(pyr.at(w - 3, 30), 0.8f, 0.01f);
  EXPECT_FLOAT_EQ(max_gradient(alpha), 0.6f);  // the hard cut
  EXPECT_LT(max_gradient(pyr), 0.6f / 8.0f);
  // And smaller than alpha feathered by 2 px.
  std::vector<Image> fw{left, right};
  for (Image& m : fw) gaussian_blur(m, 2.0, pool);
  const Image feathered = blend_exposures({dark, light}, fw, BlendMode::Alpha, pool);
  EXPECT_LT(max_gradient(pyr), max_gradient(feathered));
}

TEST(CompositeBlend, TexturesAwayFromTheSeamComeFromTheirExposure) {
  ThreadPool pool(2);
  const int w = 512, h = 96;
  const Image a = noise_image(w, h, 3, 11, 0.0f, 0.3f), b = noise_image(w, h, 3, 12, 0.5f, 1.0f);
  Image wa(w, h, 1, 0.0f), wb(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) (x < w / 2 ? wa : wb).at(x, y) = 1.0f;
  const Image out = blend_exposures({a, b}, {wa, wb}, BlendMode::Pyramid, pool);
  // 128 px from the seam: the finest bands are pure, the coarse ones nearly so.
  EXPECT_LT(mean_abs_diff(out, a, 0, 128, 0, h), 0.01);
  EXPECT_LT(mean_abs_diff(out, b, 384, 512, 0, h), 0.01);
  EXPECT_GT(mean_abs_diff(out, b, 0, 128, 0, h), 0.3);
}

TEST(CompositeBlend, ByteIdenticalForAnyThreadCount) {
  const int w = 203, h = 157;
  const std::vector<Image> ex{noise_image(w, h, 3, 1), noise_image(w, h, 3, 2), noise_image(w, h, 3, 3)};
  std::vector<Image> weights{noise_image(w, h, 1, 4), noise_image(w, h, 1, 5), Image(w, h, 1, 0.0f)};
  for (int y = 0; y < h; ++y)  // a zero region in one map, so the skipping path runs
    for (int x = 0; x < w; ++x) weights[2].at(x, y) = x > 60 && x < 150 && y > 20 ? 1.0f : 0.0f;
  normalise_weights(weights, "test");
  for (BlendMode mode : {BlendMode::Pyramid, BlendMode::Alpha}) {
    std::vector<Image> outs;
    for (int t : {1, 2, 3}) {
      ThreadPool pool(t);
      std::vector<Image> fw = weights;
      for (Image& m : fw) gaussian_blur(m, 1.5, pool);
      outs.push_back(blend_exposures(ex, fw, mode, pool));
    }
    EXPECT_TRUE(same_bytes(outs[0], outs[1])) << int(mode);
    EXPECT_TRUE(same_bytes(outs[0], outs[2])) << int(mode);
  }
}

TEST(CompositeBlend, SizeMismatchIsCaught) {
  ThreadPool pool(1);
  PyramidBlender b(10, 10, 3, pool);
  EXPECT_NE(error_of([&] { b.add(Image(10, 9, 3), Image(10, 10, 1)); }).find("10x9x3"), std::string::npos);
}

TEST(CompositeBlur, GaussianOfADeltaIsTheKernelAndSumsToOne) {
  ThreadPool pool(2);
  Image d(41, 41, 1, 0.0f);
  d.at(20, 20) = 1.0f;
  gaussian_blur(d, 2.5, pool);
  double sum = 0.0;
  for (float v : d.pixels) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-5);
  // Separable Gaussian: ratio of neighbours is exp(-(2k+1)/(2 sigma^2)).
  EXPECT_NEAR(d.at(21, 20) / d.at(20, 20), std::exp(-1.0 / (2 * 2.5 * 2.5)), 1e-4);
  EXPECT_NEAR(d.at(22, 22) / d.at(20, 20), std::exp(-8.0 / (2 * 2.5 * 2.5)), 1e-4);
  EXPECT_EQ(d.at(20, 29), 0.0f);  // beyond the radius ceil(3 sigma) = 8
  EXPECT_GT(d.at(20, 28), 0.0f);
}

// ---- weight maps -------------------------------------------------------------------------

TEST(CompositeWeights, ParsesMaskColours) {
  const auto c = parse_mask_colours("#ff00ff, #ffff99,#0ff", "mask_colors");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], kMagenta);
  EXPECT_FLOAT_EQ(c[1][2], 0.6f);
  EXPECT_EQ(c[2], kCyan);
  EXPECT_NE(error_of([] { parse_mask_colours("#ff00ff,,#000", "--mask-colors"); }).find("item 2 is empty"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_mask_colours("#ff00ff,red", "--mask-colors"); }).find("--mask-colors item 2"),
            std::string::npos);
  EXPECT_EQ(colour_text(kYellow), "#ffff99");
  EXPECT_EQ(default_mask_colours(3).size(), 3u);
  EXPECT_NE(error_of([] { default_mask_colours(9); }).find("give mask_colors"), std::string::npos);
}

TEST(CompositeWeights, NearestColourWinsAndAntialiasedEdgesAreAccepted) {
  const std::vector<Rgb> colours{kMagenta, kYellow, kCyan};
  Image m(6, 1, 3);
  auto set = [&](int x, Rgb c) {
    for (int k = 0; k < 3; ++k) m.at(x, 0, k) = c[std::size_t(k)];
  };
  set(0, kMagenta);
  set(1, {0.97f, 0.05f, 0.95f});  // near magenta (JPEG noise)
  set(2, {1.0f, 0.3f, 0.88f});    // 30% of the way from magenta to yellow: an antialiased edge
  set(3, {1.0f, 0.7f, 0.72f});    // 70%
  set(4, kCyan);
  set(5, kYellow);
  const IndexMaskLabels l = classify_index_mask(m, colours, 0.1);
  EXPECT_EQ(l.unlisted, 0);
  EXPECT_EQ(std::vector<int>(l.label.begin(), l.label.end()), (std::vector<int>{0, 0, 0, 1, 2, 1}));
  // An unlisted colour (black: far from every colour and every blend of two).
  set(4, {0.0f, 0.0f, 0.0f});
  set(2, {0.0f, 0.0f, 0.05f});
  const IndexMaskLabels u = classify_index_mask(m, colours, 0.1);
  EXPECT_EQ(u.unlisted, 2);
  EXPECT_EQ(u.first_x, 2);
  const std::string err = error_of([&] { index_mask_weights(m, "m.png", colours, 0.1, 6, 1); });
  EXPECT_NE(err.find("mask 'm.png': 2 pixel(s) match none of the mask colours #ff00ff,#ffff99,#00ffff"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("(2, 0) is #00000d"), std::string::npos) << err;
}

TEST(CompositeWeights, IndexMaskAtAnotherSizeIsResampled) {
  // A 10x4 mask, left half magenta, right half cyan, for a 100x40 output.
  Image m = solid(10, 4, kMagenta);
  for (int y = 0; y < 4; ++y)
    for (int x = 5; x < 10; ++x)
      for (int k = 0; k < 3; ++k) m.at(x, y, k) = kCyan[std::size_t(k)];
  const auto w = index_mask_weights(m, "m", {kMagenta, kCyan}, 0.1, 100, 40);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].width, 100);
  EXPECT_EQ(w[0].height, 40);
  for (int x : {0, 10, 30}) EXPECT_NEAR(w[0].at(x, 20), 1.0f, 1e-4f) << x;
  for (int x : {70, 90, 99}) EXPECT_NEAR(w[1].at(x, 20), 1.0f, 1e-4f) << x;
  EXPECT_GT(w[0].at(49, 20), 0.2f);  // a soft transition at the seam
  EXPECT_GT(w[1].at(49, 20), 0.2f);
  for (std::size_t i = 0; i < w[0].pixels.size(); ++i) {
    ASSERT_GE(w[0].pixels[i], 0.0f);
    ASSERT_NEAR(w[0].pixels[i] + w[1].pixels[i], 1.0f, 1e-5f);
  }
}

TEST(CompositeWeights, GreyMasksAreNormalisedAndZeroSumsReported) {
  Image a(8, 6, 1, 0.25f), b(8, 6, 3, 0.75f);
  auto w = grey_mask_weights({a, b}, "--weights", 8, 6);
  EXPECT_FLOAT_EQ(w[0].at(3, 3), 0.25f);
  EXPECT_FLOAT_EQ(w[1].at(3, 3), 0.75f);
  // Both zero over x 2..4, y 1..2 (6 pixels).
  for (int y = 1; y <= 2; ++y)
    for (int x = 2; x <= 4; ++x) {
      a.at(x, y) = 0.0f;
      for (int c = 0; c < 3; ++c) b.at(x, y, c) = 0.0f;
    }
  const std::string err = error_of([&] { grey_mask_weights({a, b}, "weights", 8, 6); });
  EXPECT_NE(err.find("weights: the weights sum to zero at 6 pixel(s) of the 8x6 output, within x 2..4, y 1..2 "
                     "(first at (2, 1))"),
            std::string::npos)
      << err;
}

// ---- linear light and files --------------------------------------------------------------

TEST(CompositeLinear, SrgbRoundTripsEvery8BitValue) {
  ThreadPool pool(2);
  Image im(256, 1, 1);
  for (int i = 0; i < 256; ++i) im.at(i, 0) = float(i) / 255.0f;
  Image lin = im;
  decode_srgb(lin, pool);
  EXPECT_NEAR(lin.at(128, 0), 0.2158605f, 1e-6f);  // the sRGB curve at 128/255
  EXPECT_NEAR(lin.at(10, 0), 10.0f / 255.0f / 12.92f, 1e-7f);
  EXPECT_EQ(lin.at(255, 0), 1.0f);
  encode_srgb(lin, pool);
  for (int i = 0; i < 256; ++i) ASSERT_EQ(std::lround(lin.at(i, 0) * 255.0f), i);
  // Alpha is left alone.
  Image ga(1, 1, 2);
  ga.pixels = {0.5f, 0.5f};
  decode_srgb(ga, pool);
  EXPECT_LT(ga.pixels[0], 0.22f);
  EXPECT_EQ(ga.pixels[1], 0.5f);
}

class CompositeFiles : public ::testing::Test {
 protected:
  test::TempDir dir;
  ThreadPool pool{2};
  std::vector<Image> ex;
  std::vector<std::string> paths;
  void SetUp() override {
    for (int i = 0; i < 3; ++i) {
      ex.push_back(byte_image(64, 40, 3, std::uint64_t(20 + i)));
      paths.push_back(dir.file("e" + std::to_string(i) + ".png"));
      write_image(paths.back(), ex.back());
    }
  }
};

TEST_F(CompositeFiles, AnIndexMaskSelectingExposureKReturnsIt) {
  const std::vector<Rgb> colours{kMagenta, kYellow, kCyan};
  for (BlendMode mode : {BlendMode::Pyramid, BlendMode::Alpha}) {
    for (int k = 0; k < 3; ++k) {
      write_image(dir.file("m.png"), solid(16, 10, colours[std::size_t(k)]));  // also resampled: 16x10 -> 64x40
      CompositeParams p;
      p.exposures = paths;
      p.mask = dir.file("m.png");
      p.mask_colours = colours;
      p.blend = mode;
      const Image lin = composite_files(p, test::context(2));
      write_linear_image(dir.file("out.png"), lin, PixelDepth::UInt8, pool);
      const Image out = read_image(dir.file("out.png"));
      // Exactly the 8-bit values of exposure k (decode, blend, encode, round).
      EXPECT_EQ(max_byte_diff(out, ex[std::size_t(k)]), 0) << "k=" << k << " mode=" << int(mode);
    }
  }
}

TEST_F(CompositeFiles, ExposuresOfDifferentSizesAreListed) {
  write_image(dir.file("small.png"), byte_image(32, 20, 3, 1));
  CompositeParams p;
  p.exposures = {paths[0], dir.file("small.png"), paths[1]};
  p.weights = {paths[0], paths[0], paths[0]};
  const std::string err = error_of([&] { composite_files(p, test::context(2)); });
  EXPECT_NE(err.find("the exposures differ in size: " + paths[0] + " 64x40, " + dir.file("small.png") + " 32x20, " +
                     paths[1] + " 64x40"),
            std::string::npos)
      << err;
}

TEST_F(CompositeFiles, ProgressRisesToOneAndCancelThrowsInterrupted) {
  write_image(dir.file("w0.exr"), Image(64, 40, 1, 0.25f));
  write_image(dir.file("w1.exr"), Image(64, 40, 1, 0.75f));
  CompositeParams p;
  p.exposures = {paths[0], paths[1]};
  p.weights = {dir.file("w0.exr"), dir.file("w1.exr")};
  test::ProgressLog log;
  Job job = log.job();
  const Image watched = composite_files(p, test::context(2), job);
  EXPECT_EQ(watched.pixels, composite_files(p, test::context(2)).pixels);
  EXPECT_EQ(log.fractions, (std::vector<double>{1.0 / 3.0, 2.0 / 3.0, 1.0}));
  EXPECT_EQ(log.messages, (std::vector<std::string>{"exposure 1/2", "exposure 2/2", "blended"}));
  CancelToken token;
  job.cancel = &token;
  job.progress = [&](double, std::string_view) { token.request(); };  // after the first exposure
  try {
    (void)composite_files(p, test::context(2), job);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Interrupted);
    EXPECT_STREQ(e.what(), "composite: interrupted");
  }
}

TEST_F(CompositeFiles, NormalizeExposureDividesByTheExposureTime) {
  // Linear EXR exposures at 1/100 s and 1/25 s (4x the light): normalised, the second
  // is scaled by 1/4.
  const Image a = noise_image(32, 16, 3, 7), b = noise_image(32, 16, 3, 8);
  write_image_with_exposure_time(dir.file("a.exr"), a, 0.01);
  write_image_with_exposure_time(dir.file("b.exr"), b, 0.04);
  EXPECT_NEAR(*read_image_info(dir.file("b.exr")).exposure_time, 0.04, 1e-9);
  EXPECT_TRUE(read_image_info(dir.file("b.exr")).is_float);
  write_image(dir.file("w0.exr"), Image(32, 16, 1, 0.0f));
  write_image(dir.file("w1.exr"), Image(32, 16, 1, 1.0f));
  CompositeParams p;
  p.exposures = {dir.file("a.exr"), dir.file("b.exr")};
  p.weights = {dir.file("w0.exr"), dir.file("w1.exr")};
  p.normalize_exposure = true;
  const Image out = composite_files(p, test::context(2));
  for (std::size_t i = 0; i < out.pixels.size(); ++i) ASSERT_NEAR(out.pixels[i], b.pixels[i] * 0.25f, 1e-6f);
  p.normalize_exposure = false;
  EXPECT_LT(max_abs_diff(composite_files(p, test::context(2)), b), 1e-6f);
  // A file without the attribute.
  p.exposures = {dir.file("a.exr"), paths[0]};
  p.normalize_exposure = true;
  write_image(dir.file("w0.exr"), Image(64, 40, 1, 0.5f));
  write_image(dir.file("w1.exr"), Image(64, 40, 1, 0.5f));
  p.exposures = {paths[1], paths[0]};
  EXPECT_NE(error_of([&] { composite_files(p, test::context(2)); }).find("'" + paths[1] + "' has no EXIF ExposureTime"),
            std::string::npos);
}

TEST_F(CompositeFiles, ParamsAreValidated) {
  CompositeParams p;
  p.exposures = {paths[0]};
  p.mask = paths[0];
  EXPECT_NE(error_of([&] { p.validate(); }).find("at least two exposures"), std::string::npos);
  p.exposures = paths;
  p.weights = paths;
  EXPECT_NE(error_of([&] { p.validate(); }).find("not both"), std::string::npos);
  p.mask.clear();
  p.weights = {paths[0]};
  EXPECT_NE(error_of([&] { p.validate(); }).find("weights: 1 weight mask(s) for 3 exposures"), std::string::npos);
  p.weights.clear();
  EXPECT_NE(error_of([&] { p.validate(); }).find("give a mask"), std::string::npos);
  p.mask = paths[0];
  p.mask_colours = {kMagenta, kCyan};
  EXPECT_NE(error_of([&] { p.validate(); }).find("mask_colors: 2 colour(s) for 3"), std::string::npos);
  p.mask_colours.clear();
  p.feather = -1;
  EXPECT_NE(error_of([&] { p.validate(); }).find("feather -1 is out of range"), std::string::npos);
  p.feather = 0;
  EXPECT_EQ(error_of([&] { p.validate(); }), "");
}

// ---- bounded transition (index masks) ------------------------------------------------

TEST(CompositeTransition, PyramidReachAndLevels) {
  EXPECT_EQ(pyramid_reach(0), 0);
  EXPECT_EQ(pyramid_reach(1), 4);
  EXPECT_EQ(pyramid_reach(2), 12);
  EXPECT_EQ(pyramid_reach(3), 28);
  EXPECT_EQ(levels_within(16.0), 2);
  EXPECT_EQ(levels_within(12.0), 2);
  EXPECT_EQ(levels_within(11.9), 1);
  EXPECT_EQ(levels_within(3.0), 0);
  // The reach is real: with 2 levels, a weight step changes nothing farther than 12 px
  // (along x) beyond rounding, and does change the pixels nearer to it.
  ThreadPool pool(2);
  const int w = 96, h = 20;
  const Image dark = noise_image(w, h, 1, 1, 0.01f, 0.02f), light = noise_image(w, h, 1, 2, 2.0f, 4.0f);
  Image wd(w, h, 1, 0.0f), wl(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) (x < 48 ? wd : wl).at(x, y) = 1.0f;
  const Image out = blend_exposures({dark, light}, {wd, wl}, BlendMode::Pyramid, pool, 2);
  float far = 0.0f, near = 0.0f;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < 48; ++x) {
      const float d = std::fabs(out.at(x, y) - dark.at(x, y));
      (48 - x > 12 ? far : near) = std::max(48 - x > 12 ? far : near, d);
    }
  }
  EXPECT_LT(far, 1e-6f);
  EXPECT_GT(near, 1e-3f);
}

TEST(CompositeTransition, UnblendedExposuresLieFartherThanTheTransitionFromAnEdge) {
  const int w = 80, h = 60;
  Image a(w, h, 1, 0.0f), b(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) (x < 50 ? a : b).at(x, y) = 1.0f;
  b.at(10, 30) = 1.0f;  // one pixel of b inside a
  a.at(10, 30) = 0.0f;
  const std::vector<int> u = unblended_exposures({a, b}, 16.0);
  EXPECT_EQ(u[std::size_t(5 * w + 33)], 0);   // 17 px from the first pixel of b (x = 50)
  EXPECT_EQ(u[std::size_t(5 * w + 34)], -1);  // 16 px: in the band
  EXPECT_EQ(u[std::size_t(5 * w + 66)], 1);   // 17 px from the last pixel of a (x = 49)
  EXPECT_EQ(u[std::size_t(5 * w + 65)], -1);
  EXPECT_EQ(u[std::size_t(30 * w + 10)], -1);  // the lone pixel and its surroundings
  EXPECT_EQ(u[std::size_t(30 * w + 22)], -1);  // 12 px from it
  EXPECT_EQ(u[std::size_t(30 * w + 27)], 0);   // 17 px from it, 23 px from b's half
  EXPECT_EQ(u[std::size_t(42 * w + 22)], 0);   // (12, 12) from it: 16.97 px, Euclidean
  EXPECT_EQ(u[std::size_t(41 * w + 21)], -1);  // (11, 11): 15.6 px
}

class CompositeHalo : public ::testing::Test {
 protected:
  // A very dark and a very bright exposure (linear EXR, as a renderer writes them) under
  // a hard index mask: the bright one in a disc of radius 20 in the middle.
  test::TempDir dir;
  ThreadPool pool{2};
  static constexpr int W = 160, H = 120;
  Image dark = noise_image(W, H, 3, 31, 0.01f, 0.02f), bright = noise_image(W, H, 3, 32, 2.0f, 4.0f);
  std::vector<int> label = std::vector<int>(std::size_t(W) * H, 0);
  CompositeParams params;
  void SetUp() override {
    write_image(dir.file("dark.exr"), dark);
    write_image(dir.file("bright.exr"), bright);
    Image mask = solid(W, H, {1, 0, 0});
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) {
        if (std::hypot(x - 80.0, y - 60.0) < 20.0) {
          label[std::size_t(y) * W + x] = 1;
          for (int c = 0; c < 3; ++c) mask.at(x, y, c) = c == 1 ? 1.0f : 0.0f;
        }
      }
    }
    write_image(dir.file("mask.png"), mask);
    params.exposures = {dir.file("dark.exr"), dir.file("bright.exr")};
    params.mask = dir.file("mask.png");
  }
  // Distance from pixel (x, y) to the nearest pixel of the other label (brute force).
  double edge_distance(int x, int y) const {
    double best = 1e9;
    const int mine = label[std::size_t(y) * W + x];
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (label[std::size_t(v) * W + u] != mine) best = std::min(best, std::hypot(u - x, v - y));
    return best;
  }
};

TEST_F(CompositeHalo, PixelsFartherThanTheTransitionAreTheirExposureExactly) {
  // The default: no halo. Every pixel farther than 16 px from the mask's edge is its
  // exposure's value, bit for bit; between 12.5 and 16 px it is within 1% already (the
  // pyramid's reach is 12 px along x or y), far below one 8-bit level: no step at the
  // band's border.
  const Image out = composite_files(params, test::context(2));
  long checked = 0;
  for (int y = 0; y < H; y += 3) {
    for (int x = 0; x < W; x += 3) {
      const double d = edge_distance(x, y);
      const Image& e = label[std::size_t(y) * W + x] ? bright : dark;
      for (int c = 0; c < 3; ++c) {
        if (d > 16.0) {
          ASSERT_EQ(out.at(x, y, c), e.at(x, y, c)) << x << "," << y << " at " << d << " px";
          ++checked;
        } else if (d > 12.5) {
          ASSERT_NEAR(out.at(x, y, c), e.at(x, y, c), 1e-2f * e.at(x, y, c)) << x << "," << y << " at " << d << " px";
        }
      }
    }
  }
  EXPECT_GT(checked, 3000);
}

TEST_F(CompositeHalo, AnUnboundedTransitionLightsUpTheDarkSideFarAway) {
  // --transition 0: the full multi-band blend, as before: its coarse bands spread the
  // bright disc's light 17-28 px into the dark exposure (the halo), and a larger
  // transition allows more levels and a wider band.
  params.transition = 0;
  const Image unbounded = composite_files(params, test::context(2));
  params.transition = 16;
  const Image bounded = composite_files(params, test::context(2));
  double halo = 0;
  for (int y = 0; y < H; ++y) {
    const int x = 80 + 20 + 20;  // 20 px right of the disc
    halo = std::max(halo, double(unbounded.at(x, y, 0) - dark.at(x, y, 0)));
    EXPECT_EQ(bounded.at(x, y, 0), dark.at(x, y, 0));
  }
  EXPECT_GT(halo, 2e-4);  // a few % of the dark exposure (0.01-0.02), 20 px from a disc of radius 20
  params.transition = 30;  // 3 levels (reach 28 px), as many as the unbounded blend has here
  const Image wide = composite_files(params, test::context(2));
  EXPECT_GT(std::fabs(wide.at(120, 60, 0) - dark.at(120, 60, 0)), 1e-4f);
  // Alpha blending with a feather is bounded too; a feather reaching past it is refused.
  params.transition = 16;
  params.blend = BlendMode::Alpha;
  params.feather = 3;
  const Image alpha = composite_files(params, test::context(2));
  EXPECT_EQ(alpha.at(120, 60, 0), dark.at(120, 60, 0));
  EXPECT_GT(std::fabs(alpha.at(101, 60, 0) - dark.at(101, 60, 0)), 1e-3f);
  params.feather = 6;
  EXPECT_NE(error_of([&] { params.validate(); }).find("farther than transition 16 px"), std::string::npos);
  params.feather = 0;
  params.transition = -1;
  EXPECT_NE(error_of([&] { params.validate(); }).find("transition -1 is out of range"), std::string::npos);
}

TEST_F(CompositeHalo, ImagesInMemoryGiveTheBytesOfTheirFiles) {
  const std::vector<Image> exposures{read_linear_image(params.exposures[0], pool), read_linear_image(params.exposures[1], pool)};
  const Image mask = read_image(params.mask);
  const Image files = composite_files(params, test::context(2));
  EXPECT_TRUE(same_bytes(composite_images(params, exposures, &mask, {}, test::context(3)), files));
  // Weight masks, and the checks of composite_files with the given names.
  CompositeParams w = params;
  w.mask.clear();
  w.weights = {"w0", "w1"};
  Image w0(W, H, 1, 0.25f), w1(W, H, 1, 0.75f);
  write_image(dir.file("w0.exr"), w0);
  write_image(dir.file("w1.exr"), w1);
  CompositeParams wf = w;
  wf.weights = {dir.file("w0.exr"), dir.file("w1.exr")};
  EXPECT_TRUE(same_bytes(composite_images(w, exposures, nullptr, {w0, w1}, test::context(2)),
                         composite_files(wf, test::context(2))));
  CompositeParams named = params;
  named.exposures = {"a", "b"};
  const std::vector<Image> mismatched{exposures[0], Image(W / 2, H, 3)};
  EXPECT_EQ(error_of([&] { composite_images(named, mismatched, &mask, {}, test::context(2)); }),
            "the exposures differ in size: a " + std::to_string(W) + "x" + std::to_string(H) + ", b " +
                std::to_string(W / 2) + "x" + std::to_string(H));
  std::vector<Image> nan = exposures;
  nan[1].pixels[7] = std::nanf("");
  EXPECT_EQ(error_of([&] { composite_images(named, nan, &mask, {}, test::context(2)); }),
            "exposure 'b' has a value that is not finite");
  named.normalize_exposure = true;
  EXPECT_EQ(error_of([&] { composite_images(named, exposures, &mask, {}, test::context(2)); }),
            "normalize_exposure needs exposure files (their EXIF ExposureTime)");
}

TEST_F(CompositeHalo, TheSameBytesForAnyThreadCount) {
  EXPECT_TRUE(same_bytes(composite_files(params, test::context(1)), composite_files(params, test::context(3))));
}

// ---- real data ---------------------------------------------------------------------------

TEST(CompositeRealData, ThirdsOfAnExposureStackComeFromTheirExposures) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  ThreadPool pool(2);
  test::TempDir dir;
  for (const char* scene : {"Flowers", "OldHouse", "SeaRock"}) {
    const std::string base = data + "/exposures/" + scene + "/" + scene;
    std::vector<Image> ex;
    CompositeParams p;
    for (int i = 1; i <= 3; ++i) {
      p.exposures.push_back(base + std::to_string(i) + ".jpg");
      ex.push_back(read_image(p.exposures.back()));
    }
    const int w = ex[0].width, h = ex[0].height;
    ASSERT_EQ(w, 1080);
    ASSERT_EQ(h, 720);
    // The mask: left third -> exposure 1, middle -> 2, right -> 3 (at a quarter size).
    const std::vector<Rgb> colours{kMagenta, kYellow, kCyan};
    Image m(w / 4, h / 4, 3);
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x)
        for (int c = 0; c < 3; ++c) m.at(x, y, c) = colours[std::size_t(3 * x / m.width)][std::size_t(c)];
    write_image(dir.file("mask.png"), m);
    p.mask = dir.file("mask.png");
    p.mask_colours = colours;
    Image out = composite_files(p, test::context(2));
    write_linear_image(dir.file("out.png"), std::move(out), PixelDepth::UInt8, pool);
    const Image got = read_image(dir.file("out.png"));
    // 120 px from the seams (which are at 360 and 720) the exposures come through.
    const int boxes[3][2] = {{0, 240}, {480, 600}, {840, 1080}};
    for (int k = 0; k < 3; ++k) {
      const auto [x0, x1] = boxes[k];
      const double own = mean_abs_diff(got, ex[std::size_t(k)], x0, x1, 0, h);
      EXPECT_LT(own, 1.5 / 255.0) << scene << " region " << k;
      for (int j = 0; j < 3; ++j) {
        if (j != k) {
          EXPECT_GT(mean_abs_diff(got, ex[std::size_t(j)], x0, x1, 0, h), 10 * own) << scene << k << j;
        }
      }
    }
  }
}
