// chiaro-studio — the Material tab (see material_view.h).
#define GL_GLEXT_PROTOTYPES 1
#include "material_view.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/math.h"
#include "chiaro/material/shading_curve.h"
#include "chiaro/studio/culling.h"
#include "gl_util.h"

namespace chiaro::studio_app {

using nlohmann::json;
using Mv = studio::MaterialView;

namespace {

constexpr int kLut = 256;
constexpr float kNear = 0.02f, kFar = 500.0f;  ///< the viewport's depth range

// The painted object: the brightness s is interpolated per vertex (it is linear inside each
// lattice cell anyway) and the tone colours, textures and the HSV step are applied per
// fragment (a scalar varying: software GL's triangle setup pays per varying). The other
// objects are shaded per vertex (Gouraud). Tried and measured slower under llvmpipe
// (bench/RESULTS.md, "Follow-up: the redraw"): the brightness reconstructed per fragment from each
// face's lattice (one triangle per face, but texel fetches made the frame 1.4x slower); f_s
// as an extra vertex attribute computed on the CPU; a flush after the painted object.
const char* kPaintedVertex = R"(
layout(location = 0) in vec3 pos;
layout(location = 2) in float lam;
layout(location = 3) in float edited;
#if TEXTURED
layout(location = 4) in vec2 uv;
out vec2 v_uv;
#endif
uniform mat4 mvp;
uniform int mode;        // 0 edited, 1 default, 2 lambert
uniform int has_edits;
uniform float lut[256];  // the shading curve f_s at x = i / 255
out float v_s;
float curve(float x) {
  float f = clamp(x, 0.0, 1.0) * 255.0;
  int i = int(floor(f));
  int j = min(i + 1, 255);
  return mix(lut[i], lut[j], f - float(i));
}
void main() {
  gl_Position = mvp * vec4(pos, 1.0);
  v_s = mode == 2 ? 0.05 + lam : (mode == 0 && has_edits == 1) ? edited : curve(lam);
#if TEXTURED
  v_uv = uv;
#endif
}
)";

// The tone colours as InterpolativeMaterial::colour (each tone's texture multiplies its
// colour, sampled as texture_rgb: bilinear, repeating, v up), then the HSV step as hsv_adjust.
const char* kPaintedFragment = R"(
in float v_s;
#if TEXTURED
in vec2 v_uv;
uniform sampler2D tex_dim, tex_mid, tex_high;
uniform ivec3 has_tex;
#endif
uniform vec3 dim, mid, high;
uniform float hsv_threshold, hsv_percent;
out vec4 colour;
float srgb(float c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }
float lin(float c) { return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4); }
void main() {
  vec3 d = dim, m = mid, h = high;
#if TEXTURED
  vec2 t = vec2(v_uv.x, 1.0 - v_uv.y);
  if (has_tex.x == 1) d *= texture(tex_dim, t).rgb;
  if (has_tex.y == 1) m *= texture(tex_mid, t).rgb;
  if (has_tex.z == 1) h *= texture(tex_high, t).rgb;
#endif
  float s = v_s;
#if LAMBERT  // plain Lambert with the moderate colour (s = ambient + L)
  vec3 c = vec3(srgb(lin(m.r) * s), srgb(lin(m.g) * s), srgb(lin(m.b) * s));
#else
  vec3 c = s < 0.5 ? 2.0 * (d * (0.5 - s) + m * s) : 2.0 * (m * (1.0 - s) + h * (s - 0.5));
#if HSV
  float v = max(c.r, max(c.g, c.b));
  float w = v - (v - s) * hsv_percent / 100.0;
  vec3 a = v > 0.0 ? c * (w / v) : vec3(w);
  c = abs(v - s) > hsv_threshold ? a : c;
#endif
#endif
  colour = vec4(c, 1.0);
}
)";

// The other objects: their albedo lit by the sun, per vertex.
const char* kPlainVertex = R"(
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
uniform mat4 mvp;
uniform vec3 albedo, sun;
out vec3 v_c;
float srgb(float c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }
void main() {
  gl_Position = mvp * vec4(pos, 1.0);
  vec3 c = albedo * (0.08 + max(dot(normalize(nrm), sun), 0.0));
  v_c = vec3(srgb(c.r), srgb(c.g), srgb(c.b));
}
)";

const char* kPlainFragment = R"(
in vec3 v_c;
out vec4 colour;
void main() { colour = vec4(v_c, 1.0); }
)";

using Mat4 = std::array<float, 16>;  // column-major

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
      r[c * 4 + rr] = s;
    }
  return r;
}

/// The projection and view of a render camera for a w x h image: the same rays as
/// render::camera_view (pixel (x, y) from the top-left corner).
Mat4 camera_matrix(const render::Camera& cam, int w, int h, float near_z, float far_z) {
  const render::View v = render::camera_view(cam, w, h);
  Mat4 view{v.right.x, v.up.x, -v.forward.x, 0, v.right.y, v.up.y, -v.forward.y, 0,
            v.right.z, v.up.z, -v.forward.z, 0, -chiaro::dot(v.right, v.position), -chiaro::dot(v.up, v.position),
            chiaro::dot(v.forward, v.position), 1};
  Mat4 proj{};
  if (v.orthographic) {
    proj = {1 / (v.half_height * v.aspect), 0, 0, 0, 0, 1 / v.half_height, 0, 0, 0, 0, -2 / (far_z - near_z), 0,
            0, 0, -(far_z + near_z) / (far_z - near_z), 1};
  } else {
    proj = {1 / (v.half_height * v.aspect), 0, 0, 0, 0, 1 / v.half_height, 0, 0, 0, 0,
            -(far_z + near_z) / (far_z - near_z), -1, 0, 0, -2 * far_z * near_z / (far_z - near_z), 0};
  }
  return mul(proj, view);
}

}  // namespace

