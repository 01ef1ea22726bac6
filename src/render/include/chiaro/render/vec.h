// chiaro render — small 3-vector and affine-transform arithmetic (float).
#pragma once

#include <cmath>

namespace chiaro::render {

struct V3 {
  float x = 0, y = 0, z = 0;
  float operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
};

inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(V3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline V3 operator*(float s, V3 a) { return a * s; }
inline V3 operator*(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline V3& operator+=(V3& a, V3 b) { return a = a + b; }
inline V3& operator*=(V3& a, float s) { return a = a * s; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float length(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 normalize(V3 a) {
  const float l = length(a);
  return l > 0 ? a * (1.0f / l) : V3{};
}
inline bool finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

/// Affine transform: p' = M p + t (rows of M).
struct Affine {
  V3 r0{1, 0, 0}, r1{0, 1, 0}, r2{0, 0, 1};
  V3 t{};
  V3 point(V3 p) const { return V3{dot(r0, p), dot(r1, p), dot(r2, p)} + t; }
  V3 vector(V3 v) const { return {dot(r0, v), dot(r1, v), dot(r2, v)}; }
};

/// Scale, then rotate about X, then Y, then Z (degrees), then translate.
Affine make_transform(V3 translate, V3 rotate_degrees, V3 scale);

/// Orthonormal (right, up, forward) for a camera looking along `forward` with `up` as a hint.
/// Image x follows right, image y follows -up. Returns false if the two are parallel.
bool camera_basis(V3 forward, V3 up_hint, V3& right, V3& up);

}  // namespace chiaro::render
