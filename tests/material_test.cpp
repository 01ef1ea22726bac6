// Tests of the interpolative material library: shading curve, colour formula,
// mesh colors, brushes, brightness initialisation, the .cbrt file and the HSV step.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <set>

#include "chiaro/core/error.h"
#include "chiaro/core/hash.h"
#include "chiaro/core/rng.h"
#include "chiaro/material/brightness.h"
#include "chiaro/material/brightness_file.h"
#include "chiaro/material/brush.h"
#include "chiaro/material/hsv.h"
#include "chiaro/material/interpolative.h"
#include "chiaro/material/mesh_colors.h"
#include "chiaro/material/shading_curve.h"
#include "helpers.h"

using namespace chiaro;

namespace {

// Runs fn, expects chiaro::Error whose message contains every one of `parts`.
template <class F>
void expect_error(F&& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "no chiaro::Error thrown (expected one mentioning '" << *parts.begin() << "')";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

// A plane of n x n quads on [0, size]², z = 0, counter-clockwise (normal +z). With
// `graded`, the columns widen quadratically so that neighbouring faces get different
// resolutions; `jitter` moves interior vertices out of the plane.
TriangleMesh grid_mesh(int n, float size, bool graded, float jitter = 0.0f, std::uint64_t seed = 1) {
  TriangleMesh m;
  Rng rng(seed);
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) {
      const double u = double(x) / n;
      const double px = graded ? u * u * size : u * size;
      float z = 0.0f;
      if (jitter > 0 && x > 0 && y > 0 && x < n && y < n) z = float(rng.uniform(-jitter, jitter));
      m.vertices.push_back({float(px), float(double(y) / n * size), z});
    }
  }
  auto id = [&](int x, int y) { return std::uint32_t(y * (n + 1) + x); };
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      m.triangles.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1)});
      m.triangles.push_back({id(x, y), id(x + 1, y + 1), id(x, y + 1)});
    }
  }
  return m;
}

void fill_random(MeshColors& mc, std::uint64_t seed) {
  Rng rng(seed);
  for (float& v : mc.values()) v = float(rng.uniform());
}

// Faces around each edge: edge id -> (face, local edge).
std::map<std::uint32_t, std::vector<std::pair<std::size_t, int>>> edge_faces(const MeshColors& mc) {
  std::map<std::uint32_t, std::vector<std::pair<std::size_t, int>>> out;
  for (std::size_t f = 0; f < mc.face_count(); ++f) {
    for (int e = 0; e < 3; ++e) out[mc.face_edge(f, e)].push_back({f, e});
  }
  return out;
}

// Barycentrics on `face` of the point (1 − t)·P + t·Q of the edge between welded vertices
// P and Q (two of the face's corners).
Vec3 edge_bary(const MeshColors& mc, std::size_t face, std::uint32_t p, std::uint32_t q, float t) {
  Vec3 b{0, 0, 0};
  const float one_minus = 1.0f - t;
  for (int c = 0; c < 3; ++c) {
    if (mc.face_vertex(face, c) == p) b[c] = one_minus;
    if (mc.face_vertex(face, c) == q) b[c] = t;
  }
  return b;
}

// For every edge with two or more faces: lookups from each face at points along it are
// bit-identical. Returns the number of edges whose faces' resolutions differ.
int check_shared_edges(const MeshColors& mc, std::size_t max_edges = std::numeric_limits<std::size_t>::max()) {
  const float ts[] = {0.0f, 0.1f, 0.25f, 1.0f / 3.0f, 0.5f, 0.77f, 0.9f, 1.0f};
  int mixed = 0;
  std::size_t checked = 0;
  for (const auto& [edge, faces] : edge_faces(mc)) {
    if (faces.size() < 2) continue;
    if (++checked > max_edges) break;
    const auto [f0, e0] = faces[0];
    const std::uint32_t p = mc.face_vertex(f0, e0), q = mc.face_vertex(f0, (e0 + 1) % 3);
    bool differ = false;
    for (std::size_t k = 1; k < faces.size(); ++k) {
      const std::size_t f1 = faces[k].first;
      differ = differ || mc.face_resolution(f1) != mc.face_resolution(f0);
      for (float t : ts) {
        for (SampleFilter filter : {SampleFilter::Linear, SampleFilter::Nearest}) {
          const float a = mc.lookup(f0, edge_bary(mc, f0, p, q, t), filter);
          const float b = mc.lookup(f1, edge_bary(mc, f1, p, q, t), filter);
          EXPECT_EQ(a, b) << "edge " << edge << " faces " << f0 << "/" << f1 << " (R " << mc.face_resolution(f0)
                          << "/" << mc.face_resolution(f1) << ") t=" << t;
        }
      }
    }
    if (differ) ++mixed;
  }
  return mixed;
}

double dist(const Vec3& a, const Vec3& b) {
  const double dx = double(a[0]) - b[0], dy = double(a[1]) - b[1], dz = double(a[2]) - b[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

float dist2f(const Vec3& a, const Vec3& b) {
  const float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// The colour formula

TEST(MaterialFormula, HandComputedValues) {
  const Rgb cd{0.1f, 0.2f, 0.3f}, ca{0.5f, 0.4f, 0.6f}, ch{0.9f, 1.0f, 0.8f};
  auto expect_rgb = [](const Rgb& got, const Rgb& want, const char* what) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-6f) << what << " channel " << c;
  };
  expect_rgb(interpolate_colour(cd, ca, ch, 0.0f), cd, "s=0 is c_d");
  // s = 0.25: 2(c_d·0.25 + c_a·0.25) = (c_d + c_a)/2
  expect_rgb(interpolate_colour(cd, ca, ch, 0.25f), {0.3f, 0.3f, 0.45f}, "s=0.25");
  expect_rgb(interpolate_colour(cd, ca, ch, 0.5f), ca, "s=0.5 (upper branch) is c_a");
  // Just below 0.5 the lower branch: 2(c_d·ε + c_a·(0.5 − ε)) → c_a.
  expect_rgb(interpolate_colour(cd, ca, ch, std::nextafter(0.5f, 0.0f)), ca, "s=0.5- (lower branch) is c_a");
  // s = 0.75: 2(c_a·0.25 + c_h·0.25) = (c_a + c_h)/2
  expect_rgb(interpolate_colour(cd, ca, ch, 0.75f), {0.7f, 0.7f, 0.7f}, "s=0.75");
  expect_rgb(interpolate_colour(cd, ca, ch, 1.0f), ch, "s=1 is c_h");
  expect_rgb(interpolate_colour(cd, ca, ch, -3.0f), cd, "s clamped below");
  expect_rgb(interpolate_colour(cd, ca, ch, 7.0f), ch, "s clamped above");
  expect_rgb(interpolate_colour(cd, ca, ch, std::numeric_limits<float>::quiet_NaN()), cd, "NaN is 0");
  // s = 0.1: 2(c_d·0.4 + c_a·0.1) in one channel: 2(0.1·0.4 + 0.5·0.1) = 0.18
  EXPECT_NEAR(interpolate_channel(0.1f, 0.5f, 0.9f, 0.1f), 0.18f, 1e-6f);
}

// ---------------------------------------------------------------------------------------
// The shading curve

TEST(ShadingCurve, ExactAtControlPoints) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + int(rng.uniform_int(9));
    std::set<float> xs;
    while (int(xs.size()) < n) xs.insert(float(rng.uniform()));
    std::vector<CurvePoint> pts;
    float y = 0;
    for (float x : xs) {
      if (rng.uniform() < 0.7) y = std::min(1.0f, y + float(rng.uniform(0, 0.4)));
      pts.push_back({x, y});
    }
    const ShadingCurve c(pts);
    for (const CurvePoint& p : pts) EXPECT_EQ(c.eval(p.x), p.y) << "trial " << trial << " x=" << p.x;
  }
}

