// The studio's model (src/studio): actions, the log and its replay, undo, leaf edits, regions,
// and that what it writes equals the CLI's output for the same files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "chiaro/core/error.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/studio/studio.h"
#include "helpers.h"

namespace chiaro::studio {
namespace {

using nlohmann::json;
using test::TempDir;
namespace fs = std::filesystem;

// A small session: a 96x96 guide with a dark blob, 30 iterations, 4 candidates.
json session_actions() {
  return json::array({
      {{"do", "new"}, {"width", 96}, {"height", 96}, {"value", 1.0}},
      {{"do", "stroke"}, {"points", {{30, 30}, {60, 50}}}, {"size", 30}, {"softness", 0.3}, {"value", 0.0}},
      {{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 30}},
      {{"do", "set"}, {"key", "pattern.candidates"}, {"value", 4}},
      {{"do", "set"}, {"key", "pattern.shape_size"}, {"value", 0.08}},
      {{"do", "start"}},
      {{"do", "wait"}},
      {{"do", "save"}},
  });
}

Document document_of(const Studio& s) {
  Document d;
  s.snapshot(d);
  return d;
}

std::unique_ptr<Studio> replayed(const std::string& dir, const json& actions, int threads = 2) {
  auto s = std::make_unique<Studio>(dir, test::context(threads), Studio::Mode::Replay);
  s->replay(actions);
  return s;
}

TEST(StudioBrush, HardStrokeCoversItsRadiusOnly) {
  Image g(20, 10, 1, 1.0f);
  paint_stroke(g, {{5.0, 5.0}, {15.0, 5.0}}, 4.0, 0.0, 0.0f);
  EXPECT_EQ(g.at(10, 4), 0.0f);   // centre (10.5, 4.5): 0.5 from the line
  EXPECT_EQ(g.at(10, 6), 0.0f);   // 1.5 from the line, radius 2
  EXPECT_EQ(g.at(10, 7), 1.0f);   // 2.5 from the line
  EXPECT_EQ(g.at(2, 5), 1.0f);    // 2.5 beyond the first end
  EXPECT_EQ(g.at(3, 5), 0.0f);    // 1.5 beyond it
}

TEST(StudioBrush, SoftEdgeFollowsSmoothstepAndDoesNotAccumulate) {
  Image g(40, 40, 1, 0.0f);
  // Radius 10, soft over the outer half (5 to 10). Pixel (27, 20)'s centre (27.5, 20.5) is
  // hypot(7.5, 0.5) from (20, 20): t = (10 - d) / 5, coverage smoothstep(t). Three dabs at the
  // same point paint it once.
  paint_stroke(g, {{20.0, 20.0}, {20.0, 20.0}, {20.0, 20.0}}, 20.0, 0.5, 1.0f);
  const double d = std::hypot(7.5, 0.5), t = (10.0 - d) / 5.0, expected = t * t * (3 - 2 * t);
  EXPECT_NEAR(g.at(27, 20), expected, 1e-6);
  EXPECT_EQ(g.at(20, 20), 1.0f);
  EXPECT_EQ(g.at(31, 20), 0.0f);
}

TEST(StudioModel, ReplayWritesWhatTheCliWritesForTheSameFiles) {
  TempDir dir;
  const std::string project = dir.file("p");
  { auto s = replayed(project, session_actions()); }
  const ProjectPaths paths(project);
  const Pattern studio = load_pattern(paths.pattern);
  EXPECT_EQ(studio.iterations, 30);
  EXPECT_EQ(studio.stop_reason, "max_iterations");
  EXPECT_GT(studio.instances.size(), 0u);

  // The CLI, in the project folder, on the project's files.
  const std::string cli_out = dir.file("cli.json");
  const auto r = test::run_chiaro({"pattern", "--guide", paths.guide, "--config", paths.config, "--no-timing", "-q",
                                   "-o", cli_out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The CLI records the guide's path as given; the studio records it relative to the project.
  Pattern cli = load_pattern(cli_out);
  EXPECT_EQ(cli.guide.source, paths.guide);
  cli.guide.source = "guide.png";
  EXPECT_EQ(pattern_to_json(cli, false), test::read_file(paths.pattern));
}

TEST(StudioModel, TheSoftObjectiveWritesWhatTheCliWritesWithItsSoftenRecorded) {
  TempDir dir;
  const std::string project = dir.file("p");
  json actions = session_actions();
  const json soft = {{"do", "set"}, {"key", "pattern.objective"}, {"value", "soft"}};
  actions.insert(actions.begin() + 2, soft);
  { auto s = replayed(project, actions); }
  const ProjectPaths paths(project);
  const Pattern studio = load_pattern(paths.pattern);
  EXPECT_EQ(studio.iterations, 30);
  EXPECT_FALSE(studio.soften.is_null()) << "a soft-objective pattern records its [soften]";
  const std::string cli_out = dir.file("cli.json");
  const auto r = test::run_chiaro({"pattern", "--guide", paths.guide, "--config", paths.config, "--no-timing", "-q",
                                   "-o", cli_out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Pattern cli = load_pattern(cli_out);
  cli.guide.source = "guide.png";
  EXPECT_EQ(pattern_to_json(cli, false), test::read_file(paths.pattern));
}

TEST(StudioModel, InteractiveSessionWithPausesReplaysToTheSameBytes) {
  TempDir dir;
  const std::string live = dir.file("live"), again = dir.file("again");
  {
    Studio s(live, test::context(2));
    json actions = session_actions();
    for (std::size_t i = 0; i + 2 < actions.size(); ++i) s.submit(actions[i]);  // up to start
    s.submit({{"do", "pause"}});
    s.wait_idle();
    s.submit({{"do", "resume"}});
    s.submit({{"do", "pause"}});
    s.wait_idle();
    const Document d = document_of(s);
    ASSERT_EQ(d.run, RunState::Paused) << d.message;
    // An edit between iterations: lock and move the first leaf, if there is one yet.
    if (!d.pattern.instances.empty()) s.submit({{"do", "move"}, {"ids", {0}}, {"dx", 0.05}, {"dy", 0.0}});
    s.submit({{"do", "resume"}});
    s.wait_idle();
    s.submit({{"do", "save"}});
    s.wait_idle();
    EXPECT_EQ(document_of(s).message, "");
  }
  const ProjectPaths lp(live);
  const json log = json::parse(test::read_file(lp.log));
  ASSERT_TRUE(log.is_array());
  EXPECT_EQ(log[0]["do"], "open");
  bool ended = false;
  for (const json& a : log) {
    EXPECT_TRUE(a.contains("iteration")) << a.dump();
    ended = ended || a["do"] == "end";
  }
  EXPECT_TRUE(ended) << log.dump(1);
  {
    Studio s(again, test::context(1), Studio::Mode::Replay);
    s.replay(lp.log);
  }
  const ProjectPaths ap(again);
  EXPECT_EQ(test::read_file(ap.pattern), test::read_file(lp.pattern));
  EXPECT_EQ(test::read_file(ap.config), test::read_file(lp.config));
  EXPECT_EQ(test::read_file(ap.guide), test::read_file(lp.guide));
}

TEST(StudioModel, UndoRestoresTheExactStateAndRedoReappliesIt) {
  TempDir dir;
  auto s = replayed(dir.file("p"), session_actions());
  const Document before = document_of(*s);
  s->submit({{"do", "stroke"}, {"points", {{10, 10}, {80, 80}}}, {"size", 12}, {"value", 0.0}});
  s->submit({{"do", "delete"}, {"ids", {0, 1}}});
  const Document edited = document_of(*s);
  EXPECT_EQ(edited.pattern.instances.size() + 2, before.pattern.instances.size());
  EXPECT_NE(edited.guide.pixels, before.guide.pixels);
  s->submit({{"do", "undo"}});
  s->submit({{"do", "undo"}});
  const Document undone = document_of(*s);
  EXPECT_EQ(undone.guide.pixels, before.guide.pixels);
  EXPECT_EQ(undone.pattern.instances, before.pattern.instances);
  EXPECT_TRUE(undone.can_redo);
  s->submit({{"do", "redo"}});
  s->submit({{"do", "redo"}});
  const Document redone = document_of(*s);
  EXPECT_EQ(redone.guide.pixels, edited.guide.pixels);
  EXPECT_EQ(redone.pattern.instances, edited.pattern.instances);
  // A run is one undo step.
  s->submit({{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 60}});
  const Document before_run = document_of(*s);
  s->submit({{"do", "start"}});
  s->submit({{"do", "wait"}});
  EXPECT_EQ(document_of(*s).pattern.iterations, 60);
  s->submit({{"do", "undo"}});
  const Document after_undo = document_of(*s);
  EXPECT_EQ(after_undo.pattern.instances, before_run.pattern.instances);
  EXPECT_EQ(after_undo.pattern.iterations, before_run.pattern.iterations);
}

TEST(StudioModel, LeafEditChangesExactlyThatLeafInThePatternFile) {
  TempDir dir;
  auto s = replayed(dir.file("p"), session_actions());
  const ProjectPaths paths(dir.file("p"));
  const json before = json::parse(test::read_file(paths.pattern));
  ASSERT_GT(before["instances"].size(), 2u);
  s->submit({{"do", "rotate"}, {"ids", {1}}, {"degrees", 30.0}});
  s->submit({{"do", "set_leaf"}, {"ids", {1}}, {"layer", 1}, {"colour", 2}});
  s->submit({{"do", "save"}});
  const json after = json::parse(test::read_file(paths.pattern));
  ASSERT_EQ(after["instances"].size(), before["instances"].size());
  for (std::size_t i = 0; i < before["instances"].size(); ++i) {
    if (i == 1) continue;
    EXPECT_EQ(after["instances"][i], before["instances"][i]) << i;
  }
  json expected = before["instances"][1];
  expected["rot_z"] = before["instances"][1]["rot_z"].get<double>() + 30.0;
  expected["layer"] = 1;
  expected["colour"] = 2;
  EXPECT_EQ(after["instances"][1]["rot_z"], expected["rot_z"]);
  EXPECT_EQ(after["instances"][1]["layer"], 1);
  EXPECT_EQ(after["instances"][1]["colour"], 2);
  EXPECT_EQ(after["instances"][1]["x"], before["instances"][1]["x"]);
  EXPECT_EQ(after["instances"][1]["scale"], before["instances"][1]["scale"]);
}

TEST(StudioModel, RegionReoptimisationLeavesTheMaskOutsideTheSameAndEqualsTheCli) {
  TempDir dir;
  const std::string project = dir.file("p");
  auto s = replayed(project, session_actions());
  const ProjectPaths paths(project);
  const std::string before_file = dir.file("before.json");
  fs::copy_file(paths.pattern, before_file);
  const Document before = document_of(*s);
  s->submit({{"do", "stroke"}, {"points", {{70, 70}}}, {"size", 30}, {"value", 0.0}});
  s->submit({{"do", "region_rect"}, {"rect", {48, 48, 96, 96}}});
  s->submit({{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 50}});
  s->submit({{"do", "start"}, {"region", true}});
  s->submit({{"do", "wait"}});
  s->submit({{"do", "save"}});
  const Document after = document_of(*s);
  EXPECT_EQ(after.pattern.iterations, 50);
  int changed_inside = 0;
  for (int y = 0; y < 96; ++y) {
    for (int x = 0; x < 96; ++x) {
      const bool inside = x >= 48 && y >= 48;
      if (!inside) {
        ASSERT_EQ(after.mask.at(x, y), before.mask.at(x, y)) << x << "," << y;
      }
      changed_inside += inside && after.mask.at(x, y) != before.mask.at(x, y);
    }
  }
  EXPECT_GT(changed_inside, 0);
  // The CLI continuing the saved pattern inside region.png writes the same pattern.
  const std::string cli_out = dir.file("cli.json");
  const auto r = test::run_chiaro({"pattern", "--continue", before_file, "--guide", paths.guide, "--config",
                                   paths.config, "--region", paths.region, "--no-timing", "-q", "-o", cli_out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Pattern cli = load_pattern(cli_out);
  cli.guide.source = "guide.png";
  EXPECT_EQ(pattern_to_json(cli, false), test::read_file(paths.pattern));
}

TEST(StudioModel, LockedLeavesSurviveARun) {
  TempDir dir;
  auto s = replayed(dir.file("p"), session_actions());
  const Document before = document_of(*s);
  ASSERT_GT(before.pattern.instances.size(), 3u);
  s->submit({{"do", "set_leaf"}, {"ids", {0, 2}}, {"locked", true}});
  s->submit({{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 120}});
  s->submit({{"do", "start"}});
  s->submit({{"do", "wait"}});
  const Document after = document_of(*s);
  for (std::uint32_t i : {0u, 2u}) {
    ShapeInstance locked = before.pattern.instances[i];
    locked.locked = true;
    EXPECT_NE(std::find(after.pattern.instances.begin(), after.pattern.instances.end(), locked),
              after.pattern.instances.end())
        << i;
  }
}

TEST(StudioModel, CorruptFilesAreRefusedAndChangeNothing) {
  TempDir dir;
  const std::string project = dir.file("p");
  { auto s = replayed(project, session_actions()); }
  const ProjectPaths paths(project);
  const std::string pattern_bytes = test::read_file(paths.pattern), log_bytes = test::read_file(paths.log);

  // A truncated image given to load_guide: the replay stops with the message; nothing changes.
  const std::string bad_png = dir.file("bad.png");
  test::write_file(bad_png, test::read_file(paths.guide).substr(0, 60));
  {
    Studio s(project, test::context(2));
    s.submit({{"do", "load_guide"}, {"path", bad_png}});
    s.wait_idle();
    const Document d = document_of(s);
    EXPECT_NE(d.message.find("bad.png"), std::string::npos) << d.message;
    EXPECT_FALSE(d.unsaved);
  }
  EXPECT_EQ(test::read_file(paths.pattern), pattern_bytes);

  // A corrupt pattern.json: opening the project throws naming it, and writes nothing.
  test::write_file(paths.pattern, "{\"format\": \"chiaro-pattern\", \"version\": 1, \"instances\": [");
  const auto log_before = test::read_file(paths.log);
  const std::string msg = test::error_of([&] { Studio s(project, test::context(2)); });
  EXPECT_NE(msg.find("pattern.json"), std::string::npos) << msg;
  EXPECT_EQ(test::read_file(paths.log), log_before);
  (void)log_bytes;
}

TEST(StudioModel, BadActionsNameTheirPath) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  EXPECT_NE(test::error_of([&] { s.submit({{"do", "paint"}}); }).find("\"paint\" is not an action"), std::string::npos);
  EXPECT_NE(test::error_of([&] { s.submit(json::array()); }).find("JSON object"), std::string::npos);
  EXPECT_NE(test::error_of([&] { s.submit({{"do", "stroke"}, {"points", {{1, 2}}}, {"size", 3}, {"value", 2.0}}); })
                .find("stroke.value = 2 is out of range"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { s.submit({{"do", "fill"}, {"value", 0.5}, {"colour", 1}}); }).find("fill.colour: unknown key"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { s.submit({{"do", "set"}, {"key", "pattern.cell"}, {"value", 1}}); }).find("pattern.cell"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { s.submit({{"do", "delete"}, {"ids", {3}}}); }).find("delete.ids[0]"), std::string::npos);
  EXPECT_NE(test::error_of([&] { s.submit({{"do", "start"}, {"region", true}}); }).find("no region"), std::string::npos);
  // None of them changed the document or reached the log.
  const Document d = document_of(s);
  EXPECT_EQ(d.pattern.instances.size(), 0u);
  EXPECT_FALSE(d.can_undo);
}

TEST(StudioModel, ExportsEqualTheCliOutputsForTheProjectFiles) {
  TempDir dir;
  const std::string project = dir.file("p");
  auto s = replayed(project, session_actions());
  s->submit({{"do", "set"}, {"key", "motion.length"}, {"value", 6}});
  s->submit({{"do", "set"}, {"key", "motion.frames"}, {"value", 64}});
  s->submit({{"do", "save"}});
  for (const char* what : {"pattern", "mask", "soft", "frames", "video"}) s->submit({{"do", "export"}, {"what", what}});
  const ProjectPaths paths(project);
  const std::string out = paths.exports;
  EXPECT_EQ(test::read_file(out + "/pattern.json"), test::read_file(paths.pattern));

  const auto mask = test::run_chiaro({"pattern", "--from", paths.pattern, "--mask", dir.file("mask.png"), "-q"});
  ASSERT_EQ(mask.exit_code, 0) << mask.err;
  EXPECT_EQ(test::read_file(out + "/mask.png"), test::read_file(dir.file("mask.png")));

  const auto soft = test::run_chiaro({"soften", paths.pattern, "--config", paths.config, "-o", dir.file("soft.png"), "-q"});
  ASSERT_EQ(soft.exit_code, 0) << soft.err;
  EXPECT_EQ(test::read_file(out + "/mask_soft.png"), test::read_file(dir.file("soft.png")));

  const auto anim = test::run_chiaro({"animate", paths.pattern, "--config", paths.config, "-o",
                                      dir.file("frames/mask.####.png"), "--video", dir.file("breeze.mp4"), "-q"});
  ASSERT_EQ(anim.exit_code, 0) << anim.err;
  for (int f = 1; f <= 6; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "/mask.%04d.png", f);
    EXPECT_EQ(test::read_file(out + "/frames" + name), test::read_file(dir.file("frames") + name)) << f;
  }
  EXPECT_FALSE(fs::exists(out + "/frames/mask.0007.png"));
  // The videos decode to the same frames.
  auto decoded = [&](const std::string& mp4) {
    const std::string raw = mp4 + ".raw";
    const std::string cmd = "ffmpeg -loglevel error -y -i '" + mp4 + "' -f rawvideo -pix_fmt gray '" + raw + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return test::read_file(raw);
  };
  const std::string a = decoded(out + "/breeze.mp4"), b = decoded(dir.file("breeze.mp4"));
  EXPECT_EQ(a.size(), std::size_t(96 * 96 * 6));
  EXPECT_TRUE(a == b);
}

// The shipped example logs replay as they stand, and the log a replay writes replays to
// the same files again.
TEST(StudioExamples, EveryExampleLogReplaysAndItsOwnLogReplaysToTheSameFiles) {
  const fs::path examples = fs::path(CHIARO_SOURCE_DIR) / "examples" / "studio";
  int logs = 0;
  for (const auto& entry : fs::directory_iterator(examples)) {
    if (entry.path().extension() != ".json") continue;
    ++logs;
    SCOPED_TRACE(entry.path().string());
    TempDir dir;
    const std::string first = dir.file("first"), second = dir.file("second");
    {
      Studio s(first, test::context(2), Studio::Mode::Replay);
      s.replay(entry.path().string());
      EXPECT_EQ(document_of(s).message, "");
    }
    {
      Studio s(second, test::context(1), Studio::Mode::Replay);
      s.replay(ProjectPaths(first).log);
    }
    // The pattern logs write the pattern's files; the material log (paint_material.json)
    // the material workspace's.
    const bool material = fs::exists(first + "/scene.toml");
    const std::vector<const char*> pattern_files{"pattern.json", "guide.png", "chiaro.toml", "out/pattern.json",
                                                 "out/mask.png"};
    const std::vector<const char*> material_files{"scene.toml", "brightness/figure.cbrt", "out/studio_main.png",
                                                  "out/strokes.json", "out/strokes_base.cbrt"};
    for (const char* name : material ? material_files : pattern_files) {
      ASSERT_TRUE(fs::exists(first + "/" + std::string(name))) << name;
      EXPECT_EQ(test::read_file(first + "/" + std::string(name)), test::read_file(second + "/" + std::string(name))) << name;
    }
  }
  EXPECT_GE(logs, 2);
}

TEST(StudioExamples, EditExampleKeepsItsLockedLeavesAndTheMaskOutsideItsRegions) {
  TempDir dir;
  const std::string project = dir.file("p");
  Studio s(project, test::context(2), Studio::Mode::Replay);
  Document after_first_run, before_region;
  s.replay((fs::path(CHIARO_SOURCE_DIR) / "examples/studio/edit_and_reoptimise.json").string(),
           [&](const json& a) {
             if (a["do"] == "wait" && after_first_run.version == 0) after_first_run = document_of(s);
             if (a["do"] == "region_rect") before_region = document_of(s);
           });
  const Document end = document_of(s);
  int locked = 0;
  for (const ShapeInstance& i : end.pattern.instances) locked += i.locked;
  EXPECT_EQ(locked, 3);
  // The region run changed nothing outside [160, 256) x [0, 110) or the last stroke's
  // neighbourhood (bottom left).
  for (int y = 0; y < 256; ++y) {
    for (int x = 0; x < 256; ++x) {
      const bool in_region = x >= 160 && y < 110, near_stroke = x < 140 && y > 150;
      if (!in_region && !near_stroke) {
        ASSERT_EQ(end.mask.at(x, y), before_region.mask.at(x, y)) << x << "," << y;
      }
    }
  }
  EXPECT_EQ(end.pattern.iterations, 390);
}

TEST(StudioModel, StoppingMidRunKeepsTheBestPatternAndLogsWhereItStopped) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2));
  s.submit({{"do", "load_guide"}, {"path", "builtin:ellipse"}});
  s.submit({{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 0}});  // no end of its own
  s.submit({{"do", "start"}});
  Document d;
  for (int i = 0; i < 2000 && (d.history.size() < 20); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    s.snapshot(d);
  }
  ASSERT_GE(d.history.size(), 20u) << d.message;
  s.submit({{"do", "stop"}});
  s.wait_idle();
  s.snapshot(d);
  EXPECT_EQ(d.run, RunState::Idle);
  EXPECT_EQ(d.pattern.stop_reason, "interrupted");
  ASSERT_GE(d.pattern.iterations, 20);
  // The pattern kept is the reference: the lowest z of the run (only improvements are accepted).
  double best = 1.0;
  for (const IterationStats& st : d.history) best = std::min(best, st.z_reference);
  EXPECT_DOUBLE_EQ(d.pattern.z, best);
  EXPECT_EQ(d.pattern.iterations, d.history.back().iteration);
  const json log = json::parse(test::read_file(s.paths().log));
  EXPECT_EQ(log.back()["do"], "stop");
  EXPECT_EQ(log.back()["iteration"], d.pattern.iterations);
}

TEST(StudioModel, UnsavedWorkOfASessionThatDidNotSaveIsRecovered) {
  TempDir dir;
  const std::string project = dir.file("p");
  { auto s = replayed(project, session_actions()); }  // saved
  const ProjectPaths paths(project);
  const std::string saved_guide = test::read_file(paths.guide);
  Document painted;
  {
    Studio s(project, test::context(2));
    s.submit({{"do", "stroke"}, {"points", {{10, 80}, {80, 10}}}, {"size", 9}, {"value", 0.0}});
    s.submit({{"do", "delete"}, {"ids", {0}}});
    s.wait_idle();
    painted = document_of(s);
    ASSERT_TRUE(painted.unsaved);
  }  // no save, no discard: as if it had crashed
  EXPECT_EQ(test::read_file(paths.guide), saved_guide);
  EXPECT_TRUE(fs::exists(paths.autosave + "/pattern.json"));
  {
    Studio s(project, test::context(2));
    const Document d = document_of(s);
    EXPECT_NE(d.message.find("recovered"), std::string::npos) << d.message;
    EXPECT_TRUE(d.unsaved && d.can_undo);
    EXPECT_EQ(d.guide.pixels, painted.guide.pixels);
    EXPECT_EQ(d.pattern.instances, painted.pattern.instances);
    s.submit({{"do", "undo"}});  // back to the saved files
    s.wait_idle();
    EXPECT_EQ(document_of(s).pattern.instances.size(), painted.pattern.instances.size() + 1);
    s.submit({{"do", "discard"}});
    s.wait_idle();
  }
  EXPECT_FALSE(fs::exists(paths.autosave));
  Studio s(project, test::context(2));
  EXPECT_EQ(document_of(s).message, "");
  EXPECT_FALSE(document_of(s).unsaved);
}

TEST(StudioModel, ActionsSubmittedBeforeDestructionStillApply) {
  TempDir dir;
  const std::string project = dir.file("p");
  {
    Studio s(project, test::context(2));
    s.submit({{"do", "fill"}, {"value", 0.25}});
    s.submit({{"do", "save"}});
  }  // no wait_idle
  const Image guide = read_image(ProjectPaths(project).guide);
  EXPECT_NEAR(guide.pixels[0], 0.25f, 1e-4f);
}

TEST(StudioModel, SavingAfterTheRegionIsClearedRemovesRegionPng) {
  TempDir dir;
  auto s = replayed(dir.file("p"), session_actions());
  const ProjectPaths paths(dir.file("p"));
  s->submit({{"do", "region_rect"}, {"rect", {0, 0, 10, 10}}});
  s->submit({{"do", "save"}});
  EXPECT_TRUE(fs::exists(paths.region));
  s->submit({{"do", "region_clear"}});
  s->submit({{"do", "save"}});
  EXPECT_FALSE(fs::exists(paths.region));  // else the next session would open the old region
}

TEST(StudioModel, TheLightViewIsWhatTheCliRendersAtTheGuidesSize) {
  TempDir dir;
  const ProjectPaths paths(dir.file("p"));
  {
    Studio s(paths.dir, test::context(2), Studio::Mode::Replay);
    s.submit({{"do", "new"}, {"width", 96}, {"height", 64}, {"value", 0.5}});
    s.submit({{"do", "lightview"}});  // the built-in scene
    Document d;
    s.snapshot(d);
    EXPECT_EQ(d.message, "");
    ASSERT_EQ(d.lightview.width, 96);
    EXPECT_EQ(d.lightview.height, 64);
    EXPECT_THROW(s.submit({{"do", "lightview"}, {"spp", 0}}), Error);  // out of range: refused, named
    EXPECT_NE(test::error_of([&] { s.submit({{"do", "lightview"}, {"scenery", "x"}}); }).find("lightview"),
              std::string::npos);
  }
  const std::string cli = dir.file("cli.png");
  const auto r = test::run_chiaro({"lightview", "--size", "96x64", "-q", "-o", cli});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(paths.lightview), test::read_file(cli));
  std::string cli_json = test::read_file(dir.file("cli.json")), studio_json = test::read_file(dir.file("p/lightview.json"));
  const auto at = cli_json.find("cli.png");
  ASSERT_NE(at, std::string::npos);
  cli_json.replace(at, 7, "lightview.png");
  EXPECT_EQ(studio_json, cli_json);
  // A later session shows it; a lightview.json that lightview did not write is not replaced.
  Studio again(paths.dir, test::context(2), Studio::Mode::Replay);
  Document d;
  again.snapshot(d);
  EXPECT_EQ(d.lightview.width, 96);
  test::write_file(dir.file("p/lightview.json"), "{\"notes\": 1}\n");
  EXPECT_NE(test::error_of([&] { again.submit({{"do", "lightview"}}); }).find("not written by lightview"),
            std::string::npos);
  EXPECT_EQ(test::read_file(dir.file("p/lightview.json")), "{\"notes\": 1}\n");
}

TEST(StudioModel, AProjectSavedBeforeAnyRunReopensAndAnUndoneRunRemovesItsPatternFile) {
  TempDir dir;
  const ProjectPaths paths(dir.file("p"));
  {
    Studio s(paths.dir, test::context(2), Studio::Mode::Replay);
    s.submit({{"do", "save"}});  // a new project, never optimised: no shapes to write
    EXPECT_FALSE(fs::exists(paths.pattern));
    EXPECT_TRUE(fs::exists(paths.guide));
  }
  Studio s(paths.dir, test::context(2), Studio::Mode::Replay);  // reopens (it once refused its own file)
  s.submit({{"do", "set"}, {"key", "pattern.max_iterations"}, {"value", 5}});
  s.submit({{"do", "start"}});
  s.wait_idle();
  s.submit({{"do", "save"}});
  EXPECT_TRUE(fs::exists(paths.pattern));
  s.submit({{"do", "undo"}});  // back before the run
  s.submit({{"do", "save"}});
  EXPECT_FALSE(fs::exists(paths.pattern)) << "a pattern.json the saved state does not have";
  Studio reopened(paths.dir, test::context(2), Studio::Mode::Replay);
}

// docs/studio.md's action tables ("| action | parameters | undo step |"): each row's names (the
// backquoted words of its first cell) and its undo step (the last cell).
std::map<std::string, std::string> documented_actions() {
  std::istringstream doc(test::read_file(std::string(CHIARO_SOURCE_DIR) + "/docs/studio.md"));
  std::map<std::string, std::string> out;
  bool in_table = false;
  for (std::string line; std::getline(doc, line);) {
    if (line == "| action | parameters | undo step |") {
      in_table = true;
      continue;
    }
    if (!in_table || line.rfind("|---", 0) == 0) continue;
    if (line.rfind("| `", 0) != 0) {
      in_table = false;
      continue;
    }
    const std::size_t first = line.find(" | ", 2), last = line.rfind(" | ");
    EXPECT_TRUE(first != std::string::npos && last > first && line.size() >= 2 && line.ends_with(" |")) << line;
    if (first == std::string::npos || last <= first) continue;
    const std::string names = line.substr(2, first - 2), undo = line.substr(last + 3, line.size() - 2 - (last + 3));
    for (std::size_t b = names.find('`'); b != std::string::npos; b = names.find('`', b)) {
      const std::size_t e = names.find('`', b + 1);
      EXPECT_NE(e, std::string::npos) << line;
      if (e == std::string::npos) break;
      EXPECT_TRUE(out.emplace(names.substr(b + 1, e - b - 1), undo).second) << "documented twice: " << line;
      b = e + 1;
    }
  }
  return out;
}

// The tables of actions (src/studio: the pattern workspace's and the material's) and
// docs/studio.md name the same actions with the same undo steps, so neither drifts.
TEST(StudioModel, TheTablesOfActionsAreDocsStudioMdsActions) {
  const std::map<std::string, std::string> documented = documented_actions();
  const auto column = [](UndoKind k) -> std::string {
    switch (k) {
      case UndoKind::None:
      case UndoKind::History: return "–";
      case UndoKind::Step: return "yes";
      case UndoKind::Run: return "the whole run is one step";
      case UndoKind::Clears: return "clears the material undo";
    }
    return "?";
  };
  std::set<std::string> tabled;
  for (const auto* actions : {&Studio::actions(), &MaterialWorkspace::actions()}) {
    for (const ActionInfo& a : *actions) {
      const std::string name(a.name);
      EXPECT_TRUE(tabled.insert(name).second) << name << " is in the tables twice";
      EXPECT_FALSE(a.doc.empty()) << name;
      EXPECT_EQ(name.rfind("mat_", 0) == 0, actions == &MaterialWorkspace::actions()) << name;
      EXPECT_EQ(MaterialWorkspace::is_action(name), actions == &MaterialWorkspace::actions()) << name;
      const auto d = documented.find(name);
      if (d == documented.end()) {
        ADD_FAILURE() << name << " is not in docs/studio.md's tables of actions";
        continue;
      }
      EXPECT_EQ(d->second.rfind(column(a.undo), 0), 0u)
          << name << ": docs/studio.md's undo step \"" << d->second << "\", the table's \"" << column(a.undo) << "\"";
    }
  }
  for (const auto& [name, undo] : documented) {
    EXPECT_TRUE(tabled.count(name)) << "docs/studio.md documents \"" << name << "\", which no table of actions has";
  }
  EXPECT_GE(documented.size(), 50u);  // the parser found the tables
}

// Each action's replay rule, as a log shows it: App and Session actions are logged and change
// nothing, ReplayOnly ones are never logged.
TEST(StudioModel, TheReplayRulesOfTheTableHoldInTheLog) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(2), Studio::Mode::Replay);
  std::size_t logged = 0;
  for (const ActionInfo& a : Studio::actions()) {
    if (a.replay == ReplayRule::Apply || a.replay == ReplayRule::Recorded) continue;
    json action{{"do", std::string(a.name)}};
    if (a.name == "screenshot") action["path"] = "x.png";
    s.replay(json::array({action}));
    const json log = json::parse(test::read_file(s.paths().log));
    const bool in_log = !log.empty() && log.back().at("do") == a.name;
    EXPECT_EQ(in_log, a.replay != ReplayRule::ReplayOnly) << a.name;
    logged += in_log;
    Document d;
    s.snapshot(d);
    EXPECT_FALSE(d.unsaved) << a.name;
  }
  EXPECT_EQ(logged, 3u);  // open, view, screenshot
}


