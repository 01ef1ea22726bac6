// The set-ups of the stages: the scene as the one source of the sun's angular diameter and
// the mask plane's width (soften/params.h SunSetup), soften_setup, pattern_setup and the
// project file they read (ProjectConfig); the scene file's paths and text (render/scene.h);
// and the soft outputs (soften/outputs.h).
#include <gtest/gtest.h>

#include <functional>

#include <toml++/toml.h>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/overrides.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/params.h"
#include "chiaro/render/scene.h"
#include "chiaro/soften/outputs.h"
#include "chiaro/soften/params.h"
#include "helpers.h"

using namespace chiaro;

namespace {

using test::error_of;

struct Files {
  test::TempDir dir;
  std::string scene(const std::string& sun) {
    const std::string path = dir.file("scene.toml");
    test::write_file(path, test::scene_toml(sun));
    return path;
  }
  std::string config(const std::string& text) {
    const std::string path = dir.file("soften.toml");
    test::write_file(path, text);
    return path;
  }
};

}  // namespace

TEST(SunSetup, ReadsTheScenesSunAsTheRendererDoes) {
  Files f;
  const std::string path = f.scene("angular_diameter = 1.25\nplane_width = 4\nintensity = 2.0\nmask = \"not-yet.png\"");
  const SunSetup s = read_scene_sun_setup(path);  // the other keys, and a mask not made yet, are not its business
  EXPECT_EQ(s.sun_diameter, 1.25);
  EXPECT_EQ(s.plane_width, 4.0);
  EXPECT_EQ(s.file, path);
  // Defaults: the renderer's (render::Sun), which are [soften]'s.
  const SunSetup d = read_scene_sun_setup(f.scene("intensity = 1.0"));
  const render::Sun sun;
  EXPECT_EQ(float(d.sun_diameter), sun.angular_diameter);
  EXPECT_EQ(float(d.plane_width), sun.plane_width);
  const SoftenParams p;
  EXPECT_EQ(d.sun_diameter, p.sun_diameter);
  EXPECT_EQ(d.plane_width, p.plane_width);
  // The renderer reads the same values from the same file.
  const std::string full = f.scene("angular_diameter = 0.8\nplane_width = 6.5");
  const render::Scene scene = render::load_scene(full);
  EXPECT_EQ(float(read_scene_sun_setup(full).sun_diameter), scene.sun.angular_diameter);
  EXPECT_EQ(float(read_scene_sun_setup(full).plane_width), scene.sun.plane_width);
}

TEST(SunSetup, BadSceneValuesNameFileLineAndKey) {
  Files f;
  EXPECT_NE(error_of([&] { read_scene_sun_setup(f.scene("angular_diameter = 50")); }).find("scene.toml:8: sun.angular_diameter"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_scene_sun_setup(f.scene("plane_width = 0")); }).find("sun.plane_width = 0 must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_scene_sun_setup(f.scene("plane_width = \"wide\"")); }).find("sun.plane_width"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_scene_sun_setup(f.dir.file("missing.toml")); }).find("missing.toml"), std::string::npos);
  test::write_file(f.dir.file("flat.toml"), "sun = 3\n");
  EXPECT_NE(error_of([&] { read_scene_sun_setup(f.dir.file("flat.toml")); }).find("'sun' must be a table"),
            std::string::npos);
}

