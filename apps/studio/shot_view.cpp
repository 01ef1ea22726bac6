// chiaro-studio — the Shot tab's lit shot (see shot_view.h).
#define GL_GLEXT_PROTOTYPES 1
#include "shot_view.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "chiaro/core/error.h"

namespace chiaro::studio_app {

namespace {

// One triangle over the framebuffer; texture row 0 = the image's top row, so the picture's
// top is drawn at the framebuffer's top (ImGui shows it with v flipped, as the material view).
const char* kVertex = R"(#version 330 core
out vec2 v_st;
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  v_st = vec2((p.x + 1.0) * 0.5, (1.0 - p.y) * 0.5);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

// base + sun_unmasked × mask(gobo_uv) (docs/scene.md: the STMap re-light; gobo_uv.B = 0 where
// no sample looked the mask up), then the sRGB encoding of render::beauty_srgb; the painting
// over it at `painting` opacity.
const char* kFragment = R"(#version 330 core
in vec2 v_st;
uniform sampler2D base, sun, uv, mask, paint;
uniform float painting;
uniform int wrap_black;
out vec4 colour;
vec3 srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
  vec3 g = texture(uv, v_st).rgb;
  vec2 m = vec2(g.r, 1.0 - g.g);
  float inside = (wrap_black == 1 && (m.x < 0.0 || m.x > 1.0 || m.y < 0.0 || m.y > 1.0)) ? 0.0 : 1.0;
  float t = g.b > 0.0 ? texture(mask, m).r * inside : 0.0;
  vec3 c = srgb(texture(base, v_st).rgb + texture(sun, v_st).rgb * t);
  float p = texture(paint, v_st).r;
  colour = vec4(mix(c, vec3(p), painting), 1.0);
}
)";

void require_built(GLuint object, bool program) {
  GLint ok = 0;
  if (program) glGetProgramiv(object, GL_LINK_STATUS, &ok);
  else glGetShaderiv(object, GL_COMPILE_STATUS, &ok);
  if (ok) return;
  char log[2048];
  if (program) glGetProgramInfoLog(object, sizeof log, nullptr, log);
  else glGetShaderInfoLog(object, sizeof log, nullptr, log);
  throw Error(std::string("shot view: ") + (program ? "shader program: " : "shader: ") + log);
}

GLuint compile(GLenum kind, const char* src) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  require_built(s, false);
  return s;
}

}  // namespace

struct ShotView::Gl {
  GLuint program = 0, vao = 0, fbo = 0, colour = 0;
  GLuint tex[5] = {0, 0, 0, 0, 0};  // base, sun, uv, mask, paint
  int w = 0, h = 0;
  bool picture = false, wrap_black = false, nearest = false;

  Gl() {
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    require_built(program, true);
    glGenVertexArrays(1, &vao);
    glGenTextures(5, tex);
    glGenFramebuffers(1, &fbo);
    glGenTextures(1, &colour);
  }
  ~Gl() {
    glDeleteTextures(5, tex);
    glDeleteTextures(1, &colour);
    glDeleteFramebuffers(1, &fbo);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(program);
  }
  static void upload(GLuint t, const Image& im, GLint internal, GLenum format, bool linear) {
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, linear ? GL_LINEAR : GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, linear ? GL_LINEAR : GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, im.width, im.height, 0, format, GL_FLOAT, im.pixels.data());
  }
  void target(int width, int height) {
    if (w == width && h == height) return;
    glBindTexture(GL_TEXTURE_2D, colour);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    GLint prev = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, GLuint(prev));
    w = width;
    h = height;
  }
  void draw(float painting) {
    GLint prev_fbo = 0, prev_vp[4], prev_program = 0, prev_active = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fbo);
    glGetIntegerv(GL_VIEWPORT, prev_vp);
    glGetIntegerv(GL_CURRENT_PROGRAM, &prev_program);
    glGetIntegerv(GL_ACTIVE_TEXTURE, &prev_active);
    const GLboolean blend = glIsEnabled(GL_BLEND), scissor = glIsEnabled(GL_SCISSOR_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, w, h);
    glUseProgram(program);
    const char* names[5] = {"base", "sun", "uv", "mask", "paint"};
    for (int i = 0; i < 5; ++i) {
      glActiveTexture(GLenum(GL_TEXTURE0 + i));
      glBindTexture(GL_TEXTURE_2D, tex[i]);
      glUniform1i(glGetUniformLocation(program, names[i]), i);
    }
    glUniform1f(glGetUniformLocation(program, "painting"), painting);
    glUniform1i(glGetUniformLocation(program, "wrap_black"), wrap_black ? 1 : 0);
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glActiveTexture(GLenum(prev_active));
    glUseProgram(GLuint(prev_program));
    glBindFramebuffer(GL_FRAMEBUFFER, GLuint(prev_fbo));
    glViewport(prev_vp[0], prev_vp[1], prev_vp[2], prev_vp[3]);
    if (blend) glEnable(GL_BLEND);
    if (scissor) glEnable(GL_SCISSOR_TEST);
  }
};

ShotView::ShotView() : gl_(std::make_unique<Gl>()) {}
ShotView::~ShotView() = default;

bool ShotView::has_picture() const { return gl_->picture; }
int ShotView::width() const { return gl_->w; }
int ShotView::height() const { return gl_->h; }

void ShotView::refresh(const studio::Document& doc) {
  if (doc.images_version != shown_images_) {
    shown_images_ = doc.images_version;
    Gl& g = *gl_;
    g.picture = doc.shot_open && !doc.shot_base.empty() && doc.shot_base.width == doc.shot_width &&
                doc.shot_base.height == doc.shot_height;
    if (g.picture) {
      g.target(doc.shot_width, doc.shot_height);
      Gl::upload(g.tex[0], doc.shot_base, GL_RGB32F, GL_RGB, false);
      Gl::upload(g.tex[1], doc.shot_sun, GL_RGB32F, GL_RGB, false);
      Gl::upload(g.tex[2], doc.shot_uv, GL_RGB32F, GL_RGB, false);
      g.wrap_black = doc.shot_wrap_black;
      g.nearest = doc.shot_nearest;
    }
    if (!doc.shot_painting.empty()) Gl::upload(g.tex[4], doc.shot_painting, GL_R32F, GL_RED, true);
    dirty_ = true;
  }
  // Only the mask moves during a run: upload it alone, and only when it changed.
  const Image& m = doc.mask;
  const bool same = m.width == shown_mask_.width && m.height == shown_mask_.height && m.channels == shown_mask_.channels &&
                    m.pixels == shown_mask_.pixels;
  if (!same && !m.empty()) {
    shown_mask_ = m;
    Image r = m;
    if (r.channels != 1) {  // (the sharp mask has one channel)
      r = Image(m.width, m.height, 1);
      for (std::size_t i = 0; i < r.pixels.size(); ++i) r.pixels[i] = m.pixels[i * std::size_t(m.channels)];
    }
    Gl::upload(gl_->tex[3], r, GL_R32F, GL_RED, !gl_->nearest);  // edges clamped, the scene's filter: as the renderer reads it
    ++mask_uploads_;
    dirty_ = true;
  }
}

unsigned ShotView::draw(float painting) {
  if (!gl_->picture) return 0;
  if (dirty_ || painting != drawn_painting_) {
    gl_->draw(painting);
    dirty_ = false;
    drawn_painting_ = painting;
  }
  return gl_->colour;
}

double ShotView::draw_timed(float painting) {
  const auto t0 = std::chrono::steady_clock::now();
  if (gl_->picture) gl_->draw(painting);
  glFinish();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace chiaro::studio_app
