// chiaro-studio — the Shot tab's lit shot (see shot_view.h).
#define GL_GLEXT_PROTOTYPES 1
#include "shot_view.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "gl_util.h"

namespace chiaro::studio_app {

namespace {

// One triangle over the framebuffer; the picture's top row is drawn at the framebuffer's top
// (ImGui shows it with v flipped, as the material view).
const char* kVertex = R"(
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

// base + sun_unmasked × mask(gobo_uv) (docs/scene.md: the STMap re-light), encoded sRGB.
// Software GL (llvmpipe) fills every fragment on the CPU, so each camera pixel is packed
// once, on upload, into one RGBA32UI texel read with one unfiltered fetch (the framebuffer is
// the camera image, pixel for pixel): R = lit0 = srgb(base) (8-bit RGB) and, in its top
// byte, 255 where a sample looked the mask up (gobo_uv.B > 0, inside the plane for wrap
// "black"); G = lit1 = srgb(base + sun_unmasked); B = u, v (16 bits each); A = the painting
// (8 bits). The shader mixes lit0 and lit1 by t = mask(u, v): exactly srgb(base +
// sun_unmasked × t) for t = 0 and 1 (a sharp mask; in between, at a leaf's edge, the mix is
// in display space). Two fetches (the pixel and the mask) and no pow per fragment.
const char* kFragment = R"(
uniform usampler2D pix;
uniform sampler2D mask;
uniform int height;
#if PAINT
uniform float painting;
#endif
out vec4 colour;
vec3 rgb(uint w) { return vec3(float(w & 255u), float((w >> 8) & 255u), float((w >> 16) & 255u)) * (1.0 / 255.0); }
void main() {
  uvec4 p = texelFetch(pix, ivec2(int(gl_FragCoord.x), height - 1 - int(gl_FragCoord.y)), 0);
  vec2 m = vec2(float(p.b & 65535u), 65535.0 - float(p.b >> 16)) * (1.0 / 65535.0);
  float t = (p.r >> 24) != 0u ? texture(mask, m).r : 0.0;
  vec3 c = mix(rgb(p.r), rgb(p.g), t);
#if PAINT
  c = mix(c, vec3(float(p.a) * (1.0 / 255.0)), painting);
#endif
  colour = vec4(c, 1.0);
}
)";

std::uint8_t srgb_byte(float c) {
  return std::uint8_t(std::lround(linear_to_srgb(c) * 255.0f));  // (clamped to [0, 1] first)
}

}  // namespace

struct ShotView::Gl {
  GLuint program[2] = {0, 0}, vao = 0;  // program[1]: with the painting over it
  // Two framebuffers in turn: a re-light draws into the one the last frame did not show, so
  // it never waits for llvmpipe to finish reading it.
  GLuint fbos[2] = {0, 0}, colours[2] = {0, 0};
  int shown = 0;
  GLuint tex[2] = {0, 0};  // the packed pixels, the mask shown
  // Masks are uploaded round-robin into three textures, so that an upload never waits for
  // llvmpipe to finish a frame that still reads the previous one.
  GLuint masks[3] = {0, 0, 0};
  int next_mask = 0, mask_w = 0, mask_h = 0;
  std::vector<std::uint32_t> packed;  // as uploaded (the painting byte is replaced on its own)
  int w = 0, h = 0;
  bool picture = false, nearest = false;

