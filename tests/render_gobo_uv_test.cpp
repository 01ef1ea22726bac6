// The render's gobo_uv AOV (issue 27 §4): where the sun's samples looked the mask up, as an
// STMap (u = (x + 0.5)/W, v = 1 - (y + 0.5)/H of the mask pixel, v up), and the re-light
// in comp: sun_unmasked x mask(gobo_uv) = sun.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "chiaro/core/math.h"
#include "chiaro/core/rng.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "helpers.h"
#include "render_fixtures.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {

constexpr int kU = kGoboUv, kV = kGoboUv + 1, kB = kGoboUv + 2;
constexpr auto box_of = [](const std::string& primitive, Vec3 scale, Vec3 translate) {
  return test::primitive_object(primitive, scale, translate);
};

// A ground plane x in [-2, 1], z in [-1, 1] under a sun from straight above, no ambient; the
// mask plane 4 x 2 centred at the origin; the camera from above frames exactly the mask
// plane (image x = world x, image y = world z).
Scene plane_scene() { return test::overhead_scene(box_of("plane", {3, 1, 2}, {-0.5f, 0, 0}), {0, 1, 0}, 4.0f); }

// The scene's first camera at w x h and `spp` samples, through `mask` (nullptr: none), on `r`
// or on a renderer of its own.
Image render_top(Renderer& r, const Scene& s, int w, int h, int spp, const LightMask* mask) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.spp = spp;
  return r.render(camera_view(s.cameras.front(), w, h), o, mask);
}

Image render_top(const Scene& s, int w, int h, int spp, const LightMask* mask, int threads = 2) {
  Renderer r(s, test::context(threads));
  return render_top(r, s, w, h, spp, mask);
}

// What a compositor does with an STMap: the mask's texel position of (u, v) (v up), looked
// up bilinearly with the edges clamped (texel centres at (x + 0.5)/W), or the nearest texel;
// black outside [0, 1]^2.
bool off_the_mask(float u, float v) { return !(u >= 0 && u <= 1 && v >= 0 && v <= 1); }
float stmap_bilinear(const Image& m, float u, float v) {
  if (off_the_mask(u, v)) return 0.0f;
  const float x = u * float(m.width) - 0.5f, y = (1.0f - v) * float(m.height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y), fx = x - fx0, fy = y - fy0;
  auto t = [&](int i, int j) { return m.at(std::clamp(i, 0, m.width - 1), std::clamp(j, 0, m.height - 1)); };
  const int x0 = int(fx0), y0 = int(fy0);
  return (t(x0, y0) * (1 - fx) + t(x0 + 1, y0) * fx) * (1 - fy) + (t(x0, y0 + 1) * (1 - fx) + t(x0 + 1, y0 + 1) * fx) * fy;
}
int texel_x(const Image& m, float u) { return std::clamp(int(std::floor(u * float(m.width))), 0, m.width - 1); }
int texel_y(const Image& m, float v) { return std::clamp(int(std::floor((1.0f - v) * float(m.height))), 0, m.height - 1); }

// A W x H grey mask of random values in [0.1, 1], constant over `block` x `block` texels.
Image blocky_mask(int w, int h, int block, std::uint64_t seed) {
  Image m(w, h, 1);
  Rng rng(seed, 0x676f626fULL, 0);
  std::vector<float> values(std::size_t((w / block + 1) * (h / block + 1)));
  for (float& v : values) v = 0.1f + 0.9f * rng.uniform_float();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) m.at(x, y) = values[std::size_t((y / block) * (w / block + 1) + x / block)];
  }
  return m;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= double(a.size());
  mb /= double(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

}  // namespace