TEST(ShadingCurve, MonotoneOnRandomMonotoneData) {
  Rng rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + int(rng.uniform_int(9));
    std::set<float> xs;
    if (rng.uniform() < 0.5) xs.insert(0.0f), xs.insert(1.0f);
    while (int(xs.size()) < n) xs.insert(float(rng.uniform()));
    std::vector<CurvePoint> pts;
    float y = float(rng.uniform(0, 0.3));
    for (float x : xs) {
      // Flat runs and jumps, the cases where plain cubic splines overshoot.
      const double r = rng.uniform();
      if (r < 0.3) {
      } else if (r < 0.5) {
        y = std::min(1.0f, y + float(rng.uniform(0.3, 0.8)));
      } else {
        y = std::min(1.0f, y + float(rng.uniform(0, 0.1)));
      }
      pts.push_back({x, y});
    }
    const ShadingCurve c(pts);
    float prev = c.eval(0.0f);
    for (int i = 1; i <= 4000; ++i) {
      const float x = float(i) / 4000.0f;
      const float v = c.eval(x);
      ASSERT_GE(v, prev) << "trial " << trial << " decreases at x=" << x;
      // Between two points the curve stays within their y (no overshoot).
      auto it = std::upper_bound(pts.begin(), pts.end(), x, [](float a, const CurvePoint& p) { return a < p.x; });
      if (it != pts.begin() && it != pts.end()) {
        ASSERT_GE(v, std::prev(it)->y);
        ASSERT_LE(v, it->y);
      }
      prev = v;
    }
  }
}

TEST(ShadingCurve, LimiterPreventsOvershootOfASteepStep) {
  // Secants 0.2, 16, 0.222: the averaged tangent at x = 0.5 (8.1) without the
  // Fritsch–Carlson limit makes the first interval dip below 0 (y(0.25) ≈ −0.44).
  const ShadingCurve c({{0.0f, 0.0f}, {0.5f, 0.1f}, {0.55f, 0.9f}, {1.0f, 1.0f}});
  const std::vector<double>& m = c.tangents();
  ASSERT_EQ(m.size(), 4u);
  for (std::size_t k = 0; k + 1 < 4; ++k) {
    const double d = (double(c.points()[k + 1].y) - c.points()[k].y) / (double(c.points()[k + 1].x) - c.points()[k].x);
    const double a = m[k] / d, b = m[k + 1] / d;
    EXPECT_LE(a * a + b * b, 9.0 + 1e-9) << "interval " << k;
  }
  for (int i = 0; i <= 1000; ++i) {
    const float x = float(i) / 2000.0f;  // the first interval [0, 0.5]
    EXPECT_GE(c.eval(x), 0.0f);
    EXPECT_LE(c.eval(x), 0.1f);
  }
}

TEST(ShadingCurve, HandComputedTangentsAndValues) {
  // Collinear points: every tangent is the slope 1 and the curve is the identity.
  const ShadingCurve id({{0.0f, 0.0f}, {0.5f, 0.5f}, {1.0f, 1.0f}});
  for (double t : id.tangents()) EXPECT_DOUBLE_EQ(t, 1.0);
  EXPECT_NEAR(id.eval(0.25f), 0.25f, 1e-7f);
  EXPECT_NEAR(id.eval(0.8f), 0.8f, 1e-7f);
  // (0,0), (0.5,0.5), (1,0.5): secants 1, 0 → tangents 1, 0, 0 (0 at the flat part).
  // First interval, t = 0.5: h00·0 + h10·h·1 + h01·0.5 + h11·h·0 = 0.125·0.5 + 0.5·0.5 = 0.3125.
  const ShadingCurve knee({{0.0f, 0.0f}, {0.5f, 0.5f}, {1.0f, 0.5f}});
  EXPECT_DOUBLE_EQ(knee.tangents()[0], 1.0);
  EXPECT_DOUBLE_EQ(knee.tangents()[1], 0.0);
  EXPECT_DOUBLE_EQ(knee.tangents()[2], 0.0);
  EXPECT_NEAR(knee.eval(0.25f), 0.3125f, 1e-7f);
  EXPECT_EQ(knee.eval(0.75f), 0.5f);
}

TEST(ShadingCurve, PresetsAreValid) {
  for (const std::string& name : ShadingCurve::preset_names()) {
    const ShadingCurve c = parse_curve(name, "test");
    EXPECT_EQ(c.eval(0.0f), 0.0f) << name;
    EXPECT_EQ(c.eval(1.0f), 1.0f) << name;
    float prev = 0.0f;
    for (int i = 0; i <= 1000; ++i) {
      const float v = c.eval(float(i) / 1000.0f);
      EXPECT_GE(v, prev) << name;
      prev = v;
    }
  }
  const ShadingCurve lin = ShadingCurve::linear();
  EXPECT_NEAR(lin.eval(0.37f), 0.37f, 1e-7f);
  const ShadingCurve smooth = ShadingCurve::smooth();
  EXPECT_EQ(smooth.eval(0.25f), 0.12f);  // its control points
  EXPECT_EQ(smooth.eval(0.5f), 0.5f);
  EXPECT_LT(smooth.eval(0.1f), 0.1f);  // darker shadows, brighter lights than linear
  EXPECT_GT(smooth.eval(0.9f), 0.9f);
  const ShadingCurve cel = ShadingCurve::cel();
  EXPECT_EQ(cel.eval(0.3f), 0.0f);
  EXPECT_EQ(cel.eval(0.7f), 1.0f);
  EXPECT_NEAR(cel.eval(0.5f), 0.5f, 1e-6f);  // smoothstep in the middle: both tangents 0
  // Steep: t = 0.2 → 3t² − 2t³ = 0.104; t = 0.8 → 0.896.
  EXPECT_NEAR(cel.eval(0.47f), 0.104f, 1e-5f);
  EXPECT_NEAR(cel.eval(0.53f), 0.896f, 1e-5f);
  EXPECT_EQ(ShadingCurve().points(), lin.points());
}

TEST(ShadingCurve, ClampsAndExtendsFlat) {
  const ShadingCurve c({{0.2f, 0.3f}, {0.8f, 0.7f}});
  EXPECT_EQ(c.eval(0.1f), 0.3f);
  EXPECT_EQ(c.eval(0.9f), 0.7f);
  EXPECT_EQ(c.eval(-5.0f), 0.3f);
  EXPECT_EQ(c.eval(5.0f), 0.7f);
  EXPECT_EQ(c.eval(std::numeric_limits<float>::quiet_NaN()), 0.3f);
  EXPECT_NEAR(c.eval(0.5f), 0.5f, 1e-7f);  // two points: a straight line
}

TEST(ShadingCurve, SortsUnsortedDistinctPoints) {
  const ShadingCurve c({{1.0f, 1.0f}, {0.0f, 0.0f}, {0.5f, 0.2f}});
  ASSERT_EQ(c.points().size(), 3u);
  EXPECT_EQ(c.points()[0], (CurvePoint{0.0f, 0.0f}));
  EXPECT_EQ(c.points()[1], (CurvePoint{0.5f, 0.2f}));
  EXPECT_EQ(c.points()[2], (CurvePoint{1.0f, 1.0f}));
  EXPECT_EQ(c.eval(0.5f), 0.2f);
}

TEST(ShadingCurve, RejectsEveryBadInput) {
  const std::string key = "scene.objects[1].material.curve";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect_error([&] { ShadingCurve({}, key); }, {key, "at least two"});
  expect_error([&] { ShadingCurve({{0.5f, 0.5f}}, key); }, {key, "at least two", "got 1"});
  expect_error([&] { ShadingCurve({{-0.1f, 0.0f}, {1.0f, 1.0f}}, key); }, {key, "point 1", "outside"});
  expect_error([&] { ShadingCurve({{0.0f, 0.0f}, {1.1f, 1.0f}}, key); }, {key, "point 2", "outside"});
  expect_error([&] { ShadingCurve({{0.0f, 0.0f}, {1.0f, 1.5f}}, key); }, {key, "outside"});
  expect_error([&] { ShadingCurve({{0.0f, -0.5f}, {1.0f, 1.0f}}, key); }, {key, "outside"});
  expect_error([&] { ShadingCurve({{0.0f, nan}, {1.0f, 1.0f}}, key); }, {key, "outside"});
  expect_error([&] { ShadingCurve({{0.0f, 0.0f}, {0.5f, 0.3f}, {0.5f, 0.6f}, {1.0f, 1.0f}}, key); },
               {key, "share one x", "(0.5, 0.3)", "(0.5, 0.6)"});
  expect_error([&] { ShadingCurve({{0.0f, 0.0f}, {0.5f, 0.3f}, {0.5f, 0.3f}}, key); }, {key, "share one x"});
  expect_error([&] { ShadingCurve({{0.0f, 0.0f}, {0.3f, 0.6f}, {0.6f, 0.4f}, {1.0f, 1.0f}}, key); },
               {key, "decreases", "(0.3, 0.6)", "(0.6, 0.4)", "non-decreasing"});
  expect_error([&] { parse_curve(std::string("toon"), key); }, {key, "unknown", "toon", "linear, smooth, cel"});
  expect_error([&] { parse_curve(std::vector<CurvePoint>{{1.0f, 0.0f}, {0.0f, 1.0f}}, key); }, {key, "decreases"});
}

