// chiaro soften — parameters of the soft sun shadow (docs/algorithms.md §2), read from [soften].
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/core/colour.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/core/parameters.h"
#include "chiaro/core/sun.h"
#include "chiaro/core/toml_fwd.h"

namespace chiaro {

/// One layer of foliage: its distance above the receiver and its share of the instances.
struct SoftenLayer {
  double distance = 1.0;  ///< world units from the layer to the receiver [0, 1e6]
  double share = 1.0;     ///< relative share of the instances (normalised over layers) (0, 1e6]
};

/// The defaults describe the same sun and mask plane as the scene's (render::Sun): the
/// real sun, 0.53 degrees wide, and a canopy 8 m across in two layers of foliage, 6 m and
/// 16 m above the ground (the seed's "two or three layers"), so that a plain
/// `chiaro soften PATTERN.json` at 512 px blurs by disks of about 3.6 and 9.5 px.
struct SoftenParams {
  double plane_width = 8.0;    ///< the mask plane's width in world units (0, 1e6]
  double sun_diameter = kSunAngularDiameter;  ///< the sun's angular diameter, degrees (0, kSunAngularDiameterMax]
  std::vector<SoftenLayer> layers{SoftenLayer{6.0, 0.5}, SoftenLayer{16.0, 0.5}};  ///< 1 to 4 layers
  /// What the blur sees beyond the mask's frame (not in tile mode): "mirror" the sharp
  /// layer reflected across the edges (the canopy goes on past the frame: no bright
  /// rim), or "open" sky (a finite canopy: light comes in from outside).
  std::string edge = "mirror";
  std::string assign = "random";  ///< "random": by share; "size": larger instances in the nearer layers
  std::string filter;          ///< filter image path ("" = the anti-aliased disk); relative to the config file
  bool tile = false;           ///< circular convolution: a seamlessly tileable mask
  std::vector<Rgb> palette;    ///< colour mode when not empty: each instance takes one at random
  Rgb background{1.0f, 1.0f, 1.0f};  ///< colour where no instance is (colour mode; black for a projector)

