// chiaro composite — several exposures of one scene blended into one image under a
// painted mask (docs/algorithms.md §6): multi-band (Laplacian pyramid) or feathered alpha blending,
// in linear light.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "chiaro/composite/composite.h"
#include "chiaro/composite/linear_image.h"
#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "cli_common.h"
#include "commands.h"
#include "progress.h"

namespace chiaro::cli {

namespace {

struct CompositeOptions {
  std::vector<std::string> exposures, weights;
  std::string mask, mask_colours, blend = "pyramid", output;
  double mask_tolerance = 0.1, feather = 0.0, transition = 16.0;
  int levels = 0, depth = 8, threads = 0;
  bool normalize_exposure = false, quiet = false, mask_colours_given = false;
};

void require_output_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".exr" && ext != ".tif" && ext != ".tiff" && ext != ".jpg" && ext != ".jpeg") {
    throw Error("-o '" + path + "': use a .png, .exr, .tif or .jpg file");
  }
}

/// The library's messages name CompositeParams' keys (composite.h: "mask_tolerance 3 is out
/// of range", "give either mask or weights"); the CLI's name its flags.
Error with_flags(const Error& e) {
  static const std::pair<const char*, const char*> kStarts[] = {
      {"weights: ", "--weights: "},
      {"mask_colors: ", "--mask-colors: "},
      {"mask_tolerance ", "--mask-tolerance "},
      {"feather ", "--feather "},
      {"levels ", "--levels "},
      {"transition ", "--transition "},
      {"normalize_exposure", "--normalize-exposure"},
  };
  static const std::pair<const char*, const char*> kPhrases[] = {
      {"at least two exposures are needed", "at least two --exposure images are needed"},
      {"at most 255 exposures (", "at most 255 --exposure images ("},
      {"give a mask (index mask) or weights (", "give a --mask (index mask) or --weights ("},
      {"give either mask or weights, not both", "give either --mask or --weights, not both"},
      {" px, farther than transition ", " px, farther than --transition "},
      {" px: give a larger transition (", " px: give a larger --transition ("},
      {": give mask_colors", ": give --mask-colors"},
  };
  std::string m = e.what();
  for (const auto& [key, flag] : kStarts) {
    if (m.rfind(key, 0) == 0) {
      m = flag + m.substr(std::string_view(key).size());
      break;
    }
  }
  for (const auto& [key, flag] : kPhrases) {
    const std::size_t at = m.find(key);
    if (at != std::string::npos) m.replace(at, std::string_view(key).size(), flag);
  }
  return Error(m, e.kind());
}

int composite(const CompositeOptions& o) {
  if (o.output.empty()) throw Error("-o OUT is required");
  CompositeParams p;
  p.exposures = o.exposures;
  p.mask = o.mask;
  p.weights = o.weights;
  if (o.mask_colours_given) {
    if (o.mask.empty()) throw Error("--mask-colors needs --mask (an index mask)");
    p.mask_colours = parse_mask_colours(o.mask_colours, "--mask-colors");
  }
  p.mask_tolerance = o.mask_tolerance;
  p.blend = parse_blend_mode(o.blend, "--blend");
  p.feather = o.feather;
  p.levels = o.levels;
  p.transition = o.transition;
  p.normalize_exposure = o.normalize_exposure;
  try {
    p.validate();
  } catch (const Error& e) {
    throw with_flags(e);
  }
  require_output_extension(o.output);
  std::vector<NamedPath> inputs{{"--mask", o.mask}};
  for (const std::string& e : o.exposures) inputs.push_back({"--exposure", e});
  for (const std::string& w : o.weights) inputs.push_back({"--weights", w});
  require_distinct_files(inputs, {{"-o", o.output}});
  require_writable(o.output);

  const auto start = std::chrono::steady_clock::now();
  ExecutionContext context(o.threads, ProcessThreads::Limit);
  ThreadPool& pool = context.pool();
  {
    // A live bar on a terminal only: a plain progress line before a late error (a file
    // whose pixels turn out to be truncated) would break the one-line error contract.
    Progress progress("composite", long(p.exposures.size()), o.quiet || ::isatty(2) != 1);
    const long n = long(p.exposures.size());
    Job job;  // composite does not take Ctrl-C (no partial result to keep): no token
    job.progress = [&](double f, std::string_view) {
      progress.update(std::min(n, long(std::floor(f * double(n + 1) + 1e-9))), "exposures");
    };
    Image out;
    try {
      out = composite_files(p, context, job);
    } catch (const Error& e) {
      throw with_flags(e);
    }
    write_linear_image(o.output, std::move(out), o.depth == 16 ? PixelDepth::UInt16 : PixelDepth::UInt8, pool);
  }
  if (!o.quiet) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "composite: done in %.2fs: %zu exposures, %s -> %s\n", s, p.exposures.size(), o.blend.c_str(),
                 o.output.c_str());
  }
  return kOk;
}

}  // namespace

