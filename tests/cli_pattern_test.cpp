// End-to-end tests of `chiaro pattern`: outputs, determinism, Ctrl-C, and every bad input
// (exit code 2, one line "error: ..." naming the file or key, no output file created).
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "chiaro/core/image.h"
#include "chiaro/pattern/pattern_file.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::expect_bad_input;
using test::run_chiaro;

namespace {

// Small and quick, also under the sanitizers.
const std::vector<std::string> kQuick{"--max-iterations", "15", "-q"};

/// `a` plus the quick settings (and --size 96x96 unless `a` sets a size).
std::vector<std::string> args(std::vector<std::string> a) {
  if (std::find(a.begin(), a.end(), "--size") == a.end()) {
    a.push_back("--size");
    a.push_back("96x96");
  }
  a.insert(a.end(), kQuick.begin(), kQuick.end());
  return a;
}


}  // namespace

TEST(CliPattern, HelpAndVersion) {
  const auto top = run_chiaro({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("pattern"), std::string::npos);
  const auto version = run_chiaro({"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("chiaro " CHIARO_VERSION), std::string::npos);
  const auto help = run_chiaro({"pattern", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* opt : {"--guide", "--shape", "--config", "--seed", "--size", "--candidates", "--time-limit",
                          "--max-iterations", "--target-z", "--threads", "--log", "--snapshots", "--every",
                          "--output", "--mask", "--from", "--quiet"}) {
    EXPECT_NE(help.out.find(opt), std::string::npos) << opt;
  }
  EXPECT_NE(help.out.find("builtin:leaf"), std::string::npos);  // defaults are shown
  EXPECT_NE(help.out.find("1000"), std::string::npos);  // --max-iterations' default
  EXPECT_EQ(run_chiaro({}).exit_code, 2);
  EXPECT_EQ(run_chiaro({"pattern", "--no-such-flag"}).exit_code, 2);
}

TEST(CliPattern, WritesPatternMaskLogAndSnapshots) {
  test::TempDir dir;
  const auto r = run_chiaro(args({"pattern", "-o", dir.file("p.json"), "--mask", dir.file("m.png"), "--log",
                                  dir.file("log.csv"), "--snapshots", dir.file("snaps"), "--every", "5"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Pattern p = load_pattern(dir.file("p.json"));
  EXPECT_EQ(p.iterations, 15);
  EXPECT_GT(p.instances.size(), 10u);
  EXPECT_EQ(p.params.width, 96);
  const Image m = read_image(dir.file("m.png"));
  EXPECT_EQ(m.width, 96);
  const std::string log = test::read_file(dir.file("log.csv"));
  EXPECT_EQ(log.substr(0, log.find('\n')), "iteration,elapsed_s,z_reference,z_min,z_max,accepted,instances");
  EXPECT_EQ(test::line_count(log), 16);
  EXPECT_TRUE(std::filesystem::exists(dir.file("snaps/snapshot_000005.png")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("snaps/snapshot_000015.png")));
  // 16-bit and EXR masks.
  ASSERT_EQ(run_chiaro({"pattern", "--from", dir.file("p.json"), "--mask", dir.file("m.exr")}).exit_code, 0);
  const Image exr = read_image(dir.file("m.exr"));
  EXPECT_EQ(exr.pixels, m.pixels);
  ASSERT_EQ(run_chiaro({"pattern", "--from", dir.file("p.json"), "--mask", dir.file("m16.png"), "--mask-depth", "16",
                        "-q"}).exit_code, 0);
  EXPECT_EQ(read_image(dir.file("m16.png")).pixels, m.pixels);
}

TEST(CliPattern, FromRoundTripAndResize) {
  test::TempDir dir;
  ASSERT_EQ(run_chiaro(args({"pattern", "-o", dir.file("p.json"), "--mask", dir.file("m.png")})).exit_code, 0);
  ASSERT_EQ(run_chiaro({"pattern", "--from", dir.file("p.json"), "--mask", dir.file("again.png"), "-q"}).exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("again.png")), test::read_file(dir.file("m.png")));
  ASSERT_EQ(run_chiaro({"pattern", "--from", dir.file("p.json"), "--size", "300x300", "--mask", dir.file("big.png"),
                        "-q"}).exit_code, 0);
  EXPECT_EQ(read_image(dir.file("big.png")).width, 300);
}

TEST(CliPattern, SameBytesForAnyThreadCount) {
  test::TempDir dir;
  for (const char* t : {"1", "2", "4"}) {
    const std::string n(t);
    ASSERT_EQ(run_chiaro(args({"pattern", "--threads", t, "--seed", "5", "--no-timing", "-o", dir.file("p" + n + ".json"),
                               "--mask", dir.file("m" + n + ".png")}))
                  .exit_code,
              0);
  }
  EXPECT_EQ(test::read_file(dir.file("p1.json")), test::read_file(dir.file("p2.json")));
  EXPECT_EQ(test::read_file(dir.file("p1.json")), test::read_file(dir.file("p4.json")));
  EXPECT_EQ(test::read_file(dir.file("m1.png")), test::read_file(dir.file("m4.png")));
  // Another seed, another pattern.
  ASSERT_EQ(run_chiaro(args({"pattern", "--seed", "6", "--no-timing", "-o", dir.file("q.json")})).exit_code, 0);
  EXPECT_NE(test::read_file(dir.file("q.json")), test::read_file(dir.file("p1.json")));
}

TEST(CliPattern, ConfigFileAndFlagsOverrideIt) {
  test::TempDir dir;
  // The former key cell (pixels) is read as cell_size = cell / width, the width of the file
  // (here the default 512: --size comes after), and the CLI says so (not with -q).
  test::write_file(dir.file("c.toml"), "[pattern]\ncell = 12\ncandidates = 4\nmax_iterations = 3\n");
  const auto loud = run_chiaro({"pattern", "--config", dir.file("c.toml"), "--size", "64x64", "--candidates", "5",
                                "-o", dir.file("p.json")});
  ASSERT_EQ(loud.exit_code, 0) << loud.err;
  EXPECT_NE(loud.err.find("warning: " + dir.file("c.toml") + ":2: pattern.cell = 12 (pixels) is the former key: read as "
                          "cell_size = 0.0234375 (12 / width 512), a fraction of the plane width; write cell_size instead\n"),
            std::string::npos)
      << loud.err;
  const auto r = run_chiaro({"pattern", "--config", dir.file("c.toml"), "--size", "64x64", "--candidates", "5", "-q",
                             "-o", dir.file("p.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // -q: no warning either
  const Pattern p = load_pattern(dir.file("p.json"));
  EXPECT_EQ(p.params.cell_size, 12.0 / 512);
  EXPECT_EQ(p.params.candidates, 5);
  EXPECT_EQ(p.iterations, 3);
}

TEST(CliPattern, RealGuideAndShapes) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  test::TempDir dir;
  const auto r = run_chiaro(args({"pattern", "--guide", data + "/images/skimage_phantom.png", "--shape",
                                  data + "/leaves/helios_bean_leaf/BeanLeaf_unifoliate.obj", "--shape",
                                  data + "/meshes/assimp_spider.fbx", "-o", dir.file("p.json")}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Pattern p = load_pattern(dir.file("p.json"));
  EXPECT_EQ(p.shapes.size(), 2u);
  EXPECT_EQ(p.guide.width, 400);
  EXPECT_EQ(p.shapes[1].hash.rfind("fnv1a64:", 0), 0u);
}

TEST(CliPattern, CtrlCWritesTheBestPatternAndExits130) {
  test::TempDir dir;
  const pid_t pid = test::spawn_chiaro({"pattern", "--size", "128x128", "--max-iterations", "0", "--threads", "2", "-o",
                                        dir.file("p.json"), "--mask", dir.file("m.png"), "--log", dir.file("l.csv")},
                                       dir);
  // Wait until it iterates: the first progress line comes after the first iteration
  // (stderr is not a terminal, so progress is plain lines).
  for (int i = 0; i < 600 && test::read_file(dir.file("spawn.stderr")).find("pattern: ") == std::string::npos; ++i) {
    ::usleep(100 * 1000);
  }
  ::usleep(300 * 1000);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(test::wait_exit_code(pid), 130) << test::read_file(dir.file("spawn.stderr"));
  const Pattern p = load_pattern(dir.file("p.json"));
  EXPECT_EQ(p.stop_reason, "interrupted");
  EXPECT_GT(p.iterations, 0);
  EXPECT_EQ(read_image(dir.file("m.png")).width, 128);
  EXPECT_EQ(test::line_count(test::read_file(dir.file("l.csv"))), p.iterations + 1);
}

// --- bad input --------------------------------------------------------------------

class CliBadInput : public ::testing::Test {
 protected:
  test::TempDir in, out;
  std::string o() const { return out.file("p.json"); }
  test::RunResult pattern(std::vector<std::string> a) {
    a.insert(a.begin(), "pattern");
    for (const char* x : {"-o", "", "--mask", "", "--log", ""}) a.push_back(x);
    a[a.size() - 5] = o();
    a[a.size() - 3] = out.file("m.png");
    a[a.size() - 1] = out.file("l.csv");
    return run_chiaro(args(a));
  }
};

TEST_F(CliBadInput, MissingGuide) { expect_bad_input(pattern({"--guide", in.file("nope.png")}), "nope.png", out); }

TEST_F(CliBadInput, GuideIsAFolder) {
  expect_bad_input(pattern({"--guide", in.path().string()}), "is a directory", out);
}

TEST_F(CliBadInput, CorruptGuide) {
  test::write_file(in.file("bad.png"), "\x89PNG\r\n\x1a\n garbage");
  expect_bad_input(pattern({"--guide", in.file("bad.png")}), "bad.png", out);
}

TEST_F(CliBadInput, ZeroSizeGuide) {
  test::write_file(in.file("empty.jpg"), "");
  expect_bad_input(pattern({"--guide", in.file("empty.jpg")}), "empty.jpg", out);
}

TEST_F(CliBadInput, MissingMesh) { expect_bad_input(pattern({"--shape", in.file("leaf.fbx")}), "leaf.fbx", out); }

TEST_F(CliBadInput, CorruptMesh) {
  test::write_file(in.file("bad.fbx"), "Kaydara FBX Binary  garbage");
  expect_bad_input(pattern({"--shape", in.file("bad.fbx")}), "bad.fbx", out);
}

TEST_F(CliBadInput, MeshWithoutTriangles) {
  test::write_file(in.file("lines.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3\n");
  expect_bad_input(pattern({"--shape", in.file("lines.obj")}), "lines.obj", out);
}

TEST_F(CliBadInput, MeshWithZeroArea) {
  test::write_file(in.file("flat.obj"), "v 0 0 0\nv 1 1 0\nv 2 2 0\nf 1 2 3\n");
  expect_bad_input(pattern({"--shape", in.file("flat.obj")}), "zero surface area", out);
}

TEST_F(CliBadInput, InvalidThresholds) {
  test::write_file(in.file("c.toml"), "[pattern]\nlambda_increase = 0.4\nlambda_create = 0.2\n");
  expect_bad_input(pattern({"--config", in.file("c.toml")}), "lambda_create", out);
}

TEST_F(CliBadInput, UnknownConfigKey) {
  test::write_file(in.file("c.toml"), "[pattern]\nlambda_creat = 0.4\n");
  expect_bad_input(pattern({"--config", in.file("c.toml")}), "pattern.lambda_creat", out);
}

TEST_F(CliBadInput, OutOfRangeConfigValue) {
  test::write_file(in.file("c.toml"), "[pattern]\ncandidates = 0\n");
  expect_bad_input(pattern({"--config", in.file("c.toml")}), "pattern.candidates", out);
}

TEST_F(CliBadInput, MissingConfig) { expect_bad_input(pattern({"--config", in.file("c.toml")}), "c.toml", out); }

TEST_F(CliBadInput, SizeZeroOrAboveTheCap) {
  expect_bad_input(pattern({"--size", "0x64"}), "--size", out);
  expect_bad_input(pattern({"--size", "9000x64"}), "8192", out);
  expect_bad_input(pattern({"--size", "big"}), "--size", out);
}

TEST_F(CliBadInput, OutputThatCannotBeWritten) {
  const auto r = run_chiaro(args({"pattern", "-o", out.file("no/such/dir/p.json")}));
  expect_bad_input(r, "no/such/dir", out);
  expect_bad_input(run_chiaro(args({"pattern", "-o", o(), "--mask", out.file("m.bmpx")})), "m.bmpx", out);
}

TEST_F(CliBadInput, FromMissingOrCorruptPattern) {
  expect_bad_input(run_chiaro({"pattern", "--from", in.file("p.json"), "--mask", out.file("m.png")}), "p.json", out);
  test::write_file(in.file("bad.json"), "{\"format\": \"chiaro-pattern\"");
  expect_bad_input(run_chiaro({"pattern", "--from", in.file("bad.json"), "--mask", out.file("m.png")}), "bad.json", out);
}
