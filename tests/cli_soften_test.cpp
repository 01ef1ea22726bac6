// End-to-end tests of `chiaro soften` and `chiaro pattern --soft-mask`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/pattern_file.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;

namespace {

const char* kTwoLayers =
    "[soften]\nplane_width = 2.0\n[[soften.layer]]\ndistance = 2.0\nshare = 0.5\n"
    "[[soften.layer]]\ndistance = 6.0\nshare = 0.5\n";

class CliSoften : public ::testing::Test {
 protected:
  test::TempDir dir;
  void SetUp() override {
    test::write_file(dir.file("s.toml"), kTwoLayers);
    ASSERT_EQ(run_chiaro({"pattern", "--size", "96x96", "--max-iterations", "20", "-q", "--no-timing", "-o",
                          dir.file("p.json")})
                  .exit_code,
              0);
  }
};

}  // namespace

TEST_F(CliSoften, WritesMaskAndLayers) {
  const auto r = run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("s.toml"), "-o", dir.file("soft.exr"),
                             "--layers-out", dir.file("layers"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image m = read_image(dir.file("soft.exr"));
  EXPECT_EQ(m.width, 96);
  EXPECT_EQ(m.channels, 1);
  const Image s0 = read_image(dir.file("layers/layer0_soft.exr"));
  const Image s1 = read_image(dir.file("layers/layer1_soft.exr"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("layers/layer1_sharp.exr")));
  for (std::size_t i = 0; i < m.pixels.size(); ++i) ASSERT_FLOAT_EQ(m.pixels[i], s0.pixels[i] * s1.pixels[i]);
  // Soft: there are values strictly between shadow and light.
  EXPECT_GT(std::count_if(m.pixels.begin(), m.pixels.end(), [](float v) { return v > 0.05f && v < 0.95f; }), 100);
  // PNG 16-bit at another size; the same bytes for any thread count.
  ASSERT_EQ(run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("s.toml"), "--size", "192x192", "-o",
                        dir.file("a.png"), "--mask-depth", "16", "--threads", "1", "-q"})
                .exit_code,
            0);
  ASSERT_EQ(run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("s.toml"), "--size", "192x192", "-o",
                        dir.file("b.png"), "--mask-depth", "16", "--threads", "2", "-q"})
                .exit_code,
            0);
  EXPECT_EQ(test::read_file(dir.file("a.png")), test::read_file(dir.file("b.png")));
  EXPECT_EQ(read_image(dir.file("a.png")).width, 192);
}

TEST_F(CliSoften, UpdateRecordsLayersAndPatternSoftMaskDoesItInOneCommand) {
  ASSERT_EQ(run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("s.toml"), "-o", dir.file("m.png"),
                        "--update", "-q"})
                .exit_code,
            0);
  const Pattern p = load_pattern(dir.file("p.json"));
  for (const auto& s : p.instances) ASSERT_TRUE(s.layer == 0 || s.layer == 1);
  // One command: optimise and soften; the pattern file records the layers.
  ASSERT_EQ(run_chiaro({"pattern", "--size", "96x96", "--max-iterations", "20", "-q", "--config", dir.file("s.toml"),
                        "-o", dir.file("q.json"), "--soft-mask", dir.file("q.png")})
                .exit_code,
            0);
  const Pattern q = load_pattern(dir.file("q.json"));
  for (const auto& s : q.instances) ASSERT_TRUE(s.layer == 0 || s.layer == 1);
  EXPECT_EQ(read_image(dir.file("q.png")).width, 96);
}

TEST_F(CliSoften, ColourModeWritesRgb) {
  test::write_file(dir.file("c.toml"), "[soften]\npalette = [\"#ff0000\", \"#00ff00\"]\nbackground = \"#000000\"\n");
  ASSERT_EQ(run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("c.toml"), "-o", dir.file("c.exr"), "-q"})
                .exit_code,
            0);
  EXPECT_EQ(read_image(dir.file("c.exr")).channels, 3);
}

