// The renderer: Lambert, the light mask's projection and controls, shadows, AOVs, scenes.
#include <gtest/gtest.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "chiaro/composite/linear_image.h"
#include "chiaro/core/colour.h"
#include "chiaro/core/colour_image.h"
#include "chiaro/core/error.h"
#include "chiaro/core/thread_pool.h"
#include "chiaro/core/math.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/soften/kernel.h"
#include "chiaro/soften/params.h"
#include "helpers.h"
#include "render_fixtures.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {


SceneObject object_of(const std::string& primitive, Vec3 scale, Vec3 translate, Vec3 albedo = {0.5f, 0.5f, 0.5f}) {
  return test::primitive_object(primitive, scale, translate, albedo);
}

// A large ground plane, no ambient, a sun `elevation` degrees above the +x horizon, and an
// orthographic camera looking straight down (image x = world x, image y = world z).
Scene ground_scene(float elevation_deg, float view_width = 6.0f) {
  const float e = elevation_deg * kPiF / 180.0f;
  return test::overhead_scene(object_of("plane", {40, 1, 40}, {0, 0, 0}), {std::cos(e), std::sin(e), 0}, view_width);
}

Image render_view(const Scene& s, const View& v, int w, int h, int spp, const LightMask* mask = nullptr, int threads = 2) {
  Renderer r(s, test::context(threads));
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.spp = spp;
  return r.render(v, o, mask);
}

Image render_camera(const Scene& s, int w, int h, int spp, const LightMask* mask = nullptr, int threads = 2) {
  return render_view(s, camera_view(s.cameras.front(), w, h), w, h, spp, mask, threads);
}

float aov(const Image& img, int x, int y, int channel) { return img.at(x, y, channel); }

std::string scene_error(const std::string& path) {
  return test::error_of([&] { load_scene(path); });
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const char* kBaseScene = R"(
[render]
size = [64, 36]
spp = 1
camera = "main"

[sun]
direction = [0.3, 1.0, 0.2]

[[object]]
name = "ground"
primitive = "plane"
scale = [10, 1, 10]

[[camera]]
name = "main"
position = [0, 3, 6]
look_at = [0, 0, 0]
)";

}  // namespace

TEST(RenderLambert, RadianceFollowsCosineOfTheSunAngle) {
  // A plane lit at incidence alpha: sun = albedo/pi * E * cos(alpha) = 0.5 cos(alpha) here.
  for (float incidence : {0.0f, 30.0f, 60.0f, 80.0f}) {
    const Image img = render_camera(ground_scene(90.0f - incidence), 16, 16, 1);
    const float expected = 0.5f * std::cos(incidence * kPiF / 180.0f);
    for (int y = 0; y < 16; y += 5) {
      for (int x = 0; x < 16; x += 5) {
        EXPECT_NEAR(aov(img, x, y, kSun), expected, 0.01f * expected) << "incidence " << incidence;
        EXPECT_EQ(aov(img, x, y, kBeauty), aov(img, x, y, kSun));  // no ambient
        EXPECT_EQ(aov(img, x, y, kAlpha), 1.0f);
        EXPECT_NEAR(aov(img, x, y, kNormal + 1), 1.0f, 1e-6f);
        EXPECT_NEAR(aov(img, x, y, kDepth), 10.0f, 1e-4f);
      }
    }
  }
}

TEST(RenderShadow, UnitBoxShadowMatchesTheAnalyticArea) {
  // A unit box on the ground, sun at elevation e towards +x: the ground shadow beside the
  // box is x in [-0.5 - cot(e), -0.5], z in [-0.5, 0.5]; its area is cot(e).
  for (float elevation : {45.0f, 30.0f}) {
    Scene s = ground_scene(elevation);
    s.objects.push_back(object_of("box", {1, 1, 1}, {0, 0.5f, 0}));
    const int n = 600;
    const Image img = render_camera(s, n, n, 1);
    const double pixel = 6.0 / n;
    double area = 0, cx = 0, cz = 0;
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const bool ground = aov(img, x, y, kDepth) > 9.5f;
        if (ground && aov(img, x, y, kSunUnmasked) == 0.0f) {
          area += pixel * pixel;
          cx += (x + 0.5) * pixel - 3.0;
          cz += (y + 0.5) * pixel - 3.0;
        }
      }
    }
    const double cot = 1.0 / std::tan(elevation * kPiF / 180.0);
    const double count = area / (pixel * pixel);
    EXPECT_NEAR(area, cot, 0.02 * cot) << "elevation " << elevation;
    EXPECT_NEAR(cx / count, -0.5 - cot / 2, 0.02 * cot) << "elevation " << elevation;
    EXPECT_NEAR(cz / count, 0.0, 0.02) << "elevation " << elevation;
  }
}

TEST(RenderShadow, SunDiameterGivesAPenumbraOnlyWithSeveralSamples) {
  Scene s = ground_scene(45.0f);
  s.objects.push_back(object_of("box", {1, 1, 1}, {0, 0.5f, 0}));
  s.sun.angular_diameter = 8.0f;
  auto partial = [&](int spp) {
    const Image img = render_camera(s, 120, 120, spp);
    int count = 0;
    for (int y = 0; y < 120; ++y) {
      for (int x = 0; x < 120; ++x) {
        const float v = aov(img, x, y, kSunUnmasked) / (0.5f * std::cos(45.0f * kPiF / 180.0f));
        if (aov(img, x, y, kDepth) > 9.5f && v > 0.05f && v < 0.95f) ++count;
      }
    }
    return count;
  };
  EXPECT_EQ(partial(1), 0);    // hard shadow: only the sun's centre
  EXPECT_GT(partial(16), 60);  // the shadow's edges soften
}

TEST(RenderShadow, PenumbraIsSoftensKernel) {
  // One formula for the sun's blur (core/sun.h): under a sun of angular diameter theta at
  // the zenith, the ground beside an edge d above it sees the edge cross the sun's disk over
  // |s| <= R = d tan(theta/2), the radius of soften's kernel for a layer at distance d. For
  // a uniform disk, the blocked fraction b(s) at distance s outside the edge's line
  // integrates to 2R / (3 pi) over the lit side (n.l weights the disk's rim a little less:
  // 0.6% less here). theta is large, where the small-angle tan(theta) d would be 15% wider.
  const float theta = 40.0f;
  Scene s = ground_scene(90.0f, 2.0f);
  s.sun.angular_diameter = theta;
  s.objects.push_back(object_of("box", {20, 0.001f, 20}, {10, 1, 0}));  // edge at x = 0, lower face y = 0.9995
  const int w = 200, h = 40;
  const Image img = render_camera(s, w, h, 64);
  const double pixel = 2.0 / w;
  double lit = 0;  // the unshadowed ground (x < -0.5, beyond R): n.l < 1 over the disk, so below 0.5
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w / 4; ++x) lit += aov(img, x, y, kSunUnmasked) / (h * (w / 4));
  }
  double blocked = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w / 2; ++x) {  // world x < 0: the ground, lit side
      ASSERT_GT(aov(img, x, y, kDepth), 9.5f);
      blocked += (1.0 - aov(img, x, y, kSunUnmasked) / lit) * pixel / h;
    }
  }
  const double r = 0.5 * kernel_diameter_px(0.9995, theta, 2.0, w) * pixel;  // world units
  EXPECT_NEAR(r, 0.9995 * std::tan(20.0 * kPi / 180), 1e-9);
  EXPECT_NEAR(blocked, 2 * r / (3 * kPi), 0.02 * 2 * r / (3 * kPi));  // measured: 0.3% below
}

