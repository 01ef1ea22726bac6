#include "chiaro/motion/fcm.h"

#include <cmath>

#include "chiaro/core/error.h"

namespace chiaro {

FuzzyClusters fuzzy_c_means(const std::vector<Point2>& points, int c, double m, Rng& rng, int max_iterations,
                            double tolerance) {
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
  for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
    for (int j = 0; j < c; ++j) {  // centres: membership^m weighted means
      double wsum = 0, x = 0, y = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double w = std::pow(r.membership[i][std::size_t(j)], m);
        wsum += w;
        x += w * points[i][0];
        y += w * points[i][1];
      }
      r.centres[std::size_t(j)] = {x / wsum, y / wsum};
    }
    double change = 0;
    std::vector<double> d(static_cast<std::size_t>(c));
    for (std::size_t i = 0; i < n; ++i) {
      int at_centre = -1;
      for (int j = 0; j < c; ++j) {
        d[std::size_t(j)] = std::hypot(points[i][0] - r.centres[std::size_t(j)][0], points[i][1] - r.centres[std::size_t(j)][1]);
        if (d[std::size_t(j)] < 1e-12) at_centre = j;
      }
      for (int j = 0; j < c; ++j) {
        double u;
        if (at_centre >= 0) {
          u = j == at_centre ? 1.0 : 0.0;
        } else {
          double s = 0;
          for (int k = 0; k < c; ++k) s += std::pow(d[std::size_t(j)] / d[std::size_t(k)], exponent);
          u = 1.0 / s;
        }
        change = std::max(change, std::abs(u - r.membership[i][std::size_t(j)]));
        r.membership[i][std::size_t(j)] = u;
      }
    }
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
