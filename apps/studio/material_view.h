// chiaro-studio — the Material tab: a GL 3.3 viewport of the material workspace's
// scene (studio/material.h) and its panel (camera, views, brush, curve, colours, files).
// It draws a MaterialDocument and turns input into "mat_*" actions through `submit`, so
// every change is logged. UI thread only (the thread with the GL context and ImGui).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/studio/studio.h"

namespace chiaro::studio_app {

class MaterialView {
 public:
  MaterialView(studio::Studio& studio, std::function<void(const nlohmann::json&)> submit);
  ~MaterialView();
  MaterialView(const MaterialView&) = delete;
  MaterialView& operator=(const MaterialView&) = delete;

  /// Takes a new snapshot; re-uploads what changed (geometry on open, brightness on a dab).
  void refresh();
  /// The viewport, filling the current ImGui window region of w x h (the canvas window).
  void viewport(float w, float h);
  /// The tab's controls.
  void panel();
  /// Keyboard shortcuts of the tab (Ctrl+Z/Y undo/redo, F frame, 1-4 views).
  void shortcuts();
  bool animating() const;
  const studio::MaterialDocument& document() const { return doc_; }

  /// Renders the current view into the viewport's framebuffer (w x h) and returns the
  /// milliseconds until glFinish (for the benchmark).
  double draw_timed(int w, int h);
  /// Where viewport pixel (x, y) was drawn on the screen in the last frame (synthetic input
  /// in tests); false before the viewport was drawn.
  bool to_screen(double x, double y, float& sx, float& sy) const {
    if (vw_ <= 0) return false;
    sx = float(ox_ + x);
    sy = float(oy_ + y);
    return true;
  }
  /// Back-face culling of every face (off by default: chiaro's surfaces are two-sided, and an
  /// open mesh shows its inside; on, back faces are culled even where they would show).
  void set_cull(bool on) { cull_ = on; }
  /// Automatic back-face culling (on by default): the back faces that no opening can show
  /// from the current eye are culled (studio/culling.h), which draws the same picture.
  void set_auto_cull(bool on) { auto_cull_ = on; }
  /// Level of detail (on by default): a face of the painted object whose lattice cells would
  /// be smaller than a pixel is drawn as one triangle of its corners' brightness; off, every
  /// cell is drawn. The samples, the brush and saved renderings are the same either way.
  void set_lod(bool on) { lod_ = on; }
  /// The RGB pixels of the last frame drawn (w x h, rows from the top), for the benchmark.
  std::vector<unsigned char> read_pixels(int& w, int& h) const;
  /// The display mesh's triangle count in the last frame drawn.
  std::size_t display_triangles() const;

 private:
  struct Gl;
  void draw(int w, int h);
  void input(float ox, float oy, float w, float h, bool hovered);
  void curve_editor();
  // The panel's sections, in order.
  void view_controls();
  void brush_controls();
  void tone_controls();
  void placement_controls();
  void file_controls();

  studio::Studio& studio_;
  std::function<void(const nlohmann::json&)> submit_;
  studio::MaterialDocument doc_;
  std::unique_ptr<Gl> gl_;
  const void* shown_geometry_ = nullptr;
  const void* shown_edited_ = nullptr;

  // input state
  bool stroking_ = false, orbiting_ = false;
  float last_x_ = 0, last_y_ = 0;
  int vw_ = 0, vh_ = 0;  ///< the viewport's size in the last frame
  float ox_ = 0, oy_ = 0;  ///< and its top-left corner on the screen
  std::string scene_text_ = "scene.toml", render_name_ = "shot", texture_text_, brightness_text_;
  int curve_drag_ = -1;
  render::Placement place_edit_;  ///< the placement fields (the document's unless dragged)
  bool placing_ = false;
  bool cull_ = false, lod_ = true, auto_cull_ = true;
  struct DrawKey {
    std::uint64_t version = ~std::uint64_t(0);
    int w = 0, h = 0;
    bool cull = false, lod = true, auto_cull = true;
    studio::HsvStep hsv;  ///< a slider being dragged changes it before its action
    const void* geometry = nullptr;
    const void* edited = nullptr;
    bool operator==(const DrawKey&) const = default;
  };
  DrawKey drawn_;  ///< what the framebuffer holds
};

}  // namespace chiaro::studio_app
