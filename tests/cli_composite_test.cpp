// End-to-end tests of `chiaro composite`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "chiaro/core/image.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;

namespace {

Image byte_image(int w, int h, int c, unsigned seed) {
  Image im(w, h, c);
  unsigned s = seed * 2654435761u + 1u;
  for (float& v : im.pixels) {
    s = s * 1664525u + 1013904223u;
    v = float((s >> 24) & 0xffu) / 255.0f;
  }
  return im;
}

// Left third magenta, middle yellow (#ffff99), right cyan.
Image thirds_mask(int w, int h) {
  const float colours[3][3] = {{1, 0, 1}, {1, 1, 0.6f}, {0, 1, 1}};
  Image m(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) m.at(x, y, c) = colours[3 * x / w][c];
  return m;
}

double mean_abs_diff(const Image& a, const Image& b, int x0, int x1) {
  double s = 0.0;
  long n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < a.channels; ++c, ++n) s += std::fabs(double(a.at(x, y, c)) - double(b.at(x, y, c)));
  return s / double(n);
}

const char* kColours = "#ff00ff,#ffff99,#00ffff";

class CliComposite : public ::testing::Test {
 protected:
  test::TempDir dir;
  std::vector<Image> ex;
  std::vector<std::string> args;  // the three --exposure options
  void SetUp() override {
    for (int i = 0; i < 3; ++i) {
      ex.push_back(byte_image(192, 64, 3, unsigned(i + 1)));
      const std::string path = dir.file("e" + std::to_string(i) + ".png");
      write_image(path, ex.back());
      args.insert(args.end(), {"--exposure", path});
    }
    write_image(dir.file("mask.png"), thirds_mask(192, 64));
  }
  std::vector<std::string> with(std::vector<std::string> extra) const {
    std::vector<std::string> a{"composite"};
    a.insert(a.end(), args.begin(), args.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
};

}  // namespace

TEST_F(CliComposite, IndexMaskThirdsComeFromTheirExposures) {
  const auto r = run_chiaro(with({"--mask", dir.file("mask.png"), "--mask-colors", kColours, "-o", dir.file("out.png")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("composite: done"), std::string::npos) << r.err;
  const Image out = read_image(dir.file("out.png"));
  ASSERT_EQ(out.width, 192);
  ASSERT_EQ(out.height, 64);
  ASSERT_EQ(out.channels, 3);
  // The seams are at 64 and 128; 24 px from them the blend is its exposure.
  const int boxes[3][2] = {{0, 40}, {88, 104}, {152, 192}};
  for (int k = 0; k < 3; ++k) {
    const double own = mean_abs_diff(out, ex[std::size_t(k)], boxes[k][0], boxes[k][1]);
    EXPECT_LT(own, 2.0 / 255.0) << k;
    EXPECT_GT(mean_abs_diff(out, ex[std::size_t((k + 1) % 3)], boxes[k][0], boxes[k][1]), 0.2) << k;
  }
  // Alpha blending with a feather; 16-bit PNG and linear EXR outputs.
  ASSERT_EQ(run_chiaro(with({"--mask", dir.file("mask.png"), "--mask-colors", kColours, "--blend", "alpha", "--feather",
                             "3", "--depth", "16", "-o", dir.file("a.png"), "-q"}))
                .exit_code,
            0);
  const Image a = read_image(dir.file("a.png"));
  EXPECT_LT(mean_abs_diff(a, ex[0], 0, 40), 1.0 / 255.0);
  ASSERT_EQ(run_chiaro(with({"--mask", dir.file("mask.png"), "--mask-colors", kColours, "-o", dir.file("l.exr"), "-q"}))
                .exit_code,
            0);
  const Image lin = read_image(dir.file("l.exr"));
  // EXR holds linear values: 0.5 encoded is about 0.214 linear.
  const float e = ex[0].at(5, 5, 0);
  const float expect = e <= 0.04045f ? e / 12.92f : std::pow((e + 0.055f) / 1.055f, 2.4f);
  EXPECT_NEAR(lin.at(5, 5, 0), expect, 0.01f);
}

TEST_F(CliComposite, SameBitsForAnyThreadCount) {
  // Float EXR pixels compared bit for bit (the EXR header holds a capture date).
  std::vector<float> first;
  for (const char* t : {"1", "2", "3"}) {
    const std::string out = dir.file(std::string("t") + t + ".exr");
    const auto r = run_chiaro(
        with({"--mask", dir.file("mask.png"), "--mask-colors", kColours, "--feather", "2", "--threads", t, "-o", out, "-q"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Image im = read_image(out);
    if (first.empty()) {
      first = im.pixels;
    } else {
      ASSERT_EQ(im.pixels.size(), first.size());
      EXPECT_EQ(std::memcmp(im.pixels.data(), first.data(), first.size() * sizeof(float)), 0) << t << " threads";
    }
  }
  EXPECT_EQ(first.size(), 192u * 64u * 3u);
}

TEST_F(CliComposite, GreyWeightMasks) {
  // Exposure 0 left of x = 96, exposure 2 right of it; exposure 1 nowhere.
  Image w0(192, 64, 1, 0.0f), w1(192, 64, 1, 0.0f), w2(192, 64, 1, 0.0f);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 192; ++x) (x < 96 ? w0 : w2).at(x, y) = 1.0f;
  write_image(dir.file("w0.png"), w0);
  write_image(dir.file("w1.png"), w1);
  write_image(dir.file("w2.png"), w2);
  const auto r = run_chiaro(
      with({"--weights", dir.file("w0.png"), dir.file("w1.png"), dir.file("w2.png"), "-o", dir.file("out.png"), "-q"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const Image out = read_image(dir.file("out.png"));
  EXPECT_LT(mean_abs_diff(out, ex[0], 0, 64), 2.0 / 255.0);
  EXPECT_LT(mean_abs_diff(out, ex[2], 128, 192), 2.0 / 255.0);
}

TEST_F(CliComposite, BadInputs) {
  test::TempDir out;
  const std::string o = out.file("out.png");
  auto bad = [&](const std::vector<std::string>& a, const std::string& names) {
    const auto r = run_chiaro(a);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(test::line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << "expected '" << names << "' in: " << r.err;
    EXPECT_TRUE(out.entries().empty()) << r.err;
  };
  const std::string mask = dir.file("mask.png");
  // Fewer than two exposures.
  bad({"composite", "--exposure", dir.file("e0.png"), "--mask", mask, "-o", o}, "at least two --exposure");
  // Size mismatch: every file with its size.
  write_image(dir.file("small.png"), byte_image(50, 40, 3, 9));
  bad({"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("small.png"), "--mask", mask, "-o", o},
      dir.file("e0.png") + " 192x64, " + dir.file("small.png") + " 50x40");
  // A mask colour not in the list (the default colours are red, green, blue).
  bad(with({"--mask", mask, "-o", o}), "12288 pixel(s) match none of the mask colours #ff0000,#00ff00,#0000ff");
  bad(with({"--mask", mask, "--mask-colors", "#ff00ff,#ffff99,#000000", "-o", o}), "4096 pixel(s) match none");
  // Corrupt and missing images.
  test::write_file(dir.file("corrupt.png"), "\x89PNG\r\n\x1a\n this is not a png");
  bad({"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("corrupt.png"), "--mask", mask,
       "--mask-colors", "#ff00ff,#ffff99", "-o", o},
      "corrupt.png");
  bad(with({"--mask", dir.file("corrupt.png"), "--mask-colors", kColours, "-o", o}), "corrupt.png");
  const std::string png = test::read_file(dir.file("e1.png"));  // a valid header, truncated pixels
  test::write_file(dir.file("truncated.png"), png.substr(0, png.size() / 2));
  bad({"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("truncated.png"), "--mask", mask,
       "--mask-colors", "#ff00ff,#ffff99", "--mask-tolerance", "2", "-o", o},
      "truncated.png");
  bad(with({"--mask", dir.file("nope.png"), "--mask-colors", kColours, "-o", o}), "nope.png': no such file");
  bad({"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("missing.jpg"), "--mask", mask, "-o", o},
      "missing.jpg");
  // Weights that sum to zero somewhere: how many pixels and where.
  Image w0(192, 64, 1, 1.0f), wz(192, 64, 1, 0.0f);
  for (int y = 10; y < 20; ++y)
    for (int x = 30; x < 40; ++x) w0.at(x, y) = 0.0f;
  write_image(dir.file("w0.png"), w0);
  write_image(dir.file("wz.png"), wz);
  bad(with({"--weights", dir.file("w0.png"), dir.file("wz.png"), dir.file("wz.png"), "-o", o}),
      "sum to zero at 100 pixel(s) of the 192x64 output, within x 30..39, y 10..19");
  // Options.
  bad(with({"--mask", mask, "--mask-colors", kColours, "--blend", "laplace", "-o", o}), "--blend 'laplace'");
  bad(with({"--mask", mask, "--mask-colors", "#ff00ff;#ffff99", "-o", o}), "--mask-colors");
  bad(with({"--mask", mask, "--mask-colors", "#ff00ff,#ffff99", "-o", o}), "--mask-colors: 2 colour(s) for 3");
  bad(with({"--weights", dir.file("w0.png"), dir.file("wz.png"), "-o", o}), "--weights: 2 weight mask(s) for 3");
  bad(with({"--mask", mask, "--weights", dir.file("w0.png"), dir.file("wz.png"), dir.file("wz.png"), "-o", o}),
      "not both");
  bad(with({"-o", o}), "give a --mask");
  bad(with({"--mask", mask, "--mask-colors", kColours, "--normalize-exposure", "-o", o}), "has no EXIF ExposureTime");
  bad(with({"--mask", mask, "--mask-colors", kColours, "-o", out.file("out.bmpx")}), "out.bmpx");
  bad(with({"--mask", mask, "--mask-colors", kColours, "--depth", "12", "-o", o}), "--depth");
  EXPECT_TRUE(out.entries().empty());
}

TEST(CliCompositeRealData, SeaRockThirds) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  test::TempDir dir;
  const std::string base = data + "/exposures/SeaRock/SeaRock";
  std::vector<Image> ex;
  for (int i = 1; i <= 3; ++i) ex.push_back(read_image(base + std::to_string(i) + ".jpg"));
  write_image(dir.file("mask.png"), thirds_mask(1080, 720));
  const auto r = run_chiaro({"composite", "--exposure", base + "1.jpg", "--exposure", base + "2.jpg", "--exposure",
                             base + "3.jpg", "--mask", dir.file("mask.png"), "--mask-colors", kColours, "-o",
                             dir.file("out.jpg"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image out = read_image(dir.file("out.jpg"));
  ASSERT_EQ(out.width, 1080);
  const int boxes[3][2] = {{0, 240}, {480, 600}, {840, 1080}};
  for (int k = 0; k < 3; ++k) {
    const double own = mean_abs_diff(out, ex[std::size_t(k)], boxes[k][0], boxes[k][1]);
    EXPECT_LT(own, 4.0 / 255.0) << k;  // JPEG output: a little compression noise
    for (int j = 0; j < 3; ++j) {
      if (j != k) {
        EXPECT_GT(mean_abs_diff(out, ex[std::size_t(j)], boxes[k][0], boxes[k][1]), 2 * own) << k << j;
      }
    }
  }
}
