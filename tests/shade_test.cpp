// The interpolative material in the renderer: the three views, painting by strokes, the
// scene keys, `chiaro shade` and `chiaro paint`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "chiaro/core/hash.h"
#include "chiaro/material/brightness_file.h"
#include "chiaro/render/paint.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "cli_run_util.h"
#include "helpers.h"
#include "render_fixtures.h"

using namespace chiaro;
using namespace chiaro::render;
using test::run_chiaro;

namespace {

// A sphere of diameter 2 in the interpolative material under a sun straight above, seen
// from above by an orthographic camera 2 wide: the centre pixel faces the sun (n.l = 1),
// the rim is at n.l ~ 0. Linear curve, so s = n.l.
const std::string kSphereScene = R"(
[render]
size = [33, 33]
spp = 1

[sun]
direction = [0, 1, 0]
up = [0, 0, -1]

[ambient]
colour = [0, 0, 0]

[[object]]
name = "ball"
primitive = "sphere"
scale = 2
[object.material]
type = "interpolative"
dim = "#202080"
mid = "#c06040"
high = "#ffffe0"
curve = [[0, 0], [1, 1]]
spacing = 0.02
)" + test::top_camera_toml(2.2);

Vec3 expected_colour(float s) {
  const Vec3 d{0x20 / 255.0f, 0x20 / 255.0f, 0x80 / 255.0f}, a{0xc0 / 255.0f, 0x60 / 255.0f, 0x40 / 255.0f},
      h{1.0f, 1.0f, 0xe0 / 255.0f};
  return s < 0.5f ? (d * (0.5f - s) + a * s) * 2.0f : (a * (1 - s) + h * (s - 0.5f)) * 2.0f;
}

float encoded(const Image& aovs, int x, int y, int channel) { return linear_to_srgb(aovs.at(x, y, kBeauty + channel)); }

class Shade : public ::testing::Test {
 protected:
  test::TempDir dir;
  void SetUp() override { test::write_file(dir.file("s.toml"), kSphereScene); }
  Image render_view(Scene& s, BrightnessView view) {
    Renderer r(s, test::context(2));
    RenderOptions o;
    o.width = o.height = 33;
    o.spp = 1;
    o.brightness = view;
    return r.render(camera_view(s.cameras.front(), 33, 33), o, nullptr);
  }
};

}  // namespace

