// Every flag is validated like a TOML key, and messages name the real problem, and a
// render is refused when its buffers would exceed the memory budget: exit 2, one error line
// naming the flag, nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "chiaro/composite/weights.h"
#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/core/thread_pool.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::expect_refused;
using test::run_chiaro;
using test::run_chiaro_limited;
namespace fs = std::filesystem;

namespace {

const std::string kScene = test::scene_toml("plane_width = 6", /*box=*/false);

constexpr std::size_t kGiB = std::size_t(1) << 30;

class CliFlags : public ::testing::Test {
 protected:
  test::TempDir dir;
  std::string pattern_file;
  void SetUp() override {
    test::write_file(dir.file("scene.toml"), kScene);
    for (int i = 0; i < 2; ++i) write_image(dir.file("e" + std::to_string(i) + ".png"), Image(16, 16, 3, 0.3f * float(i + 1)));
    Image mask(16, 16, 3, 0.0f);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) mask.at(x, y, x < 8 ? 0 : 1) = 1.0f;
    write_image(dir.file("mask.png"), mask);
    test::write_file(dir.file("s.json"), R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "main",
      "size": [96, 54], "mode": "increase", "radius": 0.1, "amount": 0.5, "alpha": 0.35, "path": [[23, 21], [24, 28]]}]})");
    pattern_file = dir.file("p.json");
    ASSERT_EQ(run_chiaro({"pattern", "--size", "32x32", "--max-iterations", "3", "-q", "--no-timing", "-o", pattern_file})
                  .exit_code,
              0);
    fs::create_directories(dir.path() / "out");
  }
  // A quick valid run of every command, writing into out/.
  std::map<std::string, std::vector<std::string>> commands() const {
    const std::string out = dir.file("out/");
    return {
        {"pattern", {"pattern", "--size", "32x32", "--max-iterations", "2", "-q", "-o", out + "p.json"}},
        {"soften", {"soften", pattern_file, "-q", "-o", out + "soft.png"}},
        {"animate", {"animate", pattern_file, "--frames", "1-1", "--size", "32x32", "-q", "-o", out + "a.####.png"}},
        {"lightview", {"lightview", dir.file("scene.toml"), "--size", "16x16", "-q", "-o", out + "v.png"}},
        {"render", {"render", dir.file("scene.toml"), "-q", "-o", out + "r.png"}},
        {"shade", {"shade", "--size", "16x16", "-q", "-o", out + "s.png"}},
        {"paint", {"paint", "--strokes", dir.file("s.json"), "-q", "-o", out + "b.cbrt"}},
        {"composite",
         {"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("e1.png"), "--mask", dir.file("mask.png"), "-q",
          "-o", out + "c.png"}},
    };
  }
  static std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
};

}  // namespace

TEST_F(CliFlags, EveryCommandRunsWithTheFixtureArguments) {
  for (const auto& [name, args] : commands()) {
    SCOPED_TRACE(name);
    const auto r = run_chiaro(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
}

TEST_F(CliFlags, ThreadCountsOutsideZeroTo256AreRefusedByEveryCommand) {
  // 1100 used to hang render and soften; -1 was taken for "all cores".
  for (const auto& [name, args] : commands()) {
    for (const char* threads : {"-1", "257", "1100", "2x"}) {
      SCOPED_TRACE(name + " --threads " + threads);
      const auto r = run_chiaro_limited(with(args, {"--threads", threads}), 30);
      EXPECT_FALSE(r.timed_out);
      expect_refused(r, 2, {"--threads", threads});
      EXPECT_EQ(test::entries_count(dir.file("out")), 0);
    }
  }
}

TEST(ThreadPoolLimits, AnAbsurdCountIsAnErrorNotAHang) {
  EXPECT_THROW(ThreadPool(-1), Error);
  EXPECT_THROW(ThreadPool(257), Error);  // kMaxThreads + 1
  EXPECT_THROW(ThreadPool(1100), Error);
  ThreadPool pool(4);
  EXPECT_EQ(pool.size(), 4);
}

TEST_F(CliFlags, NegativeSeedsAreRefused) {
  const auto cmds = commands();
  expect_refused(run_chiaro(with(cmds.at("pattern"), {"--seed", "-1"})), 2, {"--seed"});
  expect_refused(run_chiaro(with(cmds.at("render"), {"--seed", "-1"})), 2, {"--seed"});
  expect_refused(run_chiaro(with(cmds.at("render"), {"--seed", "18446744073709551616"})), 2, {"--seed"});
  EXPECT_EQ(test::entries_count(dir.file("out")), 0);
  EXPECT_EQ(run_chiaro(with(cmds.at("render"), {"--seed", "18446744073709551615"})).exit_code, 0);
}

TEST_F(CliFlags, NumericFlagsOutOfRangeAreRefusedNamingTheFlag) {
  const auto cmds = commands();
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"animate", {"--fps", "nan"}},
      {"animate", {"--fps", "inf"}},
      {"animate", {"--fps", "0"}},
      {"animate", {"--fps", "-24"}},
      {"animate", {"--fps", "100000"}},
      {"animate", {"--frames", ""}},
      {"render", {"--frames", ""}},
      {"render", {"--spp", "0"}},
      {"lightview", {"--spp", "-3"}},
      {"shade", {"--spp", "5000"}},
      {"pattern", {"--candidates", "0"}},
      {"pattern", {"--time-limit", "nan"}},
      {"pattern", {"--max-iterations", "-5"}},
      {"pattern", {"--target-z", "-0.5"}},
      {"pattern", {"--every", "0"}},
      {"composite", {"--mask-tolerance", "nan"}},
      {"composite", {"--feather", "-1"}},
      {"composite", {"--levels", "-1"}},
      {"composite", {"--mask-colors", ""}},
  };
  for (const auto& [name, flag] : cases) {
    SCOPED_TRACE(name + " " + flag[0] + " '" + flag[1] + "'");
    expect_refused(run_chiaro(with(cmds.at(name), flag)), 2, {flag[0]});
    EXPECT_EQ(test::entries_count(dir.file("out")), 0);
  }
}

