// Outputs never destroy inputs or leave debris: an output that is an
// input (by file identity, not by name) or two outputs that are one file are refused; a
// command with one result writes all of its files or none; a sequence checks every input
// before its first frame, and a folder at a frame's path is an error, not a finished frame.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>

#include "chiaro/core/image.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::expect_refused;
using test::run_chiaro;
namespace fs = std::filesystem;

namespace {

const std::string kScene = test::scene_toml();

class CliOutputs : public ::testing::Test {
 protected:
  test::TempDir dir;
  void SetUp() override {
    test::write_file(dir.file("scene.toml"), kScene);
    write_image(dir.file("m.png"), Image(16, 16, 1, 0.5f));
    for (int f = 1; f <= 2; ++f) write_image(dir.file("m.000" + std::to_string(f) + ".png"), Image(16, 16, 1, 0.5f));
    Image guide(32, 32, 1, 0.0f);
    for (int y = 8; y < 24; ++y)
      for (int x = 8; x < 24; ++x) guide.at(x, y, 0) = 1.0f;
    write_image(dir.file("g.png"), guide);
    for (int i = 0; i < 2; ++i) write_image(dir.file("e" + std::to_string(i) + ".png"), Image(16, 16, 3, 0.3f * float(i + 1)));
    Image mask(16, 16, 3, 0.0f);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 8; ++x) mask.at(x, y, 0) = 1.0f;
    for (int y = 0; y < 16; ++y)
      for (int x = 8; x < 16; ++x) mask.at(x, y, 1) = 1.0f;
    write_image(dir.file("mask.png"), mask);
    fs::create_directories(dir.path() / "sub");
  }
  std::string pattern(const std::string& name) {
    const auto r = run_chiaro({"pattern", "--size", "32x32", "--max-iterations", "3", "-q", "--no-timing", "-o",
                               dir.file(name)});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return dir.file(name);
  }
  // Every file of the folder with its bytes: inputs are unchanged and nothing appeared.
  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
      const std::string name = e.path().lexically_relative(dir.path()).string();
      files[name] = fs::is_directory(e.path()) ? "<dir>" : test::read_file(e.path().string());
    }
    return files;
  }
};

}  // namespace

TEST_F(CliOutputs, CompositeRefusesAnOutputThatIsAnExposureOrTheMask) {
  const auto before = snapshot();
  // The same file under another name: a detour through a folder, a hard link, a symbolic link.
  const auto r1 = run_chiaro({"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("e1.png"), "--mask",
                              dir.file("mask.png"), "-q", "-o", dir.file("sub/../e0.png")});
  expect_refused(r1, 2, {"e0.png", "--exposure"});
  ASSERT_EQ(::link(dir.file("mask.png").c_str(), dir.file("alias.png").c_str()), 0);
  auto with_alias = before;
  with_alias["alias.png"] = before.at("mask.png");
  const auto r2 = run_chiaro({"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("e1.png"), "--mask",
                              dir.file("mask.png"), "-q", "-o", dir.file("alias.png")});
  expect_refused(r2, 2, {"alias.png", "--mask"});
  fs::create_symlink(dir.file("e1.png"), dir.file("link.png"));
  with_alias["link.png"] = before.at("e1.png");
  const auto r3 = run_chiaro({"composite", "--exposure", dir.file("e0.png"), "--exposure", dir.file("e1.png"), "--mask",
                              dir.file("mask.png"), "-q", "-o", dir.file("link.png")});
  expect_refused(r3, 2, {"link.png"});
  EXPECT_EQ(snapshot(), with_alias);
}

TEST_F(CliOutputs, PatternRefusesAnOutputOverItsGuideOrTwoOutputsInOneFile) {
  const auto before = snapshot();
  const auto r1 = run_chiaro({"pattern", "--guide", dir.file("g.png"), "--size", "32x32", "--max-iterations", "2", "-q",
                              "-o", dir.file("p.json"), "--mask", dir.file("sub/../g.png")});
  expect_refused(r1, 2, {"g.png", "--guide"});
  const auto r2 = run_chiaro({"pattern", "--size", "32x32", "--max-iterations", "2", "-q", "-o", dir.file("x.png"),
                              "--mask", dir.file("x.png")});
  expect_refused(r2, 2, {"x.png", "--mask"});
  const auto r3 = run_chiaro({"pattern", "--size", "32x32", "--max-iterations", "2", "-q", "-o", dir.file("p.json"),
                              "--log", dir.file("p.json")});
  expect_refused(r3, 2, {"p.json", "--log"});
  EXPECT_EQ(snapshot(), before);
}

TEST_F(CliOutputs, PatternWritesAllItsFilesOrNone) {
  // The mask's temporary name is too long for the file system: writing it fails, and the
  // pattern file (written fine) must not stay behind alone.
  const auto before = snapshot();
  const std::string long_mask = dir.file(std::string(245, 'm') + ".png");
  const auto r = run_chiaro({"pattern", "--size", "32x32", "--max-iterations", "2", "-q", "-o", dir.file("p.json"),
                             "--mask", long_mask, "--log", dir.file("log.csv")});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(test::line_count(r.err), 1) << r.err;
  EXPECT_EQ(snapshot(), before);
}