TEST(RenderGoboUv, StMapConventionThroughATestImage) {
  // An 8 x 4 mask with texel (x, y) = (8y + x + 1)/64 over the 4 x 2 plane; a 16 x 8 camera
  // image of the same frame: camera pixel (cx, cy) sees the mask at u = (cx + 0.5)/16, in
  // texel (cx/2, cy/2), and v = 1 - (cy + 0.5)/8 (v up: the image's top row has v near 1),
  // the outermost camera pixels clamped to the edge texels' centres.
  // The ground ends at x = 1 (camera column 12): beyond it, nothing looked the mask up.
  const Scene s = plane_scene();
  Image m(8, 4, 1);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 8; ++x) m.at(x, y) = float(8 * y + x + 1) / 64.0f;
  }
  const LightMask mask(m, mask_frame(s.sun, 0.5), s.sun.gobo, "ramp");
  const Image img = render_top(s, 16, 8, 1, &mask);
  ASSERT_EQ(img.channels, int(kAovChannels));
  EXPECT_EQ(img.channel_names[kU], "gobo_uv.R");
  EXPECT_EQ(img.channel_names[kB], "gobo_uv.B");
  for (int cy = 0; cy < 8; ++cy) {
    for (int cx = 0; cx < 16; ++cx) {
      const float u = img.at(cx, cy, kU), v = img.at(cx, cy, kV), b = img.at(cx, cy, kB);
      if (cx >= 12) {  // sky
        EXPECT_EQ(b, 0.0f) << cx << "," << cy;
        EXPECT_EQ(u, 0.0f);
        EXPECT_EQ(v, 0.0f);
        continue;
      }
      EXPECT_EQ(b, 1.0f) << cx << "," << cy;
      // The default wrap (clamp) holds the outer half pixels at the edge pixels' centres.
      EXPECT_NEAR(u, std::clamp((float(cx) + 0.5f) / 16.0f, 1.0f / 16, 15.0f / 16), 1e-6f) << cx << "," << cy;
      EXPECT_NEAR(v, std::clamp(1.0f - (float(cy) + 0.5f) / 8.0f, 1.0f / 8, 7.0f / 8), 1e-6f) << cx << "," << cy;
      EXPECT_EQ(texel_x(m, u), cx / 2);
      EXPECT_EQ(texel_y(m, v), cy / 2);
      // The re-light, bilinear as the renderer looks up: exact.
      const float unmasked = img.at(cx, cy, kSunUnmasked);
      EXPECT_NEAR(unmasked, 0.5f, 1e-5f);
      EXPECT_NEAR(img.at(cx, cy, kSun), unmasked * stmap_bilinear(m, u, v), 1e-6f) << cx << "," << cy;
    }
  }
  // The top-left texel (value 1/64) is at v near 1, the bottom-left one (25/64) near 0.
  EXPECT_EQ(m.at(texel_x(m, img.at(0, 0, kU)), texel_y(m, img.at(0, 0, kV))), 1.0f / 64);
  EXPECT_EQ(m.at(texel_x(m, img.at(0, 7, kU)), texel_y(m, img.at(0, 7, kV))), 25.0f / 64);
  // Without a mask nothing looks one up: gobo_uv is 0.
  const Image none = render_top(s, 16, 8, 1, nullptr);
  for (int c : {kU, kV, kB}) EXPECT_EQ(none.at(3, 3, c), 0.0f);
  EXPECT_GT(none.at(3, 3, kSun), 0.4f);
}

TEST(RenderGoboUv, ShadowedSamplesDoNotLookUp) {
  // A box on the ground under a tilted sun, seen from above: the shadowed ground has no sun
  // term, so no look-up (B = 0, u = v = 0); the lit ground and the box's top have B = 1 and
  // the uv of their own point.
  Scene s = plane_scene();
  s.objects[0] = box_of("plane", {40, 1, 40}, {0, 0, 0});
  s.objects.push_back(box_of("box", {1, 1, 1}, {0, 0.5f, 0}));
  const float e = 45.0f * kPiF / 180.0f;
  s.sun.direction = {std::cos(e), std::sin(e), 0};
  s.cameras[0].width = 6;
  const LightMask mask(Image(8, 4, 1, 1.0f), mask_frame(s.sun, 0.5), s.sun.gobo, "white");
  const Image img = render_top(s, 48, 48, 1, &mask);
  int shadowed = 0, lit = 0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 48; ++x) {
      const float b = img.at(x, y, kB);
      EXPECT_EQ(b, img.at(x, y, kSunUnmasked) > 0 ? 1.0f : 0.0f) << x << "," << y;
      if (b == 0.0f) {
        EXPECT_EQ(img.at(x, y, kU), 0.0f);
        EXPECT_EQ(img.at(x, y, kV), 0.0f);
        ++shadowed;
      } else {
        ++lit;
      }
    }
  }
  // The shadow beside the box: x in [-1.5, -0.5], z in [-0.5, 0.5], 1/36 of the view.
  EXPECT_NEAR(double(shadowed) / (48 * 48), 1.0 / 36, 0.01);
  EXPECT_GT(lit, 2000);
  // A lit ground pixel's uv is its own point's mask position (x = -3 + 6 (px + 0.5)/48).
  float mu, mv;
  const int px = 40, py = 10;
  mask.lookup_position({-3 + 6 * (float(px) + 0.5f) / 48, 0, -3 + 6 * (float(py) + 0.5f) / 48}, mu, mv);
  EXPECT_NEAR(img.at(px, py, kU), mu, 1e-5f);
  EXPECT_NEAR(img.at(px, py, kV), 1 - mv, 1e-5f);
}

