#include "chiaro/core/math.h"
#include "chiaro/pattern/coverage.h"

#include <algorithm>
#include <cmath>

namespace chiaro {

TileSet::TileSet(int width, int height, int tile)
    : tile_(tile), tiles_x_((width + tile - 1) / tile), tiles_y_((height + tile - 1) / tile),
      flag_(std::size_t(tiles_x_) * tiles_y_, 0) {
  list_.reserve(flag_.size());
}

void TileSet::mark(int x0, int y0, int x1, int y1) {
  const int tx0 = x0 / tile_, tx1 = x1 / tile_, ty0 = y0 / tile_, ty1 = y1 / tile_;
  for (int ty = ty0; ty <= ty1; ++ty) {
    for (int tx = tx0; tx <= tx1; ++tx) {
      const auto t = std::uint32_t(ty * tiles_x_ + tx);
      if (!flag_[t]) {
        flag_[t] = 1;
        list_.push_back(t);
      }
    }
  }
}

void TileSet::clear() {
  for (std::uint32_t t : list_) flag_[t] = 0;
  list_.clear();
}

namespace {

constexpr double kDegree = kRadiansPerDegree;

// Scanline rasterization with the usual fill convention: a pixel is covered when its
// centre (x + 0.5, y + 0.5) lies in the triangle, left and top edges inclusive, right and
// bottom edges exclusive, so two triangles sharing an edge do not both cover a pixel on it.
// Rows are split at the middle vertex; each row's span is bounded by the long edge on one
// side and a short edge on the other.
template <class Emit>
inline void emit_span(int y, float xl, float xr, int width, Emit& emit) {
  const int x0 = std::max(0, int(std::ceil(std::max(xl - 0.5f, -1.0f))));
  const int x1 = std::min(width, int(std::ceil(std::min(xr - 0.5f, float(width)))));
  if (x0 < x1) emit(y, x0, x1);
}

template <class Emit>
inline void raster_triangle(const float* a, const float* b, const float* c, int width, int height, Emit& emit) {
  // Sort by y: a top, c bottom.
  if (b[1] < a[1]) std::swap(a, b);
  if (c[1] < a[1]) std::swap(a, c);
  if (c[1] < b[1]) std::swap(b, c);
  const float h = c[1] - a[1];
  if (!(h > 0.0f) || !std::isfinite(h)) return;  // degenerate, or no row inside
  const int y_begin = std::max(0, int(std::ceil(a[1] - 0.5f)));
  const int y_mid = std::clamp(int(std::ceil(b[1] - 0.5f)), 0, height);
  const int y_end = std::min(height, int(std::ceil(c[1] - 0.5f)));
  if (y_begin >= y_end) return;
  // Which side is the long edge a->c on? cross > 0: b lies to the right of a->c (y down).
  const float cross = (c[0] - a[0]) * (b[1] - a[1]) - (c[1] - a[1]) * (b[0] - a[0]);
  if (cross == 0.0f) return;  // zero area
  const bool long_left = cross < 0.0f;
  const float long_slope = (c[0] - a[0]) / h;
  auto half = [&](int y0, int y1, const float* p, const float* q) {
    if (y0 >= y1) return;
    const float slope = (q[0] - p[0]) / (q[1] - p[1]);
    for (int y = y0; y < y1; ++y) {
      const float py = float(y) + 0.5f;
      const float xl = a[0] + (py - a[1]) * long_slope;
      const float xs = p[0] + (py - p[1]) * slope;
      if (long_left) emit_span(y, xl, xs, width, emit);
      else emit_span(y, xs, xl, width, emit);
    }
  };
  half(y_begin, std::max(y_begin, y_mid), a, b);
  half(std::max(y_begin, y_mid), y_end, b, c);
}

}  // namespace

namespace {

// Projects the instance's vertices (pixel coordinates) and calls emit(y, x0, x1) for
// every covered span of every triangle, and box(x0, y0, x1, y1) for each clipped pixel
// bounding box drawn: one, or with frame.wrap up to four copies shifted by the image
// size (an instance crossing edges). Draws nothing when entirely outside.
template <class Box, class Emit>
void raster_instance(const ElementalShape& shape, const ShapeInstance& inst, const PlaneFrame& frame,
                     std::vector<float>& scratch, Box&& box, Emit&& emit) {
  // Rotation R = Rz * Ry * Rx, then scale, then orthographic projection (drop z).
  const double cx = std::cos(inst.rot_x * kDegree), sx = std::sin(inst.rot_x * kDegree);
  const double cy = std::cos(inst.rot_y * kDegree), sy = std::sin(inst.rot_y * kDegree);
  const double cz = std::cos(inst.rot_z * kDegree), sz = std::sin(inst.rot_z * kDegree);
  const double k = inst.scale * frame.unit_pixels();
  // Rows 0 and 1 of Rz*Ry*Rx, scaled; y is negated because image y points down.
  const float m00 = float(k * cz * cy), m01 = float(k * (cz * sy * sx - sz * cx)), m02 = float(k * (cz * sy * cx + sz * sx));
  const float m10 = float(-k * sz * cy), m11 = float(-k * (sz * sy * sx + cz * cx)), m12 = float(-k * (sz * sy * cx - cz * sx));
  const float ox = float(inst.x * frame.width), oy = float(inst.y * frame.height);
  const std::size_t n = shape.vertices.size();
  scratch.resize(4 * n);  // projected vertices, then a shifted copy
  float minx = 1e30f, maxx = -1e30f, miny = 1e30f, maxy = -1e30f;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& v = shape.vertices[i];
    const float px = ox + m00 * v[0] + m01 * v[1] + m02 * v[2];
    const float py = oy + m10 * v[0] + m11 * v[1] + m12 * v[2];
    scratch[2 * i] = px;
    scratch[2 * i + 1] = py;
    minx = std::min(minx, px);
    maxx = std::max(maxx, px);
    miny = std::min(miny, py);
    maxy = std::max(maxy, py);
  }
  const int shifts = frame.wrap ? 1 : 0;
  for (int ty = -shifts; ty <= shifts; ++ty) {
    for (int tx = -shifts; tx <= shifts; ++tx) {
      const float dx = float(tx * frame.width), dy = float(ty * frame.height);
      const int x0 = std::max(0, int(std::floor(std::max(minx + dx, -1.0f))));
      const int x1 = std::min(frame.width - 1, int(std::floor(std::min(maxx + dx, float(frame.width)))));
      const int y0 = std::max(0, int(std::floor(std::max(miny + dy, -1.0f))));
      const int y1 = std::min(frame.height - 1, int(std::floor(std::min(maxy + dy, float(frame.height)))));
      if (x0 > x1 || y0 > y1) continue;
      box(x0, y0, x1, y1);
      const float* p = scratch.data();
      if (tx != 0 || ty != 0) {
        float* q = scratch.data() + 2 * n;
        for (std::size_t i = 0; i < n; ++i) {
          q[2 * i] = scratch[2 * i] + dx;
          q[2 * i + 1] = scratch[2 * i + 1] + dy;
        }
        p = q;
      }
      for (const auto& t : shape.triangles) {
        raster_triangle(p + 2 * t[0], p + 2 * t[1], p + 2 * t[2], frame.width, frame.height, emit);
      }
    }
  }
}

}  // namespace

