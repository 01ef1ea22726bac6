#include <fftw3.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <complex>
#include <cstring>
#include <mutex>
#include <functional>
#include <numeric>
#include <tuple>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/fftw_lock.h"
#include "chiaro/core/rng.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/soften/convolver.h"
#include "chiaro/soften/kernel.h"
#include "chiaro/soften/soften.h"
#include "pattern_test_util.h"
#include "helpers.h"

using namespace chiaro;

namespace {

Image random_image(int w, int h, int c, std::uint64_t seed) {
  Rng rng(seed);
  Image img(w, h, c);
  for (float& v : img.pixels) v = float(rng.uniform());
  return img;
}

double sum(const Image& img) { return std::accumulate(img.pixels.begin(), img.pixels.end(), 0.0); }

double max_diff(const Image& a, const Image& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) m = std::max(m, double(std::abs(a.pixels[i] - b.pixels[i])));
  return m;
}

// Length of the level-t contour of a 1-channel field, by marching squares.
double contour_length(const Image& f, float t) {
  double length = 0;
  for (int y = 0; y + 1 < f.height; ++y) {
    for (int x = 0; x + 1 < f.width; ++x) {
      const float v[4] = {f.at(x, y), f.at(x + 1, y), f.at(x + 1, y + 1), f.at(x, y + 1)};
      const double px[4] = {0, 1, 1, 0}, py[4] = {0, 0, 1, 1};
      std::vector<std::pair<double, double>> pts;
      for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        if ((v[a] >= t) != (v[b] >= t)) {
          const double s = (t - v[a]) / (v[b] - v[a]);
          pts.push_back({px[a] + s * (px[b] - px[a]), py[a] + s * (py[b] - py[a])});
        }
      }
      for (std::size_t i = 0; i + 1 < pts.size(); i += 2) {
        length += std::hypot(pts[i + 1].first - pts[i].first, pts[i + 1].second - pts[i].second);
      }
    }
  }
  return length;
}

struct Spot {
  double circularity, diameter, cx, cy, width, height;
};

// The region above half the maximum: circularity 4 pi A / P^2, equivalent diameter, centroid, extents.
Spot measure_spot(const Image& f) {
  const float peak = *std::max_element(f.pixels.begin(), f.pixels.end());
  const float t = 0.5f * peak;
  double area = 0, cx = 0, cy = 0;
  int x0 = f.width, x1 = -1, y0 = f.height, y1 = -1;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      if (f.at(x, y) >= t) {
        area += 1;
        cx += x;
        cy += y;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
  }
  const double p = contour_length(f, t);
  return {4 * M_PI * area / (p * p), 2 * std::sqrt(area / M_PI), cx / area, cy / area, double(x1 - x0 + 1),
          double(y1 - y0 + 1)};
}

Image delta_image(int w, int h, int x, int y) {
  Image img(w, h, 1, 0.0f);
  img.at(x, y) = 1.0f;
  return img;
}

}  // namespace

TEST(Kernel, DiameterFollowsTheSunsAngle) {
  // 2 tan(0.25 deg) * 10 m / (4 m / 512 px) = 2 * 0.00436335 * 10 * 128 = 11.17018 px.
  EXPECT_NEAR(kernel_diameter_px(10.0, 0.5, 4.0, 512), 11.17018, 1e-5);
  EXPECT_NEAR(kernel_diameter_px(0.0, 0.5, 4.0, 512), 0.0, 1e-12);
  // The penumbra of an edge d above the receiver spans 2 d tan(theta/2), the renderer's sun
  // disk (core/sun.h), not the small-angle tan(theta) d: 0.8284 d at 45 degrees, not d.
  EXPECT_NEAR(kernel_diameter_px(1.0, 45.0, 1.0, 100), 82.84271, 1e-5);
  EXPECT_DOUBLE_EQ(kernel_diameter_px(3.0, 7.0, 2.0, 64), 2.0 * 3.0 * double(std::tan(3.5 * M_PI / 180)) * 32.0);
}

TEST(Kernel, DiskIsNormalisedSymmetricAndHasTheDisksArea) {
  const Image k = disk_kernel(15.0);
  EXPECT_EQ(k.width % 2, 1);
  EXPECT_NEAR(sum(k), 1.0, 1e-5);
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) ASSERT_NEAR(k.at(x, y), k.at(k.width - 1 - x, k.height - 1 - y), 1e-7);
  // Unnormalised, each pixel holds its share of the disk: the peak pixel is 1 = whole.
  const float peak = k.at(k.width / 2, k.height / 2);
  EXPECT_NEAR(1.0 / peak, M_PI * 7.5 * 7.5, 0.01 * M_PI * 7.5 * 7.5);
}

TEST(Convolver, BlurOfAWhitePixelIsTheKernel) {
  ThreadPool pool(2);
  const Image k = disk_kernel(9.0);
  Convolver conv(41, 37, k, EdgeMode::Zero, pool);
  const Image out = conv.convolve(delta_image(41, 37, 20, 18));
  for (int y = 0; y < 37; ++y) {
    for (int x = 0; x < 41; ++x) {
      const int kx = x - 20 + k.width / 2, ky = y - 18 + k.height / 2;
      const float expected = kx >= 0 && ky >= 0 && kx < k.width && ky < k.height ? k.at(kx, ky) : 0.0f;
      ASSERT_NEAR(out.at(x, y), expected, 1e-6) << x << "," << y;
    }
  }
}

