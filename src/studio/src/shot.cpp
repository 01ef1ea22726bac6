// chiaro studio — the Shot workspace's scene side (see shot.h).
#include "chiaro/studio/shot.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "chiaro/core/error.h"
#include "chiaro/render/light_mask.h"

namespace chiaro::studio {

namespace fs = std::filesystem;

ShotScene::ShotScene(const std::string& project_dir, const ShotSetup& setup, int mask_width, int mask_height,
                     ExecutionContext& context)
    : setup_(setup), mask_width_(mask_width), mask_height_(mask_height) {
  std::string path = setup.scene;
  if (!path.empty() && !fs::path(path).is_absolute()) path = (fs::path(project_dir) / path).string();
  scene_ = std::make_unique<render::Scene>(path.empty() ? render::builtin_scene() : render::load_scene(path));
  camera_ = scene_->camera(setup.camera);
  width_ = setup.width > 0 ? setup.width : scene_->render.width;
  height_ = setup.height > 0 ? setup.height : scene_->render.height;
  if (width_ < 1 || height_ < 1 || width_ > render::kMaxRenderSize || height_ > render::kMaxRenderSize) {
    throw Error("shot_open.size: " + std::to_string(width_) + "x" + std::to_string(height_) + " is out of range [1, " +
                    std::to_string(render::kMaxRenderSize) + "]",
                ErrorKind::Input);
  }
  renderer_ = std::make_unique<render::Renderer>(*scene_, context);
}

ShotScene::~ShotScene() = default;

render::ShotGuide ShotScene::pull_back(const Image& painting) {
  if (painting.width != width_ || painting.height != height_ || painting.channels != 1) {
    throw Error("shot: the painting must be one channel at the camera image's " + std::to_string(width_) + "x" +
                std::to_string(height_));
  }
  render::ShotOptions o;
  o.mask_width = mask_width_;
  o.mask_height = mask_height_;
  o.width = width_;
  o.height = height_;
  o.spp = setup_.spp;
  render::ShotGuide g = render::shot_guide(*renderer_, camera_, painting, o);
  if (!has_frame_) {
    framed_ = g;
    has_frame_ = true;
  }
  return g;
}

const render::MaskFrame& ShotScene::frame() {
  if (!has_frame_) pull_back(Image(width_, height_, 1, 0.5f));
  return framed_.frame;
}

ShotPicture ShotScene::picture() {
  const render::LightMask white(Image(mask_width_, mask_height_, 1, 1.0f), frame(), scene_->sun.gobo, "shot");
  render::RenderOptions ro;
  ro.width = width_;
  ro.height = height_;
  ro.spp = setup_.spp;
  ro.seed = scene_->render.seed;
  ro.aovs = render::kAovsAll;  // every layer, as `chiaro render` writes shot/render.exr
  aovs_ = renderer_->render(render::camera_view(camera_, width_, height_), ro, &white);
  const auto channel = [&](const std::string& name) {
    const int c = channel_index(aovs_, name);
    if (c < 0) throw Error("shot: the render has no channel " + name);
    return c;
  };
  const int beauty = channel("beauty.R"), sun = channel("sun.R"), unmasked = channel("sun_unmasked.R"),
            uv = channel("gobo_uv.R");
  ShotPicture p;
  p.base = Image(width_, height_, 3);
  p.sun_unmasked = Image(width_, height_, 3);
  p.gobo_uv = Image(width_, height_, 3);
  p.wrap_black = scene_->sun.gobo.wrap == render::GoboControls::Wrap::Black;
  p.nearest = scene_->sun.gobo.filter == render::GoboControls::Filter::Nearest;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      for (int c = 0; c < 3; ++c) {
        p.base.at(x, y, c) = std::max(0.0f, aovs_.at(x, y, beauty + c) - aovs_.at(x, y, sun + c));
        p.sun_unmasked.at(x, y, c) = aovs_.at(x, y, unmasked + c);
        p.gobo_uv.at(x, y, c) = aovs_.at(x, y, uv + c);
      }
    }
  }
  return p;
}

render::LightViewFile ShotScene::view_file(const std::string& image_name) {
  frame();
  render::LightViewFile v = render::shot_view_file(*scene_, framed_, image_name);
  v.image = image_name;  // as given (relative to the view file's folder)
  // The scene as the project names it (a replay in another folder writes the same bytes).
  if (!setup_.scene.empty()) v.scene = fs::path(setup_.scene).is_absolute() ? setup_.scene : "../" + setup_.scene;
  return v;
}

Image relight(const ShotPicture& p, const Image& mask) {
  Image out(p.base.width, p.base.height, 3);
  const int W = mask.width, H = mask.height;
  const auto texel = [&](int x, int y) {
    x = std::clamp(x, 0, W - 1);
    y = std::clamp(y, 0, H - 1);
    return mask.at(x, y, 0);
  };
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      float t = 0.0f;
      if (W > 0 && H > 0 && p.gobo_uv.at(x, y, 2) > 0.0f) {
        const float mu = p.gobo_uv.at(x, y, 0), mv = 1.0f - p.gobo_uv.at(x, y, 1);
        if (!(p.wrap_black && (mu < 0 || mu > 1 || mv < 0 || mv > 1))) {
          if (p.nearest) {
            t = texel(int(std::floor(mu * float(W))), int(std::floor(mv * float(H))));
          } else {  // bilinear between texel centres, edges clamped (GL_LINEAR, GL_CLAMP_TO_EDGE)
            const float fx = mu * float(W) - 0.5f, fy = mv * float(H) - 0.5f;
            const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
            const float ax = fx - float(x0), ay = fy - float(y0);
            t = (texel(x0, y0) * (1 - ax) + texel(x0 + 1, y0) * ax) * (1 - ay) +
                (texel(x0, y0 + 1) * (1 - ax) + texel(x0 + 1, y0 + 1) * ax) * ay;
          }
        }
      }
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = p.base.at(x, y, c) + p.sun_unmasked.at(x, y, c) * t;
    }
  }
  return out;
}

}  // namespace chiaro::studio
