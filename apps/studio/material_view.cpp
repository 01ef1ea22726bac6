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
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/core/math.h"
#include "chiaro/material/shading_curve.h"

namespace chiaro::studio_app {

using nlohmann::json;
using Mv = studio::MaterialView;

namespace {

constexpr int kLut = 256;

// Shaded per vertex (Gouraud): the brightness is linear inside each lattice cell anyway, and
// software GL (llvmpipe) spends its time per fragment; the fragment shader only writes.
// Tried and measured slower under llvmpipe (bench/RESULTS.md, issue 14 follow-up): shading
// per fragment from each face's lattice (one triangle per face: half the triangles, but
// texel fetches made the frame 1.4x slower); f_s and the other objects' colour as extra
// vertex attributes computed on the CPU (one more attribute stream cost more than the
// table lookups it saved); a flush after the painted object (colour and depth tiles loaded
// again).
const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
layout(location = 2) in float lam;
layout(location = 3) in float edited;
uniform mat4 mvp;
uniform int mode;        // 0 edited, 1 default, 2 lambert, 3 a lambert object (albedo)
uniform int has_edits;
uniform float lut[256];  // the shading curve f_s at x = i / 255
uniform vec3 dim, mid, high, albedo, sun;
out vec3 v_c;
float srgb(float c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }
float lin(float c) { return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4); }
float curve(float x) {
  float f = clamp(x, 0.0, 1.0) * 255.0;
  int i = int(floor(f));
  int j = min(i + 1, 255);
  return mix(lut[i], lut[j], f - float(i));
}
void main() {
  gl_Position = mvp * vec4(pos, 1.0);
  if (mode == 3) {
    vec3 c = albedo * (0.08 + max(dot(normalize(nrm), sun), 0.0));
    v_c = vec3(srgb(c.r), srgb(c.g), srgb(c.b));
  } else if (mode == 2) {  // plain Lambert with the moderate colour
    vec3 c = vec3(lin(mid.r), lin(mid.g), lin(mid.b)) * (0.05 + lam);
    v_c = vec3(srgb(c.r), srgb(c.g), srgb(c.b));
  } else {
    float s = (mode == 0 && has_edits == 1) ? edited : curve(lam);
    v_c = s < 0.5 ? 2.0 * (dim * (0.5 - s) + mid * s) : 2.0 * (mid * (1.0 - s) + high * (s - 0.5));
  }
}
)";

const char* kFragment = R"(#version 330 core
in vec3 v_c;
out vec4 colour;
void main() { colour = vec4(v_c, 1.0); }
)";