void rasterize_instance(const ElementalShape& shape, const ShapeInstance& inst, const PlaneFrame& frame, int delta,
                        std::uint16_t* counts, TileSet* dirty, std::vector<float>& scratch) {
  const auto d = std::uint16_t(delta);
  const int width = frame.width;
  raster_instance(
      shape, inst, frame, scratch,
      [&](int x0, int y0, int x1, int y1) {
        if (dirty) dirty->mark(x0, y0, x1, y1);
      },
      [&](int y, int x0, int x1) {
        std::uint16_t* row = counts + std::size_t(y) * width;
        for (int x = x0; x < x1; ++x) row[x] = std::uint16_t(row[x] + d);
      });
}

void record_coverage(const ElementalShape& shape, const ShapeInstance& inst, const PlaneFrame& frame,
                     InstanceCoverage& out, std::vector<float>& scratch) {
  out.spans.clear();
  out.box_count = 0;
  raster_instance(
      shape, inst, frame, scratch,
      [&](int x0, int y0, int x1, int y1) { out.boxes[std::size_t(out.box_count++)] = {x0, y0, x1, y1}; },
      [&](int y, int x0, int x1) { out.spans.push_back({std::uint16_t(y), std::uint16_t(x0), std::uint16_t(x1)}); });
}

void apply_coverage(const InstanceCoverage& coverage, int delta, std::uint16_t* counts, int width, TileSet* dirty) {
  const auto d = std::uint16_t(delta);
  for (const Span& s : coverage.spans) {
    std::uint16_t* row = counts + std::size_t(s.y) * width;
    for (int x = s.x0; x < s.x1; ++x) row[x] = std::uint16_t(row[x] + d);
  }
  if (dirty) {
    for (int b = 0; b < coverage.box_count; ++b) {
      const auto& box = coverage.boxes[std::size_t(b)];
      dirty->mark(box.x0, box.y0, box.x1, box.y1);
    }
  }
}

std::vector<std::uint16_t> render_counts(const std::vector<ElementalShape>& shapes,
                                         const std::vector<ShapeInstance>& instances, const PlaneFrame& frame) {
  std::vector<std::uint16_t> counts(std::size_t(frame.width) * frame.height, 0);
  std::vector<float> scratch;
  for (const ShapeInstance& inst : instances) {
    rasterize_instance(shapes.at(inst.shape), inst, frame, +1, counts.data(), nullptr, scratch);
  }
  return counts;
}

std::vector<std::int32_t> render_ids(const std::vector<ElementalShape>& shapes,
                                     const std::vector<ShapeInstance>& instances, const PlaneFrame& frame) {
  std::vector<std::int32_t> ids(std::size_t(frame.width) * frame.height, -1);
  InstanceCoverage cov;
  std::vector<float> scratch;
  for (std::size_t i = 0; i < instances.size(); ++i) {
    record_coverage(shapes.at(instances[i].shape), instances[i], frame, cov, scratch);
    for (const Span& s : cov.spans) {
      std::int32_t* row = ids.data() + std::size_t(s.y) * frame.width;
      std::fill(row + s.x0, row + s.x1, std::int32_t(i));
    }
  }
  return ids;
}

Image render_mask(const std::vector<ElementalShape>& shapes, const std::vector<ShapeInstance>& instances,
                  const PlaneFrame& frame) {
  const auto counts = render_counts(shapes, instances, frame);
  Image mask(frame.width, frame.height, 1);
  for (std::size_t i = 0; i < counts.size(); ++i) mask.pixels[i] = counts[i] ? 0.0f : 1.0f;
  return mask;
}

}  // namespace chiaro
