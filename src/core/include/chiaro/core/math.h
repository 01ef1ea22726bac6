// chiaro — the one math header: the constants every library uses (from <numbers>) and the
// one small-vector type, Vec2 and Vec3 (float).
//
// Points, directions, barycentric coordinates, texture coordinates, 2-D outlines and
// colours (Rgb, in colour.h, is a Vec3 holding r, g, b) all use these. They are plain
// aggregates of tightly packed floats, so `std::vector<Vec3>` can be handed to numpy or
// OpenGL as an N×3 float array without copying (the static_asserts below say so).
#pragma once

#include <cmath>
#include <numbers>
#include <type_traits>

namespace chiaro {

inline constexpr double kPi = std::numbers::pi;
inline constexpr float kPiF = std::numbers::pi_v<float>;
/// Radians per degree.
inline constexpr double kRadiansPerDegree = kPi / 180.0;
inline constexpr float kRadiansPerDegreeF = kPiF / 180.0f;

struct Vec2 {
  float x = 0, y = 0;
  float operator[](int i) const { return i == 0 ? x : y; }
  float& operator[](int i) { return i == 0 ? x : y; }
  /// The packed floats (x, y), for APIs that take a float pointer (OpenGL, ImGui).
  float* data() { return &x; }
  const float* data() const { return &x; }
  bool operator==(const Vec2&) const = default;
  auto operator<=>(const Vec2&) const = default;  ///< lexicographic, for sorted containers
};

struct Vec3 {
  float x = 0, y = 0, z = 0;
  float operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
  float& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
  /// The packed floats (x, y, z), for APIs that take a float pointer (OpenGL, ImGui).
  float* data() { return &x; }
  const float* data() const { return &x; }
  bool operator==(const Vec3&) const = default;
  auto operator<=>(const Vec3&) const = default;  ///< lexicographic, for sorted containers
};

static_assert(sizeof(Vec2) == 2 * sizeof(float) && std::is_trivially_copyable_v<Vec2>);
static_assert(sizeof(Vec3) == 3 * sizeof(float) && std::is_trivially_copyable_v<Vec3>);

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(Vec2 a, float s) { return {a.x * s, a.y * s}; }
inline Vec2 operator*(float s, Vec2 a) { return a * s; }
inline float dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3 operator*(float s, Vec3 a) { return a * s; }
/// Component-wise product (colour times colour, per-axis scale).
inline Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline Vec3& operator+=(Vec3& a, Vec3 b) { return a = a + b; }
inline Vec3& operator*=(Vec3& a, float s) { return a = a * s; }
inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
/// The unit vector along `a`, or zero for a zero vector.
inline Vec3 normalize(Vec3 a) {
  const float l = length(a);
  return l > 0 ? a * (1.0f / l) : Vec3{};
}
inline bool finite(Vec3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

}  // namespace chiaro
