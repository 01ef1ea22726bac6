#include "chiaro/core/guide.h"

#include <algorithm>
#include <cmath>

#include "chiaro/core/error.h"

namespace chiaro {

Image value_channel(const Image& image) {
  Image v(image.width, image.height, 1);
  const int colour = image.channels >= 3 ? 3 : 1;  // 2 channels = grey + alpha
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      float m = image.at(x, y, 0);
      for (int c = 1; c < colour; ++c) m = std::max(m, image.at(x, y, c));
      v.at(x, y) = std::isfinite(m) ? std::clamp(m, 0.0f, 1.0f) : 0.0f;
    }
  }
  return v;
}

Image load_guide(const std::string& path, int width, int height) {
  Image v = value_channel(read_image(path));
  if (width > 0 && height > 0 && (width != v.width || height != v.height)) {
    v = resize_image(v, width, height);
    for (float& p : v.pixels) p = std::clamp(p, 0.0f, 1.0f);  // filter ringing
  }
  return v;
}

Image builtin_guide(int width, int height) {
  CHIARO_CHECK(width > 0 && height > 0);
  Image g(width, height, 1);
  // Shapes in normalised coordinates (u across the width, v down the height).
  struct Ellipse { double cx, cy, rx, ry; };
  const Ellipse shapes[] = {{0.50, 0.56, 0.20, 0.32}, {0.20, 0.22, 0.07, 0.07}, {0.80, 0.30, 0.05, 0.05}};
  const double edge = 1.5 / std::min(width, height);  // anti-aliasing band, ~1.5 px
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double u = (x + 0.5) / width, v = (y + 0.5) / height;
      double value = 0.0;
      for (const Ellipse& e : shapes) {
        const double dx = (u - e.cx) / e.rx, dy = (v - e.cy) / e.ry;
        const double r = std::sqrt(dx * dx + dy * dy);
        const double dist = (1.0 - r) * std::min(e.rx, e.ry);  // ~signed distance, >0 inside
        value = std::max(value, std::clamp(0.5 + dist / edge, 0.0, 1.0));
      }
      g.at(x, y) = float(value);
    }
  }
  return g;
}

}  // namespace chiaro
