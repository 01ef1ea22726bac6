// chiaro-studio — the window's contents: menus, the canvas, the panels and the status line.
// It draws a Document (Studio::snapshot) and turns the user's input into actions: every
// change of the document goes through Studio::submit, so the action log records it; the
// app's own view state (tab, tool, overlays) changes only through "view" actions or the
// UI. UI thread only (the thread with the GL context and ImGui).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/core/context.h"
#include "chiaro/studio/studio.h"
#include "gl_util.h"
#include "material_view.h"
#include "shot_view.h"
#include "workers.h"

namespace chiaro::studio_app {

enum class Tab { Guide, Optimise, Parameters, Leaves, Soft, Breeze, Material, Shot };
enum class Tool { Select, Box, Lasso, Move, Add, RegionBox, RegionBrush };

class App {
 public:
  /// `replay`: figures that depend on timing (iterations/s, preview times) are not drawn,
  /// so screenshots of a replay are the same every time.
  App(studio::Studio& studio, ExecutionContext& context, bool replay);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  /// Takes a new snapshot and refreshes the textures whose inputs changed. Call once per
  /// frame before frame().
  void refresh();
  /// Waits (at most `timeout_s`) until the soft preview asked for by the current view is
  /// computed, then refreshes: a screenshot of a replay then shows it, not "computing".
  void settle(double timeout_s);
  /// Builds the ImGui frame (between ImGui::NewFrame and ImGui::Render), window size w x h.
  void frame(int w, int h);
  /// A "view" action: {"tab": "guide"|"optimise"|"parameters"|"leaves"|"soft"|"breeze",
  /// "tool": "select"|"box"|"lasso"|"move"|"add"|"region_box"|"region_brush",
  /// "mask": bool, "outlines": bool, "brush": "white"|"black"|"grey", "size", "softness",
  /// "grey", "soft_on_canvas": bool, "play": bool (the breeze), "breeze_on_canvas": bool}.
  /// Unknown keys throw chiaro::Error.
  void apply_view(const nlohmann::json& view);

  /// The window's close button (or Quit): asks about unsaved changes first.
  void request_close();
  bool should_exit() const { return exit_; }
  /// Whether something is moving (a run, a preview, the breeze): the main loop then polls
  /// instead of waiting for events.
  bool animating() const;
  const studio::Document& document() const { return doc_; }
  MaterialView& material() { return *material_; }
  /// Breeze frames shown per second over the last second (0 when not playing).
  double breeze_fps() const { return breeze_playing_ ? breeze_fps_ : 0.0; }
  /// The breeze frame numbers shown so far, in order (the last 100000; for tests).
  const std::vector<int>& breeze_frames_shown() const { return breeze_shown_; }
  /// The masks the Shot tab uploaded so far (each re-lit the shot once; for the benchmark).
  std::uint64_t shot_mask_uploads() const { return shot_view_->mask_uploads(); }
  /// Where guide pixel (x, y) was drawn on the screen in the last frame (for synthetic
  /// input in tests); false before the canvas was drawn.
  bool guide_to_screen(double x, double y, float& sx, float& sy) const;
  /// The screen centre of a button drawn in the last frame, by name (for synthetic input in
  /// tests): "close/save", "close/discard", "close/cancel" (the unsaved-changes dialog);
  /// false when it was not drawn.
  bool widget_position(const std::string& name, float& sx, float& sy) const;

 private:
  void submit(const nlohmann::json& action);  ///< submit, errors into message_
  void edit(const nlohmann::json& action);    ///< "pause" first while a run is going
  void shortcuts();
  void menu_bar();
  void canvas(float w, float h);
  void canvas_input(float ox, float oy, float scale, bool hovered);
  void panel(float w, float h);
  /// The brush's controls (WHITE: the white button's label); the value it paints.
  double brush_controls(const char* white);
  void tab_guide();
  void tab_optimise();
  void tab_parameters();
  void tab_leaves();
  void tab_soft();
  void tab_breeze();
  void tab_shot();
  void shot_canvas(float w, float h);
  void z_plot(float w, float h);
  void status_line();
  void close_modal();
  void note_widget(const std::string& name);  ///< the last item's centre, for widget_position
  void open_guide_modal();

