// The material viewport's back-face culling analysis (studio/culling.h): what it decides on
// hand-made meshes, and its promise checked by brute-force ray casting on the built-in statue
// and the lion: from every eye it calls safe, the first surface each ray meets is a front face.
#include "chiaro/studio/culling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "chiaro/core/mesh.h"
#include "chiaro/core/rng.h"
#include "chiaro/render/scene.h"
#include "helpers.h"

namespace chiaro::studio {
namespace {

struct Soup {
  std::vector<float> p;
  std::vector<std::uint32_t> t;
};

/// The unit cube [-1, 1]^3, wound outwards (counter-clockwise seen from outside); `top`
/// false leaves out the two triangles of its top face (y = 1).
Soup cube(bool top = true) {
  Soup s;
  for (int i = 0; i < 8; ++i) s.p.insert(s.p.end(), {(i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f});
  const std::uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (int q = 0; q < 6; ++q) {
    if (!top && q == 3) continue;
    const auto& v = quads[q];
    s.t.insert(s.t.end(), {v[0], v[1], v[2], v[0], v[2], v[3]});
  }
  return s;
}

Vec3 corner(const Soup& s, std::uint32_t v) { return {s.p[3 * v], s.p[3 * v + 1], s.p[3 * v + 2]}; }

/// The outward normal of triangle f as wound after the analysis.
Vec3 wound_normal(const Soup& s, const CullSafety& c, std::size_t f) {
  Vec3 a = corner(s, s.t[3 * f]), b = corner(s, s.t[3 * f + 1]), d = corner(s, s.t[3 * f + 2]);
  if (c.flipped()[f]) std::swap(b, d);
  return cross(b - a, d - a);
}

TEST(StudioCulling, AClosedCubeIsCulledFromOutsideOnly) {
  const Soup s = cube();
  const CullSafety c(s.p, s.t);
  ASSERT_TRUE(c.usable());
  EXPECT_EQ(c.boundary_loops(), 0u);
  for (unsigned char f : c.flipped()) EXPECT_EQ(f, 0);
  for (std::size_t f = 0; f < 12; ++f) EXPECT_GT(dot(wound_normal(s, c, f), corner(s, s.t[3 * f])), 0.0f) << f;
  EXPECT_TRUE(c.safe_from({5, 0.5f, 0}, 0.1f));
  EXPECT_FALSE(c.safe_from({0, 0, 0}, 0.1f));       // inside
  EXPECT_FALSE(c.safe_from({1.05f, 0, 0}, 0.1f));   // the near plane could cut the cube
  EXPECT_TRUE(c.safe_from({1.2f, 0, 0}, 0.1f));
  EXPECT_TRUE(c.safe_along({0, 0, 5}, {0, 0, -1}));
  EXPECT_FALSE(c.safe_along({0, 0, 0.5f}, {0, 0, -1}));  // rays start inside
}

TEST(StudioCulling, InwardAndMixedWindingsAreTurnedOutwards) {
  Soup in = cube();
  for (std::size_t f = 0; f < 12; ++f) std::swap(in.t[3 * f + 1], in.t[3 * f + 2]);
  const CullSafety a(in.p, in.t);
  ASSERT_TRUE(a.usable());
  for (unsigned char f : a.flipped()) EXPECT_EQ(f, 1);
  Soup mixed = cube();
  std::swap(mixed.t[4], mixed.t[5]);  // triangle 1 (of the -x face) wound inwards
  std::swap(mixed.t[19], mixed.t[20]);  // and triangle 6
  const CullSafety b(mixed.p, mixed.t);
  ASSERT_TRUE(b.usable());
  for (std::size_t f = 0; f < 12; ++f) {
    EXPECT_EQ(b.flipped()[f], f == 1 || f == 6 ? 1 : 0) << f;
    EXPECT_GT(dot(wound_normal(mixed, b, f), corner(mixed, mixed.t[3 * f])), 0.0f) << f;
  }
}

TEST(StudioCulling, VerticesSplitAlongSeamsAreWelded) {
  // The cube with its own 4 vertices per face (as a mesh with UV or normal seams has).
  const Soup c = cube();
  Soup s;
  for (std::size_t f = 0; f < 12; ++f) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 v = corner(c, c.t[3 * f + std::size_t(k)]);
      s.p.insert(s.p.end(), {v.x, v.y, v.z});
      s.t.push_back(std::uint32_t(3 * f + std::size_t(k)));
    }
  }
  const CullSafety w(s.p, s.t);
  ASSERT_TRUE(w.usable());
  EXPECT_EQ(w.boundary_loops(), 0u);
  EXPECT_TRUE(w.safe_from({0, 5, 0}, 0.1f));
}

TEST(StudioCulling, AnOpenBoxIsCulledOnlyWhereItsOpeningCannotBeSeen) {
  const Soup s = cube(false);
  const CullSafety c(s.p, s.t);
  ASSERT_TRUE(c.usable());
  EXPECT_EQ(c.boundary_loops(), 1u);
  // The sides reach the rim, not beyond it (a planar loop's slab is its plane).
  for (unsigned char f : c.two_sided()) EXPECT_EQ(f, 0);
  EXPECT_TRUE(c.safe_from({0, -5, 0}, 0.1f));  // below
  EXPECT_TRUE(c.safe_from({5, 0.5f, 0}, 0.1f));  // beside, below the rim
  EXPECT_FALSE(c.safe_from({5, 2, 0}, 0.1f));  // above the rim: the inside shows
  EXPECT_FALSE(c.safe_from({0, 5, 0}, 0.1f));
  EXPECT_TRUE(c.safe_along({0, 5, 0}, {0, -1, 0}) == false);  // looking down into it
  EXPECT_TRUE(c.safe_along({0, -5, 0}, {0, 1, 0}));
  EXPECT_TRUE(c.safe_along({5, 0, 0}, {-1, 0, 0}));  // edge-on to the opening
}

TEST(StudioCulling, NonManifoldAndNonOrientableMeshesAreNeverCulled) {
  Soup fin = cube();
  fin.p.insert(fin.p.end(), {0.0f, 3.0f, 0.0f});
  fin.t.insert(fin.t.end(), {2, 6, 8});  // a third face on the edge (2, 6)
  EXPECT_FALSE(CullSafety(fin.p, fin.t).usable());
  // A Moebius band: 6 quads around a circle with a half twist.
  Soup m;
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    const float a = 2.0f * kPiF * float(i) / float(n), twist = 0.5f * a;
    const float r = 2.0f, w = 0.5f;
    for (int side : {-1, 1}) {
      const float rr = r + float(side) * w * std::cos(twist);
      m.p.insert(m.p.end(), {rr * std::cos(a), float(side) * w * std::sin(twist), rr * std::sin(a)});
    }
  }
  for (int i = 0; i < n; ++i) {
    const std::uint32_t a0 = std::uint32_t(2 * i), a1 = a0 + 1;
    std::uint32_t b0 = std::uint32_t(2 * ((i + 1) % n)), b1 = b0 + 1;
    if (i == n - 1) std::swap(b0, b1);  // the half twist
    m.t.insert(m.t.end(), {a0, b0, b1, a0, b1, a1});
  }
  EXPECT_FALSE(CullSafety(m.p, m.t).usable());
  EXPECT_FALSE(CullSafety({}, {}).usable());
  EXPECT_FALSE(CullSafety(m.p, {0, 1, 99}).usable());  // an index out of range
}

