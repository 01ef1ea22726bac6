// chiaro — colours: "#rrggbb" text and the sRGB transfer function.
#pragma once

#include <string>

#include "chiaro/core/math.h"

namespace chiaro {

/// A colour (r, g, b): the one vector type, so colours add and scale like vectors.
using Rgb = Vec3;

/// "#rrggbb" or "#rgb", each channel as given (no colour-space conversion), in [0, 1].
/// Throws chiaro::Error naming `what` if unparsable.
Rgb parse_colour(const std::string& text, const std::string& what);

/// The sRGB transfer function (IEC 61966-2-1, the exact piecewise curve: linear below
/// 0.04045 / 0.0031308), per channel, for values in [0, 1]; values outside are clamped.
/// Computed in the argument's precision: float, or double (composite's linear images).
float srgb_to_linear(float encoded);
double srgb_to_linear(double encoded);
float linear_to_srgb(float linear);
double linear_to_srgb(double linear);

}  // namespace chiaro