TEST(RenderDeterminism, SameBytesForAnyThreadCount) {
  Scene s = builtin_scene();
  const Image a = render_camera(s, 96, 54, 4, nullptr, 1);
  const Image b = render_camera(s, 96, 54, 4, nullptr, 2);
  const Image c = render_camera(s, 96, 54, 4, nullptr, 3);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(a.pixels, c.pixels);
  // Another seed samples differently.
  Renderer r(s, test::context(2));
  RenderOptions o;
  o.width = 96;
  o.height = 54;
  o.spp = 4;
  o.seed = 2;
  EXPECT_NE(r.render(camera_view(s.cameras.front(), 96, 54), o, nullptr).pixels, a.pixels);
}

TEST(RenderMask, UniformMaskScalesSunDirectExactly) {
  Scene s = builtin_scene();
  s.sun.gobo.wrap = GoboControls::Wrap::Clamp;  // the mask's value beyond the plane too
  const MaskFrame frame = mask_frame(s.sun, 1.0);
  const Image none = render_camera(s, 80, 45, 4);
  const LightMask white(Image(8, 8, 1, 1.0f), frame, s.sun.gobo, "white");
  const Image with_white = render_camera(s, 80, 45, 4, &white);
  // A white mask is no mask, but for gobo_uv (where it was looked up; 0 without a mask).
  for (std::size_t p = 0; p < std::size_t(80 * 45); ++p) {
    for (int c = 0; c < kGoboUv; ++c) {
      ASSERT_EQ(none.pixels[p * kAovChannels + std::size_t(c)], with_white.pixels[p * kAovChannels + std::size_t(c)]);
    }
  }
  const float m = 0.37f;
  const LightMask grey(Image(8, 8, 1, m), frame, s.sun.gobo, "grey");
  const Image masked = render_camera(s, 80, 45, 4, &grey);
  int lit = 0;
  for (int y = 0; y < 45; ++y) {
    for (int x = 0; x < 80; ++x) {
      for (int k = 0; k < 3; ++k) {
        const float unmasked = aov(none, x, y, kSun + k);
        EXPECT_EQ(aov(masked, x, y, kSunUnmasked + k), unmasked);
        EXPECT_NEAR(aov(masked, x, y, kSun + k), m * unmasked, 1e-6f * (1 + unmasked));
        EXPECT_NEAR(aov(masked, x, y, kBeauty + k), aov(masked, x, y, kSun + k) + aov(masked, x, y, kAmbient + k), 1e-5f);
        if (aov(masked, x, y, kAlpha) == 1.0f) {
          EXPECT_NEAR(aov(masked, x, y, kMask + k), m, 1e-6f);
        }
      }
      lit += aov(none, x, y, kSun) > 0.05f;
    }
  }
  EXPECT_GT(lit, 1000);
}

TEST(RenderMask, LightViewShowsAMaskPixelAtThatPixel) {
  // A mask black except a white 4x4 square at pixels (40..43, 12..15): in the view from
  // the sun, the lit ground is exactly there, for a tilted sun and another view size.
  Scene s = ground_scene(55.0f);
  s.sun.direction = normalize(Vec3{0.4f, 0.8f, -0.3f});
  s.sun.centre = {0.3f, 0, -0.2f};
  s.sun.up = {0, 1, 0};
  Image m(64, 64, 1, 0.0f);
  for (int y = 12; y < 16; ++y) {
    for (int x = 40; x < 44; ++x) m.at(x, y) = 1.0f;
  }
  const LightMask mask(m, mask_frame(s.sun, 1.0), s.sun.gobo, "square");
  Renderer r(s, test::context(2));
  for (int size : {64, 128}) {
    RenderOptions o;
    o.width = o.height = size;
    o.spp = 1;
    const Image img = r.render(light_view(mask.frame(), r.light_view_lift(mask.frame())), o, &mask);
    const int k = size / 64;
    int lit = 0, minx = size, maxx = -1, miny = size, maxy = -1;
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        if (aov(img, x, y, kSun) > 0.25f * aov(img, x, y, kSunUnmasked)) {
          ++lit;
          minx = std::min(minx, x);
          maxx = std::max(maxx, x);
          miny = std::min(miny, y);
          maxy = std::max(maxy, y);
        }
      }
    }
    EXPECT_GT(lit, 0);
    EXPECT_NEAR(minx, 40 * k, 1) << size;
    EXPECT_NEAR(maxx, 44 * k - 1, 1) << size;
    EXPECT_NEAR(miny, 12 * k, 1) << size;
    EXPECT_NEAR(maxy, 16 * k - 1, 1) << size;
    EXPECT_NEAR(aov(img, 42 * k, 14 * k, kMask), 1.0f, 1e-6f);
  }
}

TEST(RenderMask, ProjectionFollowsTheSunDirection) {
  // A point P and P moved along the sun direction see the same mask value.
  Scene s = ground_scene(50.0f);
  const MaskFrame f = mask_frame(s.sun, 1.0);
  const Vec3 p{0.7f, 0.0f, -0.4f};
  float u0, v0, u1, v1;
  f.project(p, u0, v0);
  f.project(p + normalize(s.sun.direction) * 2.5f, u1, v1);
  EXPECT_NEAR(u0, u1, 1e-5f);
  EXPECT_NEAR(v0, v1, 1e-5f);
  // The plane point of (u, v) projects back to (u, v).
  f.project(f.point(0.2f, 0.9f), u1, v1);
  EXPECT_NEAR(u1, 0.2f, 1e-5f);
  EXPECT_NEAR(v1, 0.9f, 1e-5f);
  EXPECT_NEAR(dot(f.right, f.forward), 0.0f, 1e-6f);
  EXPECT_NEAR(dot(f.up, f.forward), 0.0f, 1e-6f);
}

