#include "chiaro/material/sample_index.h"

#include <limits>

#include "chiaro/core/error.h"

namespace chiaro {

float SampleIndex::suggest_cell_size(double area, std::size_t n, double per_cell) {
  if (n == 0 || !(area > 0.0)) return 1.0f;
  return float(std::sqrt(per_cell * area / double(n)));
}

SampleIndex::SampleIndex(const std::vector<Vec3>& positions, float cell_size) {
  CHIARO_CHECK(positions.size() < std::numeric_limits<std::uint32_t>::max());
  if (positions.empty()) return;
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& p : positions) {
    for (int a = 0; a < 3; ++a) {
      CHIARO_CHECK(std::isfinite(p[a]));
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  double c = (cell_size > 0.0f && std::isfinite(cell_size)) ? double(cell_size) : 1.0;
  const double extent = std::max({double(hi[0]) - lo[0], double(hi[1]) - lo[1], double(hi[2]) - lo[2]});
  if (extent > 0.0) c = std::max(c, extent * 1e-6);  // at most ~1e6 cells along an axis
  const double max_cells = std::max(4.0 * double(positions.size()), 4096.0);
  long long d[3];
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) {
      d[a] = std::max<long long>(1, (long long)(std::floor((double(hi[a]) - lo[a]) / c)) + 1);
      cells *= double(d[a]);
    }
    if (cells <= max_cells) break;
    c *= std::max(1.01, std::cbrt(cells / max_cells));
  }
  origin_ = lo;
  cell_ = float(c);
  inv_cell_ = float(1.0 / c);
  for (int a = 0; a < 3; ++a) dims_[a] = int(d[a]);
  const std::size_t ncells = std::size_t(d[0]) * std::size_t(d[1]) * std::size_t(d[2]);

  // Counting sort of the samples by cell (cell = x + nx (y + ny z)).
  std::vector<std::uint32_t> cell_of(positions.size());
  cell_start_.assign(ncells + 1, 0);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    std::size_t idx = 0;
    for (int a = 2; a >= 0; --a) {
      int q = int(std::floor((positions[i][a] - origin_[a]) * inv_cell_));
      q = std::clamp(q, 0, dims_[a] - 1);
      idx = idx * std::size_t(dims_[a]) + std::size_t(q);
    }
    cell_of[i] = std::uint32_t(idx);
    ++cell_start_[idx + 1];
  }
  for (std::size_t k = 0; k < ncells; ++k) cell_start_[k + 1] += cell_start_[k];
  ids_.resize(positions.size());
  pos_.resize(positions.size());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const std::uint32_t at = fill[cell_of[i]]++;
    ids_[at] = std::uint32_t(i);
    pos_[at] = positions[i];
  }
}

}  // namespace chiaro
