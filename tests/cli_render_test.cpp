// End-to-end tests of `chiaro render` and `chiaro lightview`.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "chiaro/core/image.h"
#include "cli_run_util.h"
#include "helpers.h"
#include "render_fixtures.h"

using namespace chiaro;
using test::run_chiaro;

namespace {

const std::string kScene =
    test::scene_toml("plane_width = 6\nmask = \"sun_mask.png\"", /*box=*/true, 48, 32, test::top_camera_toml(6));
class CliRender : public ::testing::Test {
 protected:
  test::TempDir dir;
  void SetUp() override {
    test::write_file(dir.file("scene.toml"), kScene);
    write_image(dir.file("sun_mask.png"), Image(16, 16, 1, 1.0f));
    for (int f = 1; f <= 3; ++f) {
      write_image(dir.file("m." + std::string("000") + std::to_string(f) + ".png"), Image(16, 16, 1, 0.25f * float(f)));
    }
  }
  test::RunResult render(std::vector<std::string> extra) {
    std::vector<std::string> a{"render", dir.file("scene.toml"), "-q"};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_chiaro(a);
  }
};

float channel(const Image& img, const std::string& name, int x, int y) {
  const int c = channel_index(img, name);
  EXPECT_GE(c, 0) << name;
  return c < 0 ? -1.0f : img.at(x, y, c);
}

}  // namespace

TEST_F(CliRender, BuiltInSceneToPngAndExr) {
  const auto r = run_chiaro({"render", "--size", "64x36", "--spp", "2", "-q", "-o", dir.file("b.png")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image png = read_image(dir.file("b.png"));
  EXPECT_EQ(png.width, 64);
  EXPECT_EQ(png.channels, 3);
  ASSERT_EQ(run_chiaro({"render", "--size", "64x36", "--spp", "2", "-q", "-o", dir.file("b.exr")}).exit_code, 0);
  const Image exr = read_image(dir.file("b.exr"));
  for (const char* layer : {"beauty.R", "sun.R", "sun_unmasked.R", "mask.R", "albedo.R", "N.X", "Z", "gobo_uv.R", "gobo_uv.B"}) {
    EXPECT_GE(channel_index(exr, layer), 0) << layer;
  }
  // The PNG is the sRGB encoding of the EXR's beauty.
  const float lin = channel(exr, "beauty.R", 32, 30);
  const float enc = lin <= 0.0031308f ? lin * 12.92f : 1.055f * std::pow(lin, 1 / 2.4f) - 0.055f;
  EXPECT_NEAR(png.at(32, 30, 0), enc, 1.0f / 255 + 1e-4f);
}

TEST_F(CliRender, MaskSequenceFramesSkipExistingAndSameBytes) {
  ASSERT_EQ(render({"--mask", dir.file("m.####.png"), "--frames", "1-3", "-o", dir.file("full/b.####.exr")}).exit_code, 0);
  for (int f = 1; f <= 3; ++f) {
    const Image img = read_image(dir.file("full/b.000" + std::to_string(f) + ".exr"));
    // The sun is masked by frame f's uniform value 0.25 f (as stored in 8 bits).
    const float m = float(std::lround(0.25f * float(f) * 255.0f)) / 255.0f;
    EXPECT_NEAR(channel(img, "mask.R", 24, 28), m, 1e-6f) << f;
    const float unmasked = channel(img, "sun_unmasked.G", 24, 28);
    EXPECT_GT(unmasked, 0.05f);
    EXPECT_NEAR(channel(img, "sun.G", 24, 28), m * unmasked, 1e-6f);
    EXPECT_EQ(channel(img, "gobo_uv.B", 24, 28), 1.0f);  // every sample there looked the mask up
  }
  // A second run of frame 2 alone, another thread count: the same bytes.
  ASSERT_EQ(render({"--mask", dir.file("m.%04d.png"), "--frames", "2", "--threads", "1", "-o", dir.file("part/b.####.exr")})
                .exit_code,
            0);
  EXPECT_EQ(test::read_file(dir.file("part/b.0002.exr")), test::read_file(dir.file("full/b.0002.exr")));
  EXPECT_EQ(test::entries_count(dir.file("part")), 1);
  // Existing frames are kept unless --overwrite.
  test::write_file(dir.file("full/b.0002.exr"), "placeholder");
  ASSERT_EQ(render({"--mask", dir.file("m.####.png"), "--frames", "1-3", "-o", dir.file("full/b.####.exr")}).exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("full/b.0002.exr")), "placeholder");
  ASSERT_EQ(render({"--mask", dir.file("m.####.png"), "--frames", "2", "--overwrite", "-o", dir.file("full/b.####.exr")})
                .exit_code,
            0);
  EXPECT_EQ(test::read_file(dir.file("full/b.0002.exr")), test::read_file(dir.file("part/b.0002.exr")));
}

TEST_F(CliRender, CameraSelectionAndSceneMask) {
  ASSERT_EQ(render({"--camera", "top", "-o", dir.file("top.exr")}).exit_code, 0);
  ASSERT_EQ(render({"-o", dir.file("main.exr")}).exit_code, 0);
  const Image top = read_image(dir.file("top.exr")), main = read_image(dir.file("main.exr"));
  // From the top, the box's top face (depth 4) is at the centre; the ground is 5 away.
  EXPECT_NEAR(channel(top, "Z", 24, 16), 4.0f, 1e-3f);
  EXPECT_NEAR(channel(top, "Z", 2, 2), 5.0f, 1e-3f);
  EXPECT_NE(test::read_file(dir.file("top.exr")), test::read_file(dir.file("main.exr")));
  EXPECT_NEAR(channel(main, "mask.R", 24, 28), 1.0f, 1e-6f);  // the scene's white mask
}

TEST_F(CliRender, IdMaskAndSunDirectionOverride) {
  ASSERT_EQ(render({"--camera", "top", "--id-mask", dir.file("ids.png"), "-o", dir.file("top.png")}).exit_code, 0);
  const Image ids = read_image(dir.file("ids.png"));
  ASSERT_EQ(ids.width, 48);
  // The box (object 1) is green at the centre, the ground (object 0) red at the corner.
  EXPECT_EQ(ids.at(24, 16, 0), 0.0f);
  EXPECT_EQ(ids.at(24, 16, 1), 1.0f);
  EXPECT_EQ(ids.at(1, 1, 0), 1.0f);
  EXPECT_EQ(ids.at(1, 1, 1), 0.0f);
  for (float v : ids.pixels) EXPECT_TRUE(v == 0.0f || v == 1.0f) << v;  // not antialiased
  ASSERT_EQ(render({"--camera", "top", "--sun-direction", "1,0.5,0", "-o", dir.file("low.png")}).exit_code, 0);
  EXPECT_NE(test::read_file(dir.file("low.png")), test::read_file(dir.file("top.png")));
  const auto r = render({"--sun-direction", "0,-1,0", "-o", dir.file("bad.png")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--sun-direction"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.png")));
}

