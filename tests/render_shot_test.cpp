// The shot pull-back (render/shot.h, docs/shot.md): hand-made scenes with known guides and
// weights, and the exactness of Σ n |T − Ḡ| against the camera's L1 through a rendered mask.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/params.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/render/shot.h"
#include "helpers.h"
#include "render_fixtures.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {

// An orthographic camera straight down at a large ground plane, the sun straight above:
// camera pixel (x, y) and mask texel (x, y) of a plane of the same frame coincide.
std::string top_scene(const std::string& sun_more, const std::string& objects = "", int size = 32,
                      const std::string& camera = "") {
  return "[render]\nsize = [" + std::to_string(size) + ", " + std::to_string(size) +
         "]\nspp = 1\n\n[sun]\ndirection = [0, 1, 0]\nup = [0, 0, -1]\nangular_diameter = 0\n" + sun_more +
         "\n\n[ambient]\ncolour = [0, 0, 0]\n\n[[object]]\nname = \"ground\"\nprimitive = \"plane\"\nscale = 40\n" +
         objects +
         (camera.empty() ? "\n[[camera]]\nname = \"top\"\ntype = \"orthographic\"\nposition = [0, 10, 0]\n"
                           "direction = [0, -1, 0]\nup = [0, 0, -1]\nwidth = 4\n"
                         : camera);
}

Scene scene_of(const test::TempDir& dir, const std::string& text) {
  test::write_file(dir.file("scene.toml"), text);
  return load_scene(dir.file("scene.toml"));
}

Image random_image(int w, int h, std::uint32_t seed, bool binary) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image img(w, h, 1);
  for (float& v : img.pixels) v = binary ? (u(rng) < 0.5f ? 0.0f : 1.0f) : u(rng);
  return img;
}

ShotGuide pull_back(const Scene& s, const Image& painting, int mw, int mh, float unseen_weight = 0.0f, int threads = 2) {
  Renderer r(s, test::context(threads));
  ShotOptions o;
  o.mask_width = mw;
  o.mask_height = mh;
  o.unseen_weight = unseen_weight;
  return shot_guide(r, s.cameras.front(), painting, o);
}

// Σ over camera pixels with a sun term of |V − sun / sun_unmasked| through mask T, and
// Σ_k n(k) |T(k) − Ḡ(k)| (seen texels).
struct L1s {
  double camera = 0, texels = 0;
};
L1s l1s(const Scene& s, const ShotGuide& g, const Image& painting, const Image& T) {
  Renderer r(s, test::context(2));
  const LightMask mask(T, g.frame, s.sun.gobo, "T");
  RenderOptions o;
  o.width = s.render.width;
  o.height = s.render.height;
  o.spp = s.render.spp;
  o.aovs = kAovsSun | kAovsSunUnmasked;
  const Image img = r.render(camera_view(s.cameras.front(), o.width, o.height), o, &mask);
  const Image V = fit_guide(painting, o.width, o.height);
  L1s out;
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const float un = img.at(x, y, 3);
      if (!(un > 0)) continue;
      out.camera += std::abs(double(V.at(x, y, 0)) - double(img.at(x, y, 0)) / double(un));
    }
  }
  for (std::size_t k = 0; k < T.pixels.size(); ++k) {
    const double n = g.weight.pixels[k];
    if (n > 0) out.texels += n * std::abs(double(T.pixels[k]) - double(g.guide.pixels[k]));
  }
  return out;
}

// The top scene with the plane 8 wide (nearest), its camera seeing the central 16 x 16 of
// 32 x 32 texels; a 32 x 32 painting 0.25 on the left half, 0.75 on the right; pulled back
// at unseen weight 0.02.
ShotGuide half_painting_pull_back() {
  test::TempDir dir;
  const Scene s = scene_of(dir, top_scene("centre = [0, 0, 0]\nplane_width = 8\nfilter = \"nearest\""));
  Image painting(32, 32, 1, 0.25f);
  for (int y = 0; y < 32; ++y) {
    for (int x = 16; x < 32; ++x) painting.at(x, y, 0) = 0.75f;
  }
  return pull_back(s, painting, 32, 32, 0.02f);
}