TEST(SunSetup, SceneIsTheSourceAndDisagreementIsRefused) {
  Files f;
  const SunSetup scene = read_scene_sun_setup(f.scene("angular_diameter = 1.0\nplane_width = 4.0"));
  // Scene only.
  SoftenParams p;
  use_scene_sun_setup(p, scene);
  EXPECT_EQ(p.sun_diameter, 1.0);
  EXPECT_EQ(p.plane_width, 4.0);
  // [soften] of a config file (its text) read, then the scene's set-up used on it.
  const auto with_config = [&](const std::string& text) {
    const std::string path = f.config(text);
    const toml::table root = parse_config_file(path);
    SoftenParams params;
    read_soften_params(root, path, params);
    use_scene_sun_setup(params, scene, &root, path);
    return params;
  };
  // Agreeing [soften] values (an integer 4 is 4.0).
  EXPECT_EQ(with_config("[soften]\nsun_diameter = 1.0\nplane_width = 4\n").plane_width, 4.0);
  // A [soften] without those keys takes the scene's.
  EXPECT_EQ(with_config("[soften]\ntile = true\n").sun_diameter, 1.0);
  // Disagreement: both files and both keys are named.
  const std::string e = error_of([&] { with_config("[soften]\nplane_width = 8.0\n"); });
  EXPECT_NE(e.find("soften.toml:2: soften.plane_width = 8 disagrees with " + scene.file + ": sun.plane_width = 4"),
            std::string::npos)
      << e;
  const std::string e2 = error_of([&] { with_config("[soften]\nsun_diameter = 0.53\n"); });
  EXPECT_NE(e2.find("soften.sun_diameter = 0.53 disagrees with"), std::string::npos) << e2;
  EXPECT_NE(e2.find("sun.angular_diameter = 1"), std::string::npos) << e2;
  // A point sun cannot soften.
  const SunSetup point = read_scene_sun_setup(f.scene("angular_diameter = 0"));
  EXPECT_NE(error_of([&] { use_scene_sun_setup(p, point); }).find("sun.angular_diameter = 0"), std::string::npos);
}

TEST(SoftenSetup, RecordedThenConfigThenOverridesThenTheScene) {
  Files f;
  // Nothing given: the defaults.
  EXPECT_EQ(soften_setup({}).plane_width, SoftenParams{}.plane_width);
  // A recorded model is the base...
  const nlohmann::json recorded = {{"plane_width", 3.0}, {"edge", "open"}, {"layer", {{{"distance", 2.0}, {"share", 1.0}}}}};
  SoftenSetupInputs in;
  in.recorded = &recorded;
  in.recorded_file = "p.json";
  SoftenParams p = soften_setup(in);
  EXPECT_EQ(p.plane_width, 3.0);
  EXPECT_EQ(p.edge, "open");
  ASSERT_EQ(p.layers.size(), 1u);
  // ...that [soften] of the config overrides...
  const std::string config = f.config("[soften]\nplane_width = 5.0\ntile = true\n");
  const toml::table root = parse_config_file(config);
  in.config = &root;
  in.config_file = config;
  p = soften_setup(in);
  EXPECT_EQ(p.plane_width, 5.0);
  EXPECT_EQ(p.edge, "open");
  EXPECT_TRUE(p.tile);
  // ...and the overrides override in turn.
  const toml::table given{{"soften", toml::table{{"plane_width", 6.0}}}};
  in.overrides = &given;
  in.overrides_source = "kwargs";
  EXPECT_EQ(soften_setup(in).plane_width, 6.0);
  // The scene is the source of plane_width and sun_diameter: config and overrides must agree.
  in.scene_file = f.scene("angular_diameter = 1.0\nplane_width = 5.0");
  in.overrides = nullptr;
  p = soften_setup(in);
  EXPECT_EQ(p.plane_width, 5.0);
  EXPECT_EQ(p.sun_diameter, 1.0);
  in.overrides = &given;
  EXPECT_NE(error_of([&] { soften_setup(in); }).find("soften.plane_width = 6 disagrees with"), std::string::npos);
  // Each input's messages name it.
  const nlohmann::json bad = {{"plane_width", -1.0}};
  SoftenSetupInputs b;
  b.recorded = &bad;
  b.recorded_file = "p.json";
  EXPECT_NE(error_of([&] { soften_setup(b); }).find("p.json: soften.plane_width"), std::string::npos)
      << error_of([&] { soften_setup(b); });
}