// ---------------------------------------------------------------------------------------
// Mesh colors

TEST(MeshColors, SampleLayoutOfOneTriangleByHand) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  // Longest edge √2 = 1.414: h = 0.4 needs R ≥ 3.54 → 4.
  const MeshColors mc = MeshColors::from_spacing(m, 0.4f);
  ASSERT_EQ(mc.face_resolution(0), 4u);
  EXPECT_EQ(mc.sample_count(), 15u);  // (R+1)(R+2)/2: 3 vertex + 3·3 edge + 3 interior
  EXPECT_EQ(mc.vertex_sample_count(), 3u);
  // Interior samples: k = 1: j = 1, 2; k = 2: j = 1, at (j/4, k/4) in the xy plane.
  const std::vector<Vec3> want = {{0.25f, 0.25f, 0}, {0.5f, 0.25f, 0}, {0.25f, 0.5f, 0}};
  for (int s = 0; s < 3; ++s) {
    for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(mc.positions()[12 + s][a], want[s][a]) << s;
  }
  EXPECT_EQ(mc.lattice_sample(0, 1, 1), 12);
  EXPECT_EQ(mc.lattice_sample(0, 2, 1), 13);
  EXPECT_EQ(mc.lattice_sample(0, 1, 2), 14);
  EXPECT_EQ(mc.lattice_sample(0, 0, 0), 0);
  EXPECT_EQ(mc.lattice_sample(0, 4, 0), 1);
  EXPECT_EQ(mc.lattice_sample(0, 0, 4), 2);
  for (const Vec3& n : mc.normals()) {
    EXPECT_FLOAT_EQ(n[2], 1.0f);
  }
  // Every edge sample lies on its edge at m/4.
  for (std::size_t s = 3; s < 12; ++s) {
    const Vec3& p = mc.positions()[s];
    const bool on_edge = p[1] == 0.0f || p[0] == 0.0f || std::abs(p[0] + p[1] - 1.0f) < 1e-6f;
    EXPECT_TRUE(on_edge) << s;
    EXPECT_NEAR(std::fmod(p[0] * 4.0f + 1e-4f, 1.0f), 0.0f, 1e-3f) << s;
  }
}

TEST(MeshColors, SampleCountWithMixedResolutions) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.triangles = {{0, 1, 2}, {1, 3, 2}};
  const MeshColors mc = MeshColors::from_resolutions(m, {4, 2});
  // 4 vertices; shared edge 1–2 at min(4, 2) = 2 → 1 sample; face 0's other edges 3 each;
  // face 1's other edges 1 each; interiors 3 + 0.
  EXPECT_EQ(mc.sample_count(), 4u + 1 + 6 + 2 + 3);
  EXPECT_EQ(mc.edge_count(), 5u);
  const std::uint32_t shared = mc.face_edge(0, 1);
  EXPECT_EQ(shared, mc.face_edge(1, 2));
  EXPECT_EQ(mc.edge_resolution(shared), 2u);
  // Face 0's lattice point (j, k) = (2, 2) is the shared edge's midpoint knot; (3, 1) and
  // (1, 3) lie between knots.
  EXPECT_GE(mc.lattice_sample(0, 2, 2), 0);
  EXPECT_EQ(mc.lattice_sample(0, 3, 1), -1);
  EXPECT_EQ(mc.lattice_sample(0, 1, 3), -1);
}

TEST(MeshColors, SharedEdgeAndVertexSamplesAgree) {
  const TriangleMesh m = grid_mesh(12, 1.0f, true, 0.02f);
  MeshColors mc = MeshColors::from_spacing(m, 0.03f);
  fill_random(mc, 3);
  const int mixed = check_shared_edges(mc);
  EXPECT_GT(mixed, 10) << "the test mesh should have edges between faces of different resolution";
  // Vertices: every face around a vertex returns the vertex sample.
  for (std::size_t f = 0; f < mc.face_count(); ++f) {
    for (int c = 0; c < 3; ++c) {
      Vec3 b{0, 0, 0};
      b[c] = 1.0f;
      EXPECT_EQ(mc.lookup(f, b), mc.value(mc.face_vertex(f, c)));
    }
  }
}

TEST(MeshColors, ContinuousAcrossEdgesFromInside) {
  // Approaching an edge from inside a face tends to the value on the edge, also where the
  // face is finer than the edge (its lattice points there are interpolated).
  const TriangleMesh m = grid_mesh(8, 1.0f, true);
  MeshColors mc = MeshColors::from_spacing(m, 0.02f);
  fill_random(mc, 5);
  const float eps = 1e-6f;
  for (std::size_t f = 0; f < mc.face_count(); ++f) {
    for (int e = 0; e < 3; ++e) {
      for (float t : {0.13f, 0.5f, 0.71f}) {
        Vec3 on{0, 0, 0}, in{0, 0, 0};
        on[e] = 1.0f - t, on[(e + 1) % 3] = t;
        in[e] = (1.0f - t) * (1.0f - eps), in[(e + 1) % 3] = t * (1.0f - eps), in[(e + 2) % 3] = eps;
        EXPECT_NEAR(mc.lookup(f, in), mc.lookup(f, on), 5e-3f) << "face " << f << " edge " << e << " t " << t;
      }
    }
  }
}

TEST(MeshColors, LinearFilterReproducesLinearFunctions) {
  const TriangleMesh m = grid_mesh(6, 2.0f, true, 0.05f);
  MeshColors mc = MeshColors::from_spacing(m, 0.07f);
  auto f = [](const Vec3& p) { return 0.1 + 0.2 * p[0] + 0.15 * p[1] + 0.5 * p[2]; };
  for (std::size_t s = 0; s < mc.sample_count(); ++s) mc.set_value(s, float(f(mc.positions()[s])));
  Rng rng(9);
  for (std::size_t face = 0; face < mc.face_count(); ++face) {
    const auto& t = m.triangles[face];
    for (int k = 0; k < 20; ++k) {
      double b0 = rng.uniform(), b1 = rng.uniform();
      if (b0 + b1 > 1) b0 = 1 - b0, b1 = 1 - b1;
      const double b2 = 1 - b0 - b1;
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        p[a] = float(b0 * m.vertices[t[0]][a] + b1 * m.vertices[t[1]][a] + b2 * m.vertices[t[2]][a]);
      }
      EXPECT_NEAR(mc.lookup(face, {float(b0), float(b1), float(b2)}), f(p), 2e-6) << "face " << face;
    }
  }
}

