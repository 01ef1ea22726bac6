#include "chiaro/soften/kernel.h"

#include <algorithm>
#include <cmath>

#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/sun.h"

namespace chiaro {

namespace {

void normalise(Image& k, const char* what) {
  double sum = 0;
  for (float v : k.pixels) sum += v;
  if (!(sum > 0)) throw Error(std::string(what) + " is empty (all zero)");
  for (float& v : k.pixels) v = float(v / sum);
}

int odd_size_for(double extent) { return 2 * int(std::ceil(0.5 * extent)) + 1; }

}  // namespace

double kernel_diameter_px(double distance, double sun_diameter_deg, double plane_width, int width) {
  const double pixel = plane_width / width;
  return sun_blur_diameter(distance, sun_diameter_deg) / pixel;
}

Image disk_kernel(double diameter_px) {
  CHIARO_CHECK(diameter_px > 0);
  const int n = odd_size_for(diameter_px + 1.0);
  const double r = 0.5 * diameter_px, c = 0.5 * n;  // centre of the centre pixel
  Image k(n, n, 1);
  constexpr int kSub = 4;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      int inside = 0;
      for (int sy = 0; sy < kSub; ++sy) {
        for (int sx = 0; sx < kSub; ++sx) {
          const double px = x + (sx + 0.5) / kSub - c, py = y + (sy + 0.5) / kSub - c;
          inside += px * px + py * py <= r * r;
        }
      }
      k.at(x, y) = float(inside) / (kSub * kSub);
    }
  }
  if (diameter_px < 1.0 || k.at(n / 2, n / 2) == 0.0f) k.at(n / 2, n / 2) += 1e-6f;  // never all zero
  normalise(k, "disk kernel");
  return k;
}

Image filter_kernel(const Image& filter, double diameter_px) {
  CHIARO_CHECK(diameter_px > 0);
  const Image v = value_channel(filter);
  const double h_px = diameter_px * v.height / v.width;
  const int w = std::max(1, int(std::lround(diameter_px))), h = std::max(1, int(std::lround(h_px)));
  Image scaled = resize_image(v, w, h);
  for (float& p : scaled.pixels) p = std::max(p, 0.0f);
  // Centre it in an odd-sized kernel (a half-pixel shift for even sizes is unavoidable).
  const int kw = odd_size_for(w), kh = odd_size_for(h);
  Image k(kw, kh, 1);
  const int ox = (kw - w) / 2, oy = (kh - h) / 2;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) k.at(x + ox, y + oy) = scaled.at(x, y);
  normalise(k, "filter image");
  return k;
}

}  // namespace chiaro
