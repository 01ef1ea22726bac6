// End-to-end tests of `chiaro pattern --scene --camera --shot` (docs/shot.md "Fitting the
// shot") and of `chiaro render --pattern`, which lights the scene through a pattern on the
// mask plane it records.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "chiaro/core/image.h"
#include "chiaro/render/light_view_file.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;

namespace {

class CliPatternShot : public test::ShotSceneTest {  // the plane framed on what the camera sees
 protected:
  test::RunResult pattern(std::vector<std::string> extra) {
    std::vector<std::string> a{"pattern", "-q", "--no-timing", "--max-iterations", "8", "--candidates", "2"};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_chiaro(a);
  }
  std::vector<std::string> good(const std::string& out = "p.json") const {
    return {"--scene", dir.file("scene.toml"), "--camera", "main", "--shot", dir.file("paint.png"),
            "--size", "48x32", "-o", dir.file(out)};
  }
};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_F(CliPatternShot, FitsThePaintingAndRecordsTheMaskPlane) {
  auto a = good();
  a.insert(a.end(), {"--mask", dir.file("m.png")});
  const auto r = pattern(a);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json p = nlohmann::json::parse(test::read_file(dir.file("p.json")));
  EXPECT_EQ(p.at("guide").at("source"), "shot:" + dir.file("paint.png"));
  EXPECT_EQ(p.at("size").at("width"), 48);
  EXPECT_EQ(p.at("size").at("height"), 32);
  EXPECT_FALSE(p.at("parameters").contains("unseen_value"));  // at their defaults: left out
  ASSERT_TRUE(p.contains("view"));
  const render::LightViewFile v = render::light_view_from_json(p.at("view").dump(), "view");
  EXPECT_EQ(v.pixels_width, 48);
  EXPECT_EQ(v.pixels_height, 32);
  EXPECT_EQ(v.image, "m.png");  // the mask it frames (its file name)
  EXPECT_NEAR(v.frame.height / v.frame.width, 32.0 / 48.0, 1e-5);
  // The same bytes at one thread.
  const std::string bytes = test::read_file(dir.file("p.json"));
  a.insert(a.end(), {"--threads", "1"});
  ASSERT_EQ(pattern(a).exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("p.json")), bytes);
  // [pattern] unseen_value / unseen_weight from --config are recorded.
  test::write_file(dir.file("c.toml"), "[pattern]\nunseen_value = 0.25\nunseen_weight = 0.5\n");
  auto c = good("q.json");
  c.insert(c.end(), {"--config", dir.file("c.toml")});
  ASSERT_EQ(pattern(c).exit_code, 0);
  const nlohmann::json q = nlohmann::json::parse(test::read_file(dir.file("q.json")));
  EXPECT_EQ(q.at("parameters").at("unseen_value"), 0.25);
  EXPECT_EQ(q.at("parameters").at("unseen_weight"), 0.5);
}

TEST_F(CliPatternShot, RenderAppliesTheRecordedPlane) {
  auto a = good();
  a.insert(a.end(), {"--mask", dir.file("m.png")});
  ASSERT_EQ(pattern(a).exit_code, 0);
  const std::string scene = dir.file("scene.toml");
  const auto r1 = run_chiaro({"render", scene, "-q", "--pattern", dir.file("p.json"), "-o", dir.file("a.exr")});
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  // --mask with --pattern: that image on the recorded plane (the pattern's own mask: the same bytes).
  const auto r2 = run_chiaro({"render", scene, "-q", "--pattern", dir.file("p.json"), "--mask", dir.file("m.png"), "-o",
                              dir.file("b.exr")});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(read_image(dir.file("a.exr")).pixels, read_image(dir.file("b.exr")).pixels);
  // --mask alone lights the scene's own plane (another frame): another picture.
  const auto r3 = run_chiaro({"render", scene, "-q", "--mask", dir.file("m.png"), "-o", dir.file("c.exr")});
  ASSERT_EQ(r3.exit_code, 0) << r3.err;
  EXPECT_NE(read_image(dir.file("a.exr")).pixels, read_image(dir.file("c.exr")).pixels);
  // A scene that sets another plane: the recorded one is used, with a warning.
  test::write_file(dir.file("plane.toml"), test::scene_toml("centre = [0, 0, 0]\nplane_width = 7", true, 32, 18));
  const auto r4 = run_chiaro({"render", dir.file("plane.toml"), "--pattern", dir.file("p.json"), "-o", dir.file("d.exr")});
  ASSERT_EQ(r4.exit_code, 0) << r4.err;
  EXPECT_TRUE(contains(r4.err, "warning: ")) << r4.err;
  EXPECT_TRUE(contains(r4.err, "not used")) << r4.err;
  EXPECT_EQ(read_image(dir.file("a.exr")).pixels, read_image(dir.file("d.exr")).pixels);
}

