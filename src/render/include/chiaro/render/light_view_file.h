// chiaro render — VIEW.json, the light view's frame file, written beside `chiaro lightview`'s
// image so a tool (the studio, a Blender add-on, a script) can map the view's pixels back
// to the scene: pixel (x, y) of a W x H view covers the plane point
//   centre + right * ((x + 0.5) / W - 0.5) * width + up * (0.5 - (y + 0.5) / H) * height.
//
// Format (version 1), keys in this (alphabetical) order, floats as the renderer's:
//   {"centre": [x, y, z], "height": h, "image": "view.png", "mask": "mask.png" | null,
//    "note": "pixel (x, y) covers the plane point ...", "pixels": [W, H], "right": [x, y, z],
//    "scene": "scene.toml" | "built-in", "sun_direction": [x, y, z], "up": [x, y, z],
//    "version": 1, "width": w}
// `right`, `up` and `sun_direction` are unit vectors (the frame's forward is
// -sun_direction); the reader refuses other lengths (beyond 1e-3), unknown keys, missing
// keys and wrong types, naming the file and the JSON path. Numbers round-trip exactly.
// Pure functions; any thread.
#pragma once

#include <string>

#include "chiaro/render/light_mask.h"

namespace chiaro::render {

/// The start of every view file's "note" (how lightview recognises its own files).
inline constexpr const char* kLightViewNote = "pixel (x, y) covers the plane point";

struct LightViewFile {
  static constexpr int kVersion = 1;
  static constexpr int kMaxPixels = 32768;  ///< lightview's --size cap, per side

  std::string scene;  ///< the scene file ("built-in" for the built-in scene)
  std::string image;  ///< the view image's file name, without its folder
  int pixels_width = 0, pixels_height = 0;  ///< the view's size, pixels, in [1, kMaxPixels]
  MaskFrame frame;    ///< the mask plane's frame (forward = -sun_direction), width, height > 0
  std::string mask;   ///< the mask the view is lit through ("" = none: null in the file)
};

std::string light_view_to_json(const LightViewFile& view);
/// Throws chiaro::Error naming `source` and the JSON path on malformed content.
LightViewFile light_view_from_json(const std::string& text, const std::string& source);

/// Atomic write / checked read of a view file.
void save_light_view(const std::string& path, const LightViewFile& view);
LightViewFile load_light_view(const std::string& path);

/// Whether `path` holds a view file (a JSON object with "centre" and a "note" starting with
/// kLightViewNote; no other check), so that lightview replaces only its own files. Never throws.
bool is_light_view_file(const std::string& path);

}  // namespace chiaro::render
