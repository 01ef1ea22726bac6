// chiaro studio — back-face culling that draws the same picture (see culling.h).
#include "chiaro/studio/culling.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <unordered_map>

namespace chiaro::studio {

namespace {

/// More boundary loops than this (a mesh full of holes) and the mesh is drawn two-sided.
constexpr std::size_t kMaxLoops = 1024;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
}

struct EdgeUse {
  std::uint32_t face[2] = {0, 0};
  unsigned char forward[2] = {0, 0};  ///< the face (as given) runs the edge from min to max
  int n = 0;
};

/// Position bits, -0 welded with +0 (as MeshColors welds).
struct PosKey {
  std::array<std::uint32_t, 3> b;
  bool operator==(const PosKey&) const = default;
};
struct PosHash {
  std::size_t operator()(const PosKey& k) const {
    return std::size_t(k.b[0]) * 0x9E3779B97F4A7C15ull ^ std::size_t(k.b[1]) * 0xC2B2AE3D27D4EB4Full ^ std::size_t(k.b[2]);
  }
};

/// A vertex's position in a packed xyz array.
struct Positions {
  const std::vector<float>& xyz;
  Vec3 operator()(std::uint32_t v) const { return Vec3{xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]}; }
};

/// Welds the vertices by exact position: a mesh split along UV or normal seams is still
/// one surface. Returns each vertex's welded id; `rep` gets a vertex of each welded position.
std::vector<std::uint32_t> weld_by_position(const std::vector<float>& positions, std::size_t nv,
                                            std::vector<std::uint32_t>& rep) {
  std::vector<std::uint32_t> weld(nv);
  {
    std::unordered_map<PosKey, std::uint32_t, PosHash> map;
    map.reserve(nv);
    for (std::uint32_t v = 0; v < nv; ++v) {
      PosKey k{};
      for (int a = 0; a < 3; ++a) {
        const float x = positions[3 * v + std::uint32_t(a)] == 0.0f ? 0.0f : positions[3 * v + std::uint32_t(a)];
        std::memcpy(&k.b[std::size_t(a)], &x, 4);
      }
      const auto [it, inserted] = map.try_emplace(k, std::uint32_t(rep.size()));
      if (inserted) rep.push_back(v);
      weld[v] = it->second;
    }
  }
  return weld;
}

/// The edges of the non-degenerate faces, at most two faces each (false: three or more on
/// an edge); face_edges[f][c]: the edge from corner c to c + 1.
bool collect_edges(const std::vector<std::array<std::uint32_t, 3>>& tri, const std::vector<unsigned char>& degenerate,
                   std::vector<EdgeUse>& edges, std::vector<std::array<std::uint32_t, 3>>& face_edges) {
  const std::size_t nt = tri.size();
  std::unordered_map<std::uint64_t, std::uint32_t> edge_of;
  edge_of.reserve(nt * 2);
  for (std::size_t f = 0; f < nt; ++f) {
    if (degenerate[f]) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = tri[f][std::size_t(c)], b = tri[f][std::size_t((c + 1) % 3)];
      const auto [it, inserted] = edge_of.try_emplace(edge_key(a, b), std::uint32_t(edges.size()));
      if (inserted) edges.emplace_back();
      EdgeUse& e = edges[it->second];
      if (e.n == 2) return false;  // three or more faces on an edge
      e.face[e.n] = std::uint32_t(f);
      e.forward[e.n] = a < b;
      ++e.n;
      face_edges[f][std::size_t(c)] = it->second;
    }
  }
  return true;
}