struct MaterialView::Gl {
  GLuint painted_program[8] = {};  ///< [textured | lambert << 1 | hsv << 2]
  GLuint plain_program = 0;
  GLuint fbo = 0, colour = 0, depth = 0;
  int fw = 0, fh = 0;
  struct Mesh {
    GLuint vao = 0, vbo = 0, vbo_e = 0, ebo = 0;
    GLsizei count = 0;
    GLsizei two_sided = 0;  ///< the first indices, drawn two-sided; the rest culled
    bool painted = false;
    chiaro::Rgb albedo{};
    std::shared_ptr<const studio::CullSafety> cull;  ///< its analysis (culling.h)
    std::vector<std::uint32_t> faces;  ///< a plain object's triangles, wound outwards
    std::vector<unsigned char> safe;   ///< per part, culled in the current order
    /// Per face, whether it is culled from the eye (usable, not two-sided, its part safe).
    bool culled(std::size_t f) const {
      return cull->usable() && !cull->two_sided()[f] && safe[cull->part_of()[f]];
    }
  };
  std::vector<Mesh> meshes;
  std::shared_ptr<const studio::MaterialGeometry> geometry;  ///< what the meshes were built from
  // The painted object's display vertices: the lattice points of every face, one per sample
  // (shared by the faces, as the samples are) and UV (a sample on a UV seam has one per side).
  std::vector<std::int64_t> sample_of;  ///< sample id, or -1: looked up
  std::vector<std::uint32_t> lookup_face;
  std::vector<chiaro::Vec3> lookup_b;
  std::vector<std::size_t> lookup_vertex;
  MeshColors layout;  ///< the samples, for lookups between an edge's knots
  std::vector<float> display;
  bool has_uv = false;
  // Its level of detail: each face drawn as its R x R lattice cells, or as one triangle where
  // that draws the same picture (choose_detail).
  std::vector<std::uint32_t> cells;       ///< every face's cells, 3 display vertices each
  std::vector<std::uint32_t> cell_first;  ///< per face, its first index in cells (faces + 1)
  std::vector<std::uint32_t> corners;     ///< per face, the display vertices of its corners
  std::vector<std::uint32_t> lattice;     ///< every face's lattice points' display vertices, row by row
  std::vector<std::uint32_t> lattice_first;  ///< per face, its first entry in lattice (faces + 1)
  std::vector<float> lambert_of;          ///< per display vertex, its Lambert term
  std::vector<float> shown;               ///< per display vertex, the brightness a view shows
  std::vector<unsigned char> coarse;      ///< per face, drawn as one triangle (the last choice)
  /// Per face with R = 2, its boundary lattice points c0, m01, c1, m12, c2, m20 (as wound in
  /// the mesh); per face with R > 1 and edge, the face across it if that one has points
  /// between the corners (R > 1), else -1. A coarse face borders only coarse faces, R = 1
  /// faces, or (itself R = 2) fine R = 2 faces whose shared midpoint it keeps, so that no
  /// edge gains a T-junction (software GL would leave pixel-sized cracks).
  std::vector<std::array<std::uint32_t, 6>> ring;
  std::vector<std::array<std::int64_t, 3>> across;
  std::vector<std::uint32_t> drawn;       ///< the painted object's index buffer as drawn
  std::size_t painted_mesh = ~std::size_t(0);
  std::size_t triangles = 0;  ///< every object's triangles as drawn in the last frame
  // The tones' textures, as last uploaded (held, so that a new image never reuses an address).
  GLuint tex[3] = {0, 0, 0};
  std::shared_ptr<const Image> tex_of[3];

  void release_meshes() {
    for (Mesh& m : meshes) {
      glDeleteVertexArrays(1, &m.vao);
      GLuint b[3] = {m.vbo, m.vbo_e, m.ebo};
      glDeleteBuffers(3, b);
    }
    meshes.clear();
  }
  ~Gl() {
    release_meshes();
    glDeleteTextures(3, tex);
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (colour) glDeleteTextures(1, &colour);
    if (depth) glDeleteRenderbuffers(1, &depth);
    for (GLuint p : painted_program)
      if (p) glDeleteProgram(p);
    if (plain_program) glDeleteProgram(plain_program);
  }
  /// The painted object's program for a view: one variant per case, so that the fragment
  /// shader has no branch (software GL runs both sides of a branch).
  GLuint program_for(bool textured, bool lambert, bool hsv) {
    GLuint& p = painted_program[(textured ? 1 : 0) | (lambert ? 2 : 0) | (hsv && !lambert ? 4 : 0)];
    if (!p) {
      const std::string prelude = std::string("#version 330 core\n#define TEXTURED ") + (textured ? "1" : "0") + "\n#define LAMBERT " +
                                  (lambert ? "1" : "0") + "\n#define HSV " + (hsv ? "1" : "0") + "\n";
      p = link_program("material view", prelude.c_str(), kPaintedVertex, kPaintedFragment);
    }
    if (!plain_program) plain_program = link_program("material view", "#version 330 core\n", kPlainVertex, kPlainFragment);
    return p;
  }
  void ensure_target(int w, int h) {
    if (fbo && fw == w && fh == h) return;
    if (!fbo) {
      glGenFramebuffers(1, &fbo);
      glGenTextures(1, &colour);
      glGenRenderbuffers(1, &depth);
    }
    glBindTexture(GL_TEXTURE_2D, colour);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    fw = w;
    fh = h;
  }

