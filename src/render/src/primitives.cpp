// Procedural meshes and the built-in demo scene.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "chiaro/core/math.h"
#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "chiaro/render/scene.h"

namespace chiaro::render {

namespace {


void append(TriangleMesh& out, const TriangleMesh& part) {
  const auto base = std::uint32_t(out.vertices.size());
  out.vertices.insert(out.vertices.end(), part.vertices.begin(), part.vertices.end());
  out.normals.insert(out.normals.end(), part.normals.begin(), part.normals.end());
  out.uvs.insert(out.uvs.end(), part.uvs.begin(), part.uvs.end());
  for (const auto& t : part.triangles) out.triangles.push_back({base + t[0], base + t[1], base + t[2]});
}

// One quad with corner `o` and edges `a`, `b` (normal along a x b).
void add_quad(TriangleMesh& m, Vec3 o, Vec3 a, Vec3 b) {
  const auto base = std::uint32_t(m.vertices.size());
  const Vec3 n = normalize(cross(a, b));
  const Vec3 corners[4] = {o, o + a, o + a + b, o + b};
  const Vec2 uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 4; ++i) {
    m.vertices.push_back({corners[i].x, corners[i].y, corners[i].z});
    m.normals.push_back({n.x, n.y, n.z});
    m.uvs.push_back(uv[i]);
  }
  m.triangles.push_back({base, base + 1, base + 2});
  m.triangles.push_back({base, base + 2, base + 3});
}

TriangleMesh box_mesh() {
  TriangleMesh m;
  const float h = 0.5f;
  add_quad(m, {-h, -h, h}, {1, 0, 0}, {0, 1, 0});    // +z
  add_quad(m, {h, -h, -h}, {-1, 0, 0}, {0, 1, 0});   // -z
  add_quad(m, {h, -h, h}, {0, 0, -1}, {0, 1, 0});    // +x
  add_quad(m, {-h, -h, -h}, {0, 0, 1}, {0, 1, 0});   // -x
  add_quad(m, {-h, h, h}, {1, 0, 0}, {0, 0, -1});    // +y
  add_quad(m, {-h, -h, -h}, {1, 0, 0}, {0, 0, 1});   // -y
  return m;
}

// A surface of revolution about y through the profile (radius, height), closed at either
// end whose radius is 0.
TriangleMesh lathe_mesh(const std::vector<Vec2>& profile, int segments) {
  TriangleMesh m;
  const int rows = int(profile.size());
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j <= segments; ++j) {
      const float a = 2 * kPiF * float(j) / float(segments);
      m.vertices.push_back({profile[i][0] * std::cos(a), profile[i][1], -profile[i][0] * std::sin(a)});
      m.uvs.push_back({float(j) / float(segments), float(i) / float(rows - 1)});
    }
  }
  const auto stride = std::uint32_t(segments + 1);
  for (int i = 0; i + 1 < rows; ++i) {
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t a = std::uint32_t(i) * stride + std::uint32_t(j), b = a + 1, c = a + stride, d = c + 1;
      if (profile[i][0] > 0) m.triangles.push_back({a, b, d});
      if (profile[i + 1][0] > 0) m.triangles.push_back({a, d, c});
    }
  }
  ensure_normals(m);
  // The seam column (j = 0 and j = segments) holds two copies of each vertex: average them
  // so the surface is smooth across it.
  for (int i = 0; i < rows; ++i) {
    auto& n0 = m.normals[std::size_t(i) * stride];
    auto& n1 = m.normals[std::size_t(i) * stride + segments];
    Vec3 n = normalize(Vec3{n0[0] + n1[0], n0[1] + n1[1], n0[2] + n1[2]});
    n0 = n1 = {n.x, n.y, n.z};
  }
  return m;
}

