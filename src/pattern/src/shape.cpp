#include "chiaro/core/math.h"
#include "chiaro/pattern/shape.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "chiaro/core/error.h"
#include "chiaro/core/hash.h"

namespace chiaro {

namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;

// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations.
// Returns eigenvalues; columns of `vectors` are the eigenvectors.
std::array<double, 3> symmetric_eigen(Mat3 a, Mat3& vectors) {
  vectors = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (std::abs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- A J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = vectors[k][p], vkq = vectors[k][q];
          vectors[k][p] = c * vkp - s * vkq;
          vectors[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  return {a[0][0], a[1][1], a[2][2]};
}

// Rotation taking the mesh's principal axes to (x: middle, y: longest, z: flattest), from
// the covariance of its surface (every point of every triangle, weighted by area). Not of
// the triangles' centroids: those of a flat quad's two triangles lie on a line, which leaves
// two zero eigenvalues, and the tie could pick an in-plane axis as the "flattest" (the card
// then faced the light edge-on). The surface of a flat card has exactly one zero eigenvalue,
// its normal.
Mat3 principal_frame(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  // Relative to the first vertex, so that far-off coordinates keep their precision.
  const Vec3& o = mesh.vertices[mesh.triangles.front()[0]];
  auto rel = [&](const Vec3& v) {
    return std::array<double, 3>{double(v[0]) - o[0], double(v[1]) - o[1], double(v[2]) - o[2]};
  };
  double total = 0.0;
  std::array<double, 3> first{0, 0, 0};  // area-weighted sum of points
  Mat3 second{};                         // area-weighted sum of p p^T
  for (const auto& t : mesh.triangles) {
    const auto a = rel(mesh.vertices[t[0]]), b = rel(mesh.vertices[t[1]]), c = rel(mesh.vertices[t[2]]);
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2], cz = u[0] * v[1] - u[1] * v[0];
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    if (!(area > 0.0)) continue;
    total += area;
    // Over a triangle (uniform density): E[p] = (a + b + c) / 3 and
    // E[p p^T] = (a a^T + b b^T + c c^T + s s^T) / 12 with s = a + b + c.
    for (int r = 0; r < 3; ++r) {
      const double sr = a[r] + b[r] + c[r];
      first[r] += area * sr / 3.0;
      for (int k = 0; k < 3; ++k) {
        const double sk = a[k] + b[k] + c[k];
        second[r][k] += area * (a[r] * a[k] + b[r] * b[k] + c[r] * c[k] + sr * sk) / 12.0;
      }
    }
  }
  Mat3 cov{};
  if (total > 0.0) {
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) cov[r][k] = second[r][k] / total - (first[r] / total) * (first[k] / total);
  }
  Mat3 vec;
  const auto val = symmetric_eigen(cov, vec);
  std::array<int, 3> order{0, 1, 2};  // ascending eigenvalue: flattest first
  std::sort(order.begin(), order.end(), [&](int i, int j) { return val[i] < val[j]; });
  const int z = order[0], x = order[1], y = order[2];
  Mat3 rot;  // rows are the new axes
  for (int k = 0; k < 3; ++k) {
    rot[0][k] = vec[k][x];
    rot[1][k] = vec[k][y];
    rot[2][k] = vec[k][z];
  }
  // Keep a right-handed frame.
  const double det = rot[0][0] * (rot[1][1] * rot[2][2] - rot[1][2] * rot[2][1]) -
                     rot[0][1] * (rot[1][0] * rot[2][2] - rot[1][2] * rot[2][0]) +
                     rot[0][2] * (rot[1][0] * rot[2][1] - rot[1][1] * rot[2][0]);
  if (det < 0) for (double& e : rot[2]) e = -e;
  return rot;
}

}  // namespace

ElementalShape make_shape(const TriangleMesh& mesh, std::string source, bool orient_auto) {
  ElementalShape shape;
  shape.source = std::move(source);
  shape.triangles = mesh.triangles;
  std::vector<std::array<double, 3>> p(mesh.vertices.size());
  Mat3 rot{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  if (orient_auto) rot = principal_frame(mesh);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int r = 0; r < 3; ++r) {
      p[i][r] = rot[r][0] * mesh.vertices[i][0] + rot[r][1] * mesh.vertices[i][1] + rot[r][2] * mesh.vertices[i][2];
    }
  }
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& v : p) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  }
  const double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  double projected_area = 0.0;  // as seen from the light
  for (const auto& t : shape.triangles) {
    const auto &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    projected_area += std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
  }
  if (!(extent > 0.0) || !std::isfinite(extent) || !(projected_area > 1e-12 * extent * extent)) {
    throw Error("shape '" + shape.source + "' has no extent across the light (it is seen edge-on)");
  }
  shape.vertices.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int k = 0; k < 3; ++k) shape.vertices[i][k] = float((p[i][k] - 0.5 * (lo[k] + hi[k])) / extent);
  }
  return shape;
}

ElementalShape load_shape(const std::string& path, bool orient_auto) {
  ElementalShape shape = make_shape(load_mesh(path), path, orient_auto);
  shape.hash = file_hash(path);
  return shape;
}

TriangleMesh builtin_leaf_mesh() {
  // A leaf along y in [-0.5, 0.5]: pointed at both ends, widest a little below the middle,
  // its blade folded along the midrib and curved along its length, the tip bent aside.
  TriangleMesh m;
  constexpr int kRows = 9;  // interior rows; plus the base and tip points
  auto point = [](double t, double s) -> Vec3 {
    const double half_width = 0.21 * std::pow(std::sin(kPi * t), 0.9) * (1.15 - 0.3 * t);
    const double x = s * half_width + 0.06 * t * t;
    const double y = t - 0.5;
    const double z = 0.12 * (t - 0.5) * (t - 0.5) + 0.35 * std::abs(s) * half_width;
    return {float(x), float(y), float(z)};
  };
  m.vertices.push_back(point(0.0, 0.0));  // 0: base
  for (int r = 1; r <= kRows; ++r) {
    const double t = double(r) / (kRows + 1);
    for (int s = -1; s <= 1; ++s) m.vertices.push_back(point(t, s));
  }
  m.vertices.push_back(point(1.0, 0.0));  // tip
  const auto tip = std::uint32_t(m.vertices.size() - 1);
  auto id = [](int row, int s) { return std::uint32_t(1 + 3 * (row - 1) + (s + 1)); };
  m.triangles.push_back({0, id(1, 0), id(1, -1)});
  m.triangles.push_back({0, id(1, 1), id(1, 0)});
  for (int r = 1; r < kRows; ++r) {
    for (int s = -1; s < 1; ++s) {
      m.triangles.push_back({id(r, s), id(r, s + 1), id(r + 1, s + 1)});
      m.triangles.push_back({id(r, s), id(r + 1, s + 1), id(r + 1, s)});
    }
  }
  m.triangles.push_back({id(kRows, -1), id(kRows, 0), tip});
  m.triangles.push_back({id(kRows, 0), id(kRows, 1), tip});
  return m;
}

ElementalShape builtin_leaf() { return make_shape(builtin_leaf_mesh(), kBuiltinLeaf, false); }

ElementalShape shape_from_source(const std::string& source, bool orient_auto) {
  if (source == kBuiltinLeaf) return builtin_leaf();
  if (source.rfind("builtin:", 0) == 0) throw Error("unknown built-in shape '" + source + "' (known: builtin:leaf)");
  return load_shape(source, orient_auto);
}

}  // namespace chiaro
