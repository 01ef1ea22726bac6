// chiaro pattern — synthesize a light pattern from a guide sketch (docs/algorithms.md §1), or
// re-render a saved pattern at any size.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/hash.h"
#include "chiaro/core/overrides.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/memory.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/render/light_view_file.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/shot.h"
#include "chiaro/soften/soften.h"
#include "cli_common.h"
#include "commands.h"
#include "interrupt.h"
#include "progress.h"

namespace chiaro::cli {

namespace {

struct PatternOptions {
  std::string guide = kBuiltinGuide;
  std::vector<std::string> shapes{kBuiltinLeaf};
  std::string config, scene, size, output, mask, log, snapshots, from, soft_mask, layers_out, continue_from, region, weight;
  std::string camera, shot;  ///< --camera, --shot: fit the camera's view (docs/shot.md "Fitting the shot")
  int mask_depth = 8;
  int every = 10;
  int threads = 0;
  double max_memory = 0;  ///< GB; 0 = the machine's available memory
  bool quiet = false, no_timing = false;
  PatternParams flags;  // values of the flags below, applied only when given
  CLI::Option *seed = nullptr, *candidates = nullptr, *time_limit = nullptr, *max_iterations = nullptr,
              *target_z = nullptr, *guide_option = nullptr, *shape_option = nullptr, *objective = nullptr;
  CLI::Option* camera_option = nullptr;
};

int rerender(const PatternOptions& o) {
  if (!o.continue_from.empty()) throw Error("--from and --continue exclude each other (--from re-renders, --continue optimises on)");
  if (!o.region.empty()) throw Error("--region optimises a region; --from only re-renders a pattern");
  if (!o.weight.empty()) throw Error("--weight weighs an optimisation; --from only re-renders a pattern");
  if (!o.shot.empty()) throw Error("--shot fits a painting of the shot; --from only re-renders a pattern");
  if (o.mask.empty()) throw Error("--from needs --mask MASK.png|.exr to write");
  require_writable(o.mask);
  require_distinct_files({{"--from", o.from}}, {{"--mask", o.mask}});
  Pattern p = load_pattern(o.from);
  const auto [w, h] = size_or(o.size, p.params.width, p.params.height, PatternParams::kMaxSize);
  if (std::abs(double(w) / h - double(p.params.width) / p.params.height) > 0.01) {
    std::fprintf(stderr, "warning: --size %s has another aspect ratio than the pattern (%dx%d): shapes keep "
                 "their proportions, their centres stretch\n", o.size.c_str(), p.params.width, p.params.height);
  }
  const Image mask = render_mask(p.shapes, p.instances, PlaneFrame{w, h, p.params.shape_size, p.params.wrap});
  write_mask_image(o.mask, mask, o.mask_depth);
  if (!o.quiet) std::fprintf(stderr, "pattern: %zu instances rendered at %dx%d to %s\n", p.instances.size(), w, h, o.mask.c_str());
  return kOk;
}

std::string csv_row(const IterationStats& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d,%.6f,%.8f,%.8f,%.8f,%d,%zu\n", s.iteration, s.elapsed_s, s.z_reference, s.z_min,
                s.z_max, s.accepted ? 1 : 0, s.instances);
  return buf;
}

constexpr const char* kFlagsSource = "the command line";

/// The [pattern] keys the flags set, for pattern_setup (with --size when `with_size`), each
/// with its flag.
ParamOverrides flag_overrides(const PatternOptions& o, bool with_size,
                              std::vector<std::pair<std::string, const CLI::Option*>>* flags = nullptr) {
  ParamOverrides out;
  out.source = kFlagsSource;
  auto given = [&](const CLI::Option* option, const char* key, ParamValue v) {
    if (!option->count()) return;
    out.set(key, std::move(v));
    if (flags) flags->emplace_back(key, option);
  };
  given(o.seed, "seed", std::uint64_t(o.flags.seed));
  given(o.candidates, "candidates", std::int64_t(o.flags.candidates));
  given(o.time_limit, "time_limit", double(o.flags.time_limit));
  given(o.max_iterations, "max_iterations", std::int64_t(o.flags.max_iterations));
  given(o.target_z, "target_z", double(o.flags.target_z));
  given(o.objective, "objective", std::string(o.flags.objective));
  if (with_size && !o.size.empty()) {
    const Size s = parse_size(o.size, "--size", PatternParams::kMaxSize);
    out.set("width", std::int64_t(s.width));
    out.set("height", std::int64_t(s.height));
  }
  return out;
}

/// Throws naming the flag whose value is out of its key's range (pattern_setup's check and
/// message, the flag in front: "--candidates 0: pattern.candidates = 0 is out of range [1, 1024]").
void check_flags(const PatternOptions& o) {
  std::vector<std::pair<std::string, const CLI::Option*>> flags;
  const ParamOverrides all = flag_overrides(o, false, &flags);
  for (const auto& [key, option] : flags) {
    ParamOverrides one;
    one.source = kFlagsSource;
    for (const auto& [k, v] : all.values) {
      if (k == key) one.set(k, v);
    }
    PatternSetupInputs in;
    in.overrides = &one;
    try {
      pattern_setup(in);
    } catch (const Error& e) {
      std::string what = e.what();
      const std::string prefix = std::string(kFlagsSource) + ": ";
      if (what.rfind(prefix, 0) == 0) what.erase(0, prefix.size());
      throw Error(option->get_name() + " " + option->as<std::string>() + ": " + what);
    }
  }
}

/// What fails before any input is read: -o missing, an output not writable or of an image
/// extension we cannot write, --layers-out, a flag out of its parameter's range.
void check_pattern_options(const PatternOptions& o) {
  if (o.output.empty()) throw Error("-o PATTERN.json is required (or --from PATTERN.json to re-render)");
  for (const std::string* path : {&o.output, &o.mask, &o.log, &o.soft_mask}) {
    if (!path->empty()) require_writable(*path);
  }
  // Fail now, not after the optimisation, on an extension we cannot write.
  if (!o.mask.empty()) require_image_extension(o.mask, "--mask");
  if (!o.soft_mask.empty()) require_image_extension(o.soft_mask, "--soft-mask");
  check_layers_out(o.layers_out);
  check_flags(o);
  if (o.shot.empty()) {
    if (o.camera_option->count()) throw Error("--camera names the camera of --shot PAINTING (give --shot too)");
  } else {
    if (o.guide_option->count()) {
      throw Error("--guide and --shot exclude each other: --shot's guide is the painting pulled back onto the mask");
    }
    if (!o.weight.empty()) throw Error("--weight and --shot exclude each other: --shot's weight map is the pull-back's n");
    if (!o.continue_from.empty()) {
      throw Error("--continue and --shot exclude each other (a shot fit starts afresh; --continue of a shot fit "
                  "pulls its recorded painting back again)");
    }
    std::error_code ec;
    if (std::filesystem::is_directory(o.shot, ec)) throw Error("--shot '" + o.shot + "' is a folder, not an image");
    if (!std::filesystem::exists(o.shot, ec)) throw Error("--shot '" + o.shot + "': no such file");
  }
}

/// The parameters an optimisation runs with.
struct PatternSetup {
  std::optional<Pattern> base;  ///< the pattern --continue continues
  PatternParams params;
  std::string limit_from;  ///< where params.max_iterations came from, for messages
  SoftenParams soften;
  bool has_soften = false;
};

/// A continuation's stop criteria: the iteration limit counts the total, so it must be
/// above the iterations `base` has, or off with another criterion set.
void check_continuation_limit(const PatternOptions& o, const Pattern& base, const PatternParams& params,
                              const std::string& limit_from) {
  // --max-iterations counts the total, like the file's "iterations".
  const int done = base.iterations;
  if (params.max_iterations > 0 && params.max_iterations <= done) {
    throw Error("--continue " + o.continue_from + ": the iteration limit " + std::to_string(params.max_iterations) +
                " (from " + limit_from + ") is not above the " + std::to_string(done) +
                " iterations the pattern already has; --max-iterations counts the total: give more than " +
                std::to_string(done) + ", or 0 (off) with --target-z or --time-limit");
  }
  if (params.max_iterations == 0 && params.target_z <= 0.0 && params.time_limit <= 0.0) {
    throw Error("--continue " + o.continue_from +
                ": the iteration limit is 0 (off) and no other stop criterion is set: give --max-iterations above " +
                std::to_string(done) + ", --target-z or --time-limit");
  }
}

/// The parameters: --continue's pattern's (else the defaults), then --config and the flags
/// over them (pattern_setup), and the soft model (soften_setup, with --scene); a
/// continuation keeps its optimisation size.
PatternSetup resolve_setup(const PatternOptions& o) {
  // --continue: the saved pattern's parameters are the base that --config and the flags override.
  std::optional<Pattern> base;
  if (!o.continue_from.empty()) {
    if (o.shape_option->count()) {
      throw Error("--shape cannot be used with --continue: " + o.continue_from +
                  " embeds the shapes its instances use, and the optimisation continues with those");
    }
    base = load_pattern(o.continue_from);
  }
  const ProjectConfig config = open_project_config(o.config);
  // The flags over --config over the continued pattern's parameters (pattern_setup).
  const ParamOverrides flags = flag_overrides(o, true);
  PatternSetupInputs inputs;
  if (base) inputs.recorded = &base->params;
  inputs.config = config.table();
  inputs.config_file = o.config;
  inputs.overrides = &flags;
  PatternParams params = pattern_setup(inputs);
  if (base && (params.width != base->params.width || (params.height != 0 && params.height != base->params.height))) {
    const std::string size = std::to_string(base->params.width) + "x" + std::to_string(base->params.height);
    if (!o.size.empty()) {
      throw Error("--size " + o.size + " is not the optimisation size of " + o.continue_from + " (" + size +
                  "): a pattern continues at the size it was optimised at (--from re-renders it at any size)");
    }
    throw Error(o.config + ": pattern.width x height " + std::to_string(params.width) + "x" +
                std::to_string(params.height) + " is not the optimisation size of " + o.continue_from + " (" + size +
                "): a pattern continues at the size it was optimised at");
  }
  std::string limit_from = base ? o.continue_from + " (its parameters.max_iterations)" : "";
  if (const toml::table* t = config.table() ? (*config.table())["pattern"].as_table() : nullptr;
      t && t->contains("max_iterations")) {
    limit_from = o.config + " (pattern.max_iterations)";
  }
  if (o.max_iterations->count()) limit_from = "--max-iterations";
  // A continued soft pattern's recorded [soften] is the base that --config and --scene override.
  SoftenSetupInputs setup = config.soften_inputs();
  if (base) {
    setup.recorded = &base->soften;
    setup.recorded_file = o.continue_from;
    setup.recorded_view = &base->view;  // a shot fit's plane
  }
  const bool has_soften = (base && !base->soften.is_null()) || (config.given() && config.table()->contains("soften"));
  // The scene is the source of the sun's angular diameter and the mask plane's width.
  setup.scene_file = o.scene;
  SoftenParams soften = soften_setup(setup);
  if (base) check_continuation_limit(o, *base, params, limit_from);
  return {std::move(base), std::move(params), std::move(limit_from), std::move(soften), has_soften};
}

/// --region's grey mask, which must have the optimisation size.
Image read_region(const PatternOptions& o, const PatternParams& params) {
  Image region = read_image(o.region);
  if (region.width != params.width || region.height != params.height) {
    throw Error("--region " + o.region + " is " + std::to_string(region.width) + "x" + std::to_string(region.height) +
                ", not the optimisation size " + std::to_string(params.width) + "x" + std::to_string(params.height));
  }
  if (region.channels != 1) region = value_channel(region);
  return region;
}

/// --weight's map (or, continuing without --weight, the continued pattern's recorded one),
/// checked and recorded by the library (assembly.h resolve_weight). `flag` names where it
/// came from in messages.
Image read_weight(const std::string& path, const std::string& flag, const PatternParams& params, GuideInfo& info) {
  ResolvedWeight w = resolve_weight(path, params.width, params.height, flag + " " + path);
  info = std::move(w.info);
  return std::move(w.image);
}

/// Checks that no output is an input, nor two outputs one file; makes --layers-out and the
/// --snapshots folder.
void prepare_outputs(const PatternOptions& o, const std::string& guide_source, bool continued,
                     const SoftenParams& soften, const std::string& painting) {
  // No output may be an input, nor two outputs one file.
  std::vector<NamedPath> inputs{{"--config", o.config}, {"--scene", o.scene}, {"--continue", o.continue_from},
                                {"--region", o.region}, {"--weight", o.weight}};
  if (guide_source != kBuiltinGuide && painting.empty()) inputs.push_back({"--guide", guide_source});
  if (!painting.empty()) inputs.push_back({o.shot.empty() ? "the shot's painting" : "--shot", painting});
  if (!continued) {
    for (const std::string& s : o.shapes) {
      if (s != kBuiltinLeaf) inputs.push_back({"--shape", s});
    }
  }
  std::vector<NamedPath> outputs{{"-o", o.output}, {"--mask", o.mask}, {"--log", o.log}, {"--soft-mask", o.soft_mask}};
  if (!o.soft_mask.empty()) {
    for (const NamedPath& f : layer_files(o.layers_out, soften.layers.size(), o.soft_mask)) outputs.push_back(f);
  }
  require_distinct_files(inputs, outputs);
  prepare_layers_out(o.layers_out);

  if (!o.snapshots.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.snapshots, ec);
    if (!std::filesystem::is_directory(o.snapshots)) throw Error("--snapshots '" + o.snapshots + "': cannot create folder");
    require_writable((std::filesystem::path(o.snapshots) / "snapshot.png").string());
  }
}