GLuint compile(GLenum kind, const char* src) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw Error(std::string("material view: shader: ") + log);
  }
  return s;
}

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
  GLuint program = 0, fbo = 0, colour = 0, depth = 0;
  int fw = 0, fh = 0;
  struct Mesh {
    GLuint vao = 0, vbo = 0, vbo_e = 0, ebo = 0;
    GLsizei count = 0;
    bool painted = false;
    chiaro::Rgb albedo{};
  };
  std::vector<Mesh> meshes;
  // The painted object's display vertices: the lattice points of every face.
  std::vector<std::int64_t> sample_of;  ///< sample id, or -1: looked up
  std::vector<std::uint32_t> lookup_face;
  std::vector<chiaro::Vec3> lookup_b;
  std::vector<std::size_t> lookup_vertex;
  MeshColors layout;  ///< the samples, for lookups between an edge's knots
  std::vector<float> display;
  std::size_t triangles = 0;
  double last_upload_ms = 0;

  ~Gl() {
    for (Mesh& m : meshes) {
      glDeleteVertexArrays(1, &m.vao);
      GLuint b[3] = {m.vbo, m.vbo_e, m.ebo};
      glDeleteBuffers(3, b);
    }
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (colour) glDeleteTextures(1, &colour);
    if (depth) glDeleteRenderbuffers(1, &depth);
    if (program) glDeleteProgram(program);
  }
  void ensure_program() {
    if (program) return;
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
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

  void build(const studio::MaterialGeometry& g) {
    for (Mesh& m : meshes) {
      glDeleteVertexArrays(1, &m.vao);
      GLuint b[3] = {m.vbo, m.vbo_e, m.ebo};
      glDeleteBuffers(3, b);
    }
    meshes.clear();
    triangles = 0;
    layout = g.samples;
    for (std::size_t oi = 0; oi < g.objects.size(); ++oi) {
      const auto& o = g.objects[oi];
      Mesh m;
      m.painted = oi == g.painted;
      m.albedo = o.albedo;
      std::vector<float> vtx;  // pos, normal, lambert
      std::vector<std::uint32_t> idx;
      if (!m.painted) {
        const std::size_t n = o.positions.size() / 3;
        for (std::size_t i = 0; i < n; ++i) {
          vtx.insert(vtx.end(), {o.positions[3 * i], o.positions[3 * i + 1], o.positions[3 * i + 2]});
          if (o.normals.size() == o.positions.size())
            vtx.insert(vtx.end(), {o.normals[3 * i], o.normals[3 * i + 1], o.normals[3 * i + 2]});
          else
            vtx.insert(vtx.end(), {0.0f, 1.0f, 0.0f});
          vtx.push_back(0.0f);
        }
        idx = o.indices;
      } else {
        // Each face split into its R x R lattice cells: the display shows every sample.
        sample_of.clear();
        lookup_face.clear();
        lookup_b.clear();
        lookup_vertex.clear();
        layout.set_values(g.lambert);
        // One display vertex per sample, shared by the faces (as the samples are); the
        // lattice points between an edge's knots get a vertex per face, looked up.
        std::vector<std::int64_t> vertex_of(layout.sample_count(), -1);
        const auto& sp = layout.positions();
        const auto& sn = layout.normals();
        const std::size_t faces = o.indices.size() / 3;
        for (std::size_t f = 0; f < faces; ++f) {
          const std::uint32_t R = layout.face_resolution(f);
          const std::uint32_t c[3] = {o.indices[3 * f], o.indices[3 * f + 1], o.indices[3 * f + 2]};
          std::vector<std::uint32_t> cell;  // display vertex of lattice point (j, k), row k holding R - k + 1
          auto at = [&](std::uint32_t j, std::uint32_t k) {
            std::size_t off = 0;
            for (std::uint32_t kk = 0; kk < k; ++kk) off += R - kk + 1;
            return cell[off + j];
          };
          for (std::uint32_t k = 0; k <= R; ++k) {
            for (std::uint32_t j = 0; j + k <= R; ++j) {
              const std::uint32_t i = R - j - k;
              const chiaro::Vec3 b{float(i) / float(R), float(j) / float(R), float(k) / float(R)};
              float p[3] = {0, 0, 0}, nn[3] = {0, 0, 0};
              for (int q = 0; q < 3; ++q) {
                for (int a = 0; a < 3; ++a) {
                  p[a] += b[std::size_t(q)] * o.positions[3 * c[q] + std::uint32_t(a)];
                  if (o.normals.size() == o.positions.size()) nn[a] += b[std::size_t(q)] * o.normals[3 * c[q] + std::uint32_t(a)];
                }
              }
              const std::int64_t s = layout.lattice_sample(f, j, k);
              if (s >= 0 && vertex_of[std::size_t(s)] >= 0) {
                cell.push_back(std::uint32_t(vertex_of[std::size_t(s)]));
                continue;
              }
              cell.push_back(std::uint32_t(sample_of.size()));
              sample_of.push_back(s);
              if (s >= 0) {
                vertex_of[std::size_t(s)] = std::int64_t(sample_of.size() - 1);
                const Vec3& q = sp[std::size_t(s)];
                const Vec3& qn = sn[std::size_t(s)];
                vtx.insert(vtx.end(), {q[0], q[1], q[2], qn[0], qn[1], qn[2], g.lambert[std::size_t(s)]});
              } else {
                lookup_face.push_back(std::uint32_t(f));
                lookup_b.push_back(b);
                lookup_vertex.push_back(sample_of.size() - 1);
                vtx.insert(vtx.end(), {p[0], p[1], p[2], nn[0], nn[1], nn[2], layout.lookup(f, b)});
              }
            }
          }
          for (std::uint32_t k = 0; k < R; ++k) {
            for (std::uint32_t j = 0; j + k < R; ++j) {
              idx.insert(idx.end(), {at(j, k), at(j + 1, k), at(j, k + 1)});
              if (j + k + 1 < R) idx.insert(idx.end(), {at(j + 1, k), at(j + 1, k + 1), at(j, k + 1)});
            }
          }
        }
        display.assign(sample_of.size(), 0.0f);
      }
      glGenVertexArrays(1, &m.vao);
      glBindVertexArray(m.vao);
      glGenBuffers(1, &m.vbo);
      glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vtx.size() * sizeof(float)), vtx.data(), GL_STATIC_DRAW);
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
      glEnableVertexAttribArray(1);
      glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
      glEnableVertexAttribArray(2);
      glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 7 * sizeof(float), reinterpret_cast<void*>(6 * sizeof(float)));
      glGenBuffers(1, &m.vbo_e);
      glBindBuffer(GL_ARRAY_BUFFER, m.vbo_e);
      const std::size_t nv = vtx.size() / 7;
      std::vector<float> zeros(nv, 0.0f);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(nv * sizeof(float)), zeros.data(), GL_DYNAMIC_DRAW);
      glEnableVertexAttribArray(3);
      glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, sizeof(float), nullptr);
      glGenBuffers(1, &m.ebo);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ebo);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(std::uint32_t)), idx.data(), GL_STATIC_DRAW);
      glBindVertexArray(0);
      m.count = GLsizei(idx.size());
      triangles += idx.size() / 3;
      meshes.push_back(m);
    }
  }

  void upload(const std::vector<float>& edited) {
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t v = 0; v < sample_of.size(); ++v) {
      const std::int64_t s = sample_of[v];
      if (s >= 0) display[v] = edited[std::size_t(s)];
    }
    if (!lookup_vertex.empty()) {
      layout.values() = edited;
      for (std::size_t i = 0; i < lookup_vertex.size(); ++i) display[lookup_vertex[i]] = layout.lookup(lookup_face[i], lookup_b[i]);
    }
    for (Mesh& m : meshes) {
      if (!m.painted) continue;
      glBindBuffer(GL_ARRAY_BUFFER, m.vbo_e);
      glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(display.size() * sizeof(float)), display.data());
      glBindBuffer(GL_ARRAY_BUFFER, 0);
    }
    last_upload_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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
    gl_->build(*doc_.geometry);
    shown_geometry_ = doc_.geometry.get();
    shown_edited_ = nullptr;
  }
  if (doc_.edited && doc_.edited.get() != shown_edited_) {
    gl_->upload(*doc_.edited);
    shown_edited_ = doc_.edited.get();
  }
}