  static constexpr int kMaxLayers = 4;
  bool colour() const { return !palette.empty(); }
  /// Throws chiaro::Error naming the key.
  void validate() const;
};

/// The table of [soften]'s scalar keys (the one declaration of each: name, range, unit,
/// doc; the defaults are SoftenParams' initialisers) and its description, as hosts show it.
const ParamTable<SoftenParams>& soften_parameter_table();
std::span<const ParamSpec> soften_parameters();

/// Reads [soften] (and its [[soften.layer]] array) into `params`. Unknown keys, bad
/// values and unparsable colours throw chiaro::Error naming "file: soften.key".
void read_soften_params(const toml::table& root, const std::string& file, SoftenParams& params);

/// The settings of the soft objective's model as a pattern file records them (PATTERN.json
/// "soften", pattern_file.h): plane_width, sun_diameter, assign, edge, tile, filter (only
/// when set: the path as it was resolved, relative to the working directory or absolute) and
/// "layer": [{"distance", "share"}...]. Grey mode only (the soft objective's): a palette
/// throws chiaro::Error. Numbers round-trip exactly.
nlohmann::json soften_params_json(const SoftenParams& params);

/// Reads a recorded "soften" object (as soften_params_json writes it) into `params`: keys
/// absent keep their value ("layer", when given, replaces the layers); unknown keys, bad
/// types and values out of [soften]'s ranges throw chiaro::Error naming the file and the
/// JSON path ("p.json: soften.layer[1].distance = ...").
void read_soften_params(const JsonValue& value, SoftenParams& params);

/// The first setting in which the soft models of `a` and `b` differ ("soften.layer[1].distance
/// = 10 / 16"; plane_width, sun_diameter, edge, tile, filter, the layers' distances and
/// shares, colour mode), or "" when they make the same soft mask of an assigned pattern.
/// ("assign" is not compared: it only decides the layers of unassigned instances.)
std::string soften_difference(const SoftenParams& a, const SoftenParams& b);

/// The physical set-up a mask is softened for, as a scene file's [sun] gives it. The scene
/// is the one source of truth of both values: `soften`, `animate` and `pattern` take them
/// from `--scene`, and [soften]'s sun_diameter and plane_width only where no scene is
/// given (docs/parameters.md, "One source of truth").
struct SunSetup {
  double sun_diameter = kSunAngularDiameter;  ///< [sun] angular_diameter, degrees (render::Sun's default)
  double plane_width = 8.0;    ///< [sun] plane_width, world units (render::Sun's default)
  std::string file;            ///< the scene file, for messages
};

/// Reads [sun] angular_diameter and plane_width of a scene file, with the scene reader's
/// types and ranges (angular_diameter in [0, kSunAngularDiameterMax], plane_width in (0, 1e6]); absent keys
/// keep the scene's defaults. Only these two keys are read: the rest of the scene (meshes,
/// the mask, which may be the very output being made) is render::load_scene's. Throws
/// chiaro::Error naming the file, line and key.
SunSetup read_scene_sun_setup(const std::string& scene_file);

/// Makes `scene` the source of params.sun_diameter and params.plane_width: both are set
/// from it. When `config` (the parsed parameter file `config_file`; null = none) gives
/// soften.sun_diameter or soften.plane_width too, the value must agree with the scene's at
/// the renderer's precision (equal as floats), else chiaro::Error names both files and
/// keys. A scene sun of angular diameter 0 (hard shadows) cannot soften a mask: an error.
void use_scene_sun_setup(SoftenParams& params, const SunSetup& scene, const toml::table* config = nullptr,
                         const std::string& config_file = {});

/// What a stage's soft model is set up from (soften_setup); every input is optional.
struct SoftenSetupInputs {
  /// A pattern's recorded "soften" object (PATTERN.json, soften_params_json); null pointer
  /// or JSON null = none. `recorded_file` names the pattern in messages.
  const nlohmann::json* recorded = nullptr;
  std::string recorded_file;
  /// The parsed parameter file (parse_config_file; its sections checked by the caller) and
  /// its path, for messages and a relative soften.filter.
  const toml::table* config = nullptr;
  std::string config_file;
  /// Keys given by the caller over the file, as a root table with a [soften] table (the
  /// Python keyword arguments, the CLI's --filter); `overrides_source` names them in messages.
  const toml::table* overrides = nullptr;
  std::string overrides_source;
  /// A scene file ("" = none): the source of sun_diameter and plane_width (use_scene_sun_setup).
  std::string scene_file;
  /// A pattern's recorded mask plane (PATTERN.json "view", a shot fit's; null pointer or JSON
  /// null = none): its width is plane_width, over every source above (use_recorded_plane).
  /// `recorded_file` names the pattern in messages.
  const nlohmann::json* recorded_view = nullptr;
};

/// A project's parameter file (chiaro.toml, as the studio writes it: [pattern], [soften] and
/// [motion]), opened once for a stage's set-ups: soften_setup, pattern_setup and
/// read_motion_params read their sections from `table()`.
struct ProjectConfig {
  std::string file;                         ///< its path ("" = none), for messages
  std::shared_ptr<const toml::table> root;  ///< null = none
  const toml::table* table() const { return root.get(); }
  bool given() const { return root != nullptr; }
  /// The inputs of soften_setup with this file as their `config` (none when none); the
  /// ProjectConfig must outlive them.
  SoftenSetupInputs soften_inputs() const;
};

/// Opens a project's parameter file: parses it (parse_config_file: the size cap, the line and
/// column of a syntax error) and checks that it has no section but [pattern], [soften] and
/// [motion] (chiaro::Error naming the file and the section). "" = no file: an empty one.
ProjectConfig open_project_config(const std::string& file);

/// The same for a file already parsed (the studio's project, edited in memory), named `file`.
ProjectConfig project_config(toml::table root, const std::string& file);

/// The soft model of a stage, the one set-up `soften`, `animate`, `pattern`, the Python
/// module and the studio share: the defaults, then the recorded settings, then [soften] of
/// the config, then the overrides (each read with its reader's checks and messages), then
/// the scene's [sun] for sun_diameter and plane_width, which the config and the overrides
/// must agree with (use_scene_sun_setup), then a recorded plane's width (use_recorded_plane).
/// Throws chiaro::Error naming the file and key.
SoftenParams soften_setup(const SoftenSetupInputs& inputs);

/// plane_width from a pattern's recorded mask plane (PATTERN.json "view": its "width"; docs/shot.md
/// "Soft shadows of a shot fit"): a shot fit framed on the camera lies on a plane of its own
/// width, not the scene's [sun] plane_width, and its blur must be sized on that plane. It wins
/// over the config's, the overrides' and the scene's. A null view leaves `params` alone. Throws
/// chiaro::Error naming `source` and view.width for a width not in (0, 1e6].
void use_recorded_plane(SoftenParams& params, const nlohmann::json& view, const std::string& source);

}  // namespace chiaro