/// Winds each connected part consistently: neighbours run their shared edge in opposite
/// directions. flip[f]: 0 or 1 once assigned; part[f]: its part; `parts` counts them.
/// False: not orientable.
bool wind_parts(const std::vector<unsigned char>& degenerate, const std::vector<EdgeUse>& edges,
                const std::vector<std::array<std::uint32_t, 3>>& face_edges, std::vector<signed char>& flip,
                std::vector<std::uint32_t>& part, std::uint32_t& parts) {
  const std::size_t nt = degenerate.size();
  std::vector<std::uint32_t> stack;
  for (std::size_t s = 0; s < nt; ++s) {
    if (degenerate[s] || flip[s] >= 0) continue;
    flip[s] = 0;
    part[s] = parts;
    stack.push_back(std::uint32_t(s));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (int c = 0; c < 3; ++c) {
        const EdgeUse& e = edges[face_edges[f][std::size_t(c)]];
        if (e.n != 2) continue;
        const int self = e.face[0] == f ? 0 : 1, other = 1 - self;
        const std::uint32_t g = e.face[other];
        const int run_f = e.forward[self] ^ flip[f];
        const signed char want = static_cast<signed char>(e.forward[other] ^ run_f ^ 1);
        if (flip[g] < 0) {
          flip[g] = want;
          part[g] = parts;
          stack.push_back(g);
        } else if (flip[g] != want) {
          return false;  // not orientable
        }
      }
    }
    ++parts;
  }
  return true;
}

/// The boundary edges followed in the faces' (new) direction: next[a] = the welded vertex
/// after a along its boundary, edge_part[a] its part. False: a pinched boundary.
bool follow_boundary(const std::vector<EdgeUse>& edges, const std::vector<std::array<std::uint32_t, 3>>& face_edges,
                     const std::vector<std::array<std::uint32_t, 3>>& tri, const std::vector<signed char>& flip,
                     const std::vector<std::uint32_t>& part, std::unordered_map<std::uint32_t, std::uint32_t>& next,
                     std::unordered_map<std::uint32_t, std::uint32_t>& edge_part) {
  for (const EdgeUse& e : edges) {
    if (e.n != 1) continue;
    const std::uint32_t f = e.face[0];
    // The edge's ends: find them in the face.
    std::uint32_t a = 0, b = 0;
    for (int c = 0; c < 3; ++c) {
      if (&edges[face_edges[f][std::size_t(c)]] == &e) {
        a = tri[f][std::size_t(c)];
        b = tri[f][std::size_t((c + 1) % 3)];
      }
    }
    if (flip[f]) std::swap(a, b);
    if (!next.try_emplace(a, b).second) return false;  // a pinched boundary
    edge_part[a] = part[f];
  }
  return true;
}

double det(const Vec3& p, const Vec3& q, const Vec3& r) { return double(dot(p, cross(q, r))); }

/// A boundary loop: the plane of its cap (Newell's normal, the cap's winding) and the slab
/// of the loop's points along it.
struct Loop {
  Vec3 n;
  float d_min, d_max;
  std::uint32_t part;
};

/// Each boundary loop (its welded vertices in `loop_vertices`), its cap's volume added to
/// its part's. False: loops pinched, across parts, open or of no area.
bool trace_loops(const Positions& pos, const std::vector<std::uint32_t>& rep, const Vec3& lo_,
                 const std::unordered_map<std::uint32_t, std::uint32_t>& next,
                 std::unordered_map<std::uint32_t, std::uint32_t>& edge_part, std::vector<double>& volume,
                 std::vector<Loop>& loops, std::vector<std::vector<std::uint32_t>>& loop_vertices) {
  std::unordered_map<std::uint32_t, bool> done;
  for (const auto& [start, unused] : next) {
    if (done.count(start)) continue;
    std::vector<std::uint32_t> loop;
    std::uint32_t v = start;
    const std::uint32_t p = edge_part[start];
    do {
      if (done.count(v)) return false;  // joins another loop: pinched
      done[v] = true;
      loop.push_back(v);
      if (edge_part[v] != p) return false;  // a loop across parts
      const auto it = next.find(v);
      if (it == next.end()) return false;  // an open chain
      v = it->second;
    } while (v != start);
    // The cap (a fan (v0, v_{i+1}, v_i), which runs each boundary edge backwards) closes the
    // part for its volume; its normal is the loop's, reversed.
    const Vec3 p0 = pos(rep[loop[0]]);
    Vec3 n{0, 0, 0};
    for (std::size_t i = 1; i + 1 < loop.size(); ++i) {
      const Vec3 p1 = pos(rep[loop[i + 1]]), p2 = pos(rep[loop[i]]);
      volume[p] += det(p0 - lo_, p1 - lo_, p2 - lo_);
      n = n + cross(p1 - p0, p2 - p0);
    }
    if (!(length(n) > 0.0f)) return false;  // a loop with no area: cannot tell its sides
    loops.push_back({normalize(n), 0, 0, p});
    loop_vertices.push_back(std::move(loop));
  }
  return true;
}

}  // namespace