TEST(MeshColors, LookupAtLatticePointsReturnsTheSample) {
  const TriangleMesh m = grid_mesh(4, 1.0f, true);
  MeshColors mc = MeshColors::from_spacing(m, 0.05f);
  fill_random(mc, 13);
  int checked = 0;
  for (std::size_t f = 0; f < mc.face_count(); ++f) {
    const std::uint32_t r = mc.face_resolution(f);
    for (std::uint32_t k = 0; k <= r; ++k) {
      for (std::uint32_t j = 0; j + k <= r; ++j) {
        const std::int64_t s = mc.lattice_sample(f, j, k);
        if (s < 0) continue;
        const Vec3 b{float(r - j - k) / float(r), float(j) / float(r), float(k) / float(r)};
        EXPECT_NEAR(mc.lookup(f, b), mc.value(std::size_t(s)), 1e-5f);
        EXPECT_EQ(mc.lookup(f, b, SampleFilter::Nearest), mc.value(std::size_t(s)));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(MeshColors, SpacingBoundHoldsOnRandomMeshes) {
  Rng rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    TriangleMesh m;
    const int n = 30;
    for (int i = 0; i < n; ++i) {
      const float scale = float(std::pow(10.0, rng.uniform(-2, 0.5)));
      const Vec3 c{float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))};
      for (int v = 0; v < 3; ++v) {
        m.vertices.push_back({c[0] + scale * float(rng.uniform(-1, 1)), c[1] + scale * float(rng.uniform(-1, 1)),
                              c[2] + scale * float(rng.uniform(-1, 1))});
      }
      m.triangles.push_back({std::uint32_t(3 * i), std::uint32_t(3 * i + 1), std::uint32_t(3 * i + 2)});
    }
    const float h = float(rng.uniform(0.01, 0.3));
    const MeshColors mc = MeshColors::from_spacing(m, h);
    EXPECT_LE(mc.max_face_spacing(), double(h));
    for (std::size_t f = 0; f < mc.face_count(); ++f) {
      const auto& t = m.triangles[f];
      const double longest = std::max({dist(m.vertices[t[0]], m.vertices[t[1]]),
                                       dist(m.vertices[t[1]], m.vertices[t[2]]),
                                       dist(m.vertices[t[2]], m.vertices[t[0]])});
      const std::uint32_t r = mc.face_resolution(f);
      EXPECT_LE(longest / r, double(h) * (1 + 1e-9)) << "face " << f;
      if (r > 1) {
        EXPECT_GT(longest / (r / 2), double(h)) << "face " << f << ": R is not the smallest";
      }
      for (int e = 0; e < 3; ++e) {
        const double len = dist(m.vertices[t[e]], m.vertices[t[(e + 1) % 3]]);
        EXPECT_LE(len / mc.edge_resolution(mc.face_edge(f, e)), double(h) * (1 + 1e-9));
      }
    }
  }
}

TEST(MeshColors, WeldsDuplicatedSeamVertices) {
  // Two triangles whose shared edge has duplicated vertices (a UV seam): same positions,
  // different indices and UVs.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.uvs = {{0, 0}, {0.5f, 0}, {0, 0.5f}, {0.6f, 0}, {0.6f, 0.5f}, {1, 1}};
  m.triangles = {{0, 1, 2}, {3, 5, 4}};
  MeshColors mc = MeshColors::from_spacing(m, 0.1f);
  EXPECT_EQ(mc.vertex_sample_count(), 4u);
  EXPECT_EQ(mc.edge_count(), 5u);
  EXPECT_EQ(mc.face_edge(0, 1), mc.face_edge(1, 2));
  fill_random(mc, 17);
  check_shared_edges(mc);
  // Without welding the two faces would disagree on the seam: check one point directly.
  const float a = mc.lookup(0, {0.0f, 0.3f, 0.7f});  // on edge 1–2 of face 0
  // Face 1 = corners 3 (1,0), 5 (1,1), 4 (0,1): the same point is (0.3, 0, 0.7).
  EXPECT_EQ(a, mc.lookup(1, {0.3f, 0.0f, 0.7f}));
  EXPECT_NE(a, mc.lookup(1, {0.7f, 0.0f, 0.3f}));  // another point of the seam: the lookup depends on t
}

TEST(MeshColors, RejectsBadInput) {
  const TriangleMesh m = grid_mesh(2, 1.0f, false);
  expect_error([&] { MeshColors::from_spacing(m, 0.0f); }, {"spacing", "positive"});
  expect_error([&] { MeshColors::from_spacing(m, -1.0f); }, {"spacing"});
  expect_error([&] { MeshColors::from_spacing(m, std::numeric_limits<float>::quiet_NaN()); }, {"spacing"});
  expect_error([&] { MeshColors::from_spacing(TriangleMesh{}, 0.1f); }, {"no triangles"});
  TriangleMesh bad = m;
  bad.triangles[3][1] = 99;
  expect_error([&] { MeshColors::from_spacing(bad, 0.1f); }, {"triangle 3", "out of range"});
  expect_error([&] { MeshColors::from_resolutions(m, {1, 2, 3, 4, 1, 1, 1, 1}); }, {"face 2", "power of two"});
  expect_error([&] { MeshColors::from_resolutions(m, {1, 2}); }, {"2 face resolutions", "8 triangles"});
  // Too many samples: named spacing and count.
  MeshColorsOptions small;
  small.max_samples = 1000;
  expect_error([&] { MeshColors::from_spacing(m, 0.01f, small); }, {"sample spacing 0.01", "at most 1000"});
  expect_error([&] { MeshColors::from_spacing(m, 1e-6f); }, {"spacing 1e-06", "too fine"});
  // The default cap: 50 M.
  expect_error([&] { MeshColors::from_spacing(m, 1e-4f); }, {"spacing 0.0001", "at most 50000000"});
  MeshColors mc = MeshColors::from_spacing(m, 0.5f);
  expect_error([&] { mc.set_values({1.0f}); }, {"1 values"});
}

TEST(MeshColors, FlatAndSmoothNormals) {
  // A roof: two planes meeting at a ridge along y at x = 0.
  TriangleMesh m;
  m.vertices = {{-1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {-1, 1, 0}, {1, 0, 0}, {1, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  MeshColorsOptions flat;
  flat.normals = SampleNormals::Flat;
  const MeshColors f = MeshColors::from_spacing(m, 0.2f, flat);
  const MeshColors s = MeshColors::from_spacing(m, 0.2f);
  const float r = float(1 / std::sqrt(2.0));
  for (std::size_t i = 0; i < f.sample_count(); ++i) {
    const Vec3& p = f.positions()[i];
    const Vec3& n = f.normals()[i];
    if (std::abs(p[0]) < 1e-6f && i >= f.vertex_sample_count()) {  // ridge edge: the average of its two faces
      EXPECT_NEAR(n[0], 0.0f, 1e-6f);
      EXPECT_NEAR(n[2], 1.0f, 1e-6f);
    } else if (std::abs(p[0]) > 1e-6f && std::abs(p[0]) < 0.999f) {  // inside one plane
      EXPECT_NEAR(n[0], p[0] < 0 ? -r : r, 1e-6f) << i;
      EXPECT_NEAR(n[2], r, 1e-6f) << i;
    }
    // Smooth: x component varies linearly from the ridge (0) to the eaves (±1 / √2 there).
    const Vec3& ns = s.normals()[i];
    EXPECT_NEAR(ns[0] * ns[0] + ns[1] * ns[1] + ns[2] * ns[2], 1.0f, 1e-5f);
    if (std::abs(p[0]) > 0.999f) {
      EXPECT_NEAR(std::abs(ns[0]), r, 1e-6f);
    }
  }
}

TEST(MeshColors, RealMeshesShareEdgesAndWeldSeams) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  const std::string spot = data + "/meshes/spot_crane/spot_triangulated.obj";
  if (!std::filesystem::exists(spot)) GTEST_SKIP() << spot << " not found";
  const TriangleMesh m = load_mesh(spot);
  ASSERT_TRUE(m.has_uvs());
  std::set<Vec3> unique(m.vertices.begin(), m.vertices.end());
  ASSERT_LT(unique.size(), m.vertices.size()) << "spot should have duplicated vertices at its UV seams";
  MeshColors mc = MeshColors::from_spacing(m, 0.02f);
  EXPECT_EQ(mc.vertex_sample_count(), unique.size());
  // Closed surface: every edge has exactly two faces after welding.
  for (const auto& [edge, faces] : edge_faces(mc)) ASSERT_EQ(faces.size(), 2u) << "edge " << edge;
  fill_random(mc, 23);
  EXPECT_GT(check_shared_edges(mc, 3000), 0);
}

// ---------------------------------------------------------------------------------------
// Brushes

TEST(Brush, SampleIndexFindsExactlyTheSamplesWithinTheRadius) {
  const TriangleMesh m = grid_mesh(10, 1.0f, true, 0.1f);
  const MeshColors mc = MeshColors::from_spacing(m, 0.02f);
  Rng rng(31);
  for (int q = 0; q < 50; ++q) {
    const Vec3 c{float(rng.uniform(-0.2, 1.2)), float(rng.uniform(-0.2, 1.2)), float(rng.uniform(-0.2, 0.2))};
    const float r = float(rng.uniform(0.001, 0.5));
    std::set<std::uint32_t> got, want;
    mc.index().for_each_within(c, r, [&](std::uint32_t i, float) { EXPECT_TRUE(got.insert(i).second); });
    for (std::size_t i = 0; i < mc.sample_count(); ++i) {
      if (dist2f(mc.positions()[i], c) < r * r) want.insert(std::uint32_t(i));
    }
    EXPECT_EQ(got, want) << "query " << q;
  }
}

TEST(Brush, DabIsLocalAndMovesTheCentreByAmountTimesAlpha) {
  const TriangleMesh m = grid_mesh(16, 1.0f, false);
  MeshColors mc = MeshColors::from_spacing(m, 0.01f);
  Rng rng(37);
  for (float& v : mc.values()) v = float(rng.uniform(0.2, 0.6));
  const std::vector<float> before = mc.values();
  // The centre: vertex (8, 8) of the grid, a vertex sample.
  const Vec3 centre{0.5f, 0.5f, 0.0f};
  std::size_t centre_id = mc.sample_count();
  for (std::size_t i = 0; i < mc.sample_count(); ++i) {
    if (mc.positions()[i] == centre) centre_id = i;
  }
  ASSERT_LT(centre_id, mc.sample_count());
  const float radius = 0.1f, amount = 0.3f, alpha = 0.5f;
  const std::size_t changed = apply_dab(mc, {}, centre, radius, BrushMode::Increase, amount, alpha);
  std::size_t inside = 0, differ = 0;
  for (std::size_t i = 0; i < mc.sample_count(); ++i) {
    const float d2 = dist2f(mc.positions()[i], centre);
    if (mc.value(i) != before[i]) ++differ;
    if (d2 < radius * radius) {
      ++inside;
      // s' = s + α·w·amount, w = (1 − d²/r²)² (no clamping: s ≤ 0.6 + 0.3·0.5 < 1)
      const double w = std::pow(1.0 - double(d2) / (double(radius) * radius), 2.0);
      EXPECT_NEAR(mc.value(i), before[i] + alpha * w * amount, 1e-6) << i;
    } else {
      // Bit-identical outside.
      EXPECT_EQ(std::memcmp(&mc.values()[i], &before[i], sizeof(float)), 0) << "sample " << i << " at d² " << d2;
    }
  }
  EXPECT_GT(inside, 300u);
  EXPECT_EQ(changed, differ);
  EXPECT_NEAR(mc.value(centre_id), before[centre_id] + amount * alpha, 1e-7f);
  EXPECT_NEAR(brush_falloff(0.05f, 0.1f), 0.5625f, 1e-7f);
  EXPECT_EQ(brush_falloff(0.1f, 0.1f), 0.0f);
  EXPECT_EQ(brush_falloff(0.0f, 0.1f), 1.0f);

  // Decrease by the same dab brings the centre back by amount·alpha.
  const float c1 = mc.value(centre_id);
  apply_dab(mc, {}, centre, radius, BrushMode::Decrease, amount, alpha);
  EXPECT_NEAR(mc.value(centre_id), c1 - amount * alpha, 1e-7f);
}

TEST(Brush, ClampsToTheUnitInterval) {
  const TriangleMesh m = grid_mesh(8, 1.0f, false);
  MeshColors mc = MeshColors::from_spacing(m, 0.02f);
  std::fill(mc.values().begin(), mc.values().end(), 0.95f);
  const Vec3 c{0.5f, 0.5f, 0.0f};
  apply_dab(mc, {}, c, 0.2f, BrushMode::Increase, 0.5f, 1.0f);
  float mx = 0;
  for (float v : mc.values()) mx = std::max(mx, v);
  EXPECT_EQ(mx, 1.0f);  // the centre reaches exactly 1, nothing exceeds it
  std::fill(mc.values().begin(), mc.values().end(), 0.05f);
  apply_dab(mc, {}, c, 0.2f, BrushMode::Decrease, 0.5f, 1.0f);
  float mn = 1;
  for (float v : mc.values()) mn = std::min(mn, v);
  EXPECT_EQ(mn, 0.0f);
  // Many random dabs keep every value in [0,1].
  Rng rng(41);
  for (int k = 0; k < 200; ++k) {
    const Vec3 p{float(rng.uniform()), float(rng.uniform()), 0.0f};
    apply_dab(mc, {}, p, float(rng.uniform(0.01, 0.3)), rng.uniform() < 0.5 ? BrushMode::Increase : BrushMode::Decrease,
              float(rng.uniform()), float(rng.uniform()));
  }
  for (float v : mc.values()) {
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
  }
}

TEST(Brush, RestoreReturnsTheExactDefault) {
  const TriangleMesh m = grid_mesh(8, 1.0f, false);
  MeshColors mc = MeshColors::from_spacing(m, 0.02f);
  Rng rng(43);
  std::vector<float> defaults(mc.sample_count());
  for (float& d : defaults) d = float(rng.uniform());
  fill_random(mc, 44);
  const Vec3 c{0.25f, 0.75f, 0.0f};
  std::size_t centre_id = 0;
  for (std::size_t i = 0; i < mc.sample_count(); ++i) {
    if (mc.positions()[i] == c) centre_id = i;
  }
  ASSERT_EQ(mc.positions()[centre_id], c);
  const std::vector<float> before = mc.values();
  apply_dab(mc, defaults, c, 0.1f, BrushMode::Restore, 0.0f, 0.5f);
  EXPECT_NEAR(mc.value(centre_id), 0.5f * (before[centre_id] + defaults[centre_id]), 1e-7f);
  apply_dab(mc, defaults, c, 0.1f, BrushMode::Restore, 0.0f, 1.0f);
  EXPECT_EQ(mc.value(centre_id), defaults[centre_id]);  // bit-exact
  // alpha = 0 changes nothing.
  const std::vector<float> now = mc.values();
  EXPECT_EQ(apply_dab(mc, defaults, c, 0.3f, BrushMode::Restore, 0.0f, 0.0f), 0u);
  EXPECT_EQ(mc.values(), now);
}

TEST(Brush, RejectsBadParameters) {
  const TriangleMesh m = grid_mesh(2, 1.0f, false);
  MeshColors mc = MeshColors::from_spacing(m, 0.2f);
  const Vec3 c{0.5f, 0.5f, 0.0f};
  expect_error([&] { apply_dab(mc, {}, c, 0.0f, BrushMode::Increase, 0.1f, 1.0f); }, {"radius"});
  expect_error([&] { apply_dab(mc, {}, c, 0.1f, BrushMode::Increase, 1.5f, 1.0f); }, {"amount"});
  expect_error([&] { apply_dab(mc, {}, c, 0.1f, BrushMode::Increase, 0.1f, -0.1f); }, {"alpha"});
  expect_error([&] { apply_dab(mc, {}, c, 0.1f, BrushMode::Restore, 0.1f, 1.0f); }, {"restore", "default"});
  expect_error([&] { apply_dab(mc, {}, {std::numeric_limits<float>::infinity(), 0, 0}, 0.1f, BrushMode::Increase,
                               0.1f, 1.0f); },
               {"centre"});
  EXPECT_EQ(parse_brush_mode("restore"), BrushMode::Restore);
  expect_error([&] { parse_brush_mode("smudge", "paint.mode"); }, {"paint.mode", "smudge"});
}

// ---------------------------------------------------------------------------------------
// Brightness initialisation

TEST(Brightness, PlaneUnderADirectionalLightIsCosAlpha) {
  const TriangleMesh m = grid_mesh(4, 1.0f, false);  // normal +z
  const MeshColors mc = MeshColors::from_spacing(m, 0.05f);
  ThreadPool pool(2);
  const double alpha = 60.0 * std::numbers::pi / 180.0;  // n·l = cos 60° = 0.5
  Lighting light;
  light.directional.push_back({{float(std::sin(alpha)), 0.0f, float(-std::cos(alpha))}, 1.0f, {}});
  std::vector<float> s = initialise_brightness(mc, ShadingCurve::linear(), light, pool);
  ASSERT_EQ(s.size(), mc.sample_count());
  for (float v : s) ASSERT_NEAR(v, 0.5f, 1e-6f);
  // Intensity scales the term; the curve maps it: cos α = 0.25 → smooth preset's point 0.12.
  light.directional[0].direction = {float(std::sqrt(1 - 0.0625)), 0.0f, -0.25f};
  light.directional[0].intensity = 1.0f;
  s = initialise_brightness(mc, ShadingCurve::smooth(), light, pool);
  for (float v : s) ASSERT_NEAR(v, 0.12f, 1e-5f);
  light.directional[0].intensity = 2.0f;
  s = initialise_brightness(mc, ShadingCurve::linear(), light, pool);
  for (float v : s) ASSERT_NEAR(v, 0.5f, 1e-6f);
  // Two lights sum and clamp at 1.
  light.directional.push_back({{0.0f, 0.0f, -1.0f}, 0.8f, {}});
  s = lambert_term(mc, light, pool);
  for (float v : s) ASSERT_EQ(v, 1.0f);
  // From below: 0; two-sided: |n·l|.
  light.directional = {{{0.0f, 0.6f, 0.8f}, 1.0f, {}}};
  s = lambert_term(mc, light, pool);
  for (float v : s) ASSERT_EQ(v, 0.0f);
  light.two_sided = true;
  s = lambert_term(mc, light, pool);
  for (float v : s) ASSERT_NEAR(v, 0.8f, 1e-6f);
}

TEST(Brightness, PointLightWithAndWithoutInverseSquare) {
  const TriangleMesh m = grid_mesh(4, 1.0f, false);
  const MeshColors mc = MeshColors::from_spacing(m, 0.1f);
  ThreadPool pool(2);
  Lighting light;
  light.points.push_back({{0.0f, 0.0f, 2.0f}, 2.0f, true});
  std::vector<float> s = lambert_term(mc, light, pool);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3& p = mc.positions()[i];
    const double d = std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + 4.0);
    // I · (n·l) / d² with n·l = 2/d: 2 · 2 / d³ (= 0.5 under the light)
    EXPECT_NEAR(s[i], std::min(1.0, 4.0 / (d * d * d)), 1e-6) << i;
  }
  EXPECT_NEAR(s[0], 0.5f, 1e-7f);  // vertex (0,0,0) straight below
  light.points[0] = {{0.0f, 0.0f, 2.0f}, 0.5f, false};
  s = lambert_term(mc, light, pool);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3& p = mc.positions()[i];
    const double d = std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + 4.0);
    EXPECT_NEAR(s[i], 0.5 * 2.0 / d, 1e-6) << i;
  }
}

