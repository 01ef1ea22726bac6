// The studio's Shot workspace (docs/studio.md, "The Shot workspace"): its actions change the
// painting and, through the pull-back, the guide; undo restores both; a replay writes the
// same files; the lit shot (base + sun_unmasked × mask(gobo_uv)) is the render through the mask.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include <nlohmann/json.hpp>

#include "chiaro/core/image.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/light_view_file.h"
#include "chiaro/render/shot.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/studio/shot.h"
#include "chiaro/studio/studio.h"
#include "helpers.h"

namespace chiaro {
namespace {

using nlohmann::json;
using studio::Document;
using studio::Studio;
namespace fs = std::filesystem;

// A project with the tests' scene (ground + box, camera "main", 48x32 at 1 spp) as scene.toml.
std::string shot_project(const test::TempDir& dir, const std::string& name) {
  const std::string project = dir.file(name);
  fs::create_directories(project);
  test::write_file(project + "/scene.toml", test::scene_toml("plane_width = 6\ncentre = [0, 0, 0]", true, 48, 32));
  return project;
}

const json kOpen = json::parse(R"([
  {"do": "new", "width": 32, "height": 32, "value": 0.5},
  {"do": "shot_open", "scene": "scene.toml", "camera": "main"}
])");

double mean(const Image& im) {
  double s = 0;
  for (float v : im.pixels) s += v;
  return im.pixels.empty() ? 0.0 : s / double(im.pixels.size());
}

TEST(StudioShot, StrokesPaintTheShotAndPullTheGuideBackUndoRestoresThem) {
  test::TempDir dir;
  Studio s(shot_project(dir, "p"), test::context(2), Studio::Mode::Replay);
  s.replay(kOpen);
  Document d0;
  s.snapshot(d0);
  ASSERT_TRUE(d0.shot_open);
  EXPECT_EQ(d0.shot_camera, "main");
  ASSERT_EQ(d0.shot_painting.width, 48);
  ASSERT_EQ(d0.shot_painting.height, 32);
  // Unpainted: half the sun everywhere, and so is its pull-back (the unseen texels get the mean).
  for (float v : d0.shot_painting.pixels) ASSERT_NEAR(v, 0.5f, 1e-4f);  // (16-bit, as painting.png holds it)
  for (float v : d0.guide.pixels) ASSERT_NEAR(v, 0.5f, 1e-4f);

  // A white stroke across the picture: the painting is white under it, the guide brighter.
  s.replay(json::parse(R"([{"do": "shot_stroke", "points": [[0, 16], [47, 16]], "size": 12, "softness": 0, "value": 1}])"));
  Document d1;
  s.snapshot(d1);
  EXPECT_FLOAT_EQ(d1.shot_painting.at(24, 16), 1.0f);
  EXPECT_NEAR(d1.shot_painting.at(24, 0), 0.5f, 1e-4f);
  EXPECT_GT(*std::max_element(d1.guide.pixels.begin(), d1.guide.pixels.end()), 0.9f);
  EXPECT_GT(mean(d1.guide), mean(d0.guide) + 0.01);
  EXPECT_TRUE(d1.can_undo);

  // Fill black: every seen texel's Ḡ is 0, and the unseen ones get the (weighted) mean: 0.
  s.replay(json::parse(R"([{"do": "shot_fill", "value": 0}])"));
  Document d2;
  s.snapshot(d2);
  for (float v : d2.shot_painting.pixels) ASSERT_EQ(v, 0.0f);
  for (float v : d2.guide.pixels) ASSERT_EQ(v, 0.0f);

  // Undo twice: back to the unpainted shot and its guide, exactly; redo: the stroke again.
  s.replay(json::parse(R"([{"do": "undo"}, {"do": "undo"}])"));
  Document d3;
  s.snapshot(d3);
  EXPECT_EQ(d3.shot_painting.pixels, d0.shot_painting.pixels);
  EXPECT_EQ(d3.guide.pixels, d0.guide.pixels);
  s.replay(json::parse(R"([{"do": "redo"}])"));
  Document d4;
  s.snapshot(d4);
  EXPECT_EQ(d4.shot_painting.pixels, d1.shot_painting.pixels);
  EXPECT_EQ(d4.guide.pixels, d1.guide.pixels);

  // Clear: unpainted again (one more undo step).
  s.replay(json::parse(R"([{"do": "shot_clear"}])"));
  Document d5;
  s.snapshot(d5);
  EXPECT_EQ(d5.shot_painting.pixels, d0.shot_painting.pixels);
  EXPECT_EQ(d5.guide.pixels, d0.guide.pixels);
}

TEST(StudioShot, ActionsNeedAnOpenShotAndRefuseBadParameters) {
  test::TempDir dir;
  Studio s(shot_project(dir, "p"), test::context(1), Studio::Mode::Replay);
  EXPECT_NE(test::error_of([&] { s.replay(json::parse(R"([{"do": "shot_fill", "value": 1}])")); }).find("shot_open first"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { s.replay(json::parse(R"([{"do": "shot_open", "camera": "nope"}])")); }).find("nope"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { s.replay(json::parse(R"([{"do": "shot_open", "size": [0, 3]}])")); }).find("size"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { s.replay(json::parse(R"([{"do": "shot_open", "zoom": 2}])")); }).find("unknown key"),
            std::string::npos);
  s.replay(kOpen);
  // A guide of another size: the shot must be opened again.
  EXPECT_NE(test::error_of([&] {
              s.replay(json::parse(R"([{"do": "new", "width": 16, "height": 16}, {"do": "shot_clear"}])"));
            }).find("shot_open again"),
            std::string::npos);
}

// The log of a session (paint, render, optimise a little, save) replays into the same files.
TEST(StudioShot, AReplayWritesTheSameFiles) {
  const json log = json::parse(R"([
    {"do": "new", "width": 32, "height": 32, "value": 0.5},
    {"do": "shot_open", "scene": "scene.toml", "camera": "main"},
    {"do": "shot_render"},
    {"do": "shot_stroke", "points": [[4, 4], [40, 28]], "size": 10, "softness": 0.5, "value": 1},
    {"do": "shot_stroke", "points": [[40, 4]], "size": 14, "softness": 0.2, "value": 0},
    {"do": "start", "fresh": true, "iterations": 5},
    {"do": "wait"},
    {"do": "save"}
  ])");
  test::TempDir dir;
  std::vector<std::string> projects;
  for (const char* name : {"a", "b"}) {
    projects.push_back(shot_project(dir, name));
    Studio s(projects.back(), test::context(name[0] == 'a' ? 1 : 2), Studio::Mode::Replay);
    s.replay(log);
  }
  for (const char* f : {"guide.png", "pattern.json", "shot/painting.png", "shot/weight.exr", "shot/view.json",
                        "shot/shot.json", "shot/render.exr", "actions.json"}) {
    const std::string a = test::read_file(projects[0] + "/" + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, test::read_file(projects[1] + "/" + f)) << f;
  }
  // A session that opens the project finds the shot as it was left.
  Studio again(projects[0], test::context(1), Studio::Mode::Replay);
  Document d;
  again.snapshot(d);
  EXPECT_TRUE(d.shot_open) << d.message;
  EXPECT_EQ(d.shot_painting.width, 48);
  EXPECT_FALSE(d.shot_base.empty());
  EXPECT_FLOAT_EQ(d.shot_painting.at(40, 4), 0.0f);
}

