#include "chiaro/material/mesh_colors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "chiaro/core/error.h"
#include "chiaro/core/hash.h"

namespace chiaro {

namespace {

constexpr std::uint32_t kMaxResolution = 32768;

using Vec3d = std::array<double, 3>;

Vec3d to_d(const Vec3& v) { return {v[0], v[1], v[2]}; }
Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double length(const Vec3d& a) { return std::sqrt(dot(a, a)); }
Vec3d normalised(const Vec3d& a) {
  const double l = length(a);
  return l > 0.0 ? Vec3d{a[0] / l, a[1] / l, a[2] / l} : Vec3d{0, 0, 0};
}
Vec3 to_f(const Vec3d& v) { return {float(v[0]), float(v[1]), float(v[2])}; }

bool is_power_of_two(std::uint32_t r) { return r != 0 && (r & (r - 1)) == 0; }

std::uint64_t interior_count(std::uint64_t r) { return r >= 3 ? (r - 1) * (r - 2) / 2 : 0; }

struct PosKey {
  std::uint32_t b[3];
  bool operator==(const PosKey& o) const { return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2]; }
};
struct PosKeyHash {
  std::size_t operator()(const PosKey& k) const {
    std::uint64_t h = k.b[0];
    h = h * 0x9E3779B97F4A7C15ULL ^ k.b[1];
    h = h * 0x9E3779B97F4A7C15ULL ^ k.b[2];
    return std::size_t(h ^ (h >> 29));
  }
};

PosKey key_of(const Vec3& p) {
  PosKey k{};
  for (int a = 0; a < 3; ++a) {
    const float v = p[a] == 0.0f ? 0.0f : p[a];  // -0 welds with +0
    std::memcpy(&k.b[a], &v, 4);
  }
  return k;
}

/// Welds the vertices `mesh`'s triangles use by exact position (-0 with +0), in order of
/// first use by the vertex array: `weld` maps each vertex to its welded id (unused: max);
/// returns the welded positions, taken from `geometry`.
std::vector<Vec3> weld_by_position(const TriangleMesh& mesh, const TriangleMesh& geometry,
                                   std::vector<std::uint32_t>& weld) {
  const std::size_t nv = mesh.vertices.size();
  std::vector<char> used(nv, 0);
  for (const auto& t : mesh.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  weld.assign(nv, std::numeric_limits<std::uint32_t>::max());
  std::vector<Vec3> welded_pos;
  {
    std::unordered_map<PosKey, std::uint32_t, PosKeyHash> map;
    map.reserve(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      if (!used[v]) continue;
      const auto [it, inserted] = map.try_emplace(key_of(mesh.vertices[v]), std::uint32_t(welded_pos.size()));
      if (inserted) welded_pos.push_back(geometry.vertices[v]);
      weld[v] = it->second;
    }
  }
  return welded_pos;
}

/// The welded mesh's normals: per face (unit), per vertex angle-weighted (smooth) and
/// unweighted (flat), both unit; and the largest sample spacing of a face.
struct WeldedNormals {
  std::vector<Vec3d> face_n, vert_n, vert_flat;
  double max_face_spacing = 0.0;
};

WeldedNormals welded_normals(const std::vector<std::array<std::uint32_t, 3>>& face_vert,
                             const std::vector<Vec3>& welded_pos, const std::vector<std::uint32_t>& res,
                             std::size_t vertex_count) {
  const std::size_t nf = face_vert.size();
  WeldedNormals out;
  std::vector<Vec3d>& face_n = out.face_n;
  std::vector<Vec3d>& vert_n = out.vert_n;
  std::vector<Vec3d>& vert_flat = out.vert_flat;
  face_n.resize(nf);
  vert_n.assign(vertex_count, Vec3d{0, 0, 0});
  vert_flat.assign(vertex_count, Vec3d{0, 0, 0});
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& fv = face_vert[f];
    const Vec3d p[3] = {to_d(welded_pos[fv[0]]), to_d(welded_pos[fv[1]]), to_d(welded_pos[fv[2]])};
    face_n[f] = normalised(cross(sub(p[1], p[0]), sub(p[2], p[0])));
    double longest = 0.0;
    for (int c = 0; c < 3; ++c) {
      const Vec3d e1 = sub(p[(c + 1) % 3], p[c]), e2 = sub(p[(c + 2) % 3], p[c]);
      longest = std::max(longest, length(e1));
      const double l1 = length(e1), l2 = length(e2);
      const double angle = (l1 > 0 && l2 > 0) ? std::acos(std::clamp(dot(e1, e2) / (l1 * l2), -1.0, 1.0)) : 0.0;
      for (int a = 0; a < 3; ++a) {
        vert_n[fv[c]][a] += angle * face_n[f][a];
        vert_flat[fv[c]][a] += face_n[f][a];
      }
    }
    out.max_face_spacing = std::max(out.max_face_spacing, longest / double(res[f]));
  }
  for (std::size_t v = 0; v < vertex_count; ++v) {
    vert_n[v] = normalised(vert_n[v]);
    vert_flat[v] = normalised(vert_flat[v]);
  }
  return out;
}

/// The welded mesh's area.
double surface_area(const std::vector<std::array<std::uint32_t, 3>>& face_vert, const std::vector<Vec3>& welded_pos) {
  double area = 0.0;
  for (std::size_t f = 0; f < face_vert.size(); ++f) {
    const auto& fv = face_vert[f];
    area += 0.5 * length(cross(sub(to_d(welded_pos[fv[1]]), to_d(welded_pos[fv[0]])),
                               sub(to_d(welded_pos[fv[2]]), to_d(welded_pos[fv[0]]))));
  }
  return area;
}

}  // namespace

