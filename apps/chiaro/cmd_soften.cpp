// chiaro soften — the soft light mask of a saved pattern: layers of foliage blurred by the
// sun's disk at their distances (docs/algorithms.md §2).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <toml++/toml.h>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/outputs.h"
#include "chiaro/soften/soften.h"
#include "cli_common.h"
#include "commands.h"
#include "interrupt.h"

namespace chiaro::cli {

namespace {

struct SoftenOptions {
  std::string pattern, config, scene, size, output, layers_out, filter;
  int mask_depth = 8;
  int threads = 0;
  bool quiet = false, reassign = false, update = false;
};

}  // namespace

void require_image_extension(const std::string& path, const std::string& option) {
  const std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".exr" && ext != ".tif" && ext != ".tiff") {
    throw Error(option + " '" + path + "': use a .png, .exr or .tif file");
  }
}

void write_mask_image(const std::string& path, const Image& mask, int depth) {
  write_image(path, mask, depth == 16 ? PixelDepth::UInt16 : PixelDepth::UInt8);
}

std::vector<NamedPath> layer_files(const std::string& dir, std::size_t layers, const std::string& output) {
  std::vector<NamedPath> files;
  for (const std::string& path : layer_output_paths(dir, layers, output)) files.push_back({"--layers-out", path});
  return files;
}

void render_soft_outputs(const SoftenParams& params, const Pattern& pattern, std::vector<ShapeInstance>& instances,
                         int width, int height, ExecutionContext& context, const std::string& output, int depth,
                         const std::string& layers_out, FileSet& files, const Job& job) {
  const SoftMask soft = soften_pattern(params, pattern, instances, width, height, context, !layers_out.empty(), job);
  stage_soft_outputs(files, soft, output, layers_out, depth == 16 ? PixelDepth::UInt16 : PixelDepth::UInt8, job);
}

CLI::Option* add_pattern_argument(CLI::App* cmd, std::string& pattern) {
  return cmd->add_option("pattern", pattern, "Pattern file (from chiaro pattern)")->required()->type_name("PATTERN.json");
}

CLI::Option* add_mask_depth_option(CLI::App* cmd, int& depth, const std::string& help) {
  return cmd->add_option("--mask-depth", depth, help)->check(CLI::IsMember({8, 16}))->default_val(8);
}

CLI::Option* add_scene_setup_option(CLI::App* cmd, std::string& scene) {
  return cmd->add_option("--scene", scene,
                         "Scene file whose [sun] angular_diameter and plane_width the mask is softened for; "
                         "[soften]'s sun_diameter and plane_width must then agree or be left out")
      ->type_name("SCENE.toml");
}

void check_layers_out(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  if (std::filesystem::is_directory(dir, ec)) {
    require_writable((std::filesystem::path(dir) / "layer0_soft.png").string());
  } else {
    if (std::filesystem::exists(dir, ec)) throw Error("--layers-out '" + dir + "' is a file, not a folder");
    // The folder is made later, after every input was checked: its parent must take it.
    std::filesystem::path parent = std::filesystem::absolute(dir, ec).lexically_normal().parent_path();
    while (!parent.empty() && !std::filesystem::exists(parent, ec)) parent = parent.parent_path();
    require_writable((parent / "layers-out").string());
  }
}

void prepare_layers_out(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw Error("--layers-out '" + dir + "': cannot create folder", ErrorKind::Io);
  require_writable((std::filesystem::path(dir) / "layer0_soft.png").string());
}

