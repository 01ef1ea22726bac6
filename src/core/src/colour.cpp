#include "chiaro/core/colour.h"

#include <algorithm>
#include <cmath>

#include "chiaro/core/error.h"

namespace chiaro {

namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

Rgb parse_colour(const std::string& text, const std::string& what) {
  const bool shortform = text.size() == 4, longform = text.size() == 7;
  if (text.empty() || text[0] != '#' || !(shortform || longform)) {
    throw Error(what + " = \"" + text + "\": expected a colour \"#rrggbb\" or \"#rgb\"");
  }
  Rgb c{};
  for (int k = 0; k < 3; ++k) {
    int v;
    if (shortform) {
      const int d = hex_digit(text[1 + k]);
      v = d < 0 ? -1 : d * 17;
    } else {
      const int hi = hex_digit(text[1 + 2 * k]), lo = hex_digit(text[2 + 2 * k]);
      v = hi < 0 || lo < 0 ? -1 : hi * 16 + lo;
    }
    if (v < 0) throw Error(what + " = \"" + text + "\": expected a colour \"#rrggbb\" or \"#rgb\"");
    c[std::size_t(k)] = float(v) / 255.0f;
  }
  return c;
}

float srgb_to_linear(float e) {
  e = std::clamp(e, 0.0f, 1.0f);
  return e <= 0.04045f ? e / 12.92f : std::pow((e + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float l) {
  l = std::clamp(l, 0.0f, 1.0f);
  return l <= 0.0031308f ? l * 12.92f : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
}

}  // namespace chiaro