  static Mesh upload_mesh(const std::vector<float>& vtx, int stride, const std::vector<std::uint32_t>& idx, bool painted) {
    Mesh m;
    m.painted = painted;
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vtx.size() * sizeof(float)), vtx.data(), GL_STATIC_DRAW);
    const GLsizei bytes = GLsizei(stride * int(sizeof(float)));
    auto attribute = [&](GLuint loc, int n, int offset) {
      glEnableVertexAttribArray(loc);
      glVertexAttribPointer(loc, n, GL_FLOAT, GL_FALSE, bytes, reinterpret_cast<void*>(std::uintptr_t(offset) * sizeof(float)));
    };
    attribute(0, 3, 0);
    if (!painted) {
      attribute(1, 3, 3);  // normal
    } else {
      attribute(2, 1, 3);  // lambert
      if (stride == 6) attribute(4, 2, 4);  // uv
      glGenBuffers(1, &m.vbo_e);  // the displayed brightness, replaced on a dab
      glBindBuffer(GL_ARRAY_BUFFER, m.vbo_e);
      const std::vector<float> zeros(vtx.size() / std::size_t(stride), 0.0f);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(zeros.size() * sizeof(float)), zeros.data(), GL_DYNAMIC_DRAW);
      glEnableVertexAttribArray(3);
      glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, sizeof(float), nullptr);
    }
    glGenBuffers(1, &m.ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(std::uint32_t)), idx.data(),
                 painted ? GL_DYNAMIC_DRAW : GL_STATIC_DRAW);
    glBindVertexArray(0);
    m.count = GLsizei(idx.size());
    return m;
  }

  void build(std::shared_ptr<const studio::MaterialGeometry> gp) {
    release_meshes();
    geometry = std::move(gp);
    const studio::MaterialGeometry& g = *geometry;
    triangles = 0;
    painted_mesh = ~std::size_t(0);
    layout = g.samples;
    for (std::size_t oi = 0; oi < g.objects.size(); ++oi) {
      const auto& o = g.objects[oi];
      if (oi != g.painted) {
        std::vector<float> vtx;  // pos, normal
        const std::size_t n = o.positions.size() / 3;
        const bool normals = o.normals.size() == o.positions.size();
        for (std::size_t i = 0; i < n; ++i) {
          vtx.insert(vtx.end(), {o.positions[3 * i], o.positions[3 * i + 1], o.positions[3 * i + 2]});
          if (normals) vtx.insert(vtx.end(), {o.normals[3 * i], o.normals[3 * i + 1], o.normals[3 * i + 2]});
          else vtx.insert(vtx.end(), {0.0f, 1.0f, 0.0f});
        }
        auto cull = std::make_shared<const studio::CullSafety>(o.positions, o.indices);
        std::vector<std::uint32_t> faces = o.indices;
        if (cull->usable())
          for (std::size_t f = 0; f < faces.size() / 3; ++f)
            if (cull->flipped()[f]) std::swap(faces[3 * f + 1], faces[3 * f + 2]);
        meshes.push_back(upload_mesh(vtx, 6, faces, false));
        meshes.back().faces = std::move(faces);
        meshes.back().cull = std::move(cull);
      } else {
        std::vector<float> vtx;
        auto cull = std::make_shared<const studio::CullSafety>(o.positions, o.indices);
        build_painted(o, g.lambert, *cull, vtx);
        painted_mesh = meshes.size();
        meshes.push_back(upload_mesh(vtx, has_uv ? 6 : 4, cells, true));
        meshes.back().cull = std::move(cull);
        coarse.assign(corners.size() / 3, 0);
        drawn = cells;
      }
      meshes.back().two_sided = meshes.back().count;
      meshes.back().safe.assign(meshes.back().cull->parts(), 0);
      meshes.back().albedo = o.albedo;
      triangles += std::size_t(meshes.back().count) / 3;
    }
  }

  /// The painted object's display vertices (pos, lambert[, uv]) and its faces' cells.
  void build_painted(const studio::MaterialGeometry::Object& o, const std::vector<float>& lambert, const studio::CullSafety& cull,
                     std::vector<float>& vtx) {
    sample_of.clear();
    lookup_face.clear();
    lookup_b.clear();
    lookup_vertex.clear();
    cells.clear();
    cell_first.clear();
    corners.clear();
    lattice.clear();
    lattice_first.clear();
    ring.assign(o.indices.size() / 3, {});
    across.assign(o.indices.size() / 3, {-1, -1, -1});
    std::map<std::pair<std::int64_t, std::int64_t>, std::array<std::int64_t, 2>> edge_faces;  // the faces on an edge
    has_uv = !o.uvs.empty() && o.uvs.size() / 2 == o.positions.size() / 3;
    const std::size_t stride = has_uv ? 6 : 4;
    layout.set_values(lambert);
    std::vector<std::int64_t> vertex_of(layout.sample_count(), -1);  // a sample's latest display vertex
    std::vector<std::int64_t> same_sample;  // per display vertex, the sample's previous one (other UV), or -1
    const auto& sp = layout.positions();
    const std::size_t faces = o.indices.size() / 3;
    std::vector<std::uint32_t> cell;  // display vertex of lattice point (j, k), row k holding R - k + 1
    for (std::size_t f = 0; f < faces; ++f) {
      const std::uint32_t R = layout.face_resolution(f);
      const std::uint32_t c[3] = {o.indices[3 * f], o.indices[3 * f + 1], o.indices[3 * f + 2]};
      cell.clear();
      auto at = [&](std::uint32_t j, std::uint32_t k) {
        std::size_t off = 0;
        for (std::uint32_t kk = 0; kk < k; ++kk) off += R - kk + 1;
        return cell[off + j];
      };
      for (std::uint32_t k = 0; k <= R; ++k) {
        for (std::uint32_t j = 0; j + k <= R; ++j) {
          const std::uint32_t i = R - j - k;
          const chiaro::Vec3 b{float(i) / float(R), float(j) / float(R), float(k) / float(R)};
          float uv[2] = {0, 0};
          if (has_uv) {
            for (int q = 0; q < 3; ++q)
              for (int a = 0; a < 2; ++a) uv[a] += b[std::size_t(q)] * o.uvs[2 * c[q] + std::uint32_t(a)];
          }
          const std::int64_t s = layout.lattice_sample(f, j, k);
          if (s >= 0) {
            std::int64_t v = vertex_of[std::size_t(s)];
            for (; v >= 0; v = same_sample[std::size_t(v)]) {
              const float* t = &vtx[std::size_t(v) * stride + 4];
              if (!has_uv || (std::abs(t[0] - uv[0]) <= 1e-6f && std::abs(t[1] - uv[1]) <= 1e-6f)) break;
            }
            if (v >= 0) {
              cell.push_back(std::uint32_t(v));
              continue;
            }
          }
          const std::size_t nv = sample_of.size();
          cell.push_back(std::uint32_t(nv));
          sample_of.push_back(s);
          if (s >= 0) {
            same_sample.push_back(vertex_of[std::size_t(s)]);
            vertex_of[std::size_t(s)] = std::int64_t(nv);
            const Vec3& q = sp[std::size_t(s)];
            vtx.insert(vtx.end(), {q[0], q[1], q[2], lambert[std::size_t(s)]});
          } else {
            same_sample.push_back(-1);
            lookup_face.push_back(std::uint32_t(f));
            lookup_b.push_back(b);
            lookup_vertex.push_back(nv);
            float p[3] = {0, 0, 0};
            for (int q = 0; q < 3; ++q)
              for (int a = 0; a < 3; ++a) p[a] += b[std::size_t(q)] * o.positions[3 * c[q] + std::uint32_t(a)];
            vtx.insert(vtx.end(), {p[0], p[1], p[2], layout.lookup(f, b)});
          }
          if (has_uv) vtx.insert(vtx.end(), {uv[0], uv[1]});
        }
      }
      cell_first.push_back(std::uint32_t(cells.size()));
      for (std::uint32_t k = 0; k < R; ++k) {
        for (std::uint32_t j = 0; j + k < R; ++j) {
          cells.insert(cells.end(), {at(j, k), at(j + 1, k), at(j, k + 1)});
          if (j + k + 1 < R) cells.insert(cells.end(), {at(j + 1, k), at(j + 1, k + 1), at(j, k + 1)});
        }
      }
      corners.insert(corners.end(), {at(0, 0), at(R, 0), at(0, R)});
      {  // its edges, keyed by their corners' samples (welded: the same across UV seams)
        const std::int64_t cs[3] = {layout.lattice_sample(f, 0, 0), layout.lattice_sample(f, R, 0), layout.lattice_sample(f, 0, R)};
        for (int e = 0; e < 3; ++e) {
          const std::int64_t x = cs[e], y = cs[(e + 1) % 3];
          auto& users = edge_faces.try_emplace({std::min(x, y), std::max(x, y)}, std::array<std::int64_t, 2>{-1, -1}).first->second;
          (users[0] < 0 ? users[0] : users[1]) = std::int64_t(f);
        }
      }
      if (R == 2) ring[f] = {at(0, 0), at(1, 0), at(2, 0), at(1, 1), at(0, 2), at(0, 1)};
      if (cull.usable() && cull.flipped()[f]) {  // wound outwards, for culling
        for (std::size_t q = cell_first.back(); q < cells.size(); q += 3) std::swap(cells[q + 1], cells[q + 2]);
        std::swap(corners[3 * f + 1], corners[3 * f + 2]);
      }
      lattice_first.push_back(std::uint32_t(lattice.size()));
      lattice.insert(lattice.end(), cell.begin(), cell.end());
    }
    cell_first.push_back(std::uint32_t(cells.size()));
    lattice_first.push_back(std::uint32_t(lattice.size()));
    for (std::size_t f = 0; f < faces; ++f) {
      const std::uint32_t R = layout.face_resolution(f);
      if (R < 2) continue;
      const std::int64_t cs[3] = {layout.lattice_sample(f, 0, 0), layout.lattice_sample(f, R, 0), layout.lattice_sample(f, 0, R)};
      for (int e = 0; e < 3; ++e) {
        const std::int64_t x = cs[e], y = cs[(e + 1) % 3];
        const auto& users = edge_faces.at({std::min(x, y), std::max(x, y)});
        const std::int64_t g = users[0] == std::int64_t(f) ? users[1] : users[0];
        // A neighbour with R = 1 has no point between the corners: nothing to keep.
        across[f][std::size_t(e)] = g >= 0 && layout.face_resolution(std::size_t(g)) > 1 ? g : -1;
      }
    }
    display.assign(sample_of.size(), 0.0f);
    lambert_of.resize(sample_of.size());
    for (std::size_t v = 0; v < sample_of.size(); ++v) lambert_of[v] = vtx[v * stride + 3];
  }

  /// The brightness a view in `mode` shows at each display vertex (what the vertex shader
  /// computes: the edits, the curve of the Lambert term, or the Lambert term).
  const std::vector<float>& shown_values(int mode, bool has_edits, const float* lut) {
    if (mode == 0 && has_edits) return display;
    shown.resize(lambert_of.size());
    for (std::size_t v = 0; v < lambert_of.size(); ++v) {
      const float x = lambert_of[v];
      if (mode == 2) {
        shown[v] = x;
        continue;
      }
      const float f = std::clamp(x, 0.0f, 1.0f) * float(kLut - 1);
      const int i = int(std::floor(f)), j = std::min(i + 1, kLut - 1);
      shown[v] = lut[i] + (lut[j] - lut[i]) * (f - float(i));
    }
    return shown;
  }

  /// The level of detail of the painted object for a pw x ph view through `mvp` showing
  /// `values` (per display vertex). A face with R > 1 is drawn as one triangle of its corners
  /// where that draws the same picture: its lattice values are linear across the face within
  /// kFlatTolerance (then its R x R cells interpolate the same plane, within a step of an
  /// 8-bit colour), or its longest edge projects to under R pixels (cells smaller than a
  /// pixel); else as its cells. A face with a corner behind the eye keeps its cells. `lod`
  /// false: every face at full detail.
  void choose_detail(const Mat4& mvp, float pw, float ph, bool lod, const std::vector<float>& values,
                     const std::vector<unsigned char>& safe) {
    if (painted_mesh >= meshes.size()) return;
    Mesh& m = meshes[painted_mesh];
    constexpr float kFlatTolerance = 0.5f / 255.0f;
    const auto& o = geometry->objects[geometry->painted];
    const std::size_t faces = corners.size() / 3;
    bool changed = false;
    std::vector<unsigned char> want(faces, 0);
    for (std::size_t f = 0; f < faces; ++f) {
      const std::uint32_t R = layout.face_resolution(f);
      if (lod && R > 1) {
        const std::uint32_t* lat = &lattice[lattice_first[f]];
        const float s0 = values[corners[3 * f]], s1 = values[corners[3 * f + 1]], s2 = values[corners[3 * f + 2]];
        bool flat = true;
        std::size_t q = 0;
        for (std::uint32_t k = 0; k <= R && flat; ++k) {
          for (std::uint32_t j = 0; j + k <= R; ++j, ++q) {
            const float expected = (float(R - j - k) * s0 + float(j) * s1 + float(k) * s2) / float(R);
            if (!(std::abs(values[lat[q]] - expected) <= kFlatTolerance)) {
              flat = false;
              break;
            }
          }
        }
        want[f] = flat;
        if (!flat) {
          float px[3][2];
          bool front = true;
          for (int c = 0; c < 3 && front; ++c) {
            const float* p = &o.positions[3 * std::size_t(o.indices[3 * f + std::size_t(c)])];
            const float x = mvp[0] * p[0] + mvp[4] * p[1] + mvp[8] * p[2] + mvp[12];
            const float y = mvp[1] * p[0] + mvp[5] * p[1] + mvp[9] * p[2] + mvp[13];
            const float w = mvp[3] * p[0] + mvp[7] * p[1] + mvp[11] * p[2] + mvp[15];
            front = w > 1e-6f;
            px[c][0] = 0.5f * pw * x / w;
            px[c][1] = 0.5f * ph * y / w;
          }
          if (front) {
            float e = 0;
            for (int c = 0; c < 3; ++c) {
              const float dx = px[c][0] - px[(c + 1) % 3][0], dy = px[c][1] - px[(c + 1) % 3][1];
              e = std::max(e, dx * dx + dy * dy);
            }
            want[f] = e < float(R * R);
          }
        }
      }
    }
    // No new T-junctions: a coarse face's fine neighbours (with points between the corners)
    // must be R = 2 faces next to an R = 2 face, whose midpoint it then keeps (emit_face);
    // any other face with a fine neighbour stays fine (repeated until none changes).
    for (bool demoted = true; demoted;) {
      demoted = false;
      for (std::size_t f = 0; f < faces; ++f) {
        if (!want[f]) continue;
        const bool two = layout.face_resolution(f) == 2;
        for (const std::int64_t g : across[f]) {
          if (g < 0 || want[std::size_t(g)] || (two && layout.face_resolution(std::size_t(g)) == 2)) continue;
          want[f] = 0;
          demoted = true;
          break;
        }
      }
    }
    for (std::size_t f = 0; f < faces && !changed; ++f) changed = want[f] != coarse[f];
    if (!changed && safe == m.safe) return;
    coarse = std::move(want);
    m.safe = safe;
    drawn.clear();
    for (int group = 0; group < 2; ++group) {  // two-sided first, then culled
      if (group == 1) m.two_sided = GLsizei(drawn.size());
      for (std::size_t f = 0; f < faces; ++f) {
        if (m.culled(f) != (group == 1)) continue;
        emit_face(f);
      }
    }
    glBindVertexArray(m.vao);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(drawn.size() * sizeof(std::uint32_t)), drawn.data(), GL_DYNAMIC_DRAW);
    glBindVertexArray(0);
    triangles = triangles - std::size_t(m.count) / 3 + drawn.size() / 3;
    m.count = GLsizei(drawn.size());
  }

  /// Whether face f of the painted object is wound the other way for culling (culling.h).
  bool flipped(std::size_t f) const {
    const studio::CullSafety& c = *meshes[painted_mesh].cull;
    return c.usable() && c.flipped()[f];
  }

  /// Face f's triangles into `drawn`: its cells, or (coarse) one triangle, or for R = 2 the
  /// polygon of its corners and the midpoints a fine neighbour uses, as a fan from the first.
  void emit_face(std::size_t f) {
    auto add_cells = [&] { drawn.insert(drawn.end(), cells.begin() + cell_first[f], cells.begin() + cell_first[f + 1]); };
    if (!coarse[f]) return add_cells();
    const std::uint32_t R = layout.face_resolution(f);
    std::uint32_t poly[6];
    int n = 0, first_mid = -1;
    if (R == 2) {
      for (int e = 0; e < 3; ++e) {
        poly[n++] = ring[f][std::size_t(2 * e)];
        const std::int64_t g = across[f][std::size_t(e)];
        if (g >= 0 && !coarse[std::size_t(g)]) {
          if (first_mid < 0) first_mid = n;
          poly[n++] = ring[f][std::size_t(2 * e + 1)];
        }
      }
    }
    if (R != 2 || first_mid < 0) {
      drawn.insert(drawn.end(), corners.begin() + std::ptrdiff_t(3 * f), corners.begin() + std::ptrdiff_t(3 * f + 3));
      return;
    }
    if (n == 6) return add_cells();
    for (int i = 1; i + 1 < n; ++i) {
      const std::uint32_t a = poly[first_mid], b = poly[(first_mid + i) % n], c = poly[(first_mid + i + 1) % n];
      if (flipped(f)) drawn.insert(drawn.end(), {a, c, b});
      else drawn.insert(drawn.end(), {a, b, c});
    }
  }

  /// Per part of mesh `m`, whether back-face culling draws the same picture from `v` (a
  /// perspective eye with its near plane at near_z, or an orthographic view); none with
  /// `automatic` false.
  static std::vector<unsigned char> safe_parts(const Mesh& m, const render::View& v, float near_z, bool automatic) {
    std::vector<unsigned char> safe(m.cull->parts(), 0);
    if (!automatic) return safe;
    const float reach = near_z * std::sqrt(1.0f + v.half_height * v.half_height * (1.0f + v.aspect * v.aspect));
    for (std::size_t p = 0; p < safe.size(); ++p) {
      safe[p] = v.orthographic ? m.cull->safe_along(p, v.position + near_z * v.forward, v.forward)
                               : m.cull->safe_from(p, v.position, reach);
    }
    return safe;
  }

  /// A plain object's index buffer for the parts `safe`: two-sided faces first, then culled.
  void arrange(Mesh& m, const std::vector<unsigned char>& safe) {
    if (safe == m.safe) return;
    m.safe = safe;
    std::vector<std::uint32_t> idx;
    idx.reserve(m.faces.size());
    for (int group = 0; group < 2; ++group) {
      if (group == 1) m.two_sided = GLsizei(idx.size());
      for (std::size_t f = 0; f < m.faces.size() / 3; ++f)
        if (m.culled(f) == (group == 1)) idx.insert(idx.end(), m.faces.begin() + std::ptrdiff_t(3 * f), m.faces.begin() + std::ptrdiff_t(3 * f + 3));
    }
    glBindVertexArray(m.vao);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(std::uint32_t)), idx.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
  }

  /// One mesh: its two-sided indices, then (back faces culled) the rest; `cull_all` culls both.
  static void draw_mesh(const Mesh& m, bool cull_all) {
    glBindVertexArray(m.vao);
    if (m.two_sided > 0) {
      if (cull_all) glEnable(GL_CULL_FACE);
      else glDisable(GL_CULL_FACE);
      glDrawElements(GL_TRIANGLES, m.two_sided, GL_UNSIGNED_INT, nullptr);
    }
    if (m.count > m.two_sided) {
      glEnable(GL_CULL_FACE);
      glDrawElements(GL_TRIANGLES, m.count - m.two_sided, GL_UNSIGNED_INT,
                     reinterpret_cast<void*>(std::uintptr_t(m.two_sided) * sizeof(std::uint32_t)));
    }
  }

  /// Uploads the tones' textures that changed (RGB as stored, half floats, bilinear, repeating).
  void upload_textures(const std::array<std::shared_ptr<const Image>, 3>& images) {
    for (int t = 0; t < 3; ++t) {
      const std::shared_ptr<const Image>& im = images[std::size_t(t)];
      if (im == tex_of[t]) continue;
      tex_of[t] = im;
      if (!im || im->channels != 3 || im->empty()) {
        tex_of[t].reset();
        continue;
      }
      if (!tex[t]) glGenTextures(1, &tex[t]);
      glBindTexture(GL_TEXTURE_2D, tex[t]);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB16F, im->width, im->height, 0, GL_RGB, GL_FLOAT, im->pixels.data());
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      glBindTexture(GL_TEXTURE_2D, 0);
    }
  }
  bool textured() const { return has_uv && (tex_of[0] || tex_of[1] || tex_of[2]); }

  void upload(const std::vector<float>& edited) {
    for (std::size_t v = 0; v < sample_of.size(); ++v) {
      const std::int64_t s = sample_of[v];
      if (s >= 0) display[v] = edited[std::size_t(s)];
    }
    if (!lookup_vertex.empty()) {
      layout.values() = edited;
      for (std::size_t i = 0; i < lookup_vertex.size(); ++i) display[lookup_vertex[i]] = layout.lookup(lookup_face[i], lookup_b[i]);
    }
    if (painted_mesh < meshes.size()) {
      glBindBuffer(GL_ARRAY_BUFFER, meshes[painted_mesh].vbo_e);
      glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(display.size() * sizeof(float)), display.data());
      glBindBuffer(GL_ARRAY_BUFFER, 0);
    }
  }
};