TEST_F(CliOutputs, SoftenRefusesAnOutputOverItsFilterButUpdatesThePatternInPlace) {
  const std::string p = pattern("p.json");
  write_image(dir.file("f.png"), Image(5, 5, 1, 1.0f));
  const auto before = snapshot();
  const auto r = run_chiaro({"soften", p, "--filter", dir.file("f.png"), "-q", "-o", dir.file("sub/../f.png")});
  expect_refused(r, 2, {"f.png", "--filter"});
  EXPECT_EQ(snapshot(), before);
  // --update writes back into PATTERN.json: that is its purpose.
  EXPECT_EQ(run_chiaro({"soften", p, "--update", "-q", "-o", dir.file("soft.png")}).exit_code, 0);
}

TEST_F(CliOutputs, RenderAndShadeRefuseAnOutputOverTheMask) {
  const auto before = snapshot();
  expect_refused(run_chiaro({"render", dir.file("scene.toml"), "--mask", dir.file("m.png"), "-q", "-o",
                             dir.file("sub/../m.png")}),
                 2, {"m.png", "--mask"});
  expect_refused(run_chiaro({"render", dir.file("scene.toml"), "-q", "-o", dir.file("r.png"), "--id-mask",
                             dir.file("sub/../r.png")}),
                 2, {"r.png", "--id-mask"});
  expect_refused(run_chiaro({"shade", "--size", "16x16", "--mask", dir.file("m.png"), "-q", "-o", dir.file("./m.png")}), 2,
                 {"m.png", "--mask"});
  EXPECT_EQ(snapshot(), before);
}

TEST_F(CliOutputs, LightviewRefusesASidecarOverAnotherFile) {
  const std::string p = pattern("pattern.json");
  const auto before = snapshot();
  expect_refused(run_chiaro({"lightview", dir.file("scene.toml"), "--size", "16x16", "-q", "-o", dir.file("pattern.png")}),
                 2, {"pattern.json"});
  test::write_file(dir.file("notes.json"), "{\"mine\": true}\n");
  auto with_notes = before;
  with_notes["notes.json"] = "{\"mine\": true}\n";
  expect_refused(run_chiaro({"lightview", dir.file("scene.toml"), "--size", "16x16", "-q", "-o", dir.file("notes.exr")}),
                 2, {"notes.json"});
  EXPECT_EQ(snapshot(), with_notes);
  // Its own view file from an earlier run is replaced, as before.
  ASSERT_EQ(run_chiaro({"lightview", dir.file("scene.toml"), "--size", "16x16", "-q", "-o", dir.file("v.png")}).exit_code, 0);
  const auto again = run_chiaro({"lightview", dir.file("scene.toml"), "--size", "32x32", "-q", "-o", dir.file("v.png")});
  EXPECT_EQ(again.exit_code, 0) << again.err;
}

TEST_F(CliOutputs, PaintWritesBackItsBrightnessInPlace) {
  const std::string strokes = dir.file("s.json");
  test::write_file(strokes, R"({"format": "chiaro-strokes", "version": 1, "strokes": [{"camera": "main", "size": [96, 54],
    "mode": "increase", "radius": 0.1, "amount": 0.5, "alpha": 0.35, "path": [[23, 21], [24, 28]]}]})");
  ASSERT_EQ(run_chiaro({"paint", "--strokes", strokes, "-q", "-o", dir.file("b.cbrt")}).exit_code, 0);
  const auto r = run_chiaro({"paint", "--strokes", strokes, "--brightness", dir.file("b.cbrt"), "-q", "-o", dir.file("b.cbrt")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(CliOutputs, AFolderAtAFramePathIsAnErrorNotAFinishedFrame) {
  const std::string p = pattern("p.json");
  fs::create_directories(dir.path() / "anim" / "mask.0002.png");
  const auto a = run_chiaro({"animate", p, "--frames", "1-3", "--size", "32x32", "-q", "-o", dir.file("anim/mask.####.png")});
  expect_refused(a, 2, {"mask.0002.png", "folder"});
  EXPECT_EQ(test::entries_count(dir.file("anim")), 1);  // nothing rendered: checked before frame 1
  fs::create_directories(dir.path() / "frames" / "b.0002.png");
  const auto r = run_chiaro({"render", dir.file("scene.toml"), "--frames", "1-3", "-q", "-o", dir.file("frames/b.####.png")});
  expect_refused(r, 2, {"b.0002.png", "folder"});
  EXPECT_EQ(test::entries_count(dir.file("frames")), 1);
}

TEST_F(CliOutputs, RenderChecksEveryMaskFrameBeforeWritingAnything) {
  test::write_file(dir.file("m.0002.png"), "not a png at all");
  const auto before = snapshot();
  const auto r = run_chiaro({"render", dir.file("scene.toml"), "--mask", dir.file("m.####.png"), "--frames", "1-2", "-q",
                             "--id-mask", dir.file("ids.png"), "-o", dir.file("new/b.####.png")});
  expect_refused(r, 2, {"m.0002.png"});
  EXPECT_EQ(snapshot(), before);  // no frame 1, no id mask, no folder "new"
  // A mask frame of another size than frame 1: the plane would change between frames.
  write_image(dir.file("m.0002.png"), Image(16, 32, 1, 0.5f));
  const auto before2 = snapshot();
  const auto r2 = run_chiaro({"render", dir.file("scene.toml"), "--mask", dir.file("m.####.png"), "--frames", "1-2", "-q",
                              "-o", dir.file("new/b.####.png")});
  expect_refused(r2, 2, {"m.0002.png", "16x32"});
  EXPECT_EQ(snapshot(), before2);
}
