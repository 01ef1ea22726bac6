#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "chiaro/core/exr.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/huge_pages.h"
#include "chiaro/core/image.h"
#include "chiaro/core/image_write.h"
#include "helpers.h"
#include "hostile_inputs.h"

using namespace chiaro;

namespace {

Image gradient(int w, int h, int c) {
  Image img(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) img.at(x, y, k) = float((x + 2 * y + 7 * k) % 17) / 16.0f;
  return img;
}

double max_abs_diff(const Image& a, const Image& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.channels, b.channels);
  double m = 0;
  for (std::size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i)
    m = std::max(m, double(std::abs(a.pixels[i] - b.pixels[i])));
  return m;
}

}  // namespace

TEST(Image, PngExrRoundTrips) {
  test::TempDir dir;
  const Image img = gradient(13, 7, 3);
  write_image(dir.file("a.png"), img);
  EXPECT_LE(max_abs_diff(read_image(dir.file("a.png")), img), 0.5 / 255 + 1e-6);
  write_image(dir.file("b.png"), img, PixelDepth::UInt16);
  EXPECT_LE(max_abs_diff(read_image(dir.file("b.png")), img), 0.5 / 65535 + 1e-6);
  Image hdr = img;
  hdr.at(3, 2, 1) = 17.25f;  // EXR keeps values above 1 exactly (float)
  write_image(dir.file("c.exr"), hdr);
  EXPECT_EQ(max_abs_diff(read_image(dir.file("c.exr")), hdr), 0.0);
  write_image(dir.file("d.tif"), img, PixelDepth::UInt16);
  EXPECT_LE(max_abs_diff(read_image(dir.file("d.tif")), img), 0.5 / 65535 + 1e-6);
  // Atomic writes leave nothing but the files themselves.
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.png", "b.png", "c.exr", "d.tif"}));
}

TEST(Image, ReadErrorsNameTheFile) {
  test::TempDir dir;
  auto message = [](const std::string& path) -> std::string {
    return test::error_of([&] { read_image(path); });
  };
  EXPECT_NE(message(dir.file("missing.png")).find("missing.png': no such file"), std::string::npos);
  test::write_file(dir.file("empty.png"), "");
  EXPECT_NE(message(dir.file("empty.png")).find("empty.png': file is empty"), std::string::npos);
  test::write_file(dir.file("corrupt.png"), "\x89PNG\r\n\x1a\n this is not really a png");
  EXPECT_NE(message(dir.file("corrupt.png")).find("corrupt.png"), std::string::npos);
  EXPECT_NE(message(dir.path().string()).find("is a directory"), std::string::npos);
}

TEST(Image, WriteErrors) {
  test::TempDir dir;
  const Image img = gradient(4, 4, 1);
  EXPECT_THROW(write_image(dir.file("no/such/folder/a.png"), img), Error);
  EXPECT_THROW(write_image(dir.file("a.bmpx"), img), Error);
  EXPECT_THROW(write_image(dir.file("a.png"), Image()), Error);
  EXPECT_TRUE(dir.entries().empty());
  EXPECT_THROW(require_writable(dir.file("no/such/folder/a.png")), Error);
  EXPECT_THROW(require_writable(dir.path().string()), Error);
  EXPECT_NO_THROW(require_writable(dir.file("ok.png")));
}