// Audit classes (issue 28): hostile logs and exports.

// An action nested 10^5 deep is refused by the log reader (its depth bound), not recursed
// into (it crashed the replay: the log's copy and dump recurse).
TEST(StudioHostile, ADeeplyNestedActionIsRefusedNotACrash) {
  TempDir dir;
  const int depth = 100000;
  std::string log = R"([{"do": "view", "tab": )";
  log += std::string(depth, '[') + std::string(depth, ']') + "}]";
  test::write_file(dir.file("deep.json"), log);
  Studio s(dir.file("p"), test::context(1), Studio::Mode::Replay);
  const std::string e = test::error_of([&] { s.replay(dir.file("deep.json")); });
  EXPECT_NE(e.find("deep.json"), std::string::npos) << e;
  EXPECT_NE(e.find("64"), std::string::npos) << e;  // the depth bound
}

// The log is one action a line; each record appends (the file is not rewritten), and a log
// file changed behind the studio's back is written whole again, so it always holds the log.
TEST(StudioHostile, TheLogIsAppendedOneActionALineAndStaysValidJson) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(1), Studio::Mode::Replay);
  for (int i = 0; i < 5; ++i) s.submit({{"do", "view"}, {"tab", "guide"}});
  const std::string log_path = s.paths().log;
  std::string text = test::read_file(log_path);
  const json first = json::parse(text);
  ASSERT_EQ(first.size(), 5u);
  // "[\n" + five lines joined by ",\n" + "\n]\n": 1 + 5 + 1 lines.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 7) << text;
  EXPECT_EQ(text.substr(0, 2), "[\n");
  EXPECT_EQ(text.substr(text.size() - 3), "\n]\n");
  // An append keeps the earlier bytes (a rewrite by rename would give a new inode).
  struct stat before {};
  ASSERT_EQ(::stat(log_path.c_str(), &before), 0);
  s.submit({{"do", "view"}, {"tab", "soft"}});
  struct stat after {};
  ASSERT_EQ(::stat(log_path.c_str(), &after), 0);
  EXPECT_EQ(before.st_ino, after.st_ino) << "the log was rewritten, not appended to";
  text = test::read_file(log_path);
  json log = json::parse(text);
  ASSERT_EQ(log.size(), 6u);
  EXPECT_EQ(log.back().at("tab"), "soft");
  // Changed by something else: written whole again (valid, all seven actions).
  test::write_file(log_path, "[]");
  s.submit({{"do", "view"}, {"tab", "breeze"}});
  log = json::parse(test::read_file(log_path));
  ASSERT_EQ(log.size(), 7u);
  EXPECT_EQ(log.front().at("tab"), "guide");
  EXPECT_EQ(log.back().at("tab"), "breeze");
}

