#include "chiaro/core/colour.h"

#include <algorithm>
#include <cmath>

#include "chiaro/core/colour_image.h"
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

namespace {

// The one sRGB curve, in the precision of T (float for render and material, double for
// composite's linear-light images).
template <typename T>
T decode(T e) {
  e = std::clamp(e, T(0), T(1));
  return e <= T(0.04045) ? e / T(12.92) : std::pow((e + T(0.055)) / T(1.055), T(2.4));
}

template <typename T>
T encode(T l) {
  l = std::clamp(l, T(0), T(1));
  return l <= T(0.0031308) ? l * T(12.92) : T(1.055) * std::pow(l, T(1) / T(2.4)) - T(0.055);
}

}  // namespace

float srgb_to_linear(float e) { return decode(e); }
double srgb_to_linear(double e) { return decode(e); }
float linear_to_srgb(float l) { return encode(l); }
double linear_to_srgb(double l) { return encode(l); }

}  // namespace chiaro

namespace chiaro {

bool stored_linear(const ImageHeader& header) { return header.is_float; }

bool stored_linear(const std::string& path) { return stored_linear(read_image_header(path)); }

}  // namespace chiaro