/// Writes the pattern and every requested output (mask, log, soft mask and layers), or none.
void write_pattern_outputs(const PatternOptions& o, const PatternOptimizer& opt, const GuideInfo& info,
                           const GuideInfo& weight, StopReason reason, const SoftenParams& soften, bool has_soften,
                           ExecutionContext& context, const std::string& log, const nlohmann::json& view,
                           const ShotRecord& shot) {
  Pattern p = make_pattern(opt, info, reason, weight);  // PATTERN.json "weight" (a constant map weighs nothing: not recorded)
  p.view = view;  // a shot fit's mask plane, which chiaro render --pattern applies
  p.shot = shot;  // and what it pulled back, which --continue pulls back again
  // The soft objective records the [soften] it optimised through (PATTERN.json "soften"), so
  // that chiaro soften of the file alone renders the mask that was optimised.
  if (opt.soft()) p.soften = soften_params_json(soften);
  std::vector<ShapeInstance> layered = p.instances;
  if (has_soften || !o.soft_mask.empty()) {
    assign_layers_and_colours(layered, soften, p.params.seed);
    p.instances = layered;  // the pattern file records each instance's layer and colour
  }
  // One result: the pattern and every requested output are written, or none of them.
  FileSet files;
  files.stage(o.output, [&](const std::string& tmp) { save_pattern(tmp, p, !o.no_timing); });
  if (!o.mask.empty()) {
    files.stage(o.mask, [&](const std::string& tmp) {
      // 8 bits: from the reference's counts a strip at a time (no float image; the same bytes).
      if (o.mask_depth == 8 && !writes_float_samples(tmp, PixelDepth::UInt8)) opt.write_reference_mask8(tmp);
      else write_mask_image(tmp, opt.reference_mask(), o.mask_depth);
    });
  }
  if (!o.log.empty()) files.stage_text(o.log, log);
  if (!o.soft_mask.empty()) {
    render_soft_outputs(soften, p, layered, p.params.width, p.params.height, context, o.soft_mask, o.mask_depth,
                        o.layers_out, files);
  }
  files.commit();
}

