// The studio's material workspace (src/studio/src/material_workspace.cpp, issue 14): its
// actions replayed through a Studio, and that what it writes equals the CLI's `paint` and
// `shade` of the same files; undo is exact; a dab changes only samples around the surface
// point a ray cast finds under its pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/studio/studio.h"
#include "helpers.h"

namespace chiaro::studio {
namespace {

using nlohmann::json;
using test::TempDir;
namespace fs = std::filesystem;

const std::string kFigure = std::string(CHIARO_SOURCE_DIR) + "/examples/studio/figure.toml";

json open_action() { return {{"do", "mat_open"}, {"scene", kFigure}}; }

json stroke(std::vector<Vec2> path, int w = 160, int h = 120) {
  json p = json::array();
  for (const auto& q : path) p.push_back({q[0], q[1]});
  return {{"do", "mat_stroke"}, {"size", {w, h}}, {"path", p}};
}

// Orbit, each brush (world and screen radius), a curve edit between strokes (a new stroke
// segment), more strokes, save and export.
json painting_session() {
  return json::array({
      open_action(),
      {{"do", "mat_orbit"}, {"yaw", 25.0}, {"pitch", 5.0}},
      {{"do", "mat_zoom"}, {"factor", 0.8}},
      {{"do", "mat_brush"}, {"mode", "increase"}, {"radius", 0.25}, {"amount", 0.4}, {"alpha", 0.8}},
      stroke({{70, 50}, {80, 55}, {90, 60}}),
      {{"do", "mat_orbit"}, {"yaw", -50.0}},
      {{"do", "mat_brush"}, {"mode", "decrease"}, {"units", "screen"}, {"radius", 12}},
      stroke({{80, 70}, {85, 72}}),
      {{"do", "mat_curve"}, {"op", "move"}, {"index", 2}, {"x", 0.45}, {"y", 0.6}},
      {{"do", "mat_brush"}, {"mode", "restore"}, {"units", "world"}, {"radius", 0.3}, {"alpha", 1.0}},
      stroke({{80, 60}}),
      {{"do", "mat_look"}, {"camera", "main"}},
      {{"do", "mat_brush"}, {"mode", "increase"}},
      stroke({{80, 55}, {82, 60}}),
      {{"do", "mat_save_brightness"}},
      {{"do", "mat_export_strokes"}},
  });
}

std::unique_ptr<Studio> replayed(const std::string& dir, const json& actions) {
  auto s = std::make_unique<Studio>(dir, test::context(2), Studio::Mode::Replay);
  s->replay(actions);
  return s;
}

TEST(StudioMaterial, ReplayedBrightnessEqualsPaintOfTheExportedStrokes) {
  TempDir dir;
  const std::string proj = dir.file("p");
  auto s = replayed(proj, painting_session());
  MaterialDocument d;
  ASSERT_TRUE(s->material_snapshot(d));
  ASSERT_TRUE(d.open);
  EXPECT_EQ(d.object, "figure");
  ASSERT_TRUE(d.edited);
  EXPECT_EQ(d.strokes, 2u);  // the curve edit started a new segment
  const std::string saved = proj + "/brightness/figure.cbrt";
  ASSERT_TRUE(fs::exists(saved));
  const std::string out = dir.file("replayed.cbrt");
  const test::RunResult r = test::run_chiaro({"paint", proj + "/scene.toml", "--strokes", proj + "/out/strokes.json",
                                              "--brightness", proj + "/out/strokes_base.cbrt", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(out), test::read_file(saved));
  // The log replays to the same files.
  const std::string again = dir.file("q");
  replayed(again, json::parse(test::read_file(proj + "/actions.json")));
  EXPECT_EQ(test::read_file(again + "/brightness/figure.cbrt"), test::read_file(saved));
}

TEST(StudioMaterial, ExportFromTheDefaultBrightnessReplaysToo) {
  TempDir dir;
  const std::string proj = dir.file("p");
  json a = json::array({open_action(),
                        {{"do", "mat_brush"}, {"mode", "decrease"}, {"radius", 0.4}, {"amount", 0.5}},
                        stroke({{80, 60}, {75, 62}}),
                        {{"do", "mat_save_brightness"}},
                        {{"do", "mat_export_strokes"}}});
  replayed(proj, a);
  const std::string out = dir.file("x.cbrt");
  const test::RunResult r = test::run_chiaro({"paint", proj + "/scene.toml", "--strokes", proj + "/out/strokes.json",
                                              "--brightness", proj + "/out/strokes_base.cbrt", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(out), test::read_file(proj + "/brightness/figure.cbrt"));
}

TEST(StudioMaterial, ANonDefaultFalloffIsExportedAndReplaysToTheSameBytes) {
  TempDir dir;
  const std::string proj = dir.file("p");
  json a = json::array({open_action(),
                        {{"do", "mat_brush"}, {"mode", "increase"}, {"radius", 0.4}, {"amount", 0.5}, {"falloff", "constant"}},
                        stroke({{80, 60}, {75, 62}}),
                        {{"do", "mat_brush"}, {"mode", "decrease"}, {"falloff", "linear"}},
                        stroke({{70, 55}}),
                        {{"do", "mat_save_brightness"}},
                        {{"do", "mat_export_strokes"}}});
  auto s = replayed(proj, a);
  MaterialDocument d;
  ASSERT_TRUE(s->material_snapshot(d));
  EXPECT_EQ(d.brush.falloff, BrushFalloff::Linear);
  const json strokes = json::parse(test::read_file(proj + "/out/strokes.json"));
  ASSERT_EQ(strokes["strokes"].size(), 2u);
  EXPECT_EQ(strokes["strokes"][0]["falloff"], "constant");
  EXPECT_EQ(strokes["strokes"][1]["falloff"], "linear");
  const std::string out = dir.file("x.cbrt");
  const test::RunResult r = test::run_chiaro({"paint", proj + "/scene.toml", "--strokes", proj + "/out/strokes.json",
                                              "--brightness", proj + "/out/strokes_base.cbrt", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(out), test::read_file(proj + "/brightness/figure.cbrt"));
  // The same strokes with the default falloff paint other values (the falloff reached the dabs).
  std::string text = test::read_file(proj + "/out/strokes.json");
  for (const char* f : {",\n   \"falloff\": \"constant\"", ",\n   \"falloff\": \"linear\""}) {
    const std::size_t at = text.find(f);
    ASSERT_NE(at, std::string::npos) << text;
    text.erase(at, std::string(f).size());
  }
  test::write_file(dir.file("smooth.json"), text);
  const test::RunResult r2 = test::run_chiaro({"paint", proj + "/scene.toml", "--strokes", dir.file("smooth.json"),
                                               "--brightness", proj + "/out/strokes_base.cbrt", "-o", dir.file("y.cbrt"), "-q"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_NE(test::read_file(dir.file("y.cbrt")), test::read_file(out));
  // A bad falloff is refused naming its key, and changes nothing.
  EXPECT_THROW(s->submit({{"do", "mat_brush"}, {"falloff", "soft"}}), Error);
}

TEST(StudioMaterial, AProjectWithSeveralInterpolativeObjectsReopensOnThePaintedOne) {
  TempDir dir;
  std::string text = test::read_file(kFigure);
  text += "\n[[object]]\nname = \"ball\"\nprimitive = \"sphere\"\ntranslate = [1.5, 0.5, 0]\n"
          "material = { type = \"interpolative\", curve = \"linear\" }\n";
  test::write_file(dir.file("two.toml"), text);
  const std::string proj = dir.file("p");
  for (const std::string object : {"ball", "figure"}) {
    {
      Studio s(proj, test::context(2), Studio::Mode::Replay);
      s.submit({{"do", "mat_open"}, {"scene", dir.file("two.toml")}, {"object", object}});
      s.submit({{"do", "mat_brush"}, {"mode", "increase"}, {"radius", 2.0}, {"amount", 0.5}});
      s.submit(stroke({{80, 60}}));
      s.submit({{"do", "mat_save_brightness"}});
    }
    // A studio session opening the project again: the same object, its saved brightness, no message.
    Studio again(proj, test::context(2), Studio::Mode::Replay);
    Document doc;
    again.snapshot(doc);
    EXPECT_EQ(doc.message, "") << object;
    MaterialDocument d;
    ASSERT_TRUE(again.material_snapshot(d));
    ASSERT_TRUE(d.open) << object;
    EXPECT_EQ(d.object, object);
  }
  // A damaged record: the project opens without the material workspace, the message names it.
  for (const char* bad : {"{\"format\": \"x\", \"object\": \"ball\"}", "{\"format\": \"chiaro-studio-material\", \"object\": 3}",
                          "{\"format\": \"chiaro-studio-material\", \"object\": \"cube\"}"}) {
    test::write_file(proj + "/material.json", bad);
    Studio s(proj, test::context(2), Studio::Mode::Replay);
    Document doc;
    s.snapshot(doc);
    EXPECT_NE(doc.message.find(proj + "/material.json: "), std::string::npos) << doc.message;
  }
  // A project from before the painted object was recorded opens on the first of them.
  fs::remove(proj + "/material.json");
  Studio old(proj, test::context(2), Studio::Mode::Replay);
  MaterialDocument d;
  ASSERT_TRUE(old.material_snapshot(d));
  ASSERT_TRUE(d.open);
  EXPECT_EQ(d.object, "figure");
}

TEST(StudioMaterial, SavedRenderingEqualsShadeOfTheSameFiles) {
  TempDir dir;
  const std::string proj = dir.file("p");
  json a = painting_session();
  a.push_back({{"do", "mat_look"}, {"camera", ""}});
  a.push_back({{"do", "mat_orbit"}, {"yaw", 10.0}, {"pitch", 12.5}});
  a.push_back({{"do", "mat_render"}, {"name", "shot"}, {"size", {96, 64}}});
  auto s = replayed(proj, a);
  const std::string png = proj + "/out/shot.png";
  ASSERT_TRUE(fs::exists(png));
  const std::string out = dir.file("shade.png");
  const test::RunResult r =
      test::run_chiaro({"shade", proj + "/scene.toml", "--camera", "shot", "--size", "96x64", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(out), test::read_file(png));
  // With the HSV step, as shade's --hsv-adjust.
  s->submit({{"do", "mat_render"}, {"name", "studio_hsv"}, {"size", {96, 64}}, {"hsv", {0.2, 50}}});
  const std::string out2 = dir.file("shade_hsv.png");
  const test::RunResult r2 = test::run_chiaro({"shade", proj + "/scene.toml", "--camera", "studio_hsv", "--size",
                                               "96x64", "--hsv-adjust", "0.2,50", "-o", out2, "-q"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(test::read_file(out2), test::read_file(proj + "/out/studio_hsv.png"));
  EXPECT_NE(test::read_file(out2), test::read_file(png));
  // The input scene is never written.
  EXPECT_EQ(test::read_file(kFigure).find("shot"), std::string::npos);
}

TEST(StudioMaterial, SwappedTexturesRenderAsShadeReadsThem) {
  TempDir dir;
  const std::string proj = dir.file("p");
  Image tex(8, 8, 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int k = 0; k < 3; ++k) tex.pixels[(std::size_t(y) * 8 + std::size_t(x)) * 3 + std::size_t(k)] = float((x + y + k) % 3) / 2.0f;
  write_image(dir.file("stripes.png"), tex);
  json a = json::array({open_action(),
                        {{"do", "mat_brush"}, {"radius", 0.4}, {"amount", 0.5}},
                        stroke({{80, 60}}),
                        {{"do", "mat_texture"}, {"tone", "high"}, {"path", dir.file("stripes.png")}},
                        {{"do", "mat_texture"}, {"tone", "mid"}, {"path", dir.file("stripes.png")}},
                        {{"do", "mat_undo"}},  // mid has no texture again
                        {{"do", "mat_look"}, {"camera", "main"}},
                        {{"do", "mat_render"}, {"name", "tex"}, {"size", {96, 64}}}});
  replayed(proj, a);
  const std::string scene = test::read_file(proj + "/scene.toml");
  EXPECT_NE(scene.find("high_texture"), std::string::npos) << scene;
  EXPECT_EQ(scene.find("mid_texture"), std::string::npos) << scene;
  const std::string out = dir.file("shade.png");
  const test::RunResult r = test::run_chiaro({"shade", proj + "/scene.toml", "--camera", "tex", "--size", "96x64", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(out), test::read_file(proj + "/out/tex.png"));
  Studio s(dir.file("q"), test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  try {
    s.submit({{"do", "mat_texture"}, {"tone", "dim"}, {"path", dir.file("none.png")}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("none.png"), std::string::npos) << e.what();
  }
}

TEST(StudioMaterial, UndoRestoresTheExactBrightness) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  s.submit({{"do", "mat_brush"}, {"mode", "increase"}, {"radius", 0.3}, {"amount", 0.3}});
  s.submit(stroke({{80, 60}}));
  const std::vector<float> one = s.material().brightness();
  s.submit({{"do", "mat_brush"}, {"mode", "decrease"}});
  s.submit(stroke({{78, 58}, {84, 64}}));
  const std::vector<float> two = s.material().brightness();
  ASSERT_NE(one, two);
  s.submit({{"do", "mat_curve"}, {"op", "preset"}, {"preset", "cel"}});
  s.submit({{"do", "mat_colour"}, {"tone", "mid"}, {"value", "#336699"}});
  s.submit({{"do", "mat_undo"}});
  s.submit({{"do", "mat_undo"}});
  s.submit({{"do", "mat_undo"}});
  EXPECT_EQ(s.material().brightness(), one);  // bit for bit
  s.submit({{"do", "mat_redo"}});
  EXPECT_EQ(s.material().brightness(), two);
  s.submit({{"do", "mat_undo"}});
  s.submit({{"do", "mat_undo"}});
  EXPECT_EQ(s.material().brightness(), s.material().defaults());  // back to f_s
  MaterialDocument d;
  s.material_snapshot(d);
  EXPECT_FALSE(d.edited);
  EXPECT_FALSE(d.can_undo);
}

// Möller–Trumbore over every placed triangle: the nearest hit of a ray.
bool ray_cast(const render::Scene& scene, chiaro::Vec3 o, chiaro::Vec3 dir, chiaro::Vec3& hit, std::size_t& object) {
  float best = std::numeric_limits<float>::infinity();
  for (std::size_t oi = 0; oi < scene.objects.size(); ++oi) {
    const TriangleMesh& m = scene.objects[oi].mesh;
    for (const auto& t : m.triangles) {
      const chiaro::Vec3 a{m.vertices[t[0]][0], m.vertices[t[0]][1], m.vertices[t[0]][2]};
      const chiaro::Vec3 b{m.vertices[t[1]][0], m.vertices[t[1]][1], m.vertices[t[1]][2]};
      const chiaro::Vec3 c{m.vertices[t[2]][0], m.vertices[t[2]][1], m.vertices[t[2]][2]};
      const chiaro::Vec3 e1 = b - a, e2 = c - a, p = chiaro::cross(dir, e2);
      const double det = chiaro::dot(e1, p);
      if (std::abs(det) < 1e-12) continue;
      const chiaro::Vec3 s = o - a;
      const double u = chiaro::dot(s, p) / det;
      if (u < 0 || u > 1) continue;
      const chiaro::Vec3 q = chiaro::cross(s, e1);
      const double v = chiaro::dot(dir, q) / det;
      if (v < 0 || u + v > 1) continue;
      const double tt = chiaro::dot(e2, q) / det;
      if (tt > 1e-6 && tt < best) {
        best = float(tt);
        hit = o + dir * float(tt);
        object = oi;
      }
    }
  }
  return std::isfinite(best);
}

TEST(StudioMaterial, ADabChangesOnlySamplesWithinItsRadiusOfTheSurfacePointUnderItsPixel) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  s.submit({{"do", "mat_orbit"}, {"yaw", 40.0}});
  const float radius = 0.2f;
  s.submit({{"do", "mat_brush"}, {"mode", "increase"}, {"radius", radius}, {"amount", 0.5}, {"alpha", 1.0}});
  const std::vector<float> before = s.material().brightness();
  const int w = 200, h = 150;
  const float px = 101.5f, py = 70.25f;
  s.submit(stroke({{px, py}}, w, h));
  const std::vector<float> after = s.material().brightness();
  // The ray of that pixel, cast independently of Embree.
  MaterialDocument d;
  s.material_snapshot(d);
  const render::View v = render::camera_view(d.camera, w, h);
  const float sx = (2.0f * px / w - 1.0f) * v.half_height * v.aspect, sy = (1.0f - 2.0f * py / h) * v.half_height;
  const chiaro::Vec3 dirn = chiaro::normalize(v.forward + v.right * sx + v.up * sy);
  chiaro::Vec3 c;
  std::size_t obj = 0;
  const render::Scene& scene = *s.material().scene();
  ASSERT_TRUE(ray_cast(scene, v.position, dirn, c, obj));
  ASSERT_EQ(scene.objects[obj].name, "figure");
  const auto pick = s.material().pick(px, py, w, h);
  ASSERT_TRUE(pick.hit);
  EXPECT_LT(chiaro::length(pick.position - c), 1e-3f);
  const auto& pos = scene.objects[obj].material.interpolative->samples.positions();
  std::size_t changed = 0, inner = 0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    const float dist = chiaro::length(chiaro::Vec3{pos[i][0], pos[i][1], pos[i][2]} - c);
    if (after[i] != before[i]) {
      ++changed;
      EXPECT_LT(dist, radius * 1.001f + 1e-3f) << "sample " << i;
    } else if (dist < 0.5f * radius && before[i] < 1.0f) {
      ++inner;  // within half the radius and not already 1: it must have changed
    }
  }
  EXPECT_GT(changed, 10u);
  EXPECT_EQ(inner, 0u);
}

TEST(StudioMaterial, APlacedObjectKeepsItsBrightness) {
  TempDir dir;
  const std::string proj = dir.file("p");
  Studio s(proj, test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  s.submit({{"do", "mat_brush"}, {"mode", "increase"}, {"radius", 0.3}, {"amount", 0.4}});
  s.submit(stroke({{80, 60}, {84, 64}}));
  const std::vector<float> painted = s.material().brightness();
  const Vec3 before = s.material().scene()->objects[1].material.interpolative->samples.positions()[0];
  s.submit({{"do", "mat_place"}, {"translate", {0.5, 0.0, -0.25}}, {"rotate", {0.0, 75.0, 0.0}}});
  EXPECT_EQ(s.material().brightness(), painted);  // the same values on the moved samples
  const Vec3 after = s.material().scene()->objects[1].material.interpolative->samples.positions()[0];
  EXPECT_NE(before[0], after[0]);
  MaterialDocument d;
  s.material_snapshot(d);
  EXPECT_EQ(d.strokes, 0u);  // a new stroke segment from the placed brightness
  s.submit({{"do", "mat_brush"}, {"mode", "decrease"}});
  s.submit(stroke({{80, 60}}));
  s.submit({{"do", "mat_save_brightness"}});
  s.submit({{"do", "mat_export_strokes"}});
  // The scene file places the object anew; the CLI reads the brightness on it and replays.
  const std::string out = dir.file("x.cbrt");
  const test::RunResult r = test::run_chiaro({"paint", proj + "/scene.toml", "--strokes", proj + "/out/strokes.json",
                                              "--brightness", proj + "/out/strokes_base.cbrt", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(out), test::read_file(proj + "/brightness/figure.cbrt"));
  EXPECT_THROW(s.submit({{"do", "mat_place"}, {"scale", 0.0}}), Error);
}

TEST(StudioMaterial, TheCurveStaysMonotone) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  s.submit({{"do", "mat_curve"}, {"op", "preset"}, {"preset", "linear"}});
  s.submit({{"do", "mat_curve"}, {"op", "add"}, {"x", 0.5}, {"y", 0.2}});
  s.submit({{"do", "mat_curve"}, {"op", "move"}, {"index", 1}, {"x", 2.0 / 2.0}, {"y", 1.0}});
  MaterialDocument d;
  s.material_snapshot(d);
  ASSERT_EQ(d.curve.size(), 3u);
  EXPECT_LT(d.curve[1].x, 1.0f);  // kept left of the last point
  EXPECT_LE(d.curve[1].y, 1.0f);
  s.submit({{"do", "mat_curve"}, {"op", "remove"}, {"index", 1}});
  EXPECT_THROW(s.submit({{"do", "mat_curve"}, {"op", "remove"}, {"index", 0}}), Error);  // two points at least
  EXPECT_THROW(s.submit({{"do", "mat_curve"}, {"op", "twist"}}), Error);
}

TEST(StudioMaterial, BadActionsNameTheirKeyAndChangeNothing) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  try {
    s.submit(stroke({{1, 1}}));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mat_open first"), std::string::npos) << e.what();
  }
  try {
    s.submit({{"do", "mat_open"}, {"scene", dir.file("missing.toml")}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.toml"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.file("p/scene.toml")));
  s.submit(open_action());
  try {
    s.submit({{"do", "mat_brush"}, {"amount", 2.0}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mat_brush.amount"), std::string::npos) << e.what();
  }
  try {
    s.submit({{"do", "mat_stroke"}, {"size", {10, 10}}, {"path", {{1, 1}}}, {"colour", 1}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mat_stroke.colour: unknown key"), std::string::npos) << e.what();
  }
  s.submit({{"do", "mat_look"}, {"camera", "main"}});
  EXPECT_THROW(s.submit({{"do", "mat_orbit"}, {"yaw", 10.0}}), Error);  // locked composition camera
  EXPECT_THROW(s.submit({{"do", "mat_look"}, {"camera", "nope"}}), Error);
  EXPECT_THROW(s.submit({{"do", "mat_render"}, {"name", "main"}}), Error);  // a camera of the scene
  EXPECT_THROW(s.submit({{"do", "mat_render"}, {"name", "x"}, {"path", "out/x.jpg"}}), Error);
}

}  // namespace
}  // namespace chiaro::studio
