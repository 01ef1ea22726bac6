// chiaro render / chiaro lightview — the scene under the masked sun (docs/algorithms.md §4), through
// the Embree renderer of src/render.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string_view>


#include "chiaro/composite/exif.h"
#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/render/light_view.h"
#include "chiaro/render/light_view_file.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/render/shot.h"
#include "cli_common.h"
#include "commands.h"
#include "interrupt.h"
#include "progress.h"

namespace chiaro::cli {

namespace {

using namespace chiaro::render;

Scene scene_from(const std::string& path) { return path.empty() ? builtin_scene() : load_scene(path); }

/// A light mask frame must be an image file: a folder or a missing file is named as such.
void require_mask_file(const std::string& path, const std::string& which) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error("light mask '" + path + "'" + which + " is a folder, not an image");
  if (!std::filesystem::exists(path, ec)) throw Error("light mask '" + path + "'" + which + ": no such file");
}

bool is_exr(const std::string& path) { return lower_extension(path) == ".exr"; }

void check_spp(int spp) {
  if (spp < 1 || spp > render::kMaxSpp) {
    throw Error("--spp " + std::to_string(spp) + " is out of range [1, " + std::to_string(render::kMaxSpp) + "]");
  }
}

struct RenderOptionsCli {
  std::string scene, camera, mask, frames, output, size, id_mask, sun_direction, pattern;
  int spp = 0, threads = 0;
  std::uint64_t seed = 0;
  double max_memory = kDefaultMaxMemoryGb;
  bool seed_given = false, spp_given = false, frames_given = false, overwrite = false, quiet = false, no_mask = false,
       half = false;
};

/// --sun-direction X,Y,Z: the scene's sun from there (above the horizon, not along sun.up).
void set_sun_direction(Scene& scene, const std::string& spec) {
  float d[3];
  char c1 = 0, c2 = 0;
  std::istringstream is(spec);
  if (!(is >> d[0] >> c1 >> d[1] >> c2 >> d[2]) || c1 != ',' || c2 != ',' || !is.eof() ||
      !std::isfinite(d[0] + d[1] + d[2]) || !(d[1] > 0)) {
    throw Error("--sun-direction '" + spec + "': expected X,Y,Z towards the sun, above the horizon (Y > 0)");
  }
  scene.sun.direction = normalize(Vec3{d[0], d[1], d[2]});
  if (length(cross(normalize(scene.sun.up), scene.sun.direction)) < 1e-4f) {
    throw Error("--sun-direction '" + spec + "' is parallel to sun.up: the mask plane has no up direction");
  }
}

/// --pattern P.json: its mask (rendered at its optimisation size, or --mask, an image made
/// from it) on the plane render::pattern_plane says (a shot fit's recorded "view" wins over
/// the scene's, with a warning naming both; docs/shot.md "Rendering the fit").
struct PatternLight {
  std::optional<MaskFrame> frame;  ///< the recorded mask plane (none: the scene's)
  Image mask;                      ///< the pattern's mask (empty with --mask)
};

PatternLight pattern_light(const RenderOptionsCli& o, const Scene& scene) {
  PatternLight out;
  const Pattern p = load_pattern(o.pattern);
  const PatternPlane plane = pattern_plane(p, scene, o.pattern);
  if (!plane.warning.empty() && !o.quiet) std::fprintf(stderr, "warning: %s\n", plane.warning.c_str());
  out.frame = plane.recorded;
  if (o.mask.empty()) {
    out.mask = render_mask(p.shapes, p.instances, PlaneFrame{p.params.width, p.params.height, p.params.shape_size, p.params.wrap});
  }
  return out;
}

/// A mask image on the recorded plane: its aspect must be the plane's (0.5%).
LightMask mask_on_frame(Image image, const MaskFrame& frame, const Scene& scene, const std::string& name) {
  return pattern_light_mask(std::move(image), PatternPlane{frame, {}}, scene, name);
}

/// Where frame f is written and which light mask lights it (a template's frame filled in).
struct FramePaths {
  const std::string& output;       ///< -o: a file or a frame template
  const std::string& mask_source;  ///< the light mask, a sequence's template, or '' = none
  bool mask_sequence;
  std::string output_of(int f) const { return has_frame_marker(output) ? frame_path(output, f) : output; }
  std::string mask_of(int f) const { return mask_sequence ? frame_path(mask_source, f) : mask_source; }
};

/// Every input checked before the first frame, and nothing created before that: the mask
/// frames (each header read: one size, framing the sun's plane), no output an input or a
/// folder, the output writable; then the frame folder made and stale temporaries removed.
void check_frame_files(const RenderOptionsCli& o, const Scene& scene, const std::vector<int>& frames,
                       const FramePaths& paths, const std::optional<MaskFrame>& recorded) {
  const std::string& mask_source = paths.mask_source;
  const bool mask_sequence = paths.mask_sequence;
  // Check every input before the first frame, and create nothing before: on bad input
  // nothing is written. Every mask frame's header is read (not only its existence), and
  // all must have the first one's size: the mask plane is framed by it.
  std::vector<NamedPath> inputs = scene_inputs(scene, o.scene);
  if (!o.pattern.empty()) inputs.push_back({"--pattern", o.pattern});
  std::vector<NamedPath> outputs{{"--id-mask", o.id_mask}};
  int mask_w = 0, mask_h = 0;
  if (!mask_source.empty()) {
    const std::string what = o.mask.empty() ? "sun.mask" : "--mask";
    for (std::size_t i = 0; i < (mask_sequence ? frames.size() : 1); ++i) {
      const std::string path = paths.mask_of(frames[i]);
      const std::string which = mask_sequence ? " (frame " + std::to_string(frames[i]) + ")" : "";
      require_mask_file(path, which);
      const ImageFileInfo info = read_image_info(path);
      if (i == 0) {
        mask_w = info.width;
        mask_h = info.height;
        if (recorded) {
          (void)mask_on_frame(Image(mask_w, mask_h, 1, 1.0f), *recorded, scene, path);  // the recorded plane's aspect
        } else {
          (void)plane_aspect(scene.sun, mask_w, mask_h, path);  // throws if it does not frame sun.plane_height
        }
      } else if (info.width != mask_w || info.height != mask_h) {
        throw Error("light mask '" + path + "'" + which + " is " + std::to_string(info.width) + "x" +
                    std::to_string(info.height) + ", but frame " + std::to_string(frames.front()) + " ('" +
                    paths.mask_of(frames.front()) + "') is " + std::to_string(mask_w) + "x" + std::to_string(mask_h) +
                    ": every frame of a mask sequence must have one size");
      }
      inputs.push_back({what, path});
    }
  }
  for (int f : frames) {
    const std::string path = paths.output_of(f);
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      throw Error("-o: the path of frame " + std::to_string(f) + ", '" + path + "', is a folder, not a frame file");
    }
    outputs.push_back({"-o", path});
  }
  require_distinct_files(inputs, outputs);
  const auto folder = std::filesystem::path(paths.output_of(frames.front())).parent_path();
  if (!folder.empty() && has_frame_marker(o.output)) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
  }
  require_writable(paths.output_of(frames.front()));
  if (!o.id_mask.empty()) require_writable(o.id_mask);
  {  // the temporaries a task killed mid-frame left over this range (docs/farm.md)
    std::vector<std::string> outputs_of_range;
    for (int f : frames) outputs_of_range.push_back(paths.output_of(f));
    remove_stale_temporaries(outputs_of_range);
  }
}

