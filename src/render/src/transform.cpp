#include "chiaro/core/math.h"
#include "chiaro/render/transform.h"

namespace chiaro::render {

namespace {

struct M3 {
  Vec3 r0, r1, r2;
  Vec3 col(int i) const { return {r0[i], r1[i], r2[i]}; }
};

M3 mul(const M3& a, const M3& b) {
  const Vec3 c0 = b.col(0), c1 = b.col(1), c2 = b.col(2);
  return {{dot(a.r0, c0), dot(a.r0, c1), dot(a.r0, c2)},
          {dot(a.r1, c0), dot(a.r1, c1), dot(a.r1, c2)},
          {dot(a.r2, c0), dot(a.r2, c1), dot(a.r2, c2)}};
}

constexpr float kDegree = kRadiansPerDegreeF;

}  // namespace

Affine make_transform(Vec3 translate, Vec3 rotate_degrees, Vec3 scale) {
  const float ax = rotate_degrees.x * kDegree, ay = rotate_degrees.y * kDegree, az = rotate_degrees.z * kDegree;
  const float cx = std::cos(ax), sx = std::sin(ax), cy = std::cos(ay), sy = std::sin(ay);
  const float cz = std::cos(az), sz = std::sin(az);
  const M3 rx{{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}};
  const M3 ry{{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}};
  const M3 rz{{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}};
  const M3 s{{scale.x, 0, 0}, {0, scale.y, 0}, {0, 0, scale.z}};
  const M3 m = mul(rz, mul(ry, mul(rx, s)));
  Affine a;
  a.r0 = m.r0;
  a.r1 = m.r1;
  a.r2 = m.r2;
  a.t = translate;
  return a;
}

bool camera_basis(Vec3 forward, Vec3 up_hint, Vec3& right, Vec3& up) {
  forward = normalize(forward);
  const Vec3 r = cross(forward, normalize(up_hint));
  if (length(r) < 1e-4f) return false;
  right = normalize(r);
  up = normalize(cross(right, forward));
  return true;
}

}  // namespace chiaro::render