/// A shot fit's inputs (--shot): the guide Ḡ and the weight map n at the optimisation size,
/// and the mask plane they lie on (recorded in PATTERN.json "view").
struct ShotInputs {
  render::ShotFitMaps maps;
  nlohmann::json view;  ///< the light-view document of the frame
  ShotRecord record;    ///< PATTERN.json "shot": what was pulled back
  std::size_t samples = 0;
  bool scene_plane = true;
};

/// What a shot fit pulls back: --scene, --camera and --shot, or a continued shot fit's record.
struct ShotSource {
  std::string scene;     ///< "" = the built-in scene
  std::string camera;    ///< "" = render.camera, else the first
  std::string painting;
  std::string what;      ///< names the painting in messages ("--shot 'P.png'")
};

std::string float_hash(const Image& image) {
  return content_hash(std::string_view(reinterpret_cast<const char*>(image.pixels.data()),
                                       image.pixels.size() * sizeof(float)));
}

/// A continued shot fit's inputs as its "shot" record names them (docs/shot.md "Continuing a
/// shot fit"): each file must still exist and hash as recorded; --guide, --scene (another
/// than the recorded one) are refused.
ShotSource recorded_shot(const PatternOptions& o, const Pattern& base) {
  const std::string what = "--continue " + o.continue_from;
  const ShotRecord& r = base.shot;
  if (r.painting.empty()) {
    throw Error(what + ": a shot fit (guide source \"" + base.guide.source +
                "\") without the \"shot\" record of its scene, camera and painting (written by an older chiaro): its "
                "guide and weight map cannot be made again; fit the shot again with --shot");
  }
  if (o.guide_option->count()) {
    throw Error(what + ": a shot fit continues against its painting pulled back again; --guide cannot replace it");
  }
  if (!o.weight.empty()) {
    throw Error(what + ": a shot fit continues with its painting's weight map made again; --weight cannot replace it");
  }
  const std::string scene = r.scene == "built-in" ? "" : r.scene;
  if (!o.scene.empty() && o.scene != scene) {
    throw Error(what + ": the shot was fitted in the scene '" + r.scene + "', not --scene '" + o.scene +
                "' (leave --scene out: the recorded one is used)");
  }
  const auto check = [&](const std::string& path, const std::string& hash, const char* kind) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      throw Error(what + ": the shot's " + kind + " '" + path + "' that it records is not there: its guide cannot be made again");
    }
    if (!hash.empty() && file_hash(path) != hash) {
      throw Error(what + ": the shot's " + kind + " '" + path + "' has changed since the fit (its hash differs from the "
                  "recorded one): the guide would not be the one fitted; fit the shot again with --shot");
    }
  };
  if (!scene.empty()) check(scene, r.scene_hash, "scene");
  check(r.painting, r.painting_hash, "painting");
  return ShotSource{scene, r.camera, r.painting, what + ": the recorded painting '" + r.painting + "'"};
}