TEST(RenderMask, GoboControls) {
  // A 4 x 1 mask 0, 0.25, 0.5, 1: pixel centres at u = 1/8, 3/8, 5/8, 7/8.
  Image m(4, 1, 1);
  m.pixels = {0.0f, 0.25f, 0.5f, 1.0f};
  const MaskFrame f = test::overhead_frame(4, 1);
  auto at = [&](const GoboControls& g, float u) { return LightMask(m, f, g, "m").at_uv(u, 0.5f).x; };
  GoboControls g;
  EXPECT_FLOAT_EQ(at(g, 3.0f / 8), 0.25f);
  EXPECT_FLOAT_EQ(at(g, 0.5f), 0.375f);  // bilinear between 0.25 and 0.5
  EXPECT_FLOAT_EQ(at(g, 1.3f), 1.0f);    // clamp: the edge value
  g.wrap = GoboControls::Wrap::Black;
  EXPECT_FLOAT_EQ(at(g, 1.3f), 0.0f);
  EXPECT_FLOAT_EQ(at(g, 5.0f / 8), 0.5f);
  g.wrap = GoboControls::Wrap::Repeat;
  EXPECT_FLOAT_EQ(at(g, 1.0f + 3.0f / 8), 0.25f);
  g.wrap = GoboControls::Wrap::Mirror;
  EXPECT_FLOAT_EQ(at(g, 1.0f + 1.0f / 8), 1.0f);  // mirrored: the last pixel again
  EXPECT_FLOAT_EQ(at(g, 1.0f + 3.0f / 8), 0.5f);
  g = GoboControls{};
  g.invert = true;
  EXPECT_FLOAT_EQ(at(g, 3.0f / 8), 0.75f);
  g.density = 0.5f;  // inverted 0.75 at half density: 1 - 0.5 * 0.25
  EXPECT_FLOAT_EQ(at(g, 3.0f / 8), 0.875f);
  g = GoboControls{};
  g.density = 0.0f;
  EXPECT_FLOAT_EQ(at(g, 1.0f / 8), 1.0f);
  g = GoboControls{};
  g.offset_u = 0.25f;  // the mask moves right by one pixel
  EXPECT_FLOAT_EQ(at(g, 5.0f / 8), 0.25f);
  g = GoboControls{};
  g.scale = 2.0f;  // enlarged about the centre: u = 0.5 + 2 * (1/8 - 0.5 + ...)
  EXPECT_FLOAT_EQ(at(g, 0.5f + 2 * (3.0f / 8 - 0.5f)), 0.25f);
  g = GoboControls{};
  g.tint = {0.5f, 1.0f, 0.25f};
  const Vec3 t = LightMask(m, f, g, "m").at_uv(7.0f / 8, 0.5f);
  EXPECT_FLOAT_EQ(t.x, 0.5f);
  EXPECT_FLOAT_EQ(t.z, 0.25f);
  // Rotation by 180 degrees turns the mask about the plane's centre.
  g = GoboControls{};
  g.rotation = 180.0f;
  EXPECT_NEAR(at(g, 1.0f / 8), 1.0f, 1e-5f);
  // Colour masks keep their channels.
  Image rgb(1, 1, 3);
  rgb.pixels = {0.1f, 0.2f, 0.3f};
  const Vec3 c = LightMask(rgb, f, GoboControls{}, "rgb").at_uv(0.5f, 0.5f);
  EXPECT_FLOAT_EQ(c.y, 0.2f);
  EXPECT_FLOAT_EQ(c.z, 0.3f);
}

namespace {

// The fingerprint as LightMask made it when every mask was kept as 3 channels: the RGB
// image (grey as three equal channels), then the frame and gobo controls, two floats a word.
std::uint64_t three_channel_fingerprint(const Image& rgb, const MaskFrame& frame, const GoboControls& gobo) {
  std::uint64_t h = 0x6a09e667f3bcc908ULL ^ std::uint64_t(rgb.width) ^ (std::uint64_t(rgb.height) << 32);
  auto mix = [&h](std::uint64_t w) {
    h ^= w + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 31;
  };
  auto mix_floats = [&](const float* p, std::size_t n) {
    for (std::size_t i = 0; i < n; i += 2) {
      std::uint32_t a = 0, b = 0;
      std::memcpy(&a, p + i, 4);
      if (i + 1 < n) std::memcpy(&b, p + i + 1, 4);
      mix(std::uint64_t(a) | (std::uint64_t(b) << 32));
    }
  };
  mix_floats(rgb.pixels.data(), rgb.pixels.size());
  const float fr[] = {frame.centre.x, frame.centre.y, frame.centre.z, frame.right.x, frame.right.y, frame.right.z,
                      frame.up.x, frame.up.y, frame.up.z, frame.forward.x, frame.forward.y, frame.forward.z,
                      frame.width, frame.height, gobo.density, float(gobo.invert), float(int(gobo.wrap)),
                      gobo.offset_u, gobo.offset_v, gobo.rotation, gobo.scale, gobo.tint.x, gobo.tint.y, gobo.tint.z};
  mix_floats(fr, sizeof fr / sizeof fr[0]);
  if (gobo.filter != GoboControls::Filter::Bilinear) mix(0x6e656172657374ULL);
  return h;
}

// A w x h grey mask of distinct values in [0, 1], and the same with `channels` channels:
// grey + alpha (2), three equal channels (3), or those and an alpha (4).
Image grey_mask(int w, int h) {
  Image g(w, h, 1);
  for (std::size_t i = 0; i < g.pixels.size(); ++i) g.pixels[i] = float((i * 37) % 101) / 100.0f;
  return g;
}
Image with_channels(const Image& grey, int channels) {
  Image out(grey.width, grey.height, channels);
  for (std::size_t i = 0; i < grey.pixels.size(); ++i) {
    for (int k = 0; k < channels; ++k) {
      const bool alpha = k == channels - 1 && (channels == 2 || channels == 4);
      out.pixels[i * std::size_t(channels) + std::size_t(k)] = alpha ? 0.5f + 0.25f * float(i % 3) : grey.pixels[i];
    }
  }
  return out;
}

}  // namespace

