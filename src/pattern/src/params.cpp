#include "chiaro/pattern/params.h"

#include <algorithm>
#include <cmath>

#include "chiaro/core/config.h"
#include "chiaro/core/parameters_read.h"
#include "chiaro/core/error.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/core/overrides.h"

namespace chiaro {

namespace {

using T = ParamTable<PatternParams>;
using R = ParamRange;

// Every key of [pattern], declared once (docs/algorithms.md §1 explains the quantities).
const T& table() {
  static const T t(
      "pattern",
      {
          T::integer("width", &PatternParams::width, R::closed(1, PatternParams::kMaxSize), "px",
                     "rendering width of the optimisation"),
          T::integer("height", &PatternParams::height, R::closed(0, PatternParams::kMaxSize), "px",
                     "rendering height; 0 = from the guide's aspect ratio (the built-in guide is square)"),
          T::seed("seed", &PatternParams::seed,
                  "random seed (chiaro::Rng, SplitMix64): the same seed gives the same pattern, byte "
                  "for byte, on any number of threads"),
          T::real("cell_size", &PatternParams::cell_size, R::above(0, 1), "plane widths",
                  "side of every evaluation cell and instance cell: 1/64 = 8 px at 512 px (the seed used 16 px at "
                  "512: 1/32); the cells are max(2, round(cell_size × width)) px. The former key `cell` (px) is read "
                  "as cell_size = cell / width, with a warning"),
          T::real("lambda_create", &PatternParams::lambda_create, R::below(0, 1), "",
                  "λ_cre: a lattice cell with g > λ_cre creates an instance at a random point of it with probability "
                  "(g − λ_cre)/(1 − λ_cre)"),
          T::real("lambda_increase", &PatternParams::lambda_increase, R::below(0, 1), "",
                  "λ_inc: an instance cell with g > λ_inc grows its instance by U(0, scale_step)"),
          T::real("lambda_reduce", &PatternParams::lambda_reduce, R::above(-1, 0), "",
                  "λ_rec: an instance cell with g < λ_rec shrinks its instance by U(0, scale_step)"),
          T::real("lambda_delete", &PatternParams::lambda_delete, R::above(-1, 0), "",
                  "λ_del: an instance cell with g < λ_del deletes its instance with probability "
                  "(g − λ_del)/(−1 − λ_del)"),
          T::integer("candidates", &PatternParams::candidates, R::closed(1, 1024), "",
                     "K, candidates made from the reference per iteration"),
          T::real("shape_size", &PatternParams::shape_size, R::closed(1e-4, 1), "plane widths",
                  "the longest side of a shape at scale 1"),
          T::real("scale_min", &PatternParams::scale_min, R::closed(1e-3, 100), "",
                  "smallest instance scale (≤ scale_max)"),
          T::real("scale_max", &PatternParams::scale_max, R::closed(1e-3, 100), "", "largest instance scale"),
          T::real("scale_step", &PatternParams::scale_step, R::closed(0, 10), "",
                  "largest change of scale by one grow or shrink"),
          T::real("adjust_fraction", &PatternParams::adjust_fraction, R::closed(0, 1), "",
                  "share of the instances flagged by the grow/shrink rules that one candidate adjusts (the seed: 1)"),
          T::real("tilt_max", &PatternParams::tilt_max, R::closed(0, 90), "degrees",
                  "rotations about the plane's x and y axes stay within ±tilt_max"),
          T::choice("orient", &PatternParams::orient, {"auto", "none"},
                    "`auto`: each mesh's flattest principal axis faces the light, its longest points up; `none`: "
                    "the file's axes (the light looks along −z)"),
          T::boolean("wrap", &PatternParams::wrap,
                     "the plane wraps around at its edges, so the pattern tiles (use with `[soften] tile = true`)"),
          T::real("perturb_fraction", &PatternParams::perturb_fraction, R::closed(0, 1), "",
                  "share of instances perturbed in each candidate (the seed: 1)"),
          T::real("perturb_translate", &PatternParams::perturb_translate, R::closed(0, 1), "plane widths",
                  "standard deviation of a perturbation's move"),
          T::real("perturb_rotate", &PatternParams::perturb_rotate, R::closed(0, 180), "degrees",
                  "standard deviation of the in-plane rotation change"),
          T::real("perturb_tilt", &PatternParams::perturb_tilt, R::closed(0, 90), "degrees",
                  "standard deviation of the tilt change (then clamped to tilt_max)"),
          T::integer("initial_instances", &PatternParams::initial_instances, R::closed(0, 1000000), "",
                     "instances placed at random in the initial pattern (0: start empty)"),
          T::real("target_z", &PatternParams::target_z, R::closed(0, 1), "",
                  "stop when z < target_z; 0 = off"),
          T::real("time_limit", &PatternParams::time_limit, R::closed(0, 1e6), "s",
                  "stop after this long; 0 = off; the result then depends on the machine's speed"),
          T::integer("max_iterations", &PatternParams::max_iterations, R::closed(0, 1000000000), "",
                     "stop after this many iterations in all; 0 = off"),
          T::integer("working_size", &PatternParams::working_size, R::closed(0, PatternParams::kMaxSize), "px",
                     "coarse to fine: above this size (the longer side) the optimiser first optimises at it (the "
                     "guide resampled, the same aspect; 90 % of max_iterations, 80 % of time_limit), then refines "
                     "at the full size, whether the CLI, Python or the studio drives it; 0 = off. The sharp "
                     "objective only (the soft one runs at the full size)"),
          T::omit_default(T::choice("objective", &PatternParams::objective, {"sharp", "soft"},
                                    "what z measures: the guide against the sharp pattern or "
                                    "against the soft mask of [soften]")),
          T::omit_default(T::boolean("merge", &PatternParams::merge,
                                     "each iteration's new reference takes the improving parts of all K "
                                     "candidates (false: the best candidate alone, the seed's rule)")),
          T::omit_default(T::real("unseen_value", &PatternParams::unseen_value, R::closed(-1, 1), "",
                                  "a shot fit (pattern --shot): the guide value of mask texels no camera pixel "
                                  "sees; -1 = the camera-weighted mean of the pulled-back guide (docs/shot.md)")),
          T::omit_default(T::real("unseen_weight", &PatternParams::unseen_weight, R::closed(0, 1e6), "",
                                  "a shot fit: their weight, times the mean weight of the seen texels (0: they "
                                  "stay free)")),
      });
  return t;
}

/// The former key `cell` (pixels) as cell_size: cell / width, at most 1; says so (`where`
/// names the key).
void convert_cell(int cell, const std::string& where, PatternParams& params) {
  const double w = double(std::max(params.width, 1));
  params.cell_size = std::min(1.0, double(cell) / w);
  warn(where + " = " + std::to_string(cell) + " (pixels) is the former key: read as cell_size = " +
       to_text(params.cell_size) + " (" + std::to_string(cell) + " / width " + std::to_string(params.width) +
       "), a fraction of the plane width; write cell_size instead");
}

}  // namespace

int PatternParams::cell_pixels(int w) const { return std::max(2, int(std::lround(cell_size * double(w)))); }

const ParamTable<PatternParams>& pattern_parameter_table() { return table(); }
std::span<const ParamSpec> pattern_parameters() { return table().specs(); }

void PatternParams::validate() const {
  table().validate(*this);
  if (!(-1.0 < lambda_delete && lambda_delete <= lambda_reduce && lambda_reduce <= 0.0 && 0.0 <= lambda_increase &&
        lambda_increase <= lambda_create && lambda_create < 1.0)) {
    throw Error("pattern thresholds must satisfy -1 < lambda_delete <= lambda_reduce <= 0 <= lambda_increase <= "
                "lambda_create < 1; got lambda_delete = " + to_text(lambda_delete) + ", lambda_reduce = " +
                to_text(lambda_reduce) + ", lambda_increase = " + to_text(lambda_increase) +
                ", lambda_create = " + to_text(lambda_create));
  }
  if (unseen_value != -1.0 && !(unseen_value >= 0.0)) {
    throw Error("pattern.unseen_value = " + to_text(unseen_value) +
                " must be -1 (the weighted mean of the guide) or in [0, 1]");
  }
  if (scale_min > scale_max) {
    throw Error("pattern.scale_min = " + to_text(scale_min) + " must not exceed pattern.scale_max = " + to_text(scale_max));
  }
}

void read_pattern_params(const toml::table& root, const std::string& file, PatternParams& params) {
  ConfigSection section(root["pattern"].as_table(), "pattern", file);
  table().read(section, params);
  int cell = 0;
  if (section.read("cell", cell, 2, 512)) {
    if (const toml::table* t = root["pattern"].as_table(); t && t->contains("cell_size")) {
      throw Error(section.where("cell") + " and pattern.cell_size exclude each other (cell, in pixels, is the former key)");
    }
    convert_cell(cell, section.where("cell"), params);
  }
  section.finish();
  try {
    params.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
}

void to_json(nlohmann::json& j, const PatternParams& p) {
  j = nlohmann::json::object();
  table().write(j, p);
}

void read_pattern_params(const JsonValue& value, PatternParams& params, int file_version) {
  JsonObject object = value.object();
  const bool old_file = file_version > 0 && file_version < 4;
  if (old_file && value.raw().contains("cell_size")) {
    value.fail("cell_size is not a key of version " + std::to_string(file_version) +
               " files (they hold cell, in pixels)");
  }
  if (file_version >= 4 && value.raw().contains("cell")) {
    value.fail("cell is not a key of version " + std::to_string(file_version) + " files (cell_size is)");
  }
  if (file_version == 0 && value.raw().contains("cell") && value.raw().contains("cell_size")) {
    value.fail("cell and cell_size exclude each other (cell, in pixels, is the former key)");
  }
  table().read(object, params);
  if (file_version < 4) {
    int cell = 0;
    if (object.read("cell", cell, 2, 512)) {
      const std::string where = value.where() + (value.path().empty() ? ": " : ".") + "cell";
      convert_cell(cell, where, params);
    }
  }
  object.finish();
  try {
    params.validate();
  } catch (const Error& e) {
    value.fail(e.what());
  }
}

PatternParams pattern_setup(const PatternSetupInputs& in) {
  PatternParams params = in.recorded ? *in.recorded : PatternParams{};
  if (in.config) read_pattern_params(*in.config, in.config_file, params);
  if (in.overrides && !in.overrides->empty()) {
    // The keys as a file of their own, read by the file's reader: the same checks and messages.
    WideValues wide;
    const toml::table doc = overrides_document(*in.overrides, "pattern", wide);
    read_pattern_params(doc, in.overrides->source, params);
    assign_wide(table(), wide, in.overrides->source, params);
  }
  return params;
}

void from_json(const nlohmann::json& j, PatternParams& p) { read_pattern_params(JsonValue(j, "pattern parameters"), p); }

}  // namespace chiaro
