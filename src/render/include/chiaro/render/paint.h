// chiaro render — brightness painting by strokes (docs/algorithms.md §5), the operation a GUI and
// batch scripts share: a stroke is a camera, a path of image positions and a brush; each
// position casts a ray through the camera and dabs the brightness where it hits.
//
// Stroke file (JSON): {"format": "chiaro-strokes", "version": 1, "strokes": [{"camera":
// "main", "size": [960, 540], "mode": "increase"|"decrease"|"restore", "radius": 0.1,
// "amount": 0.3, "alpha": 0.5, "falloff": "smooth"|"linear"|"constant", "path": [[x, y],
// ...]}]}. Positions are in pixels of an image of `size` (default: the scene's render size),
// origin at the top-left corner; the radius is in world units. "falloff" is optional
// (default "smooth", the falloff of files written before it existed) and written only when
// it is not the default, so files without it keep their bytes.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "chiaro/material/brush.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"

namespace chiaro::render {

struct Stroke {
  std::string camera;
  int width = 0, height = 0;  ///< 0: the scene's render size
  BrushMode mode = BrushMode::Increase;
  float radius = 0.1f;  ///< world units, > 0
  float amount = 0.2f;  ///< [0, 1]
  float alpha = 1.0f;   ///< [0, 1]
  BrushFalloff falloff = BrushFalloff::Smooth;
  std::vector<Vec2> path;
};

// What a stroke file may hold (docs/material.md): caps on counts, so that a hostile file
// cannot demand unbounded memory, and the range of positions.
inline constexpr std::size_t kMaxStrokes = std::size_t(1) << 20;
inline constexpr std::size_t kMaxStrokePositions = std::size_t(1) << 20;  ///< per stroke
inline constexpr int kMaxStrokeImageSide = 32768;  ///< `size`, as render's --size
inline constexpr double kMaxStrokePosition = 1e6;  ///< |x|, |y|, pixels

/// Reads and validates a stroke file (json_reader.h): every field's type and range, unknown
/// and repeated keys refused; every error names the file and the JSON path
/// ("s.json: strokes[2].radius: expected a number, got null").
std::vector<Stroke> load_strokes(const std::string& path);
/// The same for a stroke document in memory (JSON text, e.g. a host's own strokes);
/// `file` names it in messages as the path does for load_strokes.
std::vector<Stroke> parse_strokes(const std::string& text, const std::string& file);
/// Writes a stroke file atomically (the format load_strokes reads).
void save_strokes(const std::string& path, const std::vector<Stroke>& strokes);

/// The interpolative object named `name` ("" = the only one). Throws naming the choices.
std::size_t interpolative_object(const Scene& scene, const std::string& name);

struct PaintResult {
  std::size_t dabs = 0;           ///< positions that hit the object
  std::size_t missed = 0;         ///< positions that hit nothing or another object
  std::size_t samples_changed = 0;
};

/// Applies the strokes to object `object`'s edited brightness, which starts at f_s (the
/// renderer's default brightness for the scene's sun and lights and `mask`) when the
/// material has no edits yet; Restore paints back towards f_s. `renderer` must be a
/// Renderer of `scene` (it picks the hits and owns f_s); the material is the caller's and
/// is changed here (has_edits becomes true). Throws naming the stroke, before any change,
/// when a stroke's camera does not exist.
PaintResult paint_strokes(Renderer& renderer, Scene& scene, std::size_t object, const std::vector<Stroke>& strokes,
                          const LightMask* mask = nullptr);

/// The seed's optional post step on a render: where a pixel shows an interpolative surface,
/// if |V - s| exceeds `threshold` (V of the sRGB colour, HSV), the difference shrinks by
/// `percent`. Returns the number of pixels changed. `aovs` must hold the beauty and s
/// groups (any selection that has them); throws chiaro::Error otherwise.
std::size_t hsv_adjust_render(Image& aovs, float threshold, float percent);

}  // namespace chiaro::render
