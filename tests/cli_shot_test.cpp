// End-to-end tests of `chiaro shot` (docs/shot.md): outputs, the view file, bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "chiaro/core/image.h"
#include "chiaro/render/light_view_file.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;

namespace {

class CliShot : public test::ShotSceneTest {
 protected:
  test::RunResult shot(std::vector<std::string> extra) {
    std::vector<std::string> a{"shot", dir.file("scene.toml"), "-q"};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_chiaro(a);
  }
  std::vector<std::string> good() const {
    return {"--painting", dir.file("paint.png"), "--size", "24x16", "-o", dir.file("g.exr"),
            "--weight-out", dir.file("w.exr"), "--view-out", dir.file("view.json")};
  }
};

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_F(CliShot, WritesTheGuideTheWeightAndTheView) {
  const auto r = shot(good());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image g = read_image(dir.file("g.exr")), w = read_image(dir.file("w.exr"));
  ASSERT_EQ(g.width, 24);
  ASSERT_EQ(g.height, 16);
  ASSERT_EQ(g.channels, 1);
  ASSERT_EQ(w.channels, 1);
  ASSERT_EQ(g.channel_names, std::vector<std::string>{"Y"});
  double n = 0;
  float lo = 1, hi = 0;
  for (std::size_t k = 0; k < g.pixels.size(); ++k) {
    n += w.pixels[k];
    lo = std::min(lo, g.pixels[k]);
    hi = std::max(hi, g.pixels[k]);
    EXPECT_GE(w.pixels[k], 0.0f);
  }
  EXPECT_GT(n, 100.0);  // camera pixels, of 32 x 18
  EXPECT_LE(n, 32.0 * 18.0 * 1.02 + 1);
  EXPECT_LT(lo, 0.1f);  // both halves of the painting reach the mask
  EXPECT_GT(hi, 0.9f);
  const render::LightViewFile v = render::load_light_view(dir.file("view.json"));
  EXPECT_EQ(v.pixels_width, 24);
  EXPECT_EQ(v.pixels_height, 16);
  EXPECT_EQ(v.image, "g.exr");
  EXPECT_NEAR(v.frame.height / v.frame.width, 16.0 / 24.0, 1e-5);
  // The same bytes again (and at one thread).
  const std::string bytes = test::read_file(dir.file("g.exr"));
  auto again = good();
  again.insert(again.end(), {"--threads", "1"});
  ASSERT_EQ(shot(again).exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("g.exr")), bytes);
}

TEST_F(CliShot, BadInputNamesTheFlag) {
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::string p = dir.file("paint.png"), g = dir.file("g.exr"), w = dir.file("w.exr");
  write_image(dir.file("wide.png"), Image(64, 20, 1, 0.5f));
  const std::vector<Case> cases = {
      {{"--size", "24x16", "-o", g, "--weight-out", w}, "--painting"},
      {{"--painting", p, "-o", g, "--weight-out", w}, "--size"},
      {{"--painting", p, "--size", "24x16", "--weight-out", w}, "-o"},
      {{"--painting", p, "--size", "24x16", "-o", g}, "--weight-out"},
      {{"--painting", p, "--size", "24x16", "-o", dir.file("g.png"), "--weight-out", w}, "-o"},
      {{"--painting", p, "--size", "24x16", "-o", g, "--weight-out", w, "--view-out", dir.file("v.txt")}, "--view-out"},
      {{"--painting", dir.file("none.png"), "--size", "24x16", "-o", g, "--weight-out", w}, "--painting"},
      {{"--painting", dir.file("wide.png"), "--size", "24x16", "-o", g, "--weight-out", w}, "aspect"},
      {{"--painting", p, "--size", "0x16", "-o", g, "--weight-out", w}, "--size"},
      {{"--painting", p, "--size", "24x16", "-o", g, "--weight-out", g}, "--weight-out"},
      {{"--painting", p, "--size", "24x16", "-o", p, "--weight-out", w}, "-o"},
      {{"--painting", p, "--size", "24x16", "-o", g, "--weight-out", w, "--camera", "nope"}, "--camera"},
      {{"--painting", p, "--size", "24x16", "-o", g, "--weight-out", w, "--unseen-value", "2"}, "--unseen-value"},
      {{"--painting", p, "--size", "24x16", "-o", g, "--weight-out", w, "--max-memory", "0.00001"}, "--max-memory"},
  };
  for (const Case& c : cases) {
    const auto r = shot(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_TRUE(contains(r.err, c.says)) << c.says << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(g));
  EXPECT_FALSE(std::filesystem::exists(w));
}

TEST_F(CliShot, AGoboThatChangesTheLightFractionIsRefused) {
  test::write_file(dir.file("dense.toml"), test::scene_toml("density = 0.5", true, 32, 18));
  auto a = good();
  a.insert(a.begin(), {"shot", dir.file("dense.toml"), "-q"});
  const auto r = run_chiaro(a);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "sun.density")) << r.err;
}
