// chiaro shade / chiaro paint — the interpolative material (docs/algorithms.md §5): render brightness
// in the seed's three views, and paint it by strokes.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string_view>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/material/brightness_file.h"
#include "chiaro/render/paint.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "cli_common.h"
#include "commands.h"
#include "interrupt.h"
#include "progress.h"

namespace chiaro::cli {

namespace {

using namespace chiaro::render;

/// interpolative_object, its message naming the flag (--object) rather than the argument.
std::size_t chosen_object(const Scene& scene, const std::string& object) {
  try {
    return interpolative_object(scene, object);
  } catch (const Error& e) {
    std::string m = e.what();
    const std::string key = ": choose one by name (object)";
    const std::size_t at = m.rfind(key);
    if (at == std::string::npos) throw;
    throw Error(m.replace(at, key.size(), ": choose one with --object"), e.kind());
  }
}

/// --brightness FILE onto the chosen interpolative object.
void load_edits_onto(Scene& scene, const std::string& object, const std::string& path) {
  if (path.empty()) return;
  const std::size_t i = chosen_object(scene, object);
  const SceneObject& obj = scene.objects[i];
  chiaro::load_edits(*scene.objects[i].material.interpolative, path, obj.own_mesh(), obj.mesh);
}

std::unique_ptr<LightMask> scene_mask(const Scene& scene, const std::string& mask) {
  const std::string path = mask.empty() ? scene.sun.mask : mask;
  if (path.empty()) return nullptr;
  if (has_frame_marker(path)) {
    throw Error("light mask '" + path + "': shade and paint take one mask frame, not a sequence");
  }
  return std::make_unique<LightMask>(load_light_mask(path, scene.sun));
}

struct ShadeOptions {
  std::string scene, camera, view = "edited", hsv, brightness, object, mask, output, size;
  int spp = 0, threads = 0;
  double max_memory = kDefaultMaxMemoryGb;
  bool spp_given = false, quiet = false, half = false;
};

int shade_command(const ShadeOptions& o) {
  if (o.output.empty()) throw Error("-o IMAGE is required (.png, .tif, or .exr with the AOVs and s)");
  require_image_extension(o.output, "-o");
  float threshold = 0, percent = 0;
  if (!o.hsv.empty()) {
    char comma = 0;
    std::istringstream is(o.hsv);
    if (!(is >> threshold >> comma >> percent) || comma != ',' || !is.eof() || !(threshold >= 0 && threshold <= 1) ||
        !(percent >= 0 && percent <= 100)) {
      throw Error("--hsv-adjust '" + o.hsv + "': expected THRESHOLD,PERCENT with THRESHOLD in [0, 1] and PERCENT in [0, 100]");
    }
  }
  if (o.spp_given && (o.spp < 1 || o.spp > 4096)) throw Error("--spp " + std::to_string(o.spp) + " is out of range [1, 4096]");
  Scene scene = o.scene.empty() ? builtin_scene() : load_scene(o.scene);
  const Camera& camera = camera_of(scene, o.camera);
  (void)chosen_object(scene, o.object);  // the scene must have one (and --object must name one)
  load_edits_onto(scene, o.object, o.brightness);
  const std::unique_ptr<LightMask> mask = scene_mask(scene, o.mask);
  const auto [w, h] = size_or(o.size, scene.render.width, scene.render.height, render::kMaxRenderSize);
  const int spp = o.spp_given ? o.spp : scene.render.spp;
  check_render_memory({w, h, spp, o.threads, lower_extension(o.output) != ".exr", false}, o.max_memory);
  std::vector<NamedPath> inputs = scene_inputs(scene, o.scene);
  inputs.push_back({"--mask", o.mask});
  inputs.push_back({"--brightness", o.brightness});
  require_distinct_files(inputs, {{"-o", o.output}});
  require_writable(o.output);

  ExecutionContext context(o.threads, ProcessThreads::Limit);
  Renderer renderer(scene, context);
  RenderOptions ro;
  ro.width = w;
  ro.height = h;
  ro.spp = spp;
  ro.seed = scene.render.seed;
  // Only the channels the output needs: EXR holds them all; PNG/TIFF/JPEG the beauty (and
  // the HSV step reads s). render() brings the default brightness up to date for the mask.
  ro.aovs = lower_extension(o.output) == ".exr" ? unsigned(kAovsAll)
            : o.hsv.empty()                    ? unsigned(kAovsBeauty)
                                               : unsigned(kAovsBeauty | kAovsBrightness);
  ro.brightness = o.view == "default" ? BrightnessView::Default
                  : o.view == "lambert" ? BrightnessView::Lambert
                                        : BrightnessView::Edited;
  install_interrupt_handlers();
  Progress progress("shade", h, o.quiet);
  RenderStats rs;
  Image aovs = renderer.render(camera_view(camera, w, h), ro, mask.get(), &rs,
                               interrupt_job([&](double f, std::string_view) { progress.update(std::lround(f * h), ""); }));
  if (!rs.complete) throw Error("interrupted", ErrorKind::Interrupted);
  std::string detail = o.view + " view";
  if (!o.hsv.empty()) detail += ", HSV step on " + std::to_string(hsv_adjust_render(aovs, threshold, percent)) + " pixels";
  if (lower_extension(o.output) == ".exr") {
    write_aov_exr(o.output, aovs, o.half);
  } else {
    write_image(o.output, beauty_srgb(aovs));
  }
  progress.finish("(" + o.output + ", " + detail + ")");
  return kOk;
}

struct PaintOptions {
  std::string scene, strokes, brightness, object, mask, output;
  int threads = 0;
  bool quiet = false;
};

int paint_command(const PaintOptions& o) {
  if (o.output.empty()) throw Error("-o OUT.cbrt is required");
  if (lower_extension(o.output) != kBrightnessExtension) {
    throw Error("-o '" + o.output + "': a brightness file ends in " + kBrightnessExtension);
  }
  if (o.strokes.empty()) throw Error("--strokes STROKES.json is required");
  const std::vector<Stroke> strokes = load_strokes(o.strokes);
  Scene scene = o.scene.empty() ? builtin_scene() : load_scene(o.scene);
  const std::size_t object = chosen_object(scene, o.object);
  load_edits_onto(scene, scene.objects[object].name, o.brightness);
  for (std::size_t i = 0; i < strokes.size(); ++i) {  // every camera exists before any work
    try {
      (void)scene.camera(strokes[i].camera);
    } catch (const Error& e) {
      throw Error(o.strokes + ": strokes[" + std::to_string(i) + "].camera: " + e.what());
    }
  }
  const std::unique_ptr<LightMask> mask = scene_mask(scene, o.mask);
  // -o may be --brightness (painting a file in place is its purpose), no other input.
  std::vector<NamedPath> inputs = scene_inputs(scene, o.scene);
  inputs.push_back({"--strokes", o.strokes});
  inputs.push_back({"--mask", o.mask});
  const auto& im = *scene.objects[object].material.interpolative;
  const std::string edits = o.brightness.empty() ? im.brightness_path : o.brightness;
  for (NamedPath& in : inputs) {
    if (!edits.empty() && same_file(in.path, edits)) in.path.clear();
  }
  require_distinct_files(inputs, {{"-o", o.output}});
  require_writable(o.output);
  ExecutionContext context(o.threads, ProcessThreads::Limit);
  Renderer renderer(scene, context);
  const PaintResult r = paint_strokes(renderer, scene, object, strokes, mask.get());
  save_edits(o.output, *scene.objects[object].material.interpolative);
  if (!o.quiet) {
    std::fprintf(stderr, "paint: %zu strokes, %zu dabs on '%s' (%zu positions missed it), %zu sample changes -> %s\n",
                 strokes.size(), r.dabs, scene.objects[object].name.c_str(), r.missed, r.samples_changed, o.output.c_str());
  }
  return kOk;
}

}  // namespace

std::function<int()> register_shade(CLI::App& app) {
  auto o = std::make_shared<ShadeOptions>();
  CLI::App* cmd = app.add_subcommand("shade", "Render the interpolative material's brightness (edited, default or Lambert view)");
  cmd->footer(
      "Interpolative objects show the colour their brightness s picks between the dim, moderate and highlight\n"
      "textures, with no lighting; other objects render as in 'chiaro render'. EXR output holds every AOV and\n"
      "s (s.Y, premultiplied by its coverage s.A). Without SCENE, the built-in scene. Exit codes: 0 ok, 2 bad input, 3 I/O.");
  add_scene_argument(cmd, o->scene);
  add_camera_option(cmd, o->camera);
  cmd->add_option("--view", o->view, "edited (painted), default (f_s) or lambert (moderate texture, lit)")
      ->check(CLI::IsMember({"edited", "default", "lambert"}))
      ->default_val("edited");
  cmd->add_option("--hsv-adjust", o->hsv, "Post step: where |V - s| > THRESHOLD, reduce it by PERCENT")
      ->type_name("THRESHOLD,PERCENT");
  cmd->add_option("--brightness", o->brightness, "Edited brightness of --object (default: the material's file)")
      ->type_name("FILE.cbrt");
  cmd->add_option("--object", o->object, "The interpolative object --brightness belongs to (default: the only one)")
      ->type_name("NAME");
  cmd->add_option("--mask", o->mask, "Light mask for the default brightness and the sun (default: sun.mask)")->type_name("FILE");
  cmd->add_option("--size", o->size, "Image size (default: render.size)")->type_name("WxH");
  add_spp_option(cmd, o->spp);
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores");
  add_max_memory_option(cmd, o->max_memory);
  cmd->add_option("-o,--output", o->output, "Output image (.png, .tif, .exr)")->type_name("IMAGE");
  cmd->add_flag("--half", o->half, "EXR: colour layers as 16-bit half floats (Z and N stay 32-bit float)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output");
  return command_action(cmd, [cmd, o] {
    o->spp_given = given(cmd, "--spp");
    return shade_command(*o);
  });
}

std::function<int()> register_paint(CLI::App& app) {
  auto o = std::make_shared<PaintOptions>();
  CLI::App* cmd = app.add_subcommand("paint", "Paint an interpolative object's brightness by strokes (batch)");
  cmd->footer(
      "Each stroke is a camera, a path of pixel positions and a brush (increase, decrease or restore, radius in\n"
      "world units, amount, alpha); the stroke file format is in docs/material.md. Writes the edited brightness\n"
      "(.cbrt), tied to the object's mesh. Without SCENE, the built-in scene. Exit codes: 0 ok, 2 bad input, 3 I/O.");
  add_scene_argument(cmd, o->scene);
  cmd->add_option("--strokes", o->strokes, "Stroke file (JSON)")->type_name("STROKES.json");
  cmd->add_option("--brightness", o->brightness, "Start from this edited brightness (default: the material's file, else f_s)")
      ->type_name("IN.cbrt");
  cmd->add_option("--object", o->object, "The interpolative object to paint (default: the only one)")->type_name("NAME");
  cmd->add_option("--mask", o->mask, "Light mask in the default brightness (restore's target)")->type_name("FILE");
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores");
  cmd->add_option("-o,--output", o->output, "Output brightness file")->type_name("OUT.cbrt");
  cmd->add_flag("-q,--quiet", o->quiet, "No summary line");
  return command_action(cmd, [o] { return paint_command(*o); });
}

}  // namespace chiaro::cli
