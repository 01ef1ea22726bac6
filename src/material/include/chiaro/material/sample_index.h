// chiaro — a uniform grid over sample positions, for "every sample within r of p" queries
// (the brush's dab). Built once, O(N) (counting sort by cell); a query visits only the
// cells overlapping the sphere's bounding box, and the samples of a row of cells are
// contiguous in memory.
//
// Thread safety: immutable after construction; queries are safe from any number of threads.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "chiaro/core/mesh.h"

namespace chiaro {

class SampleIndex {
 public:
  SampleIndex() = default;

  /// Grid cells of about `cell_size` world units (> 0); the cell size is enlarged when the
  /// grid would have more than max(4·N, 4096) cells. Non-finite positions are rejected by
  /// CHIARO_CHECK (MeshColors never makes them).
  SampleIndex(const std::vector<Vec3>& positions, float cell_size);

  /// A cell size giving about `per_cell` samples per occupied cell for N samples spread
  /// over a surface of `area` world units².
  static float suggest_cell_size(double area, std::size_t n, double per_cell = 8.0);

  float cell_size() const { return cell_; }
  std::size_t size() const { return ids_.size(); }

  /// Calls f(sample, squared distance) for exactly the samples whose squared distance to
  /// `centre` is < radius² (in float arithmetic), in grid order (deterministic).
  template <class F>
  void for_each_within(const Vec3& centre, float radius, F&& f) const;

 private:
  Vec3 origin_{0, 0, 0};
  float cell_ = 1.0f, inv_cell_ = 1.0f;
  int dims_[3] = {0, 0, 0};
  std::vector<std::uint32_t> cell_start_;  ///< cells + 1 offsets into ids_/pos_
  std::vector<std::uint32_t> ids_;         ///< sample ids sorted by cell
  std::vector<Vec3> pos_;                 ///< their positions, same order
};

template <class F>
void SampleIndex::for_each_within(const Vec3& c, float radius, F&& f) const {
  if (ids_.empty() || !(radius > 0.0f)) return;
  const float r2 = radius * radius;
  const float pad = radius * 1.001f;  // the cell range only: rounding never drops a sample
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const float l = std::floor((c[a] - pad - origin_[a]) * inv_cell_);
    const float h = std::floor((c[a] + pad - origin_[a]) * inv_cell_);
    if (!(h >= 0.0f) || !(l < float(dims_[a]))) return;  // misses the grid (or NaN)
    lo[a] = l < 0.0f ? 0 : int(l);
    hi[a] = h >= float(dims_[a] - 1) ? dims_[a] - 1 : int(h);
  }
  for (int z = lo[2]; z <= hi[2]; ++z) {
    for (int y = lo[1]; y <= hi[1]; ++y) {
      const std::size_t row = (std::size_t(z) * dims_[1] + y) * dims_[0];
      const std::uint32_t b = cell_start_[row + lo[0]], e = cell_start_[row + hi[0] + 1];
      for (std::uint32_t s = b; s < e; ++s) {
        const Vec3& p = pos_[s];
        const float dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < r2) f(ids_[s], d2);
      }
    }
  }
}

}  // namespace chiaro