std::function<int()> register_composite(CLI::App& app) {
  auto o = std::make_shared<CompositeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "composite", "Blend exposures of one scene into one image under a painted mask (multi-band or alpha)");
  cmd->footer(
      "Mask: --mask MASK, an index mask with one colour per exposure (nearest colour wins; a pixel\n"
      "farther than --mask-tolerance from every colour and every blend of two is an error), or\n"
      "--weights W1 W2 ..., one grey weight mask per exposure (normalised per pixel). Masks at\n"
      "another size are resampled. Blending is in linear light: 8/16-bit inputs are decoded from\n"
      "sRGB and the output re-encoded; EXR is linear. See docs/composite.md.\n"
      "Exit codes: 0 ok, 2 bad input, 3 I/O error.");
  cmd->add_option("--exposure", o->exposures, "An exposure (repeat, in mask-colour order); all of one size")
      ->type_name("IMG");
  cmd->add_option("--mask", o->mask, "Index mask: one colour per exposure")->type_name("MASK");
  cmd->add_option("--mask-colors", o->mask_colours,
                  "The index mask's colours, one per exposure in order (default #ff0000,#00ff00,#0000ff,"
                  "#ffff00,#ff00ff,#00ffff,#ffffff,#000000, the first N)")
      ->type_name("'#rrggbb,...'");
  cmd->add_option("--mask-tolerance", o->mask_tolerance, "RGB distance (channels in [0,1]) accepted around each mask colour")
      ->default_val(0.1);
  cmd->add_option("--weights", o->weights, "Grey weight masks, one per exposure in order")->type_name("W1 W2 ...");
  cmd->add_option("--blend", o->blend, "pyramid (multi-band, Burt-Adelson) or alpha (plain weighted sum)")
      ->type_name("pyramid|alpha")
      ->default_val("pyramid");
  cmd->add_option("--feather", o->feather,
                  "Sigma in output pixels of a Gaussian blur of the weights before blending (0 = none)")
      ->type_name("PX")
      ->default_val(0.0);
  cmd->add_option("--levels", o->levels, "Pyramid reductions; 0 = auto (down to about 12 px)")->default_val(0);
  cmd->add_option("--transition", o->transition,
                  "Index mask: exposures blend within PX output pixels of a mask edge, farther each pixel is its "
                  "exposure's exactly (caps --levels); 0 = unbounded")
      ->type_name("PX")
      ->default_val(16.0);
  cmd->add_flag("--normalize-exposure", o->normalize_exposure,
                "Scale each exposure by the first one's EXIF ExposureTime over its own");
  cmd->add_option("-o,--output", o->output, "Output: .exr (linear float) or .png/.tif/.jpg (sRGB)")->type_name("OUT");
  cmd->add_option("--depth", o->depth, "PNG/TIFF bit depth")->check(CLI::IsMember({8, 16}))->default_val(8);
  add_threads_option(cmd, o->threads, "Threads, 0 to 256; 0 = all cores (the result does not depend on it)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress or summary");
  return command_action(cmd, [cmd, o] {
    o->mask_colours_given = given(cmd, "--mask-colors");
    return composite(*o);
  });
}

}  // namespace chiaro::cli
