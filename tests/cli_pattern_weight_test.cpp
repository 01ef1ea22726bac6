// `chiaro pattern --weight MAP`: the weighted z through the CLI, PATTERN.json's "weight",
// --continue reusing it, and the refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "chiaro/core/guide.h"
#include "chiaro/core/hash.h"
#include "chiaro/core/image.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "cli_run_util.h"
#include "helpers.h"

using namespace chiaro;
using test::run_chiaro;

namespace {

constexpr int kW = 96, kH = 64;

Image ramp(int w, int h) {
  Image m(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.at(x, y) = x < w / 4 ? 0.0f : float(1 + x % 7);
  return m;
}

std::vector<std::string> args(const std::string& out, const std::string& weight, const std::string& iterations = "20") {
  std::vector<std::string> a{"pattern", "--size", "96x64", "--max-iterations", iterations, "--seed", "3", "--no-timing",
                             "-q", "-o", out};
  if (!weight.empty()) a.insert(a.end(), {"--weight", weight});
  return a;
}

}  // namespace

TEST(CliPatternWeight, AConstantMapIsTheUnweightedBytes) {
  test::TempDir dir;
  write_image(dir.file("two.exr"), Image(kW, kH, 1, 2.0f));
  ASSERT_EQ(run_chiaro(args(dir.file("a.json"), "")).exit_code, 0);
  const auto r = run_chiaro(args(dir.file("b.json"), dir.file("two.exr")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(dir.file("a.json")), test::read_file(dir.file("b.json")));  // version 4, no "weight"
}

TEST(CliPatternWeight, EqualsTheLibraryIsRecordedAndContinues) {
  test::TempDir dir;
  const std::string map = dir.file("w.exr"), a = dir.file("a.json");
  write_image(map, ramp(kW, kH));
  const auto r = run_chiaro(args(a, map));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Pattern p = load_pattern(a);
  EXPECT_EQ(p.weight.source, map);
  EXPECT_EQ(p.weight.width, kW);
  EXPECT_EQ(p.weight.height, kH);
  EXPECT_EQ(p.weight.hash, file_hash(map));
  EXPECT_NE(test::read_file(a).find("\"version\": 5"), std::string::npos);
  // The library doing the same.
  PatternParams params;
  params.width = kW;
  params.height = kH;
  params.max_iterations = 20;
  params.seed = 3;
  PatternAssembly as = assemble_pattern(std::string(kBuiltinGuide), {std::string(kBuiltinLeaf)}, params);
  PatternOptimizer opt(std::move(as.guide.image), std::move(as.shapes), as.params, test::context(1));
  opt.set_weight(ramp(kW, kH));
  const StopReason why = opt.run();
  Pattern q = make_pattern(opt, as.guide.info, why);
  q.weight = p.weight;
  EXPECT_EQ(test::read_file(a), pattern_to_json(q, false));
  // --continue reads the recorded weight again: the bytes of one run of 45 iterations.
  const std::string b = dir.file("b.json"), whole = dir.file("whole.json");
  const auto c = run_chiaro({"pattern", "--continue", a, "--max-iterations", "45", "--no-timing", "-q", "-o", b});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  ASSERT_EQ(run_chiaro(args(whole, map, "45")).exit_code, 0);
  EXPECT_EQ(test::read_file(b), test::read_file(whole));
  // Unweighted, the 20 iterations differ (the weight mattered).
  PatternAssembly plain = assemble_pattern(std::string(kBuiltinGuide), {std::string(kBuiltinLeaf)}, params);
  PatternOptimizer unweighted(std::move(plain.guide.image), std::move(plain.shapes), plain.params, test::context(1));
  unweighted.run();
  EXPECT_NE(unweighted.instances(), p.instances);
}

TEST(CliPatternWeight, BadMapsAreRefusedNamingTheFlag) {
  test::TempDir dir;
  const std::string o = dir.file("o.json");
  write_image(dir.file("small.exr"), Image(48, 32, 1, 1.0f));
  expect_refused(run_chiaro(args(o, dir.file("small.exr"))), {"--weight", "small.exr", "48x32", "96x64"}, o);
  Image neg = ramp(kW, kH);
  neg.at(50, 10) = -1.0f;
  write_image(dir.file("neg.exr"), neg);
  expect_refused(run_chiaro(args(o, dir.file("neg.exr"))), {"--weight", "neg.exr", "(50, 10)", "negative"}, o);
  Image nan = ramp(kW, kH);
  nan.at(3, 4) = std::numeric_limits<float>::quiet_NaN();
  write_image(dir.file("nan.exr"), nan);
  expect_refused(run_chiaro(args(o, dir.file("nan.exr"))), {"--weight", "nan.exr", "(3, 4)"}, o);
  write_image(dir.file("zero.exr"), Image(kW, kH, 1, 0.0f));
  expect_refused(run_chiaro(args(o, dir.file("zero.exr"))), {"--weight", "zero.exr", "0 everywhere"}, o);
  write_image(dir.file("rgb.exr"), Image(kW, kH, 3, 1.0f));
  expect_refused(run_chiaro(args(o, dir.file("rgb.exr"))), {"--weight", "rgb.exr", "1-channel"}, o);
}

TEST(PatternFileWeight, ReadBackAndRefusedWhereItDoesNotBelong) {
  Pattern p;
  p.shapes = {builtin_leaf()};
  p.params.width = kW;
  p.params.height = kH;
  p.guide = {"builtin:ellipse", 512, 512, ""};
  const std::string plain = pattern_to_json(p);
  EXPECT_NE(plain.find("\"version\": 4"), std::string::npos);
  EXPECT_EQ(plain.find("\"weight\""), std::string::npos);
  p.weight = {"w.exr", kW, kH, "fnv1a64:0123"};
  const std::string text = pattern_to_json(p);
  EXPECT_NE(text.find("\"version\": 5"), std::string::npos);
  const Pattern back = pattern_from_json(text, "p.json");
  EXPECT_EQ(back.weight.source, "w.exr");
  EXPECT_EQ(back.weight.width, kW);
  EXPECT_EQ(back.weight.height, kH);
  EXPECT_EQ(back.weight.hash, "fnv1a64:0123");
  EXPECT_EQ(pattern_to_json(back), text);
  auto refused = [](nlohmann::json j, const std::string& culprit) {
    try {
      pattern_from_json(j.dump(), "p.json");
      ADD_FAILURE() << "accepted: " << culprit;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(culprit), std::string::npos) << e.what();
    }
  };
  const nlohmann::json doc = nlohmann::json::parse(text);
  nlohmann::json v4 = doc;
  v4["version"] = 4;
  refused(v4, "weight");  // unknown before version 5
  nlohmann::json extra = doc;
  extra["weight"]["scale"] = 2;
  refused(extra, "scale");
  nlohmann::json empty = doc;
  empty["weight"]["source"] = "";
  refused(empty, "weight.source");
  nlohmann::json wide = doc;
  wide["weight"]["width"] = 0;
  refused(wide, "weight.width");
}