TEST(SoftenSetup, ARecordedPlanesWidthWinsOverTheConfigsAndTheScenes) {
  Files f;
  // A shot fit framed on the camera: its "view" is 16.87 wide, the scene's plane 5.
  const nlohmann::json view = {{"width", 16.87}, {"height", 9.0}};
  const std::string config = f.config("[soften]\nplane_width = 5.0\n");
  const toml::table root = parse_config_file(config);
  SoftenSetupInputs in;
  in.config = &root;
  in.config_file = config;
  in.scene_file = f.scene("plane_width = 5.0");
  EXPECT_EQ(soften_setup(in).plane_width, 5.0);
  in.recorded_view = &view;
  in.recorded_file = "p.json";
  SoftenParams p = soften_setup(in);
  EXPECT_EQ(p.plane_width, 16.87);
  EXPECT_EQ(p.sun_diameter, SoftenParams{}.sun_diameter);  // only the width is the plane's
  // A pattern without "view" (JSON null) keeps the config's and the scene's.
  const nlohmann::json none;
  in.recorded_view = &none;
  EXPECT_EQ(soften_setup(in).plane_width, 5.0);
  // The function itself, and its message for a bad width.
  SoftenParams q;
  use_recorded_plane(q, view, "p.json");
  EXPECT_EQ(q.plane_width, 16.87);
  for (const nlohmann::json& bad : {nlohmann::json{{"width", -2.0}}, nlohmann::json{{"width", "wide"}},
                                    nlohmann::json{{"height", 1.0}}, nlohmann::json::array()}) {
    EXPECT_NE(error_of([&] { use_recorded_plane(q, bad, "p.json"); }).find("p.json: view.width must be"), std::string::npos)
        << bad.dump();
  }
  EXPECT_EQ(q.plane_width, 16.87);
}

TEST(PatternSetup, RecordedThenConfigThenOverrides) {
  Files f;
  // Nothing given: the defaults.
  EXPECT_EQ(pattern_setup({}).candidates, PatternParams{}.candidates);
  // A continued pattern's parameters are the base...
  PatternParams recorded;
  recorded.seed = 7;
  recorded.cell_size = 0.5;
  recorded.candidates = 3;
  PatternSetupInputs in;
  in.recorded = &recorded;
  PatternParams p = pattern_setup(in);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_EQ(p.cell_size, 0.5);
  // ...that [pattern] of the config overrides...
  const std::string config = f.config("[pattern]\ncell_size = 0.25\ncandidates = 5\n");
  const ProjectConfig file = open_project_config(config);
  in.config = file.table();
  in.config_file = file.file;
  p = pattern_setup(in);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_EQ(p.cell_size, 0.25);
  EXPECT_EQ(p.candidates, 5);
  // ...and the overrides override in turn (a seed above 2^63 - 1 too, which TOML cannot hold).
  ParamOverrides given;
  given.source = "kwargs";
  given.set("candidates", std::int64_t(9));
  given.set("seed", std::uint64_t(18446744073709551615ull));
  in.overrides = &given;
  p = pattern_setup(in);
  EXPECT_EQ(p.cell_size, 0.25);
  EXPECT_EQ(p.candidates, 9);
  EXPECT_EQ(p.seed, 18446744073709551615ull);
  // Each input's messages name it and the key, in the words of the TOML reader (the
  // overrides are read by it); the thresholds' order is checked after all.
  auto message = [&](std::vector<std::pair<std::string, ParamValue>> values) {
    ParamOverrides o;
    o.source = "kwargs";
    for (auto& [k, v] : values) o.set(k, v);
    in.overrides = &o;
    return error_of([&] { pattern_setup(in); });
  };
  EXPECT_EQ(message({{"candidates", std::int64_t(0)}}), "kwargs: pattern.candidates = 0 is out of range [1, 1024]");
  EXPECT_EQ(message({{"candidates", 2.5}}), "kwargs: pattern.candidates: expected an integer");
  EXPECT_EQ(message({{"candidates", std::uint64_t(18446744073709551615ull)}}),
            "kwargs: pattern.candidates = 18446744073709551615 is out of range [1, 1024]");
  EXPECT_EQ(message({{"wrap", std::int64_t(1)}}), "kwargs: pattern.wrap: expected true or false");
  EXPECT_EQ(message({{"orient", std::string("up")}}), "kwargs: pattern.orient = \"up\" is not one of: auto, none");
  EXPECT_EQ(message({{"cells", std::int64_t(4)}}), "kwargs: pattern.cells: unknown key");
  EXPECT_EQ(message({{"cells", std::uint64_t(18446744073709551615ull)}}), "kwargs: pattern.cells: unknown key");
  EXPECT_NE(message({{"scale_min", 3.0}, {"scale_max", 2.0}}).find("kwargs: pattern.scale_min = 3 must not exceed"),
            std::string::npos);
  // The same key and value in a file: the same words, with the file and line in front.
  const ProjectConfig same = open_project_config(f.config("[pattern]\ncandidates = 0\n"));
  PatternSetupInputs from_file;
  from_file.config = same.table();
  from_file.config_file = same.file;
  EXPECT_EQ(error_of([&] { pattern_setup(from_file); }), same.file + ":2: pattern.candidates = 0 is out of range [1, 1024]");
  const std::string bad_config = f.config("[pattern]\ncell_size = 2\n");
  const ProjectConfig bad_file = open_project_config(bad_config);
  in.config = bad_file.table();
  in.config_file = bad_file.file;
  in.overrides = nullptr;
  EXPECT_NE(error_of([&] { pattern_setup(in); }).find(bad_config + ":2: pattern.cell_size = 2"), std::string::npos)
      << error_of([&] { pattern_setup(in); });
}

