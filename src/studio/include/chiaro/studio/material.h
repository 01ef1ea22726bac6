// chiaro studio — the material workspace's model: painting the interpolative
// material of a scene's object in 3D (no windowing or OpenGL here: apps/studio draws a
// MaterialDocument and turns the user's input into "mat_*" actions).
//
// Files (in the project folder, docs/studio.md):
//   scene.toml          the project's own copy of the scene (written only by the studio):
//                       mat_open copies the scene it is given here, every relative path
//                       rebased onto the project folder, so the input is never written.
//                       The studio adds to it the painted object's curve, colours,
//                       `brightness` and placement (mat_place), and the views of saved
//                       renderings and strokes as
//                       [[camera]] tables ("studio_..." names); every write is atomic
//                       (write_text_file: a temporary in the folder, then a rename).
//   material.json       the painted object's name and the HSV step (mat_hsv), for reopening
//   brightness/OBJ.cbrt the painted object's edited brightness (mat_save_brightness)
//   out/NAME.png        saved renderings: chiaro's ray-traced shade of scene.toml through
//                       camera NAME, so `chiaro shade scene.toml --camera NAME -o X.png`
//                       writes the same bytes
//   out/strokes.json    exported strokes and out/strokes_base.cbrt the brightness they
//                       start from: `chiaro paint scene.toml --strokes out/strokes.json
//                       --brightness out/strokes_base.cbrt -o X.cbrt` writes the bytes of
//                       the current brightness
//
// Every change is an action {"do": "mat_...", ...} (docs/studio.md lists them), applied
// through Studio::submit and logged with the pattern workspace's actions, so a log replays
// both. The material workspace has its own undo stack (mat_undo / mat_redo): undo restores
// the exact brightness values (bit for bit), the curve, the colours and textures, the HSV
// step and the strokes.
//
// Threads: a MaterialWorkspace is used by one thread at a time (the studio's worker, or
// the replaying caller); snapshot() may be called from any thread at any time (it takes
// the workspace's own lock).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/material/brush.h"
#include "chiaro/material/shading_curve.h"
#include "chiaro/render/paint.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/studio/actions.h"