TriangleMesh sphere_mesh(float radius, Vec3 centre, int segments) {
  std::vector<Vec2> profile;
  const int rings = segments / 2;
  for (int i = 0; i <= rings; ++i) {
    const float t = kPiF * float(i) / float(rings);  // from the bottom pole up
    profile.push_back({radius * std::sin(t), centre.y - radius * std::cos(t)});
  }
  TriangleMesh m = lathe_mesh(profile, segments);
  for (std::size_t k = 0; k < m.vertices.size(); ++k) {
    m.vertices[k][0] += centre.x;
    m.vertices[k][2] += centre.z;
    const Vec3 n = normalize(Vec3{m.vertices[k][0] - centre.x, m.vertices[k][1] - centre.y, m.vertices[k][2] - centre.z});
    m.normals[k] = {n.x, n.y, n.z};
  }
  return m;
}

// Catmull-Rom resampling of a profile, `steps` points per span.
std::vector<Vec2> smooth_profile(const std::vector<Vec2>& p, int steps) {
  std::vector<Vec2> out;
  const int n = int(p.size());
  for (int i = 0; i + 1 < n; ++i) {
    const auto& p0 = p[std::max(i - 1, 0)];
    const auto& p1 = p[i];
    const auto& p2 = p[i + 1];
    const auto& p3 = p[std::min(i + 2, n - 1)];
    for (int s = 0; s < steps; ++s) {
      const float t = float(s) / float(steps), t2 = t * t, t3 = t2 * t;
      Vec2 q{};
      for (int k = 0; k < 2; ++k) {
        q[k] = 0.5f * (2 * p1[k] + (-p0[k] + p2[k]) * t + (2 * p0[k] - 5 * p1[k] + 4 * p2[k] - p3[k]) * t2 +
                       (-p0[k] + 3 * p1[k] - 3 * p2[k] + p3[k]) * t3);
      }
      q[0] = std::max(q[0], 0.0f);
      out.push_back(q);
    }
  }
  out.push_back(p.back());
  return out;
}

TriangleMesh statue_mesh() {
  TriangleMesh m;
  // Pedestal: a plinth and a cap.
  TriangleMesh plinth = box_mesh();
  for (auto& v : plinth.vertices) v = {v[0] * 0.9f, v[1] * 0.3f + 0.15f, v[2] * 0.9f};
  append(m, plinth);
  TriangleMesh cap = box_mesh();
  for (auto& v : cap.vertices) v = {v[0] * 0.75f, v[1] * 0.08f + 0.34f, v[2] * 0.75f};
  append(m, cap);
  // A draped figure: a lathe body with hips, waist, chest and shoulders, and a head.
  const std::vector<Vec2> body = {
      {0.0f, 0.38f},  {0.30f, 0.38f}, {0.33f, 0.50f}, {0.27f, 0.70f}, {0.22f, 0.90f}, {0.20f, 1.05f},
      {0.26f, 1.25f}, {0.33f, 1.45f}, {0.34f, 1.58f}, {0.24f, 1.68f}, {0.10f, 1.76f}, {0.09f, 1.84f},
      {0.0f, 1.86f}};
  append(m, lathe_mesh(smooth_profile(body, 6), 72));
  append(m, sphere_mesh(0.17f, {0.0f, 1.98f, 0.02f}, 48));
  // A ring about the waist catches the light and casts a curved shadow.
  const std::vector<Vec2> ring = {{0.20f, 0.99f}, {0.245f, 1.0f}, {0.25f, 1.04f}, {0.21f, 1.05f}};
  TriangleMesh band = lathe_mesh(ring, 72);
  append(m, band);
  return m;
}

TriangleMesh plane_mesh() {
  TriangleMesh m;
  add_quad(m, {-0.5f, 0, 0.5f}, {1, 0, 0}, {0, 0, -1});
  return m;
}

Vec3 srgb(float r, float g, float b) { return {srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b)}; }

}  // namespace

