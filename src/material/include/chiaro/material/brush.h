// chiaro — brushes that paint the brightness s stored in MeshColors (docs/algorithms.md §5, seed 2.3).
//
// One dab at a surface point c with radius r (world units) changes exactly the samples
// whose world distance d to c is below r (d² < r² in float arithmetic; samples at d ≥ r
// keep their bits). Each affected sample moves towards a target by
//   s' = lerp(s, target, α · w(d)),   w(d) by the dab's falloff (BrushFalloff):
//     Smooth (the default):  w(d) = (1 − d²/r²)²  (1 at the centre, 0 at r, zero slope at r)
//     Linear:                w(d) = 1 − d/r       (a cone)
//     Constant:              w(d) = 1             (a hard-edged disc)
// with target = min(s + amount, 1) (Increase), max(s − amount, 0) (Decrease) or the
// sample's default brightness from f_s (Restore). std::lerp is exact at both ends: at
// the centre with α = 1 Restore gives the default bit for bit, and α = 0 changes nothing.
// At the centre an unclamped Increase/Decrease moves s by amount · α. Values stay in
// [0,1]. A stroke is a sequence of dabs (the caller spaces them along the cursor path).
//
// Cost: the dab visits only the grid cells of MeshColors::index() overlapping the
// sphere's bounding box (about 20 µs for 10 000 samples in the sphere).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "chiaro/core/mesh.h"
#include "chiaro/material/mesh_colors.h"

namespace chiaro {

enum class BrushMode { Increase, Decrease, Restore };
enum class BrushFalloff { Smooth, Linear, Constant };

/// "increase", "decrease", "restore"; throws chiaro::Error naming `what` otherwise.
BrushMode parse_brush_mode(const std::string& name, const std::string& what = "brush mode");

/// "smooth", "linear", "constant"; throws chiaro::Error naming `what` otherwise.
BrushFalloff parse_brush_falloff(const std::string& name, const std::string& what = "brush falloff");
/// The name parse_brush_falloff reads.
const char* brush_falloff_name(BrushFalloff falloff);

/// The falloff w(d) for a dab of radius r (0 for d ≥ r).
float brush_falloff(float d, float radius, BrushFalloff falloff = BrushFalloff::Smooth);

/// Applies one dab; returns the number of samples whose value changed. `defaults` (the
/// f_s brightness per sample, MeshColors order) is read only for Restore, and must then
/// have sample_count() entries. Throws chiaro::Error for radius ≤ 0 or non-finite, amount
/// or alpha outside [0,1], a non-finite centre, or a defaults vector of the wrong size.
std::size_t apply_dab(MeshColors& s, const std::vector<float>& defaults, const Vec3& centre, float radius,
                      BrushMode mode, float amount, float alpha, BrushFalloff falloff = BrushFalloff::Smooth);

}  // namespace chiaro
