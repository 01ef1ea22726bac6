// chiaro studio — the Shot workspace's scene side (docs/studio.md, "The Shot workspace"): a
// scene and one of its cameras, the pull-back of a painting over the camera's view into the
// guide Ḡ and the weight n (render::shot_guide, docs/shot.md), and the camera picture the app
// re-lights live: base = beauty − sun, sun_unmasked and gobo_uv of one render through a white
// mask on the pull-back's plane, so that
//   lit shot = base + sun_unmasked × T(gobo_uv)
// for any mask T at the guide's size (docs/scene.md, "Re-lighting the gobo in comp").
// The studio model (studio.cpp) owns one while a shot is open; the thread that applies
// actions uses it.
#pragma once

#include <memory>
#include <string>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/render/shot.h"

namespace chiaro::studio {

/// What shot_open chose (kept in the project as shot/shot.json).
struct ShotSetup {
  std::string scene;   ///< as given (relative to the project); "" = the built-in scene
  std::string camera;  ///< "" = the scene's render.camera, else its first
  int width = 0, height = 0;  ///< the camera image (0 x 0: the scene's render.size)
  int spp = 1;                ///< samples per pixel of the pull-back and the picture
};

/// The camera picture's three layers at the camera image's size (RGB, linear light).
struct ShotPicture {
  Image base;          ///< beauty − sun: ambient and the background (what no mask changes)
  Image sun_unmasked;  ///< the direct sun without the mask, with shadows
  Image gobo_uv;       ///< R = u, G = v (STMap, v up) of the mask at the guide's size, B = share
  bool wrap_black = false;  ///< the scene's wrap = "black": outside [0, 1] the light is 0
  bool nearest = false;     ///< the scene's filter = "nearest" (else bilinear)
};

class ShotScene {
 public:
  /// Loads the scene (relative to `project_dir`), checks the camera and the sizes; the mask
  /// (guide) is mask_width x mask_height. Throws chiaro::Error naming what is wrong.
  ShotScene(const std::string& project_dir, const ShotSetup& setup, int mask_width, int mask_height,
            ExecutionContext& context);
  ~ShotScene();

  const ShotSetup& setup() const { return setup_; }
  int width() const { return width_; }    ///< the camera image (= the painting)
  int height() const { return height_; }
  int mask_width() const { return mask_width_; }
  int mask_height() const { return mask_height_; }

  /// The pull-back of `painting` (width() x height(), 1 channel): Ḡ, n and the plane.
  render::ShotGuide pull_back(const Image& painting);
  /// The camera picture through a white mask on the pull-back's plane (render::Renderer).
  ShotPicture picture();
  /// The render itself (all the AOVs it filled), for shot/render.exr; after picture().
  const Image& aovs() const { return aovs_; }
  /// The pull-back's plane as a view file (VIEW.json) in shot/, naming `image_name` and the
  /// scene relative to shot/ (the built-in scene as "built-in").
  render::LightViewFile view_file(const std::string& image_name);

 private:
  const render::MaskFrame& frame();
  ShotSetup setup_;
  int width_ = 0, height_ = 0, mask_width_ = 0, mask_height_ = 0;
  std::unique_ptr<render::Scene> scene_;
  std::unique_ptr<render::Renderer> renderer_;
  render::Camera camera_;
  render::ShotGuide framed_;  ///< a pull-back (for its frame; the frame does not depend on the painting)
  bool has_frame_ = false;
  Image aovs_;
};

/// A camera picture's RGB re-lit through `mask` (1 channel at the guide's size, bilinear,
/// edges clamped, or nearest as the scene's filter): base + sun_unmasked × mask(gobo_uv), the fragment shader's arithmetic on
/// the CPU (tests; the app does it on the GPU).
Image relight(const ShotPicture& picture, const Image& mask);

}  // namespace chiaro::studio
