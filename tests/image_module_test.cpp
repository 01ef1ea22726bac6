// The image module: OpenImageIO behind libchiaro_imageio.so, loaded on first
// use; readers' messages through OpenImageIO's error API, nothing on stderr; extensions
// in any case.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/core/image_module.h"
#include "cli_run_util.h"
#include "helpers.h"
#include "hostile_inputs.h"

using namespace chiaro;
namespace fs = std::filesystem;

namespace {

fs::path own_dir() { return fs::read_symlink("/proc/self/exe").parent_path(); }

// Sets an environment variable for the object's lifetime (for the chiaro it spawns).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) { ::setenv(name, value.c_str(), 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

// What is written on file descriptor 2 while `fn` runs (the test redirects it; the library
// never does).
template <typename Fn>
std::string captured_stderr(const test::TempDir& dir, Fn fn) {
  const std::string path = dir.file("stderr.txt");
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int file = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ::dup2(file, 2);
  ::close(file);
  fn();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  return test::read_file(path);
}

std::string read_error(const std::string& path) {
  return test::error_of([&] { read_image(path); });
}

}  // namespace

TEST(ImageModule, LookedForNextToTheProgramThenInstalledThenLoaderThenBuildTree) {
  const std::vector<std::string> c = image_module_candidates();
  ASSERT_GE(c.size(), 4u);
  // build/tests/chiaro_tests: build/tests/, then build/lib/ (the build tree's lib dir).
  EXPECT_EQ(c[0], (own_dir() / kImageModuleName).string());
  EXPECT_EQ(c[1], (own_dir().parent_path() / "lib" / kImageModuleName).string());
  const auto bare = std::find(c.begin(), c.end(), std::string(kImageModuleName));
  ASSERT_NE(bare, c.end());  // the loader's search, after the folders above
  EXPECT_GE(bare - c.begin(), 3);
  // The build tree's lib dir comes last unless it is one of the first (as it is here: the
  // list has no duplicates).
  EXPECT_EQ(fs::path(c.back()).filename(), kImageModuleName);
  EXPECT_EQ(std::set<std::string>(c.begin(), c.end()).size(), c.size());
}

TEST(ImageModule, LoadedOnceOnFirstUseFromAnyThread) {
  // Every thread asks at once; one load, one path, the one in the build tree's lib dir.
  std::vector<std::string> paths(8);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < paths.size(); ++i) threads.emplace_back([&, i] { paths[i] = image_module_path(); });
  for (auto& t : threads) t.join();
  EXPECT_TRUE(image_module_loaded());
  for (const std::string& p : paths) EXPECT_EQ(p, paths[0]);
  EXPECT_EQ(fs::canonical(paths[0]), fs::canonical(own_dir().parent_path() / "lib" / kImageModuleName));
}

