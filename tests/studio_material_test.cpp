// The studio's material workspace (src/studio/src/material_workspace.cpp): its
// actions replayed through a Studio, and that what it writes equals the CLI's `paint` and
// `shade` of the same files; undo is exact; a dab changes only samples around the surface
// point a ray cast finds under its pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/render/scene.h"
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

// An 8x8 RGB image of stripes (k selects the phase, so two calls give different images).
void write_stripes(const std::string& path, int k0 = 0) {
  Image tex(8, 8, 3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int k = 0; k < 3; ++k)
        tex.pixels[(std::size_t(y) * 8 + std::size_t(x)) * 3 + std::size_t(k)] = float((x + y + k + k0) % 3) / 2.0f;
  write_image(path, tex);
}

// The error `action` throws (its message), or "" when it does not throw.
std::string error_of(Studio& s, const json& action) {
  return test::error_of([&] { s.submit(action); });
}

// A document's material state, for "nothing changed" checks.
struct MaterialState {
  std::array<Rgb, 3> colours;
  std::array<std::string, 3> paths;
  std::array<const Image*, 3> textures;
  HsvStep hsv;
  std::vector<float> brightness;
  bool operator==(const MaterialState&) const = default;
};
MaterialState state_of(Studio& s) {
  MaterialDocument d;
  s.material_snapshot(d);
  MaterialState m{d.colours, d.texture_paths, {}, d.hsv, s.material().brightness()};
  for (std::size_t t = 0; t < 3; ++t) m.textures[t] = d.textures[t].get();
  return m;
}

bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

