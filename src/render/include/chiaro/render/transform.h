// chiaro render — affine transforms and camera bases over chiaro::Vec3 (core/math.h).
#pragma once

#include "chiaro/core/math.h"

namespace chiaro::render {

/// Affine transform: p' = M p + t (rows of M).
struct Affine {
  Vec3 r0{1, 0, 0}, r1{0, 1, 0}, r2{0, 0, 1};
  Vec3 t{};
  Vec3 point(Vec3 p) const { return Vec3{dot(r0, p), dot(r1, p), dot(r2, p)} + t; }
  Vec3 vector(Vec3 v) const { return {dot(r0, v), dot(r1, v), dot(r2, v)}; }
};

/// Scale, then rotate about X, then Y, then Z (degrees), then translate.
Affine make_transform(Vec3 translate, Vec3 rotate_degrees, Vec3 scale);

/// Orthonormal (right, up, forward) for a camera looking along `forward` with `up` as a hint.
/// Image x follows right, image y follows -up. Returns false if the two are parallel.
bool camera_basis(Vec3 forward, Vec3 up_hint, Vec3& right, Vec3& up);

}  // namespace chiaro::render
