// chiaro — the colour formula of the interpolative material (docs/algorithms.md §5, seed 2.3, eq. 2.1).
//
// The final colour is interpolated from three texture samples by the brightness s:
//   c_p = 2(c_d (0.5 − s) + c_a s)              for 0 ≤ s < 0.5
//   c_p = 2(c_a (1 − s) + c_h (s − 0.5))        for 0.5 ≤ s ≤ 1
// so s = 0 gives the dim texture c_d, s = 0.5 the moderate c_a (from both branches) and
// s = 1 the highlight c_h; no lighting is applied. s is clamped to [0,1] (NaN counts as
// 0). Colours are linear RGB in whatever range the textures hold; the formula is applied
// per channel.
#pragma once

#include "chiaro/core/colour.h"

namespace chiaro {

/// c_p for one pixel; see the file comment.
Rgb interpolate_colour(const Rgb& dim, const Rgb& moderate, const Rgb& highlight, float s);

/// One channel of interpolate_colour.
float interpolate_channel(float dim, float moderate, float highlight, float s);

}  // namespace chiaro
