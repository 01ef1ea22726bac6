// chiaro pattern — the optimizer's parameters (docs/algorithms.md §1), read from [pattern].
//
// Each key's name, range, unit and doc line are declared once, in the table of
// src/pattern/src/params.cpp (pattern_parameter_table); its default is the initialiser
// below. The table makes the readers, the writer and docs/parameters.md's table.
// Defaults were chosen by measurement on the built-in guide (bench/RESULTS.md); the
// seed's own behaviour stays reachable (e.g. perturb_fraction = 1, lambda_create = 0.3).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "chiaro/core/json_reader.h"
#include "chiaro/core/parameters.h"
#include "chiaro/core/toml_fwd.h"

namespace chiaro {

struct ParamOverrides;  // chiaro/core/overrides.h

struct PatternParams {
  // Rendering size of the optimisation, pixels. height 0: from the guide's aspect ratio.
  int width = 512;          ///< [1, kMaxSize]
  int height = 0;           ///< [0, kMaxSize]
  std::uint64_t seed = 1;   ///< chiaro::Rng (SplitMix64) seed; same seed, same pattern

  // Evaluation cells and thresholds (-1 < delete <= reduce <= 0 <= increase <= create < 1).
  /// Side of every evaluation cell, a fraction of the plane width (0, 1]: 1/64 = 8 px at 512.
  /// The optimiser's cells are max(2, round(cell_size * width)) px (cell_pixels). The former
  /// key `cell` (pixels) is still read and converted: cell_size = cell / width, with a warning.
  double cell_size = 1.0 / 64.0;
  double lambda_create = 0.2;      ///< lattice cell g above this may create an instance
  double lambda_increase = 0.05;   ///< instance cell g above this grows the instance
  double lambda_reduce = -0.1;     ///< instance cell g below this shrinks the instance
  double lambda_delete = -0.3;     ///< instance cell g below this may delete the instance

  int candidates = 12;             ///< K candidates per iteration [1, 1024]

  // Shape instances.
  double shape_size = 0.04;        ///< longest side of a shape at scale 1, fraction of the plane width (0, 1]
  double scale_min = 0.5;          ///< scale range of instances (0, 100]
  double scale_max = 2.0;
  double scale_step = 0.1;         ///< grow/shrink: scale changes by U(0, scale_step) [0, 10]
  double adjust_fraction = 0.05;   ///< share of the instances the grow/shrink rules flag that a candidate adjusts [0, 1] (seed: 1)
  double tilt_max = 30.0;          ///< |rotation about x|, |about y| <= tilt_max, degrees [0, 90]
  std::string orient = "auto";     ///< "auto": each shape's flattest axis faces the light; "none": as in the file
  bool wrap = false;               ///< the plane wraps around at its edges (for a tileable mask, soften tile = true)

  // Perturbation of instances in every new candidate.
  double perturb_fraction = 0.01;  ///< share of instances perturbed per candidate [0, 1] (seed: 1)
  double perturb_translate = 0.002;///< s.d. of the centre's move, fraction of the plane width [0, 1]
  double perturb_rotate = 5.0;     ///< s.d. of the in-plane rotation change, degrees [0, 180]
  double perturb_tilt = 2.0;       ///< s.d. of the tilt change, degrees [0, 90]

  // Initial pattern and stop criteria (the artist's Ctrl-C is the fourth).
  int initial_instances = 0;       ///< random instances in the initial pattern [0, 1000000]
  double target_z = 0.0;           ///< stop when z < target_z; 0 = off [0, 1]
  double time_limit = 0.0;         ///< stop after this many seconds; 0 = off [0, 1e6]. Makes the result timing dependent.
  int max_iterations = 1000;       ///< stop after this many iterations; 0 = off [0, 1e9]

  /// What z measures: "sharp" (the seed's) the guide against the sharp pattern; "soft" the
  /// guide against the soft mask of [soften] (the optimiser needs a SoftModel, optimizer.h).
  /// Written to a pattern file's "parameters" only when not "sharp" (older files stay valid).
  std::string objective = "sharp";