int render_command(const RenderOptionsCli& o) {
  if (o.output.empty()) throw Error("-o is required ('beauty.exr', or 'beauty.####.exr' with --frames)");
  require_image_extension(has_frame_marker(o.output) ? frame_path(o.output, 0) : o.output, "-o");
  if (o.no_mask && !o.mask.empty()) throw Error("--mask and --no-mask exclude each other");
  if (o.no_mask && !o.pattern.empty()) throw Error("--pattern and --no-mask exclude each other");
  Scene scene = scene_from(o.scene);
  if (!o.sun_direction.empty()) set_sun_direction(scene, o.sun_direction);
  if (!o.id_mask.empty()) require_image_extension(o.id_mask, "--id-mask");
  if (o.spp_given) check_spp(o.spp);
  const Camera& camera = camera_of(scene, o.camera);
  const auto [w, h] = size_or(o.size, scene.render.width, scene.render.height, render::kMaxRenderSize);
  RenderOptions ro;
  ro.width = w;
  ro.height = h;
  ro.spp = o.spp_given ? o.spp : scene.render.spp;
  ro.seed = o.seed_given ? o.seed : scene.render.seed;
  check_render_memory({w, h, ro.spp, o.threads, !is_exr(o.output), !o.id_mask.empty()}, o.max_memory);
  // --pattern: its mask (or --mask) on its recorded plane; the scene's sun.mask is not used.
  std::optional<PatternLight> pattern;
  if (!o.pattern.empty()) pattern = pattern_light(o, scene);
  const std::optional<MaskFrame> recorded = pattern ? pattern->frame : std::nullopt;
  const std::string mask_source = o.no_mask ? "" : !o.mask.empty() ? o.mask : pattern ? "" : scene.sun.mask;
  const bool mask_sequence = !mask_source.empty() && has_frame_marker(mask_source);

  // Frames: a template output renders a frame range; a mask sequence needs one.
  std::vector<int> frames;
  if (o.frames_given) {
    frames = parse_frame_spec(o.frames, 0, kMaxFrameNumber, "--frames");
  } else if (has_frame_marker(o.output) || mask_sequence) {
    throw Error(std::string(mask_sequence ? "the light mask is a sequence ('" + mask_source + "')" : "-o is a frame template") +
                ": give the frames to render with --frames (e.g. --frames 1-240)");
  }
  if (frames.size() > 1) check_frame_template(o.output);  // several frames need a template
  const bool single = frames.empty();
  if (single) frames.push_back(0);
  const FramePaths paths{o.output, mask_source, mask_sequence};
  check_frame_files(o, scene, frames, paths, recorded);

  const auto load_mask = [&](const std::string& path) {
    return recorded ? mask_on_frame(read_image(path), *recorded, scene, path) : load_light_mask(path, scene.sun);
  };
  std::unique_ptr<LightMask> mask;
  std::string mask_loaded;
  if (!mask_source.empty()) {
    mask = std::make_unique<LightMask>(load_mask(paths.mask_of(frames.front())));
    mask_loaded = paths.mask_of(frames.front());
  } else if (pattern) {
    mask = std::make_unique<LightMask>(
        pattern_light_mask(std::move(pattern->mask), PatternPlane{recorded, {}}, scene, o.pattern));
  }

  ExecutionContext context(o.threads, ProcessThreads::Limit);
  Renderer renderer(scene, context);
  // Interpolative objects: render() brings their default brightness up to date for the
  // mask of each frame (recomputed only when the mask frame differs).
  // Only the channels the output needs: PNG/TIFF/JPEG hold the beauty alone.
  ro.aovs = is_exr(o.output) ? unsigned(kAovsAll) : unsigned(kAovsBeauty);
  const View view = camera_view(camera, w, h);
  // The ID mask is committed with the first frame written (or alone if every frame exists).
  std::unique_ptr<FileSet> pending_ids;
  if (!o.id_mask.empty()) {
    pending_ids = std::make_unique<FileSet>();
    const Image ids = id_mask(renderer.object_ids(view, w, h), w, h);
    pending_ids->stage(o.id_mask, [&](const std::string& tmp) { write_image(tmp, ids); });
  }
  install_interrupt_handlers();
  Progress progress("render", long(frames.size()) * h, o.quiet);
  long done = 0, skipped = 0, written = 0;
  try {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const int f = frames[i];
      const std::string path = paths.output_of(f);
      if (!single && !o.overwrite && std::filesystem::exists(path)) {
        ++skipped;
        progress.update(long(i + 1) * h, "frame " + std::to_string(f) + " exists");
        continue;
      }
      if (mask && paths.mask_of(f) != mask_loaded) {
        mask = std::make_unique<LightMask>(load_mask(paths.mask_of(f)));
        mask_loaded = paths.mask_of(f);
      }
      const auto rows = [&, i](double fraction, std::string_view) {
        progress.update(long(i) * h + std::lround(fraction * h), single ? std::string() : "frame " + std::to_string(f));
      };
      RenderStats rs;
      const Image aovs = renderer.render(view, ro, mask.get(), &rs, interrupt_job(rows));
      if (!rs.complete) throw Error("interrupted", ErrorKind::Interrupted);  // the frame is not written
      // A frame commits with its AOVs (one EXR), so a farm can resume a sequence.
      FileSet frame;
      frame.stage(path, [&](const std::string& tmp) { write_render_image(tmp, aovs, o.half); });
      frame.commit();
      if (pending_ids) {
        pending_ids->commit();
        pending_ids.reset();
      }
      ++written;
      ++done;
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Interrupted) throw;
    progress.finish("interrupted");
    std::fprintf(stderr, "render: interrupted; %ld complete frames written\n", written);
    return kInterrupted;
  }
  if (pending_ids) pending_ids->commit();
  progress.finish(single ? "(" + paths.output_of(0) + ")"
                         : "(" + std::to_string(written) + " frames, " + std::to_string(skipped) + " existing skipped)");
  return kOk;
}

