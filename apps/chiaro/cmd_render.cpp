// chiaro render / chiaro lightview — the scene under the masked sun (SPEC.md §4), through
// the Embree renderer of src/render.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/core/interrupt.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "cli_common.h"
#include "commands.h"
#include "progress.h"

namespace chiaro::cli {

namespace {

using namespace chiaro::render;

Scene scene_from(const std::string& path) { return path.empty() ? builtin_scene() : load_scene(path); }

/// EXR: the beauty as the main R, G, B, A and every AOV as a layer (colour layers as half
/// floats with `half`); other formats: the sRGB-encoded beauty.
void write_render(const std::string& path, const Image& aovs, bool half = false) {
  if (lower_extension(path) == ".exr") {
    write_aov_exr(path, aovs, half);
  } else {
    write_image(path, beauty_srgb(aovs));
  }
}

void check_spp(int spp) {
  if (spp < 1 || spp > 4096) throw Error("--spp " + std::to_string(spp) + " is out of range [1, 4096]");
}

struct RenderOptionsCli {
  std::string scene, camera, mask, frames, output, size, id_mask, sun_direction;
  int spp = 0, threads = 0;
  std::uint64_t seed = 0;
  bool seed_given = false, spp_given = false, overwrite = false, quiet = false, no_mask = false, half = false;
};

int render_command(const RenderOptionsCli& o) {
  if (o.output.empty()) throw Error("-o is required ('beauty.exr', or 'beauty.####.exr' with --frames)");
  require_image_extension(has_frame_marker(o.output) ? frame_path(o.output, 0) : o.output, "-o");
  if (o.no_mask && !o.mask.empty()) throw Error("--mask and --no-mask exclude each other");
  Scene scene = scene_from(o.scene);
  if (!o.sun_direction.empty()) {
    float d[3];
    char c1 = 0, c2 = 0;
    std::istringstream is(o.sun_direction);
    if (!(is >> d[0] >> c1 >> d[1] >> c2 >> d[2]) || c1 != ',' || c2 != ',' || !is.eof() ||
        !std::isfinite(d[0] + d[1] + d[2]) || !(d[1] > 0)) {
      throw Error("--sun-direction '" + o.sun_direction + "': expected X,Y,Z towards the sun, above the horizon (Y > 0)");
    }
    scene.sun.direction = normalize(V3{d[0], d[1], d[2]});
    if (length(cross(normalize(scene.sun.up), scene.sun.direction)) < 1e-4f) {
      throw Error("--sun-direction '" + o.sun_direction + "' is parallel to sun.up: the mask plane has no up direction");
    }
  }
  if (!o.id_mask.empty()) {
    require_image_extension(o.id_mask, "--id-mask");
    require_writable(o.id_mask);
  }
  if (o.spp_given) check_spp(o.spp);
  const Camera& camera = scene.camera(o.camera);
  const auto [w, h] = size_or(o.size, scene.render.width, scene.render.height, 32768);
  RenderOptions ro;
  ro.width = w;
  ro.height = h;
  ro.spp = o.spp_given ? o.spp : scene.render.spp;
  ro.seed = o.seed_given ? o.seed : scene.render.seed;
  const std::string mask_source = o.no_mask ? "" : (o.mask.empty() ? scene.sun.mask : o.mask);
  const bool mask_sequence = !mask_source.empty() && has_frame_marker(mask_source);

  // Frames: a template output renders a frame range; a mask sequence needs one.
  std::vector<int> frames;
  if (!o.frames.empty()) {
    frames = parse_frame_spec(o.frames, 0, 99999999);
  } else if (has_frame_marker(o.output) || mask_sequence) {
    throw Error(std::string(mask_sequence ? "the light mask is a sequence ('" + mask_source + "')" : "-o is a frame template") +
                ": give the frames to render with --frames (e.g. --frames 1-240)");
  }
  if (frames.size() > 1) check_frame_template(o.output);  // several frames need a template
  const bool single = frames.empty();
  if (single) frames.push_back(0);
  auto output_of = [&](int f) { return has_frame_marker(o.output) ? frame_path(o.output, f) : o.output; };
  auto mask_of = [&](int f) { return mask_sequence ? frame_path(mask_source, f) : mask_source; };

  // Check every input before the first frame: nothing is written on bad input.
  const auto folder = std::filesystem::path(output_of(frames.front())).parent_path();
  if (!folder.empty() && has_frame_marker(o.output)) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
  }
  require_writable(output_of(frames.front()));
  if (!mask_source.empty()) {
    for (int f : frames) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(mask_of(f), ec)) {
        throw Error("light mask '" + mask_of(f) + "'" + (mask_sequence ? " (frame " + std::to_string(f) + ")" : "") +
                    ": no such file");
      }
    }
  }
  std::unique_ptr<LightMask> mask;
  std::string mask_loaded;
  if (!mask_source.empty()) {
    mask = std::make_unique<LightMask>(load_light_mask(mask_of(frames.front()), scene.sun));
    mask_loaded = mask_of(frames.front());
  }

  Renderer renderer(scene, o.threads);
  // Interpolative objects: the default brightness sees the mask too (per mask frame).
  bool has_interpolative = false;
  for (const auto& obj : scene.objects) has_interpolative |= bool(obj.material.interpolative);
  if (has_interpolative) renderer.initialise_brightness(mask.get());
  const View view = camera_view(camera, w, h);
  if (!o.id_mask.empty()) write_image(o.id_mask, id_mask(renderer.object_ids(view, w, h), w, h));
  install_interrupt_handlers();
  Progress progress("render", long(frames.size()) * h, o.quiet);
  long done = 0, skipped = 0, written = 0;
  try {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const int f = frames[i];
      const std::string path = output_of(f);
      if (!single && !o.overwrite && std::filesystem::exists(path)) {
        ++skipped;
        progress.update(long(i + 1) * h, "frame " + std::to_string(f) + " exists");
        continue;
      }
      if (mask && mask_of(f) != mask_loaded) {
        mask = std::make_unique<LightMask>(load_light_mask(mask_of(f), scene.sun));
        mask_loaded = mask_of(f);
        if (has_interpolative) renderer.initialise_brightness(mask.get());
      }
      ro.progress = [&, i](int rows, int) {
        progress.update(long(i) * h + rows, single ? std::string() : "frame " + std::to_string(f));
      };
      const Image aovs = renderer.render(view, ro, mask.get());
      write_render(path, aovs, o.half);
      ++written;
      ++done;
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Interrupted) throw;
    progress.finish("interrupted");
    std::fprintf(stderr, "render: interrupted; %ld complete frames written\n", written);
    return kInterrupted;
  }
  progress.finish(single ? "(" + output_of(0) + ")"
                         : "(" + std::to_string(written) + " frames, " + std::to_string(skipped) + " existing skipped)");
  return kOk;
}