/// The optimisation size of a shot fit: params.width x params.height; height 0: from the
/// scene's plane (sun.plane_height given), else square.
void shot_size(const render::Scene& scene, PatternParams& params) {
  if (params.height > 0) return;
  const double aspect = scene.sun.plane_height > 0 ? double(scene.sun.plane_height) / scene.sun.plane_width : 1.0;
  params.height = std::clamp(int(std::lround(params.width * aspect)), 1, PatternParams::kMaxSize);
}

/// The pull-back of --shot through --camera of --scene (render/shot.h) at the optimisation
/// size, the unseen texels filled as [pattern] unseen_value / unseen_weight say.
ShotInputs pull_back_shot(const PatternOptions& o, const ShotSource& src, const render::Scene& scene,
                          const PatternParams& params, ExecutionContext& context) {
  const render::Camera& camera = camera_of(scene, src.camera);
  Image painting;
  try {
    painting = load_guide(src.painting);
  } catch (const Error& e) {
    throw Error(src.what + ": " + e.what(), e.kind());
  }
  // The camera's picture is the scene's [render] size: the painting must have its aspect.
  const int W = scene.render.width, H = scene.render.height;
  if (!(std::abs(double(painting.height) - double(painting.width) * H / W) <= 1.0 ||
        std::abs(double(painting.width) - double(painting.height) * W / H) <= 1.0)) {
    throw Error(src.what + " is " + std::to_string(painting.width) + "x" + std::to_string(painting.height) +
                " but the camera's image (render.size of the scene) is " + std::to_string(W) + "x" +
                std::to_string(H) + ": paint at the camera's aspect (any size)");
  }
  // What the pull-back holds (as chiaro shot's estimate): each sunlit sample, the painting at
  // the camera's size, the sums and the maps per texel.
  const double bytes = double(W) * H * (double(scene.render.spp) * 32.0 + 8.0) +
                       double(params.width) * params.height * 33.0;
  const double budget = o.max_memory > 0 ? o.max_memory * double(1ull << 30) : double(available_memory_bytes());
  if (budget > 0 && bytes > budget) {
    throw Error("--shot: the pull-back of a " + std::to_string(W) + "x" + std::to_string(H) + " camera image at " +
                std::to_string(scene.render.spp) + " spp needs about " + memory_text(bytes) + ", more than " +
                memory_text(budget) + " (--max-memory GB; lower render.spp or render.size in the scene)");
  }
  render::ShotOptions so;
  so.mask_width = params.width;
  so.mask_height = params.height;
  render::Renderer renderer(scene, context);
  render::ShotGuide shot;
  try {
    shot = render::shot_guide(renderer, camera, painting, so, interrupt_job());
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Interrupted) throw;
    throw Error(src.what + ": " + e.what(), e.kind());
  }
  ShotInputs in;
  in.maps = render::shot_fit_maps(shot, params);
  in.samples = shot.samples;
  in.scene_plane = shot.scene_plane;
  const std::string mask_name = o.mask.empty() ? std::filesystem::path(o.output).filename().string() : o.mask;
  in.view = nlohmann::json::parse(render::light_view_to_json(render::shot_view_file(scene, shot, mask_name)));
  in.record.scene = src.scene.empty() ? "built-in" : src.scene;
  in.record.scene_hash = src.scene.empty() ? "" : file_hash(src.scene);
  in.record.camera = camera.name;
  in.record.painting = src.painting;
  in.record.painting_hash = file_hash(src.painting);
  in.record.weight_hash = float_hash(in.maps.weight);
  return in;
}

