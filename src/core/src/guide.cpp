#include "chiaro/core/guide.h"

#include <algorithm>
#include <cmath>

#include "chiaro/core/context.h"
#include "chiaro/core/error.h"
#include "image_backend.h"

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

Image fit_guide(Image v, int width, int height, ExecutionContext* context) {
  return fit_guide(std::move(v), width, height, context, Image());
}

Image fit_guide(Image v, int width, int height, ExecutionContext* context, Image buffer) {
  if (width > 0 && height > 0 && (width != v.width || height != v.height)) {
    if (buffer.width == width && buffer.height == height && buffer.channels == v.channels) {
      resize_image_into(v, buffer, context);
      v = std::move(buffer);
    } else {
      v = resize_image(v, width, height, context);
    }
    // The filter's ringing clamped, in bands of rows on the pool (each pixel on its own).
    constexpr std::size_t kBand = std::size_t(1) << 20;
    const std::size_t n = v.pixels.size(), bands = (n + kBand - 1) / kBand;
    auto clamp = [&](std::size_t b, int) {
      for (std::size_t i = b * kBand, end = std::min(n, i + kBand); i < end; ++i) {
        v.pixels[i] = std::clamp(v.pixels[i], 0.0f, 1.0f);
      }
    };
    if (context != nullptr && context->threads() > 1 && bands > 1) {
      context->pool().parallel_for(bands, clamp);
    } else {
      for (std::size_t b = 0; b < bands; ++b) clamp(b, 0);
    }
  }
  return v;
}

Image load_guide(const std::string& path, int width, int height) {
  return fit_guide(value_channel(read_image(path)), width, height);
}

Image builtin_guide(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxGuideSize || height > kMaxGuideSize) {
    throw Error("builtin guide " + std::to_string(width) + "x" + std::to_string(height) +
                ": width and height must be in [1, " + std::to_string(kMaxGuideSize) + "]");
  }
  Image g(width, height, 1);
  // Shapes in normalised coordinates (u across the width, v down the height), each with
  // the width of its soft edge: the ellipse fades through a wide band of partial shade,
  // where the pattern becomes dappled foliage; the small gaps have a narrower one.
  struct Ellipse { double cx, cy, rx, ry, soft; };
  const Ellipse shapes[] = {{0.50, 0.56, 0.20, 0.30, 0.14}, {0.20, 0.22, 0.06, 0.06, 0.05}, {0.80, 0.28, 0.045, 0.045, 0.04}};
  const double aa = 1.5 / std::min(width, height);  // at least ~1.5 px, anti-aliased
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double u = (x + 0.5) / width, v = (y + 0.5) / height;
      double value = 0.0;
      for (const Ellipse& e : shapes) {
        const double dx = (u - e.cx) / e.rx, dy = (v - e.cy) / e.ry;
        const double dist = (1.0 - std::sqrt(dx * dx + dy * dy)) * std::min(e.rx, e.ry);  // ~signed, > 0 inside
        const double t = std::clamp(0.5 + dist / std::max(e.soft, aa), 0.0, 1.0);
        value = std::max(value, t * t * (3.0 - 2.0 * t));  // smoothstep
      }
      g.at(x, y) = float(value);
    }
  }
  return g;
}

}  // namespace chiaro