struct LightviewOptionsCli {
  std::string scene, mask, output, size;
  int spp = 0, threads = 0;
  bool quiet = false, scene_mask = false;
};

nlohmann::json vec_json(V3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

int lightview_command(const LightviewOptionsCli& o) {
  if (o.output.empty()) throw Error("-o VIEW.png is required");
  require_image_extension(o.output, "-o");
  if (!o.mask.empty() && o.scene_mask) throw Error("--mask and --with-scene-mask exclude each other");
  const std::string json_path = std::filesystem::path(o.output).replace_extension(".json").string();
  Scene scene = scene_from(o.scene);
  check_spp(o.spp);
  std::string mask_path = o.scene_mask ? scene.sun.mask : o.mask;
  if (o.scene_mask && mask_path.empty()) throw Error("--with-scene-mask: the scene has no sun.mask");
  if (has_frame_marker(mask_path)) throw Error("lightview takes one mask frame, not the sequence '" + mask_path + "'");
  // The plane's aspect comes from sun.plane_height, else from the scene's mask, else from --size.
  int mw = 0, mh = 0;
  std::string aspect_source = mask_path.empty() ? scene.sun.mask : mask_path;
  if (has_frame_marker(aspect_source)) aspect_source.clear();
  std::unique_ptr<LightMask> mask;
  if (!mask_path.empty()) {
    mask = std::make_unique<LightMask>(load_light_mask(mask_path, scene.sun));
    mw = mask->width();
    mh = mask->height();
  } else if (!aspect_source.empty()) {
    const Image m = read_image(aspect_source);
    mw = m.width;
    mh = m.height;
  }
  const double fixed_aspect = (mw > 0 || scene.sun.plane_height > 0) ? plane_aspect(scene.sun, mw, mh, aspect_source) : 0.0;
  Size size;
  if (!o.size.empty()) {
    size = parse_size(o.size, "--size", 32768);
  } else if (mw > 0) {
    size = {mw, mh};
  } else {
    size = {1024, std::max(1, int(std::lround(1024 * (fixed_aspect > 0 ? fixed_aspect : 1.0))))};
  }
  if (fixed_aspect > 0 && std::abs(size.height - size.width * fixed_aspect) > 1.0) {
    std::ostringstream os;
    os << "--size " << size.width << "x" << size.height << " does not frame the mask plane (height/width " << fixed_aspect
       << "): expected " << size.width << "x" << std::lround(size.width * fixed_aspect);
    throw Error(os.str());
  }
  const MaskFrame frame = mask ? mask->frame()
                               : mask_frame(scene.sun, fixed_aspect > 0 ? fixed_aspect : double(size.height) / size.width);
  require_writable(o.output);
  require_writable(json_path);

  Renderer renderer(scene, o.threads);
  RenderOptions ro;
  ro.width = size.width;
  ro.height = size.height;
  ro.spp = o.spp;
  ro.seed = scene.render.seed;
  install_interrupt_handlers();
  Progress progress("lightview", size.height, o.quiet);
  ro.progress = [&](int rows, int) { progress.update(rows, ""); };
  const Image aovs = renderer.render(light_view(frame, renderer.light_view_lift(frame)), ro, mask.get());
  nlohmann::json j;
  j["version"] = 1;
  j["scene"] = scene.path;
  j["image"] = std::filesystem::path(o.output).filename().string();
  j["pixels"] = {size.width, size.height};
  j["centre"] = vec_json(frame.centre);
  j["right"] = vec_json(frame.right);
  j["up"] = vec_json(frame.up);
  j["sun_direction"] = vec_json(-frame.forward);
  j["width"] = frame.width;
  j["height"] = frame.height;
  j["mask"] = mask_path.empty() ? nlohmann::json() : nlohmann::json(mask_path);
  j["note"] = "pixel (x, y) covers the plane point centre + right*((x+0.5)/W-0.5)*width + up*(0.5-(y+0.5)/H)*height";
  write_render(o.output, aovs);
  write_text_file(json_path, j.dump(2) + "\n");
  progress.finish("(" + o.output + ", " + json_path + ")");
  return kOk;
}

}  // namespace

