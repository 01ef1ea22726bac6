// chiaro-studio — the Shot tab's canvas: the lit shot, live. The camera picture's layers
// (base = beauty − sun, sun_unmasked, gobo_uv; Document::shot_*) are uploaded once per
// shot_render; each new mask (every published iteration of a run) is uploaded alone and the
// fragment shader re-lights the picture, base + sun_unmasked × mask(gobo_uv), then encodes
// sRGB: no ray tracing per frame (docs/studio.md, "The Shot workspace"). UI thread only.
#pragma once

#include <cstdint>
#include <memory>

#include "chiaro/core/image.h"
#include "chiaro/studio/studio.h"

namespace chiaro::studio_app {

class ShotView {
 public:
  ShotView();
  ~ShotView();
  ShotView(const ShotView&) = delete;
  ShotView& operator=(const ShotView&) = delete;

  /// Uploads what changed in `doc` (the picture and painting with the images, the mask
  /// whenever it differs from the last one uploaded).
  void refresh(const studio::Document& doc);
  /// Re-lights into the view's framebuffer (the camera image's size) when the mask, the
  /// picture or the overlay changed; `painting` > 0: the painting over it at that opacity.
  /// Returns the colour texture's GL name (0: nothing to show: no picture yet).
  unsigned draw(float painting);
  /// Re-lights unconditionally and waits for the GPU (glFinish); milliseconds (benchmarks).
  double draw_timed(float painting);
  bool has_picture() const;
  int width() const;
  int height() const;
  std::uint64_t mask_uploads() const { return mask_uploads_; }

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  std::uint64_t shown_images_ = ~std::uint64_t(0);
  Image shown_mask_;
  bool dirty_ = true;
  float drawn_painting_ = -1.0f;
  std::uint64_t mask_uploads_ = 0;
};

}  // namespace chiaro::studio_app
