#include <gtest/gtest.h>

#include <functional>

#include <nlohmann/json.hpp>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/params.h"
#include "pattern_test_util.h"
#include "helpers.h"

using namespace chiaro;

namespace {

Pattern optimised_pattern() {
  PatternParams p;
  p.width = 96;
  p.height = 64;
  p.max_iterations = 20;
  PatternOptimizer opt(builtin_guide(96, 64), {builtin_leaf(), test::square_shape()}, p, test::context(2));
  const StopReason why = opt.run();
  Pattern pat;
  pat.shapes = opt.shapes();
  pat.instances = opt.instances();
  pat.params = opt.params();
  pat.guide = {"builtin:ellipse", 512, 512, ""};
  pat.z = opt.z();
  pat.iterations = opt.iterations();
  pat.stop_reason = to_string(why);
  pat.elapsed_s = opt.elapsed_s();
  return pat;
}

std::string load_error(const std::string& text) {
  return test::error_of([&] { pattern_from_json(text, "p.json"); });
}

}  // namespace

TEST(PatternFile, RoundTripIsExact) {
  test::TempDir dir;
  const Pattern a = optimised_pattern();
  ASSERT_GT(a.instances.size(), 10u);
  save_pattern(dir.file("p.json"), a);
  const Pattern b = load_pattern(dir.file("p.json"));
  EXPECT_EQ(b.instances, a.instances);  // doubles round-trip exactly
  ASSERT_EQ(b.shapes.size(), 2u);
  EXPECT_EQ(b.shapes[0].vertices, a.shapes[0].vertices);
  EXPECT_EQ(b.shapes[1].triangles, a.shapes[1].triangles);
  EXPECT_EQ(b.shapes[0].source, "builtin:leaf");
  EXPECT_EQ(b.params.width, 96);
  EXPECT_EQ(b.params.height, 64);
  EXPECT_EQ(b.params.cell_size, a.params.cell_size);
  EXPECT_EQ(b.z, a.z);
  EXPECT_EQ(b.iterations, 20);
  EXPECT_EQ(b.stop_reason, "max_iterations");
  // Saving what was loaded gives the same bytes.
  EXPECT_EQ(pattern_to_json(b), pattern_to_json(a));
  EXPECT_EQ(pattern_to_json(a, false).find("elapsed_s"), std::string::npos);
}

TEST(PatternFile, ReRendersAtAnySize) {
  const Pattern p = optimised_pattern();
  // At the optimisation size it is exactly the optimiser's reference.
  const Image same = render_mask(p.shapes, p.instances, PlaneFrame{96, 64, p.params.shape_size});
  PatternOptimizer check(builtin_guide(96, 64), p.shapes, p.params, test::context(1));
  check.set_instances(p.instances);
  EXPECT_EQ(same.pixels, check.reference_mask().pixels);
  // At twice the size, the shadow covers the same share of the plane (within edge effects).
  const Image big = render_mask(p.shapes, p.instances, PlaneFrame{192, 128, p.params.shape_size});
  double a = 0, b = 0;
  for (float v : same.pixels) a += v;
  for (float v : big.pixels) b += v;
  EXPECT_NEAR(a / double(same.pixels.size()), b / double(big.pixels.size()), 0.02);
}

TEST(PatternFile, MalformedFilesAreErrors) {
  const std::string good = pattern_to_json(optimised_pattern());
  EXPECT_NE(load_error("{not json").find("p.json"), std::string::npos);
  EXPECT_NE(load_error("{}").find("not a chiaro pattern"), std::string::npos);
  for (const char* v : {"6", "0", "-1"}) {  // versions 1 to 3: PatternFile.Version1IsReadWithoutLocked, SoftenRecordRoundTrips; 5: PatternFileWeight
    std::string other = good;
    other.replace(other.find("\"version\": 4"), 12, std::string("\"version\": ") + v);
    EXPECT_EQ(load_error(other), std::string("p.json: version ") + v + " is not supported (this chiaro reads versions 1 to 5)");
  }
  std::string bad_shape = good;
  bad_shape.replace(bad_shape.find("\"shape\": 0"), 10, "\"shape\": 9");
  EXPECT_EQ(load_error(bad_shape), "p.json: instances[0].shape = 9 is out of range [0, 1]");
  std::string bad_param = good;
  bad_param.replace(bad_param.find("\"cell_size\": "), 13, "\"cells\": ");
  EXPECT_EQ(load_error(bad_param), "p.json: parameters: unknown key 'cells'");
  std::string missing = good;
  missing.replace(missing.find("\"instances\""), 11, "\"instancez\"");
  EXPECT_NE(load_error(missing).find("p.json"), std::string::npos);
  EXPECT_THROW(load_pattern("/nonexistent/p.json"), Error);
}

