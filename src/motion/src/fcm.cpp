#include "chiaro/motion/fcm.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "chiaro/core/error.h"

namespace chiaro {

FuzzyClusters fuzzy_c_means(const std::vector<Point2>& points, int c, double m, Rng& rng, int max_iterations,
                            double tolerance, ThreadPool* pool) {
  const std::size_t n = points.size();
  if (n == 0 || c < 1 || std::size_t(c) > n) throw Error("fuzzy c-means: need 1 <= clusters <= points");
  if (!(m > 1.0)) throw Error("fuzzy c-means: the fuzzifier must be > 1");
  FuzzyClusters r;
  r.membership.assign(n, std::vector<double>(std::size_t(c)));
  for (auto& row : r.membership) {
    double sum = 0;
    for (double& u : row) sum += (u = rng.uniform() + 1e-9);
    for (double& u : row) u /= sum;
  }
  r.centres.assign(std::size_t(c), {0, 0});
  const double exponent = 2.0 / (m - 1.0);
  const auto run = [&](std::size_t items, const std::function<void(std::size_t, int)>& f) {
    if (pool) {
      pool->parallel_for(items, f);
    } else {
      for (std::size_t i = 0; i < items; ++i) f(i, 0);
    }
  };
  constexpr std::size_t kChunk = 256;  // points per membership task
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<double> chunk_change(chunks);
  for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
    run(std::size_t(c), [&](std::size_t j, int) {  // centres: membership^m weighted means
      double wsum = 0, x = 0, y = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double w = std::pow(r.membership[i][j], m);
        wsum += w;
        x += w * points[i][0];
        y += w * points[i][1];
      }
      r.centres[j] = {x / wsum, y / wsum};
    });
    // u_ij = d_ij^-e / sum_k d_ik^-e with e = 2 / (m - 1): O(points * clusters).
    run(chunks, [&](std::size_t k, int) {
      double change = 0;
      std::vector<double> w(static_cast<std::size_t>(c));
      for (std::size_t i = k * kChunk; i < std::min(n, (k + 1) * kChunk); ++i) {
        int at_centre = -1;
        double sum = 0;
        for (int j = 0; j < c; ++j) {
          const double dx = points[i][0] - r.centres[std::size_t(j)][0], dy = points[i][1] - r.centres[std::size_t(j)][1];
          const double d2 = dx * dx + dy * dy;
          if (d2 < 1e-24) at_centre = j;
          w[std::size_t(j)] = m == 2.0 ? 1.0 / std::max(d2, 1e-300) : std::pow(std::max(d2, 1e-300), -0.5 * exponent);
          sum += w[std::size_t(j)];
        }
        for (int j = 0; j < c; ++j) {
          const double u = at_centre >= 0 ? (j == at_centre ? 1.0 : 0.0) : w[std::size_t(j)] / sum;
          change = std::max(change, std::abs(u - r.membership[i][std::size_t(j)]));
          r.membership[i][std::size_t(j)] = u;
        }
      }
      chunk_change[k] = change;
    });
    double change = 0;
    for (double v : chunk_change) change = std::max(change, v);
    if (change < tolerance) break;
  }
  return r;
}

std::vector<int> assign_by_membership(const FuzzyClusters& clusters, Rng& rng) {
  std::vector<int> group(clusters.membership.size());
  for (std::size_t i = 0; i < group.size(); ++i) {
    const double u = rng.uniform();
    double acc = 0;
    const auto& row = clusters.membership[i];
    int g = int(row.size()) - 1;
    for (std::size_t j = 0; j < row.size(); ++j) {
      acc += row[j];
      if (u < acc) {
        g = int(j);
        break;
      }
    }
    group[i] = g;
  }
  return group;
}

}  // namespace chiaro