std::string MeshFingerprint::str() const {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return std::to_string(vertices) + " vertices, " + std::to_string(triangles) + " triangles, fnv1a64:" + buf;
}

MeshFingerprint mesh_fingerprint(const TriangleMesh& mesh) {
  static_assert(sizeof(Vec3) == 12 && sizeof(std::array<std::uint32_t, 3>) == 12);
  MeshFingerprint fp;
  fp.vertices = mesh.vertices.size();
  fp.triangles = mesh.triangles.size();
  std::uint64_t h = fnv1a64(std::string_view(reinterpret_cast<const char*>(mesh.vertices.data()),
                                             mesh.vertices.size() * sizeof(Vec3)));
  h = fnv1a64(std::string_view(reinterpret_cast<const char*>(mesh.triangles.data()),
                               mesh.triangles.size() * sizeof(mesh.triangles[0])),
              h);
  fp.hash = h;
  return fp;
}

std::uint32_t MeshColors::resolution_for(double longest_edge, double h) {
  std::uint32_t r = 1;
  while (r < kMaxResolution && longest_edge / double(r) > h) r *= 2;
  return r;
}

MeshColors MeshColors::from_spacing(const TriangleMesh& mesh, float max_spacing, const MeshColorsOptions& options) {
  std::vector<std::uint32_t> res = spacing_resolutions(mesh, max_spacing);
  MeshColors mc;
  mc.build(mesh, std::move(res), options, "sample spacing " + to_text(max_spacing));
  return mc;
}

std::vector<std::uint32_t> MeshColors::spacing_resolutions(const TriangleMesh& mesh, float max_spacing) {
  if (!(max_spacing > 0.0f) || !std::isfinite(max_spacing)) {
    throw Error("mesh colors: the sample spacing must be a positive number, got " + to_text(max_spacing));
  }
  if (mesh.triangles.empty()) throw Error("mesh colors: the mesh has no triangles");
  std::vector<std::uint32_t> res(mesh.triangles.size());
  const std::size_t nv = mesh.vertices.size();
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv) {
      throw Error("mesh colors: triangle " + std::to_string(f) + " has a vertex index out of range");
    }
    const Vec3d a = to_d(mesh.vertices[t[0]]), b = to_d(mesh.vertices[t[1]]), c = to_d(mesh.vertices[t[2]]);
    const double longest = std::max({length(sub(b, a)), length(sub(c, b)), length(sub(a, c))});
    res[f] = resolution_for(longest, double(max_spacing));
    if (longest / double(res[f]) > double(max_spacing)) {
      throw Error("mesh colors: sample spacing " + to_text(max_spacing) + " is too fine for triangle " +
                  std::to_string(f) + " (longest edge " + to_text(longest) + ", at most " +
                  std::to_string(kMaxResolution) + " samples along an edge)");
    }
  }
  return res;
}