TEST(RenderGoboUv, LookupPositionFollowsTheWrap) {
  // A 4 x 2 mask over a 4 x 2 plane; u = 1.3 (0.3 beyond the right edge) in each wrap; the
  // STMap look-up there is the renderer's (before invert/density/tint).
  Image m(4, 2, 1);
  m.pixels = {0.0f, 0.25f, 0.5f, 1.0f, 0.1f, 0.2f, 0.3f, 0.4f};
  const MaskFrame f = test::overhead_frame(4, 2);
  const Vec3 p = f.point(1.3f, 0.4f);
  const std::pair<GoboControls::Wrap, float> cases[] = {{GoboControls::Wrap::Clamp, 0.875f},
                                                        {GoboControls::Wrap::Black, 1.3f},
                                                        {GoboControls::Wrap::Repeat, 0.3f},
                                                        {GoboControls::Wrap::Mirror, 0.7f}};
  for (const auto& [wrap, expected] : cases) {
    GoboControls g;
    g.wrap = wrap;
    const LightMask mask(m, f, g, "m");
    float mu, mv;
    mask.lookup_position(p, mu, mv);
    EXPECT_NEAR(mu, expected, 1e-6f) << int(wrap);
    EXPECT_NEAR(mv, 0.4f, 1e-6f) << int(wrap);
    if (wrap != GoboControls::Wrap::Black) {
      EXPECT_NEAR(stmap_bilinear(m, mu, 1 - mv), mask.at(p).x, 1e-6f) << int(wrap);
    }
  }
  // Offset, rotation and scale move the look-up: the 180-degree turn about the centre
  // sends u = 1/8 to 7/8 and v = 1/4 to 3/4; an offset of a pixel shifts u by 1/4.
  GoboControls g;
  g.rotation = 180.0f;
  float mu, mv;
  LightMask(m, f, g, "m").lookup_position(f.point(0.125f, 0.25f), mu, mv);
  EXPECT_NEAR(mu, 0.875f, 1e-5f);
  EXPECT_NEAR(mv, 0.75f, 1e-5f);
  g = GoboControls{};
  g.offset_u = 0.25f;
  LightMask(m, f, g, "m").lookup_position(f.point(0.625f, 0.25f), mu, mv);
  EXPECT_NEAR(mu, 0.375f, 1e-6f);
  g = GoboControls{};
  g.scale = 2.0f;
  LightMask(m, f, g, "m").lookup_position(f.point(0.5f + 2 * (0.375f - 0.5f), 0.5f), mu, mv);
  EXPECT_NEAR(mu, 0.375f, 1e-6f);
}

TEST(RenderGoboUv, ReLightInCompAtOneSampleIsExact) {
  // The built-in scene (silhouettes, shadows, ground beyond the mask plane) through a 64 x 64
  // mask constant over 4 x 4 blocks, for the wraps black (the scene's), clamp and mirror:
  // sun = sun_unmasked x mask(gobo_uv) to 1e-5 with the renderer's bilinear look-up; where
  // the look-up's 2 x 2 texels lie in one block the nearest texel gives the same (the
  // filter does not matter there).
  const Image m = blocky_mask(64, 64, 4, 7);
  const Scene s = builtin_scene();
  Renderer r(s, test::context(2));
  for (GoboControls::Wrap wrap : {GoboControls::Wrap::Black, GoboControls::Wrap::Clamp, GoboControls::Wrap::Mirror}) {
    GoboControls gobo = s.sun.gobo;
    gobo.wrap = wrap;
    const LightMask mask(m, mask_frame(s.sun, 1.0), gobo, "blocks");
    const Image img = render_top(r, s, 96, 54, 1, &mask);
    int lit = 0, inside = 0;
    double worst = 0;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const float b = img.at(x, y, kB), u = img.at(x, y, kU), v = img.at(x, y, kV);
        ASSERT_TRUE(b == 0.0f || b == 1.0f);
        for (int k = 0; k < 3; ++k) {
          const float relit = img.at(x, y, kSunUnmasked + k) * stmap_bilinear(m, u, v);
          worst = std::max(worst, double(std::abs(relit - img.at(x, y, kSun + k))));
        }
        if (b == 0.0f) continue;
        ++lit;
        const float tx = u * 64 - 0.5f, ty = (1 - v) * 64 - 0.5f;
        const int x0 = std::clamp(int(std::floor(tx)), 0, 63), x1 = std::clamp(x0 + 1, 0, 63);
        const int y0 = std::clamp(int(std::floor(ty)), 0, 63), y1 = std::clamp(y0 + 1, 0, 63);
        if (x0 / 4 == x1 / 4 && y0 / 4 == y1 / 4) {
          ++inside;
          const float nearest = off_the_mask(u, v) ? 0.0f : m.at(texel_x(m, u), texel_y(m, v));
          EXPECT_NEAR(img.at(x, y, kSun), img.at(x, y, kSunUnmasked) * nearest, 1e-5f) << x << "," << y;
        }
      }
    }
    EXPECT_LE(worst, 1e-5) << int(wrap);
    EXPECT_GT(lit, 1500) << int(wrap);
    EXPECT_GT(inside, lit / 3) << int(wrap);
  }
}