std::function<int()> register_render(CLI::App& app) {
  auto o = std::make_shared<RenderOptionsCli>();
  CLI::App* cmd = app.add_subcommand("render", "Render the scene from a camera, the sun filtered by the light mask");
  cmd->footer(
      "Without SCENE, the built-in demo scene (docs/scene.md). EXR output holds the beauty as the main R, G, B,\n"
      "A and the AOV layers beauty, sun, sun_unmasked, ambient, mask, albedo, N, Z and s; PNG/TIFF hold the sRGB beauty. With --frames, frame f\n"
      "is lit by mask frame f of a '####' mask sequence; existing frames are skipped unless --overwrite.\n"
      "Exit codes: 0 ok, 2 bad arguments or scene, 3 I/O error, 130 interrupted.");
  cmd->add_option("scene", o->scene, "Scene file (TOML); default: the built-in scene")->type_name("SCENE.toml");
  cmd->add_option("--camera", o->camera, "Camera name (default: render.camera, else the first)")->type_name("NAME");
  cmd->add_option("--mask", o->mask, "Light mask image or '####' sequence (default: sun.mask)")->type_name("FILE");
  cmd->add_flag("--no-mask", o->no_mask, "Ignore the scene's light mask");
  cmd->add_option("--frames", o->frames, "Frames, e.g. 1-240, 1-240x2,300")->type_name("SPEC");
  cmd->add_option("--spp", o->spp, "Samples per pixel")->type_name("N")->default_str("render.spp");
  cmd->add_option("--size", o->size, "Image size (default: render.size)")->type_name("WxH");
  cmd->add_option("--sun-direction", o->sun_direction, "Override sun.direction (towards the sun)")->type_name("X,Y,Z");
  cmd->add_option("--id-mask", o->id_mask,
                  "Also write an object ID mask (object i in colour i: #ff0000, #00ff00, #0000ff, #ffff00, #ff00ff, "
                  "#00ffff, #ffffff, ...; nothing = black), an index mask for chiaro composite")
      ->type_name("IDS.png");
  cmd->add_option("--seed", o->seed, "Sampling seed")->type_name("N")->default_str("render.seed");
  cmd->add_option("--threads", o->threads, "Threads; 0 = all cores (the result does not depend on it)")->default_val(0);
  cmd->add_option("-o,--output", o->output, "Output image (.exr with AOVs, .png, .tif) or a '####' template")
      ->type_name("OUT");
  cmd->add_flag("--overwrite", o->overwrite, "Write frames that exist already");
  cmd->add_flag("--half", o->half, "EXR: colour layers as 16-bit half floats (Z and N stay 32-bit float)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output");
  return [cmd, o]() -> int {
    if (!cmd->parsed()) return -1;
    o->seed_given = cmd->get_option("--seed")->count() > 0;
    o->spp_given = cmd->get_option("--spp")->count() > 0;
    return render_command(*o);
  };
}