/// The first triangle along the ray (o, d) (Moeller-Trumbore, brute force); -1 if none.
long first_hit(const Soup& s, const Vec3& o, const Vec3& d, float& t_hit) {
  long best = -1;
  t_hit = 1e30f;
  for (std::size_t f = 0; f < s.t.size() / 3; ++f) {
    const Vec3 a = corner(s, s.t[3 * f]), b = corner(s, s.t[3 * f + 1]), c = corner(s, s.t[3 * f + 2]);
    const Vec3 e1 = b - a, e2 = c - a, p = cross(d, e2);
    const float det = dot(e1, p);
    if (std::abs(det) < 1e-12f) continue;
    const Vec3 q = o - a;
    const float u = dot(q, p) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 r = cross(q, e1);
    const float v = dot(d, r) / det;
    if (v < 0 || u + v > 1) continue;
    const float t = dot(e2, r) / det;
    if (t > 1e-6f && t < t_hit) {
      t_hit = t;
      best = long(f);
    }
  }
  return best;
}

/// From eyes around the mesh (on a sphere of `radius` about `centre`), rays towards the mesh
/// whose first hit is a triangle culled from that eye (not two-sided, in a part safe from the
/// eye) meet its front. Returns the number of (eye, part) pairs found safe.
int check_first_hits_face_the_eye(const Soup& s, const Vec3& centre, float radius, int eyes, int rays) {
  const CullSafety c(s.p, s.t);
  EXPECT_TRUE(c.usable());
  Rng rng(7, 1);
  int safe = 0;
  for (int e = 0; e < eyes; ++e) {
    const float z = 2.0f * rng.uniform_float() - 1.0f, a = 2.0f * kPiF * rng.uniform_float();
    const float rxy = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const Vec3 eye = centre + radius * Vec3{rxy * std::cos(a), z, rxy * std::sin(a)};
    std::vector<bool> part_safe(c.parts());
    for (std::size_t p = 0; p < c.parts(); ++p) {
      part_safe[p] = c.safe_from(p, eye, 0.01f);
      safe += part_safe[p];
    }
    int front = 0, hits = 0;
    for (int r = 0; r < rays; ++r) {
      // Towards a random vertex, jittered: rays that meet the mesh.
      const std::uint32_t v = s.t[std::size_t(rng.uniform_float() * float(s.t.size() - 1))];
      const Vec3 target = corner(s, v) + 0.01f * radius * Vec3{rng.uniform_float() - 0.5f, rng.uniform_float() - 0.5f, rng.uniform_float() - 0.5f};
      const Vec3 d = normalize(target - eye);
      float t = 0;
      const long f = first_hit(s, eye, d, t);
      if (f < 0 || c.two_sided()[std::size_t(f)] || !part_safe[c.part_of()[std::size_t(f)]]) continue;
      ++hits;
      front += dot(wound_normal(s, c, std::size_t(f)), d) < 0;
    }
    EXPECT_EQ(front, hits) << "eye " << eye.x << " " << eye.y << " " << eye.z;
  }
  return safe;
}

