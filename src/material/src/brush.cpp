#include "chiaro/material/brush.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "chiaro/core/error.h"

namespace chiaro {

BrushMode parse_brush_mode(const std::string& name, const std::string& what) {
  if (name == "increase") return BrushMode::Increase;
  if (name == "decrease") return BrushMode::Decrease;
  if (name == "restore") return BrushMode::Restore;
  throw Error(what + ": unknown brush mode '" + name + "' (increase, decrease, restore)");
}

BrushFalloff parse_brush_falloff(const std::string& name, const std::string& what) {
  if (name == "smooth") return BrushFalloff::Smooth;
  if (name == "linear") return BrushFalloff::Linear;
  if (name == "constant") return BrushFalloff::Constant;
  throw Error(what + ": unknown brush falloff '" + name + "' (smooth, linear, constant)");
}

const char* brush_falloff_name(BrushFalloff falloff) {
  return falloff == BrushFalloff::Linear ? "linear" : falloff == BrushFalloff::Constant ? "constant" : "smooth";
}

float brush_falloff(float d, float radius, BrushFalloff falloff) {
  if (!(d < radius)) return 0.0f;
  const float q = d / radius;
  switch (falloff) {
    case BrushFalloff::Linear: return 1.0f - q;
    case BrushFalloff::Constant: return 1.0f;
    default: {
      const float u = 1.0f - q * q;
      return u * u;
    }
  }
}

std::size_t apply_dab(MeshColors& s, const std::vector<float>& defaults, const Vec3& centre, float radius,
                      BrushMode mode, float amount, float alpha, BrushFalloff falloff) {
  if (!(radius > 0.0f) || !std::isfinite(radius)) throw Error("brush: the radius must be positive, got " + to_text(radius));
  if (!(amount >= 0.0f && amount <= 1.0f)) throw Error("brush: the amount must lie in [0,1], got " + to_text(amount));
  if (!(alpha >= 0.0f && alpha <= 1.0f)) throw Error("brush: alpha must lie in [0,1], got " + to_text(alpha));
  if (!std::isfinite(centre[0]) || !std::isfinite(centre[1]) || !std::isfinite(centre[2])) {
    throw Error("brush: the dab centre is not a finite point");
  }
  if (mode == BrushMode::Restore && defaults.size() != s.sample_count()) {
    throw Error("brush: restore needs one default brightness per sample (" + std::to_string(s.sample_count()) +
                "), got " + std::to_string(defaults.size()));
  }
  std::vector<float>& v = s.values();
  const float inv_r2 = 1.0f / (radius * radius);
  std::size_t changed = 0;
  s.index().for_each_within(centre, radius, [&](std::uint32_t i, float d2) {
    float w;
    switch (falloff) {
      case BrushFalloff::Linear: w = 1.0f - std::sqrt(d2) / radius; break;
      case BrushFalloff::Constant: w = 1.0f; break;
      default: {
        const float u = 1.0f - d2 * inv_r2;
        w = u * u;
      }
    }
    const float t = alpha * w;
    const float old = v[i];
    float target;
    switch (mode) {
      case BrushMode::Increase: target = std::min(old + amount, 1.0f); break;
      case BrushMode::Decrease: target = std::max(old - amount, 0.0f); break;
      default: target = defaults[i]; break;
    }
    const float now = std::clamp(std::lerp(old, target, t), 0.0f, 1.0f);
    if (now != old) {
      v[i] = now;
      ++changed;
    }
  });
  return changed;
}

}  // namespace chiaro