struct LightviewOptionsCli {
  std::string scene, mask, output, size;
  int spp = 0, threads = 0;
  double max_memory = kDefaultMaxMemoryGb;
  bool quiet = false, scene_mask = false;
};

int lightview_command(const LightviewOptionsCli& o) {
  if (o.output.empty()) throw Error("-o VIEW.png is required");
  require_image_extension(o.output, "-o");
  if (!o.mask.empty() && o.scene_mask) throw Error("--mask and --with-scene-mask exclude each other");
  const std::string json_path = light_view_file_path(o.output);
  Scene scene = scene_from(o.scene);
  check_spp(o.spp);
  std::string mask_path = o.scene_mask ? scene.sun.mask : o.mask;
  if (o.scene_mask && mask_path.empty()) throw Error("--with-scene-mask: the scene has no sun.mask");
  if (!mask_path.empty() && !has_frame_marker(mask_path)) require_mask_file(mask_path, "");
  Size size;
  if (!o.size.empty()) size = parse_size(o.size, "--size", render::kMaxRenderSize);
  const LightViewPlan plan = plan_light_view(scene, mask_path, size.width, size.height);
  size = {plan.width, plan.height};
  check_render_memory({size.width, size.height, o.spp, o.threads, !is_exr(o.output), false}, o.max_memory);
  try {
    require_replaceable_view_file(o.output);
  } catch (const Error& e) {
    throw Error(std::string("-o: ") + e.what() + " (choose another -o)");
  }
  std::vector<NamedPath> inputs = scene_inputs(scene, o.scene);
  inputs.push_back({o.scene_mask ? "sun.mask" : "--mask", mask_path});
  require_distinct_files(inputs, {{"-o", o.output}, {"the view file", json_path}});
  require_writable(o.output);
  require_writable(json_path);

  ExecutionContext context(o.threads, ProcessThreads::Limit);
  Renderer renderer(scene, context);
  RenderOptions ro;
  ro.spp = o.spp;
  ro.seed = scene.render.seed;
  ro.aovs = is_exr(o.output) ? unsigned(kAovsAll) : unsigned(kAovsBeauty);
  install_interrupt_handlers();
  Progress progress("lightview", size.height, o.quiet);
  RenderStats rs;
  const Image aovs = render_light_view(
      renderer, plan, ro, &rs,
      interrupt_job([&](double f, std::string_view) { progress.update(std::lround(f * size.height), ""); }));
  if (!rs.complete) throw Error("interrupted", ErrorKind::Interrupted);
  write_light_view(o.output, aovs, scene, plan);  // the image and its view file, both or neither
  progress.finish("(" + o.output + ", " + json_path + ")");
  return kOk;
}

}  // namespace