// The L1s of the scene re-lit through three random binary masks (seeds first_seed + 1..3)
// of the shot's mask size.
std::vector<L1s> relit_through_random_masks(const Scene& s, const ShotGuide& g, const Image& painting,
                                            std::uint32_t first_seed) {
  std::vector<L1s> out;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    out.push_back(l1s(s, g, painting, random_image(g.guide.width, g.guide.height, first_seed + seed, true)));
  }
  return out;
}

}  // namespace

TEST(Shot, OrthographicAlongTheSunGivesThePaintingAndUniformWeight) {
  test::TempDir dir;
  for (const char* filter : {"nearest", "bilinear"}) {
    const Scene s = scene_of(dir, top_scene(std::string("centre = [0, 0, 0]\nplane_width = 4\nfilter = \"") + filter + "\""));
    ASSERT_TRUE(s.sun.plane_given);
    const Image painting = random_image(32, 32, 7, false);
    const ShotGuide g = pull_back(s, painting, 32, 32);
    EXPECT_TRUE(g.scene_plane);
    EXPECT_EQ(g.samples, 32u * 32u);
    EXPECT_EQ(g.unseen, 0u);
    ASSERT_EQ(g.guide.width, 32);
    ASSERT_EQ(g.guide.channels, 1);
    for (std::size_t k = 0; k < painting.pixels.size(); ++k) {
      ASSERT_NEAR(g.weight.pixels[k], 1.0f, 1e-4f) << filter << " texel " << k;
      ASSERT_NEAR(g.guide.pixels[k], painting.pixels[k], 1e-4f) << filter << " texel " << k;
    }
  }
}

TEST(Shot, APaintingOfAnotherSizeIsResampledAndAnotherAspectRefused) {
  test::TempDir dir;
  const Scene s = scene_of(dir, top_scene("centre = [0, 0, 0]\nplane_width = 4\nfilter = \"nearest\""));
  Image painting(64, 64, 1, 0.0f);
  for (int y = 0; y < 64; ++y) {
    for (int x = 32; x < 64; ++x) painting.at(x, y, 0) = 1.0f;  // right half lit
  }
  const ShotGuide g = pull_back(s, painting, 32, 32);
  EXPECT_NEAR(g.guide.at(4, 10, 0), 0.0f, 1e-3f);
  EXPECT_NEAR(g.guide.at(28, 10, 0), 1.0f, 1e-3f);
  try {
    pull_back(s, Image(64, 40, 1, 0.5f), 32, 32);
    FAIL() << "expected the aspect refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("aspect"), std::string::npos) << e.what();
  }
}

TEST(Shot, WeightFollowsTheForeshortening) {
  // The sun straight above; an orthographic camera at elevation e sees a ground texel
  // (0.25 x 0.25) in (0.25 / 0.0625)^2 * sin(e) pixels.
  test::TempDir dir;
  double mean[2] = {0, 0};
  const double elevations[2] = {90, 30};
  for (int i = 0; i < 2; ++i) {
    const double e = elevations[i] * 3.14159265358979 / 180;
    char cam[400];
    std::snprintf(cam, sizeof cam,
                  "\n[[camera]]\nname = \"oblique\"\ntype = \"orthographic\"\nposition = [0, %.6f, %.6f]\n"
                  "direction = [0, %.6f, %.6f]\nup = [0, 1, 0]\nwidth = 4\n",
                  10 * std::sin(e), 10 * std::cos(e), -std::sin(e), -std::cos(e));
    const Scene s = scene_of(dir, top_scene("centre = [0, 0, 0]\nplane_width = 8", "", 64, i == 0 ? std::string() : cam));
    const ShotGuide g = pull_back(s, Image(64, 64, 1, 0.5f), 32, 32);
    // The central 4 x 4 texels (ground [-0.5, 0.5]^2), inside either camera's view.
    for (int y = 14; y < 18; ++y) {
      for (int x = 14; x < 18; ++x) mean[i] += g.weight.at(x, y, 0) / 16.0;
    }
    EXPECT_NEAR(mean[i], 16.0 * std::sin(e), 0.03 * 16.0) << elevations[i];
  }
  EXPECT_NEAR(mean[1] / mean[0], 0.5, 0.02);
}

