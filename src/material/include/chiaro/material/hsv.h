// chiaro — the optional post step of the interpolative material (docs/algorithms.md §5, seed 2.3):
// pull each pixel's HSV value towards its intended brightness s_p.
//
// Per pixel: V = max(R, G, B) (HSV value); if |V − s| > threshold, then
//   V' = V − (V − s) · percent / 100
// and the pixel is converted back with its hue and saturation unchanged, which is the
// same as scaling R, G, B by V'/V (a pixel with V ≤ 0 has no hue: it becomes the grey
// V'). Pixels within the threshold are left bit-identical. Alpha (a 4th channel) is kept.
// Linear values as stored; no colour-space conversion.
#pragma once

#include <cstddef>

#include "chiaro/core/image.h"
#include "chiaro/material/interpolative.h"

namespace chiaro {

struct Hsv {
  float h = 0.0f;  ///< hue in degrees, [0, 360); 0 for greys
  float s = 0.0f;  ///< saturation, [0,1] for non-negative RGB
  float v = 0.0f;  ///< value = max(R, G, B)
};

Hsv rgb_to_hsv(const Rgb& rgb);
Rgb hsv_to_rgb(const Hsv& hsv);

/// Applies the step in place to `image` (3 or 4 channels) with `brightness` (the s_p
/// image: same width and height, 1 channel, or channel 0 is used). threshold in [0,1],
/// percent in [0,100]. Returns the number of pixels changed. Throws chiaro::Error for
/// parameters out of range or images that do not match.
std::size_t hsv_adjust(Image& image, const Image& brightness, float threshold, float percent);

}  // namespace chiaro
