// `chiaro pattern --continue PATTERN.json` and `--region MASK`, locked leaves through the CLI,
// and one project file for pattern, soften and animate.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "chiaro/core/guide.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;
using nlohmann::json;

namespace {

constexpr int kW = 96, kH = 64;

/// A first run of 30 iterations on a file guide (a bright disc), the pattern to continue.
struct Started {
  test::TempDir dir;
  std::string guide = dir.file("guide.png"), first = dir.file("a.json");
  Started() {
    Image g(kW, kH, 1, 0.0f);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) g.at(x, y) = (x - 48) * (x - 48) + (y - 32) * (y - 32) < 24 * 24 ? 1.0f : 0.0f;
    }
    write_image(guide, g, PixelDepth::UInt8);
    const auto r = run_chiaro({"pattern", "--guide", guide, "--size", "96x64", "--max-iterations", "30", "--seed", "4",
                               "--no-timing", "-q", "-o", first});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  test::RunResult go(std::vector<std::string> a) const {
    a.insert(a.begin(), {"pattern", "--continue", first});
    a.push_back("-q");
    return run_chiaro(a);
  }
};

/// A region: the rectangle [x0, x1) x [y0, y1), 255 inside, 0 outside.
void write_region(const std::string& path, int w, int h, int x0, int y0, int x1, int y1) {
  Image m(w, h, 1, 0.0f);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) m.at(x, y) = 1.0f;
  }
  write_image(path, m, PixelDepth::UInt8);
}

}  // namespace

TEST(CliPatternContinue, EqualsTheLibraryAndAnUninterruptedRun) {
  Started s;
  const std::string b = s.dir.file("b.json");
  const auto r = s.go({"--max-iterations", "70", "--no-timing", "--threads", "2", "-o", b});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The library doing the same: the file's parameters with the new limit, its recorded guide.
  const Pattern saved = load_pattern(s.first);
  EXPECT_EQ(saved.guide.source, s.guide);
  PatternParams params = saved.params;
  params.max_iterations = 70;
  PatternAssembly a = assemble_continuation(saved, params, "", s.first);
  const GuideInfo info = a.guide.info;
  PatternOptimizer opt(std::move(a.guide.image), std::move(a.shapes), a.params, test::context(1));
  continue_pattern(opt, saved, s.first);
  const StopReason why = opt.run();
  EXPECT_EQ(test::read_file(b), pattern_to_json(make_pattern(opt, info, why), false));
  const Pattern p = load_pattern(b);
  EXPECT_EQ(p.iterations, 70);
  EXPECT_EQ(p.guide.source, s.guide);
  // And the same bytes as 70 iterations at once.
  const std::string whole = s.dir.file("whole.json");
  ASSERT_EQ(run_chiaro({"pattern", "--guide", s.guide, "--size", "96x64", "--max-iterations", "70", "--seed", "4",
                        "--no-timing", "-q", "-o", whole})
                .exit_code,
            0);
  EXPECT_EQ(test::read_file(b), test::read_file(whole));
  // --guide replaces the recorded guide (here the built-in one: another pattern).
  const std::string c = s.dir.file("c.json");
  ASSERT_EQ(s.go({"--guide", "builtin:ellipse", "--max-iterations", "40", "--no-timing", "-o", c}).exit_code, 0);
  EXPECT_EQ(load_pattern(c).guide.source, "builtin:ellipse");
  EXPECT_EQ(load_pattern(c).iterations, 40);
}