TEST(Shot, AShadowedTexelGetsNoWeight) {
  // A box high above the camera (which does not see it) shadows the ground [-0.5, 0.5]^2.
  test::TempDir dir;
  const Scene s = scene_of(dir, top_scene("centre = [0, 0, 0]\nplane_width = 4\nfilter = \"nearest\"",
                                          "\n[[object]]\nname = \"box\"\nprimitive = \"box\"\ntranslate = [0, 20, 0]\n"));
  const ShotGuide g = pull_back(s, Image(32, 32, 1, 1.0f), 16, 16);
  int zero = 0, full = 0;
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      const Vec3 c = g.frame.point((float(x) + 0.5f) / 16, (float(y) + 0.5f) / 16);  // the texel's centre, on the ground
      const float d = std::max(std::abs(c.x), std::abs(c.z));
      if (d + 0.125f <= 0.5f + 1e-4f) {
        EXPECT_EQ(g.weight.at(x, y, 0), 0.0f) << x << "," << y;
        ++zero;
      } else if (d - 0.125f >= 0.5f - 1e-4f) {
        EXPECT_NEAR(g.weight.at(x, y, 0), 4.0f, 1e-5f) << x << "," << y;
        ++full;
      }
    }
  }
  EXPECT_EQ(zero, 16);
  EXPECT_EQ(full, 256 - 16);
  EXPECT_EQ(g.unseen, 16u);
}

TEST(Shot, InterpolativeObjectsGetNoWeight) {
  // An interpolative slab over the ground's x > 0 half: no sun term there, so no weight.
  test::TempDir dir;
  const Scene s = scene_of(dir, top_scene("centre = [0, 0, 0]\nplane_width = 4\nfilter = \"nearest\"",
                                          "\n[[object]]\nname = \"slab\"\nprimitive = \"box\"\nscale = [4, 0.1, 8]\n"
                                          "translate = [2, 0.05, 0]\n[object.material]\ntype = \"interpolative\"\n"
                                          "spacing = 0.5\n"));
  const ShotGuide g = pull_back(s, Image(32, 32, 1, 1.0f), 16, 16);
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) {
      const Vec3 c = g.frame.point((float(x) + 0.5f) / 16, (float(y) + 0.5f) / 16);
      if (c.x > 0.2f) {
        EXPECT_EQ(g.weight.at(x, y, 0), 0.0f) << x << "," << y;
      } else if (c.x < -0.2f) {
        EXPECT_NEAR(g.weight.at(x, y, 0), 4.0f, 1e-5f) << x << "," << y;
      }
    }
  }
}

// A perspective camera over a ground, a box and a tilted board, the sun low: shadows,
// foreshortening and an unframed plane (framed on the camera).
const char* kExactScene = R"(
[render]
size = [64, 36]
spp = 1

[sun]
direction = [0.5, 0.8, 0.3]
angular_diameter = 0
filter = "FILTER"
GOBO

[[object]]
name = "ground"
primitive = "plane"
scale = 12

[[object]]
name = "box"
primitive = "box"
translate = [0, 0.5, 0]

[[object]]
name = "board"
primitive = "plane"
scale = [2, 1, 2]
rotate = [30, 0, 0]
translate = [-2, 0.6, 1]

[[camera]]
name = "main"
position = [1, 3, 6]
look_at = [0, 0, 0]
)";

std::string exact_scene(const std::string& filter, const std::string& gobo = "") {
  std::string t = kExactScene;
  t.replace(t.find("FILTER"), 6, filter);
  t.replace(t.find("GOBO"), 4, gobo);
  return t;
}

