// chiaro studio — the studio's model: a project folder, its document, the actions that change
// it, their log, undo/redo and the live optimisation (no windowing or OpenGL here: the app in
// apps/studio draws a Document and turns the user's input into actions).
//
// A project is a folder of the files the CLI reads and writes (docs/studio.md):
//   chiaro.toml   [pattern], [soften], [motion]  (every command takes it as --config)
//   guide.png     the guide, 16-bit grey, at the optimisation size
//   pattern.json  PATTERN.json of the current pattern (written without timing)
//   region.png    the region of the last region re-optimisation (when there was one)
//   lightview.png the scene seen from the sun at the guide's size, shown under the guide
//                 (+ lightview.json), as `chiaro lightview` writes them (the lightview action)
//   actions.json  the action log
//   shot/         the Shot workspace (docs/studio.md): shot.json (the scene, camera and sizes
//                 shot_open chose), painting.png (the painting over the camera's view, 16-bit),
//                 weight.exr and view.json (the pull-back's weight n and plane), render.exr
//                 (shot_render's camera picture with its AOVs)
//   out/          exports (masks, frames, video)
//   .autosave/    unsaved work of an interactive session (the same four files), written after
//                 every action (every 5 s during a run) and removed by a save or a discard;
//                 a session that finds one (the last one crashed) recovers it
//
// Actions are JSON objects {"do": NAME, ...parameters...} (docs/studio.md lists every one).
// Every action the studio applies is appended to the log with the optimiser's iteration at
// which it took effect ("iteration"), and the log is rewritten atomically after each, so a
// crash loses nothing. Replaying a log (Mode::Replay) applies each action at its recorded
// iteration: it runs the optimisation synchronously up to that iteration first, so a replay
// writes the same files as the interactive session (the optimiser's result depends on the
// seed, the guide, the instances and the iteration count, never on timing).
//
// Threads: the Studio runs the optimisation on one thread of its own (Mode::Interactive;
// none in Replay) whose parallel work goes through the ExecutionContext's pool, as every
// stage's does. All public members may be called from any one thread (the UI thread); the
// worker applies actions that arrive while a run is going between two iterations, so
// submit() never waits for an iteration.
#pragma once

#include <cstdint>
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/params.h"
#include "chiaro/studio/actions.h"
#include "chiaro/studio/material.h"

namespace chiaro::studio {

/// The files of a project folder (see the header comment).
struct ProjectPaths {
  explicit ProjectPaths(const std::string& dir);
  std::string dir, config, guide, pattern, region, log, exports;
  std::string autosave;  ///< ".autosave": the same files for unsaved work (interactive sessions)
  std::string lightview;  ///< lightview.png (and lightview.json beside it), shown under the guide
  std::string shot;       ///< shot/: the Shot workspace's files
};

/// Throws chiaro::Error (Input) when `path` is one of the project's own files, which no
/// export may replace: chiaro.toml, guide.png, pattern.json, region.png, actions.json,
/// lightview.png, lightview.json, the material workspace's scene.toml and material.json,
/// and anything in .autosave ("studio action: export.path 'p/guide.png' is the project's
/// guide.png: an export must not replace a project file; export into out/"). `where` names
/// the key ("export.path").
void require_not_project_file(const ProjectPaths& paths, const std::string& path, const std::string& where);

/// The keys of a "view" action (the app's own state; docs/studio.md) and the names its
/// string keys take, checked by the model in every mode, so that a log the app would refuse
/// is refused headless too: "tab" (kViewTabs), "tool" (kViewTools), "brush" (kViewBrushes);
/// booleans "mask", "outlines", "play", "breeze_on_canvas", "soft_on_canvas",
/// "level_of_detail", "auto_cull", "cull_all", "painting" (the Shot tab shows the painting
/// over the lit shot); finite numbers "size", "softness", "grey".
inline constexpr const char* kViewTabs[] = {"guide", "optimise", "parameters", "leaves", "soft", "breeze", "material", "shot"};
inline constexpr const char* kViewTools[] = {"select", "box", "lasso", "move", "add", "region_box", "region_brush"};
inline constexpr const char* kViewBrushes[] = {"white", "black", "grey"};
/// Throws chiaro::Error (Input) naming the key for a "view" action with an unknown key or a
/// value of the wrong type or name ("studio action: view.zoom: unknown key").
void check_view_action(const nlohmann::json& action);

enum class RunState { Idle, Running, Paused };
const char* to_string(RunState s);

/// What the views draw: a consistent copy of the studio's state (Studio::snapshot).
struct Document {
  std::uint64_t version = 0;  ///< increases with every change
  // Studio::snapshot copies incrementally: the guide, region and light view only when images_version
  // changed, the history only the iterations added since the last copy of the same run.
  std::uint64_t images_version = 0;
  std::uint64_t run_id = 0;

  // The project's parameters, as chiaro.toml holds them (validated).
  PatternParams params;  ///< params.width x params.height = the guide's size
  SoftenParams soften;
  MotionParams motion;
  std::vector<std::string> shape_sources{"builtin:leaf"};

