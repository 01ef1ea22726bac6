// chiaro motion — fuzzy c-means clustering (Bezdek) of instance centres, and the
// probabilistic group assignment of docs/algorithms.md §3 stage 2: each point joins the group found
// by drawing u ~ U[0,1] against its cumulative membership, so groups overlap a little.
#pragma once

#include <array>
#include <vector>

#include "chiaro/core/rng.h"
#include "chiaro/core/thread_pool.h"

namespace chiaro {

using Point2 = std::array<double, 2>;

struct FuzzyClusters {
  std::vector<Point2> centres;                  ///< c centres
  std::vector<std::vector<double>> membership;  ///< [point][cluster], each row sums to 1
  int iterations = 0;
};

/// c clusters (1 <= c <= points), fuzzifier m > 1. Memberships start random from `rng`
/// (rows normalised); iterates until no membership changes by more than `tolerance` or
/// `max_iterations`. Throws chiaro::Error on bad arguments. `pool` (optional) shares each
/// iteration's centres and memberships out (the same values for any pool: every sum runs
/// in point order on one thread).
FuzzyClusters fuzzy_c_means(const std::vector<Point2>& points, int c, double m, Rng& rng,
                            int max_iterations = 300, double tolerance = 1e-6, ThreadPool* pool = nullptr);

/// For each point, a cluster drawn with probability equal to its membership.
std::vector<int> assign_by_membership(const FuzzyClusters& clusters, Rng& rng);

}  // namespace chiaro