TEST(Shot, NearestAtOneSampleTheTexelCostIsTheCameraL1) {
  test::TempDir dir;
  // Framed on the camera, then the scene's plane with the gobo moved, turned, scaled and
  // repeated: the pull-back reads the texels the renderer reads.
  for (const char* gobo : {"", "centre = [0, 0, 0]\nplane_width = 5\nrotation = 25\noffset = [0.1, -0.2]\n"
                               "scale = 0.6\nwrap = \"repeat\""}) {
    const Scene s = scene_of(dir, exact_scene("nearest", gobo));
    EXPECT_EQ(s.sun.plane_given, *gobo != 0);
    const Image painting = random_image(64, 36, 3, false);
    const ShotGuide g = pull_back(s, painting, 40, 24);
    EXPECT_EQ(g.scene_plane, *gobo != 0);
    EXPECT_GT(g.samples, 1000u);
    int mask = 0;
    for (const L1s& l : relit_through_random_masks(s, g, painting, 100)) {
      EXPECT_GT(l.camera, 100.0);
      EXPECT_NEAR(l.texels, l.camera, 1e-4 * 64 * 36) << "mask " << ++mask << " " << gobo;
    }
  }
}

TEST(Shot, ACancelledJobStopsTheTracing) {
  test::TempDir dir;
  const Scene s = scene_of(dir, exact_scene("nearest"));
  Renderer r(s, test::context(2));
  CancelToken token;
  token.request();
  Job job;
  job.cancel = &token;
  ShotOptions o;
  o.mask_width = o.mask_height = 8;
  try {
    shot_guide(r, s.cameras.front(), Image(64, 36, 1, 0.5f), o, job);
    FAIL() << "expected Interrupted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Interrupted);
  }
}

TEST(Shot, BilinearTheTexelCostBoundsTheCameraL1) {
  test::TempDir dir;
  const Scene s = scene_of(dir, exact_scene("bilinear"));
  const Image painting = random_image(64, 36, 4, false);
  const ShotGuide g = pull_back(s, painting, 40, 24);
  int mask = 0;
  for (const L1s& l : relit_through_random_masks(s, g, painting, 200)) {
    EXPECT_LE(l.camera, l.texels + 1e-4 * 64 * 36) << "mask " << ++mask;
    EXPECT_GT(l.camera, 0.5 * l.texels);
  }
}

TEST(Shot, FramedOnTheCameraTheTrimmedSamplesFillThePlane) {
  test::TempDir dir;
  const Scene s = scene_of(dir, exact_scene("bilinear"));
  const ShotGuide g = pull_back(s, Image(64, 36, 1, 0.5f), 40, 24);
  EXPECT_NEAR(g.frame.height / g.frame.width, 24.0 / 40.0, 1e-5);
  // Every sample's plane coordinates: at most 1% + 1% beyond the frame on each axis.
  Renderer r(s, test::context(2));
  RenderOptions o;
  o.width = 64;
  o.height = 36;
  o.spp = 1;
  const auto samples = r.sun_samples(camera_view(s.cameras.front(), 64, 36), o);
  int out_u = 0, out_v = 0;
  for (const auto& p : samples) {
    float u, v;
    g.frame.project(p.position, u, v);
    out_u += u < -1e-4f || u > 1 + 1e-4f;
    out_v += v < -1e-4f || v > 1 + 1e-4f;
  }
  EXPECT_LE(out_u, int(0.021 * double(samples.size())));
  EXPECT_LE(out_v, int(0.021 * double(samples.size())));
  EXPECT_GT(out_u + out_v, 0);  // trimmed: not to the extremes
}

TEST(Shot, UnseenTexelsGetTheMeanAtASmallWeight) {
  const ShotGuide g = half_painting_pull_back();
  // The camera sees the central 16 x 16 texels, 4 pixels each: mean guide 0.5, mean n 4.
  EXPECT_EQ(g.unseen, 32u * 32u - 16u * 16u);
  EXPECT_NEAR(g.unseen_value, 0.5f, 1e-5f);
  EXPECT_NEAR(g.unseen_weight, 0.08f, 1e-5f);
  EXPECT_NEAR(g.guide.at(0, 0, 0), 0.5f, 1e-5f);
  EXPECT_NEAR(g.weight.at(0, 0, 0), 0.08f, 1e-6f);
  EXPECT_NEAR(g.weight.at(16, 16, 0), 4.0f, 1e-6f);
}

