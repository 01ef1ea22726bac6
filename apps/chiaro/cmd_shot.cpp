// chiaro shot — the pull-back of a painting over a camera's view into a mask-space guide
// and weight map (docs/shot.md), through the renderer's own camera and sampling.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/exr.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/image_write.h"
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

struct ShotOptionsCli {
  std::string scene, camera, painting, size, output, weight_out, view_out;
  int spp = 0, threads = 0;
  double unseen_value = -1, unseen_weight = 0.02, max_memory = kDefaultMaxMemoryGb;
  bool quiet = false, spp_given = false, unseen_value_given = false;
};

void require_exr(const std::string& path, const std::string& option) {
  if (lower_extension(path) != ".exr") {
    throw Error(option + " '" + path + "': expected an OpenEXR file (.exr): the guide and the weight are floats");
  }
}

void write_y_exr(const std::string& path, const Image& y) {
  Image out = y;
  out.channel_names = {"Y"};
  write_exr(path, out, {false}, interrupt_job());  // Ctrl-C: Error(Interrupted), exit 130, nothing written
}

int shot_command(const ShotOptionsCli& o) {
  if (o.painting.empty()) throw Error("--painting P.png is required (the painting over the camera's view)");
  if (o.size.empty()) throw Error("--size WxH is required (the mask's size)");
  if (o.output.empty()) throw Error("-o GUIDE.exr is required");
  if (o.weight_out.empty()) throw Error("--weight-out W.exr is required");
  require_exr(o.output, "-o");
  require_exr(o.weight_out, "--weight-out");
  if (!o.view_out.empty() && lower_extension(o.view_out) != ".json") {
    throw Error("--view-out '" + o.view_out + "': expected a .json file (VIEW.json)");
  }
  const Size size = parse_size(o.size, "--size", LightViewFile::kMaxPixels);
  Scene scene = o.scene.empty() ? builtin_scene() : load_scene(o.scene);
  const Camera& camera = camera_of(scene, o.camera);
  {
    std::error_code ec;
    if (std::filesystem::is_directory(o.painting, ec)) throw Error("--painting '" + o.painting + "' is a folder, not an image");
    if (!std::filesystem::exists(o.painting, ec)) throw Error("--painting '" + o.painting + "': no such file");
  }
  std::vector<NamedPath> inputs = scene_inputs(scene, o.scene);
  inputs.push_back({"--painting", o.painting});
  std::vector<NamedPath> outputs{{"-o", o.output}, {"--weight-out", o.weight_out}};
  if (!o.view_out.empty()) outputs.push_back({"--view-out", o.view_out});
  require_distinct_files(inputs, outputs);
  for (const NamedPath& p : outputs) require_writable(p.path);
  Image painting;
  try {
    painting = load_guide(o.painting);
  } catch (const Error& e) {
    throw Error(std::string("--painting: ") + e.what(), e.kind());
  }
  ShotOptions so;
  so.mask_width = size.width;
  so.mask_height = size.height;
  so.spp = o.spp_given ? o.spp : 0;
  if (o.unseen_value_given) so.unseen_value = float(o.unseen_value);
  so.unseen_weight = float(o.unseen_weight);
  // The camera's picture is the scene's [render] size: refuse another aspect before tracing.
  const int W = scene.render.width, H = scene.render.height;
  if (!(std::abs(double(painting.height) - double(painting.width) * H / W) <= 1.0 ||
        std::abs(double(painting.width) - double(painting.height) * W / H) <= 1.0)) {
    throw Error("--painting '" + o.painting + "' is " + std::to_string(painting.width) + "x" +
                std::to_string(painting.height) + " but the camera's image (render.size) is " + std::to_string(W) + "x" +
                std::to_string(H) + ": paint at the camera's aspect (any size)");
  }

  // What the pull-back holds: each sunlit sample twice (the rows, then in order; 16 bytes),
  // the painting at the camera's size, the sums and the two outputs per texel.
  {
    const double spp = double(o.spp_given ? o.spp : scene.render.spp);
    // Per texel: the two sums, the two maps and the seen flag.
    const double bytes = double(W) * H * (spp * 32.0 + 8.0) + double(size.width) * size.height * 25.0;
    const double budget = o.max_memory * double(1ull << 30);
    if (bytes > budget) {
      throw Error("a " + std::to_string(W) + "x" + std::to_string(H) + " camera image (render.size) at " +
                  std::to_string(int(spp)) + " spp and a " + o.size + " mask need about " +
                  std::to_string(bytes / double(1ull << 30)) + " GiB, more than --max-memory " +
                  std::to_string(o.max_memory) + ": lower --spp or --size, or raise --max-memory GB");
    }
  }
  ExecutionContext context(o.threads, ProcessThreads::Limit);
  Renderer renderer(scene, context);
  install_interrupt_handlers();
  Progress progress("shot", H, o.quiet);
  ShotGuide shot;
  FileSet files;  // all or none
  try {
    shot = shot_guide(renderer, camera, painting, so,
                      interrupt_job([&](double f, std::string_view) { progress.update(std::lround(f * H), ""); }));
    files.stage(o.output, [&](const std::string& tmp) { write_y_exr(tmp, shot.guide); });
    files.stage(o.weight_out, [&](const std::string& tmp) { write_y_exr(tmp, shot.weight); });
    if (!o.view_out.empty()) files.stage_text(o.view_out, light_view_to_json(shot_view_file(scene, shot, o.output)));
    interrupt_job().throw_if_cancelled("shot");  // a signal after the last strip: nothing is renamed
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Interrupted) throw;
    progress.finish("interrupted");
    std::fprintf(stderr, "shot: interrupted; nothing written\n");
    return kInterrupted;  // `files` removes what was staged
  }
  files.commit();
  progress.finish("(" + std::to_string(shot.samples) + " sunlit samples; " + std::to_string(shot.unseen) +
                  " unseen texels; plane " + (shot.scene_plane ? "the scene's" : "framed on the camera") + ")");
  return kOk;
}

}  // namespace

