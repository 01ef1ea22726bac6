// Resolution-independent parameters: cell_size (a fraction of the plane width) and the
// former cell (pixels), read and converted; pattern files of versions 2 and 3 (kept as
// assets made by the chiaro before cell_size, tests/data/patterns/README.md) load,
// continue and re-render with the bytes they had; the same design at 512 and 1024 px.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/pattern/shape.h"
#include "helpers.h"

using namespace chiaro;

namespace {

std::string asset(const std::string& name) { return std::string(CHIARO_SOURCE_DIR) + "/tests/data/patterns/" + name; }

/// Collects the warnings of its lifetime (the process's sink is restored after).
struct Warnings {
  std::vector<std::string> seen;
  WarningSink previous;
  Warnings() { previous = set_warning_sink([this](const std::string& w) { seen.push_back(w); }); }
  ~Warnings() { set_warning_sink(std::move(previous)); }
};

PatternParams read_toml(const std::string& text) {
  PatternParams p;
  read_pattern_params(toml::parse(text, std::string_view("c.toml")), "c.toml", p);
  return p;
}

}  // namespace

TEST(PatternParams, CellSizeIsAFractionOfThePlaneWidth) {
  const PatternParams d;
  EXPECT_EQ(d.cell_size, 1.0 / 64);
  EXPECT_EQ(d.cell_pixels(512), 8);  // today's default at the default size: the same bytes
  EXPECT_EQ(d.cell_pixels(1024), 16);
  EXPECT_EQ(d.cell_pixels(4096), 64);
  EXPECT_EQ(d.cell_pixels(96), 2);   // 1.5 px, rounded; never below 2
  EXPECT_EQ(d.cell_pixels(32), 2);
  PatternParams p;
  p.cell_size = 0.1;
  EXPECT_EQ(p.cell_pixels(40), 4);
  EXPECT_EQ(p.cell_pixels(24), 2);  // 2.4
}

TEST(PatternParams, TheFormerCellKeyIsConvertedWithAWarning) {
  {
    Warnings w;
    const PatternParams p = read_toml("[pattern]\nwidth = 1024\ncell = 16\n");
    EXPECT_EQ(p.cell_size, 16.0 / 1024);
    EXPECT_EQ(p.cell_pixels(1024), 16);
    ASSERT_EQ(w.seen.size(), 1u);
    EXPECT_EQ(w.seen[0], "c.toml:3: pattern.cell = 16 (pixels) is the former key: read as cell_size = 0.015625 (16 / "
                         "width 1024), a fraction of the plane width; write cell_size instead");
  }
  {
    Warnings w;  // no width: the default 512's; a cell wider than the plane is the whole width
    EXPECT_EQ(read_toml("[pattern]\ncell = 16\n").cell_size, 1.0 / 32);
    EXPECT_EQ(read_toml("[pattern]\nwidth = 100\ncell = 300\n").cell_size, 1.0);
    EXPECT_EQ(w.seen.size(), 2u);
  }
  Warnings w;
  EXPECT_EQ(read_toml("[pattern]\ncell_size = 0.25\n").cell_size, 0.25);
  EXPECT_TRUE(w.seen.empty());
  EXPECT_EQ(test::error_of([] { read_toml("[pattern]\ncell = 8\ncell_size = 0.1\n"); }),
            "c.toml:2: pattern.cell and pattern.cell_size exclude each other (cell, in pixels, is the former key)");
  EXPECT_EQ(test::error_of([] { read_toml("[pattern]\ncell_size = 0\n"); }), "c.toml:2: pattern.cell_size = 0 is out of range (0, 1]");
  EXPECT_EQ(test::error_of([] { read_toml("[pattern]\ncell = 1\n"); }), "c.toml:2: pattern.cell = 1 is out of range [2, 512]");
  // A host's JSON object takes either key.
  PatternParams q;
  from_json(nlohmann::json{{"width", 256}, {"cell", 8}}, q);
  EXPECT_EQ(q.cell_size, 1.0 / 32);
  EXPECT_EQ(w.seen.size(), 1u);
  EXPECT_NE(w.seen.back().find("pattern parameters: cell = 8 (pixels)"), std::string::npos) << w.seen.back();
  EXPECT_EQ(test::error_of([] {
              PatternParams r;
              from_json(nlohmann::json{{"cell", 8}, {"cell_size", 0.1}}, r);
            }),
            "pattern parameters: cell and cell_size exclude each other (cell, in pixels, is the former key)");
}