std::function<int()> register_lightview(CLI::App& app) {
  auto o = std::make_shared<LightviewOptionsCli>();
  CLI::App* cmd = app.add_subcommand("lightview", "Render the orthographic view from the sun, framed as the mask plane");
  cmd->footer(
      "Paint the guide on this picture: pixel (x, y) of the view is pixel (x, y) of the light mask. The frame\n"
      "used (plane centre, axes, size) is written to a JSON beside the image (VIEW.json).\n"
      "Without SCENE, the built-in demo scene. Exit codes: 0 ok, 2 bad arguments or scene, 3 I/O error.");
  cmd->add_option("scene", o->scene, "Scene file (TOML); default: the built-in scene")->type_name("SCENE.toml");
  cmd->add_option("--size", o->size, "Image size (default: the mask's size, else 1024 wide)")->type_name("WxH");
  cmd->add_option("--mask", o->mask, "Show the scene lit through this mask (default: unmasked sun)")->type_name("FILE");
  cmd->add_flag("--with-scene-mask", o->scene_mask, "Show the scene lit through its own sun.mask");
  cmd->add_option("--spp", o->spp, "Samples per pixel")->default_val(1);
  cmd->add_option("--threads", o->threads, "Threads; 0 = all cores")->default_val(0);
  cmd->add_option("-o,--output", o->output, "Output image (.png, .exr with AOVs, .tif)")->type_name("VIEW.png");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output");
  return [cmd, o]() -> int {
    if (!cmd->parsed()) return -1;
    return lightview_command(*o);
  };
}

}  // namespace chiaro::cli