std::function<int()> register_shot(CLI::App& app) {
  auto o = std::make_shared<ShotOptionsCli>();
  CLI::App* cmd = app.add_subcommand("shot", "Pull a painting of the camera's view back onto the mask: a guide and a weight map");
  cmd->footer(
      "The painting (white = sun, black = shade; stored values, no sRGB decoding; any size of the camera's\n"
      "aspect) is traced through the camera with the renderer's sampling (render.size, render.spp, render.seed):\n"
      "every sample the sun lights directly adds to the mask texels it reads. -o holds the guide, --weight-out\n"
      "the camera pixels per texel (one-channel EXRs, channel Y). The plane is the scene's when [sun] gives\n"
      "plane_width and centre, else framed on what the camera sees (--view-out writes it). docs/shot.md.\n"
      "Exit codes: 0 ok, 2 bad arguments or scene, 3 I/O error, 130 interrupted.");
  add_scene_argument(cmd, o->scene);
  add_camera_option(cmd, o->camera);
  cmd->add_option("--painting", o->painting, "The painting over the camera's view (any image format)")->type_name("P.png");
  cmd->add_option("--size", o->size, "The mask's (guide's) size")->type_name("WxH");
  add_spp_option(cmd, o->spp);
  cmd->add_option("--unseen-value", o->unseen_value, "Guide value of texels no camera pixel sees, 0 to 1")
      ->type_name("V")
      ->check(finite_range(0, 1))
      ->default_str("the weighted mean of the guide");
  cmd->add_option("--unseen-weight", o->unseen_weight, "Their weight, times the mean weight of the seen texels")
      ->type_name("K")
      ->check(finite_range(0, 1e6))
      ->default_val(0.02);
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores (the result does not depend on it)");
  add_max_memory_option(cmd, o->max_memory);
  cmd->add_option("-o,--output", o->output, "The guide (.exr, channel Y)")->type_name("GUIDE.exr");
  cmd->add_option("--weight-out", o->weight_out, "The weight map (.exr, channel Y)")->type_name("W.exr");
  cmd->add_option("--view-out", o->view_out, "The mask plane's frame (VIEW.json)")->type_name("VIEW.json");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output");
  return command_action(cmd, [cmd, o] {
    o->spp_given = given(cmd, "--spp");
    o->unseen_value_given = given(cmd, "--unseen-value");
    return shot_command(*o);
  });
}

}  // namespace chiaro::cli
