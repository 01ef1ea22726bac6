// chiaro — the mathematical constants every library uses (one definition, from <numbers>).
#pragma once

#include <numbers>

namespace chiaro {

inline constexpr double kPi = std::numbers::pi;
inline constexpr float kPiF = std::numbers::pi_v<float>;
/// Radians per degree.
inline constexpr double kRadiansPerDegree = kPi / 180.0;
inline constexpr float kRadiansPerDegreeF = kPiF / 180.0f;

}  // namespace chiaro
