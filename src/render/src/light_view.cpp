#include "chiaro/render/light_view.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/core/image.h"

namespace chiaro::render {

LightViewPlan plan_light_view(const Scene& scene, const std::string& mask_path, int width, int height) {
  if (has_frame_marker(mask_path)) throw Error("lightview takes one mask frame, not the sequence '" + mask_path + "'");
  std::shared_ptr<const LightMask> mask;
  if (!mask_path.empty()) mask = std::make_shared<const LightMask>(load_light_mask(mask_path, scene.sun));
  return plan_light_view(scene, std::move(mask), mask_path, width, height);
}

LightViewPlan plan_light_view(const Scene& scene, std::shared_ptr<const LightMask> mask, const std::string& mask_name,
                              int width, int height) {
  if (width < 0 || height < 0 || (width == 0 && height > 0)) throw Error("lightview: a size needs a width");
  LightViewPlan plan;
  plan.mask_path = mask ? mask_name : "";
  plan.mask = std::move(mask);
  // The plane's aspect comes from sun.plane_height, else from the mask (the one lighting the
  // view, else the scene's sun.mask), else from the size.
  int mw = 0, mh = 0;
  std::string aspect_source = plan.mask ? mask_name : scene.sun.mask;
  if (plan.mask) {
    mw = plan.mask->width();
    mh = plan.mask->height();
  } else if (!aspect_source.empty() && !has_frame_marker(aspect_source)) {
    const Image m = read_image(aspect_source);
    mw = m.width;
    mh = m.height;
  } else {
    aspect_source.clear();
  }
  const double fixed_aspect =
      (mw > 0 || scene.sun.plane_height > 0) ? plane_aspect(scene.sun, mw, mh, aspect_source) : 0.0;
  if (width > 0 && height > 0) {
    plan.width = width;
    plan.height = height;
  } else if (width > 0) {
    plan.width = width;
    plan.height = std::max(1, int(std::lround(width * (fixed_aspect > 0 ? fixed_aspect : 1.0))));
  } else if (mw > 0) {
    plan.width = mw;
    plan.height = mh;
  } else {
    plan.width = 1024;
    plan.height = std::max(1, int(std::lround(1024 * (fixed_aspect > 0 ? fixed_aspect : 1.0))));
  }
  if (fixed_aspect > 0 && std::abs(plan.height - plan.width * fixed_aspect) > 1.0) {
    std::ostringstream os;
    os << "size " << plan.width << "x" << plan.height << " does not frame the mask plane (height/width "
       << fixed_aspect << "): expected " << plan.width << "x" << std::lround(plan.width * fixed_aspect);
    throw Error(os.str());
  }
  plan.frame = plan.mask ? plan.mask->frame()
                         : mask_frame(scene.sun, fixed_aspect > 0 ? fixed_aspect : double(plan.height) / plan.width);
  return plan;
}

Image render_light_view(Renderer& renderer, const LightViewPlan& plan, RenderOptions options, RenderStats* stats,
                        const Job& job) {
  options.width = plan.width;
  options.height = plan.height;
  return renderer.render(light_view(plan.frame, renderer.light_view_lift(plan.frame)), options, plan.mask.get(), stats,
                         job);
}

LightViewFile light_view_file(const Scene& scene, const LightViewPlan& plan, const std::string& image_name) {
  LightViewFile view;
  view.scene = scene.path;
  view.image = image_name;
  view.pixels_width = plan.width;
  view.pixels_height = plan.height;
  view.frame = plan.frame;
  view.mask = plan.mask_path;
  return view;
}

std::string light_view_file_path(const std::string& image_path) {
  return std::filesystem::path(image_path).replace_extension(".json").string();
}

void require_replaceable_view_file(const std::string& image_path) {
  const std::string json_path = light_view_file_path(image_path);
  std::error_code ec;
  if (std::filesystem::exists(json_path, ec) && !is_light_view_file(json_path)) {
    throw Error("light view '" + image_path + "': its view file '" + json_path +
                "' exists and was not written by lightview: refusing to replace it");
  }
}

void write_light_view(const std::string& image_path, const Image& aovs, const Scene& scene, const LightViewPlan& plan) {
  require_replaceable_view_file(image_path);
  const std::string json_path = light_view_file_path(image_path);
  const LightViewFile view = light_view_file(scene, plan, std::filesystem::path(image_path).filename().string());
  FileSet files;
  files.stage(image_path, [&](const std::string& tmp) { write_render_image(tmp, aovs); });
  files.stage_text(json_path, light_view_to_json(view));
  files.commit();
}

}  // namespace chiaro::render
