// chiaro — the sun's disk, one declaration for every stage: its default angular diameter,
// its range and the blur it casts. The scene's [sun] angular_diameter (render::Sun), the
// soft mask's [soften] sun_diameter and the pattern file's recorded soften.sun_diameter
// are all this angle, in degrees.
//
// Geometry: seen from a receiving point the sun is a disk of angular diameter theta, its
// rim theta/2 off its centre. An occluder at distance d above the receiver is seen against
// that disk by rays that meet the occluder's plane up to d * tan(theta/2) from the ray to
// the sun's centre, so its shadow is blurred by a disk of diameter 2 d tan(theta/2): the
// renderer's shadow rays (sun_disk_radius at distance 1) and soften's blur kernels
// (sun_blur_diameter) use this one formula. (The seed's tan(theta) * d is its small-angle
// form: the two differ by a factor 1 + tan^2(theta/2), 2.1e-5 at 0.53 degrees, 17% at 45.)
#pragma once

#include <cmath>

#include "chiaro/core/math.h"

namespace chiaro {

/// The sun's default angular diameter, degrees: the real sun.
inline constexpr double kSunAngularDiameter = 0.53;
/// The largest angular diameter any reader or binding accepts, degrees; the range is
/// [0, kSunAngularDiameterMax], 0 = a point sun (hard shadows; soften refuses it: no blur).
inline constexpr double kSunAngularDiameterMax = 45.0;

/// The sun disk's radius seen at distance 1, tan(theta/2), for an angular diameter in degrees.
inline double sun_disk_radius(double angular_diameter_deg) {
  return std::tan(0.5 * angular_diameter_deg * kPi / 180.0);
}
/// The same in float (the renderer's precision).
inline float sun_disk_radius(float angular_diameter_deg) {
  return std::tan(0.5f * angular_diameter_deg * kPiF / 180.0f);
}

/// Diameter of the disk that blurs the shadow of an occluder at `distance` above the
/// receiver (the same units): 2 * distance * tan(theta/2).
inline double sun_blur_diameter(double distance, double angular_diameter_deg) {
  return 2.0 * distance * sun_disk_radius(angular_diameter_deg);
}

}  // namespace chiaro