TEST(Brightness, HonoursVisibilityAndMaskFunctors) {
  const TriangleMesh m = grid_mesh(4, 1.0f, false);
  const MeshColors mc = MeshColors::from_spacing(m, 0.1f);
  ThreadPool pool(2);
  Lighting light;
  light.ray_offset = 0.01f;
  // Sun from straight above (n·l = 1, intensity 0.8); x < 0.5 occluded; y > 0.5 half-masked.
  light.directional.push_back({{0.0f, 0.0f, -2.0f}, 0.8f, [](const Vec3& p) { return p[1] > 0.5f ? 0.5f : 1.0f; }});
  std::atomic<int> bad_calls{0};
  light.visibility = [&](const Vec3& o, const Vec3& dir, float maxd) {
    if (std::abs(o[2] - 0.01f) > 1e-7f || dir[2] != 1.0f || dir[0] != 0.0f || !std::isinf(maxd)) ++bad_calls;
    return o[0] < 0.5f ? 0.0f : 1.0f;
  };
  const std::vector<float> s = lambert_term(mc, light, pool);
  EXPECT_EQ(bad_calls.load(), 0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec3& p = mc.positions()[i];
    const float want = p[0] < 0.5f ? 0.0f : (p[1] > 0.5f ? 0.4f : 0.8f);
    EXPECT_NEAR(s[i], want, 1e-6f) << i;
  }
  // Point lights get max_distance = d and the unit direction to the light.
  Lighting pl;
  pl.points.push_back({{0.5f, 0.5f, 1.0f}, 1.0f, false});
  pl.visibility = [&](const Vec3& o, const Vec3& dir, float maxd) {
    const double d = std::sqrt(std::pow(0.5 - o[0], 2) + std::pow(0.5 - o[1], 2) + std::pow(1.0 - o[2], 2));
    if (std::abs(maxd - d) > 1e-5 || std::abs(dir[2] - 1.0 / d) > 1e-5) ++bad_calls;
    return 0.25f;
  };
  const std::vector<float> sp = lambert_term(mc, pl, pool);
  EXPECT_EQ(bad_calls.load(), 0);
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const Vec3& p = mc.positions()[i];
    const double d = std::sqrt(std::pow(0.5 - p[0], 2) + std::pow(0.5 - p[1], 2) + 1.0);
    EXPECT_NEAR(sp[i], 0.25 / d, 1e-6) << i;  // 0.25 · (n·l = 1/d)
  }
}

