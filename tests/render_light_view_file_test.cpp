// VIEW.json, the light view's frame file (render/light_view_file.h): writer, reader, bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/render/light_view.h"
#include "chiaro/render/light_view_file.h"
#include "chiaro/render/scene.h"
#include "helpers.h"

using namespace chiaro;
using namespace chiaro::render;

namespace {

using test::error_of;

LightViewFile sample() {
  Sun sun;
  sun.direction = normalize(Vec3{-0.45f, 1.0f, 0.35f});
  sun.centre = {0.1f, 0.0f, -0.3f};
  sun.plane_width = 3.7f;
  LightViewFile v;
  v.scene = "scenes/garden.toml";
  v.image = "view.png";
  v.pixels_width = 640;
  v.pixels_height = 480;
  v.frame = mask_frame(sun, 0.75);
  v.mask = "soft.png";
  return v;
}

}  // namespace

TEST(LightViewFile, RoundTripsExactly) {
  const LightViewFile v = sample();
  const std::string text = light_view_to_json(v);
  const LightViewFile back = light_view_from_json(text, "v.json");
  EXPECT_EQ(back.scene, v.scene);
  EXPECT_EQ(back.image, v.image);
  EXPECT_EQ(back.pixels_width, 640);
  EXPECT_EQ(back.pixels_height, 480);
  EXPECT_EQ(back.mask, "soft.png");
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(back.frame.centre[i], v.frame.centre[i]);
    EXPECT_EQ(back.frame.right[i], v.frame.right[i]);
    EXPECT_EQ(back.frame.up[i], v.frame.up[i]);
    EXPECT_EQ(back.frame.forward[i], v.frame.forward[i]);
  }
  EXPECT_EQ(back.frame.width, 3.7f);
  EXPECT_EQ(back.frame.height, v.frame.height);
  EXPECT_EQ(light_view_to_json(back), text);
  // No mask: null, and back.
  LightViewFile none = v;
  none.mask.clear();
  const std::string t2 = light_view_to_json(none);
  EXPECT_NE(t2.find("\"mask\": null"), std::string::npos);
  EXPECT_EQ(light_view_from_json(t2, "v.json").mask, "");
  // The layout lightview has always written: keys sorted, 2-space indent, the note.
  EXPECT_EQ(text.rfind("{\n  \"centre\": [\n", 0), 0u) << text;
  EXPECT_NE(text.find("\"note\": \"pixel (x, y) covers the plane point centre + right*((x+0.5)/W-0.5)*width + "
                      "up*(0.5-(y+0.5)/H)*height\""),
            std::string::npos);
  EXPECT_NE(text.find("\"version\": 1"), std::string::npos);
}

TEST(LightViewFile, SaveLoadAndRecognise) {
  test::TempDir dir;
  const std::string path = dir.file("view.json");
  save_light_view(path, sample());
  EXPECT_TRUE(is_light_view_file(path));
  EXPECT_EQ(load_light_view(path).image, "view.png");
  test::write_file(dir.file("other.json"), "{\"centre\": 1, \"note\": \"mine\"}");
  EXPECT_FALSE(is_light_view_file(dir.file("other.json")));
  EXPECT_FALSE(is_light_view_file(dir.file("missing.json")));
  EXPECT_NE(error_of([&] { load_light_view(dir.file("missing.json")); }).find("missing.json"), std::string::npos);
}

TEST(LightViewFile, BadInputNamesTheJsonPath) {
  const std::string good = light_view_to_json(sample());
  auto bad = [&](const std::string& from, const std::string& to, const std::string& expect) {
    std::string text = good;
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    const std::string e = error_of([&] { light_view_from_json(text, "v.json"); });
    EXPECT_NE(e.find(expect), std::string::npos) << "got: " << e;
  };
  bad("\"version\": 1", "\"version\": 2", "v.json: version: version 2 is not supported");
  bad("\"version\": 1", "\"version\": 1, \"speed\": 3", "v.json: unknown key 'speed'");
  bad("\"version\": 1", "\"vers\": 1", "v.json: \"version\" is missing");
  bad("\"image\": \"view.png\"", "\"image\": 3", "v.json: image: expected a string");
  bad("\"pixels\": [\n    640,", "\"pixels\": [\n    0,", "v.json: pixels[0] = 0 is out of range");
  bad("\"pixels\": [\n    640,\n    480\n  ]", "\"pixels\": [640]", "v.json: pixels");
  bad("\"mask\": \"soft.png\"", "\"mask\": 7", "v.json: mask: expected a string");
  bad("\"width\": 3.7", "\"width\": -1, \"w\": 3.7", "v.json: width = -1 is out of range");
  bad("\"centre\": [", "\"centre\": [null, ", "v.json: centre");
  bad("\"note\": \"pixel", "\"note\": \"pixels", "v.json: note: expected the note");
  // A vector that is not a unit vector.
  std::string text = good;
  const auto at = text.find("\"up\": [");
  text.replace(at, 7, "\"up\": [5, 0, 0], \"up_old\": [");
  EXPECT_NE(error_of([&] { light_view_from_json(text, "v.json"); }).find("v.json: up: expected a unit vector"), std::string::npos);
  EXPECT_NE(error_of([&] { light_view_from_json("[1, 2]", "v.json"); }).find("v.json"), std::string::npos);
  EXPECT_NE(error_of([&] { light_view_from_json("{", "v.json"); }).find("not valid JSON"), std::string::npos);
}