TEST(RenderMask, GreyMaskKeepsOneChannelAndReadsAsItsRgbCopy) {
  for (const auto& [w, h] : {std::pair{7, 5}, std::pair{8, 4}}) {  // an odd and an even texel count
    const Image grey = grey_mask(w, h);
    const Image rgb = with_channels(grey, 3);
    const MaskFrame f = test::overhead_frame(float(w) / 4, float(h) / 4);
    const std::size_t texels = std::size_t(w) * std::size_t(h);
    for (int variant = 0; variant < 8; ++variant) {
      GoboControls g;
      g.filter = variant % 2 ? GoboControls::Filter::Nearest : GoboControls::Filter::Bilinear;
      const GoboControls::Wrap wraps[] = {GoboControls::Wrap::Clamp, GoboControls::Wrap::Black,
                                          GoboControls::Wrap::Repeat, GoboControls::Wrap::Mirror};
      g.wrap = wraps[variant / 2];
      if (variant >= 4) {
        g.invert = true;
        g.density = 0.6f;
        g.tint = {0.5f, 1.0f, 0.25f};
        g.rotation = 30.0f;
        g.scale = 1.3f;
        g.offset_u = 0.1f;
        g.offset_v = -0.05f;
      }
      const LightMask m1(grey, f, g, "grey"), m2(with_channels(grey, 2), f, g, "grey+alpha"), m3(rgb, f, g, "rgb"),
          m4(with_channels(grey, 4), f, g, "rgba");
      EXPECT_EQ(m1.channels(), 1);
      EXPECT_EQ(m2.channels(), 1);
      EXPECT_EQ(m3.channels(), 3);
      EXPECT_EQ(m4.channels(), 3);
      EXPECT_EQ(m1.pixel_bytes(), texels * sizeof(float));
      EXPECT_EQ(m2.pixel_bytes(), texels * sizeof(float));
      EXPECT_EQ(m3.pixel_bytes(), texels * 3 * sizeof(float));
      EXPECT_EQ(m4.pixel_bytes(), texels * 3 * sizeof(float));
      // The same floats everywhere, on the plane and off it, between texels and on them.
      for (int j = -6; j <= 26; ++j) {
        for (int i = -6; i <= 26; ++i) {
          const float u = float(i) / 20.0f + 0.013f, v = float(j) / 20.0f - 0.007f;
          const Vec3 a = m1.at_uv(u, v), b = m3.at_uv(u, v), c = m2.at_uv(u, v), d = m4.at_uv(u, v);
          ASSERT_EQ(a.x, b.x) << variant << " " << u << " " << v;
          ASSERT_EQ(a.y, b.y);
          ASSERT_EQ(a.z, b.z);
          ASSERT_TRUE(a.x == c.x && a.y == c.y && a.z == c.z);
          ASSERT_TRUE(b.x == d.x && b.y == d.y && b.z == d.z);
        }
      }
      // The fingerprint is the one the three-channel copy always had, alpha or not.
      const std::uint64_t want = three_channel_fingerprint(rgb, f, g);
      EXPECT_EQ(m1.fingerprint(), want) << variant;
      EXPECT_EQ(m2.fingerprint(), want);
      EXPECT_EQ(m3.fingerprint(), want);
      EXPECT_EQ(m4.fingerprint(), want);
      const LightMask copy = m1;  // a copy shares it
      EXPECT_EQ(copy.fingerprint(), want);
    }
  }
  // A colour mask's fingerprint is its RGB's.
  Image colour = with_channels(grey_mask(3, 3), 3);
  colour.pixels[4] = 0.9f;
  const MaskFrame f = test::overhead_frame(1, 1);
  EXPECT_EQ(LightMask(colour, f, GoboControls{}, "c").fingerprint(), three_channel_fingerprint(colour, f, GoboControls{}));
}

TEST(RenderMask, NonFiniteValuesAreNamedByPixelAndAlphaIsIgnored) {
  const MaskFrame f = test::overhead_frame(1, 1);
  Image rgba = with_channels(grey_mask(5, 4), 4);
  rgba.at(3, 1, 3) = std::nanf("");  // the alpha is dropped
  EXPECT_EQ(LightMask(rgba, f, GoboControls{}, "a").channels(), 3);
  rgba.at(2, 2, 1) = std::numeric_limits<float>::infinity();
  rgba.at(4, 2, 0) = std::nanf("");
  rgba.at(1, 3, 2) = std::nanf("");
  const std::string e = test::error_of([&] { LightMask(rgba, f, GoboControls{}, "rgba.exr"); });
  EXPECT_TRUE(contains(e, "light mask 'rgba.exr' has a non-finite value at pixel (2, 2)")) << e;
  Image grey = grey_mask(5, 4);
  grey.at(0, 3) = -std::numeric_limits<float>::infinity();
  const std::string g = test::error_of([&] { LightMask(grey, f, GoboControls{}, "g.exr"); });
  EXPECT_TRUE(contains(g, "at pixel (0, 3)")) << g;
}

TEST(RenderMask, GreyMaskRendersAsItsRgbCopy) {
  Scene s = builtin_scene();
  const MaskFrame frame = mask_frame(s.sun, 1.0);
  const Image grey = grey_mask(33, 33);
  const LightMask m1(grey, frame, s.sun.gobo, "grey"), m3(with_channels(grey, 3), frame, s.sun.gobo, "rgb");
  const Image a = render_camera(s, 64, 36, 2, &m1), b = render_camera(s, 64, 36, 2, &m3);
  EXPECT_EQ(a.pixels, b.pixels);  // every AOV, gobo_uv included
  EXPECT_NE(a.pixels, render_camera(s, 64, 36, 2).pixels);  // the mask is seen
}

TEST(RenderMask, EightBitGreyPngStaysBytesWithTheSameFloats) {
  // 256 x 3: every 8-bit value in each row, in three orders.
  test::TempDir dir;
  Image ramp(256, 3, 1);
  for (int x = 0; x < 256; ++x) {
    ramp.at(x, 0) = float(x) / 255.0f;
    ramp.at(x, 1) = float(255 - x) / 255.0f;
    ramp.at(x, 2) = float((x * 7) % 256) / 255.0f;
  }
  const std::string png = dir.file("ramp.png");
  write_image(png, ramp);
  Grey8Image bytes;
  ASSERT_TRUE(read_grey8_png(png, bytes));
  ASSERT_EQ(bytes.width, 256);
  ASSERT_EQ(bytes.height, 3);
  EXPECT_EQ(bytes.pixels[17], 17);
  EXPECT_EQ(bytes.pixels[256 + 17], 255 - 17);
  EXPECT_EQ(bytes.pixels[512 + 100], (100 * 7) % 256);
  // read_image's float of every sample is grey8_value's, to the bit (v x (1/255), not v / 255).
  const Image floats = read_image(png);
  ASSERT_EQ(floats.pixels.size(), bytes.pixels.size());
  int differ_from_division = 0;
  for (std::size_t i = 0; i < bytes.pixels.size(); ++i) {
    ASSERT_EQ(floats.pixels[i], grey8_value(bytes.pixels[i])) << i;
    differ_from_division += float(bytes.pixels[i]) / 255.0f != floats.pixels[i];
  }
  EXPECT_GT(differ_from_division, 0);  // the test tells the two apart
  // Not a one-channel 8-bit PNG: not read here.
  Grey8Image none;
  write_image(dir.file("ramp16.png"), ramp, PixelDepth::UInt16);
  EXPECT_FALSE(read_grey8_png(dir.file("ramp16.png"), none));
  write_image(dir.file("ramp.exr"), ramp);
  EXPECT_FALSE(read_grey8_png(dir.file("ramp.exr"), none));
  write_image(dir.file("rgb.png"), with_channels(grey_mask(8, 8), 3));
  EXPECT_FALSE(read_grey8_png(dir.file("rgb.png"), none));
  EXPECT_TRUE(none.empty());
  // The file's LightMask keeps a byte a texel and looks up what the float image's does.
  Sun sun;
  sun.plane_width = 4;
  const LightMask from_file = load_light_mask(png, sun);
  EXPECT_EQ(from_file.channels(), 1);
  EXPECT_EQ(from_file.pixel_bytes(), std::size_t(256 * 3));
  const LightMask from_floats(floats, from_file.frame(), sun.gobo, "floats");
  EXPECT_EQ(from_floats.pixel_bytes(), std::size_t(256 * 3) * sizeof(float));
  for (int j = -2; j <= 12; ++j) {
    for (int i = -20; i <= 280; ++i) {
      const float u = float(i) / 256.0f + 0.0011f, v = float(j) / 10.0f;
      const Vec3 a = from_file.at_uv(u, v), b = from_floats.at_uv(u, v);
      ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z) << u << " " << v;
    }
  }
  EXPECT_EQ(from_file.fingerprint(), from_floats.fingerprint());
  EXPECT_EQ(from_file.fingerprint(), three_channel_fingerprint(with_channels(floats, 3), from_file.frame(), sun.gobo));
}