// The shot's guide fits with its weight n: the same guide loaded as an image (no weight)
// gives another pattern from the same seed and iterations.
TEST(StudioShot, TheShotFitsWithItsWeight) {
  test::TempDir dir;
  const std::string project = shot_project(dir, "p");
  Studio s(project, test::context(2), Studio::Mode::Replay);
  s.replay(json::parse(R"([
    {"do": "new", "width": 32, "height": 32, "value": 0.5},
    {"do": "shot_open", "scene": "scene.toml", "camera": "main"},
    {"do": "shot_fill", "value": 0},
    {"do": "shot_stroke", "points": [[10, 20], [40, 20]], "size": 10, "softness": 0, "value": 1},
    {"do": "start", "fresh": true, "iterations": 8}, {"do": "wait"},
    {"do": "export", "what": "pattern", "path": "out/weighted.json"},
    {"do": "save"},
    {"do": "load_guide", "path": "guide.png"},
    {"do": "start", "fresh": true, "iterations": 8}, {"do": "wait"},
    {"do": "export", "what": "pattern", "path": "out/plain.json"}
  ])"));
  Document d;
  s.snapshot(d);
  const json weighted = json::parse(test::read_file(project + "/out/weighted.json"));
  const json plain = json::parse(test::read_file(project + "/out/plain.json"));
  EXPECT_EQ(weighted.at("guide"), plain.at("guide"));  // the same guide (its hash) ...
  EXPECT_NE(weighted.at("instances"), plain.at("instances"));  // ... fitted another way
}