Soup soup_of(const TriangleMesh& m) {
  Soup s;
  for (const Vec3& v : m.vertices) s.p.insert(s.p.end(), {v.x, v.y, v.z});
  for (const auto& t : m.triangles) s.t.insert(s.t.end(), {t[0], t[1], t[2]});
  return s;
}

TEST(StudioCulling, FromSafeEyesTheStatuesFirstHitsAreFrontFaces) {
  const Soup s = soup_of(render::primitive_mesh("statue"));
  const CullSafety c(s.p, s.t);
  ASSERT_GE(c.parts(), 4u);  // plinth, cap, body, head, the open ring
  const int safe = check_first_hits_face_the_eye(s, {0, 1, 0}, 4.0f, 24, 60);
  EXPECT_GT(safe, 24 * 3);  // most parts from most eyes
}

TEST(StudioCulling, FromSafeEyesTheLionsFirstHitsAreFrontFaces) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  const TriangleMesh lion = load_mesh((std::filesystem::path(data) / "meshes/odedstein_lionstatue.obj").string());
  const Soup s = soup_of(lion);
  const CullSafety c(s.p, s.t);
  ASSERT_TRUE(c.usable()) << "the lion (open base, a few faces wound the other way) can be culled";
  EXPECT_GE(c.boundary_loops(), 1u);
  Vec3 lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (const Vec3& v : lion.vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z)};
  }
  const Vec3 centre = 0.5f * (lo + hi);
  const int safe = check_first_hits_face_the_eye(s, centre, 1.5f * length(hi - lo), 6, 40);
  EXPECT_GE(safe, 2);
  // From below its open base it is drawn two-sided.
  EXPECT_FALSE(c.safe_from({centre.x, lo.y - 2.0f * (hi.y - lo.y), centre.z}, 0.01f));
}

}  // namespace
}  // namespace chiaro::studio
