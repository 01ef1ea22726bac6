// chiaro_farm: the shot file, chunks, frame specs, the Slurm scripts, and the
// reading of squeue lines and task logs. The end-to-end run on a real one-node cluster is
// tests/farm/run_farm_tests.sh (make check-farm).
#include <gtest/gtest.h>

#include <filesystem>

#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/farm/farm.h"
#include "helpers.h"

using namespace chiaro;
using namespace chiaro::farm;
namespace fs = std::filesystem;

namespace {

const char* kShot = R"([shot]
name = "breeze"
command = "animate"
frames = "1-10"
chunk = 4
chiaro = "/opt/chiaro/bin/chiaro"

[animate]
pattern = "pattern.json"
config = "breeze.toml"
size = "256x256"
output = "frames/mask.####.png"
args = ["--mask-depth", "16"]

[video]
output = "breeze.mp4"
fps = 24

[resources]
cpus = 1
retries = 3
retry_delay = 7
)";

std::string error_text(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/shot.toml";
  test::write_file(path, text);
  return test::error_of([&] { read_shot(path); });
}

}  // namespace

TEST(FarmShot, ReadsEveryKey) {
  test::TempDir dir;
  test::write_file(dir.file("shot.toml"), kShot);
  const Shot s = read_shot(dir.file("shot.toml"));
  EXPECT_EQ(s.name, "breeze");
  EXPECT_EQ(s.command, "animate");
  EXPECT_EQ(s.dir, fs::absolute(dir.path()).lexically_normal().string());
  EXPECT_EQ(s.chunk, 4);
  EXPECT_EQ(s.pattern, "pattern.json");
  EXPECT_EQ(s.args, (std::vector<std::string>{"--mask-depth", "16"}));
  EXPECT_EQ(s.video, "breeze.mp4");
  EXPECT_EQ(s.fps, 24);
  EXPECT_EQ(s.cpus, 1);
  EXPECT_EQ(s.retries, 3);
  EXPECT_EQ(s.retry_delay, 7);
  EXPECT_EQ(s.logs, "logs");
  EXPECT_EQ(shot_frames(s), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
}

TEST(FarmShot, BadFilesNameFileLineAndKey) {
  test::TempDir dir;
  const std::string base = kShot;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = base;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_NE(error_text(dir.path().string(), with("chunk = 4", "chunk = 4\nchunks = 2")).find("shot.toml:6: shot.chunks"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("command = \"animate\"", "command = \"paint\"")).find("shot.command"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("frames = \"1-10\"", "frames = \"10-1\"")).find("shot.toml:4: shot.frames"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("output = \"frames/mask.####.png\"", "output = \"frames/mask.png\""))
                .find("animate.output"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("pattern = \"pattern.json\"\n", "")).find("animate.pattern: is required"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("args = [\"--mask-depth\", \"16\"]", "args = [16]")).find("animate.args"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("[resources]", "[render]\nscene = \"s.toml\"\n[resources]")).find("render"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("name = \"breeze\"", "name = \"my shot\"")).find("shot.name"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("frames = \"1-10\"", "frames = \"1-10x2\"")).find("consecutive"),
            std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), with("retries = 3", "retries = 99")).find("resources.retries"), std::string::npos);
  EXPECT_NE(error_text(dir.path().string(), "[animate]\n").find("[shot] is required"), std::string::npos);
}

TEST(FarmChunks, SplitInOrderWithAShortLastChunk) {
  const auto c = split_chunks(parse_frame_spec("1-240", 1, 240), 40);
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(frame_spec(c[0]), "1-40");
  EXPECT_EQ(frame_spec(c[5]), "201-240");
  const auto d = split_chunks(parse_frame_spec("1-10", 1, 10), 4);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[2], (std::vector<int>{9, 10}));
  EXPECT_THROW(split_chunks({1, 2}, 0), Error);
  EXPECT_TRUE(split_chunks({}, 3).empty());
}