MeshColors MeshColors::from_resolutions(const TriangleMesh& mesh, const std::vector<std::uint32_t>& resolutions,
                                        const MeshColorsOptions& options) {
  MeshColors mc = from_resolutions_checked(mesh, resolutions);
  mc.build(mesh, resolutions, options, "these face resolutions");
  return mc;
}

MeshColors MeshColors::from_resolutions_checked(const TriangleMesh& mesh, const std::vector<std::uint32_t>& resolutions) {
  if (mesh.triangles.empty()) throw Error("mesh colors: the mesh has no triangles");
  if (resolutions.size() != mesh.triangles.size()) {
    throw Error("mesh colors: " + std::to_string(resolutions.size()) + " face resolutions for a mesh of " +
                std::to_string(mesh.triangles.size()) + " triangles");
  }
  for (std::size_t f = 0; f < resolutions.size(); ++f) {
    if (!is_power_of_two(resolutions[f]) || resolutions[f] > kMaxResolution) {
      throw Error("mesh colors: face " + std::to_string(f) + " has resolution " + std::to_string(resolutions[f]) +
                  " (must be a power of two in [1, " + std::to_string(kMaxResolution) + "])");
    }
  }
  return MeshColors();
}

MeshColors MeshColors::from_resolutions_placed(const TriangleMesh& object_mesh, const TriangleMesh& placed_mesh,
                                               const std::vector<std::uint32_t>& resolutions,
                                               const MeshColorsOptions& options) {
  if (placed_mesh.vertices.size() != object_mesh.vertices.size() || placed_mesh.triangles != object_mesh.triangles) {
    throw Error("mesh colors: the placed mesh is not the object's mesh (different counts or triangles)");
  }
  if (&placed_mesh == &object_mesh) return from_resolutions(object_mesh, resolutions, options);
  MeshColors mc = from_resolutions_checked(object_mesh, resolutions);
  mc.build(object_mesh, resolutions, options, "these face resolutions", &placed_mesh);
  return mc;
}