CullSafety::CullSafety(const std::vector<float>& positions, const std::vector<std::uint32_t>& indices) {
  const std::size_t nt = indices.size() / 3, nv = positions.size() / 3;
  if (nt == 0) return;
  const Positions pos{positions};
  // Weld by exact position: a mesh split along UV or normal seams is still one surface.
  std::vector<std::uint32_t> rep;  // a vertex of each welded position
  const std::vector<std::uint32_t> weld = weld_by_position(positions, nv, rep);
  lo_ = {1e30f, 1e30f, 1e30f};
  hi_ = {-1e30f, -1e30f, -1e30f};
  std::vector<std::array<std::uint32_t, 3>> tri(nt);
  std::vector<unsigned char> degenerate(nt, 0);
  for (std::size_t f = 0; f < nt; ++f) {
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = indices[3 * f + std::size_t(c)];
      if (v >= nv) return;
      tri[f][std::size_t(c)] = weld[v];
      const Vec3 p = pos(v);
      lo_ = {std::min(lo_.x, p.x), std::min(lo_.y, p.y), std::min(lo_.z, p.z)};
      hi_ = {std::max(hi_.x, p.x), std::max(hi_.y, p.y), std::max(hi_.z, p.z)};
    }
    degenerate[f] = tri[f][0] == tri[f][1] || tri[f][1] == tri[f][2] || tri[f][0] == tri[f][2];
  }
  // Edges: at most two faces each.
  std::vector<EdgeUse> edges;
  std::vector<std::array<std::uint32_t, 3>> face_edges(nt);
  if (!collect_edges(tri, degenerate, edges, face_edges)) return;
  // Wind each connected part consistently.
  std::vector<signed char> flip(nt, -1);
  std::vector<std::uint32_t> part(nt, 0);
  std::uint32_t parts = 0;
  if (!wind_parts(degenerate, edges, face_edges, flip, part, parts)) return;
  // Boundary loops, following the boundary edges in the faces' (new) direction.
  std::unordered_map<std::uint32_t, std::uint32_t> next;  // welded vertex -> the next along its boundary
  std::unordered_map<std::uint32_t, std::uint32_t> edge_part;
  if (!follow_boundary(edges, face_edges, tri, flip, part, next, edge_part)) return;
  std::vector<double> volume(parts, 0.0);
  for (std::size_t f = 0; f < nt; ++f) {
    if (degenerate[f]) continue;
    Vec3 p[3] = {pos(rep[tri[f][0]]), pos(rep[tri[f][1]]), pos(rep[tri[f][2]])};
    if (flip[f]) std::swap(p[1], p[2]);
    volume[part[f]] += det(p[0] - lo_, p[1] - lo_, p[2] - lo_);
  }
  // Each boundary loop: the plane of its cap and the slab of the loop's points along it.
  std::vector<Loop> loops;
  std::vector<std::vector<std::uint32_t>> loop_vertices;
  if (!trace_loops(pos, rep, lo_, next, edge_part, volume, loops, loop_vertices)) return;
  loops_ = loops.size();
  // Each part faces outwards: a positive volume (winding reversed otherwise, caps too).
  flipped_.assign(nt, 0);
  for (std::size_t f = 0; f < nt; ++f) flipped_[f] = static_cast<unsigned char>(!degenerate[f] && ((flip[f] != 0) != (volume[part[f]] < 0)));
  two_sided_.assign(nt, 0);
  const float eps = 1e-6f * std::max(1e-12f, length(hi_ - lo_));
  for (Loop& l : loops) {
    if (volume[l.part] < 0) l.n = -l.n;
    l.d_min = 1e30f;
    l.d_max = -1e30f;
  }
  // The slab of each loop: its points' extent along the cap's normal.
  for (std::size_t i = 0; i < loops.size(); ++i) {
    for (const std::uint32_t v : loop_vertices[i]) {
      const float d = dot(pos(rep[v]), loops[i].n);
      loops[i].d_min = std::min(loops[i].d_min, d);
      loops[i].d_max = std::max(loops[i].d_max, d);
    }
  }
  // A face reaching into a loop's slab (beyond its inner plane d_min) is drawn two-sided:
  // a ray could cross the cap before meeting it.
  if (loops.size() > kMaxLoops) return;  // a mesh full of holes: two-sided
  std::vector<std::vector<std::uint32_t>> loops_of(parts);
  for (std::size_t i = 0; i < loops.size(); ++i) loops_of[loops[i].part].push_back(std::uint32_t(i));
  for (std::size_t f = 0; f < nt; ++f) {
    if (degenerate[f]) continue;
    for (const std::uint32_t li : loops_of[part[f]]) {  // only its own part's openings
      const Loop& l = loops[li];
      float d = -1e30f;
      for (int c = 0; c < 3; ++c) d = std::max(d, dot(pos(indices[3 * f + std::size_t(c)]), l.n));
      if (d > l.d_min + eps) two_sided_[f] = 1;
    }
  }
  for (const Loop& l : loops) {
    cap_normal_.push_back(l.n);
    cap_inner_.push_back(l.d_min);
    cap_part_.push_back(l.part);
  }
  // Each part's bounding box.
  part_of_ = std::move(part);
  part_lo_.assign(parts, Vec3{1e30f, 1e30f, 1e30f});
  part_hi_.assign(parts, Vec3{-1e30f, -1e30f, -1e30f});
  for (std::size_t f = 0; f < nt; ++f) {
    if (degenerate[f]) continue;
    Vec3& l = part_lo_[part_of_[f]];
    Vec3& h = part_hi_[part_of_[f]];
    for (int c = 0; c < 3; ++c) {
      const Vec3 q = pos(indices[3 * f + std::size_t(c)]);
      l = {std::min(l.x, q.x), std::min(l.y, q.y), std::min(l.z, q.z)};
      h = {std::max(h.x, q.x), std::max(h.y, q.y), std::max(h.z, q.z)};
    }
  }
  usable_ = true;
}