TEST(RenderMask, AspectMismatchSaysWhatWasExpected) {
  Sun sun;
  sun.plane_width = 4;
  sun.plane_height = 2;
  EXPECT_DOUBLE_EQ(plane_aspect(sun, 512, 256, "m.png"), 0.5);
  try {
    plane_aspect(sun, 512, 512, "m.png");
    FAIL() << "a square mask on a 2:1 plane was accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "512x512")) << e.what();
    EXPECT_TRUE(contains(e.what(), "expected a mask of 512x256")) << e.what();
  }
  sun.plane_height = 0;
  EXPECT_DOUBLE_EQ(plane_aspect(sun, 300, 200, "m.png"), 200.0 / 300.0);
  Sun parallel;
  parallel.direction = {0, 1, 0};
  parallel.up = {0, 2, 0};
  EXPECT_THROW(mask_frame(parallel, 1.0), Error);
}

TEST(RenderAov, ExrLayersRoundTripByName) {
  test::TempDir dir;
  const Image img = render_camera(builtin_scene(), 40, 24, 2);
  write_image(dir.file("aov.exr"), img, PixelDepth::Float);
  const Image back = read_image(dir.file("aov.exr"));
  ASSERT_EQ(back.channels, int(kAovChannels));
  const std::vector<std::string> names = aov_channel_names();
  for (int c = 0; c < kAovChannels; ++c) {
    const int k = channel_index(back, names[c]);
    ASSERT_GE(k, 0) << names[c];
    for (int y = 0; y < 24; y += 7) {
      for (int x = 0; x < 40; x += 7) {
        const float a = img.at(x, y, c), b = back.at(x, y, k);
        if (std::isinf(a)) EXPECT_TRUE(std::isinf(b)) << names[c];
        else EXPECT_EQ(a, b) << names[c];
      }
    }
  }
  for (const char* layer : {"beauty.R", "sun.G", "sun_unmasked.B", "mask.R", "albedo.G", "N.Z", "Z", "beauty.A"}) {
    EXPECT_GE(channel_index(back, layer), 0) << layer;
  }
  // PNG output: the sRGB beauty.
  const Image srgb = beauty_srgb(img);
  EXPECT_EQ(srgb.channels, 3);
  EXPECT_NEAR(srgb.at(20, 20, 0), std::pow(img.at(20, 20, 0), 1 / 2.4f) * 1.055f - 0.055f, 1e-4f);
}

TEST(RenderTexture, AlbedoTextureThroughUvs) {
  // A 2 x 2 sRGB texture on the plane (UV (0,0) at the -x,+z corner): the albedo AOV of
  // each quadrant is its texel, decoded to linear.
  test::TempDir dir;
  Image tex(2, 2, 3);
  tex.pixels = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};  // top row: red green; bottom: blue white
  write_image(dir.file("tex.png"), tex);
  test::write_file(dir.file("s.toml"), std::string(kBaseScene) + R"(
[[object]]
name = "card"
primitive = "plane"
translate = [0, 0.5, 0]
scale = 2
material = { texture = "tex.png", albedo = [1, 1, 1] }
)");
  Scene s = load_scene(dir.file("s.toml"));
  Camera top;
  top.name = "top";
  top.orthographic = true;
  top.position = {0, 5, 0};
  top.forward = {0, -1, 0};
  top.up = {0, 0, -1};
  top.width = 2;
  // A 2 x 2 image: each pixel centre is a texel centre (bilinear weights 1, 0).
  const View v = camera_view(top, 2, 2);
  const Image img = render_view(s, v, 2, 2, 1);
  // Image top-left = world (-x, -z) = UV (0, 1) = the texture's top-left texel (red).
  EXPECT_NEAR(aov(img, 0, 0, kAlbedo), 1.0f, 1e-5f);
  EXPECT_NEAR(aov(img, 0, 0, kAlbedo + 1), 0.0f, 1e-5f);
  EXPECT_NEAR(aov(img, 1, 0, kAlbedo + 1), 1.0f, 1e-5f);  // green, top right
  EXPECT_NEAR(aov(img, 1, 0, kAlbedo), 0.0f, 1e-5f);
  EXPECT_NEAR(aov(img, 0, 1, kAlbedo + 2), 1.0f, 1e-5f);  // blue, bottom left
  EXPECT_NEAR(aov(img, 0, 1, kAlbedo), 0.0f, 1e-5f);
  EXPECT_NEAR(aov(img, 1, 1, kAlbedo), 1.0f, 1e-5f);      // white
  // Between texel centres, bilinear: pixel (1, 1) of 4 x 4 weighs the texels 3/4, 1/4 each
  // way; its red is 3/4 * 3/4 (red texel) + 1/4 * 1/4 (white texel).
  const Image fine = render_view(s, camera_view(top, 4, 4), 4, 4, 1);
  EXPECT_NEAR(aov(fine, 1, 1, kAlbedo), 0.625f, 1e-4f);
}

namespace {

/// A 2 x 1 RGB image written by OpenImageIO with samples of `type` (half EXR: write_image
/// writes no half).
void write_oiio(const std::string& path, OIIO::TypeDesc type, const std::vector<float>& rgb) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << path;
  const OIIO::ImageSpec spec(2, 1, 3, type);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data())) << out->geterror();
  out->close();
}

}  // namespace

