#include <gtest/gtest.h>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "pattern_test_util.h"
#include "helpers.h"

using namespace chiaro;

namespace {

Pattern optimised_pattern() {
  PatternParams p;
  p.width = 96;
  p.height = 64;
  p.max_iterations = 20;
  PatternOptimizer opt(builtin_guide(96, 64), {builtin_leaf(), test::square_shape()}, p, 2);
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
  try {
    pattern_from_json(text, "p.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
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
  EXPECT_EQ(b.params.cell, a.params.cell);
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
  PatternOptimizer check(builtin_guide(96, 64), p.shapes, p.params, 1);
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
  std::string v2 = good;
  v2.replace(v2.find("\"version\": 1"), 12, "\"version\": 2");
  EXPECT_NE(load_error(v2).find("version 2 is not supported"), std::string::npos);
  std::string bad_shape = good;
  bad_shape.replace(bad_shape.find("\"shape\": 0"), 10, "\"shape\": 9");
  EXPECT_NE(load_error(bad_shape).find("shape index out of range"), std::string::npos);
  std::string bad_param = good;
  bad_param.replace(bad_param.find("\"cell\": "), 8, "\"cells\": ");
  EXPECT_NE(load_error(bad_param).find("parameters.cells: unknown key"), std::string::npos);
  std::string missing = good;
  missing.replace(missing.find("\"instances\""), 11, "\"instancez\"");
  EXPECT_NE(load_error(missing).find("p.json"), std::string::npos);
  EXPECT_THROW(load_pattern("/nonexistent/p.json"), Error);
}