void ensure_normals(TriangleMesh& mesh) {
  if (mesh.normals.size() == mesh.vertices.size()) return;
  std::vector<Vec3> acc(mesh.vertices.size());
  auto v3 = [&](std::uint32_t i) { return Vec3{mesh.vertices[i][0], mesh.vertices[i][1], mesh.vertices[i][2]}; };
  for (const auto& t : mesh.triangles) {
    const Vec3 n = cross(v3(t[1]) - v3(t[0]), v3(t[2]) - v3(t[0]));  // length = 2 * area
    for (auto i : t) acc[i] += n;
  }
  mesh.normals.resize(mesh.vertices.size());
  for (std::size_t i = 0; i < acc.size(); ++i) {
    const Vec3 n = normalize(acc[i]);
    mesh.normals[i] = {n.x, n.y, n.z};
  }
}

TriangleMesh primitive_mesh(const std::string& name) {
  if (name == "plane") return plane_mesh();
  if (name == "box") return box_mesh();
  if (name == "sphere") return sphere_mesh(0.5f, {0, 0, 0}, 64);
  if (name == "statue") return statue_mesh();
  throw Error("unknown primitive '" + name + "' (known: plane, box, sphere, statue)");
}

Scene builtin_scene() {
  Scene s;
  s.path = "built-in";
  SceneObject ground;
  ground.name = "ground";
  ground.source = "primitive:plane";
  ground.mesh = plane_mesh();
  for (auto& v : ground.mesh.vertices) v = {v[0] * 40.0f, v[1], v[2] * 40.0f};
  ground.material.albedo = srgb(0.62f, 0.59f, 0.53f);
  s.objects.push_back(std::move(ground));
  SceneObject statue;
  statue.name = "statue";
  statue.source = "primitive:statue";
  statue.mesh = statue_mesh();
  statue.material.albedo = srgb(0.88f, 0.85f, 0.80f);
  s.objects.push_back(std::move(statue));
  SceneObject urn;
  urn.name = "sphere";
  urn.source = "primitive:sphere";
  urn.mesh = sphere_mesh(0.32f, {1.15f, 0.32f, 0.75f}, 64);
  urn.material.albedo = srgb(0.70f, 0.38f, 0.27f);
  s.objects.push_back(std::move(urn));
  // A second figure in the interpolative material (brightness picks its colour between
  // a deep blue shade, a terracotta middle tone and a pale yellow highlight).
  SceneObject figure;
  figure.name = "figure";
  figure.source = "primitive:statue";
  figure.mesh = statue_mesh();
  for (auto& v : figure.mesh.vertices) v = {v[0] * 0.75f - 1.5f, v[1] * 0.75f, v[2] * 0.75f + 0.9f};
  InterpolativeMaterial im;
  im.colours = {Rgb{0.17f, 0.18f, 0.38f}, Rgb{0.78f, 0.45f, 0.31f}, Rgb{1.0f, 0.93f, 0.68f}};
  im.curve = ShadingCurve::smooth();
  prepare_interpolative(im, figure.mesh, "built-in scene: figure");
  figure.material.interpolative = std::move(im);
  s.objects.push_back(std::move(figure));

  s.sun.direction = normalize(Vec3{-0.45f, 1.0f, 0.35f});
  s.sun.colour = srgb(1.0f, 0.96f, 0.90f);
  s.sun.intensity = 3.14159265f;  // (the float nearest pi)
  s.sun.angular_diameter = float(kSunAngularDiameter);
  s.sun.centre = {0.2f, 0.6f, 0.2f};
  s.sun.plane_width = 8.0f;  // as examples/soften.toml's plane_width
  s.sun.plane_given = true;
  s.sun.up = {0, 0, -1};
  s.sun.gobo.wrap = GoboControls::Wrap::Black;  // beyond the canopy's plane: shade
  s.ambient.sky = {0.09f, 0.11f, 0.15f};
  s.ambient.ground = {0.05f, 0.045f, 0.04f};

  Camera main;
  main.name = "main";
  main.position = {3.0f, 3.1f, 3.9f};
  main.forward = normalize(Vec3{0.15f, 0.8f, 0.2f} - main.position);
  main.up = {0, 1, 0};
  main.fov = 36.0f;
  s.cameras.push_back(main);
  s.render.width = 960;
  s.render.height = 540;
  s.render.spp = 4;
  s.render.seed = 1;
  s.render.camera = "main";
  return s;
}

}  // namespace chiaro::render