TEST(ColourImage, LinearOrSrgbIsTheHeadersSampleFormatNotTheExtension) {
  // docs/formats.md: colour images are sRGB-encoded in 8/16-bit files, linear in float files.
  test::TempDir dir;
  const std::vector<float> rgb = {0.5f, 0.25f, 1.0f, 0.0f, 0.75f, 0.2f};
  const struct {
    const char* name;
    OIIO::TypeDesc type;
    bool linear;
  } cases[] = {
      {"u8.png", OIIO::TypeDesc::UINT8, false},   {"u16.png", OIIO::TypeDesc::UINT16, false},
      {"u16.tif", OIIO::TypeDesc::UINT16, false}, {"u8.tif", OIIO::TypeDesc::UINT8, false},
      {"half.exr", OIIO::TypeDesc::HALF, true},   {"float.exr", OIIO::TypeDesc::FLOAT, true},
      {"float.tif", OIIO::TypeDesc::FLOAT, true},
  };
  ThreadPool pool(1);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.file(c.name);
    write_oiio(path, c.type, rgb);
    EXPECT_EQ(stored_linear(read_image_header(path)), c.linear);
    EXPECT_EQ(stored_linear(path), c.linear);
    // A render texture and a composite input of the same file are the same linear values.
    test::write_file(dir.file("s.toml"), std::string(kBaseScene) + "\n[[object]]\nprimitive = \"plane\"\nmaterial = { texture = \"" +
                                             c.name + "\" }\n");
    const Scene s = load_scene(dir.file("s.toml"));
    const Image& texture = s.objects.back().material.texture;
    const Image exposure = read_linear_image(path, pool);
    const Image stored = read_image(path);
    ASSERT_EQ(texture.pixels.size(), exposure.pixels.size());
    for (std::size_t i = 0; i < texture.pixels.size(); ++i) {
      const float expected = c.linear ? stored.pixels[i] : srgb_to_linear(stored.pixels[i]);
      EXPECT_NEAR(texture.pixels[i], expected, 1e-6f) << i;
      EXPECT_NEAR(exposure.pixels[i], expected, 1e-6f) << i;
    }
  }
}

TEST(RenderScene, FileValuesAndCameraSelection) {
  test::TempDir dir;
  test::write_file(dir.file("s.toml"), std::string(kBaseScene) + R"(
[[camera]]
name = "side"
type = "orthographic"
position = [5, 1, 0]
direction = [-1, 0, 0]
width = 3

[ambient]
sky = [0.2, 0.3, 0.4]
ground = "#000000"
)");
  const Scene s = load_scene(dir.file("s.toml"));
  EXPECT_EQ(s.render.width, 64);
  EXPECT_EQ(s.render.spp, 1);
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.camera("").name, "main");
  EXPECT_EQ(s.camera("side").name, "side");
  EXPECT_TRUE(s.camera("side").orthographic);
  EXPECT_FLOAT_EQ(s.camera("side").width, 3.0f);
  EXPECT_NEAR(length(s.sun.direction), 1.0f, 1e-6f);
  EXPECT_FLOAT_EQ(s.ambient.sky.z, 0.4f);
  EXPECT_FLOAT_EQ(s.ambient.ground.x, 0.0f);
  // The plane of scale 10: vertices at +-5.
  EXPECT_FLOAT_EQ(s.objects[0].mesh.vertices[0][0], -5.0f);
  try {
    s.camera("nope");
    FAIL();
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "no camera named 'nope' (cameras: main, side)")) << e.what();
  }
  // Different cameras see different images.
  const Image a = render_view(s, camera_view(s.camera("main"), 32, 18), 32, 18, 1);
  const Image b = render_view(s, camera_view(s.camera("side"), 32, 18), 32, 18, 1);
  EXPECT_NE(a.pixels, b.pixels);
}

TEST(RenderScene, MeshesFromObjPlyGltfAndFbx) {
  test::TempDir dir;
  test::write_file(dir.file("quad.obj"), "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 4 3 2\n");
  Assimp::Importer importer;
  const aiScene* src = importer.ReadFile(dir.file("quad.obj"), aiProcess_Triangulate);
  ASSERT_TRUE(src);
  Assimp::Exporter exporter;
  for (const auto& [format, name] : std::vector<std::pair<std::string, std::string>>{
           {"obj", "q.obj"}, {"ply", "q.ply"}, {"gltf2", "q.gltf"}, {"fbxa", "q.fbx"}}) {
    ASSERT_EQ(exporter.Export(src, format.c_str(), dir.file(name)), AI_SUCCESS) << exporter.GetErrorString();
    if (format == "fbxa") {
      // Assimp's FBX exporter declares centimetres (UnitScaleFactor 1) and FBX is read in
      // metres: declare metres (100 cm per unit), as the quad is meant.
      std::string fbx = test::read_file(dir.file(name));
      const std::size_t at = fbx.find("\"UnitScaleFactor\"");
      ASSERT_NE(at, std::string::npos);
      const std::size_t end = fbx.find('\n', at);
      fbx.replace(end - 1, 1, "100");  // "..., 1" -> "..., 100"
      test::write_file(dir.file(name), fbx);
    }
    test::write_file(dir.file("s.toml"), std::string(kBaseScene) + "\n[[object]]\nname = \"q\"\nmesh = \"" + name +
                                             "\"\ntranslate = [0, 1, 0]\n");
    const Scene s = load_scene(dir.file("s.toml"));
    ASSERT_EQ(s.objects.size(), 2u) << name;
    EXPECT_EQ(s.objects[1].mesh.triangles.size(), 2u) << name;
    EXPECT_NEAR(s.objects[1].mesh.area(), 4.0, 1e-4) << name;
    EXPECT_NEAR(s.objects[1].mesh.vertices[0][1], 1.0f, 1e-5f) << name;  // translated
    // The camera sees the quad at its centre: depth to y = 1, not to the ground.
    Scene down = s;
    down.cameras = ground_scene(60.0f).cameras;
    const Image img = render_camera(down, 9, 9, 1);
    EXPECT_NEAR(aov(img, 4, 4, kDepth), 9.0f, 1e-3f) << name;
  }
}

TEST(RenderScene, RealStatueRenders) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  test::TempDir dir;
  test::write_file(dir.file("s.toml"), std::string(kBaseScene) + "\n[[object]]\nname = \"lion\"\nmesh = \"" + data +
                                           "/meshes/odedstein_lionstatue.obj\"\n");
  const Scene s = load_scene(dir.file("s.toml"));
  EXPECT_EQ(s.objects[1].mesh.triangles.size(), 63338u);
  EXPECT_EQ(s.objects[1].mesh.normals.size(), s.objects[1].mesh.vertices.size());
  Scene ground_only = s;
  ground_only.objects.pop_back();
  const Image img = render_camera(s, 64, 36, 1), ground = render_camera(ground_only, 64, 36, 1);
  int on_lion = 0;
  for (int y = 0; y < 36; ++y) {
    for (int x = 0; x < 64; ++x) on_lion += aov(img, x, y, kDepth) < aov(ground, x, y, kDepth) - 1e-3f;
  }
  EXPECT_GT(on_lion, 50);
}

