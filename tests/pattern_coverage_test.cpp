#include <gtest/gtest.h>

#include <numeric>

#include "chiaro/core/error.h"
#include "chiaro/pattern/coverage.h"
#include "pattern_test_util.h"

using namespace chiaro;

namespace {

int covered(const std::vector<std::uint16_t>& counts) {
  return int(std::count_if(counts.begin(), counts.end(), [](std::uint16_t c) { return c > 0; }));
}

}  // namespace

TEST(Coverage, SquareCoversExactlyItsPixels) {
  // 32x32 image, shape_size 0.25 -> side 8 px at scale 1, centred at pixel 16:
  // covers [12, 20) x [12, 20), each pixel exactly once (the diagonal is shared).
  const PlaneFrame frame{32, 32, 0.25};
  ShapeInstance s;
  s.x = s.y = 0.5;
  const auto counts = render_counts({test::square_shape()}, {s}, frame);
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      const bool inside = x >= 12 && x < 20 && y >= 12 && y < 20;
      ASSERT_EQ(counts[std::size_t(y) * 32 + x], inside ? 1 : 0) << x << "," << y;
    }
  }
}

TEST(Coverage, ScaleAndRotation) {
  const PlaneFrame frame{64, 64, 0.125};  // side 8 px at scale 1
  ShapeInstance s;
  s.x = s.y = 0.5;
  s.scale = 2.0;  // 16 x 16
  EXPECT_EQ(covered(render_counts({test::square_shape()}, {s}, frame)), 256);
  s.rot_z = 45.0;  // a diamond of the same area, within rasterization error
  EXPECT_NEAR(covered(render_counts({test::square_shape()}, {s}, frame)), 256, 12);
  s.rot_z = 0.0;
  s.rot_x = 60.0;  // tilted: projected height halves (cos 60 = 0.5)
  EXPECT_EQ(covered(render_counts({test::square_shape()}, {s}, frame)), 128);
}

TEST(Coverage, AdjacentSquaresShareTheirEdgeWithoutOverlap) {
  const PlaneFrame frame{32, 32, 0.25};
  ShapeInstance a, b;
  a.x = 12.0 / 32;  // covers x in [8, 16)
  b.x = 20.0 / 32;  // covers x in [16, 24)
  a.y = b.y = 0.5;
  const auto counts = render_counts({test::square_shape()}, {a, b}, frame);
  EXPECT_EQ(*std::max_element(counts.begin(), counts.end()), 1);
  EXPECT_EQ(covered(counts), 128);
}

TEST(Coverage, RemoveUndoesAddAndRecordedSpansMatch) {
  const PlaneFrame frame{100, 80, 0.1};
  const ElementalShape leaf = builtin_leaf();
  std::vector<std::uint16_t> counts(100 * 80, 0);
  std::vector<float> scratch;
  std::vector<ShapeInstance> many;
  for (int i = 0; i < 50; ++i) {
    ShapeInstance s;
    s.x = (i * 37 % 100) / 100.0;
    s.y = (i * 53 % 80) / 80.0;
    s.rot_x = i * 3.0 - 60;
    s.rot_y = 20 - i;
    s.rot_z = i * 29.0;
    s.scale = 0.5 + (i % 5) * 0.3;
    many.push_back(s);
    rasterize_instance(leaf, s, frame, +1, counts.data(), nullptr, scratch);
  }
  // Recorded coverage applied gives the same counts as direct rasterization.
  std::vector<std::uint16_t> again(100 * 80, 0);
  for (const ShapeInstance& s : many) {
    InstanceCoverage cov;
    record_coverage(leaf, s, frame, cov, scratch);
    apply_coverage(cov, +1, again.data(), 100, nullptr);
  }
  EXPECT_EQ(again, counts);
  EXPECT_GT(covered(counts), 500);
  for (const ShapeInstance& s : many) rasterize_instance(leaf, s, frame, -1, counts.data(), nullptr, scratch);
  EXPECT_EQ(std::accumulate(counts.begin(), counts.end(), 0), 0);
}