TEST(Brightness, SameBytesForAnyThreadCount) {
  const TriangleMesh m = grid_mesh(30, 1.0f, true, 0.1f);
  const MeshColors mc = MeshColors::from_spacing(m, 0.004f);
  ASSERT_GT(mc.sample_count(), 20000u);
  Lighting light;
  light.directional.push_back({{0.3f, -0.2f, -1.0f}, 0.9f, [](const Vec3& p) { return 0.5f + 0.5f * std::sin(40 * p[0]); }});
  light.points.push_back({{0.2f, 0.7f, 0.5f}, 0.05f, true});
  light.visibility = [](const Vec3& o, const Vec3&, float) { return std::cos(17.0f * o[0] * o[1]) > 0 ? 1.0f : 0.3f; };
  std::vector<float> ref;
  for (int threads : {1, 2, 3, 5}) {
    ThreadPool pool(threads);
    const std::vector<float> s = initialise_brightness(mc, ShadingCurve::smooth(), light, pool);
    if (ref.empty()) {
      ref = s;
      continue;
    }
    ASSERT_EQ(s.size(), ref.size());
    EXPECT_EQ(std::memcmp(s.data(), ref.data(), s.size() * sizeof(float)), 0) << threads << " threads";
  }
  // Not trivially constant.
  EXPECT_GT(*std::max_element(ref.begin(), ref.end()), *std::min_element(ref.begin(), ref.end()) + 0.3f);
}

TEST(Brightness, RejectsBadLights) {
  const TriangleMesh m = grid_mesh(2, 1.0f, false);
  const MeshColors mc = MeshColors::from_spacing(m, 0.5f);
  ThreadPool pool(1);
  Lighting l;
  l.directional.push_back({{0, 0, 0}, 1.0f, {}});
  expect_error([&] { lambert_term(mc, l, pool); }, {"directional light 1", "direction"});
  l.directional[0] = {{0, 0, -1}, -1.0f, {}};
  expect_error([&] { lambert_term(mc, l, pool); }, {"intensity"});
  l.directional.clear();
  l.points.push_back({{0, 0, 1}, std::numeric_limits<float>::quiet_NaN(), true});
  expect_error([&] { lambert_term(mc, l, pool); }, {"point light 1"});
}

// ---------------------------------------------------------------------------------------
// The brightness file

TEST(BrightnessFile, RoundTripIsBitExact) {
  test::TempDir dir;
  const TriangleMesh m = grid_mesh(10, 1.0f, true, 0.05f);
  MeshColors mc = MeshColors::from_spacing(m, 0.02f);
  fill_random(mc, 51);
  mc.set_value(0, 0.0f);
  mc.set_value(1, 1.0f);
  mc.set_value(2, std::nextafter(0.0f, 1.0f));  // a denormal survives
  const std::string path = dir.file("edit.cbrt");
  save_brightness(path, mc);
  const std::string bytes = test::read_file(path);
  EXPECT_EQ(bytes.size(), 64 + 4 * mc.face_count() + 4 * mc.sample_count());
  EXPECT_EQ(bytes.substr(0, 8), std::string("CHIBRT\r\n"));
  EXPECT_EQ(bytes[8], 2);  // version 2, little-endian
  double spacing = -1;
  std::memcpy(&spacing, bytes.data() + 48, 8);
  EXPECT_EQ(spacing, 0.0);  // not recorded by the two-argument save
  const MeshColors back = load_brightness(path, m);
  EXPECT_EQ(back.face_resolutions(), mc.face_resolutions());
  ASSERT_EQ(back.sample_count(), mc.sample_count());
  EXPECT_EQ(std::memcmp(back.values().data(), mc.values().data(), mc.sample_count() * 4), 0);
  EXPECT_EQ(back.lookup(5, {0.2f, 0.3f, 0.5f}), mc.lookup(5, {0.2f, 0.3f, 0.5f}));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"edit.cbrt"});  // no temporary left
}