TEST(RenderScene, BadScenesNameTheKeyAndLine) {
  test::TempDir dir;
  auto error_of = [&](const std::string& text) {
    test::write_file(dir.file("bad.toml"), text);
    return scene_error(dir.file("bad.toml"));
  };
  const std::string base = kBaseScene;
  std::string e = error_of(base + "\n[sun]\n");  // duplicate table: a TOML syntax error
  EXPECT_TRUE(contains(e, "bad.toml:")) << e;
  e = error_of(R"([render]
spp = 1
sizes = [3, 4]
)");
  EXPECT_TRUE(contains(e, "bad.toml:3: render.sizes: unknown key")) << e;
  // One more table after the base scene's: the message names what is wrong with it.
  const std::pair<const char*, const char*> appended_cases[] = {
      {"\n[lights]\nx = 1\n", "unknown section 'lights'"},
      {"\n[[camera]]\nname = \"c2\"\nposition = [1, 2, 3]\nlook_at = [1, 2, 3]\n", "camera[1].look_at"},
      {"\n[[camera]]\nname = \"c2\"\nposition = [1, 2, 3]\ndirection = [0, 1, 0]\n", "camera[1].up: is parallel to the view direction"},
      {"\n[[object]]\nprimitive = \"box\"\nscale = [1, 0, 1]\n", "object[1].scale: must be non-zero"},
      {"\n[[object]]\nmesh = \"q.obj\"\nprimitive = \"box\"\n", "exactly one of 'mesh'"},
      {"\n[[object]]\nprimitive = \"box\"\nmaterial = { albedo = [1.5, 0, 0] }\n", "object[1].material.albedo: component 0 = 1.5 is out of range"},
  };
  for (const auto& [more, says] : appended_cases) {
    e = error_of(base + more);
    EXPECT_TRUE(contains(e, says)) << e;
  }
  // [sun] with its direction line replaced: the message names the key (and the line).
  const std::pair<const char*, const char*> sun_cases[] = {
      {"direction = [nan, 1.0, 0.2]", "sun.direction: element 0 is not a finite number"},
      {"direction = [0, 0, 0]", "bad.toml:8: sun.direction: is a zero vector"},
      {"direction = [0.3, -0.5, 0.2]", "below the horizon"},
      {"direction = [0, 1, 0]\nup = [0, 3, 0]", "sun.up: is parallel to sun.direction"},
      {"direction = [0.3, 1.0, 0.2]\nmask = \"nomask.png\"", "sun.mask: no such file"},
      {"direction = [0.3, 1.0, 0.2]\nwrap = \"tile\"", "sun.wrap = \"tile\" is not one of: clamp, black, repeat, mirror"},
      {"direction = [0.3, 1.0, 0.2]\ndensity = 2", "sun.density = 2 is out of range [0, 1]"},
  };
  for (const auto& [sun, says] : sun_cases) {
    std::string s = base;
    s.replace(s.find("direction = [0.3, 1.0, 0.2]"), 27, sun);
    e = error_of(s);
    EXPECT_TRUE(contains(e, says)) << e;
  }
  std::string s = base;
  s.replace(s.find("primitive = \"plane\""), 19, "mesh = \"missing.obj\"");
  e = error_of(s);
  EXPECT_TRUE(contains(e, "object[0].mesh")) << e;
  EXPECT_TRUE(contains(e, "missing.obj': no such file")) << e;
  s = base;
  s.replace(s.find("camera = \"main\""), 15, "camera = \"nope\"");
  e = error_of(s);
  EXPECT_TRUE(contains(e, "bad.toml:5: render.camera")) << e;
  EXPECT_TRUE(contains(e, "no camera named 'nope'")) << e;
  test::write_file(dir.file("nouv.obj"), "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n");
  e = error_of(base + "\n[[object]]\nmesh = \"nouv.obj\"\nmaterial = { texture = \"t.png\" }\n");
  EXPECT_TRUE(contains(e, "object[1].material.texture: the mesh")) << e;
  EXPECT_TRUE(contains(e, "has no texture coordinates")) << e;
  e = error_of("[render]\nspp = 1\n[[camera]]\nname = \"c\"\nposition = [0, 0, 1]\nlook_at = [0, 0, 0]\n");
  EXPECT_TRUE(contains(e, "no [[object]]")) << e;
}

TEST(RenderScene, BuiltInSceneIsLitAndShadowed) {
  const Scene s = builtin_scene();
  ASSERT_GE(s.objects.size(), 2u);
  EXPECT_EQ(s.cameras.front().name, "main");
  const Image img = render_camera(s, 96, 54, 1);
  int lit = 0, shadowed = 0;
  for (int y = 0; y < 54; ++y) {
    for (int x = 0; x < 96; ++x) {
      if (aov(img, x, y, kAlpha) < 1) continue;
      if (aov(img, x, y, kSunUnmasked) > 0.05f) ++lit;
      else ++shadowed;
    }
  }
  EXPECT_GT(lit, 1000);
  EXPECT_GT(shadowed, 100);
}

TEST(RenderDefaults, SunAndMaskPlaneAgreeWithSoften) {
  // The scene's sun and mask plane and [soften]'s describe the same sun and canopy: a mask
  // softened with the defaults fits a scene with the defaults (and the built-in scene).
  const Sun sun;
  const SoftenParams soften;
  EXPECT_FLOAT_EQ(sun.angular_diameter, 0.53f);  // the real sun
  EXPECT_FLOAT_EQ(float(soften.sun_diameter), sun.angular_diameter);
  EXPECT_FLOAT_EQ(float(soften.plane_width), sun.plane_width);
  EXPECT_FLOAT_EQ(builtin_scene().sun.plane_width, sun.plane_width);
  EXPECT_FLOAT_EQ(builtin_scene().sun.angular_diameter, sun.angular_diameter);
  // All of them are the one constant (core/sun.h), SunSetup (soften --scene) too.
  EXPECT_EQ(sun.angular_diameter, float(kSunAngularDiameter));
  EXPECT_EQ(soften.sun_diameter, kSunAngularDiameter);
  EXPECT_EQ(SunSetup{}.sun_diameter, kSunAngularDiameter);
}

namespace {

struct ExrFile {
  std::vector<std::string> names;
  std::vector<OIIO::TypeDesc> types;
};

// What OpenImageIO (and so oiiotool) sees in a file: channel names and types, in order.
ExrFile exr_header(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << path;
  ExrFile f;
  if (!in) return f;
  const OIIO::ImageSpec& spec = in->spec();
  for (int c = 0; c < spec.nchannels; ++c) {
    f.names.push_back(spec.channelnames[std::size_t(c)]);
    f.types.push_back(spec.channelformat(c));
  }
  return f;
}

}  // namespace