TEST(RenderGoboUv, NearestFilterReLightsEveryTexelExactly) {
  // [sun] filter = "nearest" at 1 spp: gobo_uv is the centre of the texel read, so a nearest
  // STMap re-lights with any mask, texel by texel (no blocks), for every wrap, a turned and
  // scaled gobo included: sun = sun_unmasked x mask(gobo_uv) to 1e-5.
  const Image m = blocky_mask(48, 48, 1, 5);
  const Scene s = builtin_scene();
  Renderer r(s, test::context(2));
  for (GoboControls::Wrap wrap : {GoboControls::Wrap::Black, GoboControls::Wrap::Clamp, GoboControls::Wrap::Mirror,
                                  GoboControls::Wrap::Repeat}) {
    GoboControls gobo = s.sun.gobo;
    gobo.wrap = wrap;
    gobo.filter = GoboControls::Filter::Nearest;
    gobo.rotation = 17.0f;
    gobo.scale = 0.8f;
    const LightMask mask(m, mask_frame(s.sun, 1.0), gobo, "texels");
    const Image img = render_top(r, s, 96, 54, 1, &mask);
    int lit = 0;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const float u = img.at(x, y, kU), v = img.at(x, y, kV);
        if (img.at(x, y, kB) == 0.0f) continue;
        ++lit;
        const float t = off_the_mask(u, v) ? 0.0f : m.at(texel_x(m, u), texel_y(m, v));
        for (int k = 0; k < 3; ++k)
          ASSERT_NEAR(img.at(x, y, kSun + k), img.at(x, y, kSunUnmasked + k) * t, 1e-5f) << int(wrap) << " " << x << "," << y;
      }
    }
    EXPECT_GT(lit, 1500) << int(wrap);
  }
}

TEST(RenderGoboUv, ReLightInCompCorrelatesAtFourSamples) {
  // At 4 spp silhouettes and penumbrae average uv over the samples that looked up:
  // the re-light is no longer exact but correlates with the rendered sun.
  Scene s = builtin_scene();
  const Image m = blocky_mask(32, 32, 4, 11);
  const LightMask mask(m, mask_frame(s.sun, 1.0), s.sun.gobo, "blocks");
  const Image img = render_top(s, 96, 54, 4, &mask);
  std::vector<double> sun, relit;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (img.at(x, y, kB) == 0.0f) continue;
      EXPECT_GT(img.at(x, y, kSunUnmasked + 1), 0.0f);
      sun.push_back(img.at(x, y, kSun + 1));
      relit.push_back(double(img.at(x, y, kSunUnmasked + 1)) * stmap_bilinear(m, img.at(x, y, kU), img.at(x, y, kV)));
    }
  }
  ASSERT_GT(sun.size(), 1500u);
  const double rho = correlation(sun, relit);
  EXPECT_GE(rho, 0.99);
  RecordProperty("correlation", std::to_string(rho));
}

TEST(RenderGoboUv, SameBytesForAnyThreadCount) {
  // A box on the ground, a tilted sun with a disk (penumbrae), a repeated, turned mask.
  Scene s = plane_scene();
  s.objects[0] = box_of("plane", {40, 1, 40}, {0, 0, 0});
  s.objects.push_back(box_of("box", {1, 1, 1}, {0, 0.5f, 0}));
  s.sun.direction = normalize(Vec3{0.6f, 1.0f, 0.3f});
  s.sun.angular_diameter = 4.0f;
  s.sun.gobo.wrap = GoboControls::Wrap::Repeat;
  s.sun.gobo.rotation = 20.0f;
  const Image m = blocky_mask(16, 16, 1, 3);
  const LightMask mask(m, mask_frame(s.sun, 1.0), s.sun.gobo, "blocks");
  const Image a = render_top(s, 64, 36, 4, &mask, 1);
  const Image b = render_top(s, 64, 36, 4, &mask, 3);
  EXPECT_EQ(a.pixels, b.pixels);
  // The other channels are those of a render without gobo_uv.
  Renderer r(s, test::context(2));
  RenderOptions o;
  o.width = 64;
  o.height = 36;
  o.spp = 4;
  o.aovs = kAovsAll & ~unsigned(kAovsGoboUv);
  const Image c = r.render(camera_view(s.cameras.front(), 64, 36), o, &mask);
  ASSERT_EQ(c.channels, int(kGoboUv));
  for (std::size_t p = 0; p < std::size_t(64 * 36); ++p) {
    for (int k = 0; k < kGoboUv; ++k) ASSERT_EQ(c.pixels[p * kGoboUv + std::size_t(k)], a.pixels[p * kAovChannels + std::size_t(k)]);
  }
}
