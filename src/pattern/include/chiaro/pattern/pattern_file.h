// chiaro pattern — PATTERN.json, the saved, editable result of an optimisation.
//
// Format (version 4): {"format": "chiaro-pattern", "version": 4,
//   "shapes": [{"source", "hash", "vertices": [[x,y,z]...], "triangles": [[i,j,k]...]}],
//   "instances": [{"shape", "x", "y", "rot_x", "rot_y", "rot_z", "scale", optional "layer", "colour",
//                  "locked"}...],
//   "parameters": {...every PatternParams key...}, "seed",
//   "guide": {"source", "width", "height", "hash"}, "size": {"width", "height"},
//   "result": {"z", "iterations", "stop_reason", "elapsed_s"}, optional "soften": {...}}
// Shapes are embedded in normalised shape space (see shape.h), so a pattern re-renders at
// any size without its mesh files. Numbers round-trip exactly. "elapsed_s" is the only
// field that changes from run to run; with `include_timing = false` it is left out.
// Version 2 added an instance's "locked" (written only as true; the optimiser never changes
// a locked instance). The writer writes version 2; the reader reads versions 1 and 2, and
// refuses "locked" in a version-1 file (an unknown key). Version 3 added "soften": the
// [soften] settings a pattern of objective "soft" was optimised through (soften.h reads and
// writes its keys: read_soften_params(JsonValue), soften_params_json); the writer writes
// version 3 only for a pattern that has it (every other file keeps version 2 and its
// bytes), and the reader refuses "soften" in a file of version 1 or 2. Version 4 made the
// evaluation cell resolution independent: "parameters" holds cell_size (a fraction of the
// plane width) where versions 1 to 3 hold cell (pixels). The writer writes version 4 (with
// or without "soften"); the reader reads versions 1 to 4, converts an older file's cell to
// cell_size = cell / its parameters.width (the cells it meant: the same pixels at that
// width, so it continues with the same bytes; with a warning), and refuses cell_size in a
// file of version 1 to 3 and cell in one of version 4. Version 5 added "weight": {"source",
// "width", "height", "hash"}, the per-pixel weight map the optimisation weighed z by (as
// "guide" is recorded; `pattern --continue` reads it again); the writer writes version 5
// only for a pattern that has it (every other file keeps version 4 and its bytes), and the
// reader refuses "weight" in a file of version 1 to 4.
// A version-4 or -5 file may hold "view"
// (issue 27): the mask plane a shot fit (`chiaro pattern --shot`) was fitted on, a light-view
// document (VIEW.json's content, render/light_view_file.h), which `chiaro render --pattern`
// applies; it is written only when present, so every other file keeps its bytes (a chiaro
// older than the key refuses it as unknown). Beside it a shot fit records "shot": {"scene",
// "scene_hash", "camera", "painting", "painting_hash", "weight_hash"} (ShotRecord), what
// `pattern --continue` makes the guide and the weight map again from.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/pattern/params.h"
#include "chiaro/pattern/shape.h"

namespace chiaro {

struct GuideInfo {
  std::string source;  ///< path, or "builtin:ellipse"
  int width = 0, height = 0;  ///< the guide file's own size
  std::string hash;
};

/// "shot": what a shot fit (`chiaro pattern --shot`) pulled back, so that `pattern --continue`
/// makes its guide and weight map again (docs/shot.md): the scene file ("built-in": the
/// built-in scene) and its file hash ("" for the built-in), the camera's name, the painting
/// and its file hash, and the content hash of the weight map n the optimiser was given.
struct ShotRecord {
  std::string scene, scene_hash, camera, painting, painting_hash, weight_hash;
};

struct Pattern {
  static constexpr int kVersion = 5;     ///< the newest version read (5: weight; written only with one, else 4)
  static constexpr int kMinVersion = 1;  ///< the oldest version read (1: no "locked")

  // What a pattern file may hold (docs/pattern-format.md): caps on counts, so that a hostile
  // file cannot demand unbounded memory, and ranges, so that every value renders.
  static constexpr std::size_t kMaxShapes = 1024;
  static constexpr std::size_t kMaxVertices = std::size_t(1) << 20;   ///< per shape
  static constexpr std::size_t kMaxTriangles = std::size_t(1) << 20;  ///< per shape, at least 1
  static constexpr std::size_t kMaxInstances = std::size_t(1) << 20;  ///< above initial_instances' cap
  static constexpr double kMaxCoordinate = 100.0;  ///< |vertex coordinate| in shape space (its plane side is 1)
  /// Centres (x, y) may lie outside the plane by this share of it: in [-0.5, 1.5]. The optimiser
  /// keeps them in [0, 1] (with or without wrap); the margin is for hand edits and tools.
  static constexpr double kCentreMargin = 0.5;
  static constexpr double kMaxRotation = 360.0;  ///< |rot_x|, |rot_y|, |rot_z|, degrees
  static constexpr double kMinScale = 1e-6, kMaxScale = 100.0;  ///< scale_max's own range ends at 100
  static constexpr int kMaxLayers = 4;      ///< layer in [-1, 3]: SoftenParams::kMaxLayers layers
  static constexpr int kMaxColours = 65536; ///< colour (a palette index) in [-1, 65535]

  std::vector<ElementalShape> shapes;
  std::vector<ShapeInstance> instances;
  PatternParams params;  ///< params.width/height: the optimisation's rendering size
  GuideInfo guide;
  /// "weight": the weight map's source (a path), its own size and hash; source empty: none.
  GuideInfo weight;
  double z = 1.0;
  int iterations = 0;
  std::string stop_reason;
  double elapsed_s = 0.0;
  /// "soften": the [soften] settings of the soft objective's optimisation, as a JSON object
  /// (null: none). The pattern library checks only that it is an object; its keys are
  /// soften's (read_soften_params of soften/params.h reads and checks them).
  nlohmann::json soften;
  /// "view": the mask plane of a shot fit, a light-view document (VIEW.json's content, as
  /// render::light_view_to_json writes it; null: none). The pattern library checks only that
  /// it is an object; render::light_view_from_json reads and checks its keys.
  nlohmann::json view;
  /// "shot": a shot fit's inputs (painting empty: none; written with "view", read in versions 4 and 5).
  ShotRecord shot;
};

std::string pattern_to_json(const Pattern& pattern, bool include_timing = true);
/// Throws chiaro::Error naming `source` (a path, for messages) on malformed content.
Pattern pattern_from_json(const std::string& text, const std::string& source);

/// Atomic write / read of a pattern file.
void save_pattern(const std::string& path, const Pattern& pattern, bool include_timing = true);
Pattern load_pattern(const std::string& path);

}  // namespace chiaro