TEST(Convolver, PreservesEnergy) {
  ThreadPool pool(2);
  Image img(96, 80, 1, 0.0f);
  const Image noise = random_image(60, 44, 1, 5);
  for (int y = 0; y < 44; ++y)
    for (int x = 0; x < 60; ++x) img.at(x + 18, y + 18) = noise.at(x, y);  // away from the edges
  Convolver conv(96, 80, disk_kernel(21.0), EdgeMode::Zero, pool);
  EXPECT_NEAR(sum(conv.convolve(img)) / sum(img), 1.0, 1e-4);
  Convolver wrap(96, 80, disk_kernel(21.0), EdgeMode::Wrap, pool);
  EXPECT_NEAR(sum(wrap.convolve(random_image(96, 80, 1, 6))) / sum(random_image(96, 80, 1, 6)), 1.0, 1e-4);
}

TEST(Convolver, EqualsDirectConvolution) {
  ThreadPool pool(3);
  Image odd_kernel = random_image(7, 5, 1, 9);  // asymmetric, not normalised: exercises orientation
  for (auto edges : {EdgeMode::Zero, EdgeMode::Mirror, EdgeMode::Wrap}) {
    for (auto [w, h] : {std::pair{37, 23}, std::pair{64, 64}, std::pair{17, 50}}) {
      SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
      const Image img = random_image(w, h, 3, std::uint64_t(w * h));
      Convolver conv(w, h, odd_kernel, edges, pool);
      EXPECT_LT(max_diff(conv.convolve(img), convolve_direct(img, odd_kernel, edges)), 1e-4);
    }
  }
}

TEST(Convolver, ZeroPaddingDoesNotWrapButWrapModeDoes) {
  ThreadPool pool(2);
  Image img(64, 32, 1, 0.0f);
  for (int y = 0; y < 32; ++y) img.at(0, y) = 1.0f;  // light along the left edge only
  const Image k = disk_kernel(11.0);
  const Image zero = Convolver(64, 32, k, EdgeMode::Zero, pool).convolve(img);
  const Image wrap = Convolver(64, 32, k, EdgeMode::Wrap, pool).convolve(img);
  for (int y = 0; y < 32; ++y) {
    EXPECT_LT(std::abs(zero.at(63, y)), 1e-6);  // nothing reaches the right edge
    EXPECT_GT(wrap.at(63, y), 0.05);            // circular: the right edge continues the left
  }
}

TEST(Convolver, SameBytesForAnyThreadCount) {
  const Image img = random_image(300, 211, 1, 3);
  const Image k = disk_kernel(17.0);
  ThreadPool one(1), two(2), five(5);
  for (auto edges : {EdgeMode::Zero, EdgeMode::Mirror}) {
    const Image a = Convolver(300, 211, k, edges, one).convolve(img);
    EXPECT_EQ(Convolver(300, 211, k, edges, two).convolve(img).pixels, a.pixels);
    EXPECT_EQ(Convolver(300, 211, k, edges, five).convolve(img).pixels, a.pixels);
  }
}

TEST(Convolver, ANewKernelGivesTheBytesOfANewConvolver) {
  ThreadPool pool(2);
  const Image img = random_image(120, 90, 1, 5);
  for (auto edges : {EdgeMode::Zero, EdgeMode::Mirror, EdgeMode::Wrap}) {
    SCOPED_TRACE(int(edges));
    Convolver conv(120, 90, disk_kernel(9.0), edges, pool);
    // 8.6 px has the same kernel size (buffers kept); 31 px needs a larger transform (rebuilt).
    for (double d : {8.6, 31.0, 3.0}) {
      const Image k = disk_kernel(d);
      const int pw = conv.padded_width(), ph = conv.padded_height();
      const bool kept = conv.set_kernel(k);
      EXPECT_EQ(kept, edges == EdgeMode::Wrap ||
                          (fast_fft_size(120 + k.width - 1) == pw && fast_fft_size(90 + k.height - 1) == ph))
          << d;
      if (d == 8.6) {
        EXPECT_TRUE(kept);
      }
      if (d == 31.0) {
        EXPECT_EQ(kept, edges == EdgeMode::Wrap);
      }
      EXPECT_EQ(conv.convolve(img).pixels, Convolver(120, 90, k, edges, pool).convolve(img).pixels) << d;
    }
  }
  Convolver wrap(20, 20, disk_kernel(3.0), EdgeMode::Wrap, pool);
  EXPECT_THROW(wrap.set_kernel(disk_kernel(30.0)), Error);  // larger than the tiled image
  EXPECT_EQ(wrap.convolve(random_image(20, 20, 1, 1)).width, 20);  // still usable
}