bool CullSafety::safe_from(std::size_t p, const Vec3& eye, float near_reach) const {
  if (!usable_ || p >= part_lo_.size()) return false;
  const Vec3 &lo = part_lo_[p], &hi = part_hi_[p];
  const bool outside = eye.x < lo.x - near_reach || eye.y < lo.y - near_reach || eye.z < lo.z - near_reach ||
                       eye.x > hi.x + near_reach || eye.y > hi.y + near_reach || eye.z > hi.z + near_reach;
  if (!outside) return false;
  // On the inner side of every loop's slab: along a ray from the eye the distance along the
  // cap's normal is monotone, so a ray that has crossed a cap cannot come back out of the
  // slab to a face beyond its inner plane.
  for (std::size_t c = 0; c < cap_normal_.size(); ++c)
    if (cap_part_[c] == p && !(dot(eye, cap_normal_[c]) + near_reach < cap_inner_[c])) return false;
  return true;
}

bool CullSafety::safe_along(std::size_t p, const Vec3& eye, const Vec3& direction) const {
  if (!usable_ || p >= part_lo_.size()) return false;
  const Vec3 &lo = part_lo_[p], &hi = part_hi_[p];
  for (int i = 0; i < 8; ++i) {
    const Vec3 corner{(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
    if (!(dot(corner - eye, direction) > 0.0f)) return false;
  }
  // Rays that never move inwards along a cap's normal cannot leave its slab for a face
  // beyond its inner plane.
  for (std::size_t c = 0; c < cap_normal_.size(); ++c)
    if (cap_part_[c] == p && !(dot(direction, cap_normal_[c]) >= 0.0f)) return false;
  return true;
}

bool CullSafety::safe_from(const Vec3& eye, float near_reach) const {
  for (std::size_t p = 0; p < part_lo_.size(); ++p)
    if (!safe_from(p, eye, near_reach)) return false;
  return usable_;
}

bool CullSafety::safe_along(const Vec3& eye, const Vec3& direction) const {
  for (std::size_t p = 0; p < part_lo_.size(); ++p)
    if (!safe_along(p, eye, direction)) return false;
  return usable_;
}

}  // namespace chiaro::studio
