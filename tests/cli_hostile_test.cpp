// The audit's CLI classes (issue 28): FIFOs and devices as inputs and outputs, a video name
// that is not its container, soften's Ctrl-C, and farm's arguments. Each refusal is exit 2
// with one "error:" line, leaves nothing, and ends (no hang).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::expect_refused;
using test::run_chiaro;
using test::run_chiaro_limited;
namespace fs = std::filesystem;

namespace {

const char* kStrokes = R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "main",
  "size": [96, 54], "mode": "increase", "radius": 0.1, "amount": 0.5, "alpha": 0.35, "path": [[23, 21], [24, 28]]}]})";

class CliHostile : public ::testing::Test {
 protected:
  test::TempDir dir;
  std::string fifo;
  void SetUp() override {
    fifo = dir.file("pipe.fifo");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  }
  std::string make_pattern() const {
    const std::string p = dir.file("p.json");
    EXPECT_EQ(run_chiaro({"pattern", "--size", "32x32", "--max-iterations", "2", "-q", "--no-timing", "-o", p}).exit_code, 0);
    return p;
  }
  // A FIFO and any temporaries next to it: only the FIFO and `keep` remain.
  void expect_only(const std::vector<std::string>& keep) const {
    std::vector<std::string> want = keep;
    want.push_back("pipe.fifo");
    std::sort(want.begin(), want.end());
    EXPECT_EQ(dir.entries(), want);
    EXPECT_TRUE(fs::is_fifo(fifo)) << "the FIFO was replaced";
  }
};