static_assert(Pattern::kMaxLayers == SoftenParams::kMaxLayers, "a pattern's layer indices are soften's layers");

// ---- PATTERN.json is read like the TOML files: every field's type and range, unknown keys,
// required keys, caps on counts, and every message names the file and the JSON path.

namespace {

using nlohmann::json;

// The optimised pattern as a JSON tree, for edits of one field at a time.
const json& good_tree() {
  static const json tree = json::parse(pattern_to_json(optimised_pattern()));
  return tree;
}

std::string error_with(const std::function<void(json&)>& edit) {
  json j = good_tree();
  edit(j);
  return load_error(j.dump(1));
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// A version-4 tree as a file of an older `version`: its "parameters" hold cell (pixels at
/// their width) where version 4 holds cell_size.
json as_version(json j, int version) {
  j["version"] = version;
  json& p = j["parameters"];
  p["cell"] = std::lround(p["cell_size"].get<double>() * p["width"].get<double>());
  p.erase("cell_size");
  return j;
}

}  // namespace

TEST(PatternFile, LockedIsWrittenOnlyWhenLockedAndReadInVersion2) {
  Pattern a = optimised_pattern();
  ASSERT_GE(a.instances.size(), 3u);
  const std::string unlocked = pattern_to_json(a, false);
  EXPECT_TRUE(contains(unlocked, "\"version\": 4\n}"));
  EXPECT_FALSE(contains(unlocked, "locked"));
  a.instances[1].locked = true;
  const std::string text = pattern_to_json(a, false);
  EXPECT_EQ(json::parse(text)["instances"][1]["locked"], json(true));
  EXPECT_FALSE(json::parse(text)["instances"][0].contains("locked"));
  EXPECT_FALSE(json::parse(text)["instances"][2].contains("locked"));
  // One line more than the unlocked file: `"locked": true,` in instance 1's object (keys sorted).
  EXPECT_EQ(text.size(), unlocked.size() + std::string("   \"locked\": true,\n").size());
  const Pattern b = pattern_from_json(text, "p.json");
  EXPECT_EQ(b.instances, a.instances);
  EXPECT_TRUE(b.instances[1].locked);
  EXPECT_FALSE(b.instances[0].locked);
  EXPECT_EQ(pattern_to_json(b, false), text);
  // "locked": false is accepted and reads as unlocked (written back without the key).
  json j = json::parse(unlocked);
  j["instances"][0]["locked"] = false;
  const Pattern c = pattern_from_json(j.dump(1), "p.json");
  EXPECT_FALSE(c.instances[0].locked);
  EXPECT_EQ(pattern_to_json(c, false), unlocked);
}

TEST(PatternFile, Version1IsReadWithoutLocked) {
  const json j = as_version(good_tree(), 1);
  const Pattern v1 = pattern_from_json(j.dump(1), "p.json");
  const Pattern v4 = pattern_from_json(good_tree().dump(1), "p.json");
  EXPECT_EQ(v1.instances, v4.instances);
  // Its cell (the version-4 file's 1.5 px rounded: 2 px) is read as 2 px at its width 96.
  EXPECT_EQ(v1.params.cell_size, 2.0 / 96);
  EXPECT_EQ(v1.params.cell_pixels(96), v4.params.cell_pixels(96));
  for (const ShapeInstance& s : v1.instances) EXPECT_FALSE(s.locked);
  // Saved again, it is a version-4 file.
  EXPECT_TRUE(contains(pattern_to_json(v1), "\"version\": 4\n}"));
  // Version 1 has no "locked": an unknown key, even when false.
  EXPECT_EQ(error_with([](json& t) {
              t["version"] = 1;
              t["instances"][5]["locked"] = true;
            }),
            "p.json: instances[5]: unknown key 'locked'");
  EXPECT_EQ(error_with([](json& t) {
              t["version"] = 1;
              t["instances"][0]["locked"] = false;
            }),
            "p.json: instances[0]: unknown key 'locked'");
}

TEST(PatternFile, LockedMustBeABool) {
  EXPECT_EQ(error_with([](json& j) { j["instances"][4]["locked"] = 1; }),
            "p.json: instances[4].locked: expected true or false, got 1");
  EXPECT_EQ(error_with([](json& j) { j["instances"][0]["locked"] = "true"; }),
            "p.json: instances[0].locked: expected true or false, got a string");
  EXPECT_EQ(error_with([](json& j) { j["instances"][2]["locked"] = nullptr; }),
            "p.json: instances[2].locked: expected true or false, got null");
}

TEST(PatternFile, UnknownKeysAreRefusedAtEveryLevel) {
  EXPECT_EQ(error_with([](json&) {}), "");
  EXPECT_EQ(error_with([](json& j) { j["colour_mode"] = true; }), "p.json: unknown key 'colour_mode'");
  EXPECT_EQ(error_with([](json& j) { j["instances"][3]["speed"] = 1; }), "p.json: instances[3]: unknown key 'speed'");
  EXPECT_EQ(error_with([](json& j) { j["shapes"][1]["colour"] = "red"; }), "p.json: shapes[1]: unknown key 'colour'");
  EXPECT_EQ(error_with([](json& j) { j["guide"]["dpi"] = 72; }), "p.json: guide: unknown key 'dpi'");
  EXPECT_EQ(error_with([](json& j) { j["result"]["best"] = 0; }), "p.json: result: unknown key 'best'");
  EXPECT_EQ(error_with([](json& j) { j["size"]["depth"] = 1; }), "p.json: size: unknown key 'depth'");
  EXPECT_EQ(error_with([](json& j) { j["parameters"]["cells"] = 8; }), "p.json: parameters: unknown key 'cells'");
}

TEST(PatternFile, IndicesMustBeIntegersInRange) {
  // Instance shape indices (two shapes: 0 and 1).
  for (const json& bad : {json(nullptr), json(true), json(0.5), json(1.0), json(1e20), json(-1), json(2),
                          json(std::uint64_t(1) << 40), json("0")}) {
    const std::string e = error_with([&](json& j) { j["instances"][2]["shape"] = bad; });
    EXPECT_TRUE(contains(e, "p.json: instances[2].shape")) << bad.dump() << ": " << e;
  }
  EXPECT_EQ(error_with([](json& j) { j["instances"][2]["shape"] = 2.5; }),
            "p.json: instances[2].shape: expected an integer, got 2.5");
  EXPECT_EQ(error_with([](json& j) { j["instances"][2]["shape"] = 2; }), "p.json: instances[2].shape = 2 is out of range [0, 1]");
  // Triangle indices.
  for (const json& bad : {json(nullptr), json(false), json(1.5), json(1e20), json(-1), json(100000)}) {
    const std::string e = error_with([&](json& j) { j["shapes"][0]["triangles"][4][1] = bad; });
    EXPECT_TRUE(contains(e, "p.json: shapes[0].triangles[4][1]")) << bad.dump() << ": " << e;
  }
  // Layers [-1, 3] (SoftenParams::kMaxLayers = 4) and palette colours [-1, kMaxColours - 1].
  for (const json& bad : {json(2.5), json(true), json(-2), json(4), json(1e20)}) {
    const std::string e = error_with([&](json& j) { j["instances"][0]["layer"] = bad; });
    EXPECT_TRUE(contains(e, "p.json: instances[0].layer")) << bad.dump() << ": " << e;
  }
  for (const json& bad : {json(0.5), json(false), json(-2), json(Pattern::kMaxColours), json(-1e20)}) {
    const std::string e = error_with([&](json& j) { j["instances"][0]["colour"] = bad; });
    EXPECT_TRUE(contains(e, "p.json: instances[0].colour")) << bad.dump() << ": " << e;
  }
  EXPECT_EQ(error_with([](json& j) {
              j["instances"][0]["layer"] = 3;
              j["instances"][0]["colour"] = Pattern::kMaxColours - 1;
              j["instances"][1]["layer"] = -1;
            }),
            "");
}

TEST(PatternFile, InstanceValuesMustLieInTheirRanges) {
  EXPECT_EQ(error_with([](json& j) { j["instances"][0]["scale"] = -5; }),
            "p.json: instances[0].scale = -5 is out of range [1e-06, 100]");
  EXPECT_TRUE(contains(error_with([](json& j) { j["instances"][0]["scale"] = 0; }), "instances[0].scale"));
  EXPECT_TRUE(contains(error_with([](json& j) { j["instances"][0]["scale"] = 1e9; }), "instances[0].scale"));
  for (const char* rot : {"rot_x", "rot_y", "rot_z"}) {
    for (double bad : {1e308, -1e308, 361.0, -400.0}) {
      const std::string e = error_with([&](json& j) { j["instances"][5][rot] = bad; });
      EXPECT_TRUE(contains(e, std::string("p.json: instances[5].") + rot)) << rot << " " << bad << ": " << e;
    }
  }
  // Centres may lie outside the plane by half of it, no further.
  for (const char* c : {"x", "y"}) {
    for (double bad : {1.5001, -0.5001, 1e300}) {
      const std::string e = error_with([&](json& j) { j["instances"][1][c] = bad; });
      EXPECT_EQ(e, std::string("p.json: instances[1].") + c + " = " + to_text(bad) + " is out of range [-0.5, 1.5]");
    }
    EXPECT_EQ(error_with([&](json& j) { j["instances"][1][c] = 1.5; }), "");
    EXPECT_EQ(error_with([&](json& j) { j["instances"][1][c] = -0.5; }), "");
  }
  // A number beyond the double range (JSON has no infinity) is refused where it stands.
  std::string text = good_tree().dump(1);
  const auto at = text.find("\"rot_z\": ") + 9;
  text.replace(at, text.find_first_of(",\n", at) - at, "1e400");
  const std::string e = load_error(text);
  EXPECT_EQ(e.rfind("p.json:", 0), 0u) << e;
  EXPECT_TRUE(contains(e, "not valid JSON: number overflow parsing '1e400'")) << e;
}

TEST(PatternFile, TypeErrorsNameTheJsonPath) {
  EXPECT_EQ(error_with([](json& j) { j["instances"][60]["rot_y"] = nullptr; }),
            "p.json: instances[60].rot_y: expected a number, got null");
  EXPECT_EQ(error_with([](json& j) { j["instances"][0]["x"] = "0.5"; }), "p.json: instances[0].x: expected a number, got a string");
  EXPECT_EQ(error_with([](json& j) { j["format"] = json::array(); }), "p.json: format: expected a string, got an array");
  EXPECT_EQ(error_with([](json& j) { j["version"] = "1"; }), "p.json: version: expected an integer, got a string");
  EXPECT_EQ(error_with([](json& j) { j["instances"] = json::object(); }), "p.json: instances: expected an array, got an object");
  EXPECT_EQ(error_with([](json& j) { j["shapes"][0]["source"] = 3; }), "p.json: shapes[0].source: expected a string, got 3");
  EXPECT_EQ(error_with([](json& j) { j["parameters"]["cell_size"] = "x"; }), "p.json: parameters.cell_size: expected a number, got a string");
  EXPECT_EQ(error_with([](json& j) { j["parameters"]["wrap"] = 1; }), "p.json: parameters.wrap: expected true or false, got 1");
  EXPECT_EQ(error_with([](json& j) { j["parameters"]["seed"] = -1; }), "p.json: parameters.seed = -1 must not be negative");
  EXPECT_EQ(error_with([](json& j) { j["parameters"]["cell_size"] = 0; }), "p.json: parameters.cell_size = 0 is out of range (0, 1]");
  // Version 4 holds cell_size; the former cell (pixels) is for files of versions 1 to 3.
  EXPECT_EQ(error_with([](json& j) { j["parameters"]["cell"] = 8; }), "p.json: parameters: cell is not a key of version 4 files (cell_size is)");
  EXPECT_EQ(error_with([](json& j) { j["guide"]["width"] = -3; }), "p.json: guide.width = -3 is out of range [0, 2147483647]");
  EXPECT_EQ(error_with([](json& j) { j["result"]["z"] = 2; }), "p.json: result.z = 2 is out of range [0, 1]");
}

TEST(PatternFile, RequiredKeysAreRequired) {
  EXPECT_EQ(error_with([](json& j) { j["instances"][7].erase("scale"); }), "p.json: instances[7]: \"scale\" is missing");
  EXPECT_EQ(error_with([](json& j) { j.erase("shapes"); }), "p.json: \"shapes\" is missing");
  EXPECT_EQ(error_with([](json& j) { j.erase("version"); }), "p.json: \"version\" is missing");
  EXPECT_EQ(error_with([](json& j) { j["shapes"][0].erase("triangles"); }), "p.json: shapes[0]: \"triangles\" is missing");
  EXPECT_EQ(error_with([](json& j) { j["guide"].erase("source"); }), "p.json: guide: \"source\" is missing");
  EXPECT_TRUE(contains(error_with([](json& j) { j.erase("format"); }), "not a chiaro pattern file"));
  // Optional keys: the layer and colour of an instance, hashes, timing; "seed" and "size" repeat the parameters.
  EXPECT_EQ(error_with([](json& j) {
              j.erase("seed");
              j.erase("size");
              j["shapes"][0].erase("hash");
              j["result"].erase("elapsed_s");
            }),
            "");
  EXPECT_EQ(error_with([](json& j) { j["seed"] = 99; }), "p.json: seed = 99 differs from parameters.seed = 1");
  EXPECT_EQ(error_with([](json& j) { j["size"]["width"] = 97; }), "p.json: size.width = 97 differs from parameters.width = 96");
}

TEST(PatternFile, ShapesAreCheckedAndCountsCapped) {
  EXPECT_EQ(error_with([](json& j) { j["shapes"][1]["triangles"] = json::array(); }),
            "p.json: shapes[1].triangles: expected at least 1 element, got 0");
  EXPECT_EQ(error_with([](json& j) { j["shapes"] = json::array(); }), "p.json: shapes: expected at least 1 element, got 0");
  EXPECT_EQ(error_with([](json& j) { j["shapes"][0]["vertices"][2] = {0.1, 0.2}; }),
            "p.json: shapes[0].vertices[2]: expected 3 elements, got 2");
  EXPECT_TRUE(contains(error_with([](json& j) { j["shapes"][0]["vertices"][2][1] = 1e30; }), "p.json: shapes[0].vertices[2][1] = 1e+30"));
  EXPECT_TRUE(contains(error_with([](json& j) { j["shapes"][0]["triangles"][0] = {0, 1}; }), "p.json: shapes[0].triangles[0]"));
  // More shapes than the cap (each a valid one-triangle shape): refused by count, before use.
  const std::string e = error_with([](json& j) {
    const json one = {{"source", "x"}, {"vertices", {{0, 0, 0}, {0.5, 0, 0}, {0, 0.5, 0}}}, {"triangles", {{0, 1, 2}}}};
    j["shapes"] = json::array();
    for (std::size_t i = 0; i <= Pattern::kMaxShapes; ++i) j["shapes"].push_back(one);
  });
  EXPECT_EQ(e, "p.json: shapes: " + std::to_string(Pattern::kMaxShapes + 1) + " elements, more than the " +
                   std::to_string(Pattern::kMaxShapes) + " allowed");
}

TEST(PatternFile, SyntaxErrorsAndRepeatedKeysNameTheFileAndPosition) {
  EXPECT_TRUE(load_error("{\n  \"format\": chiaro\n}").rfind("p.json:2:13: not valid JSON", 0) == 0)
      << load_error("{\n  \"format\": chiaro\n}");
  EXPECT_TRUE(load_error("").rfind("p.json:1:1: not valid JSON", 0) == 0) << load_error("");
  std::string twice = good_tree().dump(1);
  twice.replace(twice.find("\"rot_x\""), 7, "\"rot_z\"");
  EXPECT_EQ(load_error(twice), "p.json: instances[0]: duplicate key 'rot_z'");
}

TEST(PatternFile, EveryFieldRoundTrips) {
  Pattern a = optimised_pattern();
  a.params.wrap = true;
  a.params.orient = "none";
  a.params.seed = (std::uint64_t(1) << 63) + 5;
  a.params.time_limit = 2.5;
  a.guide = {"guides/sketch one.png", 1920, 1080, "0123456789abcdef"};
  a.shapes[1].hash = "fedcba9876543210";
  a.instances[0].layer = 3;
  a.instances[0].colour = 17;
  a.instances[1].layer = 0;
  a.instances[1].locked = true;
  a.instances[2].x = -0.5;
  a.instances[2].y = 1.5;
  a.instances[2].rot_z = -180.0;
  a.elapsed_s = 0.125;
  const Pattern b = pattern_from_json(pattern_to_json(a), "p.json");
  EXPECT_EQ(b.instances, a.instances);
  ASSERT_EQ(b.shapes.size(), a.shapes.size());
  for (std::size_t i = 0; i < a.shapes.size(); ++i) {
    EXPECT_EQ(b.shapes[i].source, a.shapes[i].source);
    EXPECT_EQ(b.shapes[i].hash, a.shapes[i].hash);
    EXPECT_EQ(b.shapes[i].vertices, a.shapes[i].vertices);
    EXPECT_EQ(b.shapes[i].triangles, a.shapes[i].triangles);
  }
  EXPECT_EQ(nlohmann::json(b.params), nlohmann::json(a.params));
  EXPECT_EQ(b.params.seed, a.params.seed);
  EXPECT_EQ(b.guide.source, a.guide.source);
  EXPECT_EQ(b.guide.width, 1920);
  EXPECT_EQ(b.guide.height, 1080);
  EXPECT_EQ(b.guide.hash, a.guide.hash);
  EXPECT_EQ(b.z, a.z);
  EXPECT_EQ(b.iterations, a.iterations);
  EXPECT_EQ(b.stop_reason, a.stop_reason);
  EXPECT_EQ(b.elapsed_s, 0.125);
  EXPECT_EQ(pattern_to_json(b), pattern_to_json(a));
}

TEST(PatternFile, SoftenRefusesABadPatternWithOneLineAndWritesNothing) {
  test::TempDir dir, out;
  auto refused = [&](const std::function<void(json&)>& edit, const std::string& names) {
    json j = good_tree();
    edit(j);
    test::write_file(dir.file("bad.json"), j.dump(1));
    const auto r = test::run_chiaro({"soften", dir.file("bad.json"), "-o", out.file("m.png")});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(test::line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_TRUE(contains(r.err, dir.file("bad.json") + ": " + names)) << r.err;
    EXPECT_TRUE(out.entries().empty());
  };
  refused([](json& j) { j["instances"][4]["scale"] = -5; }, "instances[4].scale");
  refused([](json& j) { j["instances"][4]["shape"] = true; }, "instances[4].shape");
  refused([](json& j) { j["format"] = json::array(); }, "format: expected a string");
  refused([](json& j) { j["extra"] = 1; }, "unknown key 'extra'");
}

TEST(PatternFile, SoftenRecordRoundTrips) {
  // Every pattern is written as version 4, with or without "soften".
  Pattern p = optimised_pattern();
  const std::string plain4 = pattern_to_json(p);
  EXPECT_NE(plain4.find("\"version\": 4"), std::string::npos);
  EXPECT_EQ(plain4.find("soften"), std::string::npos);
  p.soften = {{"plane_width", 1.25}, {"edge", "open"}, {"layer", {{{"distance", 0.4}, {"share", 0.5}}}}};
  const std::string v4 = pattern_to_json(p);
  EXPECT_NE(v4.find("\"version\": 4"), std::string::npos);
  const Pattern back = pattern_from_json(v4, "p.json");
  EXPECT_EQ(back.soften, p.soften);
  EXPECT_EQ(pattern_to_json(back), v4);
  // Version 3 (with "soften") and a version-3 file without it are read; "soften" must be an
  // object, and only in versions 3 and later.
  const std::string v3 = as_version(json::parse(v4), 3).dump(1);
  EXPECT_EQ(pattern_from_json(v3, "p.json").soften, p.soften);
  EXPECT_TRUE(pattern_from_json(as_version(json::parse(plain4), 3).dump(1), "p.json").soften.is_null());
  const std::string old = as_version(json::parse(v4), 2).dump(1);
  EXPECT_NE(load_error(old).find("unknown key 'soften'"), std::string::npos) << load_error(old);
  // The cell keys belong to their versions.
  json mixed = json::parse(v3);
  mixed["parameters"]["cell_size"] = 0.1;
  EXPECT_EQ(load_error(mixed.dump(1)), "p.json: parameters: cell_size is not a key of version 3 files (they hold cell, in pixels)");
  std::string not_object = v4;
  const std::size_t at = not_object.find("\"soften\": {");
  ASSERT_NE(at, std::string::npos);
  not_object.replace(at, 11, "\"soften\": 5, \"x\": {");
  EXPECT_NE(load_error(not_object).find("soften"), std::string::npos) << load_error(not_object);
}

TEST(PatternFile, AShotFitsViewRoundTripsAndIsWrittenOnlyWhenPresent) {
  Pattern p = optimised_pattern();
  const std::string plain = pattern_to_json(p);
  EXPECT_EQ(plain.find("\"view\""), std::string::npos);  // older files keep their bytes
  p.view = {{"centre", {0.5, 0.0, -1.25}}, {"width", 4.0}, {"version", 1}};
  const std::string with_view = pattern_to_json(p);
  EXPECT_NE(with_view.find("\"view\": {"), std::string::npos);
  EXPECT_NE(with_view.find("\"version\": 4"), std::string::npos);
  const Pattern back = pattern_from_json(with_view, "p.json");
  EXPECT_EQ(back.view, p.view);
  EXPECT_EQ(pattern_to_json(back), with_view);
  EXPECT_TRUE(pattern_from_json(plain, "p.json").view.is_null());
  // An object, and not a key of older versions.
  json bad = json::parse(with_view);
  bad["view"] = 3;
  EXPECT_NE(load_error(bad.dump(1)).find("p.json: view"), std::string::npos) << load_error(bad.dump(1));
  const std::string old = as_version(json::parse(with_view), 3).dump(1);
  EXPECT_NE(load_error(old).find("unknown key 'view'"), std::string::npos) << load_error(old);
}

TEST(PatternFile, AShotFitsRecordRoundTripsAndItsKeysAreChecked) {
  Pattern p = optimised_pattern();
  EXPECT_EQ(pattern_to_json(p).find("\"shot\""), std::string::npos);  // only for a shot fit
  p.shot = ShotRecord{"scene.toml", "fnv1a64:1", "main", "paint.png", "fnv1a64:2", "fnv1a64:3"};
  const std::string text = pattern_to_json(p);
  const Pattern back = pattern_from_json(text, "p.json");
  EXPECT_EQ(back.shot.scene, "scene.toml");
  EXPECT_EQ(back.shot.scene_hash, "fnv1a64:1");
  EXPECT_EQ(back.shot.camera, "main");
  EXPECT_EQ(back.shot.painting, "paint.png");
  EXPECT_EQ(back.shot.painting_hash, "fnv1a64:2");
  EXPECT_EQ(back.shot.weight_hash, "fnv1a64:3");
  EXPECT_EQ(pattern_to_json(back), text);
  json bad = json::parse(text);
  bad["shot"]["colour"] = 1;
  EXPECT_NE(load_error(bad.dump(1)).find("unknown key 'colour'"), std::string::npos) << load_error(bad.dump(1));
  bad = json::parse(text);
  bad["shot"]["camera"] = "";
  EXPECT_NE(load_error(bad.dump(1)).find("shot.camera"), std::string::npos) << load_error(bad.dump(1));
  const std::string old = as_version(json::parse(text), 3).dump(1);
  EXPECT_NE(load_error(old).find("unknown key 'shot'"), std::string::npos) << load_error(old);
}