// A TIFF carries no time stamp (OpenImageIO writes the time in the DateTime tag, 306, unless told):
// the same content is the same bytes, a second later too. Reads the first IFD's tags.
TEST(Image, ATiffHasNoTimeStamp) {
  test::TempDir dir;
  for (const PixelDepth depth : {PixelDepth::UInt8, PixelDepth::Float}) {
    const std::string path = dir.file(depth == PixelDepth::Float ? "f.tif" : "b.tif");
    write_image(path, gradient(7, 5, 3), depth);
    const std::string bytes = test::read_file(path);
    ASSERT_GT(bytes.size(), 8u);
    ASSERT_EQ(bytes.substr(0, 4), std::string("II*\0", 4));  // little-endian TIFF
    const auto u16 = [&](std::size_t at) { return unsigned(std::uint8_t(bytes[at])) | unsigned(std::uint8_t(bytes[at + 1])) << 8; };
    const std::size_t ifd = u16(4) | std::size_t(u16(6)) << 16;
    ASSERT_LT(ifd + 2, bytes.size());
    bool width_read = false;
    for (unsigned i = 0; i < u16(ifd); ++i) {
      const std::size_t entry = ifd + 2 + 12 * i;
      ASSERT_LT(entry + 12, bytes.size());
      width_read |= u16(entry) == 256;  // ImageWidth: the IFD was read
      // DateTime: absent, or the empty string (its count is 1, the NUL).
      if (u16(entry) == 306) {
        EXPECT_EQ(u16(entry + 4) | u16(entry + 6) << 16, 1u) << path << " has a time stamp";
      }
    }
    EXPECT_TRUE(width_read);
  }
}

// A grey PNG (a mask, a weight) is written with its rows unfiltered (filter type 0 before
// every row of the inflated IDAT stream); a colour one keeps libpng's adaptive choice,
// which on this gradient picks other filters. Reads the chunks and inflates them by hand.
TEST(Image, AGreyPngsRowsAreUnfilteredAndAColourOnesAdaptive) {
  test::TempDir dir;
  const auto filters = [](const std::string& bytes, std::size_t row_bytes, int rows) {
    std::string idat;
    for (std::size_t at = 8; at + 12 <= bytes.size();) {
      const auto b = [&](std::size_t i) { return std::uint32_t(std::uint8_t(bytes[i])); };
      const std::uint32_t n = b(at) << 24 | b(at + 1) << 16 | b(at + 2) << 8 | b(at + 3);
      if (bytes.compare(at + 4, 4, "IDAT") == 0) idat += bytes.substr(at + 8, n);
      at += 12 + std::size_t(n);
    }
    std::string raw((row_bytes + 1) * std::size_t(rows), '\0');
    uLongf size = uLongf(raw.size());
    EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &size, reinterpret_cast<const Bytef*>(idat.data()),
                         uLong(idat.size())),
              Z_OK);
    EXPECT_EQ(std::size_t(size), raw.size());
    std::vector<int> types;
    for (int y = 0; y < rows; ++y) types.push_back(int(std::uint8_t(raw[std::size_t(y) * (row_bytes + 1)])));
    return types;
  };
  const int w = 40, h = 30;
  for (const PixelDepth depth : {PixelDepth::UInt8, PixelDepth::UInt16}) {
    const std::size_t sample = depth == PixelDepth::UInt8 ? 1 : 2;
    const std::string grey = dir.file("grey.png"), colour = dir.file("colour.png");
    write_image(grey, gradient(w, h, 1), depth);
    write_image(colour, gradient(w, h, 3), depth);
    const std::vector<int> g = filters(test::read_file(grey), w * sample, h);
    EXPECT_EQ(std::count(g.begin(), g.end(), 0), h) << "every grey row unfiltered";
    const std::vector<int> c = filters(test::read_file(colour), 3 * w * sample, h);
    EXPECT_LT(std::count(c.begin(), c.end(), 0), h) << "the colour rows filtered by libpng's choice";
    EXPECT_LE(max_abs_diff(read_image(grey), gradient(w, h, 1)), (depth == PixelDepth::UInt8 ? 0.5 / 255 : 0.5 / 65535) + 1e-6);
  }
}

