// chiaro — the shading curve f_s of the interpolative material (docs/algorithms.md §5, seed 2.3).
//
// f_s maps the Lambert term n·l ∈ [0,1] to the brightness s ∈ [0,1]. It is given by
// control points in [0,1]² joined by a monotone cubic Hermite spline with Fritsch–Carlson
// tangents (Fritsch & Carlson 1980, "Monotone piecewise cubic interpolation"):
//
// - the curve passes exactly through every control point (eval(x_k) == y_k, bit for bit);
// - it is non-decreasing everywhere, so it never overshoots between points;
// - outside the points' x range it is constant (y of the first / last point), and x is
//   clamped to [0,1] first (NaN counts as 0).
//
// Control points must have distinct x (they are sorted by x if given unsorted) and
// non-decreasing y: a shading curve never makes a brighter Lambert term darker. Every
// violation throws chiaro::Error whose message starts with the caller's `what` (e.g. the
// TOML key "scene.objects[1].material.curve").
//
// Thread safety: a ShadingCurve is immutable after construction; eval is safe from any
// number of threads.
#pragma once

#include <string>
#include <vector>

namespace chiaro {

struct CurvePoint {
  float x = 0.0f;  ///< input: the Lambert term n·l, in [0,1]
  float y = 0.0f;  ///< output: the brightness s, in [0,1]
  bool operator==(const CurvePoint&) const = default;
};

class ShadingCurve {
 public:
  /// The identity (preset "linear").
  ShadingCurve();

  /// Validates (see the file comment), sorts by x and computes the tangents. Throws
  /// chiaro::Error whose message names `what` and the offending point.
  explicit ShadingCurve(std::vector<CurvePoint> points, const std::string& what = "shading curve");

  /// Presets. linear: (0,0)–(1,1). smooth (seed Fig. 2.10a): a gentle S through
  /// (0,0), (0.25,0.12), (0.5,0.5), (0.75,0.88), (1,1) — a soft but definite transition
  /// from shadow to light around n·l = 0.5. cel (Fig. 2.10b): a two-tone step through
  /// (0,0), (0.45,0), (0.55,1), (1,1) — s = 0 below n·l = 0.45, 1 above 0.55, and a
  /// monotone cubic ramp (slope up to 15) between.
  static ShadingCurve linear();
  static ShadingCurve smooth();
  static ShadingCurve cel();

  /// The preset of that name ("linear", "smooth", "cel"); throws chiaro::Error naming
  /// `what` and listing the presets for any other name.
  static ShadingCurve preset(const std::string& name, const std::string& what = "shading curve");
  static std::vector<std::string> preset_names();

  /// f_s(x) ∈ [0,1]; see the file comment for the behaviour outside the points.
  float eval(float x) const;
  float operator()(float x) const { return eval(x); }

  /// The control points, sorted by x.
  const std::vector<CurvePoint>& points() const { return points_; }
  /// The Hermite tangent dy/dx at each control point (after the Fritsch–Carlson limiter).
  const std::vector<double>& tangents() const { return tangents_; }

 private:
  std::vector<CurvePoint> points_;
  std::vector<double> tangents_;
};

/// A shading curve from a scene file: either a preset name or a list of points.
ShadingCurve parse_curve(const std::string& preset_name, const std::string& what);
ShadingCurve parse_curve(const std::vector<CurvePoint>& points, const std::string& what);

}  // namespace chiaro