TEST(ImageModule, CliNeedsNoModuleUntilAnImageIsTouched) {
  test::TempDir in, out;
  write_image(in.file("a.png"), test::noise_image(8, 8, 3));
  const std::string missing = in.file("nowhere/libchiaro_imageio.so");
  ScopedEnv env(kImageModuleEnv, missing);
  // Help, version, argument errors and bad configs: no image, so no module needed.
  EXPECT_EQ(test::run_chiaro({"--version"}).exit_code, 0);
  EXPECT_EQ(test::run_chiaro({"--help"}).exit_code, 0);
  EXPECT_EQ(test::run_chiaro({"render", "--help"}).exit_code, 0);
  test::RunResult r = test::run_chiaro({"render", "--spp", "0", "-o", out.file("r.png")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find("image module"), std::string::npos) << r.err;
  test::write_file(in.file("bad.toml"), "[render]\nsize = \"wide\"\n");
  r = test::run_chiaro({"render", in.file("bad.toml"), "-o", out.file("r.png"), "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find("image module"), std::string::npos) << r.err;
  // Reading an image needs it: exit 3 (an I/O failure), one line naming the path tried.
  r = test::run_chiaro({"render", "--size", "16x9", "--spp", "1", "--mask", in.file("a.png"), "-q", "-o",
                        out.file("r.png")});
  test::expect_refused(r, 3, {missing, kImageModuleEnv});
  EXPECT_TRUE(out.entries().empty());
  // A file that is not a module: dlopen's reason, still one line.
  ScopedEnv env2(kImageModuleEnv, in.file("a.png"));
  r = test::run_chiaro({"render", "--size", "16x9", "--spp", "1", "-q", "-o", out.file("r.png")});
  test::expect_refused(r, 3, {"cannot load the image module '" + in.file("a.png") + "'"});
  EXPECT_TRUE(out.entries().empty());
}

TEST(ImageModule, DamagedImagesPrintNothingOnStderr) {
  // Old code redirected file descriptor 2 around every read to hide libpng's messages.
  test::TempDir dir;
  const Image noise = test::noise_image(96, 96, 3);
  write_image(dir.file("whole.png"), noise);
  write_image(dir.file("whole.jpg"), noise);
  test::write_truncated(dir.file("whole.png"), dir.file("cut.png"), 0.5);
  test::write_truncated(dir.file("whole.jpg"), dir.file("cut.jpg"), 0.5);
  // Corrupt, not short: bytes in the middle of the compressed data overwritten.
  for (const char* name : {"png", "jpg"}) {
    std::string bytes = test::read_file(dir.file(std::string("whole.") + name));
    for (std::size_t i = bytes.size() / 3; i < bytes.size() / 3 + 64; ++i) bytes[i] = char(0x5a ^ bytes[i]);
    test::write_file(dir.file(std::string("bad.") + name), bytes);
  }
  const std::string whole = test::read_file(dir.file("whole.png"));
  test::write_file(dir.file("head.png"), whole.substr(0, 20));
  test::write_file(dir.file("head2.png"), whole.substr(0, 12));
  test::write_file(dir.file("noend.png"), whole.substr(0, whole.size() - 12));  // all but IEND
  const std::vector<std::pair<std::string, std::string>> cases{
      {"cut.png", "truncated PNG file (chunk 'IDAT' is cut short)"},
      {"bad.png", "corrupt PNG file (chunk 'IDAT' fails its CRC check)"},
      {"head.png", "truncated PNG file (chunk 'IHDR' is cut short)"},
      {"head2.png", "truncated PNG file (cut inside a chunk header)"},
      {"noend.png", "truncated PNG file (no IEND chunk)"},
      {"cut.jpg", "Premature end of JPEG file"},
      {"bad.jpg", "cannot read image"},
  };
  for (const auto& [name, message] : cases) {
    SCOPED_TRACE(name);
    std::string e;
    const std::string err = captured_stderr(dir, [&] {
      e = read_error(dir.file(name));
      try {
        read_image_header(dir.file(name));
      } catch (const Error&) {
      }
    });
    EXPECT_NE(e.find(name), std::string::npos) << e;
    EXPECT_NE(e.find(message), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_EQ(err, "") << "printed by a library: " << err;
  }
}

TEST(ImageModule, PngCrcCheckLetsEveryValidPngThrough) {
  // Grey, RGB, RGBA, 8 and 16 bits, and an image large enough for several IDAT chunks.
  test::TempDir dir;
  for (int c : {1, 3, 4}) {
    for (PixelDepth d : {PixelDepth::UInt8, PixelDepth::UInt16}) {
      Image im = test::noise_image(300, 200, c);
      // Opaque: OpenImageIO premultiplies a PNG's colour by its alpha on reading.
      if (c == 4) {
        for (std::size_t i = 3; i < im.pixels.size(); i += 4) im.pixels[i] = 1.0f;
      }
      write_image(dir.file("i.png"), im, d);
      const Image back = read_image(dir.file("i.png"));
      ASSERT_EQ(back.channels, c);
      ASSERT_EQ(back.pixels.size(), im.pixels.size());
      float diff = 0.0f;
      for (std::size_t i = 0; i < im.pixels.size(); ++i) diff = std::max(diff, std::abs(back.pixels[i] - im.pixels[i]));
      EXPECT_LE(diff, 1e-6f);  // noise values are multiples of 1/255
    }
  }
}

TEST(CliExtensions, ImageOutputsInAnyCase) {
  // Old code: render -o x.PNG refused ("use a .png, .exr or .tif file"), composite took it.
  test::TempDir dir;
  test::RunResult r = test::run_chiaro({"render", "--size", "16x9", "--spp", "1", "-q", "-o", dir.file("x.PNG")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_image_header(dir.file("x.PNG")).format, "png");
  r = test::run_chiaro({"render", "--size", "16x9", "--spp", "1", "-q", "-o", dir.file("x.EXR")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_image_header(dir.file("x.EXR")).format, "openexr");
  r = test::run_chiaro({"pattern", "--size", "32x32", "--max-iterations", "3", "-q", "-o", dir.file("p.json"),
                        "--mask", dir.file("m.Tif")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_image_header(dir.file("m.Tif")).format, "tiff");
  // Still refused: what chiaro cannot write.
  r = test::run_chiaro({"render", "--size", "16x9", "-q", "-o", dir.file("x.GIF")});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}