TEST(BrightnessFile, RejectsAnotherMesh) {
  test::TempDir dir;
  const TriangleMesh m = grid_mesh(6, 1.0f, true);
  MeshColors mc = MeshColors::from_spacing(m, 0.05f);
  fill_random(mc, 52);
  const std::string path = dir.file("a.cbrt");
  save_brightness(path, mc);
  TriangleMesh moved = m;
  moved.vertices[3][2] += 1e-3f;  // same counts, different positions
  expect_error([&] { load_brightness(path, moved); }, {path, "different mesh", "49 vertices, 72 triangles"});
  TriangleMesh other = grid_mesh(7, 1.0f, true);
  expect_error([&] { load_brightness(path, other); }, {path, "different mesh", "64 vertices"});
  TriangleMesh reindexed = m;
  std::swap(reindexed.triangles[0], reindexed.triangles[1]);
  expect_error([&] { load_brightness(path, reindexed); }, {path, "different mesh"});
  // UVs are not part of the fingerprint (textures can change).
  TriangleMesh with_uv = m;
  with_uv.uvs.assign(m.vertices.size(), {0.5f, 0.5f});
  EXPECT_NO_THROW(load_brightness(path, with_uv));
}

TEST(BrightnessFile, RejectsDamagedFiles) {
  test::TempDir dir;
  const TriangleMesh m = grid_mesh(6, 1.0f, true);
  MeshColors mc = MeshColors::from_spacing(m, 0.05f);
  fill_random(mc, 53);
  const std::string good = dir.file("good.cbrt");
  save_brightness(good, mc);
  const std::string bytes = test::read_file(good);
  auto variant = [&](const std::string& name, const std::string& content) {
    const std::string p = dir.file(name);
    test::write_file(p, content);
    return p;
  };
  const std::string cut = variant("cut.cbrt", bytes.substr(0, bytes.size() - 5));
  expect_error([&] { load_brightness(cut, m); }, {cut, "truncated"});
  const std::string tiny = variant("tiny.cbrt", bytes.substr(0, 20));
  expect_error([&] { load_brightness(tiny, m); }, {tiny, "truncated"});
  const std::string longer = variant("long.cbrt", bytes + "x");
  expect_error([&] { load_brightness(longer, m); }, {longer, "unexpected bytes"});
  for (std::size_t at : {std::size_t(50), bytes.size() / 2, bytes.size() - 20, bytes.size() - 1}) {
    std::string flipped = bytes;
    flipped[at] = char(flipped[at] ^ 0x10);
    const std::string p = variant("flip" + std::to_string(at) + ".cbrt", flipped);
    expect_error([&] { load_brightness(p, m); }, {p, "corrupted"});
  }
  std::string magic = bytes;
  magic[0] = 'X';
  const std::string pm = variant("magic.cbrt", magic);
  expect_error([&] { load_brightness(pm, m); }, {pm, "magic"});
  std::string version = bytes;
  version[8] = 3;
  const std::string pv = variant("version.cbrt", version);
  expect_error([&] { load_brightness(pv, m); }, {pv, "version 3", "versions 1 and 2"});
  // A bad spacing field (negative) with a valid checksum.
  std::string spacing = bytes.substr(0, bytes.size() - 8);
  const double minus = -1.0;
  std::memcpy(spacing.data() + 48, &minus, 8);
  const std::uint64_t sum = fnv1a64(spacing);
  spacing.append(reinterpret_cast<const char*>(&sum), 8);
  const std::string ps = variant("spacing.cbrt", spacing);
  expect_error([&] { load_brightness(ps, m); }, {ps, "spacing"});
  expect_error([&] { save_brightness(dir.file("s.cbrt"), mc, mc.fingerprint(), -2.0); }, {"s.cbrt", "spacing"});
  const std::string missing = dir.file("none.cbrt");
  expect_error([&] { load_brightness(missing, m); }, {missing, "no such file"});
  expect_error([&] { save_brightness(dir.file("no/such/dir/x.cbrt"), mc); }, {"x.cbrt"});
}

namespace {

// A version 1 file exactly as the old writer laid it out: 48-byte header (no spacing
// field), the fingerprint of the mesh it was given, resolutions, values, checksum.
std::string v1_bytes(const MeshColors& mc, const MeshFingerprint& fp) {
  std::string out("CHIBRT\r\n", 8);
  auto put = [&](auto v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(std::uint32_t(1));
  put(std::uint32_t(1));
  put(fp.vertices);
  put(fp.triangles);
  put(fp.hash);
  put(std::uint64_t(mc.sample_count()));
  out.append(reinterpret_cast<const char*>(mc.face_resolutions().data()), 4 * mc.face_count());
  out.append(reinterpret_cast<const char*>(mc.values().data()), 4 * mc.sample_count());
  put(fnv1a64(out));
  return out;
}

TriangleMesh moved_copy(const TriangleMesh& m, float dx, float k) {
  TriangleMesh out = m;
  for (auto& v : out.vertices) v = {v[0] * k + dx, v[2] * k, -v[1] * k + 0.5f};  // scale, rotate 90° about x, move
  return out;
}

}  // namespace

TEST(BrightnessFile, Version1FilesStillLoad) {
  test::TempDir dir;
  const TriangleMesh placed = grid_mesh(6, 1.0f, true);
  MeshColors mc = MeshColors::from_spacing(placed, 0.05f);
  fill_random(mc, 54);
  const std::string path = dir.file("old.cbrt");
  test::write_file(path, v1_bytes(mc, mesh_fingerprint(placed)));
  // Alone, and as the placed mesh of an object whose own mesh is elsewhere: version 1
  // names the mesh as placed.
  const MeshColors a = load_brightness(path, placed);
  const TriangleMesh object = moved_copy(placed, -3.0f, 0.5f);
  const MeshColors b = load_brightness(path, object, placed);
  for (const MeshColors* back : {&a, &b}) {
    EXPECT_EQ(back->face_resolutions(), mc.face_resolutions());
    EXPECT_EQ(back->values(), mc.values());
    EXPECT_EQ(back->lookup(7, {0.2f, 0.3f, 0.5f}), mc.lookup(7, {0.2f, 0.3f, 0.5f}));
  }
  // Placed elsewhere, a version 1 file is refused (it names the old placement).
  expect_error([&] { load_brightness(path, placed, object); }, {path, "different mesh", "version 1"});
}

TEST(BrightnessFile, Version2SurvivesMovingTheObject) {
  test::TempDir dir;
  const TriangleMesh object = grid_mesh(6, 1.0f, true);
  const TriangleMesh placed = moved_copy(object, 2.0f, 3.0f);
  MeshColors mc = MeshColors::from_resolutions(placed, MeshColors::spacing_resolutions(object, 0.05f));
  fill_random(mc, 55);
  const std::string path = dir.file("new.cbrt");
  save_brightness(path, mc, mesh_fingerprint(object), 0.05);
  const std::string bytes = test::read_file(path);
  double spacing = 0;
  std::memcpy(&spacing, bytes.data() + 48, 8);
  EXPECT_EQ(spacing, 0.05);
  // Any other placement of the same object-space mesh takes it, values bit for bit.
  for (const TriangleMesh& there : {placed, object, moved_copy(object, -7.0f, 0.25f)}) {
    const MeshColors back = load_brightness(path, object, there);
    EXPECT_EQ(back.face_resolutions(), mc.face_resolutions());
    EXPECT_EQ(back.values(), mc.values());
    EXPECT_EQ(back.lookup(3, {0.6f, 0.1f, 0.3f}), mc.lookup(3, {0.6f, 0.1f, 0.3f}));
  }
  // Another mesh is still refused.
  TriangleMesh other = object;
  other.vertices[4][1] += 1e-3f;
  expect_error([&] { load_brightness(path, other, moved_copy(other, 2.0f, 3.0f)); }, {path, "different mesh"});
  expect_error([&] { load_brightness(path, grid_mesh(7, 1.0f, true)); }, {path, "different mesh", "64 vertices"});
}

TEST(BrightnessFile, RoundTripOnTheBunny) {
  CHIARO_REQUIRE_SHARED_DATA(data);
  const std::string path = data + "/meshes/odedstein_bunny.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const TriangleMesh m = load_mesh(path);
  MeshColors mc = MeshColors::from_spacing(m, 0.01f * float(std::sqrt(m.area())));
  ThreadPool pool(2);
  Lighting light;
  light.directional.push_back({{-0.3f, -1.0f, -0.5f}, 1.0f, {}});
  mc.set_values(initialise_brightness(mc, ShadingCurve::smooth(), light, pool));
  apply_dab(mc, {}, mc.positions()[0], 0.05f * float(std::sqrt(m.area())), BrushMode::Decrease, 0.4f, 0.8f);
  test::TempDir dir;
  save_brightness(dir.file("bunny.cbrt"), mc);
  const MeshColors back = load_brightness(dir.file("bunny.cbrt"), m);
  EXPECT_EQ(back.values(), mc.values());
  check_shared_edges(back, 2000);
}

// ---------------------------------------------------------------------------------------
// The HSV post step

TEST(MaterialHsv, ConversionByHand) {
  Hsv h = rgb_to_hsv({0.2f, 0.4f, 0.8f});
  EXPECT_NEAR(h.h, 220.0f, 1e-4f);  // 60·((0.2 − 0.4)/0.6 + 4)
  EXPECT_NEAR(h.s, 0.75f, 1e-6f);
  EXPECT_EQ(h.v, 0.8f);
  h = rgb_to_hsv({1.0f, 0.0f, 0.0f});
  EXPECT_EQ(h.h, 0.0f);
  EXPECT_EQ(h.s, 1.0f);
  h = rgb_to_hsv({0.0f, 0.5f, 0.5f});
  EXPECT_NEAR(h.h, 180.0f, 1e-4f);
  h = rgb_to_hsv({0.6f, 0.2f, 0.4f});  // magenta side: 60·((0.2 − 0.4)/0.4 mod 6) = 330
  EXPECT_NEAR(h.h, 330.0f, 1e-4f);
  h = rgb_to_hsv({0.3f, 0.3f, 0.3f});
  EXPECT_EQ(h.s, 0.0f);
  for (const Rgb& c : {Rgb{0.2f, 0.4f, 0.8f}, Rgb{0.9f, 0.1f, 0.5f}, Rgb{0.3f, 0.7f, 0.1f}, Rgb{0.6f, 0.2f, 0.4f}}) {
    const Rgb back = hsv_to_rgb(rgb_to_hsv(c));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], c[k], 1e-6f);
  }
}