void MeshColors::build(const TriangleMesh& mesh, std::vector<std::uint32_t> res, const MeshColorsOptions& options,
                       const std::string& cause, const TriangleMesh* placed) {
  const std::size_t nf = mesh.triangles.size();
  const std::size_t nv = mesh.vertices.size();
  const TriangleMesh& geometry = placed ? *placed : mesh;  // welding by `mesh`, positions from `geometry`
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.triangles[f];
    if (t[0] >= nv || t[1] >= nv || t[2] >= nv) {
      throw Error("mesh colors: triangle " + std::to_string(f) + " has a vertex index out of range");
    }
  }
  fingerprint_ = mesh_fingerprint(mesh);

  // Weld referenced vertices by exact position, in order of first use by the vertex array.
  std::vector<std::uint32_t> weld;
  const std::vector<Vec3> welded_pos = weld_by_position(mesh, geometry, weld);
  vertex_count_ = welded_pos.size();

  // Edges, in order of first appearance; each edge's resolution is the smallest R_f.
  face_vert_.resize(nf);
  face_edge_.resize(nf);
  face_flip_.assign(nf, 0);
  edge_vert_.clear();
  edge_res_.clear();
  {
    std::unordered_map<std::uint64_t, std::uint32_t> map;
    map.reserve(nf * 2);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto& t = mesh.triangles[f];
      face_vert_[f] = {weld[t[0]], weld[t[1]], weld[t[2]]};
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = face_vert_[f][e], b = face_vert_[f][(e + 1) % 3];
        const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
        const std::uint64_t key = (std::uint64_t(lo) << 32) | hi;
        const auto [it, inserted] = map.try_emplace(key, std::uint32_t(edge_vert_.size()));
        if (inserted) {
          edge_vert_.push_back({lo, hi});
          edge_res_.push_back(res[f]);
        } else {
          edge_res_[it->second] = std::min(edge_res_[it->second], res[f]);
        }
        face_edge_[f][e] = it->second;
        if (a > b) face_flip_[f] |= std::uint8_t(1u << e);
      }
    }
  }

  // Count before allocating.
  std::uint64_t total = vertex_count_;
  for (std::uint32_t r : edge_res_) total += r - 1;
  for (std::uint32_t r : res) total += interior_count(r);
  const std::uint64_t cap = std::min<std::uint64_t>(options.max_samples, std::numeric_limits<std::uint32_t>::max() - 1);
  if (total > cap) {
    throw Error("mesh colors: " + cause + " gives " + std::to_string(total) + " samples on this mesh (at most " +
                std::to_string(cap) + "); use a larger spacing");
  }

  edge_offset_.resize(edge_res_.size());
  std::uint64_t next = vertex_count_;
  for (std::size_t e = 0; e < edge_res_.size(); ++e) {
    edge_offset_[e] = std::uint32_t(next);
    next += edge_res_[e] - 1;
  }
  interior_offset_.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    interior_offset_[f] = std::uint32_t(next);
    next += interior_count(res[f]);
  }
  CHIARO_CHECK_OP(next, ==, total);
  res_ = std::move(res);

  // Face normals (unit, double), vertex normals (angle-weighted), spacing.
  const WeldedNormals sn = welded_normals(face_vert_, welded_pos, res_, vertex_count_);
  const std::vector<Vec3d>& face_n = sn.face_n;
  const std::vector<Vec3d>& vert_n = sn.vert_n;
  const std::vector<Vec3d>& vert_flat = sn.vert_flat;
  max_face_spacing_ = sn.max_face_spacing;
  const bool smooth = options.normals == SampleNormals::Smooth;

  positions_.assign(total, Vec3{0, 0, 0});
  normals_.assign(total, Vec3{0, 0, 0});
  values_.assign(total, 0.0f);
  for (std::size_t v = 0; v < vertex_count_; ++v) {
    positions_[v] = welded_pos[v];
    normals_[v] = to_f(smooth ? vert_n[v] : vert_flat[v]);
  }
  std::vector<Vec3d> edge_flat(smooth ? 0 : edge_res_.size(), Vec3d{0, 0, 0});
  if (!smooth) {
    for (std::size_t f = 0; f < nf; ++f) {
      for (int e = 0; e < 3; ++e) {
        for (int a = 0; a < 3; ++a) edge_flat[face_edge_[f][e]][a] += face_n[f][a];
      }
    }
  }
  for (std::size_t e = 0; e < edge_res_.size(); ++e) {
    const std::uint32_t r = edge_res_[e];
    const Vec3d p0 = to_d(welded_pos[edge_vert_[e][0]]), p1 = to_d(welded_pos[edge_vert_[e][1]]);
    const Vec3d n0 = vert_n[edge_vert_[e][0]], n1 = vert_n[edge_vert_[e][1]];
    const Vec3d nf_e = smooth ? Vec3d{0, 0, 0} : normalised(edge_flat[e]);
    for (std::uint32_t m = 1; m < r; ++m) {
      const double t = double(m) / double(r);
      Vec3d p, n;
      for (int a = 0; a < 3; ++a) {
        p[a] = (1.0 - t) * p0[a] + t * p1[a];
        n[a] = (1.0 - t) * n0[a] + t * n1[a];
      }
      positions_[edge_offset_[e] + m - 1] = to_f(p);
      normals_[edge_offset_[e] + m - 1] = to_f(smooth ? normalised(n) : nf_e);
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t r = res_[f];
    if (r < 3) continue;
    const auto& fv = face_vert_[f];
    const Vec3d p[3] = {to_d(welded_pos[fv[0]]), to_d(welded_pos[fv[1]]), to_d(welded_pos[fv[2]])};
    std::size_t s = interior_offset_[f];
    for (std::uint32_t k = 1; k + 1 < r; ++k) {
      for (std::uint32_t j = 1; j + k < r; ++j, ++s) {
        const double b1 = double(j) / r, b2 = double(k) / r, b0 = double(r - j - k) / r;
        Vec3d q, n;
        for (int a = 0; a < 3; ++a) {
          q[a] = b0 * p[0][a] + b1 * p[1][a] + b2 * p[2][a];
          n[a] = b0 * vert_n[fv[0]][a] + b1 * vert_n[fv[1]][a] + b2 * vert_n[fv[2]][a];
        }
        positions_[s] = to_f(q);
        normals_[s] = to_f(smooth ? normalised(n) : face_n[f]);
      }
    }
  }

  const double area = surface_area(face_vert_, welded_pos);
  index_ = SampleIndex(positions_, SampleIndex::suggest_cell_size(area, positions_.size()));
}