TEST(FarmChunks, FrameSpecReadsBackAsTheSameFrames) {
  EXPECT_EQ(frame_spec({5}), "5");
  EXPECT_EQ(frame_spec({5, 6}), "5,6");
  EXPECT_EQ(frame_spec({1, 3, 5, 7, 8}), "1-7x2,8");
  EXPECT_EQ(frame_spec({1, 2, 3, 10, 20, 30, 31}), "1-3,10-30x10,31");
  for (const std::string spec : {"1-240x2,300", "1,2,4,8,16", "7-9,20-40x5,41"}) {
    const auto frames = parse_frame_spec(spec, 0, kMaxFrameNumber);
    EXPECT_EQ(parse_frame_spec(frame_spec(frames), 0, kMaxFrameNumber), frames) << spec;
  }
}

TEST(FarmScripts, QuoteAndFfmpegPattern) {
  EXPECT_EQ(shell_quote("frames/mask.png"), "frames/mask.png");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote("mask.####.png"), "'mask.####.png'");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(ffmpeg_pattern("f/mask.####.png"), "f/mask.%04d.png");
  EXPECT_EQ(ffmpeg_pattern("f/mask.%06d.exr"), "f/mask.%06d.exr");
  EXPECT_THROW(ffmpeg_pattern("mask.png"), Error);
}

TEST(FarmScripts, FramesScriptRetriesOnlyIoErrorsAndVideoWritesAtomically) {
  test::TempDir dir;
  test::write_file(dir.file("shot.toml"), kShot);
  const Shot s = read_shot(dir.file("shot.toml"));
  const std::string f = frames_script(s, split_chunks(shot_frames(s), s.chunk));
  for (const char* want : {"#SBATCH --job-name=breeze-frames\n", "#SBATCH --array=0-2\n", "#SBATCH --cpus-per-task=1\n",
                           "#SBATCH --requeue\n", "CHUNKS=(1-4 5-8 9,10)\n", "RETRIES=3 ",
                           "/opt/chiaro/bin/chiaro animate pattern.json --config breeze.toml --size 256x256 --mask-depth 16",
                           "--frames \"$FRAMES\" --threads \"$SLURM_CPUS_PER_TASK\" -o 'frames/mask.####.png'",
                           "if [ \"$rc\" -ne 3 ] || [ \"$try\" -ge \"$RETRIES\" ]; then exit \"$rc\"; fi",
                           "echo \"chiaro-farm: exit $rc\"", "sleep $((try * 7))", "breeze-frames_%A_%a.log"}) {
    EXPECT_NE(f.find(want), std::string::npos) << want << "\n" << f;
  }
  const std::string v = video_script(s);
  for (const char* want : {"#SBATCH --job-name=breeze-video\n", "-framerate 24 -start_number 1 -i 'frames/mask.%04d.png'",
                           "-frames:v 10 ", "TMP=.breeze.tmp-\"$SLURM_JOB_ID\".mp4", "mv -f \"$TMP\" breeze.mp4",
                           "set -euo pipefail"}) {
    EXPECT_NE(v.find(want), std::string::npos) << want << "\n" << v;
  }
  Shot no_video = s;
  no_video.video.clear();
  EXPECT_THROW(video_script(no_video), Error);
}

TEST(FarmStatus, ParsesSqueueAndLogs) {
  const auto q = parse_squeue("12_[3-4,6%2]|breeze-frames|PENDING|JobArrayTaskLimit\n12_1|breeze-frames|RUNNING|None\n"
                              "garbage line\n13|breeze-video|PENDING|Dependency\n");
  ASSERT_EQ(q.size(), 3u);
  EXPECT_EQ(q[0].id, "12_[3-4,6%2]");
  EXPECT_EQ(q[2].reason, "Dependency");
  const TaskLog l = parse_task_log("chiaro-farm: task 0 frames 1-4 try 0\nerror: x\nchiaro-farm: exit 3\n"
                                   "chiaro-farm: exit 2\nchiaro-farm: exit nope\n");
  EXPECT_EQ(l.tries, 2);
  EXPECT_EQ(l.last_exit, 2);
  EXPECT_EQ(parse_task_log("").last_exit, -1);
}