TEST_F(Shade, ViewsMatchTheFormulaAndLambert) {
  Scene s = load_scene(dir.file("s.toml"));
  ASSERT_TRUE(s.objects[0].material.interpolative);
  const Image def = render_view(s, BrightnessView::Default);
  // Centre: n.l = 1 -> s = 1 -> the highlight colour exactly (as sRGB values).
  EXPECT_NEAR(def.at(16, 16, kBrightness), 1.0f, 0.01f);
  EXPECT_NEAR(def.at(16, 16, kBrightnessCoverage), 1.0f, 0.0f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(encoded(def, 16, 16, k), expected_colour(1.0f)[k], 0.01f);
  // A pixel at radius r of the sphere (radius 1) has n.l = sqrt(1 - r^2).
  for (int x : {20, 24, 27}) {
    const float px = (float(x) + 0.5f) / 33.0f * 2.2f - 1.1f, pz = (16.5f / 33.0f) * 2.2f - 1.1f;
    const float nl = std::sqrt(std::max(0.0f, 1 - px * px - pz * pz));
    EXPECT_NEAR(def.at(x, 16, kBrightness), nl, 0.02f) << x;
    const float sv = def.at(x, 16, kBrightness);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(encoded(def, x, 16, k), expected_colour(sv)[k], 0.01f) << x;
  }
  // No lighting on the material: sun AOVs are zero, beauty is the colour alone.
  EXPECT_EQ(def.at(16, 16, kSun), 0.0f);
  // Lambert view: the moderate colour lit by the sun: radiance = albedo at n.l = 1.
  const Image lam = render_view(s, BrightnessView::Lambert);
  EXPECT_NEAR(lam.at(16, 16, kBeauty), srgb_to_linear(0xc0 / 255.0f), 0.01f);
  EXPECT_GT(lam.at(16, 16, kSun), 0.1f);
  EXPECT_EQ(lam.at(16, 16, kBrightnessCoverage), 0.0f);
  // Background: nothing.
  EXPECT_EQ(def.at(0, 0, kBeauty), 0.0f);
  EXPECT_EQ(def.at(0, 0, kBrightnessCoverage), 0.0f);
}

TEST_F(Shade, FurtherLightsAddToTheDefaultBrightness) {
  // A directional light from +x adds n.l_x * 0.5 on the sphere's +x side (clamped at 1);
  // a point light below it lights the underside, which the sun never reaches.
  test::write_file(dir.file("l.toml"), std::string(kSphereScene) + R"(
[[light]]
type = "directional"
direction = [1, 0, 0]
intensity = 0.5

[[light]]
type = "point"
position = [0, -3, 0]
intensity = 4.0
inverse_square = true
)");
  Scene s = load_scene(dir.file("l.toml"));
  ASSERT_EQ(s.lights.size(), 2u);
  Scene plain = load_scene(dir.file("s.toml"));
  const Image with = render_view(s, BrightnessView::Default), without = render_view(plain, BrightnessView::Default);
  // Pixel at x = 24 (world x ~ 0.56 on the sphere of radius 1, z ~ 0): n = (0.56, 0.83, 0).
  const float px = (24.5f / 33.0f) * 2.2f - 1.1f, pz = (16.5f / 33.0f) * 2.2f - 1.1f;
  const float ny = std::sqrt(1 - px * px - pz * pz);
  EXPECT_NEAR(without.at(24, 16, kBrightness), ny, 0.02f);
  EXPECT_NEAR(with.at(24, 16, kBrightness), std::min(1.0f, ny + 0.5f * px), 0.02f);
  // The -x side does not see the directional light: unchanged.
  EXPECT_NEAR(with.at(8, 16, kBrightness), without.at(8, 16, kBrightness), 1e-4f);
  // The underside: lit only by the point light (seen from below).
  Scene below = s;
  below.cameras.front().position = {0, -5, 0};
  below.cameras.front().forward = {0, 1, 0};
  Renderer r(below, test::context(2));
  RenderOptions o;
  o.width = o.height = 33;
  o.spp = 1;
  o.brightness = BrightnessView::Default;
  const Image under = r.render(camera_view(below.cameras.front(), 33, 33), o, nullptr);
  // Bottom point (0, -1, 0): n.l = 1 at distance 2: 4 / 2^2 = 1.
  EXPECT_NEAR(under.at(16, 16, kBrightness), 1.0f, 0.02f);
  // Bad light tables name the key.
  test::write_file(dir.file("bad.toml"), std::string(kSphereScene) + "\n[[light]]\ntype = \"spot\"\n");
  try {
    load_scene(dir.file("bad.toml"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("light[0].type"), std::string::npos) << e.what();
  }
  test::write_file(dir.file("bad.toml"), std::string(kSphereScene) + "\n[[light]]\ntype = \"point\"\n");
  try {
    load_scene(dir.file("bad.toml"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("light[0].position: missing"), std::string::npos) << e.what();
  }
}

TEST_F(Shade, PaintedStrokesChangeOnlyNearTheirHitsAndRestore) {
  Scene s = load_scene(dir.file("s.toml"));
  Renderer r(s, test::context(2));
  r.initialise_brightness(nullptr);
  InterpolativeMaterial& im = *s.objects[0].material.interpolative;
  EXPECT_FALSE(im.has_edits);  // initialising f_s does not touch the scene
  const std::vector<float> before = r.default_brightness(0, nullptr);
  Stroke st;
  st.camera = "top";
  st.width = st.height = 100;
  st.mode = BrushMode::Decrease;
  st.radius = 0.3f;
  st.amount = 0.5f;
  st.alpha = 1.0f;
  st.path = {{50, 50}};  // the top of the sphere: (0, 1, 0)
  const PaintResult res = paint_strokes(r, s, 0, {st});
  EXPECT_EQ(res.dabs, 1u);
  EXPECT_GT(res.samples_changed, 10u);
  const auto& pos = im.samples.positions();
  for (std::size_t i = 0; i < before.size(); ++i) {
    const float dx = pos[i][0], dy = pos[i][1] - 1.0f, dz = pos[i][2];
    const float d = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (d >= 0.3f) {
      EXPECT_EQ(im.samples.values()[i], before[i]) << i;
    }
  }
  // The render sees it: the centre darkens by about amount * alpha.
  const Image painted = render_view(s, BrightnessView::Edited);
  EXPECT_NEAR(painted.at(16, 16, kBrightness), 0.5f, 0.03f);
  const Image def = render_view(s, BrightnessView::Default);
  EXPECT_NEAR(def.at(16, 16, kBrightness), 1.0f, 0.01f);
  // A miss is counted, not painted; restore returns the defaults exactly.
  st.path = {{1, 1}};
  EXPECT_EQ(paint_strokes(r, s, 0, {st}).missed, 1u);
  st.path = {{50, 50}};
  st.mode = BrushMode::Restore;
  st.radius = 20.0f;  // falloff (1 - d^2/r^2)^2 > 0.9995 over the painted area
  paint_strokes(r, s, 0, {st});
  for (std::size_t i = 0; i < before.size(); ++i) {
    EXPECT_NEAR(im.samples.values()[i], before[i], 5e-4f) << i;
  }
  // A stroke through a camera the scene lacks is an error naming the stroke.
  st.camera = "nope";
  EXPECT_THROW(paint_strokes(r, s, 0, {st}), Error);
}

TEST_F(Shade, StrokeFilesRoundTripAndBadOnesAreRejected) {
  Stroke st;
  st.camera = "top";
  st.width = 64;
  st.height = 48;
  st.mode = BrushMode::Restore;
  st.radius = 0.25f;
  st.amount = 0.125f;
  st.alpha = 0.5f;
  st.path = {{1.5f, 2.25f}, {3, 4}};
  save_strokes(dir.file("st.json"), {st, st});
  const std::vector<Stroke> back = load_strokes(dir.file("st.json"));
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].camera, "top");
  EXPECT_EQ(back[1].width, 64);
  EXPECT_EQ(back[1].mode, BrushMode::Restore);
  EXPECT_FLOAT_EQ(back[1].radius, 0.25f);
  EXPECT_FLOAT_EQ(back[1].alpha, 0.5f);
  EXPECT_FLOAT_EQ(back[1].path[0][1], 2.25f);
  auto error_of = [&](const std::string& text) {
    test::write_file(dir.file("bad.json"), text);
    try {
      load_strokes(dir.file("bad.json"));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = R"({"format": "chiaro-strokes", "version": 1, "strokes": [)";
  EXPECT_NE(error_of("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"format": "x"})").find("not a chiaro stroke file"), std::string::npos);
  EXPECT_NE(error_of(R"({"format": "chiaro-strokes", "version": 9, "strokes": []})").find("version 9"), std::string::npos);
  EXPECT_NE(error_of(head + R"({"camera": "top", "path": [[1, 2]], "speed": 3}]})").find("strokes[0]: unknown key 'speed'"),
            std::string::npos);
  EXPECT_NE(error_of(head + R"({"camera": "top", "path": [[1, 2]], "mode": "smudge"}]})").find("strokes[0].mode"),
            std::string::npos);
  EXPECT_NE(error_of(head + R"({"camera": "top", "path": [[1, 2]], "radius": 0}]})").find("strokes[0].radius"),
            std::string::npos);
  EXPECT_NE(error_of(head + R"({"camera": "top", "path": [[1, 2]], "alpha": 2}]})").find("strokes[0].alpha"),
            std::string::npos);
  EXPECT_NE(error_of(head + R"({"camera": "top", "path": [[1]]}]})").find("strokes[0].path[0]"), std::string::npos);
  EXPECT_NE(error_of(head + R"({"camera": "top"}]})").find("\"path\" is missing"), std::string::npos);
  EXPECT_NE(error_of(head + R"({"path": [[1, 2]]}]})").find("\"camera\" is missing"), std::string::npos);
}

TEST_F(Shade, SceneKeysOfTheMaterialAreChecked) {
  auto scene_error = [&](const std::string& text) {
    test::write_file(dir.file("bad.toml"), text);
    return test::error_of([&] { load_scene(dir.file("bad.toml")); });
  };
  auto error_of = [&](const std::string& material) {
    std::string text = kSphereScene;
    const auto a = text.find("[object.material]"), b = text.find("[[camera]]");
    text.replace(a, b - a, "[object.material]\n" + material + "\n\n");
    return scene_error(text);
  };
  EXPECT_EQ(error_of("type = \"interpolative\""), "");  // every key has a default
  EXPECT_NE(error_of("type = \"interpolative\"\ncurve = [[0, 0], [1.5, 1]]").find("object[0].material.curve"),
            std::string::npos);
  EXPECT_NE(error_of("type = \"interpolative\"\ncurve = [[0, 0]]").find("object[0].material.curve"), std::string::npos);
  EXPECT_NE(error_of("type = \"interpolative\"\ncurve = \"wavy\"").find("wavy"), std::string::npos);
  EXPECT_NE(error_of("type = \"interpolative\"\ncurve = [[0, 0], [0.5]]").find("point 1 is not [x, y]"), std::string::npos);
  EXPECT_NE(error_of("type = \"interpolative\"\nhigh_texture = \"none.png\"").find("none.png"), std::string::npos);
  {
    // A mesh without UVs cannot take the material's textures, and the message says so.
    test::write_file(dir.file("nouv.obj"), "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n");
    std::string text = kSphereScene;
    text.replace(text.find("primitive = \"sphere\""), 20, "mesh = \"nouv.obj\"");
    text.replace(text.find("spacing = 0.02"), 14, "spacing = 0.02\ndim_texture = \"dim.png\"");
    const std::string e = scene_error(text);
    EXPECT_NE(e.find("object[0].material.dim_texture"), std::string::npos) << e;
    EXPECT_NE(e.find("has no texture coordinates"), std::string::npos) << e;
  }
  EXPECT_NE(error_of("type = \"glossy\"").find("is not one of: lambert, interpolative"), std::string::npos);
  EXPECT_NE(error_of("type = \"interpolative\"\nshininess = 3").find("object[0].material.shininess: unknown key"),
            std::string::npos);
  // A brightness file painted on another mesh is refused, naming the file.
  Scene s = load_scene(dir.file("s.toml"));
  s.objects[0].material.interpolative->has_edits = true;
  save_edits(dir.file("ball.cbrt"), *s.objects[0].material.interpolative);
  EXPECT_EQ(error_of("type = \"interpolative\"\nspacing = 0.02\nbrightness = \"ball.cbrt\""), "");
  const std::string other = error_of("type = \"interpolative\"\nspacing = 0.05\nbrightness = \"ball.cbrt\"");
  EXPECT_EQ(other, "");  // the spacing of a loaded file is the file's
  std::string box = kSphereScene;
  box.replace(box.find("primitive = \"sphere\""), 20, "primitive = \"box\"");
  box.replace(box.find("spacing = 0.02"), 14, "spacing = 0.02\nbrightness = \"ball.cbrt\"");
  const std::string e = scene_error(box);
  EXPECT_NE(e.find("ball.cbrt"), std::string::npos) << e;
  EXPECT_NE(e.find("different mesh"), std::string::npos) << e;
}

namespace {

// The sphere scene with the ball placed by `placement` (TOML keys) and `material` keys added.
std::string sphere_scene(const std::string& placement, const std::string& material = "") {
  std::string text = kSphereScene;
  text.replace(text.find("scale = 2"), 9, placement);
  text.replace(text.find("spacing = 0.02"), 14, "spacing = 0.02\n" + material);
  return text;
}

Image render_with(Renderer& r, const Scene& s, BrightnessView view, const LightMask* mask, unsigned aovs = kAovsAll) {
  RenderOptions o;
  o.width = o.height = 33;
  o.spp = 1;
  o.brightness = view;
  o.aovs = aovs;
  return r.render(camera_view(s.cameras.front(), 33, 33), o, mask);
}

}  // namespace

TEST_F(Shade, DefaultBrightnessFollowsTheSunLightsAndMask) {
  Scene s = load_scene(dir.file("s.toml"));
  Renderer r(s, test::context(2));
  EXPECT_EQ(r.brightness_computations(), 0u);
  Image img = render_with(r, s, BrightnessView::Default, nullptr);
  EXPECT_NEAR(img.at(16, 16, kBrightness), 1.0f, 0.01f);  // sun overhead: n.l = 1 at the top
  EXPECT_EQ(r.brightness_computations(), 1u);
  // Unchanged inputs: nothing recomputed (the edited view of an unedited object shows f_s).
  const Image again = render_with(r, s, BrightnessView::Edited, nullptr);
  EXPECT_EQ(again.pixels, img.pixels);
  render_with(r, s, BrightnessView::Lambert, nullptr);
  r.initialise_brightness(nullptr);
  EXPECT_EQ(r.brightness_computations(), 1u);
  // The scene is not written: the material has no edits, its sample values stay 0.
  const InterpolativeMaterial& im = *s.objects[0].material.interpolative;
  EXPECT_FALSE(im.has_edits);
  EXPECT_EQ(*std::max_element(im.samples.values().begin(), im.samples.values().end()), 0.0f);

  // The sun moves 60 degrees from the zenith: the top now has n.l = cos 60 = 0.5.
  s.sun.direction = normalize(Vec3{std::sqrt(3.0f), 1.0f, 0.0f});
  img = render_with(r, s, BrightnessView::Default, nullptr);
  EXPECT_NEAR(img.at(16, 16, kBrightness), 0.5f, 0.05f);  // linear in the samples between lattice points
  EXPECT_EQ(r.brightness_computations(), 2u);
  s.sun.direction = {0, 1, 0};

  // A mask of 0.25 everywhere: s = 0.25 n.l (linear curve).
  const MaskFrame frame = mask_frame(s.sun, 1.0);
  const LightMask quarter(Image(8, 8, 1, 0.25f), frame, GoboControls{}, "quarter");
  img = render_with(r, s, BrightnessView::Default, &quarter);
  EXPECT_NEAR(img.at(16, 16, kBrightness), 0.25f, 0.01f);
  EXPECT_EQ(r.brightness_computations(), 3u);
  // Another mask object with the same content: the same inputs, not recomputed.
  const LightMask same(Image(8, 8, 1, 0.25f), frame, GoboControls{}, "same");
  EXPECT_EQ(same.fingerprint(), quarter.fingerprint());
  render_with(r, s, BrightnessView::Default, &same);
  EXPECT_EQ(r.brightness_computations(), 3u);
  // One pixel differs: recomputed.
  Image other(8, 8, 1, 0.25f);
  other.pixels[5] = 0.5f;
  const LightMask changed(other, frame, GoboControls{}, "changed");
  EXPECT_NE(changed.fingerprint(), quarter.fingerprint());
  render_with(r, s, BrightnessView::Default, &changed);
  EXPECT_EQ(r.brightness_computations(), 4u);
  // Back to no mask: s = n.l again.
  img = render_with(r, s, BrightnessView::Default, nullptr);
  EXPECT_NEAR(img.at(16, 16, kBrightness), 1.0f, 0.01f);
  EXPECT_EQ(r.brightness_computations(), 5u);
  // A further light, then its intensity, then the curve: each recomputes once.
  s.lights.push_back(BrightnessLight{false, {1, 0, 0}, {}, 0.5f, true});
  render_with(r, s, BrightnessView::Default, nullptr);
  EXPECT_EQ(r.brightness_computations(), 6u);
  s.lights.back().intensity = 0.25f;
  render_with(r, s, BrightnessView::Default, nullptr);
  render_with(r, s, BrightnessView::Default, nullptr);
  EXPECT_EQ(r.brightness_computations(), 7u);
  s.objects[0].material.interpolative->curve = ShadingCurve::smooth();
  render_with(r, s, BrightnessView::Default, nullptr);
  EXPECT_EQ(r.brightness_computations(), 8u);
}

TEST_F(Shade, EditsSurviveMovingTheObject) {
  // Paint on the ball as placed (scale 2), save, and load onto other placements.
  Scene s = load_scene(dir.file("s.toml"));
  InterpolativeMaterial& im = *s.objects[0].material.interpolative;
  const std::size_t n = im.samples.sample_count();
  std::vector<float> edits(n);
  for (std::size_t i = 0; i < n; ++i) edits[i] = float((i * 2654435761u) % 1000u) / 999.0f;
  im.samples.set_values(edits);
  im.has_edits = true;
  save_edits(dir.file("ball.cbrt"), im);
  for (const std::string placement :
       {"scale = 2", "scale = 2\ntranslate = [3, 1, -2]", "scale = 2\nrotate = [30, 45, 10]", "scale = 0.5",
        "scale = 5\nrotate = [0, 90, 0]\ntranslate = [-1, 0, 4]"}) {
    test::write_file(dir.file("m.toml"), sphere_scene(placement, "brightness = \"ball.cbrt\""));
    const Scene moved = load_scene(dir.file("m.toml"));
    const InterpolativeMaterial& back = *moved.objects[0].material.interpolative;
    EXPECT_TRUE(back.has_edits) << placement;
    EXPECT_EQ(back.samples.face_resolutions(), im.samples.face_resolutions()) << placement;
    EXPECT_EQ(back.samples.values(), edits) << placement;
    for (std::size_t f : {std::size_t(0), std::size_t(100), back.samples.face_count() - 1}) {
      EXPECT_EQ(back.samples.lookup(f, {0.2f, 0.5f, 0.3f}), im.samples.lookup(f, {0.2f, 0.5f, 0.3f})) << placement;
    }
  }
  // The sample layout follows the object-space mesh: the same for any uniform scale.
  test::write_file(dir.file("big.toml"), sphere_scene("scale = 7"));
  EXPECT_EQ(load_scene(dir.file("big.toml")).objects[0].material.interpolative->samples.face_resolutions(),
            im.samples.face_resolutions());
  // A version 1 file written by the old code (fingerprint of the placed mesh) still loads
  // where it was painted, with the same brightness; moved, it is refused.
  {
    std::string v1("CHIBRT\r\n", 8);
    auto put = [&](auto v) { v1.append(reinterpret_cast<const char*>(&v), sizeof v); };
    const MeshFingerprint fp = mesh_fingerprint(s.objects[0].mesh);
    put(std::uint32_t(1));
    put(std::uint32_t(1));
    put(fp.vertices);
    put(fp.triangles);
    put(fp.hash);
    put(std::uint64_t(n));
    v1.append(reinterpret_cast<const char*>(im.samples.face_resolutions().data()), 4 * im.samples.face_count());
    v1.append(reinterpret_cast<const char*>(edits.data()), 4 * n);
    put(fnv1a64(v1));
    test::write_file(dir.file("old.cbrt"), v1);
    test::write_file(dir.file("o.toml"), sphere_scene("scale = 2", "brightness = \"old.cbrt\""));
    Scene old = load_scene(dir.file("o.toml"));
    EXPECT_EQ(old.objects[0].material.interpolative->samples.values(), edits);
    Renderer ro(old, test::context(2));
    const Image a = render_with(ro, old, BrightnessView::Edited, nullptr);
    test::write_file(dir.file("v2.toml"), sphere_scene("scale = 2", "brightness = \"ball.cbrt\""));
    Scene v2 = load_scene(dir.file("v2.toml"));
    Renderer rv(v2, test::context(2));
    const Image b = render_with(rv, v2, BrightnessView::Edited, nullptr);
    EXPECT_EQ(a.pixels, b.pixels);  // the same brightness from the v1 and the v2 file
    test::write_file(dir.file("o2.toml"), sphere_scene("scale = 2\ntranslate = [0, 1, 0]", "brightness = \"old.cbrt\""));
    try {
      load_scene(dir.file("o2.toml"));
      FAIL() << "a version 1 file loaded onto a moved object";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("old.cbrt"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("different mesh"), std::string::npos) << e.what();
    }
  }
  // place_object moves the samples along with the mesh, keeping the edits.
  SceneObject obj = load_scene(dir.file("v2.toml")).objects[0];
  obj.placement.translate = {0, 10, 0};
  place_object(obj);
  EXPECT_EQ(obj.material.interpolative->samples.values(), edits);
  EXPECT_NEAR(obj.material.interpolative->samples.positions()[0][1] - s.objects[0].material.interpolative->samples.positions()[0][1],
              10.0f, 1e-4f);
}

TEST_F(Shade, AovSelectionHoldsTheSameValues) {
  Scene s = load_scene(dir.file("s.toml"));
  Renderer r(s, test::context(2));
  const Image all = render_with(r, s, BrightnessView::Default, nullptr);
  const Image beauty = render_with(r, s, BrightnessView::Default, nullptr, kAovsBeauty);
  ASSERT_EQ(beauty.channels, 4);
  EXPECT_EQ(beauty.channel_names, (std::vector<std::string>{"beauty.R", "beauty.G", "beauty.B", "beauty.A"}));
  const Image bs = render_with(r, s, BrightnessView::Default, nullptr, kAovsBeauty | kAovsBrightness | kAovsDepth);
  ASSERT_EQ(bs.channels, 7);
  EXPECT_EQ(bs.channel_names, aov_channel_names(kAovsBeauty | kAovsDepth | kAovsBrightness));
  EXPECT_EQ(bs.channel_names[4], "Z");
  for (int y = 0; y < 33; ++y) {
    for (int x = 0; x < 33; ++x) {
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(beauty.at(x, y, k), all.at(x, y, kBeauty + k));
        EXPECT_EQ(bs.at(x, y, k), all.at(x, y, kBeauty + k));
      }
      EXPECT_EQ(bs.at(x, y, 4), all.at(x, y, kDepth));
      EXPECT_EQ(bs.at(x, y, 5), all.at(x, y, kBrightness));
      EXPECT_EQ(bs.at(x, y, 6), all.at(x, y, kBrightnessCoverage));
    }
  }
  EXPECT_EQ(beauty_srgb(beauty).pixels, beauty_srgb(all).pixels);
  EXPECT_EQ(aov_channel_names(kAovsAll), aov_channel_names());
  // The HSV step works on any selection with the beauty and s; without s it is refused.
  Image a = all, b = bs;
  EXPECT_EQ(hsv_adjust_render(a, 0.05f, 50), hsv_adjust_render(b, 0.05f, 50));
  EXPECT_EQ(beauty_srgb(a).pixels, beauty_srgb(b).pixels);
  Image c = beauty;
  EXPECT_THROW(hsv_adjust_render(c, 0.05f, 50), Error);
  RenderOptions bad;
  bad.aovs = 0;
  EXPECT_THROW(r.render(camera_view(s.cameras.front(), 8, 8), bad, nullptr), Error);
  bad.aovs = 1u << 12;
  EXPECT_THROW(r.render(camera_view(s.cameras.front(), 8, 8), bad, nullptr), Error);
}

TEST_F(Shade, EachMeshFileIsReadOnce) {
  test::write_file(dir.file("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n");
  test::write_file(dir.file("two.toml"), R"(
[[object]]
name = "a"
mesh = "tri.obj"
[[object]]
name = "b"
mesh = "tri.obj"
translate = [5, 0, 0]
[[object]]
name = "c"
primitive = "box"
[[camera]]
name = "c"
position = [0, 1, 5]
look_at = [0, 0, 0]
)");
  const Scene s = load_scene(dir.file("two.toml"));
  ASSERT_EQ(s.objects.size(), 3u);
  ASSERT_TRUE(s.objects[0].object_mesh);
  EXPECT_EQ(s.objects[0].object_mesh.get(), s.objects[1].object_mesh.get());  // one read, shared
  EXPECT_NE(s.objects[0].object_mesh.get(), s.objects[2].object_mesh.get());
  EXPECT_FLOAT_EQ(s.objects[1].mesh.vertices[1][0], 6.0f);  // placed
  EXPECT_FLOAT_EQ(s.objects[0].mesh.vertices[1][0], 1.0f);
  EXPECT_FLOAT_EQ(s.objects[1].object_mesh->vertices[1][0], 1.0f);  // object space as read
}

TEST_F(Shade, CliShadeAndPaint) {
  // Three views of the built-in scene, and the painted one.
  for (const char* view : {"default", "edited", "lambert"}) {
    const auto r = run_chiaro({"shade", "--view", view, "--size", "96x54", "--spp", "1", "-q", "-o", dir.file(std::string(view) + ".png")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(test::read_file(dir.file("default.png")), test::read_file(dir.file("edited.png")));  // nothing painted yet
  EXPECT_NE(test::read_file(dir.file("default.png")), test::read_file(dir.file("lambert.png")));
  ASSERT_EQ(run_chiaro({"shade", "--size", "96x54", "--spp", "1", "-q", "-o", dir.file("s.exr")}).exit_code, 0);
  const Image exr = read_image(dir.file("s.exr"));
  EXPECT_GE(channel_index(exr, "s.Y"), 0);
  EXPECT_GE(channel_index(exr, "s.A"), 0);
  // One increase dab on the figure's shaded side.
  test::write_file(dir.file("st.json"), R"({"format": "chiaro-strokes", "version": 1, "strokes": [
    {"camera": "main", "size": [960, 540], "mode": "increase", "radius": 0.2, "amount": 0.8, "alpha": 1,
     "path": [[240, 260]]}]})");
  const auto p = run_chiaro({"paint", "--strokes", dir.file("st.json"), "-o", dir.file("p.cbrt")});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_NE(p.err.find("1 dabs on 'figure'"), std::string::npos) << p.err;
  ASSERT_EQ(run_chiaro({"shade", "--brightness", dir.file("p.cbrt"), "--size", "96x54", "--spp", "1", "-q", "-o",
                        dir.file("painted.exr")})
                .exit_code,
            0);
  const Image painted = read_image(dir.file("painted.exr"));
  const int sy = channel_index(painted, "s.Y");
  int brighter = 0, darker = 0;
  for (int y = 0; y < 54; ++y) {
    for (int x = 0; x < 96; ++x) {
      brighter += painted.at(x, y, sy) > exr.at(x, y, sy) + 0.05f;
      darker += painted.at(x, y, sy) < exr.at(x, y, sy);
    }
  }
  EXPECT_GT(brighter, 3);
  EXPECT_EQ(darker, 0);
  // HSV post step changes some pixels of the material; a bad one is refused.
  const auto h = run_chiaro({"shade", "--hsv-adjust", "0.05,50", "--size", "96x54", "--spp", "1", "-o", dir.file("h.png")});
  ASSERT_EQ(h.exit_code, 0) << h.err;
  EXPECT_NE(test::read_file(dir.file("h.png")), test::read_file(dir.file("edited.png")));
}

TEST_F(Shade, CliBadInput) {
  test::TempDir out;
  auto bad = [&](const std::vector<std::string>& a, const std::string& says) {
    test::expect_bad_input(run_chiaro(a), says, out);
  };
  bad({"shade", "--view", "sepia", "-o", out.file("a.png")}, "--view");
  bad({"shade", "--hsv-adjust", "2,50", "-o", out.file("a.png")}, "--hsv-adjust");
  bad({"shade", "--hsv-adjust", "0.1", "-o", out.file("a.png")}, "--hsv-adjust");
  bad({"shade", "--object", "ground", "-o", out.file("a.png")}, "does not have the interpolative material");
  test::write_file(dir.file("plain.toml"), "[[object]]\nprimitive = \"box\"\n[[camera]]\nname = \"c\"\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n");
  bad({"shade", dir.file("plain.toml"), "-o", out.file("a.png")}, "no object with the interpolative material");
  bad({"paint", "-o", out.file("p.cbrt")}, "--strokes");
  test::write_file(dir.file("st.json"), R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "side", "path": [[1, 2]]}]})");
  bad({"paint", "--strokes", dir.file("st.json"), "-o", out.file("p.cbrt")}, "no camera named 'side'");
  bad({"paint", "--strokes", dir.file("st.json"), "-o", out.file("p.png")}, ".cbrt");
  test::write_file(dir.file("junk.cbrt"), "not a brightness file at all");
  bad({"shade", "--brightness", dir.file("junk.cbrt"), "-o", out.file("a.png")}, "junk.cbrt");
}
