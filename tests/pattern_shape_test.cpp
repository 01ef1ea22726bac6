// Automatic orientation of elemental shapes: flat leaf cards.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/mesh.h"
#include "chiaro/pattern/shape.h"
#include "helpers.h"
#include "hostile_inputs.h"

using namespace chiaro;

namespace {

// Area as seen from the light (the shape's x-y projection) and the true surface area, in
// shape space.
std::pair<double, double> projected_and_true_area(const ElementalShape& s) {
  double projected = 0.0, surface = 0.0;
  for (const auto& t : s.triangles) {
    const Vec3 &a = s.vertices[t[0]], &b = s.vertices[t[1]], &c = s.vertices[t[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2], cz = u[0] * v[1] - u[1] * v[0];
    projected += 0.5 * std::abs(cz);
    surface += 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
  }
  return {projected, surface};
}

double z_extent(const ElementalShape& s) {
  float lo = 1e9f, hi = -1e9f;
  for (const Vec3& v : s.vertices) {
    lo = std::min(lo, v[2]);
    hi = std::max(hi, v[2]);
  }
  return double(hi) - lo;
}

// A leaf outline: pointed at both ends, 0.4 wide and 1 long, 16 points.
std::vector<std::pair<double, double>> leaf_outline() {
  std::vector<std::pair<double, double>> pts;
  for (int i = 0; i < 8; ++i) {
    const double t = double(i) / 8.0;
    pts.push_back({0.2 * std::sin(3.141592653589793 * t), t});
  }
  for (int i = 8; i > 0; --i) {
    const double t = double(i) / 8.0;
    pts.push_back({-0.2 * std::sin(3.141592653589793 * t), t});
  }
  return pts;
}

}  // namespace

TEST(ShapeOrientation, FlatCardsFaceTheLightInEveryPlane) {
  // Old code: the covariance of the triangles' centroids; a quad's two centroids lie on a
  // line, the two zero eigenvalues tied, and a card could come out edge-on ("seen edge-on").
  test::TempDir dir;
  const std::vector<std::pair<double, double>> rect{{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  const std::vector<std::pair<double, double>> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (char plane : {'z', 'y', 'x'}) {
    for (const auto* outline : {&rect, &square}) {
      SCOPED_TRACE(std::string("plane ") + plane + (outline == &rect ? " rect" : " square"));
      const std::string path = dir.file(std::string("card_") + plane + ".obj");
      test::write_file(path, test::planar_obj(*outline, plane));
      ElementalShape s;
      ASSERT_NO_THROW(s = load_shape(path, true));
      const auto [projected, surface] = projected_and_true_area(s);
      // Normalised so the longest side is 1: the rectangle is 1 x 0.5, the square 1 x 1.
      EXPECT_NEAR(projected, outline == &rect ? 0.5 : 1.0, 1e-5);
      EXPECT_NEAR(projected, surface, 1e-5);  // all of it faces the light
      EXPECT_LT(z_extent(s), 1e-5);
    }
  }
}

TEST(ShapeOrientation, TiltedFlatLeafFacesTheLight) {
  // A flat leaf polygon in a tilted plane, its long axis along a diagonal.
  TriangleMesh m;
  const auto outline = leaf_outline();
  const double ex[3] = {0.6, 0.8, 0.0}, ey[3] = {-0.48, 0.36, 0.8};  // orthonormal
  for (const auto& [u, v] : outline) {
    m.vertices.push_back({float(3 + u * ex[0] + v * ey[0]), float(-1 + u * ex[1] + v * ey[1]),
                          float(2 + u * ex[2] + v * ey[2])});
  }
  for (std::uint32_t i = 1; i + 1 < m.vertices.size(); ++i) m.triangles.push_back({0, i, i + 1});
  const ElementalShape s = make_shape(m, "leaf card", true);
  const auto [projected, surface] = projected_and_true_area(s);
  EXPECT_NEAR(projected / surface, 1.0, 1e-4);
  EXPECT_LT(z_extent(s), 1e-4);
  // The leaf points up: its length (1) along y.
  float lo = 1e9f, hi = -1e9f;
  for (const Vec3& v : s.vertices) {
    lo = std::min(lo, v[1]);
    hi = std::max(hi, v[1]);
  }
  EXPECT_NEAR(hi - lo, 1.0, 1e-4);
  // Without auto orientation a card seen edge-on is still refused.
  TriangleMesh edge = m;
  for (Vec3& v : edge.vertices) v = {0.0f, v[1], v[2]};
  EXPECT_THROW(make_shape(edge, "edge", false), Error);
}
