#include "chiaro/pattern/soft_layers.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "chiaro/core/error.h"
#include "chiaro/core/rng.h"

namespace chiaro {

LayerShares::LayerShares(const std::vector<double>& shares) {
  CHIARO_CHECK(!shares.empty());
  double total = 0;
  for (double share : shares) {
    CHIARO_CHECK(share > 0 && std::isfinite(share));
    total += share;
  }
  double acc = 0;
  for (double share : shares) cumulative_.push_back(acc += share / total);
  cumulative_.back() = 1.0;
}

int LayerShares::draw(Rng& rng) const {
  const double u = rng.uniform();
  return int(std::lower_bound(cumulative_.begin(), cumulative_.end(), u) - cumulative_.begin());
}

void LayerShares::assign(std::vector<ShapeInstance>& instances, std::uint64_t seed) const {
  Rng rng(seed, kLayerStream);
  for (ShapeInstance& s : instances) {
    const int l = draw(rng);  // drawn for every instance: stable under edits of others' layers
    if (s.layer < 0 || s.layer >= layers()) s.layer = l;
  }
}

void assign_layers_by_size(std::vector<ShapeInstance>& instances, const std::vector<double>& shares,
                           const std::vector<double>& distances) {
  CHIARO_CHECK(!shares.empty());
  CHIARO_CHECK_OP(shares.size(), ==, distances.size());
  const int layers = int(shares.size());
  double total = 0;
  for (double share : shares) total += share;
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < instances.size(); ++i) {
    if (instances[i].layer < 0 || instances[i].layer >= layers) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return instances[a].scale > instances[b].scale; });
  std::vector<int> by_distance(shares.size());
  std::iota(by_distance.begin(), by_distance.end(), 0);
  std::stable_sort(by_distance.begin(), by_distance.end(),
                   [&](int a, int b) { return distances[std::size_t(a)] < distances[std::size_t(b)]; });
  std::vector<double> cumulative;
  double acc = 0;
  for (int l : by_distance) cumulative.push_back(acc += shares[std::size_t(l)] / total);
  for (std::size_t r = 0; r < order.size(); ++r) {
    const double q = (double(r) + 0.5) / double(order.size());
    const auto k = std::size_t(std::lower_bound(cumulative.begin(), cumulative.end(), q) - cumulative.begin());
    instances[order[r]].layer = by_distance[std::min(k, by_distance.size() - 1)];
  }
}

}  // namespace chiaro