// The lit shot the app draws (studio::relight: the shader's arithmetic) is the ray-traced
// render through the same mask: at 1 spp the render's sun is sun_unmasked × mask(gobo_uv)
// (bilinear, as the renderer reads it) except within half a texel of the plane's edge.
TEST(StudioShot, TheLitShotIsTheRenderThroughTheMask) {
  test::TempDir dir;
  const std::string project = shot_project(dir, "p");
  studio::ShotSetup setup;
  setup.scene = "scene.toml";
  studio::ShotScene shot(project, setup, 32, 32, test::context(2));
  const studio::ShotPicture picture = shot.picture();
  // A random mask, smooth enough that bilinear reads are well defined.
  Image mask(32, 32, 1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& v : mask.pixels) v = u(rng);
  const Image lit = studio::relight(picture, mask);

  const render::Scene scene = render::load_scene(project + "/scene.toml");
  render::Renderer renderer(scene, test::context(2));
  const render::LightMask light(mask, shot.view_file("x.png").frame, scene.sun.gobo, "test");
  render::RenderOptions ro;
  ro.width = 48;
  ro.height = 32;
  ro.spp = 1;
  ro.seed = scene.render.seed;
  ro.aovs = render::kAovsBeauty;
  const Image beauty = renderer.render(render::camera_view(scene.camera(""), 48, 32), ro, &light);
  double err = 0, lit_pixels = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 48; ++x)
      for (int c = 0; c < 3; ++c) {
        err += std::abs(double(lit.at(x, y, c)) - double(beauty.at(x, y, c)));
        lit_pixels += picture.gobo_uv.at(x, y, 2) > 0 ? 1 : 0;
      }
  EXPECT_GT(lit_pixels, 48 * 32 * 3 * 0.3);  // the ground and the box are in the sun
  EXPECT_LT(err / (48 * 32 * 3), 1e-4);
  // With no light through the mask the shot is its base; with all of it, the beauty.
  const Image dark = studio::relight(picture, Image(32, 32, 1, 0.0f));
  EXPECT_EQ(dark.pixels, picture.base.pixels);
}


// A pattern fitted to the shot records the plane it was fitted on (PATTERN.json "view", as
// `chiaro pattern --shot` does), so `chiaro render --pattern` and Python light that plane:
// here framed on the camera (the scene gives none), not the scene's default plane.
TEST(StudioShot, AShotFitRecordsItsPlaneForTheOtherHosts) {
  test::TempDir dir;
  const std::string project = dir.file("p");
  fs::create_directories(project);
  test::write_file(project + "/scene.toml", test::scene_toml("", true, 48, 32));
  Studio s(project, test::context(2), Studio::Mode::Replay);
  s.replay(json::parse(R"([
    {"do": "new", "width": 32, "height": 32, "value": 0.5},
    {"do": "shot_open", "scene": "scene.toml", "camera": "main"},
    {"do": "shot_stroke", "points": [[10, 20], [40, 20]], "size": 10, "softness": 0, "value": 1},
    {"do": "start", "fresh": true, "iterations": 3}, {"do": "wait"},
    {"do": "export", "what": "pattern", "path": "out/shot.json"},
    {"do": "load_guide", "path": "guide.png"},
    {"do": "start", "fresh": true, "iterations": 3}, {"do": "wait"},
    {"do": "export", "what": "pattern", "path": "out/plain.json"}
  ])"));
  const render::Scene scene = render::load_scene(project + "/scene.toml");
  const Pattern fitted = load_pattern(project + "/out/shot.json");
  ASSERT_FALSE(fitted.view.is_null());
  const render::PatternPlane plane = render::pattern_plane(fitted, scene, "shot.json");
  const render::LightViewFile view = render::load_light_view(project + "/shot/view.json");
  ASSERT_TRUE(plane.recorded.has_value());
  EXPECT_EQ(plane.recorded->centre.x, view.frame.centre.x);
  EXPECT_EQ(plane.recorded->centre.z, view.frame.centre.z);
  EXPECT_EQ(plane.recorded->width, view.frame.width);
  EXPECT_EQ(plane.recorded->height, view.frame.height);
  EXPECT_TRUE(plane.warning.empty());
  // A guide loaded as an image is no shot fit: no plane recorded, the scene's is used.
  EXPECT_TRUE(load_pattern(project + "/out/plain.json").view.is_null());
}

}  // namespace
}  // namespace chiaro