const render::Camera& camera_of(const Scene& scene, const std::string& name) {
  if (name.empty()) return scene.camera(name);
  try {
    return scene.camera(name);
  } catch (const Error& e) {
    throw Error(std::string("--camera: ") + e.what());
  }
}

std::vector<NamedPath> scene_inputs(const Scene& scene, const std::string& scene_file) {
  std::vector<NamedPath> in{{"the scene", scene_file}};
  for (const SceneFileRef& f : scene.files) {
    if (f.object >= 0) {
      in.push_back({"object '" + scene.objects[std::size_t(f.object)].name + "''s " + f.what, f.path});
    } else if (!has_frame_marker(f.path)) {
      in.push_back({f.key, f.path});  // a single sun.mask (a sequence's frames are the command's)
    }
  }
  return in;
}

std::function<int()> register_render(CLI::App& app) {
  auto o = std::make_shared<RenderOptionsCli>();
  CLI::App* cmd = app.add_subcommand("render", "Render the scene from a camera, the sun filtered by the light mask");
  cmd->footer(
      "Without SCENE, the built-in demo scene (docs/scene.md). EXR output holds the beauty as the main R, G, B,\n"
      "A and the AOV layers beauty, sun, sun_unmasked, ambient, mask, albedo, N, Z, s and gobo_uv (where the sun looked the mask up,\n"
      "an STMap: sun = sun_unmasked x mask(gobo_uv)); PNG/TIFF hold the sRGB beauty. With --frames, frame f\n"
      "is lit by mask frame f of a '####' mask sequence; existing frames are skipped unless --overwrite.\n"
      "Exit codes: 0 ok, 2 bad arguments or scene, 3 I/O error, 130 interrupted.");
  add_scene_argument(cmd, o->scene);
  add_camera_option(cmd, o->camera);
  cmd->add_option("--mask", o->mask, "Light mask image or '####' sequence (default: sun.mask)")->type_name("FILE");
  cmd->add_flag("--no-mask", o->no_mask, "Ignore the scene's light mask");
  cmd->add_option("--pattern", o->pattern,
                  "Light through this pattern's mask (rendered at its optimisation size; with --mask, that image) on "
                  "the mask plane it records (chiaro pattern --shot), else the scene's; sun.mask is not used")
      ->type_name("PATTERN.json");
  cmd->add_option("--frames", o->frames, "Frames, e.g. 1-240, 1-240x2,300 (at most 1000000, numbers up to 99999999)")
      ->type_name("SPEC");
  add_spp_option(cmd, o->spp);
  cmd->add_option("--size", o->size, "Image size (default: render.size)")->type_name("WxH");
  cmd->add_option("--sun-direction", o->sun_direction, "Override sun.direction (towards the sun)")->type_name("X,Y,Z");
  cmd->add_option("--id-mask", o->id_mask,
                  "Also write an object ID mask (object i in colour i: #ff0000, #00ff00, #0000ff, #ffff00, #ff00ff, "
                  "#00ffff, #ffffff, ...; nothing = black), an index mask for chiaro composite")
      ->type_name("IDS.png");
  cmd->add_option("--seed", o->seed, "Sampling seed, 0 to 2^64-1")
      ->type_name("N")
      ->check(seed_check())
      ->default_str("render.seed");
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores (the result does not depend on it)");
  add_max_memory_option(cmd, o->max_memory);
  cmd->add_option("-o,--output", o->output, "Output image (.exr with AOVs, .png, .tif) or a '####' template")
      ->type_name("OUT");
  cmd->add_flag("--overwrite", o->overwrite, "Write frames that exist already");
  cmd->add_flag("--half", o->half, "EXR: colour layers as 16-bit half floats (Z and N stay 32-bit float)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output");
  return command_action(cmd, [cmd, o] {
    o->seed_given = given(cmd, "--seed");
    o->spp_given = given(cmd, "--spp");
    o->frames_given = given(cmd, "--frames");
    return render_command(*o);
  });
}