TEST(Convolver, MirrorSeesTheImageGoOnPastItsEdges) {
  // A constant stays constant to its edges (zero padding darkens them), and kernels
  // larger than the image (a reflection of a reflection) and a thin image work too.
  ThreadPool pool(2);
  for (auto [w, h, d] : {std::tuple{64, 48, 21.0}, std::tuple{9, 40, 31.0}, std::tuple{33, 1, 11.0}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const Image ones(w, h, 1, 1.0f);
    const Image m = Convolver(w, h, disk_kernel(d), EdgeMode::Mirror, pool).convolve(ones);
    for (float v : m.pixels) ASSERT_NEAR(v, 1.0f, 1e-5);
    const Image z = Convolver(w, h, disk_kernel(d), EdgeMode::Zero, pool).convolve(ones);
    EXPECT_LT(z.at(0, 0), 0.6f);
    const Image img = random_image(w, h, 1, std::uint64_t(w + h));
    EXPECT_LT(max_diff(Convolver(w, h, disk_kernel(d), EdgeMode::Mirror, pool).convolve(img),
                       convolve_direct(img, disk_kernel(d), EdgeMode::Mirror)),
              1e-4);
  }
}

TEST(Convolver, RejectsBadKernels) {
  ThreadPool pool(1);
  EXPECT_THROW(Convolver(16, 16, Image(4, 3, 1, 1.0f), EdgeMode::Zero, pool), Error);
  EXPECT_THROW(Convolver(16, 16, Image(31, 31, 1, 1.0f), EdgeMode::Wrap, pool), Error);
  EXPECT_EQ(fast_fft_size(1031), 1050);  // 2 * 3 * 5^2 * 7
  EXPECT_EQ(fast_fft_size(1024), 1024);
}

TEST(Soften, PinholeImagesOfTheSunAreRound) {
  // A small square hole (side 4) in an opaque sheet, blurred by a disk of diameter 41:
  // the light spot is round and as wide as the sun's disk.
  ThreadPool pool(2);
  const double d = 41.0;
  Image sheet(128, 128, 1, 0.0f);
  for (int y = 62; y < 66; ++y)
    for (int x = 62; x < 66; ++x) sheet.at(x, y) = 1.0f;
  const Spot square = measure_spot(Convolver(128, 128, disk_kernel(d), EdgeMode::Zero, pool).convolve(sheet));
  EXPECT_GE(square.circularity, 0.9);
  EXPECT_NEAR(square.diameter, d, std::max(1.0, 0.05 * d));
  // A leaf-shaped hole, 8 px long: round as well.
  Image leaf_hole(128, 128, 1, 0.0f);
  ShapeInstance s;
  s.x = s.y = 0.5;
  s.rot_z = 30;
  const auto counts = render_counts({builtin_leaf()}, {s}, PlaneFrame{128, 128, 8.0 / 128});
  for (std::size_t i = 0; i < counts.size(); ++i) leaf_hole.pixels[i] = counts[i] ? 1.0f : 0.0f;
  const Spot leaf = measure_spot(Convolver(128, 128, disk_kernel(d), EdgeMode::Zero, pool).convolve(leaf_hole));
  EXPECT_GE(leaf.circularity, 0.9);
  EXPECT_NEAR(leaf.diameter, d, std::max(1.0, 0.05 * d));
}

TEST(Soften, CustomFilterShiftsAndStretches) {
  ThreadPool pool(2);
  const Image point = delta_image(101, 101, 50, 50);
  // Off-centre: the filter's only light is in its right quarter -> the blurred point moves right.
  Image off(40, 40, 3, 0.0f);
  for (int y = 18; y < 22; ++y)
    for (int x = 30; x < 34; ++x)
      for (int c = 0; c < 3; ++c) off.at(x, y, c) = 1.0f;
  const Image shifted = Convolver(101, 101, filter_kernel(off, 40.0), EdgeMode::Zero, pool).convolve(point);
  const Spot a = measure_spot(shifted);
  EXPECT_NEAR(a.cx, 50 + 12, 1.5);  // filter pixel 32 of 40 is 12 right of its centre
  EXPECT_NEAR(a.cy, 50, 1.0);
  // Elongated: a 40x10 bar stretches the point horizontally.
  const Image bar(40, 10, 1, 1.0f);
  const Image stretched = Convolver(101, 101, filter_kernel(bar, 40.0), EdgeMode::Zero, pool).convolve(point);
  const Spot b = measure_spot(stretched);
  EXPECT_NEAR(b.width, 40, 2);
  EXPECT_NEAR(b.height, 10, 2);
  EXPECT_THROW(filter_kernel(Image(8, 8, 1, 0.0f), 10.0), Error);  // an all-black filter
}

namespace {

std::vector<ShapeInstance> scattered(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<ShapeInstance> v;
  for (int i = 0; i < n; ++i) {
    ShapeInstance s;
    s.x = rng.uniform();
    s.y = rng.uniform();
    s.rot_z = rng.uniform(-180, 180);
    s.scale = rng.uniform(0.5, 2.0);
    v.push_back(s);
  }
  return v;
}

SoftenParams two_layers() {
  SoftenParams p;
  p.plane_width = 2.0;
  p.layers = {{2.0, 0.5}, {6.0, 0.5}};
  return p;
}

}  // namespace

TEST(Soften, LayersMultiply) {
  chiaro::ExecutionContext pool(2);
  auto inst = scattered(200, 1);
  const SoftenParams p = two_layers();
  assign_layers_and_colours(inst, p, 7);
  Softener soft(p, 128, 96, pool);
  EXPECT_NEAR(soft.kernel_diameters()[1], 2.0 * std::tan(0.5 * p.sun_diameter * M_PI / 180) * 6.0 / (2.0 / 128), 1e-9);
  const SoftMask m = soft.render({builtin_leaf()}, inst, 0.05, true);
  ASSERT_EQ(m.soft.size(), 2u);
  for (std::size_t i = 0; i < m.mask.pixels.size(); ++i) {
    ASSERT_FLOAT_EQ(m.mask.pixels[i], m.soft[0].pixels[i] * m.soft[1].pixels[i]);
  }
  // Each layer's sharp image holds only its own instances.
  std::vector<ShapeInstance> only0;
  for (const auto& s : inst)
    if (s.layer == 0) only0.push_back(s);
  EXPECT_EQ(m.sharp[0].pixels, render_mask({builtin_leaf()}, only0, PlaneFrame{128, 96, 0.05}).pixels);
}

TEST(Soften, LayerAssignment) {
  auto inst = scattered(4000, 2);
  SoftenParams p = two_layers();
  p.layers[0].share = 3.0;  // 3 : 1
  p.layers[1].share = 1.0;
  assign_layers_and_colours(inst, p, 11);
  const auto in0 = std::count_if(inst.begin(), inst.end(), [](const ShapeInstance& s) { return s.layer == 0; });
  EXPECT_NEAR(double(in0) / 4000, 0.75, 4 * std::sqrt(0.75 * 0.25 / 4000));
  // Recorded layers are kept; the same seed gives the same assignment.
  auto again = inst;
  assign_layers_and_colours(again, p, 99);
  EXPECT_EQ(again, inst);
  // "size": the larger instances go to the nearer layer (distance 2 < 6).
  auto by_size = scattered(1000, 3);
  p.assign = "size";
  p.layers[0].share = p.layers[1].share = 1.0;
  assign_layers_and_colours(by_size, p, 1);
  double min_near = 1e9, max_far = 0;
  for (const auto& s : by_size) {
    if (s.layer == 0) min_near = std::min(min_near, s.scale);
    else max_far = std::max(max_far, s.scale);
  }
  EXPECT_GE(min_near, max_far);
}

TEST(Soften, ColourModeGivesEachInstanceOnePaletteColour) {
  chiaro::ExecutionContext pool(2);
  SoftenParams p;
  p.palette = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  p.background = {0, 0, 0};  // a projector: the shapes are the light
  p.layers = {{0.0, 1.0}};   // distance 0: sharp, so pixels show the colours exactly
  auto inst = scattered(60, 4);
  assign_layers_and_colours(inst, p, 5);
  int used[3] = {0, 0, 0};
  for (const auto& s : inst) {
    ASSERT_GE(s.colour, 0);
    ASSERT_LT(s.colour, 3);
    ++used[s.colour];
  }
  EXPECT_GT(used[0] * used[1] * used[2], 0);
  Softener soft(p, 96, 96, pool);
  const SoftMask m = soft.render({builtin_leaf()}, inst, 0.06);
  ASSERT_EQ(m.mask.channels, 3);
  const auto ids = render_ids({builtin_leaf()}, inst, PlaneFrame{96, 96, 0.06});
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const Rgb expected = ids[i] < 0 ? p.background : p.palette[std::size_t(inst[std::size_t(ids[i])].colour)];
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(m.mask.pixels[3 * i + c], expected[std::size_t(c)], 1e-5) << i;
  }
  auto other = scattered(60, 4);
  assign_layers_and_colours(other, p, 6);
  EXPECT_NE(other, inst);  // another seed, other colours
}