// Issue 28 (audit class 6): a write checks its Job in before each strip of 64 rows, so
// Ctrl-C during a large file's encoding stops it; stopped, it leaves nothing (not even the
// temporary file) and throws Interrupted naming the path. A job that is never cancelled
// changes nothing: the same bytes as a plain write.
TEST(ImageWrite, AJobIsCheckedInBeforeEachStripOfRowsAndStopsTheWrite) {
  test::TempDir dir;
  const Image img = gradient(23, 200, 3);  // 200 rows: strips [0,64) [64,128) [128,192) [192,200)
  struct Case {
    std::string name;
    PixelDepth depth;
  };
  const std::vector<Case> cases = {{"a.png", PixelDepth::UInt8}, {"b.png", PixelDepth::UInt16},
                                   {"c.exr", PixelDepth::Auto},  {"d.tif", PixelDepth::UInt8},
                                   {"e.tif", PixelDepth::Float}, {"f.jpg", PixelDepth::Auto}};
  std::vector<std::string> written;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string plain = dir.file("plain-" + c.name), polled = dir.file("polled-" + c.name);
    write_image(plain, img, c.depth);
    CancelToken token;
    int polls = 0;
    Job job;
    job.cancel = &token;
    job.poll = [&] { ++polls; };
    write_image(polled, img, c.depth, job);
    EXPECT_EQ(polls, 4);  // one check-in per strip
    EXPECT_EQ(test::read_file(polled), test::read_file(plain));
    written.push_back("plain-" + c.name);
    written.push_back("polled-" + c.name);
    std::sort(written.begin(), written.end());

    // Cancelled at the third check-in: two strips were encoded, the rest is not; the image
    // libraries say nothing about the unfinished file (libpng would: "No IDATs written").
    const std::string stopped = dir.file("stopped-" + c.name);
    polls = 0;
    job.poll = [&] {
      if (++polls == 3) token.request();
    };
    ::testing::internal::CaptureStderr();
    try {
      write_image(stopped, img, c.depth, job);
      ADD_FAILURE() << "a cancelled write returned";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Interrupted);
      EXPECT_EQ(std::string(e.what()), "write image '" + stopped + "': interrupted");
    }
    EXPECT_EQ(polls, 3);
    EXPECT_EQ(dir.entries(), written);  // no file, no temporary

    // Cancelled before it starts; an existing file is left as it was.
    write_image(stopped, gradient(5, 5, 1), c.depth);
    const std::string before = test::read_file(stopped);
    EXPECT_THROW(write_image(stopped, img, c.depth, job), Error);
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    EXPECT_EQ(test::read_file(stopped), before);
    std::filesystem::remove(stopped);

    // The poll's own exception (Python's KeyboardInterrupt) propagates the same way.
    token.reset();
    job.poll = [] { throw std::runtime_error("poll says stop"); };
    EXPECT_THROW(write_image(stopped, img, c.depth, job), std::runtime_error);
    EXPECT_EQ(dir.entries(), written);
  }
  // write_exr (channel types) and write_image_with_exposure take the job too.
  CancelToken cancelled;
  cancelled.request();
  Job stop;
  stop.cancel = &cancelled;
  EXPECT_THROW(write_exr(dir.file("g.exr"), img, {true, false, true}, stop), Error);
  EXPECT_THROW(write_image_with_exposure(dir.file("h.png"), img, 0.5, PixelDepth::Auto, stop), Error);
  EXPECT_EQ(dir.entries(), written);
}

