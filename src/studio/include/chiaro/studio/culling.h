// chiaro studio — back-face culling that draws the same picture as two-sided drawing (the
// material viewport). chiaro's surfaces are two-sided and meshes are often open
// (a statue's hollow base) or wound inconsistently, so culling back faces blindly would
// show holes. A mesh is analysed once:
//   - its triangles are welded by exact position and wound consistently across every edge,
//     each connected part flipped as a whole so that it faces outwards (its volume, closed by
//     a cap on each boundary loop, is positive);
//   - each boundary loop has a slab: its points' extent along its cap's outward normal n,
//     from d_min (the inner plane) to d_max. The faces reaching beyond a slab's inner plane
//     are drawn two-sided always (two_sided()).
// From an eye outside the mesh's bounding box (widened by the near plane's reach) and on the
// inner side of every slab (eye . n < d_min), a ray's first crossing of the capped surface
// before any face outside the slabs is an entry: along the ray eye + t d the distance
// (eye + t d) . n is monotone, so a ray that crossed a cap (inside its slab) cannot come back
// to a face beyond the inner plane. The first face a ray meets is then a front face or a
// two-sided one, and culling the other back faces changes nothing (for a surface that does
// not cross itself: not checked). Elsewhere the viewport draws everything two-sided. A mesh
// with an edge shared by three or more faces, parts that cannot be wound consistently (a
// Moebius band), a pinched boundary or more than 1024 boundary loops is never culled.
//
// A plain value; const members are safe from any number of threads.
#pragma once

#include <cstdint>
#include <vector>

#include "chiaro/core/math.h"

namespace chiaro::studio {

class CullSafety {
 public:
  /// Analyses triangles `indices` over vertices `positions` (xyz per vertex).
  CullSafety(const std::vector<float>& positions, const std::vector<std::uint32_t>& indices);

  /// Whether the mesh can be culled from some eye (see above).
  bool usable() const { return usable_; }
  /// Per triangle, whether its winding is reversed to face outwards (empty when !usable()).
  const std::vector<unsigned char>& flipped() const { return flipped_; }
  /// Per triangle, whether it is drawn two-sided from every eye (it reaches into a boundary
  /// loop's slab); empty when !usable().
  const std::vector<unsigned char>& two_sided() const { return two_sided_; }
  /// Whether culling the back faces of the triangles not two_sided() (wound as flipped()
  /// says) draws the same picture from a perspective eye at `eye` whose near-plane corners
  /// lie within `near_reach` of it.
  bool safe_from(const Vec3& eye, float near_reach) const;
  /// The same for an orthographic view looking along unit `direction` from the plane through
  /// `eye` (rays start on that plane).
  bool safe_along(const Vec3& eye, const Vec3& direction) const;

  /// The connected parts (sharing edges): each is analysed on its own, so that one open part
  /// (a ring round a statue's waist) does not keep the others two-sided.
  std::size_t parts() const { return part_lo_.size(); }
  /// Per triangle, its part (empty when !usable()).
  const std::vector<std::uint32_t>& part_of() const { return part_of_; }
  /// safe_from and safe_along for part `p` alone (false for p >= parts()).
  bool safe_from(std::size_t p, const Vec3& eye, float near_reach) const;
  bool safe_along(std::size_t p, const Vec3& eye, const Vec3& direction) const;

  std::size_t boundary_loops() const { return loops_; }

 private:
  bool usable_ = false;
  std::vector<unsigned char> flipped_, two_sided_;
  Vec3 lo_{}, hi_{};
  std::vector<std::uint32_t> part_of_;
  std::vector<Vec3> part_lo_, part_hi_;
  std::vector<std::uint32_t> cap_part_;
  std::vector<Vec3> cap_normal_;   ///< per boundary loop, its cap's outward normal n
  std::vector<float> cap_inner_;   ///< and its slab's inner plane d_min (points p . n)
  std::size_t loops_ = 0;
};

}  // namespace chiaro::studio