namespace chiaro::studio {

/// The free (orbit) camera: position = target + distance * (cos p sin y, sin p, cos p cos y),
/// looking at target, up +y. yaw/pitch in degrees.
struct OrbitCamera {
  chiaro::Vec3 target{0, 1, 0};
  float yaw = 30, pitch = 20, distance = 6, fov = 40;
  /// The scene camera the orbit stands for: position, direction = target - position
  /// (not normalised: the scene reader normalises it, and so does this), up, fov.
  render::Camera camera(const std::string& name) const;
};

enum class MaterialView { Edited, Default, Lambert, Split };
const char* to_string(MaterialView v);

struct BrushSettings {
  BrushMode mode = BrushMode::Increase;
  float radius = 0.15f;       ///< world units, or pixels of the view with screen_units
  bool screen_units = false;  ///< radius in pixels: converted to world units at the stroke's first hit
  float amount = 0.2f, alpha = 0.5f;
  BrushFalloff falloff = BrushFalloff::Smooth;  ///< of the dabs (brush.h)
};

/// The seed's HSV step (hsv.h) as the material views show it and a saved rendering applies
/// it: where |V - s| > threshold, V moves towards s by percent.
struct HsvStep {
  bool enabled = false;
  float threshold = 0.1f;  ///< [0, 1]
  float percent = 50.0f;   ///< [0, 100]
  bool operator==(const HsvStep&) const = default;
};

/// The geometry the viewport draws: fixed from mat_open to the next mat_open.
struct MaterialGeometry {
  struct Object {
    std::string name;
    std::vector<float> positions, normals;  ///< placed (world) mesh, xyz per vertex
    std::vector<std::uint32_t> indices;     ///< triangles
    std::vector<float> uvs;                 ///< uv per vertex (v up); empty when the mesh has none
    Rgb albedo{0.8f, 0.8f, 0.8f};
  };
  std::vector<Object> objects;
  std::size_t painted = 0;  ///< the interpolative object being painted
  MeshColors samples;       ///< its sample layout (positions, normals; values unused)
  std::vector<float> lambert;  ///< clamp(L, 0, 1) per sample (sun with shadows, mask, lights)
  chiaro::Vec3 lo, hi;           ///< the painted object's bounding box
  std::vector<render::Camera> scene_cameras;  ///< the scene file's cameras (to look through)
  Vec3 sun{0, 1, 0};          ///< unit, towards the sun
};

/// What the material views draw (MaterialWorkspace::snapshot).
struct MaterialDocument {
  std::uint64_t version = 0;
  bool open = false;
  std::string scene;   ///< the project's scene.toml
  std::string object;  ///< the painted object's name
  std::shared_ptr<const MaterialGeometry> geometry;
  /// The edited brightness per sample (MeshColors order); null = no edits (the edited view
  /// shows f_s, which the view computes as curve(lambert)).
  std::shared_ptr<const std::vector<float>> edited;
  std::vector<CurvePoint> curve;
  std::array<Rgb, 3> colours{};  ///< dim, mid, high (sRGB values)
  /// The tones' textures (multiplying the colours, through the painted object's UVs):
  /// the file the material reads (the scene's path resolved against the project folder, or
  /// mat_texture's made absolute) and the RGB image; "" and null = the colour alone.
  /// The images are shared with the workspace and never change once published: a tone's
  /// pointer is replaced only when its texture changes (mat_texture, mat_swap, undo/redo,
  /// open), so comparing pointers tells whether to upload it again.
  std::array<std::string, 3> texture_paths;
  std::array<std::shared_ptr<const Image>, 3> textures;
  HsvStep hsv;  ///< shown by the views and applied by mat_render unless it names its own
  render::Placement placement;  ///< the painted object's placement in the scene (mat_place)
  OrbitCamera orbit;
  std::string look_through;  ///< "" = the orbit camera; else a scene camera (locked)
  render::Camera camera;     ///< the camera the view shows (orbit or look_through)
  MaterialView view = MaterialView::Edited;
  BrushSettings brush;
  std::size_t strokes = 0;  ///< strokes since the segment's base (what an export writes)
  bool can_undo = false, can_redo = false;
  std::string last_rendering;  ///< path of the last saved rendering
};

class MaterialWorkspace {
 public:
  /// `project_dir`: the studio project folder; `context` must outlive the workspace.
  MaterialWorkspace(std::string project_dir, ExecutionContext& context);
  ~MaterialWorkspace();
  MaterialWorkspace(const MaterialWorkspace&) = delete;
  MaterialWorkspace& operator=(const MaterialWorkspace&) = delete;

  /// Whether `name` is a material action ("mat_...").
  static bool is_action(const std::string& name);
  /// The material actions, as the workspace's table has them (docs/studio.md lists them).
  static const std::vector<ActionInfo>& actions();

  /// Applies a material action. Returns whether it is to be logged. Throws chiaro::Error
  /// (Input) for a malformed action, naming the JSON path; a failing action changes nothing.
  bool apply(const nlohmann::json& action);

  /// Re-opens the project's scene.toml if it exists (a studio session that reopens a
  /// project); a failure leaves the workspace closed and throws.
  void open_existing();

  /// Copies the document into `out` when its version differs; returns whether it did.
  bool snapshot(MaterialDocument& out) const;

  // --- for tests and the app (the calling thread must be the one applying actions) ---------
  const render::Scene* scene() const;
  /// The current edited brightness (f_s when there are no edits).
  std::vector<float> brightness();
  /// f_s of the painted object's samples (the renderer's, exact).
  const std::vector<float>& defaults();
  /// The pick under pixel (x, y) of a w x h image of the current camera.
  render::Renderer::Pick pick(float x, float y, int w, int h) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace chiaro::studio