TEST(StudioMaterial, TheGeometryCarriesTheMeshesUVs) {
  TempDir dir;
  // A tetrahedron without texture coordinates next to the figure (which has them).
  test::write_file(dir.file("tet.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  std::string text = test::read_file(kFigure);
  text += "\n[[object]]\nname = \"tet\"\nmesh = \"" + dir.file("tet.obj") + "\"\ntranslate = [2, 0, 0]\n";
  test::write_file(dir.file("scene.toml"), text);
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  s.submit({{"do", "mat_open"}, {"scene", dir.file("scene.toml")}});
  MaterialDocument d;
  ASSERT_TRUE(s.material_snapshot(d));
  ASSERT_TRUE(d.geometry);
  const render::Scene& scene = *s.material().scene();
  ASSERT_EQ(d.geometry->objects.size(), scene.objects.size());
  bool saw_tet = false, saw_figure = false;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const TriangleMesh& m = scene.objects[i].mesh;
    const MaterialGeometry::Object& g = d.geometry->objects[i];
    ASSERT_EQ(g.name, scene.objects[i].name);
    if (!m.has_uvs()) {
      EXPECT_TRUE(g.uvs.empty()) << g.name;
      saw_tet = saw_tet || g.name == "tet";
      continue;
    }
    saw_figure = saw_figure || g.name == "figure";
    ASSERT_EQ(g.uvs.size(), 2 * m.vertices.size()) << g.name;
    ASSERT_EQ(g.positions.size(), 3 * m.vertices.size()) << g.name;
    for (std::size_t v = 0; v < m.uvs.size(); ++v) {
      ASSERT_EQ(g.uvs[2 * v], m.uvs[v].x) << g.name << " vertex " << v;
      ASSERT_EQ(g.uvs[2 * v + 1], m.uvs[v].y) << g.name << " vertex " << v;
    }
  }
  EXPECT_TRUE(saw_tet);
  EXPECT_TRUE(saw_figure);
}

TEST(StudioMaterial, SnapshotsShareTheTexturesAndGetNewOnesOnlyWhenATextureChanges) {
  TempDir dir;
  write_stripes(dir.file("stripes.png"));
  write_stripes(dir.file("other.png"), 1);
  const std::string proj = dir.file("p");
  Studio s(proj, test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  MaterialDocument d0;
  ASSERT_TRUE(s.material_snapshot(d0));
  for (std::size_t t = 0; t < 3; ++t) {
    EXPECT_EQ(d0.texture_paths[t], "");
    EXPECT_FALSE(d0.textures[t]);
  }
  EXPECT_FALSE(s.material_snapshot(d0));  // nothing changed: no copy

  s.submit({{"do", "mat_texture"}, {"tone", "high"}, {"path", dir.file("stripes.png")}});
  MaterialDocument d1 = d0;
  ASSERT_TRUE(s.material_snapshot(d1));
  EXPECT_NE(d1.version, d0.version);
  EXPECT_EQ(fs::path(d1.texture_paths[2]), fs::path(dir.file("stripes.png")));
  ASSERT_TRUE(d1.textures[2]);
  EXPECT_FALSE(d1.textures[0]);
  EXPECT_FALSE(d1.textures[1]);
  // The image as the scene reader stores it: RGB, the file's 8-bit values (0.5 is stored as 128).
  const Image& img = *d1.textures[2];
  ASSERT_EQ(img.width, 8);
  ASSERT_EQ(img.height, 8);
  ASSERT_EQ(img.channels, 3);
  EXPECT_EQ(img.at(1, 0, 0), 128.0f / 255.0f);  // (1 + 0 + 0) % 3 / 2
  EXPECT_EQ(img.at(1, 0, 1), 1.0f);  // (1 + 0 + 1) % 3 / 2
  EXPECT_EQ(img.at(2, 3, 2), 128.0f / 255.0f);  // (2 + 3 + 2) % 3 / 2
  EXPECT_EQ(img.pixels, s.material().scene()->objects[1].material.interpolative->textures[2].pixels);
  // A second snapshot of the same state shares the image (a new Document, the same pointer).
  MaterialDocument again;
  ASSERT_TRUE(s.material_snapshot(again));
  EXPECT_EQ(again.textures[2].get(), d1.textures[2].get());

  // Other changes keep the pointer and bump the version.
  const Image* high = d1.textures[2].get();
  s.submit({{"do", "mat_colour"}, {"tone", "mid"}, {"value", "#336699"}});
  s.submit({{"do", "mat_brush"}, {"radius", 0.4}, {"amount", 0.5}});
  s.submit(stroke({{80, 60}}));
  s.submit({{"do", "mat_hsv"}, {"enabled", true}});
  MaterialDocument d2 = d1;
  ASSERT_TRUE(s.material_snapshot(d2));
  EXPECT_GT(d2.version, d1.version);
  EXPECT_EQ(d2.textures[2].get(), high);

  // Another tone's texture: a new image there, the same one here.
  s.submit({{"do", "mat_texture"}, {"tone", "dim"}, {"path", dir.file("other.png")}});
  MaterialDocument d3 = d2;
  ASSERT_TRUE(s.material_snapshot(d3));
  ASSERT_TRUE(d3.textures[0]);
  EXPECT_EQ(d3.textures[2].get(), high);
  EXPECT_NE(d3.textures[0]->pixels, d3.textures[2]->pixels);

  // "" clears the tone's texture; scene.toml then names none for it.
  s.submit({{"do", "mat_texture"}, {"tone", "high"}, {"path", ""}});
  MaterialDocument d4 = d3;
  ASSERT_TRUE(s.material_snapshot(d4));
  EXPECT_EQ(d4.texture_paths[2], "");
  EXPECT_FALSE(d4.textures[2]);
  EXPECT_EQ(d4.textures[0].get(), d3.textures[0].get());
  EXPECT_TRUE(s.material().scene()->objects[1].material.interpolative->textures[2].empty());
  s.submit({{"do", "mat_save_brightness"}});  // writes scene.toml
  {
    const std::string scene = test::read_file(proj + "/scene.toml");
    EXPECT_EQ(scene.find("high_texture"), std::string::npos) << scene;
    EXPECT_NE(scene.find("dim_texture"), std::string::npos) << scene;
    const render::Scene loaded = render::load_scene(proj + "/scene.toml");
    EXPECT_EQ(loaded.objects[1].material.interpolative->texture_paths[2], "");
  }

  // Undo brings back the very image published before (shared, not a copy); redo clears it.
  s.submit({{"do", "mat_undo"}});
  MaterialDocument d5 = d4;
  ASSERT_TRUE(s.material_snapshot(d5));
  EXPECT_EQ(d5.textures[2].get(), high);
  EXPECT_EQ(d5.texture_paths[2], d3.texture_paths[2]);
  EXPECT_EQ(s.material().scene()->objects[1].material.interpolative->textures[2].pixels, high->pixels);
  s.submit({{"do", "mat_redo"}});
  MaterialDocument d6 = d5;
  ASSERT_TRUE(s.material_snapshot(d6));
  EXPECT_FALSE(d6.textures[2]);
  EXPECT_EQ(d6.textures[0].get(), d3.textures[0].get());
  // The snapshot taken earlier still holds its image, unchanged.
  ASSERT_TRUE(d1.textures[2]);
  EXPECT_EQ(d1.textures[2]->at(1, 0, 1), 1.0f);

  // A project opened again publishes the textures its scene.toml names (dim, as saved).
  Studio reopened(proj, test::context(2), Studio::Mode::Replay);
  MaterialDocument r;
  ASSERT_TRUE(reopened.material_snapshot(r));
  ASSERT_TRUE(r.open);
  ASSERT_TRUE(r.textures[0]);
  EXPECT_FALSE(r.textures[1]);
  EXPECT_FALSE(r.textures[2]);
  EXPECT_TRUE(fs::equivalent(r.texture_paths[0], dir.file("other.png"))) << r.texture_paths[0];
  EXPECT_EQ(r.textures[0]->pixels, d3.textures[0]->pixels);
  MaterialDocument r2;
  ASSERT_TRUE(reopened.material_snapshot(r2));
  EXPECT_EQ(r2.textures[0].get(), r.textures[0].get());
}

TEST(StudioMaterial, SwapExchangesTheTonesColoursAndTexturesAndKeepsTheBrightness) {
  TempDir dir;
  write_stripes(dir.file("stripes.png"));
  const std::string proj = dir.file("p");
  Studio s(proj, test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  s.submit({{"do", "mat_brush"}, {"radius", 0.4}, {"amount", 0.5}});
  s.submit(stroke({{80, 60}, {76, 58}}));
  s.submit({{"do", "mat_colour"}, {"tone", "dim"}, {"value", {0.25, 0.5, 0.75}}});
  s.submit({{"do", "mat_texture"}, {"tone", "high"}, {"path", dir.file("stripes.png")}});
  const MaterialState before = state_of(s);
  ASSERT_NE(before.colours[0], before.colours[2]);
  ASSERT_TRUE(before.textures[2]);
  MaterialDocument d0;
  s.material_snapshot(d0);
  ASSERT_TRUE(d0.edited);
  const std::vector<float> edited = *d0.edited;

  s.submit({{"do", "mat_swap"}, {"a", "dim"}, {"b", "high"}});
  MaterialDocument d1 = d0;
  ASSERT_TRUE(s.material_snapshot(d1));
  EXPECT_NE(d1.version, d0.version);
  EXPECT_EQ(d1.colours[0], before.colours[2]);
  EXPECT_EQ(d1.colours[2], before.colours[0]);
  EXPECT_EQ(d1.colours[1], before.colours[1]);
  EXPECT_EQ(d1.texture_paths[0], before.paths[2]);
  EXPECT_EQ(d1.texture_paths[2], "");
  EXPECT_EQ(d1.textures[0].get(), before.textures[2]);  // the same image, moved
  EXPECT_FALSE(d1.textures[2]);
  ASSERT_TRUE(d1.edited);
  EXPECT_TRUE(same_bytes(*d1.edited, edited));  // the edits untouched
  EXPECT_TRUE(same_bytes(s.material().brightness(), before.brightness));
  EXPECT_EQ(d1.strokes, d0.strokes);
  const InterpolativeMaterial& im = *s.material().scene()->objects[1].material.interpolative;
  EXPECT_EQ(im.textures[0].pixels, before.textures[2]->pixels);
  EXPECT_TRUE(im.textures[2].empty());

  // The scene.toml the workspace writes names the swapped colours and textures.
  s.submit({{"do", "mat_save_brightness"}});
  {
    const std::string text = test::read_file(proj + "/scene.toml");
    EXPECT_NE(text.find("dim_texture"), std::string::npos) << text;
    EXPECT_EQ(text.find("high_texture"), std::string::npos) << text;
    const render::Scene loaded = render::load_scene(proj + "/scene.toml");
    const InterpolativeMaterial& l = *loaded.objects[1].material.interpolative;
    EXPECT_EQ(fs::path(l.texture_paths[0]).lexically_normal(), fs::path(dir.file("stripes.png")).lexically_normal());
    EXPECT_EQ(l.texture_paths[2], "");
    EXPECT_EQ(l.textures[0].pixels, before.textures[2]->pixels);
    for (int k = 0; k < 3; ++k) {
      EXPECT_FLOAT_EQ(l.colours[0][std::size_t(k)], before.colours[2][std::size_t(k)]);
      EXPECT_FLOAT_EQ(l.colours[2][std::size_t(k)], before.colours[0][std::size_t(k)]);
    }
    EXPECT_FLOAT_EQ(l.colours[2][0], 0.25f);
  }

  // Swapping back (the tones the other way round) is the identity.
  s.submit({{"do", "mat_swap"}, {"a", "high"}, {"b", "dim"}});
  EXPECT_EQ(state_of(s), before);
  MaterialState swapped = before;
  std::swap(swapped.colours[1], swapped.colours[2]);
  std::swap(swapped.paths[1], swapped.paths[2]);
  std::swap(swapped.textures[1], swapped.textures[2]);
  s.submit({{"do", "mat_swap"}, {"a", "mid"}, {"b", "high"}});
  EXPECT_EQ(state_of(s), swapped);

  // Undo and redo, exactly.
  s.submit({{"do", "mat_undo"}});
  EXPECT_EQ(state_of(s), before);
  s.submit({{"do", "mat_undo"}});  // back to the first swap
  MaterialState first = before;
  std::swap(first.colours[0], first.colours[2]);
  std::swap(first.paths[0], first.paths[2]);
  std::swap(first.textures[0], first.textures[2]);
  EXPECT_EQ(state_of(s), first);
  s.submit({{"do", "mat_undo"}});
  EXPECT_EQ(state_of(s), before);
  s.submit({{"do", "mat_redo"}});
  EXPECT_EQ(state_of(s), first);

  // Bad swaps are refused naming their key, and change nothing.
  const MaterialState now = state_of(s);
  const std::vector<std::pair<json, std::string>> bad = {
      {{{"do", "mat_swap"}, {"a", "low"}, {"b", "dim"}}, "mat_swap.a = \"low\" is not dim, mid or high"},
      {{{"do", "mat_swap"}, {"a", "dim"}, {"b", "moderate"}}, "mat_swap.b = \"moderate\" is not dim, mid or high"},
      {{{"do", "mat_swap"}, {"a", "mid"}, {"b", "mid"}}, "mat_swap.b names the same tone as mat_swap.a"},
      {{{"do", "mat_swap"}, {"a", "mid"}}, "mat_swap.b is required"},
      {{{"do", "mat_swap"}, {"b", "mid"}}, "mat_swap.a is required"},
      {{{"do", "mat_swap"}, {"a", 1}, {"b", "mid"}}, "mat_swap.a must be a string"},
      {{{"do", "mat_swap"}, {"a", "dim"}, {"b", "mid"}, {"c", "high"}}, "mat_swap.c: unknown key"},
  };
  for (const auto& [action, message] : bad) {
    const std::string e = error_of(s, action);
    EXPECT_NE(e.find(message), std::string::npos) << action.dump() << ": " << e;
    EXPECT_EQ(state_of(s), now) << action.dump();
  }
  // Its log replays to the same state.
  const MaterialState end = state_of(s);
  auto q = replayed(dir.file("q"), json::parse(test::read_file(proj + "/actions.json")));
  EXPECT_EQ(state_of(*q).colours, end.colours);
  EXPECT_EQ(state_of(*q).paths, end.paths);
  EXPECT_TRUE(same_bytes(state_of(*q).brightness, end.brightness));
}

TEST(StudioMaterial, TheHsvStepIsAnUndoableDocumentSetting) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  EXPECT_NE(error_of(s, {{"do", "mat_hsv"}, {"enabled", true}}).find("mat_open first"), std::string::npos);
  s.submit(open_action());
  MaterialDocument d0;
  ASSERT_TRUE(s.material_snapshot(d0));
  EXPECT_EQ(d0.hsv, (HsvStep{false, 0.1f, 50.0f}));
  EXPECT_FALSE(d0.can_undo);

  s.submit({{"do", "mat_hsv"}, {"enabled", true}, {"threshold", 0.25}, {"percent", 40}});
  MaterialDocument d1 = d0;
  ASSERT_TRUE(s.material_snapshot(d1));
  EXPECT_GT(d1.version, d0.version);
  EXPECT_EQ(d1.hsv, (HsvStep{true, 0.25f, 40.0f}));
  EXPECT_TRUE(d1.can_undo);
  s.submit({{"do", "mat_hsv"}, {"percent", 100}});  // the other keys kept
  MaterialDocument d2 = d1;
  ASSERT_TRUE(s.material_snapshot(d2));
  EXPECT_EQ(d2.hsv, (HsvStep{true, 0.25f, 100.0f}));
  s.submit({{"do", "mat_hsv"}, {"threshold", 0}, {"percent", 0}});  // the ends of the ranges
  s.submit({{"do", "mat_hsv"}, {"threshold", 1}, {"enabled", false}});
  MaterialDocument d3 = d2;
  ASSERT_TRUE(s.material_snapshot(d3));
  EXPECT_EQ(d3.hsv, (HsvStep{false, 1.0f, 0.0f}));

  // Undo and redo, one step per change.
  s.submit({{"do", "mat_undo"}});
  s.material_snapshot(d3);
  EXPECT_EQ(d3.hsv, (HsvStep{true, 0.0f, 0.0f}));
  s.submit({{"do", "mat_undo"}});
  s.submit({{"do", "mat_undo"}});
  s.material_snapshot(d3);
  EXPECT_EQ(d3.hsv, (HsvStep{true, 0.25f, 40.0f}));
  s.submit({{"do", "mat_redo"}});
  s.material_snapshot(d3);
  EXPECT_EQ(d3.hsv, (HsvStep{true, 0.25f, 100.0f}));
  s.submit({{"do", "mat_undo"}});
  s.submit({{"do", "mat_undo"}});
  s.material_snapshot(d3);
  EXPECT_EQ(d3.hsv, d0.hsv);
  EXPECT_FALSE(d3.can_undo);
  // Setting the same values adds no undo step.
  s.submit({{"do", "mat_hsv"}, {"enabled", false}, {"threshold", 0.1}, {"percent", 50}});
  s.material_snapshot(d3);
  EXPECT_FALSE(d3.can_undo);
  // An undo step of the colours restores the HSV step with them (one stack).
  s.submit({{"do", "mat_hsv"}, {"enabled", true}});
  s.submit({{"do", "mat_colour"}, {"tone", "mid"}, {"value", "#102030"}});
  s.submit({{"do", "mat_undo"}});
  s.material_snapshot(d3);
  EXPECT_TRUE(d3.hsv.enabled);
  EXPECT_EQ(d3.colours[1], d0.colours[1]);

  // Bad values are refused naming their key, and change nothing.
  const HsvStep now = d3.hsv;
  const std::vector<std::pair<json, std::string>> bad = {
      {{{"do", "mat_hsv"}, {"threshold", 1.5}}, "mat_hsv.threshold = 1.5 is out of range [0, 1]"},
      {{{"do", "mat_hsv"}, {"threshold", -0.01}}, "mat_hsv.threshold = -0.01 is out of range [0, 1]"},
      {{{"do", "mat_hsv"}, {"percent", 100.5}}, "mat_hsv.percent = 100.5 is out of range [0, 100]"},
      {{{"do", "mat_hsv"}, {"percent", -1}}, "mat_hsv.percent = -1 is out of range [0, 100]"},
      {{{"do", "mat_hsv"}, {"threshold", "0.2"}}, "mat_hsv.threshold must be a number"},
      {{{"do", "mat_hsv"}, {"percent", nullptr}}, "mat_hsv.percent must be a number"},
      {{{"do", "mat_hsv"}, {"enabled", 1}}, "mat_hsv.enabled must be true or false"},
      {{{"do", "mat_hsv"}, {"enabled", "yes"}}, "mat_hsv.enabled must be true or false"},
      {{{"do", "mat_hsv"}, {"enabled", false}, {"strength", 1}}, "mat_hsv.strength: unknown key"},
      // A good key with a bad one: nothing of it is taken.
      {{{"do", "mat_hsv"}, {"enabled", false}, {"threshold", 2}}, "mat_hsv.threshold = 2 is out of range"},
  };
  for (const auto& [action, message] : bad) {
    const std::string e = error_of(s, action);
    EXPECT_NE(e.find(message), std::string::npos) << action.dump() << ": " << e;
    MaterialDocument d;
    s.material_snapshot(d);
    EXPECT_EQ(d.hsv, now) << action.dump();
  }
}

TEST(StudioMaterial, RenderAppliesTheDocumentsHsvStepWhenItNamesNone) {
  TempDir dir;
  const std::string proj = dir.file("p");
  Studio s(proj, test::context(2), Studio::Mode::Replay);
  s.submit(open_action());
  s.submit({{"do", "mat_brush"}, {"mode", "increase"}, {"radius", 0.5}, {"amount", 0.6}, {"alpha", 1.0}});
  s.submit(stroke({{80, 60}, {72, 55}}));
  s.submit({{"do", "mat_look"}, {"camera", "main"}});
  const json size = {96, 64};
  s.submit({{"do", "mat_render"}, {"name", "plain"}, {"size", size}});
  s.submit({{"do", "mat_hsv"}, {"enabled", true}, {"threshold", 0.1}, {"percent", 80}});
  s.submit({{"do", "mat_render"}, {"name", "doc"}, {"size", size}});
  s.submit({{"do", "mat_render"}, {"name", "explicit"}, {"size", size}, {"hsv", {0.1, 80}}});
  s.submit({{"do", "mat_render"}, {"name", "own"}, {"size", size}, {"hsv", {0.5, 10}}});  // its own step wins
  s.submit({{"do", "mat_hsv"}, {"enabled", false}});
  s.submit({{"do", "mat_render"}, {"name", "off"}, {"size", size}});
  const std::string plain = test::read_file(proj + "/out/plain.png"), doc = test::read_file(proj + "/out/doc.png");
  EXPECT_EQ(doc, test::read_file(proj + "/out/explicit.png"));
  EXPECT_NE(doc, plain);
  EXPECT_NE(doc, test::read_file(proj + "/out/own.png"));
  EXPECT_EQ(test::read_file(proj + "/out/off.png"), plain);
  // As shade's --hsv-adjust of the same step.
  const std::string out = dir.file("shade.png");
  const test::RunResult r = test::run_chiaro({"shade", proj + "/scene.toml", "--camera", "doc", "--size", "96x64",
                                              "--hsv-adjust", "0.1,80", "-o", out, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(out), doc);
}

TEST(StudioMaterial, AReopenedProjectKeepsItsCurveColoursAndSwaps) {
  TempDir dir;
  const std::string proj = dir.file("p");
  std::vector<CurvePoint> curve;
  std::array<Rgb, 3> colours{};
  {
    Studio s(proj, test::context(2), Studio::Mode::Replay);
    s.submit(open_action());
    s.submit({{"do", "mat_curve"}, {"op", "preset"}, {"preset", "cel"}});
    s.submit({{"do", "mat_colour"}, {"tone", "dim"}, {"value", "#102030"}});
    s.submit({{"do", "mat_swap"}, {"a", "dim"}, {"b", "high"}});
    s.submit({{"do", "mat_colour"}, {"tone", "mid"}, {"value", "#405060"}});
    s.submit({{"do", "mat_undo"}});  // the mid colour back
    MaterialDocument d;
    ASSERT_TRUE(s.material_snapshot(d));
    curve = d.curve;
    colours = d.colours;
  }  // no save, render or export: the look was written as it changed
  Studio again(proj, test::context(2), Studio::Mode::Replay);
  MaterialDocument d;
  ASSERT_TRUE(again.material_snapshot(d));
  ASSERT_TRUE(d.open);
  ASSERT_EQ(d.curve.size(), curve.size());
  for (std::size_t i = 0; i < curve.size(); ++i) {
    EXPECT_NEAR(d.curve[i].x, curve[i].x, 1e-6f);
    EXPECT_NEAR(d.curve[i].y, curve[i].y, 1e-6f);
  }
  for (int t = 0; t < 3; ++t)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d.colours[std::size_t(t)][k], colours[std::size_t(t)][k], 1e-6f) << t << " " << k;
  EXPECT_NEAR(d.colours[2][0], float(0x10) / 255.0f, 1e-6f);  // dim's colour, swapped to high
}

TEST(StudioMaterial, AReopenedProjectKeepsItsHsvStep) {
  TempDir dir;
  const std::string proj = dir.file("p");
  {
    Studio s(proj, test::context(2), Studio::Mode::Replay);
    s.submit(open_action());
    s.submit({{"do", "mat_hsv"}, {"enabled", true}, {"threshold", 0.3}, {"percent", 65}});
    s.submit({{"do", "mat_hsv"}, {"percent", 20}});
    s.submit({{"do", "mat_undo"}});  // the record follows the undo
  }
  const json record = json::parse(test::read_file(proj + "/material.json"));
  EXPECT_EQ(record["object"], "figure");
  EXPECT_EQ(record["hsv"]["enabled"], true);
  {
    Studio again(proj, test::context(2), Studio::Mode::Replay);
    Document doc;
    again.snapshot(doc);
    EXPECT_EQ(doc.message, "");
    MaterialDocument d;
    ASSERT_TRUE(again.material_snapshot(d));
    ASSERT_TRUE(d.open);
    EXPECT_EQ(d.hsv, (HsvStep{true, 0.3f, 65.0f}));  // exactly the floats set
    // A reopened project renders with it.
    again.submit({{"do", "mat_look"}, {"camera", "main"}});
    again.submit({{"do", "mat_render"}, {"name", "a"}, {"size", {48, 32}}});
    again.submit({{"do", "mat_render"}, {"name", "b"}, {"size", {48, 32}}, {"hsv", {0.3, 65}}});
    EXPECT_EQ(test::read_file(proj + "/out/a.png"), test::read_file(proj + "/out/b.png"));
  }
  // A record from before the HSV step: the default step.
  test::write_file(proj + "/material.json", "{\"format\": \"chiaro-studio-material\", \"object\": \"figure\"}");
  {
    Studio old(proj, test::context(2), Studio::Mode::Replay);
    MaterialDocument d;
    ASSERT_TRUE(old.material_snapshot(d));
    ASSERT_TRUE(d.open);
    EXPECT_EQ(d.hsv, HsvStep{});
  }
  // A damaged step: the project opens without the material workspace, the message names it.
  for (const char* bad : {R"({"format": "chiaro-studio-material", "object": "figure", "hsv": {"threshold": 2}})",
                          R"({"format": "chiaro-studio-material", "object": "figure", "hsv": {"enabled": 1}})",
                          R"({"format": "chiaro-studio-material", "object": "figure", "hsv": {"gain": 1}})",
                          R"({"format": "chiaro-studio-material", "object": "figure", "hsv": true})"}) {
    test::write_file(proj + "/material.json", bad);
    Studio s(proj, test::context(2), Studio::Mode::Replay);
    Document doc;
    s.snapshot(doc);
    EXPECT_NE(doc.message.find(proj + "/material.json: hsv"), std::string::npos) << bad << ": " << doc.message;
    MaterialDocument d;
    s.material_snapshot(d);
    EXPECT_FALSE(d.open) << bad;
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
  // The document shows the placement (the panel's fields), the figure's own scale kept.
  EXPECT_EQ(d.placement.translate, (Vec3{0.5f, 0.0f, -0.25f}));
  EXPECT_EQ(d.placement.rotate, (Vec3{0.0f, 75.0f, 0.0f}));
  EXPECT_EQ(d.placement.scale, (Vec3{1, 1, 1}));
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

TEST(StudioMaterial, AScenesSyntaxErrorNamesItsFileLineAndColumn) {
  TempDir dir;
  const std::string scene = dir.file("broken.toml");
  test::write_file(scene, "[sun]\nangular_diameter = = 1\n");
  Studio s(dir.file("p"), test::context(1), Studio::Mode::Replay);
  const std::string e = error_of(s, {{"do", "mat_open"}, {"scene", scene}});
  EXPECT_NE(e.find(scene + ":2:"), std::string::npos) << e;  // parse_config_file: file:line:column
  EXPECT_FALSE(std::filesystem::exists(dir.file("p") + "/scene.toml"));
}

}  // namespace
}  // namespace chiaro::studio