TEST(CliPatternContinue, ConfigAndFlagsOverrideTheFilesParameters) {
  Started s;
  test::write_file(s.dir.file("c.toml"), "[pattern]\ncandidates = 5\nmax_iterations = 35\n");
  const std::string b = s.dir.file("b.json");
  const auto r = s.go({"--config", s.dir.file("c.toml"), "--seed", "9", "-o", b});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Pattern p = load_pattern(b);
  EXPECT_EQ(p.params.candidates, 5);
  EXPECT_EQ(p.params.seed, 9u);
  EXPECT_EQ(p.iterations, 35);
  EXPECT_EQ(p.params.width, kW);
  EXPECT_EQ(p.params.height, kH);
  EXPECT_EQ(p.params.cell_size, load_pattern(s.first).params.cell_size);
  // --size may repeat the file's size.
  ASSERT_EQ(s.go({"--size", "96x64", "--max-iterations", "31", "-o", s.dir.file("d.json")}).exit_code, 0);
}

TEST(CliPatternContinue, RegionKeepsTheMaskOutsideTheSameBytes) {
  Started s;
  write_region(s.dir.file("r.png"), kW, kH, 24, 8, 72, 56);
  ASSERT_EQ(run_chiaro({"pattern", "--from", s.first, "--mask", s.dir.file("before.png"), "-q"}).exit_code, 0);
  const auto r = s.go({"--region", s.dir.file("r.png"), "--max-iterations", "90", "-o", s.dir.file("b.json"), "--mask",
                       s.dir.file("after.png")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image before = read_image(s.dir.file("before.png")), after = read_image(s.dir.file("after.png"));
  int changed_inside = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= 24 && x < 72 && y >= 8 && y < 56;
      if (!inside) {
        ASSERT_EQ(after.at(x, y), before.at(x, y)) << x << "," << y;
      } else if (after.at(x, y) != before.at(x, y)) {
        ++changed_inside;
      }
    }
  }
  EXPECT_GT(changed_inside, 0);
  EXPECT_EQ(load_pattern(s.dir.file("b.json")).iterations, 90);
  // Without --continue: an optimisation from nothing only inside (outside stays light).
  const auto fresh = run_chiaro({"pattern", "--size", "96x64", "--region", s.dir.file("r.png"), "--max-iterations", "20",
                                 "-q", "-o", s.dir.file("f.json"), "--mask", s.dir.file("f.png")});
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  const Image f = read_image(s.dir.file("f.png"));
  int shadow_inside = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= 24 && x < 72 && y >= 8 && y < 56;
      if (!inside) {
        ASSERT_EQ(f.at(x, y), 1.0f) << x << "," << y;
      } else if (f.at(x, y) == 0.0f) {
        ++shadow_inside;
      }
    }
  }
  EXPECT_GT(shadow_inside, 50);
}

