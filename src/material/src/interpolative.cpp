#include "chiaro/material/interpolative.h"

#include <algorithm>
#include <cmath>

namespace chiaro {

float interpolate_channel(float dim, float moderate, float highlight, float s_in) {
  const float s = std::isnan(s_in) ? 0.0f : std::clamp(s_in, 0.0f, 1.0f);
  if (s < 0.5f) return 2.0f * (dim * (0.5f - s) + moderate * s);
  return 2.0f * (moderate * (1.0f - s) + highlight * (s - 0.5f));
}

Rgb interpolate_colour(const Rgb& dim, const Rgb& moderate, const Rgb& highlight, float s) {
  return {interpolate_channel(dim[0], moderate[0], highlight[0], s),
          interpolate_channel(dim[1], moderate[1], highlight[1], s),
          interpolate_channel(dim[2], moderate[2], highlight[2], s)};
}

}  // namespace chiaro
