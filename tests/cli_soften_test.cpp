// End-to-end tests of `chiaro soften` and `chiaro pattern --soft-mask`.
#include <gtest/gtest.h>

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