TEST(MaterialHsv, PullsValueTowardsBrightness) {
  Image img(4, 1, 4);
  const float px[4][4] = {{0.2f, 0.4f, 0.8f, 0.9f}, {0.5f, 0.5f, 0.5f, 1.0f}, {0, 0, 0, 0.5f}, {0.1f, 0.2f, 0.05f, 1}};
  for (int x = 0; x < 4; ++x) {
    for (int c = 0; c < 4; ++c) img.at(x, 0, c) = px[x][c];
  }
  Image s(4, 1, 1);
  s.at(0, 0) = 0.3f;  // |0.8 − 0.3| = 0.5 > 0.2: V' = 0.8 − 0.5·0.5 = 0.55
  s.at(1, 0) = 0.6f;  // |0.5 − 0.6| = 0.1 ≤ 0.2: unchanged
  s.at(2, 0) = 1.0f;  // black: V' = 0.5, a grey
  s.at(3, 0) = 0.9f;  // V = 0.2: V' = 0.2 + 0.7·0.5 = 0.55, scale 2.75
  Image a = img;
  EXPECT_EQ(hsv_adjust(a, s, 0.2f, 50.0f), 3u);
  const float want[4][4] = {{0.1375f, 0.275f, 0.55f, 0.9f},
                            {0.5f, 0.5f, 0.5f, 1.0f},
                            {0.5f, 0.5f, 0.5f, 0.5f},
                            {0.275f, 0.55f, 0.1375f, 1.0f}};
  for (int x = 0; x < 4; ++x) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(a.at(x, 0, c), want[x][c], 1e-6f) << x << "," << c;
  }
  EXPECT_EQ(rgb_to_hsv({a.at(0, 0, 0), a.at(0, 0, 1), a.at(0, 0, 2)}).h, rgb_to_hsv({0.2f, 0.4f, 0.8f}).h);
  // percent 100 lands on s; percent 0 or threshold 1 changes nothing.
  Image b = img;
  hsv_adjust(b, s, 0.0f, 100.0f);
  EXPECT_NEAR(std::max({b.at(3, 0, 0), b.at(3, 0, 1), b.at(3, 0, 2)}), 0.9f, 1e-6f);
  Image c = img;
  hsv_adjust(c, s, 0.0f, 0.0f);
  EXPECT_EQ(c.pixels, img.pixels);
  Image d = img;
  EXPECT_EQ(hsv_adjust(d, s, 1.0f, 50.0f), 0u);
  EXPECT_EQ(d.pixels, img.pixels);
}

TEST(MaterialHsv, RejectsBadParameters) {
  Image img(2, 2, 3, 0.5f), s(2, 2, 1, 0.5f);
  expect_error([&] { hsv_adjust(img, s, -0.1f, 50); }, {"threshold"});
  expect_error([&] { hsv_adjust(img, s, 1.5f, 50); }, {"threshold"});
  expect_error([&] { hsv_adjust(img, s, 0.1f, 101); }, {"percentage"});
  expect_error([&] { hsv_adjust(img, s, 0.1f, -1); }, {"percentage"});
  Image small(1, 2, 1, 0.5f);
  expect_error([&] { hsv_adjust(img, small, 0.1f, 50); }, {"1x2"});
  Image grey(2, 2, 1, 0.5f);
  expect_error([&] { hsv_adjust(grey, s, 0.1f, 50); }, {"RGB"});
}

TEST(Brush, FalloffShapes) {
  // w(d) by hand at d = r/2 and r/4: smooth (1 - q^2)^2, linear 1 - q, constant 1; 0 at d >= r.
  EXPECT_NEAR(brush_falloff(0.05f, 0.1f, BrushFalloff::Smooth), 0.5625f, 1e-7f);
  EXPECT_NEAR(brush_falloff(0.025f, 0.1f, BrushFalloff::Smooth), 0.87890625f, 1e-6f);
  EXPECT_NEAR(brush_falloff(0.05f, 0.1f, BrushFalloff::Linear), 0.5f, 1e-7f);
  EXPECT_NEAR(brush_falloff(0.025f, 0.1f, BrushFalloff::Linear), 0.75f, 1e-7f);
  EXPECT_EQ(brush_falloff(0.05f, 0.1f, BrushFalloff::Constant), 1.0f);
  EXPECT_EQ(brush_falloff(0.0999f, 0.1f, BrushFalloff::Constant), 1.0f);
  for (BrushFalloff f : {BrushFalloff::Smooth, BrushFalloff::Linear, BrushFalloff::Constant}) {
    EXPECT_EQ(brush_falloff(0.0f, 0.1f, f), 1.0f);
    EXPECT_EQ(brush_falloff(0.1f, 0.1f, f), 0.0f);
    EXPECT_EQ(brush_falloff(0.2f, 0.1f, f), 0.0f);
    EXPECT_EQ(parse_brush_falloff(brush_falloff_name(f)), f);
  }
  EXPECT_EQ(brush_falloff(0.05f, 0.1f), brush_falloff(0.05f, 0.1f, BrushFalloff::Smooth));  // the default
  EXPECT_THROW(parse_brush_falloff("gaussian"), Error);
}

TEST(Brush, DabsFollowTheirFalloff) {
  const TriangleMesh m = grid_mesh(8, 1.0f, false);
  const Vec3 centre{0.5f, 0.5f, 0.0f};
  const float radius = 0.1f, amount = 0.3f, alpha = 0.5f;
  for (BrushFalloff f : {BrushFalloff::Smooth, BrushFalloff::Linear, BrushFalloff::Constant}) {
    MeshColors mc = MeshColors::from_spacing(m, 0.01f);
    std::fill(mc.values().begin(), mc.values().end(), 0.25f);
    const std::size_t changed = apply_dab(mc, {}, centre, radius, BrushMode::Increase, amount, alpha, f);
    std::size_t inside = 0;
    for (std::size_t i = 0; i < mc.sample_count(); ++i) {
      const double d = std::sqrt(double(dist2f(mc.positions()[i], centre)));
      if (d * d < double(radius) * radius) {
        ++inside;
        const double q = d / radius;
        const double w = f == BrushFalloff::Smooth ? (1 - q * q) * (1 - q * q) : f == BrushFalloff::Linear ? 1 - q : 1.0;
        EXPECT_NEAR(mc.value(i), 0.25 + alpha * w * amount, 2e-6) << brush_falloff_name(f) << " sample " << i;
      } else {
        EXPECT_EQ(mc.value(i), 0.25f);
      }
    }
    EXPECT_GT(inside, 200u);
    // a constant falloff moves every sample inside by amount * alpha: all of them change
    if (f == BrushFalloff::Constant) {
      EXPECT_EQ(changed, inside);
    }
  }
}
