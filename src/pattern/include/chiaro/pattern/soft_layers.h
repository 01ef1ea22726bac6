// chiaro pattern — the soft model's layers: how instances are given their layer of foliage
// (ShapeInstance::layer). One definition for soften's assignment (assign_layers_and_colours,
// soften/soften.h) and the optimiser's soft objective (its starting assignment and the
// layers its created instances draw): pattern sits below soften, so it lives here.
#pragma once

#include <cstdint>
#include <vector>

#include "chiaro/pattern/shape.h"

namespace chiaro {

class Rng;

/// The Rng stream of the "random" layer assignment (the optimiser's own streams are 0 and
/// the iterations).
inline constexpr std::uint64_t kLayerStream = 0x50F7E11A7E5ULL;

/// Layers drawn by their relative shares.
class LayerShares {
 public:
  /// `shares`: one per layer (at least one), each > 0 and finite (else InternalError:
  /// callers check their own keys first).
  explicit LayerShares(const std::vector<double>& shares);

  int layers() const { return int(cumulative_.size()); }
  /// A layer drawn by the shares from one rng.uniform().
  int draw(Rng& rng) const;
  /// soften's "random" assignment: one draw per instance, in order, from
  /// Rng(seed, kLayerStream), for every instance (so an instance's draw does not depend on
  /// the others' layers); only instances whose layer is unassigned (< 0) or out of range take it.
  void assign(std::vector<ShapeInstance>& instances, std::uint64_t seed) const;

 private:
  std::vector<double> cumulative_;  ///< normalised cumulative shares, the last exactly 1
};

/// soften's "size" assignment: the instances whose layer is unassigned or out of range,
/// ranked by scale (largest first, stable), go into the layers ordered by `distances`
/// (nearest first, stable), each layer taking its share of the ranks. `shares` and
/// `distances` have one entry per layer.
void assign_layers_by_size(std::vector<ShapeInstance>& instances, const std::vector<double>& shares,
                           const std::vector<double>& distances);

}  // namespace chiaro
