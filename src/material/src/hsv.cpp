#include "chiaro/material/hsv.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "chiaro/core/error.h"

namespace chiaro {

Hsv rgb_to_hsv(const Rgb& c) {
  const float mx = std::max({c[0], c[1], c[2]}), mn = std::min({c[0], c[1], c[2]});
  Hsv out;
  out.v = mx;
  const float delta = mx - mn;
  if (!(delta > 0.0f)) return out;  // grey: h = s = 0
  out.s = mx > 0.0f ? delta / mx : 0.0f;
  float h;
  if (mx == c[0]) {
    h = 60.0f * std::fmod((c[1] - c[2]) / delta, 6.0f);
  } else if (mx == c[1]) {
    h = 60.0f * ((c[2] - c[0]) / delta + 2.0f);
  } else {
    h = 60.0f * ((c[0] - c[1]) / delta + 4.0f);
  }
  if (h < 0.0f) h += 360.0f;
  if (h >= 360.0f) h -= 360.0f;
  out.h = h;
  return out;
}

Rgb hsv_to_rgb(const Hsv& hsv) {
  const float c = hsv.v * hsv.s;
  const float hp = std::fmod(std::max(hsv.h, 0.0f), 360.0f) / 60.0f;
  const float x = c * (1.0f - std::abs(std::fmod(hp, 2.0f) - 1.0f));
  const float m = hsv.v - c;
  float r = 0, g = 0, b = 0;
  switch (int(hp)) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  return {r + m, g + m, b + m};
}

std::size_t hsv_adjust(Image& image, const Image& brightness, float threshold, float percent) {
  if (!(threshold >= 0.0f && threshold <= 1.0f)) {
    std::ostringstream os;
    os << "hsv adjust: the threshold must lie in [0,1], got " << threshold;
    throw Error(os.str());
  }
  if (!(percent >= 0.0f && percent <= 100.0f)) {
    std::ostringstream os;
    os << "hsv adjust: the percentage must lie in [0,100], got " << percent;
    throw Error(os.str());
  }
  if (image.channels != 3 && image.channels != 4) {
    throw Error("hsv adjust: the image must be RGB or RGBA, it has " + std::to_string(image.channels) + " channels");
  }
  if (brightness.width != image.width || brightness.height != image.height || brightness.channels < 1) {
    throw Error("hsv adjust: the brightness image is " + std::to_string(brightness.width) + "x" +
                std::to_string(brightness.height) + ", the image " + std::to_string(image.width) + "x" +
                std::to_string(image.height));
  }
  const float k = percent / 100.0f;
  std::size_t changed = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      float* p = &image.at(x, y, 0);
      const float s = brightness.at(x, y, 0);
      const float v = std::max({p[0], p[1], p[2]});
      if (!(std::abs(v - s) > threshold)) continue;
      const float v2 = v - (v - s) * k;
      if (v > 0.0f) {
        const float scale = v2 / v;
        for (int c = 0; c < 3; ++c) p[c] *= scale;
      } else {
        p[0] = p[1] = p[2] = v2;
      }
      ++changed;
    }
  }
  return changed;
}

}  // namespace chiaro