TEST(ProjectConfig, OpensTheFileOnceForEverySetUp) {
  Files f;
  // No file: nothing, and soften_setup's defaults.
  const ProjectConfig none = open_project_config("");
  EXPECT_FALSE(none.given());
  EXPECT_EQ(none.soften_inputs().config, nullptr);
  EXPECT_EQ(soften_setup(none.soften_inputs()).plane_width, SoftenParams{}.plane_width);
  // A project file: its sections for each set-up.
  const std::string path = f.config("[pattern]\ncell_size = 0.25\n[soften]\nplane_width = 3.0\n[motion]\nfps = 12\n");
  const ProjectConfig c = open_project_config(path);
  ASSERT_TRUE(c.given());
  EXPECT_EQ(c.file, path);
  EXPECT_EQ(soften_setup(c.soften_inputs()).plane_width, 3.0);
  PatternSetupInputs in;
  in.config = c.table();
  in.config_file = c.file;
  EXPECT_EQ(pattern_setup(in).cell_size, 0.25);
  // Any other section, or a syntax error, is an error naming the file.
  EXPECT_NE(error_of([&] { open_project_config(f.config("[render]\nspp = 2\n")); }).find("soften.toml"), std::string::npos);
  EXPECT_NE(error_of([&] { open_project_config(f.config("[render]\nspp = 2\n")); }).find("render"), std::string::npos);
  EXPECT_NE(error_of([&] { open_project_config(f.config("[pattern\n")); }).find("soften.toml:1"), std::string::npos);
  EXPECT_NE(error_of([&] { project_config(toml::parse("[sun]\n"), "mem.toml"); }).find("mem.toml"), std::string::npos);
}

TEST(SceneFile, RebasedCopyNamesTheSameFilesAndWritesAsTheReaderReads) {
  test::TempDir dir;
  toml::table root = toml::parse(
      "[sun]\nmask = \"masks/m.png\"\n"
      "[[object]]\nmesh = \"/abs/a.obj\"\n[object.material]\ntexture = \"t.png\"\n");
  const std::string from = dir.file("scenes"), to = dir.file("project");
  render::rebase_scene_files(root, from, to);
  EXPECT_EQ(root.at_path("sun.mask").value<std::string>(), "../scenes/masks/m.png");
  EXPECT_EQ(root.at_path("object[0].mesh").value<std::string>(), "/abs/a.obj");  // absolute: kept
  EXPECT_EQ(root.at_path("object[0].material.texture").value<std::string>(), "../scenes/t.png");
  const std::string text = render::scene_file_text(root, "a comment");
  EXPECT_EQ(text.rfind("# a comment\n", 0), 0u) << text;
  EXPECT_NE(text.find("mask = \"../scenes/masks/m.png\""), std::string::npos) << text;  // "...", never '...'
  const std::string path = dir.file("s.toml");
  render::write_scene_file(path, root, "a comment");
  EXPECT_EQ(test::read_file(path), text);
  const toml::table back = parse_config_file(path);
  EXPECT_EQ(back.at_path("object[0].material.texture").value<std::string>(), "../scenes/t.png");
}