void MeshColors::set_values(std::vector<float> v) {
  if (v.size() != values_.size()) {
    throw Error("mesh colors: " + std::to_string(v.size()) + " values for " + std::to_string(values_.size()) +
                " samples");
  }
  values_ = std::move(v);
}

float MeshColors::knot_value(std::uint32_t e, std::uint32_t m) const {
  if (m == 0) return values_[edge_vert_[e][0]];
  if (m >= edge_res_[e]) return values_[edge_vert_[e][1]];
  return values_[edge_offset_[e] + m - 1];
}

float MeshColors::edge_value(std::uint32_t e, double t, bool nearest) const {
  const std::uint32_t r = edge_res_[e];
  const double q = std::clamp(t, 0.0, 1.0) * double(r);
  if (nearest) return knot_value(e, std::uint32_t(std::min(std::floor(q + 0.5), double(r))));
  const double fl = std::min(std::floor(q), double(r - 1));
  const auto m = std::uint32_t(fl);
  const double w = q - fl;
  return float((1.0 - w) * double(knot_value(e, m)) + w * double(knot_value(e, m + 1)));
}

std::int64_t MeshColors::lattice_sample(std::size_t f, std::uint32_t j, std::uint32_t k) const {
  const std::uint32_t r = res_[f];
  CHIARO_CHECK_OP(j + k, <=, r);
  const std::uint32_t i = r - j - k;
  if (i == r) return face_vert_[f][0];
  if (j == r) return face_vert_[f][1];
  if (k == r) return face_vert_[f][2];
  int local = -1;
  std::uint32_t pos = 0;  // lattice position along the local edge, from its first corner
  if (k == 0) {
    local = 0;
    pos = j;
  } else if (i == 0) {
    local = 1;
    pos = k;
  } else if (j == 0) {
    local = 2;
    pos = i;
  }
  if (local < 0) {
    return std::int64_t(interior_offset_[f]) + std::int64_t((k - 1) * (r - 1) - (k - 1) * k / 2 + (j - 1));
  }
  const std::uint32_t e = face_edge_[f][local];
  if (face_flip_[f] & (1u << local)) pos = r - pos;
  const std::uint32_t step = r / edge_res_[e];
  if (pos % step != 0) return -1;
  const std::uint32_t m = pos / step;
  if (m == 0) return edge_vert_[e][0];
  if (m == edge_res_[e]) return edge_vert_[e][1];
  return std::int64_t(edge_offset_[e]) + m - 1;
}