TEST(Soften, SameSeedSameBytesAnyThreads) {
  SoftenParams p = two_layers();
  p.palette = {{0.2f, 0.5f, 0.1f}, {0.9f, 0.8f, 0.2f}};
  auto a = scattered(300, 8), b = scattered(300, 8);
  assign_layers_and_colours(a, p, 3);
  assign_layers_and_colours(b, p, 3);
  EXPECT_EQ(a, b);
  chiaro::ExecutionContext one(1), two(2);
  const Image ma = Softener(p, 200, 150, one).render({builtin_leaf()}, a, 0.04).mask;
  const Image mb = Softener(p, 200, 150, two).render({builtin_leaf()}, b, 0.04).mask;
  EXPECT_EQ(ma.pixels, mb.pixels);
}

// Issue 26: a mask rendered into again (render_into, the counts left at zero by the last
// blur) is the same bytes as a fresh render, frame after frame, grey and colour, with the
// layers kept or not.
TEST(Soften, RenderingIntoAKeptMaskGivesTheBytesOfAFreshRender) {
  chiaro::ExecutionContext pool(2);
  SoftenParams grey = two_layers(), colour = two_layers();
  colour.palette = {{0.2f, 0.5f, 0.1f}, {0.9f, 0.8f, 0.2f}};
  for (const SoftenParams& p : {grey, colour}) {
    Softener kept(p, 90, 70, pool), fresh(p, 90, 70, pool);
    SoftMask into;
    for (std::uint64_t frame = 0; frame < 3; ++frame) {
      auto inst = scattered(150, 20 + frame);
      assign_layers_and_colours(inst, p, 3);
      const bool layers = frame == 1;
      kept.render_into(into, {builtin_leaf()}, inst, 0.06, layers);
      const SoftMask expected = fresh.render({builtin_leaf()}, inst, 0.06, layers);
      EXPECT_EQ(into.mask.pixels, expected.mask.pixels) << frame;
      ASSERT_EQ(into.sharp.size(), expected.sharp.size());
      for (std::size_t l = 0; l < into.sharp.size(); ++l) {
        EXPECT_EQ(into.sharp[l].pixels, expected.sharp[l].pixels);
        EXPECT_EQ(into.soft[l].pixels, expected.soft[l].pixels);
      }
    }
  }
}