TEST_F(CliRender, LightViewFramesTheMaskPlaneAndWritesItsFrame) {
  const auto r = run_chiaro({"lightview", dir.file("scene.toml"), "-q", "-o", dir.file("view.png")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image view = read_image(dir.file("view.png"));
  EXPECT_EQ(view.width, 16);  // the scene mask's size
  EXPECT_EQ(view.height, 16);
  const auto j = nlohmann::json::parse(test::read_file(dir.file("view.json")));
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["pixels"][0], 16);
  EXPECT_DOUBLE_EQ(j["width"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(j["height"].get<double>(), 6.0);
  const double dx = j["sun_direction"][0], dy = j["sun_direction"][1], dz = j["sun_direction"][2];
  EXPECT_NEAR(dx * dx + dy * dy + dz * dz, 1.0, 1e-6);
  EXPECT_NEAR(dy / dx, 5.0, 1e-4);
  // Another size of the same aspect; a size of another aspect is refused.
  ASSERT_EQ(run_chiaro({"lightview", dir.file("scene.toml"), "-q", "--size", "40x40", "-o", dir.file("v40.exr")}).exit_code, 0);
  EXPECT_EQ(read_image(dir.file("v40.exr")).width, 40);
  const auto bad = run_chiaro({"lightview", dir.file("scene.toml"), "-q", "--size", "40x20", "-o", dir.file("bad.png")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("expected 40x40"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.png")));
  // The built-in scene works without a file.
  ASSERT_EQ(run_chiaro({"lightview", "-q", "--size", "32x32", "-o", dir.file("builtin.png")}).exit_code, 0);
}

TEST_F(CliRender, BadInputExitsTwoAndWritesNothing) {
  test::TempDir out;
  auto bad = [&](const std::vector<std::string>& a, const std::string& says) {
    test::expect_bad_input(run_chiaro(a), says, out);
  };
  const std::string scene = dir.file("scene.toml");
  bad({"render", scene, "--camera", "nope", "-o", out.file("b.png")}, "no camera named 'nope' (cameras: main, top)");
  bad({"render", scene, "--mask", dir.file("m.####.png"), "-o", out.file("b.png")}, "--frames");
  bad({"render", scene, "--mask", dir.file("m.####.png"), "--frames", "1-4", "-o", out.file("b.####.png")},
      "(frame 4): no such file");
  bad({"render", scene, "--frames", "1-2", "-o", out.file("b.png")}, "frame");
  bad({"render", scene, "--spp", "0", "-o", out.file("b.png")}, "--spp");
  bad({"render", scene, "-o", out.file("b.gif")}, "use a .png");
  bad({"render", dir.file("missing.toml"), "-o", out.file("b.png")}, "missing.toml");
  test::write_file(dir.file("k.toml"), std::string(kScene) + "\n[ambient]\ncolor = \"#ffffff\"\n");
  bad({"render", dir.file("k.toml"), "-o", out.file("b.png")}, "k.toml:35: ambient.color: unknown key");
  // A mask of the wrong aspect for a plane of fixed size says what it expected.
  std::string fixed = kScene;
  fixed.replace(fixed.find("plane_width = 6"), 15, "plane_width = 6\nplane_height = 3");
  test::write_file(dir.file("f.toml"), fixed);
  bad({"render", dir.file("f.toml"), "-o", out.file("b.png")}, "expected a mask of 16x8 pixels");
  bad({"lightview", scene, "--mask", dir.file("m.####.png"), "-o", out.file("v.png")}, "one mask frame");
}

TEST_F(CliRender, CtrlCWritesNoPartialFrame) {
  const pid_t pid = test::spawn_chiaro({"render", dir.file("scene.toml"), "--size", "2048x2048", "--spp", "64", "-o",
                                        dir.file("c/b.####.exr"), "--frames", "1-50"},
                                       dir);
  for (int i = 0; i < 600 && test::read_file(dir.file("spawn.stderr")).find("render: ") == std::string::npos; ++i) {
    ::usleep(100 * 1000);
  }
  ::usleep(300 * 1000);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(test::wait_exit_code(pid), 130) << test::read_file(dir.file("spawn.stderr"));
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("c"), ec)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.rfind("b.", 0), 0u) << "temporary file left: " << name;
  }
}