TEST(CliPatternContinue, LockedLeavesLayersAndColoursSurvive) {
  Started s;
  json j = json::parse(test::read_file(s.first));
  ASSERT_GE(j["instances"].size(), 8u);
  for (std::size_t i = 0; i < j["instances"].size(); i += 2) j["instances"][i]["locked"] = true;
  j["instances"][1]["layer"] = 1;  // unlocked, with a layer and colour
  j["instances"][1]["colour"] = 2;
  j["instances"][2]["layer"] = 0;
  test::write_file(s.dir.file("locked.json"), j.dump(1));
  const Pattern in = load_pattern(s.dir.file("locked.json"));
  const auto r = run_chiaro({"pattern", "--continue", s.dir.file("locked.json"), "--max-iterations", "120", "-q", "-o",
                             s.dir.file("b.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Pattern out = load_pattern(s.dir.file("b.json"));
  std::vector<ShapeInstance> locked_in, locked_out;
  for (const ShapeInstance& x : in.instances) {
    if (x.locked) locked_in.push_back(x);
  }
  for (const ShapeInstance& x : out.instances) {
    if (x.locked) locked_out.push_back(x);
  }
  ASSERT_GE(locked_in.size(), 4u);
  EXPECT_EQ(locked_out, locked_in);  // each present, bit-identical, in order
  EXPECT_EQ(locked_out[1].layer, 0);
  EXPECT_TRUE(test::read_file(s.dir.file("b.json")).find("\"locked\": true") != std::string::npos);
  // The unlocked leaf with a layer and colour keeps them wherever the optimiser moved it
  // (or was deleted): no other instance has colour 2.
  int with_colour = 0;
  for (const ShapeInstance& x : out.instances) with_colour += x.colour == 2 ? 1 : 0;
  EXPECT_LE(with_colour, 1);
  EXPECT_NE(out.instances, in.instances);
}

TEST(CliPatternContinue, BadInputsNameTheFileOrFlag) {
  Started s;
  test::TempDir out;
  const std::string o = out.file("b.json");
  // A missing file.
  expect_refused(run_chiaro({"pattern", "--continue", s.dir.file("nope.json"), "--max-iterations", "50", "-q", "-o", o}),
                 {"nope.json"}, o);
  // A region of another size, or missing.
  write_region(s.dir.file("small.png"), 48, 32, 0, 0, 10, 10);
  expect_refused(s.go({"--region", s.dir.file("small.png"), "--max-iterations", "50", "-o", o}),
                 {"--region", "small.png", "48x32", "96x64"}, o);
  expect_refused(run_chiaro({"pattern", "--size", "96x64", "--region", s.dir.file("small.png"), "-q", "-o", o}),
                 {"--region", "48x32", "96x64"}, o);
  expect_refused(s.go({"--region", s.dir.file("none.png"), "--max-iterations", "50", "-o", o}), {"none.png"}, o);
  write_region(s.dir.file("empty.png"), kW, kH, 0, 0, 0, 0);
  expect_refused(s.go({"--region", s.dir.file("empty.png"), "--max-iterations", "50", "-o", o}),
                 {"--region", "empty.png", "no pixel inside"}, o);
  // --shape with --continue.
  expect_refused(s.go({"--shape", "builtin:leaf", "--max-iterations", "50", "-o", o}), {"--shape", "--continue", "a.json"}, o);
  // A limit not above the file's 30 iterations: from the flag, from the file itself, from --config.
  expect_refused(s.go({"--max-iterations", "30", "-o", o}), {"--continue", "a.json", "30", "--max-iterations", "total"}, o);
  expect_refused(s.go({"--max-iterations", "12", "-o", o}), {"12", "not above the 30 iterations"}, o);
  expect_refused(s.go({"-o", o}), {"a.json (its parameters.max_iterations)", "not above the 30"}, o);
  test::write_file(s.dir.file("c.toml"), "[pattern]\nmax_iterations = 20\n");
  expect_refused(s.go({"--config", s.dir.file("c.toml"), "-o", o}), {"c.toml (pattern.max_iterations)"}, o);
  expect_refused(s.go({"--max-iterations", "0", "-o", o}), {"no other stop criterion"}, o);
  EXPECT_EQ(s.go({"--max-iterations", "0", "--target-z", "0.9", "-o", o}).exit_code, 0);  // 0 = off with a target
  std::filesystem::remove(o);
  // Another size.
  expect_refused(s.go({"--size", "128x64", "--max-iterations", "50", "-o", o}), {"--size 128x64", "a.json", "96x64"}, o);
  test::write_file(s.dir.file("w.toml"), "[pattern]\nwidth = 128\n");
  expect_refused(s.go({"--config", s.dir.file("w.toml"), "--max-iterations", "50", "-o", o}), {"w.toml", "128x64", "a.json", "96x64"}, o);
  // A version-1 file with "locked".
  json j = json::parse(test::read_file(s.first));
  j["version"] = 1;  // (version 1 holds cell, pixels: 8 at 96 px wide)
  j["parameters"]["cell"] = 8;
  j["parameters"].erase("cell_size");
  test::write_file(s.dir.file("v1.json"), j.dump(1));
  EXPECT_EQ(run_chiaro({"pattern", "--continue", s.dir.file("v1.json"), "--max-iterations", "50", "-q", "-o", o}).exit_code, 0);
  std::filesystem::remove(o);
  j["instances"][3]["locked"] = true;
  test::write_file(s.dir.file("v1.json"), j.dump(1));
  expect_refused(run_chiaro({"pattern", "--continue", s.dir.file("v1.json"), "--max-iterations", "50", "-q", "-o", o}),
                 {"v1.json", "instances[3]", "unknown key 'locked'"}, o);
  // The output may not be the input; --from and --continue exclude each other.
  const std::string before = test::read_file(s.first);
  const auto same = s.go({"--max-iterations", "50", "-o", s.first});
  EXPECT_EQ(same.exit_code, 2) << same.err;
  EXPECT_NE(same.err.find("--continue"), std::string::npos) << same.err;
  EXPECT_EQ(test::read_file(s.first), before);
  expect_refused(run_chiaro({"pattern", "--from", s.first, "--continue", s.first, "--mask", out.file("m.png")}),
                 {"--from", "--continue"}, out.file("m.png"));
  // The recorded guide is gone.
  std::filesystem::remove(s.guide);
  expect_refused(s.go({"--max-iterations", "50", "-o", o}), {"guide.png"}, o);
}

TEST(CliPatternContinue, AChangedGuideIsUsedWithAWarning) {
  Started s;
  write_image(s.guide, Image(kW, kH, 1, 0.5f), PixelDepth::UInt8);  // the recorded guide, edited since
  const auto r = run_chiaro({"pattern", "--continue", s.first, "--max-iterations", "35", "-o", s.dir.file("b.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: the guide " + s.guide + " is not the file " + s.first + " was optimised against"),
            std::string::npos)
      << r.err;
  EXPECT_NE(load_pattern(s.dir.file("b.json")).guide.hash, load_pattern(s.first).guide.hash);
}

TEST(CliPatternContinue, HelpNamesTheFlags) {
  const auto help = run_chiaro({"pattern", "--help"});
  ASSERT_EQ(help.exit_code, 0);
  for (const char* flag : {"--continue", "--region", "PATTERN.json", "MASK"}) {
    EXPECT_NE(help.out.find(flag), std::string::npos) << flag;
  }
}

TEST(CliProjectFile, PatternSoftenAndAnimateReadOneFile) {
  test::TempDir dir;
  test::write_file(dir.file("project.toml"),
                   "[pattern]\nmax_iterations = 10\ncandidates = 4\n"
                   "[soften]\nplane_width = 2.0\n"
                   "[motion]\nframes = 3\nlength = 1\n");
  const auto p = run_chiaro({"pattern", "--config", dir.file("project.toml"), "--size", "64x64", "-q", "-o",
                             dir.file("p.json")});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(load_pattern(dir.file("p.json")).iterations, 10);
  const auto s = run_chiaro({"soften", dir.file("p.json"), "--config", dir.file("project.toml"), "-q", "-o",
                             dir.file("soft.png")});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto a = run_chiaro({"animate", dir.file("p.json"), "--config", dir.file("project.toml"), "-q", "-o",
                             dir.file("f/f.####.png")});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  // Unknown sections stay errors in each.
  test::write_file(dir.file("bad.toml"), "[pattern]\n[motion]\n[sky]\ncolour = 1\n");
  for (const std::vector<std::string>& cmd :
       {std::vector<std::string>{"pattern", "--config", dir.file("bad.toml"), "--size", "64x64", "-q", "-o", dir.file("x.json")},
        std::vector<std::string>{"soften", dir.file("p.json"), "--config", dir.file("bad.toml"), "-q", "-o", dir.file("x.png")},
        std::vector<std::string>{"animate", dir.file("p.json"), "--config", dir.file("bad.toml"), "-q", "-o",
                                 dir.file("g/f.####.png")}}) {
    const auto r = run_chiaro(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd[0] << ": " << r.err;
    EXPECT_NE(r.err.find("sky"), std::string::npos) << cmd[0] << ": " << r.err;
    EXPECT_NE(r.err.find("bad.toml"), std::string::npos) << cmd[0] << ": " << r.err;
  }
}