float MeshColors::grid_value(std::size_t f, std::uint32_t j, std::uint32_t k) const {
  const std::int64_t s = lattice_sample(f, j, k);
  if (s >= 0) return values_[std::size_t(s)];
  // On an edge between the edge's knots: g_e at the lattice point.
  const std::uint32_t r = res_[f], i = r - j - k;
  const int local = k == 0 ? 0 : (i == 0 ? 1 : 2);
  std::uint32_t pos = local == 0 ? j : (local == 1 ? k : i);
  const std::uint32_t e = face_edge_[f][local];
  if (face_flip_[f] & (1u << local)) pos = r - pos;
  const std::uint32_t step = r / edge_res_[e];
  const std::uint32_t m = pos / step;
  const double w = double(pos % step) / double(step);
  return float((1.0 - w) * double(knot_value(e, m)) + w * double(knot_value(e, m + 1)));
}

float MeshColors::lookup(std::size_t f, const Vec3& b_in, SampleFilter filter) const {
  CHIARO_CHECK_OP(f, <, res_.size());
  double b[3];
  for (int a = 0; a < 3; ++a) b[a] = (b_in[a] > 0.0f) ? double(b_in[a]) : 0.0;  // NaN → 0
  const double sum = b[0] + b[1] + b[2];
  if (!(sum > 0.0) || !std::isfinite(sum)) {
    b[0] = b[1] = b[2] = 1.0 / 3.0;
  } else {
    for (double& v : b) v /= sum;
  }
  const bool nearest = filter == SampleFilter::Nearest;
  // Exactly on a vertex or an edge: the shared samples, independent of the face.
  const int zeros = (b[0] == 0.0) + (b[1] == 0.0) + (b[2] == 0.0);
  if (zeros == 2) return values_[face_vert_[f][b[0] > 0.0 ? 0 : (b[1] > 0.0 ? 1 : 2)]];
  if (zeros == 1) {
    const int local = b[2] == 0.0 ? 0 : (b[0] == 0.0 ? 1 : 2);
    const std::uint32_t e = face_edge_[f][local];
    // Weights of the edge's lo and hi vertices, taken from the input floats.
    const float wa = b_in[local], wb = b_in[(local + 1) % 3];
    const bool flip = (face_flip_[f] >> local) & 1u;
    const double wlo = flip ? wb : wa, whi = flip ? wa : wb;
    return edge_value(e, whi / (wlo + whi), nearest);
  }

  const std::uint32_t r = res_[f];
  const double x = b[1] * r, y = b[2] * r;
  std::uint32_t j0 = std::uint32_t(std::min(std::floor(x), double(r - 1)));
  std::uint32_t k0 = std::uint32_t(std::min(std::floor(y), double(r - 1)));
  if (j0 + k0 > r - 1) k0 = r - 1 - j0;
  const double fx = x - j0, fy = y - k0;
  std::uint32_t cj[3], ck[3];
  double w[3];
  if (fx + fy <= 1.0 || j0 + k0 == r - 1) {  // lower cell (j0,k0), (j0+1,k0), (j0,k0+1)
    cj[0] = j0, ck[0] = k0, w[0] = 1.0 - fx - fy;
    cj[1] = j0 + 1, ck[1] = k0, w[1] = fx;
    cj[2] = j0, ck[2] = k0 + 1, w[2] = fy;
  } else {  // upper cell (j0+1,k0+1), (j0+1,k0), (j0,k0+1)
    cj[0] = j0 + 1, ck[0] = k0 + 1, w[0] = fx + fy - 1.0;
    cj[1] = j0 + 1, ck[1] = k0, w[1] = 1.0 - fy;
    cj[2] = j0, ck[2] = k0 + 1, w[2] = 1.0 - fx;
  }
  double wsum = 0.0;
  for (double& v : w) {
    v = std::max(v, 0.0);
    wsum += v;
  }
  if (nearest) {
    const int best = (w[0] >= w[1] && w[0] >= w[2]) ? 0 : (w[1] >= w[2] ? 1 : 2);
    return grid_value(f, cj[best], ck[best]);
  }
  double v = 0.0;
  for (int c = 0; c < 3; ++c) {
    if (w[c] > 0.0) v += w[c] * double(grid_value(f, cj[c], ck[c]));
  }
  return float(v / wsum);
}

}  // namespace chiaro