  static GLuint link(bool paint) {
    const char* prelude = paint ? "#version 330 core\n#define PAINT 1\n" : "#version 330 core\n#define PAINT 0\n";
    return link_program("shot view", prelude, kVertex, kFragment);
  }
  Gl() {
    program[0] = link(false);
    program[1] = link(true);
    glGenVertexArrays(1, &vao);
    glGenTextures(2, tex);
    glGenTextures(3, masks);
    glGenFramebuffers(2, fbos);
    glGenTextures(2, colours);
  }
  ~Gl() {
    glDeleteTextures(1, tex);
    glDeleteTextures(3, masks);
    glDeleteTextures(2, colours);
    glDeleteFramebuffers(2, fbos);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(program[0]);
    glDeleteProgram(program[1]);
  }
  static void upload(GLuint t, int width, int height, const void* data, GLint internal, GLenum format, GLenum type,
                     bool linear) {
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, linear ? GL_LINEAR : GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, linear ? GL_LINEAR : GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, internal, width, height, 0, format, type, data);
  }
  void target(int width, int height) {
    if (w == width && h == height) return;
    GLint prev = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev);
    for (int i = 0; i < 2; ++i) {
      glBindTexture(GL_TEXTURE_2D, colours[i]);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glBindFramebuffer(GL_FRAMEBUFFER, fbos[i]);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colours[i], 0);
    }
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
    shown = 1 - shown;
    glBindFramebuffer(GL_FRAMEBUFFER, fbos[shown]);
    glViewport(0, 0, w, h);
    const GLuint P = program[painting > 0.0f ? 1 : 0];
    glUseProgram(P);
    const char* names[2] = {"pix", "mask"};
    for (int i = 0; i < 2; ++i) {
      glActiveTexture(GLenum(GL_TEXTURE0 + i));
      glBindTexture(GL_TEXTURE_2D, tex[i]);
      glUniform1i(glGetUniformLocation(P, names[i]), i);
    }
    glUniform1i(glGetUniformLocation(P, "height"), h);
    if (painting > 0.0f) glUniform1f(glGetUniformLocation(P, "painting"), painting);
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
      const int W = doc.shot_width, H = doc.shot_height;
      const std::size_t n = std::size_t(W) * std::size_t(H);
      g.packed.assign(n * 4, 0);
      const bool painted = doc.shot_painting.width == W && doc.shot_painting.height == H;
      for (std::size_t i = 0; i < n; ++i) {
        const float* b = &doc.shot_base.pixels[i * 3];
        const float* s = &doc.shot_sun.pixels[i * 3];
        const float* uv = &doc.shot_uv.pixels[i * 3];
        std::uint32_t lit0 = 0, lit1 = 0;
        for (int c = 0; c < 3; ++c) {
          lit0 |= std::uint32_t(srgb_byte(b[c])) << (8 * c);
          lit1 |= std::uint32_t(srgb_byte(b[c] + s[c])) << (8 * c);
        }
        const bool outside = doc.shot_wrap_black && (uv[0] < 0 || uv[0] > 1 || uv[1] < 0 || uv[1] > 1);
        if (uv[2] > 0.0f && !outside) lit0 |= 255u << 24;
        const auto q = [](float v) { return std::uint32_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f)); };
        g.packed[i * 4 + 0] = lit0;
        g.packed[i * 4 + 1] = lit1;
        g.packed[i * 4 + 2] = q(uv[0]) | (q(uv[1]) << 16);
        g.packed[i * 4 + 3] =
            painted ? std::uint32_t(std::lround(std::clamp(doc.shot_painting.pixels[i], 0.0f, 1.0f) * 255.0f)) : 0u;
      }
      g.target(W, H);
      Gl::upload(g.tex[0], W, H, g.packed.data(), GL_RGBA32UI, GL_RGBA_INTEGER, GL_UNSIGNED_INT, false);
      if (g.nearest != doc.shot_nearest) shown_mask_ = Image();  // the mask's filter changes: upload it again
      g.nearest = doc.shot_nearest;
    }
    dirty_ = true;
  }
  // Only the mask moves during a run: upload it alone, and only when it changed.
  const Image& m = doc.mask;
  const bool same = m.width == shown_mask_.width && m.height == shown_mask_.height && m.channels == shown_mask_.channels &&
                    m.pixels == shown_mask_.pixels;
  if (!same && !m.empty()) {
    shown_mask_ = m;
    // 8 bits: the sharp mask is 0 or 1 (a leaf's edge anti-aliased); edges clamped and the
    // scene's filter, as the renderer reads it.
    std::vector<std::uint8_t> r(std::size_t(m.width) * std::size_t(m.height));
    for (std::size_t i = 0; i < r.size(); ++i)
      r[i] = std::uint8_t(std::lround(std::clamp(m.pixels[i * std::size_t(m.channels)], 0.0f, 1.0f) * 255.0f));
    Gl& g = *gl_;
    const GLuint t = g.masks[g.next_mask];
    g.next_mask = (g.next_mask + 1) % 3;
    if (g.mask_w != m.width || g.mask_h != m.height) {  // a new size: allocate the three
      for (GLuint k : g.masks) Gl::upload(k, m.width, m.height, nullptr, GL_R8, GL_RED, GL_UNSIGNED_BYTE, !g.nearest);
      g.mask_w = m.width;
      g.mask_h = m.height;
    }
    glBindTexture(GL_TEXTURE_2D, t);
    const GLint filter = g.nearest ? GL_NEAREST : GL_LINEAR;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, m.width, m.height, GL_RED, GL_UNSIGNED_BYTE, r.data());
    g.tex[1] = t;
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
  return gl_->colours[gl_->shown];
}

double ShotView::draw_timed(float painting) {
  const auto t0 = std::chrono::steady_clock::now();
  if (gl_->picture) gl_->draw(painting);
  glFinish();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace chiaro::studio_app