TEST(Shot, SameBytesForAnyThreadCount) {
  test::TempDir dir;
  const Scene s = scene_of(dir, exact_scene("bilinear"));
  const Image painting = random_image(64, 36, 5, false);
  const ShotGuide a = pull_back(s, painting, 40, 24, 0.02f, 1);
  const ShotGuide b = pull_back(s, painting, 40, 24, 0.02f, 2);
  ASSERT_EQ(a.guide.pixels.size(), b.guide.pixels.size());
  EXPECT_EQ(std::memcmp(a.guide.pixels.data(), b.guide.pixels.data(), a.guide.pixels.size() * 4), 0);
  EXPECT_EQ(std::memcmp(a.weight.pixels.data(), b.weight.pixels.data(), a.weight.pixels.size() * 4), 0);
}

TEST(Shot, GoboControlsThatChangeTheLightFractionAreRefused) {
  test::TempDir dir;
  for (const char* key : {"density = 0.5", "invert = true", "tint = [1, 0.5, 1]"}) {
    const Scene s = scene_of(dir, top_scene(std::string("centre = [0, 0, 0]\nplane_width = 4\n") + key));
    try {
      pull_back(s, Image(32, 32, 1, 0.5f), 16, 16);
      ADD_FAILURE() << key << " was accepted";
    } catch (const Error& e) {
      const std::string k = std::string("sun.") + std::string(key).substr(0, std::string(key).find(' '));
      EXPECT_NE(std::string(e.what()).find(k), std::string::npos) << e.what();
    }
  }
}

TEST(LightMaskFilter, NearestReadsTheTexelAPointFallsIn) {
  Image img(4, 2, 1, 0.0f);
  for (int x = 0; x < 4; ++x) img.at(x, 0, 0) = float(x) / 4, img.at(x, 1, 0) = 1.0f;
  const MaskFrame f = test::overhead_frame(4, 2);
  GoboControls gobo;
  gobo.filter = GoboControls::Filter::Nearest;
  const LightMask nearest(img, f, gobo, "n");
  EXPECT_EQ(nearest.at_uv(0.26f, 0.2f).x, 0.25f);  // texel (1, 0)
  EXPECT_EQ(nearest.at_uv(0.49f, 0.2f).x, 0.25f);
  EXPECT_EQ(nearest.at_uv(0.51f, 0.2f).x, 0.5f);
  EXPECT_EQ(nearest.at_uv(1.0f, 0.2f).x, 0.75f);  // u = 1: the last texel
  EXPECT_EQ(nearest.at_uv(0.3f, 0.7f).x, 1.0f);
  const MaskFootprint fp = nearest.footprint_uv(0.3f, 0.7f);
  EXPECT_EQ(fp.count, 1);
  EXPECT_EQ(fp.index[0], 1 * 4 + 1);
  // Bilinear: between texels 1 and 2 of row 0 (u = 0.5, v = 0.25: the row's centre).
  const LightMask bilinear(img, f, GoboControls{}, "b");
  EXPECT_NEAR(bilinear.at_uv(0.5f, 0.25f).x, 0.375f, 1e-6f);
  const MaskFootprint fb = bilinear.footprint_uv(0.5f, 0.25f);
  ASSERT_EQ(fb.count, 4);
  float sum = 0, value = 0;
  for (int j = 0; j < 4; ++j) {
    sum += fb.weight[j];
    value += fb.weight[j] * img.pixels[std::size_t(fb.index[j])];
  }
  EXPECT_NEAR(sum, 1.0f, 1e-6f);
  EXPECT_NEAR(value, 0.375f, 1e-6f);
}

