// chiaro studio — the guide brush (studio.h paint_stroke).
#include <algorithm>
#include <cmath>

#include "chiaro/core/error.h"
#include "chiaro/studio/studio.h"

namespace chiaro::studio {

namespace {
/// Distance from (px, py) to the segment a-b.
double segment_distance(double px, double py, const std::array<double, 2>& a, const std::array<double, 2>& b) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((px - a[0]) * dx + (py - a[1]) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double ex = a[0] + t * dx - px, ey = a[1] + t * dy - py;
  return std::sqrt(ex * ex + ey * ey);
}
}  // namespace

void paint_stroke(Image& guide, const std::vector<std::array<double, 2>>& points, double size, double softness,
                  float value) {
  if (guide.channels != 1) throw Error("paint_stroke: the guide must have 1 channel");
  if (points.empty() || !(size > 0) || !(softness >= 0 && softness <= 1)) {
    throw Error("paint_stroke: needs points, a size > 0 and a softness in [0, 1]", ErrorKind::Input);
  }
  const double r = size / 2, inner = r * (1.0 - softness);
  // The brush's coverage of each pixel: the largest over the stroke's segments, so that a
  // stroke never paints a pixel twice.
  std::vector<float> cover(guide.pixels.size(), 0.0f);
  const std::size_t segments = points.size() == 1 ? 1 : points.size() - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    const auto& a = points[i];
    const auto& b = points[std::min(i + 1, points.size() - 1)];
    const int x0 = std::max(0, int(std::floor(std::min(a[0], b[0]) - r)));
    const int x1 = std::min(guide.width - 1, int(std::ceil(std::max(a[0], b[0]) + r)));
    const int y0 = std::max(0, int(std::floor(std::min(a[1], b[1]) - r)));
    const int y1 = std::min(guide.height - 1, int(std::ceil(std::max(a[1], b[1]) + r)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double d = segment_distance(x + 0.5, y + 0.5, a, b);
        double c;
        if (d <= inner) {
          c = 1.0;
        } else if (d >= r) {
          c = 0.0;
        } else {
          const double t = (r - d) / (r - inner);
          c = t * t * (3 - 2 * t);
        }
        float& slot = cover[std::size_t(y) * guide.width + x];
        slot = std::max(slot, float(c));
      }
    }
  }
  for (std::size_t i = 0; i < cover.size(); ++i) {
    if (cover[i] > 0) guide.pixels[i] += (value - guide.pixels[i]) * cover[i];
  }
}

}  // namespace chiaro::studio