TEST(SceneFileRefs, ListsEveryPathValuedKey) {
  const toml::table root = toml::parse(
      "[sun]\nmask = \"m.png\"\n"
      "[[object]]\nprimitive = \"plane\"\n[object.material]\ntexture = \"t.png\"\n"
      "[[object]]\nmesh = \"a.obj\"\n[object.material]\ndim_texture = \"d.png\"\nbrightness = \"b.exr\"\n");
  const std::vector<render::SceneFileRef> refs = render::scene_file_refs(root);
  ASSERT_EQ(refs.size(), 5u);
  EXPECT_EQ(refs[0].key, "object[0].material.texture");
  EXPECT_EQ(refs[0].object, 0);
  EXPECT_EQ(refs[0].what, "texture");
  EXPECT_EQ(refs[1].key, "object[1].mesh");
  EXPECT_EQ(refs[1].path, "a.obj");
  EXPECT_EQ(refs[2].key, "object[1].material.dim_texture");
  EXPECT_EQ(refs[3].what, "brightness");
  EXPECT_EQ(refs[4].key, "sun.mask");
  EXPECT_EQ(refs[4].object, -1);
}

TEST(SoftOutputs, LayerPathsAndStagedFiles) {
  EXPECT_TRUE(layer_output_paths("", 2, "m.png").empty());
  EXPECT_EQ(layer_output_paths("L", 2, "out/m.exr"),
            (std::vector<std::string>{"L/layer0_sharp.exr", "L/layer0_soft.exr", "L/layer1_sharp.exr", "L/layer1_soft.exr"}));
  PatternParams params;
  params.width = params.height = 48;
  params.max_iterations = 8;
  PatternAssembly a = assemble_pattern(kBuiltinGuide, {kBuiltinLeaf}, params);
  PatternOptimizer opt(std::move(a.guide.image), std::move(a.shapes), a.params, test::context(1));
  const StopReason why = opt.run();
  const Pattern pattern = make_pattern(opt, a.guide.info, why);
  SoftenParams sp;
  sp.plane_width = 2.0;
  sp.layers = {{1.0, 0.5}, {3.0, 0.5}};
  std::vector<ShapeInstance> instances = pattern.instances;
  ExecutionContext context(2);
  const SoftMask soft = soften_pattern(sp, pattern, instances, 48, 48, context, true);
  ASSERT_EQ(soft.sharp.size(), 2u);
  for (const ShapeInstance& s : instances) EXPECT_TRUE(s.layer == 0 || s.layer == 1);  // assigned in place
  // The same as the Softener by hand.
  std::vector<ShapeInstance> by_hand = pattern.instances;
  assign_layers_and_colours(by_hand, sp, pattern.params.seed);
  EXPECT_EQ(by_hand, instances);
  Softener softener(sp, 48, 48, context);
  EXPECT_EQ(softener.render(pattern.shapes, by_hand, pattern.params.shape_size).mask.pixels, soft.mask.pixels);
  // Staged, nothing is written before commit; then the mask and the layers are.
  test::TempDir dir;
  std::filesystem::create_directories(dir.file("L"));
  {
    FileSet files;
    stage_soft_outputs(files, soft, dir.file("m.exr"), dir.file("L"), PixelDepth::UInt8);
    EXPECT_FALSE(std::filesystem::exists(dir.file("m.exr")));
    files.commit();
  }
  EXPECT_EQ(read_image(dir.file("m.exr")).pixels, soft.mask.pixels);
  EXPECT_EQ(read_image(dir.file("L/layer1_soft.exr")).pixels, soft.soft[1].pixels);
  EXPECT_EQ(read_image(dir.file("L/layer0_sharp.exr")).pixels, soft.sharp[0].pixels);
  // Layers asked for without rendering them is a bug of the caller.
  const SoftMask no_layers = soften_pattern(sp, pattern, instances, 48, 48, context, false);
  FileSet files;
  EXPECT_ANY_THROW(stage_soft_outputs(files, no_layers, dir.file("n.exr"), dir.file("L"), PixelDepth::UInt8));
}