// Issue 26: write_image_rows8 writes an 8-bit image from rows given a strip at a time (a
// pattern's mask from its counts, without a float image): the bytes of write_image of the
// float image b / 255 (every byte value, 1 and 3 channels, PNG and TIFF), the rows asked
// for strip by strip in order, the Job checked in before each; not a float format.
TEST(ImageWrite, RowsOf8BitsAreTheBytesOfTheFloatImagesWrite) {
  test::TempDir dir;
  for (int channels : {1, 3}) {
    const int w = 37, h = 150;  // strips [0,64) [64,128) [128,150)
    std::vector<std::uint8_t> bytes(std::size_t(w) * h * std::size_t(channels));
    std::uint32_t state = 7u + std::uint32_t(channels);
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      state = state * 1664525u + 1013904223u;
      bytes[i] = i < 256 ? std::uint8_t(i) : std::uint8_t(state >> 24);  // every value, then noise
    }
    Image img(w, h, channels);
    for (std::size_t i = 0; i < bytes.size(); ++i) img.pixels[i] = float(bytes[i]) / 255.0f;
    for (const std::string ext : {".png", ".tif"}) {
      SCOPED_TRACE(std::to_string(channels) + ext);
      const std::string plain = dir.file("plain" + std::to_string(channels) + ext);
      const std::string rows = dir.file("rows" + std::to_string(channels) + ext);
      write_image(plain, img, PixelDepth::UInt8);
      std::vector<std::pair<int, int>> asked;
      int polls = 0;
      Job job;
      job.poll = [&] { ++polls; };
      write_image_rows8(rows, w, h, channels, [&](int y0, int y1, std::uint8_t* out) {
        asked.emplace_back(y0, y1);
        const auto row = [&](int y) { return bytes.begin() + std::ptrdiff_t(y) * w * channels; };
        std::copy(row(y0), row(y1), out);
      }, job);
      EXPECT_EQ(test::read_file(rows), test::read_file(plain));
      EXPECT_EQ(asked, (std::vector<std::pair<int, int>>{{0, 64}, {64, 128}, {128, 150}}));
      EXPECT_EQ(polls, 3);
    }
  }
  // Cancelled: nothing is left; a float format is refused.
  CancelToken cancelled;
  cancelled.request();
  Job stop;
  stop.cancel = &cancelled;
  const auto zeros = [](int, int, std::uint8_t*) {};
  const auto before = dir.entries();
  EXPECT_THROW(write_image_rows8(dir.file("stopped.png"), 8, 8, 1, zeros, stop), Error);
  EXPECT_THROW(write_image_rows8(dir.file("float.exr"), 8, 8, 1, zeros), Error);
  EXPECT_EQ(dir.entries(), before);
}

TEST(Guide, ValueIsMaxOfColourChannelsAlphaIgnored) {
  Image rgba(2, 1, 4);
  rgba.pixels = {0.2f, 0.7f, 0.1f, 0.0f, /**/ 0.9f, 0.3f, 0.95f, 1.0f};
  const Image v = value_channel(rgba);
  ASSERT_EQ(v.channels, 1);
  EXPECT_FLOAT_EQ(v.at(0, 0), 0.7f);
  EXPECT_FLOAT_EQ(v.at(1, 0), 0.95f);
  Image grey_alpha(1, 1, 2);
  grey_alpha.pixels = {0.4f, 1.0f};
  EXPECT_FLOAT_EQ(value_channel(grey_alpha).at(0, 0), 0.4f);
  Image hdr(1, 1, 3);
  hdr.pixels = {3.0f, -1.0f, 0.0f};
  EXPECT_FLOAT_EQ(value_channel(hdr).at(0, 0), 1.0f);  // clamped
}

TEST(Guide, ResampledWithFilteringToTheRenderingSize) {
  test::TempDir dir;
  // A 64x64 checkerboard of 1-px squares averages to 0.5 when minified 4x with a filter
  // (point sampling would give 0 or 1).
  Image checker(64, 64, 3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) checker.at(x, y, c) = float((x + y) % 2);
  write_image(dir.file("checker.png"), checker);
  const Image g = load_guide(dir.file("checker.png"), 16, 16);
  ASSERT_EQ(g.width, 16);
  ASSERT_EQ(g.height, 16);
  for (float v : g.pixels) EXPECT_NEAR(v, 0.5f, 0.05f);
  const Image same = load_guide(dir.file("checker.png"));
  EXPECT_EQ(same.width, 64);
}

TEST(Guide, BuiltinSketchIsABrightEllipseInShadow) {
  const Image g = builtin_guide(200, 200);
  EXPECT_FLOAT_EQ(g.at(100, 112), 1.0f);  // centre of the ellipse: lit
  EXPECT_FLOAT_EQ(g.at(5, 195), 0.0f);    // corner: shadow
  EXPECT_FLOAT_EQ(g.at(40, 44), 1.0f);    // the small gap at (0.2, 0.22)
  // The ellipse fades through partial shade: a band of grey between lit and shadow.
  int grey = 0;
  double mean = 0;
  for (float v : g.pixels) {
    grey += v > 0.1f && v < 0.9f;
    mean += v;
  }
  EXPECT_GT(grey, 0.05 * 200 * 200);
  EXPECT_GT(mean / (200 * 200), 0.15);
  EXPECT_LT(mean / (200 * 200), 0.45);
  // Resolution independent: the same sketch at another size.
  const Image big = builtin_guide(400, 400);
  EXPECT_NEAR(big.at(201, 225), g.at(100, 112), 1e-6);
}