// masks26: a grey mask without its layers (an animation's frame) is made in loops of its
// own, without the per-pixel choices of the general path (colour, layers kept): it is the
// same bytes as the general path's mask, which is exactly the product of the kept soft
// layers (the first layer written, 1 * v = v), at any thread count, and the layers' counts
// are left at zero for the next frame as the general path leaves them.
TEST(Soften, AGreyMaskWithoutItsLayersIsTheBytesOfTheGeneralPath) {
  chiaro::ExecutionContext one(1), three(3);
  const SoftenParams p = two_layers();
  auto inst = scattered(250, 31);
  assign_layers_and_colours(inst, p, 5);
  Softener a(p, 97, 64, one), b(p, 97, 64, three);
  const SoftMask general = a.render({builtin_leaf()}, inst, 0.06, true);
  ASSERT_EQ(general.soft.size(), 2u);
  for (std::size_t i = 0; i < general.mask.pixels.size(); ++i) {
    ASSERT_EQ(general.mask.pixels[i], general.soft[0].pixels[i] * general.soft[1].pixels[i]) << i;
  }
  EXPECT_EQ(a.render({builtin_leaf()}, inst, 0.06).mask.pixels, general.mask.pixels);
  SoftMask into;
  for (int frame = 0; frame < 2; ++frame) {  // the second frame reads the counts the first left
    b.render_into(into, {builtin_leaf()}, inst, 0.06);
    EXPECT_EQ(into.mask.pixels, general.mask.pixels) << frame;
  }
  EXPECT_EQ(b.render({builtin_leaf()}, inst, 0.06, true).mask.pixels, general.mask.pixels);
  // Not a mask of ones: the instances darken it.
  EXPECT_LT(*std::min_element(general.mask.pixels.begin(), general.mask.pixels.end()), 0.5f);
}

namespace {

// masks26: the zero-padded convolution as the Convolver computed it before its spectrum's
// rows were padded to an odd count of cache lines: every plane in fftwf_alloc'd memory, the
// spectrum's rows padded to a multiple of 16 complex values, rows transformed by an r2c /
// c2r plan, columns by blocks of 16 (and a tail) with the same plan arguments, the
// kernel's spectrum scaled by 1 / (pw ph) and multiplied in, the rows of zeros given a
// spectrum of zeros.
std::vector<float> plain_layout_convolution(const Image& in, const Image& kernel) {
  const int w = in.width, h = in.height, pw = fast_fft_size(w + kernel.width - 1),
            ph = fast_fft_size(h + kernel.height - 1), cw = pw / 2 + 1;
  const int rstride = (2 * cw + 15) / 16 * 16, cstride = (cw + 15) / 16 * 16, block = 16, tail = cw % block;
  float* real = fftwf_alloc_real(std::size_t(rstride) * ph);
  auto* spec = fftwf_alloc_complex(std::size_t(cstride) * ph);
  fftwf_plan fr, ir, fc, ic, fct = nullptr, ict = nullptr;
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fr = fftwf_plan_dft_r2c_1d(pw, real, spec, FFTW_ESTIMATE);
    ir = fftwf_plan_dft_c2r_1d(pw, spec, real, FFTW_ESTIMATE);
    int n[1] = {ph};
    auto col = [&](int howmany, int sign) {
      return fftwf_plan_many_dft(1, n, howmany, spec, nullptr, cstride, 1, spec, nullptr, cstride, 1, sign, FFTW_ESTIMATE);
    };
    fc = col(block, FFTW_FORWARD);
    ic = col(block, FFTW_BACKWARD);
    if (tail) {
      fct = col(tail, FFTW_FORWARD);
      ict = col(tail, FFTW_BACKWARD);
    }
  }
  auto bin = [&](int x, int y) -> std::complex<float>& {
    return reinterpret_cast<std::complex<float>*>(spec + std::size_t(y) * cstride)[x];
  };
  auto columns = [&](fftwf_plan full, fftwf_plan part) {
    for (int x0 = 0; x0 < cw; x0 += block) fftwf_execute_dft(x0 + block > cw ? part : full, spec + x0, spec + x0);
  };
  // The kernel wrapped around the origin, every row and then every column transformed.
  std::fill(real, real + std::size_t(rstride) * ph, 0.0f);
  for (int y = 0; y < kernel.height; ++y)
    for (int x = 0; x < kernel.width; ++x)
      real[std::size_t((y - kernel.height / 2 + ph) % ph) * rstride + std::size_t((x - kernel.width / 2 + pw) % pw)] +=
          kernel.at(x, y);
  for (int y = 0; y < ph; ++y) fftwf_execute_dft_r2c(fr, real + std::size_t(y) * rstride, spec + std::size_t(y) * cstride);
  columns(fc, fct);
  std::vector<std::complex<float>> k(std::size_t(cw) * ph);
  const float scale = 1.0f / (float(pw) * float(ph));
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < cw; ++x) k[std::size_t(y) * cw + x] = bin(x, y) * scale;
  // The image.
  for (int y = 0; y < ph; ++y) {
    if (y >= h) {
      std::fill(&bin(0, y), &bin(0, y) + cw, std::complex<float>(0.0f, 0.0f));
      continue;
    }
    float* r = real + std::size_t(y) * rstride;
    std::fill(r, r + rstride, 0.0f);
    std::copy(in.pixels.begin() + std::ptrdiff_t(y) * w, in.pixels.begin() + std::ptrdiff_t(y + 1) * w, r);
    fftwf_execute_dft_r2c(fr, r, spec + std::size_t(y) * cstride);
  }
  columns(fc, fct);
  for (int y = 0; y < ph; ++y)
    for (int x = 0; x < cw; ++x) bin(x, y) *= k[std::size_t(y) * cw + x];
  columns(ic, ict);
  std::vector<float> out(std::size_t(w) * h);
  for (int y = 0; y < h; ++y) {
    float* r = real + std::size_t(y) * rstride;
    fftwf_execute_dft_c2r(ir, spec + std::size_t(y) * cstride, r);
    std::copy(r, r + w, out.begin() + std::ptrdiff_t(y) * w);
  }
  {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    for (fftwf_plan p : {fr, ir, fc, ic, fct, ict})
      if (p) fftwf_destroy_plan(p);
  }
  fftwf_free(real);
  fftwf_free(spec);
  return out;
}

}  // namespace

