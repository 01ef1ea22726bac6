// `chiaro pattern --shot --objective soft` (docs/shot.md "Grey paintings"): the soft
// objective fitted through a shot's pull-back, its z weighted by the pull-back's n, and the
// soft mask it writes the one `chiaro soften` of the pattern alone renders.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "chiaro/core/image.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;

TEST(CliPatternShotSoft, FitsAGreyPaintingWithTheShotsWeightsThroughItsSoftMask) {
  test::TempDir dir;
  // No [sun] plane: the plane is framed on the camera, and the blur is sized on it (not on the
  // scene's default plane_width of 8).
  test::write_file(dir.file("scene.toml"), test::scene_toml("", true, 32, 18));
  Image paint(64, 36, 3, 0.0f);  // grey: 0.3 on the left, 0.8 on the right
  for (int y = 0; y < 36; ++y) {
    for (int x = 0; x < 64; ++x) {
      for (int c = 0; c < 3; ++c) paint.at(x, y, c) = x < 32 ? 0.3f : 0.8f;
    }
  }
  write_image(dir.file("paint.png"), paint);
  // One layer: a disk of 2 * 40 * tan(0.53 deg / 2) * 48 / (the plane's width) px.
  test::write_file(dir.file("soft.toml"), "[soften]\n[[soften.layer]]\ndistance = 40.0\nshare = 1.0\n");
  auto fit = [&](const std::string& threads) {
    return run_chiaro({"pattern", "-q", "--no-timing", "--max-iterations", "8", "--candidates", "2", "--scene",
                       dir.file("scene.toml"), "--camera", "main", "--shot", dir.file("paint.png"), "--size", "48x32",
                       "--objective", "soft", "--config", dir.file("soft.toml"), "--threads", threads, "-o",
                       dir.file("p.json"), "--soft-mask", dir.file("s.exr")});
  };
  const auto r = fit("2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string bytes = test::read_file(dir.file("p.json")), mask_bytes = test::read_file(dir.file("s.exr"));
  const nlohmann::json p = nlohmann::json::parse(bytes);
  EXPECT_EQ(p.at("parameters").at("objective"), "soft");
  EXPECT_TRUE(p.contains("view"));
  ASSERT_EQ(p.at("soften").at("layer").size(), 1u);
  EXPECT_EQ(p.at("soften").at("layer")[0].at("distance"), 40.0);
  // The soft objective's blur was sized on the recorded plane, and the file records it so.
  EXPECT_EQ(p.at("soften").at("plane_width").get<double>(), p.at("view").at("width").get<double>());
  EXPECT_NE(p.at("view").at("width").get<double>(), 8.0);
  // The same bytes at one thread.
  ASSERT_EQ(fit("1").exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("p.json")), bytes);
  EXPECT_EQ(test::read_file(dir.file("s.exr")), mask_bytes);
  // The recorded z is the pull-back's: sum n |G - M| / sum n over the soft mask M written
  // (chiaro shot's guide and weight map, the unseen texels filled alike), not the unweighted mean.
  const auto s = run_chiaro({"shot", dir.file("scene.toml"), "--camera", "main", "--painting", dir.file("paint.png"),
                             "--size", "48x32", "-o", dir.file("g.exr"), "--weight-out", dir.file("w.exr"), "-q"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const Image g = read_image(dir.file("g.exr")), w = read_image(dir.file("w.exr")), m = read_image(dir.file("s.exr"));
  ASSERT_EQ(m.width, 48);
  ASSERT_EQ(m.height, 32);
  double num = 0, den = 0, plain = 0;
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 48; ++x) {
      const double e = std::abs(double(g.at(x, y)) - double(m.at(x, y)));
      num += double(w.at(x, y)) * e;
      den += double(w.at(x, y));
      plain += e / (48.0 * 32.0);
    }
  }
  const double z = p.at("result").at("z").get<double>();
  EXPECT_NEAR(z, num / den, 0.004) << "unweighted " << plain;
  EXPECT_GT(std::abs(z - plain), 0.01) << "weighted " << num / den;
  // chiaro soften of the pattern alone renders the same soft mask; render lights the shot through it.
  const auto so = run_chiaro({"soften", dir.file("p.json"), "-q", "-o", dir.file("t.exr")});
  ASSERT_EQ(so.exit_code, 0) << so.err;
  const Image t = read_image(dir.file("t.exr"));
  ASSERT_EQ(t.pixels.size(), m.pixels.size());
  for (std::size_t i = 0; i < t.pixels.size(); ++i) ASSERT_NEAR(t.pixels[i], m.pixels[i], 1e-6) << i;
  // So does soften with the --config alone (its plane_width 8 yields to the recorded plane's).
  const auto sc = run_chiaro({"soften", dir.file("p.json"), "-q", "--config", dir.file("soft.toml"), "-o", dir.file("u.exr")});
  ASSERT_EQ(sc.exit_code, 0) << sc.err;
  EXPECT_EQ(test::read_file(dir.file("u.exr")), test::read_file(dir.file("t.exr")));
  const auto rr = run_chiaro({"render", dir.file("scene.toml"), "-q", "--pattern", dir.file("p.json"), "--mask",
                              dir.file("s.exr"), "-o", dir.file("r.exr")});
  ASSERT_EQ(rr.exit_code, 0) << rr.err;
}