MaterialView::MaterialView(studio::Studio& studio, std::function<void(const json&)> submit)
    : studio_(studio), submit_(std::move(submit)), gl_(std::make_unique<Gl>()) {}

MaterialView::~MaterialView() = default;

bool MaterialView::animating() const { return stroking_ || orbiting_ || curve_drag_ >= 0; }

std::size_t MaterialView::display_triangles() const { return gl_->triangles; }

void MaterialView::refresh() {
  studio_.material_snapshot(doc_);
  if (!doc_.open || !doc_.geometry) return;
  if (doc_.geometry.get() != shown_geometry_) {
    gl_->build(doc_.geometry);
    shown_geometry_ = doc_.geometry.get();
    shown_edited_ = nullptr;
  }
  if (doc_.edited && doc_.edited.get() != shown_edited_) {
    gl_->upload(*doc_.edited);
    shown_edited_ = doc_.edited.get();
  }
  gl_->upload_textures(doc_.textures);
}

void MaterialView::draw(int w, int h) {
  gl_->ensure_target(w, h);
  GLint prev_fbo = 0, prev_vp[4];
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fbo);
  glGetIntegerv(GL_VIEWPORT, prev_vp);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  glViewport(0, 0, w, h);
  glClearColor(0.15f, 0.15f, 0.17f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (doc_.open && doc_.geometry) {
    glEnable(GL_DEPTH_TEST);
    glFrontFace(GL_CCW);
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    float lut[kLut];
    try {
      const ShadingCurve curve(doc_.curve);
      for (int i = 0; i < kLut; ++i) lut[i] = curve.eval(float(i) / float(kLut - 1));
    } catch (const Error&) {
      for (int i = 0; i < kLut; ++i) lut[i] = float(i) / float(kLut - 1);
    }
    const bool textured = gl_->textured();
    const int panes = doc_.view == Mv::Split ? 3 : 1;
    const int pw = w / panes;
    for (int pane = 0; pane < panes; ++pane) {
      const int mode = panes == 3 ? pane : doc_.view == Mv::Default ? 1 : doc_.view == Mv::Lambert ? 2 : 0;
      glViewport(pane * pw, 0, pw, h);
      const Mat4 mvp = camera_matrix(doc_.camera, pw, h, kNear, kFar);
      const render::View view = render::camera_view(doc_.camera, pw, h);
      for (Gl::Mesh& m : gl_->meshes) {
        const std::vector<unsigned char> safe = Gl::safe_parts(m, view, kNear, auto_cull_);
        if (m.painted) gl_->choose_detail(mvp, float(pw), float(h), lod_, gl_->shown_values(mode, bool(doc_.edited), lut), safe);
        else gl_->arrange(m, safe);
      }
      // The painted object first: the depth test then rejects what it hides.
      const GLuint P = gl_->program_for(textured, mode == 2, doc_.hsv.enabled);
      glUseProgram(P);
      glUniformMatrix4fv(glGetUniformLocation(P, "mvp"), 1, GL_FALSE, mvp.data());
      glUniform1i(glGetUniformLocation(P, "mode"), mode);
      glUniform1fv(glGetUniformLocation(P, "lut"), kLut, lut);
      glUniform3fv(glGetUniformLocation(P, "dim"), 1, doc_.colours[0].data());
      glUniform3fv(glGetUniformLocation(P, "mid"), 1, doc_.colours[1].data());
      glUniform3fv(glGetUniformLocation(P, "high"), 1, doc_.colours[2].data());
      glUniform1i(glGetUniformLocation(P, "has_edits"), doc_.edited ? 1 : 0);
      glUniform1f(glGetUniformLocation(P, "hsv_threshold"), doc_.hsv.threshold);
      glUniform1f(glGetUniformLocation(P, "hsv_percent"), doc_.hsv.percent);
      if (textured) {
        const char* names[3] = {"tex_dim", "tex_mid", "tex_high"};
        GLint has[3];
        for (int t = 0; t < 3; ++t) {
          glActiveTexture(GLenum(GL_TEXTURE1 + t));
          glBindTexture(GL_TEXTURE_2D, gl_->tex_of[t] ? gl_->tex[t] : 0);
          glUniform1i(glGetUniformLocation(P, names[t]), 1 + t);
          has[t] = gl_->tex_of[t] ? 1 : 0;
        }
        glActiveTexture(GL_TEXTURE0);
        glUniform3iv(glGetUniformLocation(P, "has_tex"), 1, has);
      }
      for (const Gl::Mesh& m : gl_->meshes)
        if (m.painted) Gl::draw_mesh(m, cull_);
      const GLuint Q = gl_->plain_program;
      glUseProgram(Q);
      glUniformMatrix4fv(glGetUniformLocation(Q, "mvp"), 1, GL_FALSE, mvp.data());
      glUniform3fv(glGetUniformLocation(Q, "sun"), 1, doc_.geometry->sun.data());
      for (const Gl::Mesh& m : gl_->meshes) {
        if (m.painted) continue;
        glUniform3fv(glGetUniformLocation(Q, "albedo"), 1, m.albedo.data());
        Gl::draw_mesh(m, cull_);
      }
    }
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, GLuint(prev_fbo));
  glViewport(prev_vp[0], prev_vp[1], prev_vp[2], prev_vp[3]);
}