TEST_F(CliSoften, BadInputs) {
  test::TempDir out;
  auto bad = [&](const std::string& toml, const std::string& names) {
    test::write_file(dir.file("bad.toml"), toml);
    const auto r = run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("bad.toml"), "-o", out.file("m.png")});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(test::line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
    EXPECT_TRUE(out.entries().empty());
  };
  bad("[[soften.layer]]\ndistance = -2\n", "soften.layer[0].distance");
  bad("[[soften.layer]]\nshare = 0.5\n", "soften.layer[0].distance: missing");
  bad("[soften]\nplane_width = 0.05\n[[soften.layer]]\ndistance = 100\n", "larger than the mask");
  bad("[soften]\npalette = []\n", "palette is empty");
  bad("[soften]\npalette = [\"red\"]\n", "soften.palette[0]");
  bad("[soften]\nfilter = \"missing.png\"\n", "missing.png");
  test::write_file(dir.file("empty.png"), "");
  const auto r = run_chiaro({"soften", dir.file("p.json"), "--filter", dir.file("empty.png"), "-o", out.file("m.png")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("empty.png"), std::string::npos) << r.err;
  EXPECT_EQ(run_chiaro({"soften", dir.file("nope.json"), "-o", out.file("m.png")}).exit_code, 2);
  EXPECT_EQ(run_chiaro({"soften", dir.file("p.json"), "-o", out.file("m.bmpx")}).exit_code, 2);
  EXPECT_TRUE(out.entries().empty());
}

// --scene: the scene's [sun] is the one source of the sun's angular diameter and the mask
// plane's width; [soften]'s only without a scene; a disagreement is refused.
TEST_F(CliSoften, SceneIsTheSourceOfSunAndPlane) {
  test::write_file(dir.file("scene2.toml"), test::scene_toml("plane_width = 2.0\nangular_diameter = 0.53"));
  test::write_file(dir.file("scene4.toml"), test::scene_toml("plane_width = 4.0"));
  test::write_file(dir.file("layers.toml"), "[[soften.layer]]\ndistance = 2.0\nshare = 0.5\n"
                                            "[[soften.layer]]\ndistance = 6.0\nshare = 0.5\n");
  test::write_file(dir.file("plane4.toml"), "[soften]\nplane_width = 4.0\n");
  test::write_file(dir.file("plane8.toml"), "[soften]\nplane_width = 8\n");
  auto soften = [&](std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> a{"soften", dir.file("p.json"), "-q", "-o", dir.file(out)};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_chiaro(a);
  };
  // Config only (as before): [soften] plane_width = 2.
  ASSERT_EQ(soften({"--config", dir.file("s.toml")}, "config.exr").exit_code, 0);
  // Agree: the same value in both: the same bytes.
  const auto agree = soften({"--config", dir.file("s.toml"), "--scene", dir.file("scene2.toml")}, "agree.exr");
  ASSERT_EQ(agree.exit_code, 0) << agree.err;
  EXPECT_EQ(test::read_file(dir.file("agree.exr")), test::read_file(dir.file("config.exr")));
  // Scene only for the plane: [soften] without plane_width takes the scene's 2.
  const auto scene_only = soften({"--config", dir.file("layers.toml"), "--scene", dir.file("scene2.toml")}, "scene.exr");
  ASSERT_EQ(scene_only.exit_code, 0) << scene_only.err;
  EXPECT_EQ(test::read_file(dir.file("scene.exr")), test::read_file(dir.file("config.exr")));
  // Scene only, no config at all: the scene's 4 m plane, as [soften] plane_width = 4 gives.
  ASSERT_EQ(soften({"--scene", dir.file("scene4.toml")}, "s4.exr").exit_code, 0);
  ASSERT_EQ(soften({"--config", dir.file("plane4.toml")}, "c4.exr").exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("s4.exr")), test::read_file(dir.file("c4.exr")));
  EXPECT_NE(test::read_file(dir.file("s4.exr")), test::read_file(dir.file("config.exr")));
  // Disagree: refused, naming both files and keys; nothing is written.
  const auto r = soften({"--config", dir.file("plane8.toml"), "--scene", dir.file("scene4.toml")}, "bad.exr");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(test::line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(dir.file("plane8.toml") + ":2: soften.plane_width = 8 disagrees with " + dir.file("scene4.toml") +
                       ": sun.plane_width = 4"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.exr")));
  test::write_file(dir.file("sun1.toml"), "[soften]\nsun_diameter = 1.0\n");
  const auto r2 = soften({"--config", dir.file("sun1.toml"), "--scene", dir.file("scene2.toml")}, "bad.exr");
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.err.find("soften.sun_diameter = 1 disagrees with"), std::string::npos) << r2.err;
  EXPECT_NE(r2.err.find("sun.angular_diameter = 0.53"), std::string::npos) << r2.err;
  // A bad or missing scene is named.
  const auto r3 = soften({"--scene", dir.file("nope.toml")}, "bad.exr");
  EXPECT_EQ(r3.exit_code, 2);
  EXPECT_NE(r3.err.find("nope.toml"), std::string::npos);
  // The scene is an input: no output may replace it.
  EXPECT_EQ(run_chiaro({"soften", dir.file("p.json"), "--scene", dir.file("scene4.toml"), "-o", dir.file("scene4.toml")})
                .exit_code,
            2);
  // --help names the option.
  EXPECT_NE(run_chiaro({"soften", "--help"}).out.find("--scene"), std::string::npos);
}

