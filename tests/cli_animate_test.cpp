// End-to-end tests of `chiaro animate`: frame ranges, skip-existing, video, bad input.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <cstdlib>

#include "chiaro/core/image.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;

namespace {

class CliAnimate : public ::testing::Test {
 protected:
  test::TempDir dir;
  void SetUp() override {
    test::write_file(dir.file("a.toml"),
                     "[motion]\nframes = 120\nlength = 40\n[soften]\nplane_width = 2.0\n"
                     "[[soften.layer]]\ndistance = 2.0\n[[soften.layer]]\ndistance = 5.0\n");
    ASSERT_EQ(run_chiaro({"pattern", "--size", "64x64", "--max-iterations", "15", "-q", "-o", dir.file("p.json")}).exit_code, 0);
  }
  test::RunResult animate(std::vector<std::string> extra) {
    std::vector<std::string> a{"animate", dir.file("p.json"), "--config", dir.file("a.toml"), "-q"};
    a.insert(a.end(), extra.begin(), extra.end());
    return run_chiaro(a);
  }
};

}  // namespace

TEST_F(CliAnimate, FrameRangesAreByteIdenticalToAFullRun) {
  ASSERT_EQ(animate({"--frames", "1-12", "-o", dir.file("full/m.####.png")}).exit_code, 0);
  ASSERT_EQ(animate({"--frames", "9-12", "-o", dir.file("part/m.%04d.png"), "--threads", "1"}).exit_code, 0);
  for (int f = 9; f <= 12; ++f) {
    const std::string name = "m.00" + std::to_string(f) + ".png";
    EXPECT_EQ(test::read_file(dir.file("part/" + name)), test::read_file(dir.file("full/" + name))) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("part/m.0008.png")));
  // The frames move: frame 1 and frame 12 differ.
  EXPECT_NE(test::read_file(dir.file("full/m.0001.png")), test::read_file(dir.file("full/m.0012.png")));
}

TEST_F(CliAnimate, SkipsExistingFramesUnlessOverwrite) {
  std::filesystem::create_directories(dir.file("o"));
  test::write_file(dir.file("o/m.0002.png"), "placeholder");
  ASSERT_EQ(animate({"--frames", "1-3", "-o", dir.file("o/m.####.png")}).exit_code, 0);
  EXPECT_EQ(test::read_file(dir.file("o/m.0002.png")), "placeholder");
  EXPECT_EQ(read_image(dir.file("o/m.0003.png")).width, 64);
  ASSERT_EQ(animate({"--frames", "2", "--overwrite", "-o", dir.file("o/m.####.png")}).exit_code, 0);
  EXPECT_EQ(read_image(dir.file("o/m.0002.png")).width, 64);
}

TEST_F(CliAnimate, CsvOutputsAndStepsAndClamping) {
  ASSERT_EQ(animate({"--frames", "1-9x4,38-100", "-o", dir.file("s/m.####.exr"), "--excitations", dir.file("e.csv"),
                     "--trajectories", dir.file("t.csv"), "--log", dir.file("z.csv")})
                .exit_code,
            0);
  EXPECT_EQ(test::entries_count(dir.file("s")), 6);  // 1, 5, 9, 38, 39, 40 (clamped to length 40)
  const std::string exc = test::read_file(dir.file("e.csv"));
  EXPECT_EQ(exc.rfind("frame,group0_along,group0_across", 0), 0u);
  EXPECT_NE(exc.find("_rot_z"), std::string::npos);
  EXPECT_EQ(test::line_count(exc), 7);
  EXPECT_EQ(test::line_count(test::read_file(dir.file("t.csv"))), 7);
  const std::string z = test::read_file(dir.file("z.csv"));
  EXPECT_EQ(z.rfind("frame,z\n1,0.", 0), 0u) << z;
}

TEST_F(CliAnimate, VideoHasTheFramesAndSize) {
  if (std::system("command -v ffprobe > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg/ffprobe not installed";
  ASSERT_EQ(animate({"--frames", "1-10", "-o", dir.file("v/m.####.png"), "--video", dir.file("b.mp4")}).exit_code, 0);
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=nb_read_frames,width,height -of csv=p=0 '" + dir.file("b.mp4") + "' > '" +
                          dir.file("probe.txt") + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(test::read_file(dir.file("probe.txt")), "64,64,10\n");
}

TEST_F(CliAnimate, BadInput) {
  test::TempDir out;
  auto bad = [&](std::vector<std::string> a, const std::string& names, bool own_config = false) {
    if (own_config) a.insert(a.begin(), {"animate", dir.file("p.json")});
    test::expect_bad_input(own_config ? run_chiaro(a) : animate(a), names, out);
  };
  const std::string o = out.file("m.####.png");
  bad({"--frames", "5-2", "-o", o}, "reversed");
  bad({"--frames", "1-x", "-o", o}, "--frames");
  bad({"--frames", "500-600", "-o", o}, "no frame inside the shot");
  bad({"-o", out.file("mask.png")}, "no frame number");
  test::write_file(dir.file("b.toml"), "[motion]\nbeta_group = 0\n");
  bad({"--config", dir.file("b.toml"), "-o", o}, "motion.beta_group", true);
  test::write_file(dir.file("b.toml"), "[motion]\ngroup_damping = 1.5\n");
  bad({"--config", dir.file("b.toml"), "-o", o}, "motion.group_damping", true);
  test::write_file(dir.file("bad.json"), "{\"format\": \"chiaro-pattern\", \"version\": 7}");
  const auto r = run_chiaro({"animate", dir.file("bad.json"), "-o", o});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("version 7"), std::string::npos) << r.err;
  // --video without ffmpeg on PATH.
  const auto nov = run_chiaro({"animate", dir.file("p.json"), "--config", dir.file("a.toml"), "-o", o, "--video",
                               out.file("v.mp4"), "--path-for-tests", "/nonexistent"});
  EXPECT_EQ(nov.exit_code, 2);
  EXPECT_NE(nov.err.find("ffmpeg"), std::string::npos) << nov.err;
  EXPECT_TRUE(out.entries().empty());
}

TEST_F(CliAnimate, CtrlCLeavesOnlyCompleteFrames) {
  const pid_t pid = test::spawn_chiaro({"animate", dir.file("p.json"), "--config", dir.file("a.toml"), "--size",
                                        "512x512", "-o", dir.file("c/m.####.exr")},
                                       dir);
  for (int i = 0; i < 600 && test::read_file(dir.file("spawn.stderr")).find("animate: ") == std::string::npos; ++i) {
    ::usleep(100 * 1000);
  }
  ::usleep(200 * 1000);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(test::wait_exit_code(pid), 130) << test::read_file(dir.file("spawn.stderr"));
  for (const auto& e : std::filesystem::directory_iterator(dir.file("c"))) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.rfind("m.", 0), 0u) << "temporary file left: " << name;
    EXPECT_EQ(read_image(e.path().string()).width, 512);
  }
}