TEST_F(CliFlags, AFolderGivenAsAMaskIsCalledAFolder) {
  fs::create_directories(dir.path() / "masks");
  const auto cmds = commands();
  for (const char* name : {"render", "lightview", "shade"}) {
    SCOPED_TRACE(name);
    const auto r = run_chiaro(with(cmds.at(name), {"--mask", dir.file("masks")}));
    expect_refused(r, 2, {"masks", "folder"});
    EXPECT_EQ(r.err.find("no such file"), std::string::npos) << r.err;
  }
}

TEST_F(CliFlags, DuplicateMaskColoursAreNamedWithTheirPositions) {
  const auto r = run_chiaro(with(commands().at("composite"), {"--mask-colors", "#ff0000,#FF0000"}));
  expect_refused(r, 2, {"--mask-colors", "#ff0000", "1", "2"});
  EXPECT_EQ(r.err.find("unlisted"), std::string::npos) << r.err;
  try {
    parse_mask_colours("#00ff00, #ff00ff,#0000ff,#ff00ff", "--mask-colors");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("#ff00ff"), std::string::npos) << m;
    EXPECT_NE(m.find("items 2 and 4"), std::string::npos) << m;
  }
}

TEST_F(CliFlags, FrameSpecsNameTheLimit) {
  const auto cmds = commands();
  expect_refused(run_chiaro(with(cmds.at("render"), {"--frames", "1234567890"})), 2, {"--frames", "too large", "99999999"});
  // Refused at once, before the list is built (it took 6 s and 655 MB).
  const auto r = run_chiaro_limited({"render", dir.file("scene.toml"), "-q", "--frames", "0-99999999", "-o",
                                     dir.file("out/r.####.png")},
                                    20, 2 * kGiB);
  EXPECT_FALSE(r.timed_out);
  expect_refused(r, 2, {"--frames", "too many frames", "1000000"});
  EXPECT_EQ(test::entries_count(dir.file("out")), 0);
}

TEST_F(CliFlags, ACameraErrorNamesWhereTheNameCameFrom) {
  // render.camera in the scene file: file:line (this held already).
  std::string scene = kScene;
  scene.replace(scene.find("[render]\n"), 9, "[render]\ncamera = \"nope\"\n");
  test::write_file(dir.file("bad.toml"), scene);
  expect_refused(run_chiaro({"render", dir.file("bad.toml"), "-q", "-o", dir.file("out/r.png")}), 2,
                 {"bad.toml:3:", "nope", "main"});
  // A camera named on the command line: the flag.
  expect_refused(run_chiaro({"render", dir.file("scene.toml"), "--camera", "nope", "-q", "-o", dir.file("out/r.png")}), 2,
                 {"--camera", "nope", "main"});
  expect_refused(run_chiaro({"shade", "--camera", "nope", "-q", "-o", dir.file("out/s.png")}), 2, {"--camera", "nope"});
  // A stroke's camera: the strokes file and the stroke's JSON path.
  test::write_file(dir.file("bad.json"), R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "main",
      "size": [96, 54], "mode": "increase", "radius": 0.1, "amount": 0.5, "alpha": 0.35, "path": [[23, 21]]},
      {"camera": "nope", "size": [96, 54], "mode": "increase", "radius": 0.1, "amount": 0.5, "alpha": 0.35,
      "path": [[23, 21]]}]})");
  expect_refused(run_chiaro({"paint", "--strokes", dir.file("bad.json"), "-q", "-o", dir.file("out/b.cbrt")}), 2,
                 {"bad.json", "strokes[1].camera", "nope", "main"});
  EXPECT_EQ(test::entries_count(dir.file("out")), 0);
}

TEST_F(CliFlags, RendersOverTheMemoryBudgetAreRefusedBeforeAllocating) {
  const auto cmds = commands();
  const std::map<std::string, std::vector<std::string>> big = {
      {"render", {"render", dir.file("scene.toml")}}, {"lightview", {"lightview", dir.file("scene.toml")}}, {"shade", {"shade"}}};
  for (const auto& [name, args] : big) {
    SCOPED_TRACE(name);
    // Below the 32768 cap a side, but 25 AOV channels of 20000x20000 are 40 GB.
    const auto r = run_chiaro_limited(with(args, {"--size", "20000x20000", "-q", "-o", dir.file("out/" + name + ".png")}),
                                      60, 6 * kGiB);
    EXPECT_FALSE(r.timed_out);
    expect_refused(r, 2, {"--max-memory", "20000x20000", "GB"});
    EXPECT_EQ(test::entries_count(dir.file("out")), 0);
  }
  // The budget is the flag's: a small one refuses a small render, a valid value is checked.
  expect_refused(run_chiaro(with(cmds.at("render"), {"--size", "2000x2000", "--max-memory", "0.1"})), 2,
                 {"--max-memory", "2000x2000"});
  expect_refused(run_chiaro(with(cmds.at("render"), {"--max-memory", "nan"})), 2, {"--max-memory"});
  EXPECT_EQ(test::entries_count(dir.file("out")), 0);
  EXPECT_EQ(run_chiaro(with(cmds.at("render"), {"--max-memory", "0.5"})).exit_code, 0);
}