TEST_F(CliSoften, PatternAndAnimateTakeTheSceneToo) {
  test::write_file(dir.file("scene2.toml"), test::scene_toml("plane_width = 2.0"));
  test::write_file(dir.file("scene4.toml"), test::scene_toml("plane_width = 4.0"));
  // pattern --soft-mask: agree gives the config-only bytes; disagree is refused before optimising.
  for (const char* name : {"a", "b"}) {
    std::vector<std::string> args{"pattern", "--size", "64x64", "--max-iterations", "5", "-q", "--no-timing",
                                  "--config", dir.file("s.toml"), "-o", dir.file(std::string(name) + ".json"),
                                  "--soft-mask", dir.file(std::string(name) + ".exr")};
    if (name[0] == 'b') args.insert(args.end(), {"--scene", dir.file("scene2.toml")});
    const auto r = run_chiaro(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(test::read_file(dir.file("a.exr")), test::read_file(dir.file("b.exr")));
  const auto bad = run_chiaro({"pattern", "--size", "64x64", "-q", "--config", dir.file("s.toml"), "--scene",
                               dir.file("scene4.toml"), "-o", dir.file("c.json"), "--soft-mask", dir.file("c.exr")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("soften.plane_width = 2 disagrees with " + dir.file("scene4.toml")), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.json")));
  // animate: the same.
  test::write_file(dir.file("m.toml"), std::string(kTwoLayers) + "[motion]\nframes = 30\nlength = 2\n");
  const auto a1 = run_chiaro({"animate", dir.file("p.json"), "--config", dir.file("m.toml"), "-q", "-o",
                              dir.file("x/f.####.png")});
  ASSERT_EQ(a1.exit_code, 0) << a1.err;
  const auto a2 = run_chiaro({"animate", dir.file("p.json"), "--config", dir.file("m.toml"), "--scene",
                              dir.file("scene2.toml"), "-q", "-o", dir.file("y/f.####.png")});
  ASSERT_EQ(a2.exit_code, 0) << a2.err;
  EXPECT_EQ(test::read_file(dir.file("x/f.0002.png")), test::read_file(dir.file("y/f.0002.png")));
  const auto a3 = run_chiaro({"animate", dir.file("p.json"), "--config", dir.file("m.toml"), "--scene",
                              dir.file("scene4.toml"), "-q", "-o", dir.file("z/f.####.png")});
  EXPECT_EQ(a3.exit_code, 2);
  EXPECT_NE(a3.err.find("sun.plane_width = 4"), std::string::npos) << a3.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("z/f.0001.png")));
  EXPECT_NE(run_chiaro({"animate", "--help"}).out.find("--scene"), std::string::npos);
  EXPECT_NE(run_chiaro({"pattern", "--help"}).out.find("--scene"), std::string::npos);
}

namespace {

// z of `mask` against the built-in 96x96 guide (its values rounded to 16 bits): the mean
// absolute difference.
double z_against_builtin_guide(const Image& mask) {
  const Image guide = builtin_guide(96, 96);
  double z = 0;
  for (std::size_t i = 0; i < mask.pixels.size(); ++i) {
    const double v = double(std::lround(std::clamp(guide.pixels[i], 0.0f, 1.0f) * 65535.0f)) / 65535.0;
    z += std::fabs(v - mask.pixels[i]);
  }
  return z / double(mask.pixels.size());
}

}  // namespace

// `chiaro pattern --objective soft --config` optimises the mask `chiaro soften`
// (the FFT path) renders from the pattern file and the same --config.
TEST(CliSoftObjective, SoftenRendersTheMaskThatWasOptimised) {
  test::TempDir dir;
  test::write_file(dir.file("s.toml"),
                   "[pattern]\nshape_size = 0.08\ninitial_instances = 20\n"
                   "[soften]\nplane_width = 1.0\nsun_diameter = 5.0\n[[soften.layer]]\ndistance = 0.4\nshare = 0.5\n"
                   "[[soften.layer]]\ndistance = 1.0\nshare = 0.5\n");
  const auto p = run_chiaro({"pattern", "--objective", "soft", "--config", dir.file("s.toml"), "--size", "96x96",
                             "--max-iterations", "200", "-q", "--no-timing", "-o", dir.file("p.json")});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const Pattern pattern = load_pattern(dir.file("p.json"));
  EXPECT_EQ(pattern.params.objective, "soft");
  for (const ShapeInstance& s : pattern.instances) ASSERT_TRUE(s.layer == 0 || s.layer == 1);
  const auto r = run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("s.toml"), "-o", dir.file("soft.exr"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(z_against_builtin_guide(read_image(dir.file("soft.exr"))), pattern.z, 1e-5);
  // A sharp run's file does not name the objective (its bytes are as before).
  ASSERT_EQ(run_chiaro({"pattern", "--size", "64x64", "--max-iterations", "5", "-q", "--no-timing", "-o", dir.file("h.json")}).exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("h.json")).find("objective"), std::string::npos);
  // A bad value names the flag.
  const auto bad = run_chiaro({"pattern", "--objective", "blurry", "-q", "-o", dir.file("x.json")});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--objective"), std::string::npos) << bad.err;
}

TEST(CliSoftObjective, PatternRecordsItsSoftenAndSoftenAloneReproducesTheMask) {
  test::TempDir dir;
  test::write_file(dir.file("s.toml"),
                   "[pattern]\nshape_size = 0.08\ninitial_instances = 20\n"
                   "[soften]\nplane_width = 1.0\nsun_diameter = 5.0\nedge = \"open\"\n[[soften.layer]]\ndistance = 0.4\nshare = 0.5\n"
                   "[[soften.layer]]\ndistance = 1.0\nshare = 0.5\n");
  ASSERT_EQ(run_chiaro({"pattern", "--objective", "soft", "--config", dir.file("s.toml"), "--size", "96x96",
                        "--max-iterations", "150", "-q", "--no-timing", "-o", dir.file("p.json")})
                .exit_code,
            0);
  const Pattern pattern = load_pattern(dir.file("p.json"));
  ASSERT_TRUE(pattern.soften.is_object());
  EXPECT_EQ(pattern.soften["edge"], "open");
  EXPECT_EQ(pattern.soften["layer"].size(), 2u);
  EXPECT_EQ(pattern.soften["layer"][1]["distance"], 1.0);
  const std::string text = test::read_file(dir.file("p.json"));
  EXPECT_NE(text.find("\"version\": 4"), std::string::npos);
  // soften of the file alone (no --config): the recorded settings, the mask that was optimised.
  const auto r = run_chiaro({"soften", dir.file("p.json"), "-o", dir.file("soft.exr"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(z_against_builtin_guide(read_image(dir.file("soft.exr"))), pattern.z, 1e-5);
  // The same settings given explicitly agree; other ones are refused, naming the key.
  EXPECT_EQ(run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("s.toml"), "-o", dir.file("b.exr"), "-q"}).exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("b.exr")), test::read_file(dir.file("soft.exr")));
  test::write_file(dir.file("o.toml"), "[soften]\nplane_width = 1.0\nsun_diameter = 5.0\n"
                   "[[soften.layer]]\ndistance = 0.4\nshare = 0.5\n[[soften.layer]]\ndistance = 1.0\nshare = 0.5\n");
  const auto other = run_chiaro({"soften", dir.file("p.json"), "-o", dir.file("c.exr"), "-q", "--config", dir.file("o.toml")});
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("soften.edge = \"mirror\" / \"open\""), std::string::npos) << other.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.exr")));
  // --continue keeps the recorded settings as its base (no --config): the file still records them.
  ASSERT_EQ(run_chiaro({"pattern", "--continue", dir.file("p.json"), "--max-iterations", "160", "-q", "--no-timing", "-o",
                        dir.file("q.json")})
                .exit_code,
            0);
  const Pattern q = load_pattern(dir.file("q.json"));
  EXPECT_EQ(q.soften, pattern.soften);
  EXPECT_EQ(q.params.objective, "soft");
  // A malformed record names the file and the key; "soften" in a version-2 file is refused.
  std::string bad = text;
  bad.replace(bad.find("\"edge\": \"open\""), 14, "\"edge\": \"glass\"");
  test::write_file(dir.file("bad.json"), bad);
  const auto b = run_chiaro({"soften", dir.file("bad.json"), "-o", dir.file("d.exr"), "-q"});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("soften.edge"), std::string::npos) << b.err;
  std::string v2 = text;
  v2.replace(v2.find("\"version\": 4"), 12, "\"version\": 2");
  test::write_file(dir.file("v2.json"), v2);
  EXPECT_THROW(load_pattern(dir.file("v2.json")), Error);
}