std::function<int()> register_lightview(CLI::App& app) {
  auto o = std::make_shared<LightviewOptionsCli>();
  CLI::App* cmd = app.add_subcommand("lightview", "Render the orthographic view from the sun, framed as the mask plane");
  cmd->footer(
      "Paint the guide on this picture: pixel (x, y) of the view is pixel (x, y) of the light mask. The frame\n"
      "used (plane centre, axes, size) is written to a JSON beside the image (VIEW.json).\n"
      "Without SCENE, the built-in demo scene. Exit codes: 0 ok, 2 bad arguments or scene, 3 I/O error.");
  add_scene_argument(cmd, o->scene);
  cmd->add_option("--size", o->size, "Image size (default: the mask's size, else 1024 wide)")->type_name("WxH");
  cmd->add_option("--mask", o->mask, "Show the scene lit through this mask (default: unmasked sun)")->type_name("FILE");
  cmd->add_flag("--with-scene-mask", o->scene_mask, "Show the scene lit through its own sun.mask");
  cmd->add_option("--spp", o->spp, "Samples per pixel, 1 to 4096")->check(int_range(1, render::kMaxSpp))->default_val(1);
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores");
  add_max_memory_option(cmd, o->max_memory);
  cmd->add_option("-o,--output", o->output, "Output image (.png, .exr with AOVs, .tif)")->type_name("VIEW.png");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output");
  return command_action(cmd, [o] { return lightview_command(*o); });
}

}  // namespace chiaro::cli
