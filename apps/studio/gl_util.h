// chiaro-studio — OpenGL helpers: textures from chiaro images and the window's screenshot.
// UI thread only (the thread that owns the GL context).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "chiaro/core/image.h"

namespace chiaro::studio_app {

/// An RGBA8 texture (GL 1.1 calls only, so no loader is needed). Owns its GL name.
class Texture {
 public:
  Texture() = default;
  ~Texture();
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;

  /// Uploads w x h RGBA8 pixels (row 0 = top), replacing the previous contents.
  void upload(int w, int h, const std::uint8_t* rgba, bool smooth = false);
  /// Uploads a 1-channel (grey) or 3-channel image in [0, 1]; alpha = 255.
  void upload(const Image& image, bool smooth = false);
  void clear();

  bool valid() const { return id_ != 0 && width_ > 0; }
  unsigned id() const { return id_; }
  void* imgui_id() const { return reinterpret_cast<void*>(static_cast<std::uintptr_t>(id_)); }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  unsigned id_ = 0;
  int width_ = 0, height_ = 0;
};

/// Reads the back buffer (w x h, after rendering, before the swap) and writes it as an 8-bit
/// RGB PNG, top row first, through chiaro::write_image (atomic). Throws chiaro::Error.
void write_screenshot(const std::string& path, int w, int h);

/// Compiles a vertex and a fragment shader (each `prelude` + its source) and links them into
/// a program (GL 3.3). Throws chiaro::Error "WHAT: shader: LOG" or "WHAT: shader program: LOG",
/// deleting the object that failed.
unsigned link_program(const char* what, const char* prelude, const char* vertex, const char* fragment);

}  // namespace chiaro::studio_app