double MaterialView::draw_timed(int w, int h) {
  const auto t0 = std::chrono::steady_clock::now();
  draw(w, h);
  glFinish();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<unsigned char> MaterialView::read_pixels(int& w, int& h) const {
  w = gl_->fw;
  h = gl_->fh;
  std::vector<unsigned char> rgba(std::size_t(w) * std::size_t(h) * 4), rgb(std::size_t(w) * std::size_t(h) * 3);
  if (!gl_->fbo) return {};
  GLint prev = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &prev);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(prev));
  for (int y = 0; y < h; ++y)  // the framebuffer's row 0 is the bottom
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)] =
            rgba[(std::size_t(h - 1 - y) * std::size_t(w) + std::size_t(x)) * 4 + std::size_t(c)];
  return rgb;
}

void MaterialView::viewport(float w, float h) {
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const int iw = std::max(1, int(w)), ih = std::max(1, int(h));
  // The view is drawn again only when what it shows changed (the document's version covers
  // every action; the size, culling and the buffers shown the rest): an idle frame or one
  // spent in the panel costs nothing here. draw_timed always draws.
  const DrawKey key{doc_.version, iw, ih, cull_, lod_, auto_cull_, doc_.hsv, shown_geometry_, shown_edited_};
  if (!(key == drawn_)) {
    draw(iw, ih);
    drawn_ = key;
  }
  vw_ = iw;
  vh_ = ih;
  ox_ = p0.x;
  oy_ = p0.y;
  // The FBO's row 0 is the bottom: flip v.
  ImGui::Image(reinterpret_cast<void*>(static_cast<std::uintptr_t>(gl_->colour)), ImVec2(float(iw), float(ih)),
               ImVec2(0, 1), ImVec2(1, 0));
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  if (!doc_.open) {
    dl->AddText(ImVec2(p0.x + 20, p0.y + 20), IM_COL32(220, 220, 220, 255),
                "no scene: open one in the Material tab (e.g. examples/studio/figure.toml)");
    return;
  }
  const char* labels[] = {"edited", "default", "lambert"};
  if (doc_.view == Mv::Split) {
    for (int i = 0; i < 3; ++i) dl->AddText(ImVec2(p0.x + 8 + float(i * (iw / 3)), p0.y + 6), IM_COL32(230, 230, 230, 255), labels[i]);
  } else {
    dl->AddText(ImVec2(p0.x + 8, p0.y + 6), IM_COL32(230, 230, 230, 255), studio::to_string(doc_.view));
  }
  if (!doc_.look_through.empty()) {
    const std::string t = "camera " + doc_.look_through + " (locked)";
    dl->AddText(ImVec2(p0.x + 8, p0.y + 22), IM_COL32(255, 210, 120, 255), t.c_str());
  }
  input(p0.x, p0.y, float(iw), float(ih), hovered);
}