  Image guide;   ///< 1 channel, [0, 1] (white = light), params.width x params.height
  Image region;  ///< 1 channel at the guide's size, 1 inside / 0 outside; empty = none
  Image mask;    ///< the current pattern's sharp mask at the guide's size (0 = shadow)
  Image lightview;  ///< lightview.png as read (sRGB-encoded RGB), any size; empty = none

  // The Shot workspace (docs/studio.md): copied with the images (images_version).
  bool shot_open = false;
  std::string shot_camera;  ///< the camera shot_open chose
  int shot_width = 0, shot_height = 0;  ///< the camera image (= the painting)
  Image shot_painting;      ///< 1 channel, the camera image's size; empty = no shot
  /// The camera picture (shot_render; empty before): RGB linear base (beauty − sun),
  /// sun_unmasked and gobo_uv (u, v, share) — the lit shot is base + sun_unmasked × mask(uv).
  Image shot_base, shot_sun, shot_uv;
  bool shot_wrap_black = false, shot_nearest = false;

  Pattern pattern;  ///< shapes, instances (with layer, colour, locked), z, iterations
  std::vector<std::uint32_t> selection;  ///< indices into pattern.instances, ascending

  RunState run = RunState::Idle;
  std::vector<IterationStats> history;  ///< the iterations of the current (or last) run
  double iterations_per_s = 0.0;        ///< of the current (or last) run

  bool can_undo = false, can_redo = false;
  bool unsaved = false;  ///< changes since the last save (the files in the folder lag)
  std::string message;   ///< the last error or notice, for the status line ("" = none)
};

class Studio {
 public:
  enum class Mode { Interactive, Replay };

  /// Opens the project folder `dir`, creating it (with a new 512x512 mid-grey guide and
  /// default parameters) when it does not exist or is empty. Existing files are read with the
  /// CLI's readers: a corrupt one throws chiaro::Error naming it and nothing is written.
  /// In Mode::Interactive the action log is appended to (actions.json; a new session starts
  /// with an "open" action), in Replay it is written afresh by replay(). `context` must outlive
  /// the Studio.
  Studio(const std::string& dir, ExecutionContext& context, Mode mode = Mode::Interactive);
  ~Studio();  ///< applies the actions already submitted, stops a running run (logged as "stop"), joins the worker
  Studio(const Studio&) = delete;
  Studio& operator=(const Studio&) = delete;

  /// Applies `action` (see docs/studio.md), or queues it for the worker while a run is going
  /// (it then takes effect between two iterations). Throws chiaro::Error (ErrorKind::Input)
  /// for a malformed action, naming the JSON path; an action that is well-formed but fails
  /// (an unreadable image, an invalid parameter value) changes nothing and sets
  /// Document::message instead, so the UI shows it.
  void submit(const nlohmann::json& action);
  /// The pattern workspace's actions, as its table has them (MaterialWorkspace::actions():
  /// the material's); docs/studio.md lists both.
  static const std::vector<ActionInfo>& actions();

  /// Copies the document into `out` when its version differs from out.version; returns
  /// whether it did. Cheap when nothing changed; while a run goes, a copy costs the mask and
  /// the pattern (the guide and region are copied only after they changed, the history only
  /// its new iterations), so calling it every frame is fine. `out` must be fresh or filled only
  /// by this Studio's snapshot().
  bool snapshot(Document& out) const;

  /// Replays the actions of a log file (or array) in order on the calling thread (Mode::Replay
  /// only): each at its recorded iteration. `on_action` (may be empty) is called after each
  /// with the action, e.g. for the app to apply "view" actions or take a screenshot.
  void replay(const std::string& log_path, const std::function<void(const nlohmann::json&)>& on_action = {});
  void replay(const nlohmann::json& actions, const std::function<void(const nlohmann::json&)>& on_action = {});

  /// Blocks until no run is going (it ended or was paused) and the worker's queue is empty.
  void wait_idle();
  /// Blocks until every action submitted so far has been applied (a run may go on); e.g.
  /// before asking whether there are unsaved changes.
  void flush();

  /// The material workspace's document (material.h): copies it into `out` when
  /// its version differs. Any thread.
  bool material_snapshot(MaterialDocument& out) const;
  /// The material workspace itself, for tests in Mode::Replay (the thread that replays).
  MaterialWorkspace& material();

  const ProjectPaths& paths() const { return paths_; }
  Mode mode() const { return mode_; }

 private:
  struct State;
  ProjectPaths paths_;
  Mode mode_;
  std::unique_ptr<State> state_;
};

/// The guide brush: paints `value` along the polyline `points` (pixel coordinates of the guide,
/// x right, y down) with a round brush of diameter `size` px. `softness` in [0, 1]: the share
/// of the radius over which the brush fades out (0 = hard edge). Each pixel moves towards
/// `value` by the brush's coverage at its distance from the polyline (a stroke does not
/// accumulate where it overlaps itself). Pure; any thread.
void paint_stroke(Image& guide, const std::vector<std::array<double, 2>>& points, double size, double softness,
                  float value);

}  // namespace chiaro::studio