  /// The new reference merges the improving parts of all K candidates (a part: changes whose
  /// tiles overlap; parts with disjoint tiles change z independently; optimizer.h), not only
  /// the best candidate (false: the seed's rule). Both objectives. Written to a pattern
  /// file's "parameters" only when false.
  bool merge = true;

  /// The shot (`chiaro pattern --shot`, docs/shot.md "Unseen texels"): mask texels no camera
  /// sample reads (n = 0) get the guide value unseen_value (-1: the n-weighted mean of Ḡ;
  /// else [0, 1]) at the weight unseen_weight x the mean n of the seen texels [0, 1e6] (0:
  /// they stay free). Used only by a shot fit (render/shot.h shot_fit_maps); written to a
  /// pattern file's "parameters" only when not at their defaults.
  double unseen_value = -1.0;
  double unseen_weight = 0.02;

  /// Coarse to fine (docs/algorithms.md §1.9): above this size on the longer side, run()
  /// first fits at it, then refines at the full size; 0 = off, px [0, kMaxSize].
  int working_size = 1024;

  static constexpr int kMaxSize = 8192;

  /// The side of the evaluation cells in pixels at the plane width `w`: max(2, round(cell_size * w)).
  int cell_pixels(int w) const;

  /// Throws chiaro::Error naming the offending key (thresholds: the whole inequality).
  void validate() const;
};

/// The table of [pattern]'s keys (the one declaration of each: name, range, unit, doc).
const ParamTable<PatternParams>& pattern_parameter_table();
/// Its description, as hosts show it.
std::span<const ParamSpec> pattern_parameters();

/// Reads [pattern] from a parsed TOML file into `params` (keys absent keep their value).
/// Unknown keys and out-of-range values throw chiaro::Error naming "file: pattern.key".
/// The former key `cell` (pixels, [2, 512]) is read and converted to cell_size = cell / width
/// (the width as read so far: the section's, else the value `params` held), clamped to 1,
/// with a warning (chiaro::warn) that says so; `cell` and `cell_size` together are refused.
void read_pattern_params(const toml::table& root, const std::string& file, PatternParams& params);

/// Reads the "parameters" object of a pattern file into `params` (keys absent keep their
/// value): every key's type and range as in [pattern], then validate(); unknown keys throw.
/// Messages name the file and the JSON path ("p.json: parameters.cell = 1 is out of range ...").
/// `file_version`: the pattern file's version. 1 to 3 hold `cell` (pixels, converted to
/// cell_size with the object's width, with a warning) and refuse cell_size; 4 and later hold
/// cell_size and refuse cell; 0 (not a file: a host's object) takes either (cell with a warning).
void read_pattern_params(const JsonValue& value, PatternParams& params, int file_version = 0);

/// What an optimisation's parameters are set up from (pattern_setup); every input is optional.
struct PatternSetupInputs {
  /// The parameters a pattern recorded (PATTERN.json "parameters", read and checked by
  /// load_pattern: the pattern a run continues); null = the defaults.
  const PatternParams* recorded = nullptr;
  /// The parsed parameter file (its sections checked by the caller) and its path, for messages.
  const toml::table* config = nullptr;
  std::string config_file;
  /// [pattern] keys given by the caller over the file (Python's keyword arguments, the CLI's
  /// flags; its `source` names them in messages); null = none. Read by the file's own reader.
  const ParamOverrides* overrides = nullptr;
};

/// The parameters of an optimisation, the one set-up `pattern`, the Python module and the
/// studio share: the recorded parameters (else the defaults), then [pattern] of the config,
/// then the overrides, the config and the overrides read by the TOML reader of [pattern]
/// (read_pattern_params: names, ranges, the thresholds' order and the messages are the
/// file's). Throws chiaro::Error naming the source and key
/// ("PatternOptimizer: pattern.cell_size = 0 is out of range (0, 1]"). The result is valid.
PatternParams pattern_setup(const PatternSetupInputs& inputs);

void to_json(nlohmann::json& j, const PatternParams& p);
/// read_pattern_params on a document of its own (messages name it "pattern parameters").
void from_json(const nlohmann::json& j, PatternParams& p);

}  // namespace chiaro