TEST(LightMaskFilter, TheSceneKeyIsReadAndCheckedAndBilinearIsTheDefault) {
  test::TempDir dir;
  EXPECT_EQ(scene_of(dir, top_scene("")).sun.gobo.filter, GoboControls::Filter::Bilinear);
  EXPECT_EQ(scene_of(dir, top_scene("filter = \"nearest\"")).sun.gobo.filter, GoboControls::Filter::Nearest);
  try {
    scene_of(dir, top_scene("filter = \"cubic\""));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sun.filter"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(scene_of(dir, top_scene("plane_width = 3")).sun.plane_given);
  EXPECT_TRUE(builtin_scene().sun.plane_given);
}

// A shot of 2 x 2 texels made by hand: texels 0 and 1 seen (Ḡ 0.2 at n 1, Ḡ 1 at n 3),
// texels 2 and 3 unseen.
ShotGuide hand_shot() {
  ShotGuide g;
  g.guide = Image(2, 2, 1, 0.0f);
  g.weight = Image(2, 2, 1, 0.0f);
  g.guide.pixels = {0.2f, 1.0f, 0.7f, 0.7f};  // (2, 3: whatever shot_guide filled in)
  g.weight.pixels = {1.0f, 3.0f, 9.0f, 9.0f};
  g.seen = {1, 1, 0, 0};
  g.seen_weight_sum = 4.0;        // 1 + 3
  g.seen_value_sum = 0.2 + 3.0;   // 1 * 0.2 + 3 * 1
  return g;
}

TEST(ShotFitMaps, UnseenTexelsGetTheParametersValueAtTheirWeightTimesTheMeanN) {
  const ShotGuide g = hand_shot();
  PatternParams p;  // unseen_value -1: the n-weighted mean 3.2 / 4 = 0.8; weight 0.02 x mean n 2 = 0.04
  ShotFitMaps m = shot_fit_maps(g, p);
  EXPECT_EQ(m.unseen, 2u);
  EXPECT_NEAR(m.unseen_value, 0.8f, 1e-6f);
  EXPECT_NEAR(m.unseen_weight, 0.04f, 1e-7f);
  ASSERT_EQ(m.guide.width, 2);
  ASSERT_EQ(m.weight.channels, 1);
  EXPECT_EQ(m.guide.channel_names, std::vector<std::string>{"Y"});
  EXPECT_FLOAT_EQ(m.guide.pixels[0], 0.2f);  // seen texels keep Ḡ and n
  EXPECT_FLOAT_EQ(m.guide.pixels[1], 1.0f);
  EXPECT_FLOAT_EQ(m.weight.pixels[0], 1.0f);
  EXPECT_FLOAT_EQ(m.weight.pixels[1], 3.0f);
  for (int k : {2, 3}) {
    EXPECT_NEAR(m.guide.pixels[std::size_t(k)], 0.8f, 1e-6f);
    EXPECT_NEAR(m.weight.pixels[std::size_t(k)], 0.04f, 1e-7f);
  }
  p.unseen_value = 0.1;
  p.unseen_weight = 0.5;  // x mean n 2 = 1
  m = shot_fit_maps(g, p);
  EXPECT_FLOAT_EQ(m.guide.pixels[3], 0.1f);
  EXPECT_FLOAT_EQ(m.weight.pixels[3], 1.0f);
  p.unseen_weight = 0;  // free
  m = shot_fit_maps(g, p);
  EXPECT_EQ(m.weight.pixels[2], 0.0f);
}

TEST(ShotFitMaps, RefusesBadParametersAShotWithoutSeenTexelsAndMismatchedMaps) {
  ShotGuide g = hand_shot();
  PatternParams p;
  p.unseen_value = -0.5;
  EXPECT_THROW(shot_fit_maps(g, p), Error);
  p = PatternParams{};
  g.seen = {0, 0, 0, 0};
  g.seen_weight_sum = 0;
  EXPECT_THROW(shot_fit_maps(g, p), Error);
  g = hand_shot();
  g.seen.pop_back();
  EXPECT_THROW(shot_fit_maps(g, p), Error);
}

TEST(ShotFitMaps, OfAPullBackIsItsOwnFillAtTheSameSettings) {
  const ShotGuide g = half_painting_pull_back();
  std::size_t seen = 0;
  for (std::uint8_t v : g.seen) seen += v;
  EXPECT_EQ(seen, 16u * 16u);
  EXPECT_NEAR(g.seen_weight_sum, 16.0 * 16.0 * 4.0, 1e-6);
  const ShotFitMaps m = shot_fit_maps(g, PatternParams{});
  EXPECT_EQ(m.guide.pixels, g.guide.pixels);  // the defaults: the pull-back's own defaults, bytes and all
  EXPECT_EQ(m.weight.pixels, g.weight.pixels);
  PatternParams p;
  p.unseen_weight = 0.25;  // x mean n 4 = 1
  const ShotFitMaps m1 = shot_fit_maps(g, p);
  EXPECT_NEAR(m1.weight.at(0, 0, 0), 1.0f, 1e-6f);
  EXPECT_NEAR(m1.weight.at(16, 16, 0), 4.0f, 1e-6f);
  EXPECT_NEAR(m1.guide.at(0, 0, 0), 0.5f, 1e-6f);
}

// --- pattern_plane / pattern_light_mask: where a pattern lights a scene (docs/shot.md) ---

namespace {

Pattern pattern_with_view(const MaskFrame& frame, int w, int h) {
  LightViewFile v;
  v.scene = "built-in";
  v.image = "m.png";
  v.pixels_width = w;
  v.pixels_height = h;
  v.frame = frame;
  Pattern p;
  p.view = nlohmann::json::parse(light_view_to_json(v));
  return p;
}

}  // namespace

TEST(PatternPlane, TheRecordedPlaneWinsOverTheScenesWithAWarningNamingBoth) {
  test::TempDir dir;
  // A scene that gives its plane (centre, plane_width 4): a recorded plane of width 2 elsewhere.
  const Scene scene = scene_of(dir, top_scene("centre = [0, 0, 0]\nplane_width = 4"));
  MaskFrame f = mask_frame(scene.sun, 0.5);
  f.centre = f.centre + f.right * 1.0f;
  f.width = 2.0f;
  f.height = 1.0f;
  const PatternPlane plane = pattern_plane(pattern_with_view(f, 20, 10), scene, "p.json");
  ASSERT_TRUE(plane.recorded.has_value());
  EXPECT_FLOAT_EQ(plane.recorded->width, 2.0f);
  EXPECT_FLOAT_EQ(plane.recorded->centre.x, f.centre.x);
  EXPECT_NE(plane.warning.find("p.json"), std::string::npos) << plane.warning;
  EXPECT_NE(plane.warning.find("plane_width 4"), std::string::npos) << plane.warning;
  EXPECT_NE(plane.warning.find("2 x 1"), std::string::npos) << plane.warning;
  // The scene's own plane recorded: no warning. No "view": the scene's plane.
  EXPECT_TRUE(pattern_plane(pattern_with_view(mask_frame(scene.sun, 0.5), 20, 10), scene, "p.json").warning.empty());
  EXPECT_FALSE(pattern_plane(Pattern(), scene, "p.json").recorded.has_value());
  // A mask lights the recorded frame; another aspect is refused, naming the size expected.
  const LightMask m = pattern_light_mask(Image(20, 10, 1, 1.0f), plane, scene, "m.png");
  EXPECT_FLOAT_EQ(m.frame().width, 2.0f);
  EXPECT_FLOAT_EQ(m.frame().centre.x, f.centre.x);
  try {
    (void)pattern_light_mask(Image(20, 20, 1, 1.0f), plane, scene, "sq.png");
    ADD_FAILURE() << "another aspect was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("expected a mask of 20x10"), std::string::npos) << e.what();
  }
  // Without a recorded plane: the scene's, its aspect from the mask.
  const LightMask s = pattern_light_mask(Image(20, 10, 1, 1.0f), PatternPlane{}, scene, "m.png");
  EXPECT_FLOAT_EQ(s.frame().width, 4.0f);
  EXPECT_FLOAT_EQ(s.frame().height, 2.0f);
}

TEST(PatternPlane, AnotherSunDirectionIsRefused) {
  test::TempDir dir;
  Scene scene = scene_of(dir, top_scene(""));
  const Pattern p = pattern_with_view(mask_frame(scene.sun, 1.0), 8, 8);
  EXPECT_TRUE(pattern_plane(p, scene, "p.json").warning.empty());  // no scene plane: nothing to differ
  scene.sun.direction = normalize(Vec3{0.3f, 1.0f, 0.0f});
  try {
    (void)pattern_plane(p, scene, "p.json");
    ADD_FAILURE() << "another sun was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("p.json: the pattern was fitted for the sun direction"), std::string::npos)
        << e.what();
  }
}
