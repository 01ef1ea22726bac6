// chiaro pattern — PATTERN.json, the saved, editable result of an optimisation.
//
// Format (version 1): {"format": "chiaro-pattern", "version": 1,
//   "shapes": [{"source", "hash", "vertices": [[x,y,z]...], "triangles": [[i,j,k]...]}],
//   "instances": [{"shape", "x", "y", "rot_x", "rot_y", "rot_z", "scale"}...],
//   "parameters": {...every PatternParams key...}, "seed",
//   "guide": {"source", "width", "height", "hash"}, "size": {"width", "height"},
//   "result": {"z", "iterations", "stop_reason", "elapsed_s"}}
// Shapes are embedded in normalised shape space (see shape.h), so a pattern re-renders at
// any size without its mesh files. Numbers round-trip exactly. "elapsed_s" is the only
// field that changes from run to run; with `include_timing = false` it is left out.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "chiaro/pattern/params.h"
#include "chiaro/pattern/shape.h"

namespace chiaro {

struct GuideInfo {
  std::string source;  ///< path, or "builtin:ellipse"
  int width = 0, height = 0;  ///< the guide file's own size
  std::string hash;
};

struct Pattern {
  static constexpr int kVersion = 1;
  std::vector<ElementalShape> shapes;
  std::vector<ShapeInstance> instances;
  PatternParams params;  ///< params.width/height: the optimisation's rendering size
  GuideInfo guide;
  double z = 1.0;
  int iterations = 0;
  std::string stop_reason;
  double elapsed_s = 0.0;
};

std::string pattern_to_json(const Pattern& pattern, bool include_timing = true);
/// Throws chiaro::Error naming `source` (a path, for messages) on malformed content.
Pattern pattern_from_json(const std::string& text, const std::string& source);

/// Atomic write / read of a pattern file.
void save_pattern(const std::string& path, const Pattern& pattern, bool include_timing = true);
Pattern load_pattern(const std::string& path);

}  // namespace chiaro