TEST(Coverage, DirtyTilesCoverTheChange) {
  const PlaneFrame frame{64, 64, 0.125};
  TileSet tiles(64, 64, 16);
  std::vector<std::uint16_t> counts(64 * 64, 0);
  std::vector<float> scratch;
  ShapeInstance s;
  s.x = s.y = 0.5;  // pixels [28, 36): tiles (1..2, 1..2)
  rasterize_instance(test::square_shape(), s, frame, +1, counts.data(), &tiles, scratch);
  std::vector<std::uint32_t> t = tiles.tiles();
  std::sort(t.begin(), t.end());
  EXPECT_EQ(t, (std::vector<std::uint32_t>{5, 6, 9, 10}));
  tiles.clear();
  EXPECT_TRUE(tiles.tiles().empty());
}

TEST(Coverage, WrapDrawsAcrossTheEdgesAndKeepsTheArea) {
  const PlaneFrame wrap{32, 32, 0.25, true};
  ShapeInstance corner;  // centred on the top-left corner: a quarter in each corner
  corner.x = corner.y = 0.0;
  const auto counts = render_counts({test::square_shape()}, {corner}, wrap);
  EXPECT_EQ(covered(counts), 64);
  for (auto [x, y] : {std::pair{0, 0}, std::pair{31, 0}, std::pair{0, 31}, std::pair{31, 31}}) {
    EXPECT_EQ(counts[std::size_t(y) * 32 + x], 1) << x << "," << y;
  }
  InstanceCoverage cov;
  std::vector<float> scratch;
  record_coverage(test::square_shape(), corner, wrap, cov, scratch);
  EXPECT_EQ(cov.box_count, 4);
  // Without wrap only the quarter inside the image is drawn.
  EXPECT_EQ(covered(render_counts({test::square_shape()}, {corner}, PlaneFrame{32, 32, 0.25})), 16);
}

TEST(Coverage, InstanceOutsideTheImageCoversNothing) {
  const PlaneFrame frame{32, 32, 0.1};
  ShapeInstance s;
  s.x = 5.0;
  EXPECT_EQ(covered(render_counts({builtin_leaf()}, {s}, frame)), 0);
}

TEST(Coverage, MaskIsBlackShapesOnWhite) {
  const PlaneFrame frame{32, 32, 0.25};
  ShapeInstance s;
  s.x = s.y = 0.5;
  const Image m = render_mask({test::square_shape()}, {s}, frame);
  EXPECT_EQ(m.at(15, 15), 0.0f);
  EXPECT_EQ(m.at(0, 0), 1.0f);
}

TEST(Shape, BuiltinLeafIsAFewDozenTrianglesNormalised) {
  const ElementalShape leaf = builtin_leaf();
  EXPECT_GE(leaf.triangles.size(), 24u);
  EXPECT_LE(leaf.triangles.size(), 60u);
  float lo = 1e9f, hi = -1e9f;
  for (const Vec3& v : leaf.vertices) {
    lo = std::min(lo, v[1]);
    hi = std::max(hi, v[1]);
  }
  EXPECT_NEAR(hi - lo, 1.0f, 1e-5f);  // longest side 1, along y (the leaf points up)
  EXPECT_NEAR(hi + lo, 0.0f, 1e-5f);  // centred
}

TEST(Shape, AutoOrientTurnsTheFlattestAxisToTheLight) {
  // A leaf lying in the x-z plane (seen edge-on from +z) becomes visible.
  TriangleMesh m = builtin_leaf_mesh();
  for (Vec3& v : m.vertices) v = {v[0], v[2], v[1]};
  TriangleMesh edge_on;
  edge_on.vertices = {{0, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  edge_on.triangles = {{0, 1, 2}};
  EXPECT_THROW(make_shape(edge_on, "edge-on", false), Error);
  const ElementalShape s = make_shape(m, "turned", true);
  float zlo = 1e9f, zhi = -1e9f, ylo = 1e9f, yhi = -1e9f;
  for (const Vec3& v : s.vertices) {
    zlo = std::min(zlo, v[2]);
    zhi = std::max(zhi, v[2]);
    ylo = std::min(ylo, v[1]);
    yhi = std::max(yhi, v[1]);
  }
  EXPECT_NEAR(yhi - ylo, 1.0f, 1e-4f);  // the length is along y again
  EXPECT_LT(zhi - zlo, 0.3f);           // thin along the light
}