TEST(FarmStatus, CombinesQueueFramesAndLogs) {
  test::TempDir dir;
  std::string text = kShot;
  text.replace(text.find("chunk = 4"), 9, "chunk = 2");  // 5 tasks: 1-2 3-4 5-6 7-8 9-10
  test::write_file(dir.file("shot.toml"), text);
  const Shot s = read_shot(dir.file("shot.toml"));
  fs::create_directories(dir.file("frames"));
  fs::create_directories(dir.file("logs"));
  for (int f : {1, 2, 3, 7, 8}) test::write_file(dir.file("frames/mask." + std::string(f < 10 ? "000" : "00") + std::to_string(f) + ".png"), "x");
  test::write_file(dir.file("logs/breeze-frames_12_0.log"), "chiaro-farm: exit 0\n");
  test::write_file(dir.file("logs/breeze-frames_12_2.log"), "chiaro-farm: exit 3\nchiaro-farm: exit 2\n");
  test::write_file(dir.file("logs/breeze-frames_12_3.log"), "chiaro-farm: task 3\n");
  test::write_file(dir.file("logs/breeze-frames_11_4.log"), "chiaro-farm: exit 2\n");  // an older job
  const auto q = parse_squeue("12_1|breeze-frames|RUNNING|None\n12_[4]|breeze-frames|PENDING|Priority\n"
                              "99_1|other-frames|RUNNING|None\n13|breeze-video|PENDING|Dependency\n");
  const auto t = shot_status(s, q);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[0].state, "done");
  EXPECT_EQ(t[1].state, "running");
  EXPECT_EQ(t[1].existing, 1);
  EXPECT_EQ(t[2].state, "failed (exit 2)");
  EXPECT_EQ(t[3].state, "done");  // its frames exist, though its log has no exit line
  EXPECT_EQ(t[4].state, "pending");
  const std::string report = format_status(s, t, q);
  EXPECT_NE(report.find("shot breeze: 5 of 10 frames exist; missing 4-6,9,10\n"), std::string::npos) << report;
  EXPECT_NE(report.find("task 2 (frames 5,6): failed (exit 2), 0/2 frames\n"), std::string::npos) << report;
  EXPECT_NE(report.find("video breeze.mp4: pending (Dependency)\n"), std::string::npos) << report;
  // Nothing queued: the newest job with logs (12) is read; a log without an exit line is "stopped".
  fs::remove(dir.file("frames/mask.0007.png"));
  const auto u = shot_status(s, {});
  EXPECT_EQ(u[3].state, "stopped");
  EXPECT_EQ(u[4].state, "not started");
  EXPECT_NE(format_status(s, u, {}).find("video breeze.mp4: not queued"), std::string::npos);
}

TEST(CliFarm, SlurmWritesTheScriptsAndBadShotsExit2) {
  test::TempDir dir;
  test::write_file(dir.file("shot.toml"), kShot);
  test::write_file(dir.file("pattern.json"), "{}");  // farm slurm checks that the inputs exist
  test::write_file(dir.file("breeze.toml"), "");
  const auto r = test::run_chiaro({"farm", "slurm", dir.file("shot.toml"), "--chunk", "5", "-o", dir.file("scripts")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string frames = test::read_file(dir.file("scripts/breeze-frames.sbatch"));
  EXPECT_NE(frames.find("CHUNKS=(1-5 6-10)\n"), std::string::npos) << frames;
  EXPECT_NE(test::read_file(dir.file("scripts/breeze-video.sbatch")).find("-frames:v 10 "), std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir.file("logs")));  // sbatch does not create its log folder
  EXPECT_NE(r.out.find("--dependency=afterok:$JOB --kill-on-invalid-dep=yes"), std::string::npos) << r.out;
  std::string bad = kShot;
  bad.replace(bad.find("cpus = 1"), 8, "cpu = 1");
  test::write_file(dir.file("bad.toml"), bad);
  const auto b = test::run_chiaro({"farm", "slurm", dir.file("bad.toml")});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("bad.toml:20: resources.cpu"), std::string::npos) << b.err;
  EXPECT_EQ(test::run_chiaro({"farm", "slurm", dir.file("missing.toml")}).exit_code, 2);
  EXPECT_EQ(test::run_chiaro({"farm"}).exit_code, 2);
}