/// The weight map of a shot fit into the optimiser (z = sum n |D - D'| / sum n: the camera's
/// L1 of the light fraction, docs/shot.md).
void apply_shot_weight(PatternOptimizer& opt, const Image& weight) {
  try {
    opt.set_weight(weight);
  } catch (const Error& e) {
    throw Error(std::string("--shot: the weight map: ") + e.what());
  }
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

int optimize(PatternOptions& o) {
  const auto entered = std::chrono::steady_clock::now();
  const double startup_s = process_seconds();  // exec, loading, parsing the arguments
  check_pattern_options(o);
  PatternSetup setup = resolve_setup(o);
  // --shot: the scene the camera looks at (the built-in one without --scene), and the size.
  // --continue of a shot fit: its recorded scene, camera and painting, pulled back again.
  std::optional<render::Scene> shot_scene;
  std::optional<ShotSource> shot_source;
  if (!o.shot.empty()) shot_source = ShotSource{o.scene, o.camera, o.shot, "--shot '" + o.shot + "'"};
  else if (setup.base && setup.base->guide.source.rfind("shot:", 0) == 0) shot_source = recorded_shot(o, *setup.base);
  if (shot_source) {
    shot_scene = shot_source->scene.empty() ? render::builtin_scene() : render::load_scene(shot_source->scene);
    (void)camera_of(*shot_scene, shot_source->camera);  // an unknown --camera before anything is traced
    shot_size(*shot_scene, setup.params);
  }
  const std::optional<Pattern>& base = setup.base;
  const PatternParams& params = setup.params;
  SoftenParams soften = setup.soften;  // a shot's plane gives it its width below
  // The guide at the rendering size, and the shapes (a continued pattern's own: embedded).
  const std::string guide_source = base && !o.guide_option->count() ? base->guide.source : o.guide;
  // The memory it needs, refused before any output exists or the optimiser allocates.
  auto check_memory = [&](int width, int height, const PatternParams& p, const std::vector<ElementalShape>& shapes) {
    const PatternMemoryEstimate e =
        estimate_pattern_memory(width, height, p, o.threads, shapes, base ? base->instances.size() : 0,
                                !o.region.empty(), int(soften.layers.size()),
                                !o.weight.empty() || (base && !base->weight.source.empty()) || shot_source);
    check_pattern_memory(e, width, height, p, o.threads, o.max_memory, available_memory_bytes(), "--max-memory GB");
    return e;
  };
  // Where the size is known before the guide is read (--size WxH, or the square built-in
  // guide) and so are the shapes (the built-in leaf, or a continued pattern's), at once.
  const bool builtin_shapes =
      base || std::all_of(o.shapes.begin(), o.shapes.end(), [](const std::string& s) { return s == kBuiltinLeaf; });
  if (builtin_shapes && (params.height > 0 || guide_source == kBuiltinGuide)) {
    check_memory(params.width, params.height > 0 ? params.height : params.width, params,
                 base ? base->shapes : std::vector<ElementalShape>{});
  }
  // The context first: the guide's resampling runs on its pool (the same bytes at any --threads).
  ExecutionContext context(o.threads, ProcessThreads::Limit);
  const auto assembling = std::chrono::steady_clock::now();
  std::optional<ShotInputs> shot;
  if (shot_scene) {
    shot = pull_back_shot(o, *shot_source, *shot_scene, params, context);
    // The mask lies on the shot's plane (framed on the camera unless the scene gives one): the
    // soft objective's blur, and the [soften] it records, are sized on that plane.
    use_recorded_plane(soften, shot->view, "--shot");
    if (!o.quiet) {
      std::fprintf(stderr, "pattern: --shot pulled back %zu sunlit samples onto %dx%d texels (%zu unseen: %g at weight %g), "
                   "the plane %s\n", shot->samples, params.width, params.height, shot->maps.unseen,
                   double(shot->maps.unseen_value), double(shot->maps.unseen_weight),
                   shot->scene_plane ? "the scene's" : "framed on the camera");
    }
  }
  PatternAssembly assembly =
      base && shot ? assemble_continuation(*base, shot->maps.guide, params, base->guide.source, o.continue_from, &context)
      : base       ? assemble_continuation(*base, params, guide_source, o.continue_from, &context)
      : shot       ? assemble_pattern(shot->maps.guide, o.shapes, params, "shot:" + o.shot, &context)
                   : assemble_pattern(o.guide, o.shapes, params, &context);
  const double assembly_s = seconds_since(assembling);
  const GuideInfo info = assembly.guide.info;
  if (base && shot) {  // the pull-back made again must be the one fitted (a mesh, --config's unseen_* ...)
    const bool guide_differs = !base->guide.hash.empty() && info.hash != base->guide.hash;
    if (guide_differs || (!base->shot.weight_hash.empty() && shot->record.weight_hash != base->shot.weight_hash)) {
      throw Error("--continue " + o.continue_from + ": the shot pulled back again gives another " +
                  (guide_differs ? "guide" : "weight map") +
                  " than the one fitted (its hash differs): a file the scene reads (a mesh), or [pattern] unseen_value / "
                  "unseen_weight, has changed; fit the shot again with --shot");
    }
  }
  if (base && !shot && !o.quiet && !base->guide.hash.empty() && info.hash != base->guide.hash) {
    std::fprintf(stderr, "warning: the guide %s is not the file %s was optimised against (its hash differs)\n",
                 guide_source.c_str(), o.continue_from.c_str());
  }
  // The region: a grey mask at the optimisation size.
  Image region;
  if (!o.region.empty()) region = read_region(o, assembly.params);
  // The weight: --weight, else a continued pattern's recorded one (read again, as its guide is).
  Image weight;
  GuideInfo weight_info;
  if (!o.weight.empty()) {
    weight = read_weight(o.weight, "--weight", assembly.params, weight_info);
  } else if (base && !base->weight.source.empty()) {
    if (base->weight.source == "array") {
      throw Error("--continue " + o.continue_from + ": its weight map was given in memory (weight.source \"array\", "
                  "Python's PatternOptimizer(weight=array)), not a file: give it again with --weight MAP");
    }
    weight = read_weight(base->weight.source, "--continue " + o.continue_from + ": its recorded weight",
                         assembly.params, weight_info);
    if (!o.quiet && !base->weight.hash.empty() && weight_info.hash != base->weight.hash) {
      std::fprintf(stderr, "warning: the weight map %s is not the file %s was optimised with (its hash differs)\n",
                   base->weight.source.c_str(), o.continue_from.c_str());
    }
  }
  const PatternMemoryEstimate memory =
      check_memory(assembly.params.width, assembly.params.height, assembly.params, assembly.shapes);
  prepare_outputs(o, guide_source, base.has_value(), soften, shot_source ? shot_source->painting : std::string());

  const auto constructing = std::chrono::steady_clock::now();
  // The soft objective optimises the soft mask of [soften] (and the scene's sun): the
  // pattern file records every instance's layer, so `chiaro soften` with the same --config
  // (and --scene) renders the mask that was optimised.
  SoftModel soft;
  if (assembly.params.objective == "soft") {
    try {
      soft = soft_model(soften, assembly.params.width, assembly.params.height);
    } catch (const Error& e) {
      throw Error("objective \"soft\" (" + (o.config.empty() ? std::string("default [soften]") : o.config) + "): " + e.what());
    }
  }
  PatternOptimizer opt(std::move(assembly.guide.image), std::move(assembly.shapes), assembly.params, context,
                       std::move(soft));
  if (base) continue_pattern(opt, *base, o.continue_from);
  if (shot) apply_shot_weight(opt, shot->maps.weight);
  if (!region.empty()) {
    try {
      opt.set_region(region);
    } catch (const Error& e) {
      throw Error("--region " + o.region + ": " + e.what());
    }
  }
  if (!weight.empty()) opt.set_weight(weight);  // checked by read_weight
  const double optimiser_s = seconds_since(constructing);
  const double setup_s = seconds_since(entered);
  install_interrupt_handlers();
  std::string log = "iteration,elapsed_s,z_reference,z_min,z_max,accepted,instances\n";
  Progress progress("pattern", params.max_iterations, o.quiet);
  const StopReason reason = opt.run(
      [&](const IterationStats& s) {
        if (!o.log.empty()) log += csv_row(s);
        if (!o.snapshots.empty() && s.iteration % o.every == 0) {
          char name[64];
          std::snprintf(name, sizeof name, "snapshot_%06d.png", s.iteration);
          write_image((std::filesystem::path(o.snapshots) / name).string(), opt.reference_mask());
        }
        char detail[96];
        std::snprintf(detail, sizeof detail, "z=%.4f instances=%zu", s.z_reference, s.instances);
        progress.update(s.iteration, detail);
      },
      interrupt_job());
  const double run_s = opt.elapsed_s();  // run()'s own clock (what follows may still make the full-size reference)
  char detail[128];
  std::snprintf(detail, sizeof detail, "(%d iterations, z=%.4f, %zu instances, stopped by %s)", opt.iterations(),
                opt.z(), opt.instances().size(), to_string(reason));
  progress.finish(detail);

  const auto writing = std::chrono::steady_clock::now();
  write_pattern_outputs(o, opt, info, weight_info, reason, soften, setup.has_soften, context, log,
                        shot ? shot->view : nlohmann::json(), shot ? shot->record : ShotRecord());
  if (!o.quiet) {
    // The process's own time beside run()'s: what --time-limit does not bound.
    std::fprintf(stderr,
                 "pattern: start-up %.2fs, set-up %.2fs (guide and shapes %.2fs, optimiser %.2fs), run %.2fs, "
                 "writing %.2fs; %.2fs in all; memory estimate %s\n",
                 startup_s, setup_s, assembly_s, optimiser_s, run_s, seconds_since(writing), process_seconds(),
                 memory_text(double(memory.total())).c_str());
  }
  if (reason == StopReason::Interrupted) {
    std::fprintf(stderr, "pattern: interrupted; the best pattern so far was written to %s\n", o.output.c_str());
    return kInterrupted;
  }
  return kOk;
}

}  // namespace