namespace {

int soften(const SoftenOptions& o) {
  if (o.output.empty()) throw Error("-o MASK.exr|.png is required");
  require_writable(o.output);
  require_image_extension(o.output, "-o");
  check_layers_out(o.layers_out);
  Pattern pattern = load_pattern(o.pattern);
  const ProjectConfig config = open_project_config(o.config);
  SoftenSetupInputs given = config.soften_inputs();
  const toml::table filter{{"soften", toml::table{{"filter", o.filter}}}};
  if (!o.filter.empty()) {
    given.overrides = &filter;
    given.overrides_source = "--filter";
  }
  given.scene_file = o.scene;
  given.recorded_view = &pattern.view;  // a shot fit's plane sizes the blur
  given.recorded_file = o.pattern;
  SoftenParams params = soften_setup(given);
  if (!pattern.soften.is_null()) {
    // A pattern optimised through the blur (objective "soft") records its [soften]: without
    // --config, --scene and --filter that is the setting, and the mask is the one optimised;
    // given ones must agree with it (docs/formats.md).
    SoftenSetupInputs record;
    record.recorded = &pattern.soften;
    record.recorded_file = o.pattern;
    record.recorded_view = &pattern.view;
    const SoftenParams recorded = soften_setup(record);
    if (o.config.empty() && o.scene.empty() && o.filter.empty()) {
      params = recorded;
    } else if (const std::string d = soften_difference(params, recorded); !d.empty()) {
      throw Error(o.pattern + " was optimised through the soft mask of the [soften] it records (objective \"soft\"), "
                  "and --config/--scene/--filter disagree with it: " + d + " (given / recorded), so the mask would not "
                  "be the one optimised: leave them out to use the recorded settings, or fit the pattern to the new "
                  "ones with chiaro pattern --continue " + o.pattern + " --config ...");
    }
  }
  const auto [w, h] = size_or(o.size, pattern.params.width, pattern.params.height, PatternParams::kMaxSize);
  // No output may be an input; --update writes back into PATTERN.json, its purpose.
  std::vector<NamedPath> outputs = layer_files(o.layers_out, params.layers.size(), o.output);
  outputs.insert(outputs.begin(), {"-o", o.output});
  require_distinct_files({{"the pattern", o.pattern}, {"--config", o.config}, {"--scene", o.scene}, {"--filter", params.filter}}, outputs);
  std::error_code ec;
  const bool made_layers_out = !o.layers_out.empty() && !std::filesystem::exists(o.layers_out, ec);
  prepare_layers_out(o.layers_out);
  std::vector<ShapeInstance> instances = pattern.instances;
  if (o.reassign) {
    for (ShapeInstance& s : instances) s.layer = s.colour = -1;
  }
  std::optional<FileSet> files(std::in_place);  // the mask, its layers and the updated pattern: all or none
  ExecutionContext context(o.threads, ProcessThreads::Limit);
  // Ctrl-C / SIGTERM: the transforms stop within a row, the writing within a strip of rows
  // (write_image with the job), and nothing is written (a soft mask is one result: there is
  // no partial one to keep). Exit 130.
  install_interrupt_handlers();
  const Job job = interrupt_job();
  const auto interrupted = [&] {
    files.reset();  // the staged files first: a folder made for --layers-out is then empty again
    if (made_layers_out) std::filesystem::remove(o.layers_out, ec);  // only if still empty
    std::fprintf(stderr, "soften: interrupted; nothing was written\n");
    return int(kInterrupted);
  };
  try {
    render_soft_outputs(params, pattern, instances, w, h, context, o.output, o.mask_depth, o.layers_out, *files, job);
    if (o.update) {  // record the layers and colours in the pattern file
      pattern.instances = instances;
      files->stage(o.pattern, [&](const std::string& tmp) { save_pattern(tmp, pattern); });
    }
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Interrupted) return interrupted();
    throw;
  }
  if (job.cancelled()) return interrupted();  // during the writing: the staged files are removed
  files->commit();
  if (!o.quiet) {
    std::fprintf(stderr, "soften: %zu instances in %zu layer(s), %dx%d -> %s\n", instances.size(), params.layers.size(), w,
                 h, o.output.c_str());
  }
  return kOk;
}

}  // namespace

std::function<int()> register_soften(CLI::App& app) {
  auto o = std::make_shared<SoftenOptions>();
  CLI::App* cmd = app.add_subcommand("soften", "Render a pattern as a soft sun-shadow mask: layers blurred by the sun's disk");
  cmd->footer(
      "Settings: [soften] and [[soften.layer]] in --config (see docs/parameters.md).\n"
      "Each instance keeps the layer and palette colour recorded in PATTERN.json; unassigned ones are\n"
      "assigned from the pattern's seed (--reassign redoes all, --update records them in the file).\n"
      "Exit codes: 0 ok, 2 bad input, 3 I/O error, 130 interrupted (nothing is written).");
  add_pattern_argument(cmd, o->pattern);
  cmd->add_option("--config", o->config, "TOML file with [soften]")->type_name("FILE.toml");
  add_scene_setup_option(cmd, o->scene);
  cmd->add_option("--size", o->size, "Mask size (default: the pattern's optimisation size)")->type_name("WxH");
  cmd->add_option("--filter", o->filter, "Filter image used as the kernel instead of the disk (e.g. a photo of the sun)")
      ->type_name("IMAGE");
  cmd->add_option("-o,--output", o->output, "Mask to write: .exr (linear float) or .png/.tif")->type_name("MASK");
  add_mask_depth_option(cmd, o->mask_depth);
  cmd->add_option("--layers-out", o->layers_out, "Also write each layer's sharp and soft image into this folder")
      ->type_name("DIR");
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores (the result does not depend on it)");
  cmd->add_flag("--reassign", o->reassign, "Ignore the layers and colours recorded in the pattern");
  cmd->add_flag("--update", o->update, "Write the layers and colours used back into PATTERN.json");
  cmd->add_flag("-q,--quiet", o->quiet, "No summary line");
  return command_action(cmd, [o] { return soften(*o); });
}

}  // namespace chiaro::cli
