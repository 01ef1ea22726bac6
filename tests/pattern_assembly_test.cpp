// Guide resolution and pattern assembly (pattern/assembly.h), as the CLI and hosts use them.
#include <gtest/gtest.h>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/hash.h"
#include "chiaro/pattern/assembly.h"
#include "helpers.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

using test::error_of;

/// A 40x20 RGB guide: left half (R, G, B) = (0.2, 0.6, 0.4) (value 0.6), right half black.
std::string write_guide(const test::TempDir& dir) {
  Image img(40, 20, 3, 0.0f);
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) {
      img.at(x, y, 0) = 0.2f;
      img.at(x, y, 1) = 0.6f;
      img.at(x, y, 2) = 0.4f;
    }
  }
  const std::string path = dir.file("guide.exr");
  write_image(path, img, PixelDepth::Float);
  return path;
}

}  // namespace

TEST(GuideResolution, BuiltinIsDrawnAtTheRenderingSize) {
  const ResolvedGuide g = resolve_guide(kBuiltinGuide, 64);
  EXPECT_EQ(g.image.width, 64);
  EXPECT_EQ(g.image.height, 64);  // height 0: square
  EXPECT_EQ(g.image.pixels, builtin_guide(64, 64).pixels);
  EXPECT_EQ(g.info.source, "builtin:ellipse");
  EXPECT_EQ(g.info.width, 512);
  EXPECT_EQ(g.info.height, 512);
  EXPECT_EQ(g.info.hash, "");
  EXPECT_EQ(resolve_guide(kBuiltinGuide, 64, 30).image.pixels, builtin_guide(64, 30).pixels);
}

TEST(GuideResolution, FileIsReducedToValueAndResampled) {
  test::TempDir dir;
  const std::string path = write_guide(dir);
  const ResolvedGuide g = resolve_guide(path, 40);  // height from the aspect: 20
  ASSERT_EQ(g.image.width, 40);
  ASSERT_EQ(g.image.height, 20);
  ASSERT_EQ(g.image.channels, 1);
  EXPECT_FLOAT_EQ(g.image.at(3, 5), 0.6f);  // max(R, G, B)
  EXPECT_FLOAT_EQ(g.image.at(35, 5), 0.0f);
  EXPECT_EQ(g.info.source, path);
  EXPECT_EQ(g.info.width, 40);
  EXPECT_EQ(g.info.height, 20);
  EXPECT_EQ(g.info.hash, file_hash(path));
  const ResolvedGuide big = resolve_guide(path, 81);
  EXPECT_EQ(big.image.height, 41);  // lround(81 * 20 / 40)
  EXPECT_EQ(big.image.pixels, load_guide(path, 81, 41).pixels);
  EXPECT_EQ(resolve_guide(path, 10, 10).image.height, 10);  // a height given is kept
}

TEST(GuideResolution, MissingOrBadInputIsAnErrorNamingIt) {
  test::TempDir dir;
  const std::string missing = dir.file("nope.png");
  EXPECT_NE(error_of([&] { resolve_guide(missing, 32); }).find(missing), std::string::npos);
  EXPECT_NE(error_of([&] { resolve_guide(kBuiltinGuide, 0); }).find("width 0"), std::string::npos);
  EXPECT_NE(error_of([&] { resolve_guide(kBuiltinGuide, 9000); }).find("out of range"), std::string::npos);
  EXPECT_NE(error_of([&] { resolve_guide(Image(), 32); }).find("empty"), std::string::npos);
}

TEST(GuideResolution, MemoryGuide) {
  Image rgb(8, 4, 3, 0.25f);
  rgb.at(1, 1, 2) = 0.9f;
  const ResolvedGuide g = resolve_guide(rgb, 8, 0, "");
  EXPECT_EQ(g.image.height, 4);
  EXPECT_FLOAT_EQ(g.image.at(1, 1), 0.9f);
  EXPECT_FLOAT_EQ(g.image.at(0, 0), 0.25f);
  EXPECT_EQ(g.info.source, "memory");
  EXPECT_EQ(g.info.width, 8);
  // The hash: of the value channel's float32 samples (what the Python module records for an array).
  const Image value = value_channel(rgb);
  EXPECT_EQ(g.info.hash, content_hash(std::string_view(reinterpret_cast<const char*>(value.pixels.data()),
                                                       value.pixels.size() * sizeof(float))));
  EXPECT_EQ(resolve_guide(value, 8).info.hash, g.info.hash);  // the same value, the same hash
  EXPECT_EQ(resolve_guide(rgb, 16, 0, "sketch").info.source, "sketch");
  EXPECT_EQ(resolve_guide(rgb, 16).image.height, 8);
}

TEST(PatternAssembly, AssemblesWhatTheOptimiserNeeds) {
  PatternParams p;
  p.width = 96;
  p.max_iterations = 5;
  PatternAssembly a = assemble_pattern(kBuiltinGuide, {kBuiltinLeaf, kBuiltinLeaf}, p);
  EXPECT_EQ(a.params.width, 96);
  EXPECT_EQ(a.params.height, 96);
  ASSERT_EQ(a.shapes.size(), 2u);
  EXPECT_EQ(a.shapes[0].vertices, builtin_leaf().vertices);
  EXPECT_EQ(a.guide.info.source, "builtin:ellipse");
  const GuideInfo info = a.guide.info;
  PatternOptimizer opt(std::move(a.guide.image), std::move(a.shapes), a.params, test::context(1));
  const StopReason why = opt.run();
  const Pattern pattern = make_pattern(opt, info, why);
  EXPECT_EQ(pattern.instances, opt.instances());
  EXPECT_EQ(pattern.iterations, 5);
  EXPECT_EQ(pattern.stop_reason, "max_iterations");
  EXPECT_EQ(pattern.z, opt.z());
  EXPECT_EQ(pattern.params.height, 96);
  EXPECT_EQ(pattern.guide.width, 512);
  // The same bytes as building the optimiser by hand.
  PatternParams q = p;
  q.height = 96;
  PatternOptimizer by_hand(builtin_guide(96, 96), {builtin_leaf(), builtin_leaf()}, q, test::context(2));
  by_hand.run();
  EXPECT_EQ(pattern_to_json(make_pattern(by_hand, info, why), false), pattern_to_json(pattern, false));
}

TEST(PatternAssembly, BadParametersAndShapesAreRefused) {
  PatternParams p;
  p.cell_size = 0;
  EXPECT_NE(error_of([&] { assemble_pattern(kBuiltinGuide, {kBuiltinLeaf}, p); }).find("pattern.cell_size"), std::string::npos);
  EXPECT_NE(error_of([&] { assemble_pattern(kBuiltinGuide, {}, PatternParams{}); }).find("no elemental shape"),
            std::string::npos);
  test::TempDir dir;
  const std::string mesh = dir.file("missing.obj");
  EXPECT_NE(error_of([&] { assemble_pattern(kBuiltinGuide, {mesh}, PatternParams{}); }).find(mesh), std::string::npos);
  PatternParams orient;
  orient.orient = "none";
  const auto shapes = load_shapes({kBuiltinLeaf}, orient);
  EXPECT_EQ(shapes[0].vertices, shape_from_source(kBuiltinLeaf, false).vertices);
}