void MaterialView::input(float ox, float oy, float w, float h, bool hovered) {
  ImGuiIO& io = ImGui::GetIO();
  const int panes = doc_.view == Mv::Split ? 3 : 1;
  const float pw = std::floor(w / float(panes));
  const float mx = io.MousePos.x - ox, my = io.MousePos.y - oy;
  // Orbit: middle button or Alt + left (Blender / Maya); Shift pans; the wheel zooms.
  const bool nav_button = ImGui::IsMouseDown(ImGuiMouseButton_Middle) || (io.KeyAlt && ImGui::IsMouseDown(ImGuiMouseButton_Left));
  if (hovered && !orbiting_ && nav_button && !stroking_) {
    orbiting_ = true;
    last_x_ = mx;
    last_y_ = my;
  }
  if (orbiting_) {
    if (!nav_button) {
      orbiting_ = false;
    } else if (mx != last_x_ || my != last_y_) {
      const float dx = mx - last_x_, dy = my - last_y_;
      if (doc_.look_through.empty()) {
        if (io.KeyShift) submit_(json{{"do", "mat_pan"}, {"x", -dx / h}, {"y", dy / h}});
        else if (io.KeyCtrl) submit_(json{{"do", "mat_zoom"}, {"factor", std::exp(dy * 0.01)}});
        else submit_(json{{"do", "mat_orbit"}, {"yaw", -dx * 0.4}, {"pitch", dy * 0.4}});
      }
      last_x_ = mx;
      last_y_ = my;
    }
    return;
  }
  if (hovered && io.MouseWheel != 0 && doc_.look_through.empty())
    submit_(json{{"do", "mat_zoom"}, {"factor", std::pow(0.9, double(io.MouseWheel))}});
  if (mx > pw) return;  // strokes and the outline in the first pane (edited) only
  // The brush outline: the depth under the cursor gives the surface point's distance.
  if (hovered && mx >= 0 && my >= 0) {
    float depth = 1.0f;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, gl_->fbo);
    glReadPixels(int(mx), int(h) - 1 - int(my), 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT, &depth);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    if (depth < 1.0f) {
      float r_px = doc_.brush.radius;
      if (!doc_.brush.screen_units) {
        const float n = kNear, f = kFar, zn = 2.0f * depth - 1.0f;
        const float dist = 2.0f * n * f / (f + n - zn * (f - n));
        const float hh = std::tan(0.5f * doc_.camera.fov * kPiF / 180.0f);
        r_px = doc_.camera.orthographic ? doc_.brush.radius / (doc_.camera.width / pw) : doc_.brush.radius * h / (2.0f * dist * hh);
      }
      const ImU32 col = doc_.brush.mode == BrushMode::Increase   ? IM_COL32(255, 240, 160, 230)
                        : doc_.brush.mode == BrushMode::Decrease ? IM_COL32(120, 160, 255, 230)
                                                                 : IM_COL32(200, 200, 200, 230);
      ImGui::GetWindowDrawList()->AddCircle(io.MousePos, r_px, col, 48, 1.5f);
    }
  }
  // A stroke: the positions since the last frame, spaced a few pixels apart.
  const bool paint = ImGui::IsMouseDown(ImGuiMouseButton_Left) && !io.KeyAlt;
  if (hovered && paint && !stroking_) {
    stroking_ = true;
    last_x_ = mx;
    last_y_ = my;
    submit_(json{{"do", "mat_stroke"}, {"size", {int(pw), int(h)}}, {"path", {{mx, my}}}});
    return;
  }
  if (stroking_) {
    if (!paint) {
      stroking_ = false;
      return;
    }
    const float dx = mx - last_x_, dy = my - last_y_, d = std::sqrt(dx * dx + dy * dy);
    const float step = 4.0f;
    if (d >= step) {
      json path = json::array();
      const int n = int(d / step);
      for (int i = 1; i <= n; ++i) path.push_back({last_x_ + dx * float(i) / float(n), last_y_ + dy * float(i) / float(n)});
      submit_(json{{"do", "mat_stroke"}, {"size", {int(pw), int(h)}}, {"path", path}});
      last_x_ = mx;
      last_y_ = my;
    }
  }
}