  void start_or_toggle();
  void reoptimise_region();
  void select_all();
  void ensure_ids();
  int id_at(double px, double py);
  void rebuild_overlay();  ///< canvas_tex_
  void rebuild_selection();
  nlohmann::json ids_json() const;

  studio::Studio& studio_;
  ExecutionContext& context_;
  bool replay_;
  studio::Document doc_;
  std::uint64_t seen_version_ = ~std::uint64_t(0);

  // textures and what they were made from
  Texture canvas_tex_;  ///< the guide (over the light view) with the mask, region and outlines
  Texture selection_tex_, soft_tex_, breeze_tex_;
  bool overlay_dirty_ = true;
  std::uint64_t shown_images_ = ~std::uint64_t(0);  ///< Document::images_version the canvas shows
  Image shown_mask_;                                 ///< the mask the canvas shows
  std::vector<std::uint32_t> shown_selection_;
  std::vector<ShapeInstance> shown_instances_;
  std::vector<std::int32_t> ids_;
  std::uint64_t ids_version_ = ~std::uint64_t(0);

  // view state
  Tab tab_ = Tab::Guide;
  bool tab_forced_ = true;  ///< select tab_ in the tab bar on the next frame
  Tool tool_ = Tool::Select;
  bool show_mask_ = true, show_outlines_ = true, soft_on_canvas_ = false, breeze_on_canvas_ = false;
  int brush_ = 0;  ///< 0 white, 1 black, 2 grey
  float brush_size_ = 24.0f, brush_softness_ = 0.5f, grey_ = 0.5f;
  float rotate_step_ = 15.0f, scale_step_ = 1.2f, tilt_x_ = 10.0f, tilt_y_ = 0.0f;
  int leaf_layer_ = 0, leaf_colour_ = 0;
  bool live_touch_up_ = false;     ///< strokes carry "reoptimise" (the model re-optimises under them)
  int touch_up_iterations_ = 100;
  std::string guide_path_, scene_path_, message_;

  float canvas_ox_ = 0, canvas_oy_ = 0, canvas_scale_ = 0;  ///< the last frame's guide placement

  // a drag on the canvas (guide pixels)
  bool dragging_ = false;
  std::vector<std::array<double, 2>> drag_points_;
  double drag_x0_ = 0, drag_y0_ = 0, drag_x1_ = 0, drag_y1_ = 0;

  std::unique_ptr<MaterialView> material_;  ///< the Material tab (material_view.h)
  std::unique_ptr<ShotView> shot_view_;     ///< the Shot tab's lit shot (shot_view.h)
  bool show_painting_ = false;              ///< the painting over the lit shot ("painting" view key)
  float painting_opacity_ = 0.5f;
  std::string shot_scene_ = "scene.toml", shot_camera_;
  int shot_size_[2] = {0, 0};
  Texture shot_paint_tex_;  ///< the painting alone (before the shot is rendered)
  std::uint64_t shot_paint_images_ = ~std::uint64_t(0);

  // close / quit
  bool exit_ = false, ask_close_ = false, ask_open_guide_ = false;
  std::map<std::string, std::array<float, 2>> widgets_;  ///< note_widget, this frame

  // previews
  SoftPreview soft_;
  std::uint64_t soft_requested_ = ~std::uint64_t(0);
  double soft_seconds_ = 0.0;
  std::string soft_error_;
  std::string palette_text_;
  bool palette_active_ = false;  ///< the palette field is being edited
  BreezePlayer breeze_;
  bool breeze_playing_ = false;
  std::uint64_t breeze_version_ = ~std::uint64_t(0);
  double breeze_next_ = 0.0, breeze_window_t_ = 0.0, breeze_fps_ = 0.0;
  int breeze_window_n_ = 0, breeze_frame_ = 0;
  std::vector<int> breeze_shown_;
};

}  // namespace chiaro::studio_app
