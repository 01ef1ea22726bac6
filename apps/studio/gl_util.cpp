#define GL_GLEXT_PROTOTYPES 1
#include "gl_util.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "chiaro/core/error.h"

namespace chiaro::studio_app {

namespace {

/// Throws with the log if a shader (program false) or program did not compile or link.
void require_built(const char* what, GLuint object, bool program) {
  GLint ok = 0;
  if (program) glGetProgramiv(object, GL_LINK_STATUS, &ok);
  else glGetShaderiv(object, GL_COMPILE_STATUS, &ok);
  if (ok) return;
  char log[2048];
  if (program) glGetProgramInfoLog(object, sizeof log, nullptr, log);
  else glGetShaderInfoLog(object, sizeof log, nullptr, log);
  if (program) glDeleteProgram(object);
  else glDeleteShader(object);
  throw Error(std::string(what) + (program ? ": shader program: " : ": shader: ") + log);
}

GLuint compile(const char* what, GLenum kind, const char* prelude, const char* src) {
  const GLuint s = glCreateShader(kind);
  const char* parts[2] = {prelude, src};
  glShaderSource(s, 2, parts, nullptr);
  glCompileShader(s);
  require_built(what, s, false);
  return s;
}

}  // namespace

unsigned link_program(const char* what, const char* prelude, const char* vertex, const char* fragment) {
  const GLuint vs = compile(what, GL_VERTEX_SHADER, prelude, vertex);
  const GLuint fs = compile(what, GL_FRAGMENT_SHADER, prelude, fragment);
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  require_built(what, p, true);
  return p;
}

Texture::~Texture() { clear(); }

void Texture::clear() {
  if (id_ != 0) glDeleteTextures(1, &id_);
  id_ = 0;
  width_ = height_ = 0;
}

void Texture::upload(int w, int h, const std::uint8_t* rgba, bool smooth) {
  if (id_ == 0) glGenTextures(1, &id_);
  glBindTexture(GL_TEXTURE_2D, id_);
  const GLint filter = smooth ? GL_LINEAR : GL_NEAREST;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, smooth ? GL_LINEAR : GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, 0x812F /* GL_CLAMP_TO_EDGE */);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, 0x812F);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
  width_ = w;
  height_ = h;
}

static std::uint8_t to_byte(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(std::lround(v * 255.0f));
}

void Texture::upload(const Image& image, bool smooth) {
  if (image.empty()) {
    clear();
    return;
  }
  std::vector<std::uint8_t> rgba(std::size_t(image.width) * image.height * 4, 255);
  const std::size_t n = std::size_t(image.width) * image.height;
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &image.pixels[i * image.channels];
    for (int c = 0; c < 3; ++c) rgba[i * 4 + c] = to_byte(image.channels >= 3 ? p[c] : p[0]);
  }
  upload(image.width, image.height, rgba.data(), smooth);
}

void write_screenshot(const std::string& path, int w, int h) {
  std::vector<std::uint8_t> rgba(std::size_t(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  Image img(w, h, 3);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = &rgba[std::size_t(h - 1 - y) * w * 4];  // GL's row 0 is the bottom
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = row[x * 4 + c] / 255.0f;
  }
  write_image(path, img, PixelDepth::UInt8);
}

}  // namespace chiaro::studio_app
