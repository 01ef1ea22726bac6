// chiaro pattern — the coverage rasterizer: shapes black on white, orthographic.
//
// A pixel is covered by a triangle when its centre (x + 0.5, y + 0.5) lies inside it;
// edges follow a top-left rule, so two triangles sharing an edge never both cover a
// pixel on it. Coverage is *counted* (uint16 per pixel): adding an instance adds 1 per
// covering triangle, removing it subtracts exactly what adding added. The pattern's
// pixel value is V' = 0 where the count is > 0 (shadow), 1 elsewhere (light).
//
// Rasterization is a pure function of (shape, instance, frame): the same instance always
// covers the same pixels, whatever thread renders it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "chiaro/core/image.h"
#include "chiaro/pattern/shape.h"

namespace chiaro {

/// Maps plane coordinates to pixels for one rendering size.
struct PlaneFrame {
  int width = 0, height = 0;
  double shape_size = 0.04;  ///< see PatternParams::shape_size
  bool wrap = false;         ///< the plane is a torus: an instance crossing an edge also covers the opposite side
  /// Pixels per shape-space unit at scale 1.
  double unit_pixels() const { return shape_size * width; }
};

/// A set of square tiles (side `tile` pixels) touched since the last clear().
class TileSet {
 public:
  TileSet() = default;
  TileSet(int width, int height, int tile);
  /// Marks every tile overlapping the pixel rectangle [x0, x1] x [y0, y1] (inclusive).
  void mark(int x0, int y0, int x1, int y1);
  void clear();
  const std::vector<std::uint32_t>& tiles() const { return list_; }
  int tile() const { return tile_; }
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }

 private:
  int tile_ = 16, tiles_x_ = 0, tiles_y_ = 0;
  std::vector<std::uint8_t> flag_;
  std::vector<std::uint32_t> list_;
};

/// One row segment of a triangle's coverage: pixels [x0, x1) of row y.
struct Span {
  std::uint16_t y, x0, x1;
};

/// An instance's coverage as spans (one per triangle and row, so overlaps keep their
/// multiplicity) and its pixel bounding box; lets the optimizer remove an instance
/// without rasterizing it again.
struct InstanceCoverage {
  struct Box {
    int x0, y0, x1, y1;  ///< inclusive
  };
  std::vector<Span> spans;
  std::array<Box, 4> boxes{};  ///< clipped pixel bounding boxes (more than one when wrapping)
  int box_count = 0;           ///< 0: the instance covers nothing
};

/// Records the instance's coverage (replacing `out`'s content, reusing its memory).
void record_coverage(const ElementalShape& shape, const ShapeInstance& instance, const PlaneFrame& frame,
                     InstanceCoverage& out, std::vector<float>& scratch);

/// Adds `delta` to counts over recorded coverage; marks touched tiles in `dirty` if not null.
void apply_coverage(const InstanceCoverage& coverage, int delta, std::uint16_t* counts, int width, TileSet* dirty);

/// Adds `delta` (+1 or -1) to `counts` (width*height, row-major) for every pixel each of
/// the instance's triangles covers; marks the touched tiles in `dirty` if not null.
/// `scratch` holds the projected vertices (reused, so no allocation per call).
void rasterize_instance(const ElementalShape& shape, const ShapeInstance& instance, const PlaneFrame& frame,
                        int delta, std::uint16_t* counts, TileSet* dirty, std::vector<float>& scratch);

/// Renders instances into a fresh count buffer.
std::vector<std::uint16_t> render_counts(const std::vector<ElementalShape>& shapes,
                                         const std::vector<ShapeInstance>& instances, const PlaneFrame& frame);

/// For each pixel, the index of the last instance (in order) covering it, or -1.
std::vector<std::int32_t> render_ids(const std::vector<ElementalShape>& shapes,
                                     const std::vector<ShapeInstance>& instances, const PlaneFrame& frame);

/// The light mask: 1-channel, 0 where covered, 1 elsewhere.
Image render_mask(const std::vector<ElementalShape>& shapes, const std::vector<ShapeInstance>& instances,
                  const PlaneFrame& frame);

}  // namespace chiaro
