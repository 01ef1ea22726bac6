// chiaro render — the light view as `chiaro lightview` makes it: the scene seen from the sun,
// framed exactly as the mask plane, so that a guide painted over it lines up pixel for pixel
// with the mask the pattern becomes (docs/algorithms.md §4). The CLI, the studio and the Python module
// frame and render it through these two calls.
#pragma once

#include <memory>
#include <string>

#include "chiaro/core/context.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/light_view_file.h"
#include "chiaro/render/renderer.h"

namespace chiaro::render {

/// The size and frame of a light view, and the mask that lights it (if any).
struct LightViewPlan {
  int width = 0, height = 0;
  MaskFrame frame;
  std::shared_ptr<const LightMask> mask;  ///< loaded from the mask path; null without one
  std::string mask_path;
};

/// Frames the light view of `scene`. `mask_path` ("" = none): a mask image lighting the view
/// (one frame, not a sequence); the view then has the mask's frame. Without one the view has
/// the sun's plane, whose aspect (height / width) comes from sun.plane_height, else from the
/// scene's sun.mask image, else from the size. `width` x `height` (0 x 0 = the mask's size,
/// else 1024 wide at the plane's aspect; height 0 = from the width and the aspect) must frame
/// the plane (within a pixel). With no size the view has the mask's size (the lighting mask,
/// else the scene's sun.mask). Throws chiaro::Error naming what disagrees.
LightViewPlan plan_light_view(const Scene& scene, const std::string& mask_path, int width = 0, int height = 0);
/// The same with a mask already loaded (null = none; `mask_name` is recorded and named in
/// messages).
LightViewPlan plan_light_view(const Scene& scene, std::shared_ptr<const LightMask> mask, const std::string& mask_name,
                              int width = 0, int height = 0);

/// Renders the planned view (RenderOptions' width and height are the plan's); `stats` may be
/// null. A cancelled job returns the rows done (RenderStats::complete false), as render().
Image render_light_view(Renderer& renderer, const LightViewPlan& plan, RenderOptions options, RenderStats* stats,
                        const Job& job = {});

/// The view file (VIEW.json) of a light view written as `image_name` (the image file's name,
/// beside the view file).
LightViewFile light_view_file(const Scene& scene, const LightViewPlan& plan, const std::string& image_name);

/// The view file beside a light view image: `image_path` with the extension .json.
std::string light_view_file_path(const std::string& image_path);

/// Throws chiaro::Error when the view file beside `image_path` exists and is not a view
/// file (is_light_view_file): a light view replaces only its own view files, never a pattern
/// or notes that happen to have the image's name.
void require_replaceable_view_file(const std::string& image_path);

/// Writes a rendered light view (render_light_view's AOVs) as `chiaro lightview` does: the
/// image (write_render_image: EXR with every AOV, else the sRGB beauty) and its view file
/// beside it, both or neither; first require_replaceable_view_file. Throws chiaro::Error.
void write_light_view(const std::string& image_path, const Image& aovs, const Scene& scene, const LightViewPlan& plan);

}  // namespace chiaro::render