// masks26: the spectrum's rows are padded to an odd count of 64-byte lines (40 complex
// values for a 70-wide transform, not 48), the real rows made in one row per thread and the
// spectrum on its own pages; the floats are those of the plain layout, at any thread count.
TEST(Convolver, ItsSpectrumsLayoutGivesTheFloatsOfThePlainLayout) {
  const Image in = random_image(61, 47, 1, 12);
  const Image k = disk_kernel(7.0);
  const std::vector<float> expected = plain_layout_convolution(in, k);
  for (int threads : {1, 3}) {
    ThreadPool pool(threads);
    Convolver conv(61, 47, k, EdgeMode::Zero, pool);
    ASSERT_EQ(conv.padded_width(), 70);
    EXPECT_EQ(conv.spectrum_stride(), 40);
    EXPECT_EQ(conv.convolve(in).pixels, expected) << threads;
  }
  // A size whose spectrum is put on 2-MiB pages (1512 x 1512: 760 x 1512 complex, 9.2 MB).
  const Image big = random_image(1500, 1500, 1, 13);
  ThreadPool pool(2);
  Convolver conv(1500, 1500, k, EdgeMode::Zero, pool);
  ASSERT_EQ(conv.padded_width(), 1512);
  EXPECT_EQ(conv.spectrum_stride(), 760);
  EXPECT_EQ(conv.convolve(big).pixels, plain_layout_convolution(big, k));
}

// convolve_rows gives the bytes of convolve, reading each input row (a mirrored one may be
// read again) before giving any result row.
TEST(Convolver, RowByRowGivesTheBytesOfConvolve) {
  ThreadPool threads(2);
  const Image in = random_image(45, 31, 1, 9);
  for (EdgeMode e : {EdgeMode::Mirror, EdgeMode::Zero, EdgeMode::Wrap}) {
    Convolver conv(45, 31, disk_kernel(7.0), e, threads);
    const Image expected = conv.convolve(in);
    Image out(45, 31, 1);
    std::atomic<int> stores{0};
    std::atomic<bool> load_after_store{false};
    conv.convolve_rows(
        [&](int y, float* row) {
          if (stores.load() > 0) load_after_store = true;
          std::copy(in.pixels.begin() + y * 45, in.pixels.begin() + (y + 1) * 45, row);
        },
        [&](int y, const float* row) {
          ++stores;
          std::copy(row, row + 45, out.pixels.begin() + y * 45);
        });
    EXPECT_EQ(out.pixels, expected.pixels);
    EXPECT_EQ(stores.load(), 31);
    EXPECT_FALSE(load_after_store.load());
  }
}

TEST(Soften, ASoftenerGivenNewParametersRendersAsANewOne) {
  chiaro::ExecutionContext pool(2);
  auto inst = scattered(300, 4);
  SoftenParams p = two_layers();
  assign_layers_and_colours(inst, p, 3);
  Softener kept(p, 160, 120, pool);
  SoftenParams bad = p;
  bad.sun_diameter = -1;
  EXPECT_THROW(kept.set_params(bad), Error);
  EXPECT_EQ(kept.params().sun_diameter, p.sun_diameter);  // unchanged by the refused call
  std::vector<SoftenParams> changes;
  for (double sun : {0.52, 0.6, 2.0}) {
    changes.push_back(p);
    changes.back().sun_diameter = sun;
  }
  changes.push_back(p);
  changes.back().edge = "open";  // another edge mode: new convolvers
  changes.push_back(p);
  changes.back().layers = {{3.0, 1.0}};  // fewer layers
  for (const SoftenParams& c : changes) {
    kept.set_params(c);
    std::vector<ShapeInstance> a = inst;
    for (auto& s : a) s.layer = std::min(s.layer, int(c.layers.size()) - 1);
    EXPECT_EQ(kept.render({builtin_leaf()}, a, 0.05).mask.pixels,
              Softener(c, 160, 120, pool).render({builtin_leaf()}, a, 0.05).mask.pixels)
        << c.sun_diameter << " " << c.edge << " " << c.layers.size();
  }
}

