#include "chiaro/material/shading_curve.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "chiaro/core/error.h"

namespace chiaro {

namespace {

std::string point_str(const CurvePoint& p) {
  std::ostringstream os;
  os << "(" << p.x << ", " << p.y << ")";
  return os.str();
}

// Fritsch–Carlson tangents: three-point average of the secants (zero at a local extremum
// or flat part), then each interval's pair limited to the circle α² + β² ≤ 9, which is
// sufficient for monotonicity. Lowering a tangent keeps the previous interval inside its
// region, so one left-to-right pass suffices.
std::vector<double> fritsch_carlson(const std::vector<CurvePoint>& p) {
  const std::size_t n = p.size();
  std::vector<double> d(n - 1), m(n);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    d[k] = (double(p[k + 1].y) - double(p[k].y)) / (double(p[k + 1].x) - double(p[k].x));
  }
  m[0] = d[0];
  m[n - 1] = d[n - 2];
  for (std::size_t k = 1; k + 1 < n; ++k) {
    m[k] = (d[k - 1] > 0.0 && d[k] > 0.0) ? 0.5 * (d[k - 1] + d[k]) : 0.0;
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (d[k] == 0.0) {
      m[k] = 0.0;
      m[k + 1] = 0.0;
      continue;
    }
    const double a = m[k] / d[k], b = m[k + 1] / d[k];
    const double r2 = a * a + b * b;
    if (r2 > 9.0) {
      const double tau = 3.0 / std::sqrt(r2);
      m[k] = tau * a * d[k];
      m[k + 1] = tau * b * d[k];
    }
  }
  return m;
}

}  // namespace

ShadingCurve::ShadingCurve() : ShadingCurve({{0.0f, 0.0f}, {1.0f, 1.0f}}) {}

ShadingCurve::ShadingCurve(std::vector<CurvePoint> points, const std::string& what) {
  if (points.size() < 2) {
    throw Error(what + ": a shading curve needs at least two control points, got " +
                std::to_string(points.size()));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CurvePoint& q = points[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || q.x < 0.0f || q.x > 1.0f || q.y < 0.0f || q.y > 1.0f) {
      throw Error(what + ": control point " + std::to_string(i + 1) + " " + point_str(q) +
                  " lies outside [0,1]x[0,1]");
    }
  }
  std::stable_sort(points.begin(), points.end(), [](const CurvePoint& a, const CurvePoint& b) { return a.x < b.x; });
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    if (points[k].x == points[k + 1].x) {
      throw Error(what + ": two control points share one x, " + point_str(points[k]) + " and " +
                  point_str(points[k + 1]) + "; every x may appear only once");
    }
    if (points[k + 1].y < points[k].y) {
      throw Error(what + ": the curve decreases from " + point_str(points[k]) + " to " + point_str(points[k + 1]) +
                  "; a shading curve must be non-decreasing (brighter n.l never gives darker s)");
    }
  }
  points_ = std::move(points);
  tangents_ = fritsch_carlson(points_);
}

ShadingCurve ShadingCurve::linear() { return ShadingCurve({{0.0f, 0.0f}, {1.0f, 1.0f}}, "preset linear"); }

ShadingCurve ShadingCurve::smooth() {
  return ShadingCurve({{0.0f, 0.0f}, {0.25f, 0.12f}, {0.5f, 0.5f}, {0.75f, 0.88f}, {1.0f, 1.0f}}, "preset smooth");
}

ShadingCurve ShadingCurve::cel() {
  return ShadingCurve({{0.0f, 0.0f}, {0.45f, 0.0f}, {0.55f, 1.0f}, {1.0f, 1.0f}}, "preset cel");
}

std::vector<std::string> ShadingCurve::preset_names() { return {"linear", "smooth", "cel"}; }

ShadingCurve ShadingCurve::preset(const std::string& name, const std::string& what) {
  if (name == "linear") return linear();
  if (name == "smooth") return smooth();
  if (name == "cel") return cel();
  throw Error(what + ": unknown shading curve preset '" + name + "' (presets: linear, smooth, cel)");
}

float ShadingCurve::eval(float x_in) const {
  float x = std::isnan(x_in) ? 0.0f : std::clamp(x_in, 0.0f, 1.0f);
  const std::size_t n = points_.size();
  if (x <= points_.front().x) return points_.front().y;
  if (x >= points_.back().x) return points_.back().y;
  // The interval [x_k, x_{k+1}) holding x; x == x_k gives t = 0 and exactly y_k.
  const auto it = std::upper_bound(points_.begin(), points_.end(), x,
                                   [](float v, const CurvePoint& p) { return v < p.x; });
  const std::size_t k = std::size_t(it - points_.begin()) - 1;
  CHIARO_CHECK_OP(k + 1, <, n);
  const double x0 = points_[k].x, x1 = points_[k + 1].x;
  const double y0 = points_[k].y, y1 = points_[k + 1].y;
  const double h = x1 - x0;
  const double t = (double(x) - x0) / h;
  const double t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  const double y = h00 * y0 + h10 * h * tangents_[k] + h01 * y1 + h11 * h * tangents_[k + 1];
  // Monotone Hermite stays within [y0, y1]; the clamp only removes rounding.
  return float(std::clamp(y, y0, y1));
}

ShadingCurve parse_curve(const std::string& preset_name, const std::string& what) {
  return ShadingCurve::preset(preset_name, what);
}

ShadingCurve parse_curve(const std::vector<CurvePoint>& points, const std::string& what) {
  return ShadingCurve(points, what);
}

}  // namespace chiaro