// --- Hostile inputs: declared sizes, truncated data, formats ---------------------------------

namespace {

std::string read_error(const std::string& path) {
  try {
    read_image(path);
  } catch (const Error& e) {
    return e.kind() == ErrorKind::Input ? e.what() : std::string("not an input error: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("not a chiaro::Error: ") + e.what();
  }
  return "";
}

std::string header_error(const std::string& path) {
  return test::error_of([&] { read_image_header(path); });
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(ImageHardening, HugeDeclaredSizesAreRefusedBeforeAllocating) {
  // Old code: std::bad_alloc (the CLI's "out of memory", exit 1, naming no file).
  test::TempDir dir;
  test::write_png_declaring(dir.file("huge.png"), 60000, 60000);
  std::string e = read_error(dir.file("huge.png"));
  EXPECT_TRUE(contains(e, "huge.png") && contains(e, "60000x60000")) << e;
  EXPECT_TRUE(contains(header_error(dir.file("huge.png")), "60000x60000"));
  test::write_jpeg_declaring(dir.file("huge.jpg"), 65000, 65000);
  e = read_error(dir.file("huge.jpg"));
  EXPECT_TRUE(contains(e, "huge.jpg") && contains(e, "65000x65000")) << e;
  // One side large is fine while the pixel count is within 2^28 (the header is what counts:
  // the data of this file is then too short, a different error).
  test::write_png_declaring(dir.file("wide.png"), 1u << 20, 1);
  e = read_error(dir.file("wide.png"));
  EXPECT_TRUE(contains(e, "wide.png") && !contains(e, "declares")) << e;
  test::write_png_declaring(dir.file("over.png"), 1u << 15, (1u << 13) + 1);  // 2^28 + 2^15 pixels
  EXPECT_TRUE(contains(read_error(dir.file("over.png")), "more than the 268435456"));
  // Channels: at most 64.
  write_image(dir.file("many.exr"), Image(2, 2, 65));
  e = read_error(dir.file("many.exr"));
  EXPECT_TRUE(contains(e, "many.exr") && contains(e, "65 channels")) << e;
  write_image(dir.file("ok.exr"), Image(2, 2, 25));
  EXPECT_EQ(read_image(dir.file("ok.exr")).channels, 25);
}

TEST(ImageHardening, TruncatedImagesAreErrors) {
  // Old code: a truncated JPEG read "successfully" (libjpeg only warned and filled in grey).
  test::TempDir dir;
  const Image im = test::noise_image(128, 128, 3);
  write_image(dir.file("whole.jpg"), im);
  write_image(dir.file("whole.png"), im);
  EXPECT_EQ(read_image(dir.file("whole.jpg")).width, 128);
  for (double fraction : {0.3, 0.6, 0.95}) {
    SCOPED_TRACE(fraction);
    test::write_truncated(dir.file("whole.jpg"), dir.file("cut.jpg"), fraction);
    std::string e = read_error(dir.file("cut.jpg"));
    EXPECT_TRUE(contains(e, "cut.jpg")) << e;
    test::write_truncated(dir.file("whole.png"), dir.file("cut.png"), fraction);
    e = read_error(dir.file("cut.png"));
    EXPECT_TRUE(contains(e, "cut.png")) << e;
  }
}

TEST(ImageHardening, OnlyDocumentedFormatsByTheirContent) {
  test::TempDir dir;
  // A 1x1 24-bit BMP, which OpenImageIO reads: old code accepted it.
  std::string bmp = "BM";
  auto le32 = [&](std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bmp.push_back(char((v >> (8 * k)) & 0xff));
  };
  le32(58), le32(0), le32(54), le32(40), le32(1), le32(1);
  bmp += std::string("\x01\0\x18\0", 4);
  le32(0), le32(4), le32(2835), le32(2835), le32(0), le32(0);
  bmp += std::string("\xff\x80\x00\x00", 4);
  test::write_file(dir.file("pic.bmp"), bmp);
  std::string e = read_error(dir.file("pic.bmp"));
  EXPECT_TRUE(contains(e, "pic.bmp") && contains(e, "unsupported format BMP") && contains(e, "PNG, JPEG, TIFF")) << e;
  test::write_file(dir.file("anim.gif"), "GIF89a\x01\0\x01\0\0\0\0;");
  EXPECT_TRUE(contains(read_error(dir.file("anim.gif")), "unsupported format GIF"));
  test::write_file(dir.file("text.png"), "hello, this is no image");
  e = read_error(dir.file("text.png"));
  EXPECT_TRUE(contains(e, "text.png") && contains(e, "not a PNG, JPEG, TIFF or OpenEXR file")) << e;
  // The content decides, not the extension: a PNG named .jpg reads as PNG.
  write_image(dir.file("real.png"), gradient(5, 3, 3));
  std::filesystem::copy_file(dir.file("real.png"), dir.file("named.jpg"));
  EXPECT_EQ(read_image_header(dir.file("named.jpg")).format, "png");
  EXPECT_LE(max_abs_diff(read_image(dir.file("named.jpg")), gradient(5, 3, 3)), 0.5 / 255 + 1e-6);
  // The four formats, with what their headers say.
  write_image(dir.file("f.exr"), gradient(6, 4, 1));
  write_image(dir.file("i.tif"), gradient(6, 4, 3), PixelDepth::UInt16);
  write_image(dir.file("j.jpg"), gradient(6, 4, 3));
  const ImageHeader exr = read_image_header(dir.file("f.exr"));
  EXPECT_EQ(exr.format, "openexr");
  EXPECT_TRUE(exr.is_float);
  EXPECT_EQ(exr.width, 6);
  EXPECT_EQ(exr.height, 4);
  EXPECT_EQ(exr.channels, 1);
  EXPECT_EQ(read_image_header(dir.file("i.tif")).format, "tiff");
  EXPECT_FALSE(read_image_header(dir.file("i.tif")).is_float);
  EXPECT_EQ(read_image_header(dir.file("j.jpg")).format, "jpeg");
}

// Class 2 (issue 28): the library caps the sizes the CLI caps, so every host has them
// (Python's resize_image(a, 10**6, 10**6) and builtin_guide(10**6, 10**6) ran out of memory).
TEST(ImageLimits, ResizeAndTheBuiltinGuideRefuseHugeSizes) {
  const Image small(4, 4, 1, 0.5f);
  std::string e = test::error_of([&] { (void)resize_image(small, 1000000, 1000000); });
  EXPECT_NE(e.find("resize to 1000000x1000000"), std::string::npos) << e;
  EXPECT_NE(e.find("268435456 (2^28) pixels"), std::string::npos) << e;
  EXPECT_NE(test::error_of([&] { (void)resize_image(small, 0, 4); }).find("at least 1"), std::string::npos);
  EXPECT_EQ(resize_image(small, 8, 2).width, 8);
  e = test::error_of([] { (void)builtin_guide(1000000, 1000000); });
  EXPECT_EQ(e, "builtin guide 1000000x1000000: width and height must be in [1, 8192]");
  EXPECT_NE(test::error_of([] { (void)builtin_guide(0, 5); }).find("[1, 8192]"), std::string::npos);
  EXPECT_EQ(builtin_guide(16, 8).height, 8);
}

// The resize runs in row bands on a context's pool (issue 26: the guide's resize dominated
// a 4096² pattern's set-up): the same bytes as on the calling thread, for any thread count,
// minifying and magnifying, with several channels and a height that is no multiple of a band.
TEST(ImageResize, TheSameBytesOnAnyThreadCount) {
  Image src(301, 203, 2);
  for (std::size_t i = 0; i < src.pixels.size(); ++i) src.pixels[i] = float((i * 2654435761u) % 1000) / 999.0f;
  for (const auto& [w, h] : {std::pair{97, 131}, std::pair{640, 450}}) {
    const Image one = resize_image(src, w, h);
    ASSERT_EQ(one.height, h);
    float lo = 1, hi = 0;
    for (float v : one.pixels) lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_LT(lo, hi);  // an image, not a constant (every band written)
    for (int threads : {1, 2, 3}) {
      const Image par = resize_image(src, w, h, &test::context(threads));
      EXPECT_EQ(par.pixels, one.pixels) << w << "x" << h << ", " << threads << " threads";
    }
  }
  // The guide's resize, as the CLI's set-up calls it.
  const Image g = builtin_guide(300, 200);
  EXPECT_EQ(fit_guide(g, 1000, 700, &test::context(2)).pixels, fit_guide(g, 1000, 700).pixels);
}

// The module resizes with its own loops (vectorised, whole rows at a time) the way
// OpenImageIO 2.4's ImageBufAlgo::resize does, operation for operation: the same bytes as
// that resize, recorded here with it (FNV-1a of the float bytes), minifying, magnifying 25x
// (as a guide to 4096^2 or 8192^2), with 1 to 3 channels and an infinite source pixel.
TEST(ImageResize, TheBytesOfOpenImageIOsResize) {
  auto fnv = [](const std::vector<float>& v) {
    std::uint64_t h = 1469598103934665603ull;
    const auto* p = reinterpret_cast<const unsigned char*>(v.data());
    for (std::size_t i = 0; i < v.size() * sizeof(float); ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
  };
  struct Case {
    int w, h, c, dw, dh;
    bool inf;
    std::uint64_t hash;
  };
  for (const Case& k : {Case{301, 203, 2, 97, 131, false, 0x079ed227e6d483c8ull},
                        Case{301, 203, 2, 640, 450, false, 0x018755029256f790ull},
                        Case{40, 30, 1, 1000, 700, false, 0x75c35bde26f126f9ull},
                        Case{40, 30, 3, 333, 77, true, 0xc9aa5632e42bcf5aull}}) {
    Image src(k.w, k.h, k.c);
    for (std::size_t i = 0; i < src.pixels.size(); ++i) src.pixels[i] = float((i * 2654435761u) % 1000) / 999.0f;
    if (k.inf) src.pixels[src.pixels.size() / 2] = INFINITY;
    for (int threads : {1, 2}) {
      EXPECT_EQ(fnv(resize_image(src, k.dw, k.dh, &test::context(threads)).pixels), k.hash)
          << k.w << "x" << k.h << "x" << k.c << " -> " << k.dw << "x" << k.dh << ", " << threads << " threads";
    }
  }
}

// make_large_image: the size and fill asked for, above and below the huge-page threshold
// (the advice changes nothing else); advise_huge_pages takes any pointer and size.
TEST(Image, ALargeImageHasItsSizeAndFill) {
  for (const int side : {3, 2048}) {  // 108 B; 2048^2 x 1 x 4 B = 16 MiB >= kHugePageAdviceBytes
    const Image im = make_large_image(side, side / 3 + 1, 1, 0.25f);
    EXPECT_EQ(im.width, side);
    EXPECT_EQ(im.height, side / 3 + 1);
    EXPECT_EQ(im.channels, 1);
    ASSERT_EQ(im.pixels.size(), std::size_t(side) * std::size_t(side / 3 + 1));
    EXPECT_EQ(std::count(im.pixels.begin(), im.pixels.end(), 0.25f), std::ptrdiff_t(im.pixels.size()));
  }
  advise_huge_pages(nullptr, std::size_t(1) << 30);
  int x = 0;
  advise_huge_pages(&x, sizeof x);
  EXPECT_EQ(x, 0);
}