void MaterialView::shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };
  if (io.KeyCtrl && !io.KeyShift && pressed(GLFW_KEY_Z)) submit_(json{{"do", "mat_undo"}});
  if ((io.KeyCtrl && io.KeyShift && pressed(GLFW_KEY_Z)) || (io.KeyCtrl && pressed(GLFW_KEY_Y))) submit_(json{{"do", "mat_redo"}});
  if (io.KeyCtrl) return;
  if (pressed(GLFW_KEY_F)) submit_(json{{"do", "mat_frame"}});
  const char* views[] = {"edited", "default", "lambert", "split"};
  for (int i = 0; i < 4; ++i)
    if (pressed(GLFW_KEY_1 + i)) submit_(json{{"do", "mat_view"}, {"view", views[i]}});
}

void MaterialView::curve_editor() {
  const float cw = ImGui::GetContentRegionAvail().x, ch = 170.0f;
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##curve", ImVec2(cw, ch), ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float m = 8.0f;
  auto to_screen = [&](float x, float y) { return ImVec2(p0.x + m + x * (cw - 2 * m), p0.y + ch - m - y * (ch - 2 * m)); };
  dl->AddRectFilled(p0, ImVec2(p0.x + cw, p0.y + ch), IM_COL32(30, 30, 34, 255));
  dl->AddRect(to_screen(0, 0), to_screen(1, 1), IM_COL32(90, 90, 90, 255));
  if (doc_.curve.size() < 2) return;
  try {
    const ShadingCurve curve(doc_.curve);
    ImVec2 prev = to_screen(0, curve.eval(0));
    for (int i = 1; i <= 128; ++i) {
      const float x = float(i) / 128.0f;
      const ImVec2 p = to_screen(x, curve.eval(x));
      dl->AddLine(prev, p, IM_COL32(240, 200, 120, 255), 2.0f);
      prev = p;
    }
  } catch (const Error&) {
  }
  const ImGuiIO& io = ImGui::GetIO();
  int near = -1;
  for (std::size_t i = 0; i < doc_.curve.size(); ++i) {
    const ImVec2 p = to_screen(doc_.curve[i].x, doc_.curve[i].y);
    const float dx = io.MousePos.x - p.x, dy = io.MousePos.y - p.y;
    if (dx * dx + dy * dy < 64.0f) near = int(i);
    dl->AddCircleFilled(p, 4.5f, int(i) == curve_drag_ || int(i) == near ? IM_COL32(255, 255, 255, 255) : IM_COL32(200, 200, 200, 255));
  }
  const float cx = std::clamp((io.MousePos.x - p0.x - m) / (cw - 2 * m), 0.0f, 1.0f);
  const float cy = std::clamp((p0.y + ch - m - io.MousePos.y) / (ch - 2 * m), 0.0f, 1.0f);
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    if (near >= 0) curve_drag_ = near;
    else submit_(json{{"do", "mat_curve"}, {"op", "add"}, {"x", cx}, {"y", cy}});
  }
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && near >= 0 && doc_.curve.size() > 2)
    submit_(json{{"do", "mat_curve"}, {"op", "remove"}, {"index", near}});
  if (curve_drag_ >= 0) {
    if (!ImGui::IsMouseDown(ImGuiMouseButton_Left) || curve_drag_ >= int(doc_.curve.size())) {
      curve_drag_ = -1;
    } else if (io.MouseDelta.x != 0 || io.MouseDelta.y != 0) {  // the viewport follows the drag
      submit_(json{{"do", "mat_curve"}, {"op", "move"}, {"index", curve_drag_}, {"x", cx}, {"y", cy}});
    }
  }
  ImGui::TextDisabled("drag points; click to add, right-click to remove");
}

/// The camera to look through, the culling and detail switches, the view.
void MaterialView::view_controls() {
  // camera
  std::string current = doc_.look_through.empty() ? "free orbit" : doc_.look_through;
  ImGui::SetNextItemWidth(200);
  if (ImGui::BeginCombo("camera", current.c_str())) {
    if (ImGui::Selectable("free orbit", doc_.look_through.empty())) submit_(json{{"do", "mat_look"}, {"camera", ""}});
    for (const auto& c : doc_.geometry->scene_cameras)
      if (ImGui::Selectable(c.name.c_str(), c.name == doc_.look_through)) submit_(json{{"do", "mat_look"}, {"camera", c.name}});
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  if (ImGui::Button("Frame (F)")) submit_(json{{"do", "mat_frame"}});
  ImGui::TextDisabled("orbit: middle drag or Alt+drag; Shift pans, Ctrl / wheel zooms");
  ImGui::Checkbox("cull every back face", &cull_);
  ImGui::Checkbox("level of detail", &lod_);
  ImGui::SameLine();
  ImGui::Checkbox("automatic culling", &auto_cull_);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Both draw the same picture faster: flat faces and faces under a pixel as one triangle;\n"
                      "back faces culled where no opening shows them.");
  // views
  const char* views[] = {"edited", "default", "lambert", "split"};
  for (int i = 0; i < 4; ++i) {
    if (i) ImGui::SameLine();
    if (ImGui::RadioButton(views[i], int(doc_.view) == i)) submit_(json{{"do", "mat_view"}, {"view", views[i]}});
  }
}

/// The brush: mode, radius (world or screen units), amount, alpha, falloff.
void MaterialView::brush_controls() {
  // brush
  ImGui::TextUnformatted("Brush");
  const char* modes[] = {"increase", "decrease", "restore"};
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    if (ImGui::RadioButton(modes[i], int(doc_.brush.mode) == i)) submit_(json{{"do", "mat_brush"}, {"mode", modes[i]}});
  }
  float radius = doc_.brush.radius, amount = doc_.brush.amount, alpha = doc_.brush.alpha;
  ImGui::SetNextItemWidth(200);
  if (doc_.brush.screen_units ? ImGui::SliderFloat("radius (px)", &radius, 1.0f, 200.0f, "%.0f")
                              : ImGui::SliderFloat("radius", &radius, 0.005f, 2.0f, "%.3f", ImGuiSliderFlags_Logarithmic))
    submit_(json{{"do", "mat_brush"}, {"radius", radius}});
  ImGui::SameLine();
  bool screen = doc_.brush.screen_units;
  if (ImGui::Checkbox("screen", &screen))
    submit_(json{{"do", "mat_brush"}, {"units", screen ? "screen" : "world"}, {"radius", screen ? 20.0f : 0.15f}});
  ImGui::SetNextItemWidth(200);
  if (ImGui::SliderFloat("amount", &amount, 0.0f, 1.0f)) submit_(json{{"do", "mat_brush"}, {"amount", amount}});
  ImGui::SetNextItemWidth(200);
  if (ImGui::SliderFloat("alpha", &alpha, 0.0f, 1.0f)) submit_(json{{"do", "mat_brush"}, {"alpha", alpha}});
  const char* falloffs[] = {"smooth", "linear", "constant"};
  ImGui::TextUnformatted("falloff");
  for (int i = 0; i < 3; ++i) {
    ImGui::SameLine();
    if (ImGui::RadioButton(falloffs[i], int(doc_.brush.falloff) == i)) submit_(json{{"do", "mat_brush"}, {"falloff", falloffs[i]}});
  }
}