void MaterialView::draw(int w, int h) {
  gl_->ensure_program();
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
    if (cull_) glEnable(GL_CULL_FACE);
    else glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    glUseProgram(gl_->program);
    const GLuint P = gl_->program;
    float lut[kLut];
    try {
      const ShadingCurve curve(doc_.curve);
      for (int i = 0; i < kLut; ++i) lut[i] = curve.eval(float(i) / float(kLut - 1));
    } catch (const Error&) {
      for (int i = 0; i < kLut; ++i) lut[i] = float(i) / float(kLut - 1);
    }
    glUniform1fv(glGetUniformLocation(P, "lut"), kLut, lut);
    glUniform3fv(glGetUniformLocation(P, "dim"), 1, doc_.colours[0].data());
    glUniform3fv(glGetUniformLocation(P, "mid"), 1, doc_.colours[1].data());
    glUniform3fv(glGetUniformLocation(P, "high"), 1, doc_.colours[2].data());
    glUniform3fv(glGetUniformLocation(P, "sun"), 1, doc_.geometry->sun.data());
    glUniform1i(glGetUniformLocation(P, "has_edits"), doc_.edited ? 1 : 0);
    const int panes = doc_.view == Mv::Split ? 3 : 1;
    const int pw = w / panes;
    for (int pane = 0; pane < panes; ++pane) {
      const int mode = panes == 3 ? pane : doc_.view == Mv::Default ? 1 : doc_.view == Mv::Lambert ? 2 : 0;
      glViewport(pane * pw, 0, pw, h);
      const Mat4 mvp = camera_matrix(doc_.camera, pw, h, 0.02f, 500.0f);
      glUniformMatrix4fv(glGetUniformLocation(P, "mvp"), 1, GL_FALSE, mvp.data());
      for (int pass = 0; pass < 2; ++pass)
      for (const Gl::Mesh& m : gl_->meshes) {
        if (m.painted != (pass == 0)) continue;
        glUniform1i(glGetUniformLocation(P, "mode"), m.painted ? mode : 3);
        glUniform3fv(glGetUniformLocation(P, "albedo"), 1, m.albedo.data());
        glBindVertexArray(m.vao);
        glDrawElements(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr);
      }
    }
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_DEPTH_TEST);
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

void MaterialView::viewport(float w, float h) {
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const int iw = std::max(1, int(w)), ih = std::max(1, int(h));
  // The view is drawn again only when what it shows changed (the document's version covers
  // every action; the size, culling and the buffers shown the rest): an idle frame or one
  // spent in the panel costs nothing here. draw_timed always draws.
  const DrawKey key{doc_.version, iw, ih, cull_, shown_geometry_, shown_edited_};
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
        const float n = 0.02f, f = 500.0f, zn = 2.0f * depth - 1.0f;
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
  ImGui::Checkbox("cull back faces (faster; needs consistent winding)", &cull_);
  // views
  const char* views[] = {"edited", "default", "lambert", "split"};
  for (int i = 0; i < 4; ++i) {
    if (i) ImGui::SameLine();
    if (ImGui::RadioButton(views[i], int(doc_.view) == i)) submit_(json{{"do", "mat_view"}, {"view", views[i]}});
  }
  ImGui::Separator();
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
  // colours
  const char* tones[] = {"dim", "mid", "high"};
  for (int t = 0; t < 3; ++t) {
    chiaro::Rgb c = doc_.colours[std::size_t(t)];
    if (ImGui::ColorEdit3(tones[t], c.data(), ImGuiColorEditFlags_NoInputs)) {
      submit_(json{{"do", "mat_colour"}, {"tone", tones[t]}, {"value", {c[0], c[1], c[2]}}});
    }
    if (t < 2) ImGui::SameLine();
  }
  ImGui::Separator();
  // files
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

}  // namespace chiaro::studio_app