TEST(Soften, TileModeIsSeamless) {
  chiaro::ExecutionContext pool(2);
  SoftenParams p;
  p.plane_width = 1.0;
  p.layers = {{2.0, 1.0}};
  p.tile = true;
  // One square centred on the left edge: drawn on both sides, so the soft mask is mirror
  // symmetric about the seam, and its two edge columns continue each other.
  ShapeInstance s;
  s.x = 0.0;
  s.y = 0.5;
  s.layer = 0;
  const SoftMask m = Softener(p, 64, 64, pool).render({test::square_shape()}, {s}, 0.25, true);
  EXPECT_EQ(m.sharp[0].at(0, 32), 0.0f);
  EXPECT_EQ(m.sharp[0].at(63, 32), 0.0f);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 32; ++x) ASSERT_NEAR(m.mask.at(x, y), m.mask.at(63 - x, y), 1e-5) << x << "," << y;
  // Without tile mode the square is cut at the edge and the right edge stays lit.
  p.tile = false;
  const SoftMask cut = Softener(p, 64, 64, pool).render({test::square_shape()}, {s}, 0.25);
  EXPECT_NEAR(cut.mask.at(63, 32), 1.0f, 1e-5);
}

TEST(Soften, BadParameters) {
  test::TempDir dir;
  auto error = [&](const std::string& toml) -> std::string {
    test::write_file(dir.file("s.toml"), toml);
    return test::error_of([&] {
      SoftenParams p;
      read_soften_params(parse_config_file(dir.file("s.toml")), dir.file("s.toml"), p);
      chiaro::ExecutionContext pool(1);
      Softener(p, 64, 64, pool);
    });
  };
  EXPECT_NE(error("[[soften.layer]]\ndistance = -1\n").find("soften.layer[0].distance"), std::string::npos);
  EXPECT_NE(error("[[soften.layer]]\ndistance = 1e9\n").find("soften.layer[0].distance"), std::string::npos);
  EXPECT_NE(error("[soften]\nplane_width = 0.1\n[[soften.layer]]\ndistance = 100\n").find("larger than the mask"),
            std::string::npos);
  EXPECT_NE(error("[soften]\npalette = []\n").find("palette is empty"), std::string::npos);
  EXPECT_NE(error("[soften]\npalette = [\"#12345\"]\n").find("soften.palette[0]"), std::string::npos);
  EXPECT_NE(error("[soften]\nbackground = \"green\"\n").find("soften.background"), std::string::npos);
  EXPECT_NE(error("[soften]\nsun_diameter = 0\n").find("soften.sun_diameter"), std::string::npos);
  EXPECT_NE(error("[soften]\nedge = \"wrap\"\n").find("soften.edge"), std::string::npos);
  EXPECT_EQ(error("[soften]\nedge = \"open\"\n"), "");
  EXPECT_NE(error("[soften]\nblur = 1\n").find("soften.blur: unknown key"), std::string::npos);
  EXPECT_NE(error("[[soften.layer]]\ndistanse = 1\n").find("distanse"), std::string::npos);
  std::string five;
  for (int i = 0; i < 5; ++i) five += "[[soften.layer]]\ndistance = 1\n";
  EXPECT_NE(error(five).find("1 to 4 layers"), std::string::npos);
  test::write_file(dir.file("empty.png"), "");
  EXPECT_NE(error("[soften]\nfilter = \"empty.png\"\n").find("empty.png"), std::string::npos);  // relative to the file
  test::write_file(dir.file("text.png"), "not an image at all");
  EXPECT_NE(error("[soften]\nfilter = \"text.png\"\n").find("text.png"), std::string::npos);
  EXPECT_EQ(error("[soften]\npalette = [\"#fff\", \"#00ff7f\"]\nbackground = \"#000\"\n"), "");
  EXPECT_EQ(parse_colour("#00ff7f", "c"), (Rgb{0.0f, 1.0f, 127.0f / 255.0f}));
}

namespace {

// One instance of a square far larger than the plane in each layer: every layer, and so
// the sharp mask, is shadow everywhere.
std::vector<ShapeInstance> dark_everywhere(const SoftenParams& p) {
  std::vector<ShapeInstance> v;
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    ShapeInstance s;
    s.scale = 3.0;
    s.layer = int(l);
    v.push_back(s);
  }
  return v;
}

float darkest_edge_max(const Image& m) {
  float worst = 0;
  for (int x = 0; x < m.width; ++x) worst = std::max({worst, m.at(x, 0), m.at(x, m.height - 1)});
  for (int y = 0; y < m.height; ++y) worst = std::max({worst, m.at(0, y), m.at(m.width - 1, y)});
  return worst;
}

}  // namespace