/// The tones' colours and textures, the swaps and the HSV step.
void MaterialView::tone_controls() {
  // tones: colours, textures, swaps
  ImGui::TextUnformatted("Tones");
  const char* tones[] = {"dim", "mid", "high"};
  const bool has_uvs = doc_.geometry->objects[doc_.geometry->painted].uvs.size() > 0;
  ImGui::SetNextItemWidth(260);
  ImGui::InputTextWithHint("##texture", has_uvs ? "texture image path" : "the mesh has no UVs: colours only",
                           &texture_text_);
  for (int t = 0; t < 3; ++t) {
    ImGui::PushID(t);
    chiaro::Rgb c = doc_.colours[std::size_t(t)];
    if (ImGui::ColorEdit3(tones[t], c.data(), ImGuiColorEditFlags_NoInputs)) {
      submit_(json{{"do", "mat_colour"}, {"tone", tones[t]}, {"value", {c[0], c[1], c[2]}}});
    }
    ImGui::SameLine(90);
    const std::string& tex = doc_.texture_paths[std::size_t(t)];
    if (tex.empty()) ImGui::TextDisabled("no texture");
    else ImGui::TextUnformatted(std::filesystem::path(tex).filename().c_str());
    ImGui::SameLine(230);
    ImGui::BeginDisabled(!has_uvs || texture_text_.empty());
    if (ImGui::SmallButton("set")) submit_(json{{"do", "mat_texture"}, {"tone", tones[t]}, {"path", texture_text_}});
    ImGui::EndDisabled();
    if (!tex.empty()) {
      ImGui::SameLine();
      if (ImGui::SmallButton("clear")) submit_(json{{"do", "mat_texture"}, {"tone", tones[t]}, {"path", ""}});
    }
    ImGui::PopID();
  }
  ImGui::TextUnformatted("swap");
  for (const auto& [a, b] : {std::pair{"dim", "mid"}, std::pair{"mid", "high"}, std::pair{"dim", "high"}}) {
    ImGui::SameLine();
    const std::string label = std::string(a) + " / " + b;
    if (ImGui::SmallButton(label.c_str())) submit_(json{{"do", "mat_swap"}, {"a", a}, {"b", b}});
  }
  // the HSV step: the views follow a slider while it is dragged; the action is sent on release
  bool hsv_on = doc_.hsv.enabled;
  if (ImGui::Checkbox("HSV step", &hsv_on)) submit_(json{{"do", "mat_hsv"}, {"enabled", hsv_on}});
  ImGui::BeginDisabled(!doc_.hsv.enabled);
  ImGui::SetNextItemWidth(110);
  ImGui::SliderFloat("threshold", &doc_.hsv.threshold, 0.0f, 1.0f, "%.2f");
  if (ImGui::IsItemDeactivatedAfterEdit()) submit_(json{{"do", "mat_hsv"}, {"threshold", doc_.hsv.threshold}});
  ImGui::SetNextItemWidth(110);
  ImGui::SameLine();
  ImGui::SliderFloat("percent", &doc_.hsv.percent, 0.0f, 100.0f, "%.0f");
  if (ImGui::IsItemDeactivatedAfterEdit()) submit_(json{{"do", "mat_hsv"}, {"percent", doc_.hsv.percent}});
  ImGui::EndDisabled();
}

/// The object's placement, sent when a field is let go.
void MaterialView::placement_controls() {
  // placement: the object moves with its brightness; sent when a field is let go (the
  // fields keep what is being dragged until then)
  ImGui::TextUnformatted("Placement");
  if (!placing_) place_edit_ = doc_.placement;
  bool active = false;
  ImGui::SetNextItemWidth(240);
  ImGui::DragFloat3("translate", place_edit_.translate.data(), 0.01f, -1e6f, 1e6f, "%.3f");
  active = active || ImGui::IsItemActive();
  const Vec3& t = place_edit_.translate;
  if (ImGui::IsItemDeactivatedAfterEdit()) submit_(json{{"do", "mat_place"}, {"translate", {t.x, t.y, t.z}}});
  ImGui::SetNextItemWidth(240);
  ImGui::DragFloat3("rotate", place_edit_.rotate.data(), 0.5f, -360.0f, 360.0f, "%.1f");
  active = active || ImGui::IsItemActive();
  const Vec3& ro = place_edit_.rotate;
  if (ImGui::IsItemDeactivatedAfterEdit()) submit_(json{{"do", "mat_place"}, {"rotate", {ro.x, ro.y, ro.z}}});
  ImGui::SetNextItemWidth(240);
  ImGui::DragFloat("scale", &place_edit_.scale.x, 0.005f, 0.001f, 1000.0f, "%.3f");
  active = active || ImGui::IsItemActive();
  if (ImGui::IsItemDeactivatedAfterEdit()) submit_(json{{"do", "mat_place"}, {"scale", place_edit_.scale.x}});
  placing_ = active;
}

/// Brightness files, stroke export, renderings, undo and redo.
void MaterialView::file_controls() {
  // files
  ImGui::SetNextItemWidth(200);
  ImGui::InputTextWithHint("##brightness", "a .cbrt of this object", &brightness_text_);
  ImGui::SameLine();
  ImGui::BeginDisabled(brightness_text_.empty());
  if (ImGui::Button("Load brightness")) submit_(json{{"do", "mat_load_brightness"}, {"path", brightness_text_}});
  ImGui::EndDisabled();
  if (ImGui::Button("Save brightness")) submit_(json{{"do", "mat_save_brightness"}});
  ImGui::SameLine();
  if (ImGui::Button("Export strokes")) submit_(json{{"do", "mat_export_strokes"}});
  ImGui::SetNextItemWidth(120);
  ImGui::InputText("##render_name", &render_name_);
  ImGui::SameLine();
  if (ImGui::Button("Save rendering")) submit_(json{{"do", "mat_render"}, {"name", render_name_}});
  if (!doc_.last_rendering.empty())
    ImGui::TextDisabled("%s", std::filesystem::path(doc_.last_rendering).filename().c_str());
  ImGui::Text("%zu strokes to export", doc_.strokes);
  if (ImGui::Button("Undo") && doc_.can_undo) submit_(json{{"do", "mat_undo"}});
  ImGui::SameLine();
  if (ImGui::Button("Redo") && doc_.can_redo) submit_(json{{"do", "mat_redo"}});
}

void MaterialView::panel() {
  ImGui::TextUnformatted("Scene");
  ImGui::SetNextItemWidth(260);
  ImGui::InputText("##scene", &scene_text_);
  ImGui::SameLine();
  if (ImGui::Button("Open")) submit_(json{{"do", "mat_open"}, {"scene", scene_text_}});
  if (!doc_.open) {
    ImGui::TextDisabled("a scene file with an interpolative object");
    return;
  }
  ImGui::Text("%s: painting '%s'", std::filesystem::path(doc_.scene).filename().c_str(), doc_.object.c_str());
  ImGui::Separator();
  view_controls();
  ImGui::Separator();
  brush_controls();
  ImGui::Separator();
  // curve
  ImGui::TextUnformatted("Shading curve f_s");
  ImGui::SameLine();
  for (const char* p : {"linear", "smooth", "cel"}) {
    ImGui::SameLine();
    if (ImGui::SmallButton(p)) submit_(json{{"do", "mat_curve"}, {"op", "preset"}, {"preset", p}});
  }
  curve_editor();
  ImGui::Separator();
  tone_controls();
  ImGui::Separator();
  placement_controls();
  ImGui::Separator();
  file_controls();
}

}  // namespace chiaro::studio_app