// No export may replace a project file; the message names the file, not a temporary.
TEST(StudioHostile, ExportsOntoProjectFilesAreRefused) {
  TempDir dir;
  const std::string project = dir.file("p");
  auto s = replayed(project, json::array({{{"do", "new"}, {"width", 32}, {"height", 32}, {"value", 0.5}},
                                          {{"do", "save"}}}));
  const ProjectPaths& paths = s->paths();
  const std::string guide_before = test::read_file(paths.guide), config_before = test::read_file(paths.config);
  const std::pair<const char*, const char*> cases[] = {{"mask", "guide.png"},     {"pattern", "chiaro.toml"},
                                                       {"mask", "actions.json"},  {"soft", "region.png"},
                                                       {"pattern", "pattern.json"}, {"mask", "lightview.png"},
                                                       {"mask", ".autosave/guide.png"}};
  for (const auto& [what, path] : cases) {
    SCOPED_TRACE(std::string(what) + " -> " + path);
    const std::string log_before = test::read_file(paths.log);
    const std::string e = test::error_of([&, w = what, p = path] { s->submit({{"do", "export"}, {"what", w}, {"path", p}}); });
    EXPECT_NE(e.find("export.path"), std::string::npos) << e;
    EXPECT_NE(e.find("is the project's"), std::string::npos) << e;
    EXPECT_EQ(e.find(".tmp-"), std::string::npos) << e;
    EXPECT_EQ(test::read_file(paths.log), log_before);
  }
  EXPECT_EQ(test::read_file(paths.guide), guide_before);
  EXPECT_EQ(test::read_file(paths.config), config_before);
  EXPECT_FALSE(fs::exists(paths.region));
  // A video must be an .mp4; an export elsewhere still works.
  EXPECT_NE(test::error_of([&] { s->submit({{"do", "export"}, {"what", "video"}, {"path", "out/v.bmp"}}); }).find(".mp4"),
            std::string::npos);
  s->submit({{"do", "export"}, {"what", "pattern"}, {"path", "out/p.json"}});
  EXPECT_TRUE(fs::exists(fs::path(project) / "out/p.json"));
}

// The model checks "view" (and "screenshot") as the app does: with or without a display.
TEST(StudioHostile, ViewActionsAreCheckedHeadless) {
  TempDir dir;
  Studio s(dir.file("p"), test::context(1), Studio::Mode::Replay);
  s.submit({{"do", "view"}, {"tab", "leaves"}, {"mask", true}, {"size", 12.5}, {"level_of_detail", false}});
  const auto refused = [&](const json& a, const std::string& what) {
    const std::string e = test::error_of([&] { s.submit(a); });
    EXPECT_NE(e.find(what), std::string::npos) << a.dump() << ": " << e;
  };
  refused({{"do", "view"}, {"zoom", 2}}, "view.zoom: unknown key");
  refused({{"do", "view"}, {"tab", "nope"}}, "view.tab: \"nope\" is not one of guide");
  refused({{"do", "view"}, {"mask", 1}}, "view.mask: must be true or false");
  refused({{"do", "view"}, {"size", "big"}}, "view.size: must be a finite number");
  refused({{"do", "screenshot"}}, "screenshot.path is required");
  const json log = json::parse(test::read_file(s.paths().log));
  EXPECT_EQ(log.size(), 1u);  // only the accepted view
}

}  // namespace
}  // namespace chiaro::studio