std::function<int()> register_pattern(CLI::App& app) {
  auto o = std::make_shared<PatternOptions>();
  CLI::App* cmd = app.add_subcommand("pattern", "Synthesize a light pattern (gobo) of shape instances from a guide sketch");
  cmd->footer(
      "Parameters: [pattern] in --config (see docs/parameters.md); flags override the file.\n"
      "Exit codes: 0 ok, 2 bad input, 3 I/O error, 130 interrupted (the best pattern so far is written).");
  const PatternParams d;
  o->guide_option =
      cmd->add_option("--guide", o->guide,
                      "Guide image (any format; HSV value is used, white = light), or builtin:ellipse "
                      "(with --continue: default the pattern's recorded guide)")
          ->type_name("IMAGE");
  o->shape_option = cmd->add_option("--shape", o->shapes,
                                    "Elemental shape mesh (FBX, OBJ, glTF, PLY...) or builtin:leaf; repeatable "
                                    "(not with --continue, which uses the pattern's embedded shapes)")
                        ->default_str(kBuiltinLeaf)
                        ->type_name("MESH");
  cmd->add_option("--config", o->config,
                  "TOML parameter file ([pattern] table; [soften] and [motion] of a project file are accepted)")
      ->type_name("FILE.toml");
  cmd->add_option("--continue", o->continue_from,
                  "Continue optimising a saved pattern: its instances (layers, colours, locks kept), iteration count, "
                  "shapes, size and parameters (--config and flags override them); --max-iterations is the total")
      ->type_name("PATTERN.json");
  cmd->add_option("--region", o->region,
                  "Optimise only inside this grey mask at the optimisation size (pixels > 0); everything outside "
                  "stays the same bytes")
      ->type_name("MASK");
  cmd->add_option("--weight", o->weight,
                  "Weigh z per pixel by this 1-channel data image at the optimisation size (raw values >= 0, not all 0: "
                  "z = sum W|V - V'| / sum W; 0 = free); recorded in the pattern file, reused by --continue")
      ->type_name("MAP");
  add_scene_setup_option(cmd, o->scene);
  cmd->add_option("--shot", o->shot,
                  "Fit a painting of the camera's view (white = sun, black = shade; any size of the camera's aspect): "
                  "pulled back through --camera of --scene onto the mask plane, fitted with its weight map "
                  "(docs/shot.md; not with --guide or --continue: --continue of a shot fit pulls its recorded painting back again)")
      ->type_name("PAINTING");
  o->camera_option = cmd->add_option("--camera", o->camera, "With --shot: the camera (default: render.camera, else the first)")
                         ->type_name("NAME");
  o->seed = cmd->add_option("--seed", o->flags.seed, "Random seed, 0 to 2^64-1 (pattern.seed)")->check(seed_check())->default_val(d.seed);
  cmd->add_option("--size", o->size, "Rendering size (pattern.width, pattern.height; default: width 512, height from the guide's aspect)")
      ->type_name("WxH");
  o->candidates = cmd->add_option("--candidates", o->flags.candidates, "Candidates per iteration, K (pattern.candidates)")->default_val(d.candidates);
  o->time_limit = cmd->add_option("--time-limit", o->flags.time_limit, "Stop after S seconds; 0 = off (pattern.time_limit; timing dependent!)")
                      ->default_val(d.time_limit);
  o->max_iterations = cmd->add_option("--max-iterations", o->flags.max_iterations, "Stop after N iterations in all; 0 = off (pattern.max_iterations)")
                          ->default_val(d.max_iterations);
  o->target_z = cmd->add_option("--target-z", o->flags.target_z, "Stop when z < Z; 0 = off (pattern.target_z)")->default_val(d.target_z);
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores (the result does not depend on it)");
  add_max_memory_option(cmd, o->max_memory,
                        "Refuse an optimisation whose estimated peak memory is above GB (units of 2^30 bytes); "
                        "default: the machine's available memory",
                        std::nullopt);
  o->objective = cmd->add_option("--objective", o->flags.objective,
                                 "What z measures (pattern.objective): sharp (the pattern) or soft (the soft mask of [soften] "
                                 "in --config, layers optimised too)")
                     ->check(CLI::IsMember({"sharp", "soft"}))
                     ->default_val(d.objective);
  cmd->add_option("--log", o->log, "Write one CSV row per iteration (iteration, elapsed_s, z_reference, z_min, z_max, accepted, instances)")
      ->type_name("LOG.csv");
  cmd->add_option("--snapshots", o->snapshots, "Write the reference pattern as PNG into this folder every --every iterations")
      ->type_name("DIR");
  cmd->add_option("--every", o->every, "Snapshot interval, iterations (at least 1)")
      ->check(int_range(1, 1000000000))
      ->default_val(10);
  cmd->add_option("-o,--output", o->output, "Pattern file to write (JSON)")->type_name("PATTERN.json");
  cmd->add_option("--mask", o->mask, "Also write the pattern's mask image (.png 8/16-bit, .exr float)")
      ->type_name("MASK");
  cmd->add_option("--soft-mask", o->soft_mask, "Also write the soft mask ([soften] of --config; see chiaro soften)")
      ->type_name("MASK");
  cmd->add_option("--layers-out", o->layers_out, "With --soft-mask: each layer's sharp and soft image into this folder")
      ->type_name("DIR");
  add_mask_depth_option(cmd, o->mask_depth, "PNG bit depth of --mask and --soft-mask");
  cmd->add_option("--from", o->from, "Re-render a saved pattern (with --mask, optional --size) instead of optimising")
      ->type_name("PATTERN.json");
  cmd->add_flag("--no-timing", o->no_timing, "Leave the elapsed time out of the pattern file (byte-identical reruns)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress output, no warnings");
  return [cmd, o]() -> int {
    if (!cmd->parsed()) return -1;
    // -q: the library's warnings too (an old file's `cell` in pixels, converted), as this
    // command's own warnings; errors still go out.
    struct Sink {
      bool installed;
      WarningSink previous;
      explicit Sink(bool quiet) : installed(quiet) {
        if (installed) previous = set_warning_sink([](const std::string&) {});
      }
      ~Sink() {
        if (installed) set_warning_sink(std::move(previous));
      }
    } sink(o->quiet);
    return o->from.empty() ? optimize(*o) : rerender(*o);
  };
}

}  // namespace chiaro::cli
