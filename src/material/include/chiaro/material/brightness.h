// chiaro — the default brightness s = f_s(n·l) of every MeshColors sample (docs/algorithms.md §5).
//
// For each sample (position p, unit normal n):
//   L = Σ_directional  I · mask(p) · vis(o, l, ∞) · max(0, n·l),   l = −direction/|direction|
//     + Σ_point        I · vis(o, l, d) · max(0, n·l) [/ d²],       l = (q − p)/d, d = |q − p|
//   s = f_s(clamp(L, 0, 1))
// Lights are summed in the order given, in double. `inverse_square` chooses whether a
// point light falls off with 1/d² (physical, the default) or not (I is then the n·l
// weight at any distance; easier to aim in a painting tool). A point light exactly at p
// contributes 0. With two_sided, |n·l| replaces max(0, n·l) (for meshes whose winding is
// not consistent).
//
// Visibility: vis(origin, dir_to_light, max_distance) ∈ [0,1] (1 = unoccluded; values are
// clamped, NaN counts as 0), called only where the unshadowed term is > 0, with
// origin = p + n·ray_offset (n flipped towards the light with two_sided) and max_distance
// = +∞ for directional lights, d for point lights (the caller shortens it by its own
// epsilon). Empty = everything visible. mask(p) (a directional light's projected gobo,
// ≥ 0, NaN as 0): empty = 1.
//
// Both functors are called concurrently from the pool's threads and must be thread-safe.
// Both calls may run concurrently from several threads (they share nothing; on one pool
// they take turns). Cancellation and progress (context.h): the samples are done in bands
// of blocks; `job` is polled before each band and progress ("samples D/N") reported after
// each, ending at 1; a cancellation throws Error(ErrorKind::Interrupted) within one band
// (half a brightness is no result; nothing was changed).
// Determinism: each sample's value depends on its own data only, so the result is the
// same bytes for any number of threads (given deterministic functors).
#pragma once

#include <functional>
#include <vector>

#include "chiaro/core/context.h"
#include "chiaro/core/mesh.h"
#include "chiaro/core/thread_pool.h"
#include "chiaro/material/mesh_colors.h"
#include "chiaro/material/shading_curve.h"

namespace chiaro {

using VisibilityFn = std::function<float(const Vec3& origin, const Vec3& dir_to_light, float max_distance)>;
using LightMaskFn = std::function<float(const Vec3& p)>;

struct DirectionalLight {
  Vec3 direction{0.0f, 0.0f, -1.0f};  ///< the way the light travels (sun → scene); any length > 0
  float intensity = 1.0f;              ///< ≥ 0
  LightMaskFn mask;                    ///< optional gobo multiplying this light's term
};

struct PointLight {
  Vec3 position{0.0f, 0.0f, 0.0f};
  float intensity = 1.0f;       ///< ≥ 0; with inverse_square, the n·l weight at distance 1
  bool inverse_square = true;
};

struct Lighting {
  std::vector<DirectionalLight> directional;
  std::vector<PointLight> points;
  VisibilityFn visibility;  ///< empty: everything visible
  float ray_offset = 0.0f;  ///< world units along the normal for the visibility origin
  bool two_sided = false;
};

/// clamp(L, 0, 1) per sample (the "plain Lambert" view and the input of f_s). Throws
/// chiaro::Error for a zero or non-finite light direction or position, a negative or
/// non-finite intensity, or a negative ray_offset.
std::vector<float> lambert_term(const MeshColors& samples, const Lighting& lighting, ThreadPool& pool,
                                const Job& job = {});

/// f_s(lambert_term) per sample: the default brightness (what Restore paints back).
std::vector<float> initialise_brightness(const MeshColors& samples, const ShadingCurve& curve,
                                         const Lighting& lighting, ThreadPool& pool, const Job& job = {});

}  // namespace chiaro
