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

/// The sRGB transfer function (IEC 61966-2-1), per channel, for values in [0, 1]; values
/// outside are clamped.
float srgb_to_linear(float encoded);
float linear_to_srgb(float linear);

}  // namespace chiaro