TEST(SoftenDefaults, ADefaultSoftenIsVisiblySoft) {
  // The defaults are the seed's two or three layers at heights that blur a 512 px mask by
  // several pixels: not the 1 px (invisible) blur of one layer at 1 m on a 4 m plane.
  const SoftenParams p;
  ASSERT_GE(p.layers.size(), 2u);
  ASSERT_LE(p.layers.size(), 3u);
  chiaro::ExecutionContext pool(2);
  Softener soft(p, 512, 512, pool);
  for (double d : soft.kernel_diameters()) EXPECT_GE(d, 3.0);
  EXPECT_GE(*std::max_element(soft.kernel_diameters().begin(), soft.kernel_diameters().end()), 8.0);
  auto inst = scattered(600, 21);
  assign_layers_and_colours(inst, p, 1);
  const SoftMask m = soft.render({builtin_leaf()}, inst, 0.04);
  const Image sharp = render_mask({builtin_leaf()}, inst, PlaneFrame{512, 512, 0.04});
  std::size_t changed = 0, grey = 0;
  for (std::size_t i = 0; i < sharp.pixels.size(); ++i) {
    changed += std::abs(m.mask.pixels[i] - sharp.pixels[i]) > 0.1f;
    grey += m.mask.pixels[i] > 0.1f && m.mask.pixels[i] < 0.9f;
  }
  EXPECT_GT(double(changed) / double(sharp.pixels.size()), 0.10);
  EXPECT_GT(double(grey) / double(sharp.pixels.size()), 0.10);
}

TEST(SoftenEdges, ADarkPatternStaysDarkToItsEdges) {
  // A canopy closed everywhere: the default edge mode (the layers mirrored across the
  // frame) keeps the soft mask dark to its last pixel, with a kernel of several pixels.
  chiaro::ExecutionContext pool(2);
  SoftenParams p;
  p.layers = {{16.0, 1.0}};
  for (const SoftenParams& q : {p, SoftenParams{}}) {
    Softener soft(q, 128, 96, pool);
    ASSERT_GE(soft.kernel_diameters().back(), 2.0);
    const SoftMask m = soft.render({test::square_shape()}, dark_everywhere(q), 1.0);
    for (float v : m.mask.pixels) ASSERT_LT(v, 1e-5f);
    EXPECT_LT(darkest_edge_max(m.mask), 1e-5f);
  }
}

TEST(SoftenEdges, OpenEdgesLetTheSkyIn) {
  // edge = "open": a finite canopy under open sky, lit from beyond the frame at its edges;
  // the interior (farther than the kernel's radius) is as dark as with mirrored edges.
  chiaro::ExecutionContext pool(2);
  SoftenParams p;
  p.layers = {{40.0, 1.0}};  // 9.2 px at 128 px on 8 m
  p.edge = "open";
  Softener soft(p, 128, 96, pool);
  const SoftMask m = soft.render({test::square_shape()}, dark_everywhere(p), 1.0);
  EXPECT_GT(darkest_edge_max(m.mask), 0.3f);
  EXPECT_GT(m.mask.at(0, 48), 0.3f);
  EXPECT_LT(m.mask.at(64, 48), 1e-5f);
  // A lit plane with one hole-free shadow in the middle is the same in both modes.
  ShapeInstance s;
  s.layer = 0;
  p.edge = "mirror";
  const Image mirror = Softener(p, 128, 96, pool).render({test::square_shape()}, {s}, 0.2).mask;
  p.edge = "open";
  const Image open = Softener(p, 128, 96, pool).render({test::square_shape()}, {s}, 0.2).mask;
  EXPECT_LT(max_diff(mirror, open), 1e-5);
}

TEST(SoftenEdges, MirroredEdgesGiveTheSameBytesForAnyThreadCount) {
  SoftenParams p;  // the defaults: mirrored edges
  auto a = scattered(300, 8);
  assign_layers_and_colours(a, p, 3);
  chiaro::ExecutionContext one(1), three(3);
  const Image ma = Softener(p, 300, 200, one).render({builtin_leaf()}, a, 0.04).mask;
  const Image mb = Softener(p, 300, 200, three).render({builtin_leaf()}, a, 0.04).mask;
  EXPECT_EQ(ma.pixels, mb.pixels);
}

// Class 6 (issue 28): the soften transforms poll their Job. A cancellation throws
// Interrupted, and the Softener and Convolver stay usable: the next render is the same bytes.
TEST(Soften, CancellationStopsTheTransformsAndLeavesTheSoftenerUsable) {
  chiaro::ExecutionContext pool(2);
  auto inst = scattered(200, 1);
  const SoftenParams p = two_layers();
  assign_layers_and_colours(inst, p, 7);
  CancelToken token;
  token.request();
  Job cancelled;
  cancelled.cancel = &token;
  const auto interrupted = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.kind() == ErrorKind::Interrupted;
    }
    return false;
  };
  EXPECT_TRUE(interrupted([&] { Softener(p, 128, 96, pool, cancelled); }));
  Softener soft(p, 128, 96, pool);
  const Image expected = soft.render({builtin_leaf()}, inst, 0.05).mask;
  // Cancelled once the sharp layers are drawn: inside the first blur.
  CancelToken later;
  Job job;
  job.cancel = &later;
  job.progress = [&](double, std::string_view) { later.request(); };
  EXPECT_TRUE(interrupted([&] { (void)soft.render({builtin_leaf()}, inst, 0.05, false, job); }));
  EXPECT_EQ(soft.render({builtin_leaf()}, inst, 0.05).mask.pixels, expected.pixels);
  // A Convolver: interrupted, then the same bytes as before.
  ThreadPool threads(2);
  Convolver conv(41, 37, disk_kernel(9.0), EdgeMode::Mirror, threads);
  const Image in = delta_image(41, 37, 20, 18);
  const Image out = conv.convolve(in);
  EXPECT_TRUE(interrupted([&] { (void)conv.convolve(in, cancelled); }));
  EXPECT_EQ(conv.convolve(in).pixels, out.pixels);
}