TEST_F(CliPatternShot, RenderRefusesAnotherSunAMaskOfAnotherAspectAndNoMask) {
  ASSERT_EQ(pattern(good()).exit_code, 0);
  const std::string scene = dir.file("scene.toml"), p = dir.file("p.json");
  write_image(dir.file("square.png"), Image(16, 16, 1, 1.0f));
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--sun-direction", "0,1,0"}, "fitted for the sun direction"},
      {{"--mask", dir.file("square.png")}, "recorded mask plane"},
      {{"--no-mask"}, "--pattern and --no-mask"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> a{"render", scene, "-q", "--pattern", p, "-o", dir.file("x.exr")};
    a.insert(a.end(), c.args.begin(), c.args.end());
    const auto r = run_chiaro(a);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_TRUE(contains(r.err, c.says)) << c.says << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.exr")));
}

TEST_F(CliPatternShot, BadInputNamesTheFlag) {
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::string s = dir.file("scene.toml"), o = dir.file("p.json");
  write_image(dir.file("wide.png"), Image(64, 20, 1, 0.5f));
  test::write_file(dir.file("dense.toml"), test::scene_toml("density = 0.5", true, 32, 18));
  test::write_file(dir.file("c.toml"), "[pattern]\nunseen_value = -0.5\n");
  const std::vector<Case> cases = {
      {{"--scene", s, "--shot", dir.file("paint.png"), "--camera", "nope", "-o", o}, "--camera"},
      {{"--scene", s, "--camera", "main", "-o", o}, "--camera names the camera of --shot"},
      {{"--scene", s, "--shot", dir.file("none.png"), "-o", o}, "--shot"},
      {{"--scene", s, "--shot", dir.file("wide.png"), "-o", o}, "aspect"},
      {{"--scene", s, "--shot", dir.file("paint.png"), "--guide", dir.file("paint.png"), "-o", o}, "--guide and --shot"},
      {{"--scene", s, "--shot", dir.file("paint.png"), "--continue", o, "-o", o}, "--continue and --shot"},
      {{"--scene", dir.file("dense.toml"), "--shot", dir.file("paint.png"), "-o", o}, "sun.density"},
      {{"--scene", s, "--shot", dir.file("paint.png"), "-o", dir.file("paint.png")}, "--shot"},
      {{"--scene", s, "--shot", dir.file("paint.png"), "--config", dir.file("c.toml"), "-o", o}, "unseen_value"},
      {{"--from", o, "--shot", dir.file("paint.png"), "--mask", dir.file("m.png")}, "--shot"},
  };
  for (const Case& c : cases) {
    const auto r = pattern(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_TRUE(contains(r.err, c.says)) << c.says << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(o));
}

TEST_F(CliPatternShot, ContinueMakesTheShotsGuideAgain) {
  // Fit 8 iterations, continue to 16: the same bytes as 16 at once (the guide and weight made
  // again from the recorded scene, camera and painting).
  auto a = good();
  a.insert(a.end(), {"--mask", dir.file("m.png")});
  ASSERT_EQ(pattern(a).exit_code, 0);
  const nlohmann::json p = nlohmann::json::parse(test::read_file(dir.file("p.json")));
  ASSERT_TRUE(p.contains("shot"));
  EXPECT_EQ(p.at("shot").at("scene"), dir.file("scene.toml"));
  EXPECT_EQ(p.at("shot").at("camera"), "main");
  EXPECT_EQ(p.at("shot").at("painting"), dir.file("paint.png"));
  EXPECT_FALSE(p.at("shot").at("painting_hash").get<std::string>().empty());
  const std::vector<std::string> common{"pattern", "-q", "--no-timing", "--candidates", "2", "--max-iterations", "16",
                                        "--mask", dir.file("m.png")};
  auto full = common;
  full.insert(full.end(), {"--scene", dir.file("scene.toml"), "--camera", "main", "--shot", dir.file("paint.png"),
                           "--size", "48x32", "-o", dir.file("full.json")});
  ASSERT_EQ(run_chiaro(full).exit_code, 0);
  auto cont = common;
  cont.insert(cont.end(), {"--continue", dir.file("p.json"), "-o", dir.file("c.json")});
  const auto r = run_chiaro(cont);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(dir.file("c.json")), test::read_file(dir.file("full.json")));
}

TEST_F(CliPatternShot, ContinueRefusesAChangedShot) {
  ASSERT_EQ(pattern(good()).exit_code, 0);
  const std::string p = dir.file("p.json");
  const auto cont = [&](std::vector<std::string> extra) {
    std::vector<std::string> a{"pattern", "-q", "--max-iterations", "12", "--continue", p, "-o", dir.file("c.json")};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_chiaro(a);
  };
  const auto refused = [&](const test::RunResult& r, const std::string& says) {
    EXPECT_EQ(r.exit_code, 2) << says << ": " << r.err;
    EXPECT_TRUE(contains(r.err, says)) << says << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("c.json"))) << says;
  };
  test::write_file(dir.file("other.toml"), test::scene_toml("", true, 32, 18));
  refused(cont({"--scene", dir.file("other.toml")}), "the shot was fitted in the scene");
  refused(cont({"--guide", dir.file("paint.png")}), "--guide cannot replace it");
  test::write_file(dir.file("c.toml"), "[pattern]\nunseen_value = 0.9\nunseen_weight = 0.5\n");
  refused(cont({"--config", dir.file("c.toml")}), "the shot pulled back again gives another");
  // The painting changed (or gone), the scene changed.
  const std::string paint = test::read_file(dir.file("paint.png"));
  write_image(dir.file("paint.png"), Image(64, 36, 1, 0.25f));
  refused(cont({}), "painting '" + dir.file("paint.png") + "' has changed");
  std::filesystem::remove(dir.file("paint.png"));
  refused(cont({}), "is not there");
  test::write_file(dir.file("paint.png"), paint);
  test::write_file(dir.file("scene.toml"), test::read_file(dir.file("scene.toml")) + "\n# edited\n");
  refused(cont({}), "scene '" + dir.file("scene.toml") + "' has changed");
  // A shot fit without its record (an older chiaro's): refused, naming what is missing.
  nlohmann::json j = nlohmann::json::parse(test::read_file(p));
  j.erase("shot");
  test::write_file(p, j.dump(1));
  refused(cont({}), "without the \"shot\" record");
}