// plan_light_view (render/light_view.h): the one framing of `chiaro lightview`, the studio's
// lightview action and Python's Renderer.light_view.
TEST(LightViewPlan, TheAspectComesFromThePlaneThenTheScenesMaskThenTheSize) {
  Scene scene = builtin_scene();
  scene.sun.mask.clear();
  scene.sun.plane_height = 0;
  LightViewPlan p = plan_light_view(scene, "", 0, 0);  // nothing fixes it: 1024 square
  EXPECT_EQ(p.width, 1024);
  EXPECT_EQ(p.height, 1024);
  p = plan_light_view(scene, "", 300, 120);  // the size sets it
  EXPECT_EQ(p.height, 120);
  EXPECT_NEAR(p.frame.height / p.frame.width, 120.0 / 300.0, 1e-6);
  EXPECT_FALSE(p.mask);

  scene.sun.plane_height = scene.sun.plane_width / 2;  // the plane sets it
  p = plan_light_view(scene, "", 300, 0);
  EXPECT_EQ(p.height, 150);
  EXPECT_NE(error_of([&] { plan_light_view(scene, "", 300, 200); }).find("does not frame the mask plane"),
            std::string::npos);

  test::TempDir dir;  // the scene's mask sets it, even when the view is not lit through it
  scene.sun.plane_height = 0;
  scene.sun.mask = dir.file("m.png");
  write_image(scene.sun.mask, Image(80, 20, 1, 1.0f));
  p = plan_light_view(scene, "", 0, 0);  // its size, as no size was asked for
  EXPECT_EQ(p.width, 80);
  EXPECT_EQ(p.height, 20);
  p = plan_light_view(scene, "", 1024, 0);
  EXPECT_EQ(p.height, 256);
  EXPECT_FALSE(p.mask);
  p = plan_light_view(scene, scene.sun.mask, 0, 0);  // lit through it: its size and frame
  EXPECT_EQ(p.width, 80);
  EXPECT_EQ(p.height, 20);
  ASSERT_TRUE(p.mask);
  EXPECT_EQ(light_view_file(scene, p, "v.png").mask, scene.sun.mask);
  EXPECT_NE(error_of([&] { plan_light_view(scene, dir.file("m.####.png")); }).find("one mask frame"),
            std::string::npos);
}

TEST(LightViewFile, WriteLightViewWritesBothFilesOrNeither) {
  test::TempDir dir;
  Scene scene = builtin_scene();
  scene.sun.mask.clear();
  const LightViewPlan plan = plan_light_view(scene, "", 4, 4);
  ExecutionContext context(1);
  Renderer renderer(scene, context);
  RenderOptions ro;
  ro.spp = 1;
  ro.aovs = unsigned(kAovsAll);
  const Image aovs = render_light_view(renderer, plan, ro, nullptr);
  for (const std::string name : {"v.png", "v.exr"}) {
    const std::string image = dir.file(name);
    write_light_view(image, aovs, scene, plan);
    EXPECT_EQ(read_image(image).width, 4);
    const LightViewFile view = load_light_view(light_view_file_path(image));
    EXPECT_EQ(view.image, name);
    EXPECT_EQ(view.pixels_width, 4);
    EXPECT_EQ(view.pixels_height, 4);
  }
  // A JSON of the image's name that lightview did not write is never replaced: nothing is written.
  const std::string notes = dir.file("w.json");
  test::write_file(notes, "{\"mine\": true}");
  const std::string err = error_of([&] { write_light_view(dir.file("w.png"), aovs, scene, plan); });
  EXPECT_NE(err.find("w.json' exists and was not written by lightview"), std::string::npos) << err;
  EXPECT_EQ(test::read_file(notes), "{\"mine\": true}");
  EXPECT_FALSE(std::filesystem::exists(dir.file("w.png")));
  EXPECT_NO_THROW(require_replaceable_view_file(dir.file("v.png")));  // its own view file
}