namespace {

/// The same picture: the size, channels and every sample of two mask files (their bytes may
/// differ with the encoder's settings, e.g. the PNG row filters).
void expect_same_pixels(const std::string& actual, const std::string& reference, const std::string& what) {
  const Image a = read_image(actual), b = read_image(reference);
  EXPECT_EQ(a.width, b.width) << what;
  EXPECT_EQ(a.height, b.height) << what;
  EXPECT_EQ(a.channels, b.channels) << what;
  EXPECT_TRUE(a.pixels == b.pixels) << what << ": " << actual << " differs from " << reference;
}

/// A pattern file of an older version: it loads (its cell converted with its width, with a
/// warning), continues with the bytes the chiaro of that version gave, and re-renders so.
void check_old_file(const std::string& name, int version, int cell, int width, const std::vector<std::string>& config,
                    int total, double continued_z, const std::string& render_size) {
  const std::string file = asset(name + ".json");
  {
    Warnings w;
    const Pattern p = load_pattern(file);
    EXPECT_EQ(p.params.width, width);
    EXPECT_EQ(p.params.cell_size, double(cell) / width);
    EXPECT_EQ(p.params.cell_pixels(width), cell);
    ASSERT_EQ(w.seen.size(), 1u);
    EXPECT_NE(w.seen[0].find(file + ": parameters.cell = " + std::to_string(cell) + " (pixels)"), std::string::npos) << w.seen[0];
    EXPECT_NE(test::read_file(file).find("\"version\": " + std::to_string(version)), std::string::npos);
  }
  test::TempDir dir;
  // Re-rendered at another size: the same mask.
  const auto r = test::run_chiaro({"pattern", "--from", file, "--size", render_size, "--mask", dir.file("r.png"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_pixels(dir.file("r.png"), asset(name + "_render.png"), "re-rendered");
  // Continued: the same mask and z as before cell_size, on 1 and 2 threads; written as version 4.
  // The conversion's warning is said, except with -q (2 threads here).
  for (const char* threads : {"1", "2"}) {
    const bool quiet = std::string(threads) == "2";
    std::vector<std::string> args{"pattern", "--continue", file, "--max-iterations", std::to_string(total), "--no-timing",
                                  "--threads", threads, "-o", dir.file("c.json"), "--mask", dir.file("c.png")};
    if (quiet) args.push_back("-q");
    args.insert(args.end(), config.begin(), config.end());
    const auto c = test::run_chiaro(args);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    const bool warned = c.err.find("parameters.cell = " + std::to_string(cell) + " (pixels) is the former key") != std::string::npos;
    EXPECT_EQ(warned, !quiet) << c.err;
    if (quiet) {
      EXPECT_EQ(c.err.find("warning"), std::string::npos) << c.err;
    }
    expect_same_pixels(dir.file("c.png"), asset(name + "_continued.png"), std::string(threads) + " threads");
    const Pattern p = load_pattern(dir.file("c.json"));
    EXPECT_EQ(p.z, continued_z);
    EXPECT_EQ(p.iterations, total);
    EXPECT_EQ(p.params.cell_size, double(cell) / width);
    const std::string text = test::read_file(dir.file("c.json"));
    EXPECT_NE(text.find("\"version\": 4"), std::string::npos);
    EXPECT_EQ(text.find("\"cell\""), std::string::npos);
  }
}

}  // namespace

TEST(PatternVersions, Version2LoadsContinuesAndRendersAsBefore) {
  check_old_file("version2", 2, 6, 96, {}, 60, 0.06708593047979028, "192x192");
}

TEST(PatternVersions, Version3LoadsContinuesAndRendersAsBefore) {
  // (objective "soft"; its [soften] given again as it was, the config's cell = 5 too)
  check_old_file("version3", 3, 5, 64, {"--config", asset("version3.toml")}, 40, 0.08434523805044591, "128x128");
}

TEST(PatternScale, TheSameDesignAt512And1024) {
  // The built-in guide, default parameters, K = 4, a few iterations: the cells and shapes keep
  // their size on the plane, so the instance count and the mean transmittance agree.
  struct Design {
    std::size_t instances;
    double transmittance;
  };
  auto design = [](int size) {
    PatternParams p;
    p.width = p.height = size;
    p.candidates = 4;
    p.max_iterations = 12;
    PatternOptimizer opt(builtin_guide(size, size), {builtin_leaf()}, p, test::context(2));
    opt.run();
    const Image m = opt.reference_mask();
    double sum = 0;
    for (float v : m.pixels) sum += v;
    return Design{opt.instances().size(), sum / double(m.pixels.size())};
  };
  const Design a = design(512), b = design(1024);
  EXPECT_GT(a.instances, 500u);
  EXPECT_NEAR(double(b.instances) / double(a.instances), 1.0, 0.15) << a.instances << " vs " << b.instances;
  EXPECT_NEAR(b.transmittance, a.transmittance, 0.02);
}