// The resident size of process `pid` (0 once it is gone).
std::size_t resident_bytes(pid_t pid) {
  std::size_t pages = 0, resident = 0;
  if (std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/statm").c_str(), "r")) {
    if (std::fscanf(f, "%zu %zu", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident * std::size_t(::sysconf(_SC_PAGESIZE));
}

}  // namespace

// Class 5: a FIFO given as an input blocked forever (no writer opens it).
TEST_F(CliHostile, AFifoAsAnInputIsRefusedAtOnce) {
  const std::string out = dir.file("o.json");
  const std::vector<std::vector<std::string>> runs{
      {"pattern", "--guide", fifo, "-q", "-o", out},
      {"pattern", "--config", fifo, "-q", "-o", out},
      {"soften", fifo, "-q", "-o", dir.file("s.png")},
      {"paint", "--strokes", fifo, "-q", "-o", dir.file("b.cbrt")},
      {"lightview", fifo, "-q", "-o", dir.file("v.png")},
  };
  for (const auto& args : runs) {
    SCOPED_TRACE(args.front() + " " + args[1]);
    const auto r = run_chiaro_limited(args, 20);
    ASSERT_FALSE(r.timed_out) << "blocked on the FIFO";
    expect_refused(r, 2, {fifo, "not a regular file (a FIFO)"});
  }
  expect_only({});
}

// Class 7: an output that exists and is not a regular file is refused, not replaced.
TEST_F(CliHostile, AFifoAsAnOutputIsRefusedAndKept) {
  const std::string p = make_pattern();
  test::write_file(dir.file("s.json"), kStrokes);
  const std::vector<std::vector<std::string>> runs{
      {"pattern", "--size", "32x32", "--max-iterations", "2", "-q", "-o", fifo},
      {"pattern", "--size", "32x32", "--max-iterations", "2", "-q", "-o", dir.file("q.json"), "--log", fifo},
  };
  for (const auto& args : runs) {
    SCOPED_TRACE(args.back());
    const auto r = run_chiaro_limited(args, 20);
    ASSERT_FALSE(r.timed_out);
    expect_refused(r, 2, {fifo, "not a regular file (a FIFO)"});
  }
  // paint -o must end in .cbrt: a FIFO of that name.
  const std::string cbrt = dir.file("out.cbrt");
  ASSERT_EQ(::mkfifo(cbrt.c_str(), 0600), 0);
  const auto r = run_chiaro_limited({"paint", "--strokes", dir.file("s.json"), "-q", "-o", cbrt}, 20);
  ASSERT_FALSE(r.timed_out);
  expect_refused(r, 2, {cbrt, "not a regular file (a FIFO)"});
  EXPECT_TRUE(fs::is_fifo(cbrt));
  expect_only({"out.cbrt", "p.json", "s.json"});
}

// Class 13: the video is an MP4 whatever its name; a name that says otherwise is refused
// before any frame is made.
TEST_F(CliHostile, AVideoNameMustEndInMp4) {
  const std::string p = make_pattern();
  fs::create_directories(dir.file("f"));
  const auto r = run_chiaro({"animate", p, "--frames", "1-2", "--size", "32x32", "-q", "-o", dir.file("f/m.####.png"),
                             "--video", dir.file("out.bmp")});
  expect_refused(r, 2, {"--video", "out.bmp", ".mp4"});
  EXPECT_EQ(test::entries_count(dir.file("f")), 0);
  EXPECT_FALSE(fs::exists(dir.file("out.bmp")));
}

// Class 6: soften stops on Ctrl-C inside its transforms (it finished a 30-s 8192² mask
// and exited 0), exits 130 and leaves nothing.
TEST_F(CliHostile, SoftenStopsOnCtrlCAndLeavesNothing) {
  const std::string p = make_pattern();
  fs::create_directories(dir.file("out"));
  test::TempDir logs;
  const pid_t pid = test::spawn_chiaro({"soften", p, "--size", "6144x6144", "-o", dir.file("out/s.png")}, logs);
  // Wait until it holds the transform buffers (over 200 MB resident): it is in the Softener.
  for (int i = 0; i < 400 && resident_bytes(pid) < (std::size_t(200) << 20); ++i) ::usleep(25 * 1000);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(test::wait_exit_code(pid), 130);
  const std::string err = test::read_file(logs.file("spawn.stderr"));
  EXPECT_NE(err.find("soften: interrupted; nothing was written"), std::string::npos) << err;
  EXPECT_EQ(test::entries_count(dir.file("out")), 0);
}

// Classes 9 and 14: farm's bad arguments exit 2 (they exited 3), and a shot whose video
// job would move the MP4 over its pattern, or whose pattern is missing, is refused.
TEST_F(CliHostile, FarmRefusesBadShotsAndArgumentsWithExit2) {
  const std::string shot = dir.file("shot.toml");
  const auto write_shot = [&](const std::string& name, const std::string& pattern, const std::string& video) {
    test::write_file(shot, "[shot]\nname = \"" + name + "\"\ncommand = \"animate\"\nframes = \"1-4\"\n\n[animate]\npattern = \"" +
                               pattern + "\"\noutput = \"f/m.####.png\"\n\n[video]\noutput = \"" + video + "\"\n");
  };
  test::write_file(dir.file("p.json"), "{}");
  write_shot("s", "p.json", "v.mp4");
  test::write_file(dir.file("file"), "x");
  expect_refused(run_chiaro({"farm", "slurm", shot, "-o", dir.file("file")}), 2, {"-o", "is not a folder"});
  expect_refused(run_chiaro({"farm", "slurm", shot, "-o", shot}), 2, {"-o", "is not a folder"});
  write_shot(std::string(5000, 'n'), "p.json", "v.mp4");
  expect_refused(run_chiaro({"farm", "slurm", shot}), 2, {"shot.name", "5000 characters"});
  write_shot("s", "p.json", "p.json");
  expect_refused(run_chiaro({"farm", "slurm", shot}), 2, {"video.output", "animate.pattern"});
  write_shot("s", "missing.json", "v.mp4");
  expect_refused(run_chiaro({"farm", "slurm", shot}), 2, {"animate.pattern", "missing.json", "no such file"});
  write_shot("s", "", "v.mp4");
  expect_refused(run_chiaro({"farm", "slurm", shot}), 2, {"animate.pattern", "must not be empty"});
  EXPECT_FALSE(fs::exists(dir.file("slurm")));
  EXPECT_EQ(test::read_file(dir.file("p.json")), "{}");
}