TEST(RenderAov, ExrHasTheBeautyAsItsMainRgbaLayer) {
  // Viewers, Nuke and `oiiotool r.exr -o r.png` show the first four channels / the main
  // R, G, B, A layer: it must be the beauty (A = primary-hit coverage), not Z and N.
  test::TempDir dir;
  ASSERT_EQ(test::run_chiaro({"render", "--size", "40x24", "--spp", "2", "-q", "-o", dir.file("r.exr")}).exit_code, 0);
  const ExrFile h = exr_header(dir.file("r.exr"));
  ASSERT_GE(h.names.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(h.names.begin(), h.names.begin() + 4), (std::vector<std::string>{"R", "G", "B", "A"}));
  const Image back = read_image(dir.file("r.exr"));
  ASSERT_EQ(back.channels, 4 + int(kAovChannels));
  for (const std::string& n : aov_channel_names()) EXPECT_GE(channel_index(back, n), 0) << n;
  const int br = channel_index(back, "beauty.R"), ba = channel_index(back, "beauty.A");
  bool some_hit = false;
  for (int y = 0; y < back.height; ++y) {
    for (int x = 0; x < back.width; ++x) {
      for (int c = 0; c < 3; ++c) ASSERT_EQ(back.at(x, y, c), back.at(x, y, br + c));
      ASSERT_EQ(back.at(x, y, 3), back.at(x, y, ba));
      ASSERT_GE(back.at(x, y, 3), 0.0f);
      ASSERT_LE(back.at(x, y, 3), 1.0f);
      some_hit = some_hit || back.at(x, y, 3) == 1.0f;
    }
  }
  EXPECT_TRUE(some_hit);
  // All 32-bit float without --half.
  for (std::size_t c = 0; c < h.types.size(); ++c) EXPECT_EQ(h.types[c], OIIO::TypeDesc::FLOAT) << h.names[c];
}

TEST(RenderAov, ExrChannelsInTheDocumentedOrderAndTheSameBytesTwice) {
  test::TempDir dir;
  const Image img = render_camera(builtin_scene(), 24, 16, 1);
  write_aov_exr(dir.file("a.exr"), img);
  write_aov_exr(dir.file("b.exr"), img);
  EXPECT_EQ(test::read_file(dir.file("a.exr")), test::read_file(dir.file("b.exr")));
  EXPECT_EQ(exr_channel_names().size(), 4 + std::size_t(kAovChannels));
  const ExrFile h = exr_header(dir.file("a.exr"));
  // OpenEXR keeps channels sorted by name; OpenImageIO reads the main layer's R, G, B, A
  // first, then the layers: what docs/scene.md lists.
  const std::vector<std::string> expected{"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "albedo.R", "albedo.G",
                                          "albedo.B", "ambient.R", "ambient.G", "ambient.B", "beauty.R", "beauty.G",
                                          "beauty.B", "beauty.A", "gobo_uv.R", "gobo_uv.G", "gobo_uv.B", "mask.R", "mask.G",
                                          "mask.B", "s.Y", "s.A", "sun.R",
                                          "sun.G", "sun.B", "sun_unmasked.R", "sun_unmasked.G", "sun_unmasked.B"};
  EXPECT_EQ(h.names, expected);
}

TEST(RenderAov, HalfExrKeepsDepthNormalsAndGoboUvFloat) {
  test::TempDir dir;
  const Image img = render_camera(builtin_scene(), 24, 16, 2);
  write_aov_exr(dir.file("h.exr"), img, true);
  const ExrFile h = exr_header(dir.file("h.exr"));
  ASSERT_EQ(h.names.size(), 4 + std::size_t(kAovChannels));
  for (std::size_t c = 0; c < h.names.size(); ++c) {
    const bool geometry = h.names[c] == "Z" || h.names[c].rfind("N.", 0) == 0 || h.names[c].rfind("gobo_uv.", 0) == 0;
    EXPECT_EQ(h.types[c], geometry ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF) << h.names[c];
  }
  // Values: float channels exact, half ones to half precision.
  const Image back = read_image(dir.file("h.exr"));
  const std::vector<std::string> names = aov_channel_names();
  for (int c = 0; c < kAovChannels; ++c) {
    const int k = channel_index(back, names[std::size_t(c)]);
    ASSERT_GE(k, 0);
    for (int y = 0; y < 16; y += 5) {
      for (int x = 0; x < 24; x += 5) {
        const float a = img.at(x, y, c), b = back.at(x, y, k);
        if (std::isinf(a)) EXPECT_TRUE(std::isinf(b));
        else if (c == kDepth || (c >= kNormal && c < kNormal + 3) || c >= kGoboUv) EXPECT_EQ(a, b) << names[std::size_t(c)];
        else EXPECT_NEAR(a, b, 1e-3f * std::max(1.0f, std::abs(a))) << names[std::size_t(c)];
      }
    }
  }
  // The CLI flag; the same bytes twice.
  for (const char* f : {"c.exr", "d.exr"}) {
    ASSERT_EQ(test::run_chiaro({"render", "--size", "24x16", "--spp", "1", "--half", "-q", "-o", dir.file(f)}).exit_code, 0);
  }
  EXPECT_EQ(test::read_file(dir.file("c.exr")), test::read_file(dir.file("d.exr")));
  EXPECT_EQ(exr_header(dir.file("c.exr")).types[0], OIIO::TypeDesc::HALF);
  ASSERT_EQ(test::run_chiaro({"shade", "--size", "24x16", "--spp", "1", "--half", "-q", "-o", dir.file("s.exr")}).exit_code, 0);
  const ExrFile s = exr_header(dir.file("s.exr"));
  ASSERT_GE(s.names.size(), 4u);
  EXPECT_EQ(s.names[0], "R");
  EXPECT_EQ(s.types[0], OIIO::TypeDesc::HALF);
  EXPECT_EQ(s.types[std::size_t(std::find(s.names.begin(), s.names.end(), "Z") - s.names.begin())], OIIO::TypeDesc::FLOAT);
}

// Class 2 (issue 28): Renderer::render caps spp and the size as the CLI does, with the same
// message (Python's render(spp=10**9) ran for minutes).
TEST(RenderLimits, SppAndSizeAreCappedInTheLibrary) {
  Scene s = builtin_scene();
  Renderer r(s, test::context(1));
  const View v = camera_view(s.cameras.front(), 8, 8);
  RenderOptions o;
  o.width = 8;
  o.height = 8;
  o.spp = 1000000000;
  EXPECT_EQ(test::error_of([&] { (void)r.render(v, o, nullptr); }), "spp 1000000000 is out of range [1, 4096]");
  o.spp = 0;
  EXPECT_EQ(test::error_of([&] { (void)r.render(v, o, nullptr); }), "spp 0 is out of range [1, 4096]");
  o.spp = 1;
  o.width = 40000;
  EXPECT_EQ(test::error_of([&] { (void)r.render(v, o, nullptr); }),
            "render size 40000x8: width and height must be in [1, 32768]");
}
