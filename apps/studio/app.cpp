#include "app.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <filesystem>
#include <chrono>
#include <set>
#include <sstream>
#include <thread>

#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "chiaro/core/parameters.h"
#include "chiaro/pattern/coverage.h"

namespace chiaro::studio_app {

using nlohmann::json;

namespace {

constexpr float kGuideOverLight = 150.0f / 255.0f;  ///< the guide's opacity over the light view

const char* kTabNames[] = {"guide", "optimise", "parameters", "leaves", "soft", "breeze", "material", "shot"};
const char* kToolNames[] = {"select", "box", "lasso", "move", "add", "region_box", "region_brush"};
const char* kToolLabels[] = {"Select (click)", "Box select", "Lasso select", "Move (drag)",
                             "Add leaf (click)", "Region: box", "Region: brush"};

double now_s() { return glfwGetTime(); }

ImU32 rgba(int r, int g, int b, int a = 255) { return IM_COL32(r, g, b, a); }

bool point_in_polygon(double x, double y, const std::vector<std::array<double, 2>>& poly) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const double xi = poly[i][0], yi = poly[i][1], xj = poly[j][0], yj = poly[j][1];
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) in = !in;
  }
  return in;
}

std::string hex_colour(const Rgb& c) {
  char buf[16];
  auto b = [](float v) { return int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", b(c[0]), b(c[1]), b(c[2]));
  return buf;
}

/// One row of a parameter table as an input field; `key` is "section.name". Returns the new
/// value when the user entered one (Enter applies; validated by the model as in the file).
std::optional<json> param_field(const ParamSpec& spec, const json& value) {
  const char* label = spec.name.data();  // the table's names are string literals
  if (value.is_null()) {
    ImGui::TextDisabled("%s: -", label);
    return std::nullopt;
  }
  switch (spec.type) {
    case ParamType::Int: {
      int v = value.get<int>();
      if (ImGui::InputInt(label, &v, 0, 0, ImGuiInputTextFlags_EnterReturnsTrue)) return json(v);
      break;
    }
    case ParamType::Seed: {
      double v = double(value.get<std::uint64_t>());
      if (ImGui::InputDouble(label, &v, 0, 0, "%.0f", ImGuiInputTextFlags_EnterReturnsTrue) && v >= 0)
        return json(std::uint64_t(v));
      break;
    }
    case ParamType::Double: {
      double v = value.get<double>();
      if (ImGui::InputDouble(label, &v, 0.0, 0.0, "%.6g", ImGuiInputTextFlags_EnterReturnsTrue)) return json(v);
      break;
    }
    case ParamType::Bool: {
      bool v = value.get<bool>();
      if (ImGui::Checkbox(label, &v)) return json(v);
      break;
    }
    case ParamType::Choice: {
      const std::string cur = value.get<std::string>();
      std::optional<json> chosen;
      if (ImGui::BeginCombo(label, cur.c_str())) {
        for (std::string_view c : spec.choices) {
          const std::string option(c);
          if (ImGui::Selectable(option.c_str(), cur == option)) chosen = json(option);
        }
        ImGui::EndCombo();
      }
      return chosen;
    }
    case ParamType::Text:
      ImGui::TextDisabled("%s: %s", label, value.get<std::string>().c_str());
      break;
  }
  return std::nullopt;
}

/// The range and unit of a row, as the tables' last column shows them.
std::string range_and_unit(const ParamSpec& spec) {
  std::string out = spec.range_text();
  if (!spec.unit.empty()) out += (out.empty() ? "" : " ") + std::string(spec.unit);
  return out;
}

/// The rows of a section's parameter table (the registry: parameters.h) as input fields in
/// a table of two columns, the field and its range and unit; the doc line is the field's
/// tooltip. `value_of(row)` gives a row's value (ParamTable::value_of for the generic rows,
/// the caller's for keys read by hand; null shows "-"); an entered value is applied as the
/// action {"do": "set", "key": "section.name", "value": v} through `edit`.
template <class S, class ValueOf, class Edit>
void param_table(const ParamTable<S>& table, const ValueOf& value_of, const Edit& edit) {
  const std::string id = "##" + std::string(table.specs().empty() ? "" : table.specs()[0].section);
  if (!ImGui::BeginTable(id.c_str(), 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) return;
  ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthStretch, 0.6f);
  ImGui::TableSetupColumn("range", ImGuiTableColumnFlags_WidthStretch, 0.4f);
  for (const auto& row : table.rows()) {
    const ParamSpec& spec = row.spec;
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::PushID(spec.name.data());
    ImGui::SetNextItemWidth(120.0f);
    if (const auto v = param_field(spec, value_of(row))) {
      edit(json{{"do", "set"}, {"key", std::string(spec.section) + "." + std::string(spec.name)}, {"value", *v}});
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", std::string(spec.doc).c_str());
    ImGui::TableSetColumnIndex(1);
    ImGui::TextDisabled("%s", range_and_unit(spec).c_str());
    ImGui::PopID();
  }
  ImGui::EndTable();
}

/// A numeric field that applies on Enter: returns true with the new value in `v`.
bool input_double(const char* label, double& v) {
  return ImGui::InputDouble(label, &v, 0.0, 0.0, "%.6g", ImGuiInputTextFlags_EnterReturnsTrue);
}

}  // namespace

App::App(studio::Studio& studio, ExecutionContext& context, bool replay)
    : studio_(studio), context_(context), replay_(replay), soft_(context), breeze_(context) {
  material_ = std::make_unique<MaterialView>(studio_, [this](const json& a) { submit(a); });
  shot_view_ = std::make_unique<ShotView>();
  guide_path_ = "";
}

App::~App() = default;

// --- actions --------------------------------------------------------------------------------

void App::submit(const json& action) {
  try {
    studio_.submit(action);
    message_.clear();
  } catch (const std::exception& e) {
    message_ = e.what();
  }
}

void App::edit(const json& action) {
  if (doc_.run == studio::RunState::Running) submit(json{{"do", "pause"}});
  submit(action);
}

json App::ids_json() const { return json(doc_.selection); }

void App::start_or_toggle() {
  switch (doc_.run) {
    case studio::RunState::Running: submit(json{{"do", "pause"}}); break;
    case studio::RunState::Paused: submit(json{{"do", "resume"}}); break;
    case studio::RunState::Idle:
      submit(json{{"do", "start"}, {"fresh", doc_.pattern.instances.empty()}, {"region", false}});
      break;
  }
}

void App::reoptimise_region() {
  if (doc_.region.empty()) {
    message_ = "no region: paint one with the region tools (Leaves tab)";
    return;
  }
  if (doc_.run != studio::RunState::Idle) submit(json{{"do", "stop"}});
  submit(json{{"do", "start"}, {"fresh", false}, {"region", true}});
}

void App::select_all() {
  std::vector<std::uint32_t> all(doc_.pattern.instances.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = std::uint32_t(i);
  edit(json{{"do", "select"}, {"ids", all}});
}

void App::request_close() {
  studio_.flush();  // an edit submitted this frame counts
  refresh();
  if (doc_.unsaved && !replay_)
    ask_close_ = true;
  else
    exit_ = true;
}

bool App::animating() const {
  return doc_.run == studio::RunState::Running || soft_.busy() || breeze_playing_ || dragging_ ||
         (tab_ == Tab::Material && material_->animating());
}

void App::apply_view(const json& view) {
  chiaro::studio::check_view_action(view);  // the keys and names the model checks in every mode
  for (const auto& [key, value] : view.items()) {
    if (key == "do" || key == "iteration") continue;
    auto pick = [&](const char* const* names, int n) {
      const std::string v = value.get<std::string>();
      for (int i = 0; i < n; ++i)
        if (v == names[i]) return i;
      throw Error("view: unknown " + key + " \"" + v + "\"");
    };
    if (key == "tab") {
      tab_ = Tab(pick(kTabNames, 8));
      tab_forced_ = true;
    } else if (key == "tool") {
      tool_ = Tool(pick(kToolNames, 7));
    } else if (key == "brush") {
      const char* b[] = {"white", "black", "grey"};
      brush_ = pick(b, 3);
    } else if (key == "mask") {
      show_mask_ = value.get<bool>();
      overlay_dirty_ = true;
    } else if (key == "outlines") {
      show_outlines_ = value.get<bool>();
      overlay_dirty_ = true;
    } else if (key == "play") {  // the breeze
      breeze_playing_ = value.get<bool>();
      if (breeze_playing_) breeze_version_ = ~std::uint64_t(0);
      else breeze_.stop();
    } else if (key == "breeze_on_canvas") {
      breeze_on_canvas_ = value.get<bool>();
    } else if (key == "soft_on_canvas") {
      soft_on_canvas_ = value.get<bool>();
    } else if (key == "size") {
      brush_size_ = value.get<float>();
    } else if (key == "softness") {
      brush_softness_ = value.get<float>();
    } else if (key == "grey") {
      grey_ = value.get<float>();
    } else if (key == "painting") {  // the Shot tab: the painting over the lit shot
      show_painting_ = value.get<bool>();
    } else if (key == "level_of_detail") {  // the material viewport's shortcuts
      material_->set_lod(value.get<bool>());
    } else if (key == "auto_cull") {
      material_->set_auto_cull(value.get<bool>());
    } else if (key == "cull_all") {
      material_->set_cull(value.get<bool>());
    } else {
      throw Error("view: unknown key \"" + key + "\"");
    }
  }
}

// --- document and textures ------------------------------------------------------------------

void App::refresh() {
  material_->refresh();
  if (studio_.snapshot(doc_) || seen_version_ != doc_.version) {
    seen_version_ = doc_.version;
    // Upload and rebuild only what changed: during a run the guide stays and only the
    // mask moves (a snapshot a frame; comparing the mask is far cheaper than re-uploading).
    auto same = [](const Image& a, const Image& b) {
      return a.width == b.width && a.height == b.height && a.channels == b.channels && a.pixels == b.pixels;
    };
    if (doc_.images_version != shown_images_ || !canvas_tex_.valid()) {  // the guide, region or light view
      shown_images_ = doc_.images_version;
      overlay_dirty_ = true;
    }
    if (!same(doc_.mask, shown_mask_)) {
      shown_mask_ = doc_.mask;
      overlay_dirty_ = true;
    }
    if (doc_.selection != shown_selection_ || doc_.pattern.instances != shown_instances_) {
      shown_selection_ = doc_.selection;
      shown_instances_ = doc_.pattern.instances;
      overlay_dirty_ = true;
    }
  }
  if (tab_ == Tab::Shot) shot_view_->refresh(doc_);  // the mask alone while a run goes
  if (overlay_dirty_ && tab_ != Tab::Shot) {  // (the Shot tab does not show the guide's canvas)
    rebuild_overlay();
    rebuild_selection();
    overlay_dirty_ = false;
  }
  // soft preview: latest wins, only while someone looks at it
  if ((tab_ == Tab::Soft || soft_on_canvas_) && soft_requested_ != doc_.version && !doc_.guide.empty()) {
    const int side = 1024;
    const int w = doc_.guide.width >= doc_.guide.height ? side : std::max(1, side * doc_.guide.width / doc_.guide.height);
    const int h = doc_.guide.width >= doc_.guide.height ? std::max(1, side * doc_.guide.height / doc_.guide.width) : side;
    soft_.request(doc_.version, doc_.pattern, doc_.soften, w, h);
    soft_requested_ = doc_.version;
  }
  SoftPreview::Result r;
  if (soft_.take(r)) {
    soft_seconds_ = r.seconds;
    soft_error_ = r.error;
    if (!r.mask.empty()) soft_tex_.upload(r.mask, true);
  }
  // breeze: restart on a change of the pattern or [motion] (not while a run moves them)
  if (breeze_playing_) {
    if (breeze_version_ == ~std::uint64_t(0) ||
        (breeze_version_ != doc_.version && doc_.run != studio::RunState::Running)) {
      const int w = 512, h = std::max(1, 512 * std::max(1, doc_.guide.height) / std::max(1, doc_.guide.width));
      breeze_.start(doc_.pattern, doc_.motion, w, h);
      breeze_version_ = doc_.version;
      breeze_next_ = now_s();
      breeze_window_t_ = breeze_next_;
      breeze_window_n_ = 0;
    }
    const double t = now_s();
    const double period = 1.0 / std::max(1e-3, doc_.motion.fps);
    if (t >= breeze_next_) {
      BreezePlayer::Frame f;
      if (breeze_.pop(f)) {
        breeze_tex_.upload(f.mask);
        breeze_frame_ = f.number;
        if (breeze_shown_.size() < 100000) breeze_shown_.push_back(f.number);
        ++breeze_window_n_;
        breeze_next_ += period;
        if (breeze_next_ < t - period) breeze_next_ = t + period;  // fell behind: no catching up
      }
    }
    if (t - breeze_window_t_ >= 1.0) {
      breeze_fps_ = breeze_window_n_ / (t - breeze_window_t_);
      breeze_window_t_ = t;
      breeze_window_n_ = 0;
    }
  }
}

bool App::guide_to_screen(double x, double y, float& sx, float& sy) const {
  if (tab_ == Tab::Material) return material_->to_screen(x, y, sx, sy);  // viewport pixels
  if (canvas_scale_ <= 0) return false;
  sx = float(canvas_ox_ + x * canvas_scale_);
  sy = float(canvas_oy_ + y * canvas_scale_);
  return true;
}

void App::settle(double timeout_s) {
  const double t0 = now_s();
  refresh();
  while (soft_.busy() && now_s() - t0 < timeout_s) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  refresh();
}

void App::ensure_ids() {
  if (ids_version_ == doc_.version) return;
  const int w = doc_.guide.width, h = doc_.guide.height;
  if (w <= 0 || h <= 0 || doc_.pattern.instances.empty() || doc_.pattern.shapes.empty()) {
    ids_.assign(std::size_t(std::max(0, w)) * std::max(0, h), -1);
  } else {
    PlaneFrame frame{w, h, doc_.params.shape_size, doc_.params.wrap};
    try {
      ids_ = render_ids(doc_.pattern.shapes, doc_.pattern.instances, frame);
    } catch (const std::exception& e) {
      message_ = e.what();
      ids_.assign(std::size_t(w) * h, -1);
    }
  }
  ids_version_ = doc_.version;
}

int App::id_at(double px, double py) {
  ensure_ids();
  const int w = doc_.guide.width, h = doc_.guide.height;
  const int x = int(std::floor(px)), y = int(std::floor(py));
  if (x < 0 || y < 0 || x >= w || y >= h || ids_.empty()) return -1;
  return ids_[std::size_t(y) * w + x];
}

void App::rebuild_overlay() {
  const int w = doc_.guide.width, h = doc_.guide.height;
  if (w <= 0 || h <= 0) {
    canvas_tex_.clear();
    return;
  }
  std::vector<std::uint8_t> px(std::size_t(w) * h * 4, 0);
  const bool mask_ok = show_mask_ && doc_.mask.width == w && doc_.mask.height == h;
  const bool region_ok = doc_.region.width == w && doc_.region.height == h;
  const bool outlines = show_outlines_ && tab_ == Tab::Leaves && doc_.run != studio::RunState::Running;
  if (outlines) ensure_ids();
  const Image& lv = doc_.lightview;
  const bool lightview = !lv.empty();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &px[(std::size_t(y) * w + x) * 4];
      float r = 0, g = 0, b = 0, a = 0;
      auto over = [&](float cr, float cg, float cb, float ca) {  // "over" compositing
        r = cr * ca + r * (1 - ca);
        g = cg * ca + g * (1 - ca);
        b = cb * ca + b * (1 - ca);
        a = ca + a * (1 - ca);
      };
      if (mask_ok) {
        const float shadow = 1.0f - std::clamp(doc_.mask.at(x, y), 0.0f, 1.0f);
        if (shadow > 0) over(0.05f, 0.12f, 0.35f, 0.6f * shadow);
      }
      if (region_ok && doc_.region.at(x, y) > 0) over(1.0f, 0.55f, 0.0f, 0.3f);
      if (outlines && !ids_.empty()) {
        const std::int32_t id = ids_[std::size_t(y) * w + x];
        const bool edge = id >= 0 && ((x + 1 < w && ids_[std::size_t(y) * w + x + 1] != id) ||
                                      (y + 1 < h && ids_[std::size_t(y + 1) * w + x] != id) ||
                                      (x > 0 && ids_[std::size_t(y) * w + x - 1] != id) ||
                                      (y > 0 && ids_[std::size_t(y - 1) * w + x] != id));
        if (edge) {
          if (std::size_t(id) < doc_.pattern.instances.size() && doc_.pattern.instances[id].locked)
            over(0.3f, 0.9f, 1.0f, 1.0f);  // locked: cyan
          else
            over(0.2f, 0.85f, 0.4f, 0.8f);
        }
      }
      // the guide (over the light view, when there is one), then the overlay over it
      float base[3];
      const float v = std::clamp(doc_.guide.at(x, y), 0.0f, 1.0f);
      if (lightview) {
        const int lx = std::min(lv.width - 1, x * lv.width / w);
        const int ly = std::min(lv.height - 1, y * lv.height / h);
        for (int c = 0; c < 3; ++c) {
          const float l = std::clamp(lv.at(lx, ly, lv.channels >= 3 ? c : 0), 0.0f, 1.0f);
          base[c] = kGuideOverLight * v + (1.0f - kGuideOverLight) * l;
        }
      } else {
        base[0] = base[1] = base[2] = v;
      }
      const float out[3] = {r + base[0] * (1 - a), g + base[1] * (1 - a), b + base[2] * (1 - a)};
      for (int c = 0; c < 3; ++c) p[c] = std::uint8_t(std::clamp(out[c], 0.0f, 1.0f) * 255.0f + 0.5f);
      p[3] = 255;
    }
  canvas_tex_.upload(w, h, px.data());
}

void App::rebuild_selection() {
  const int w = doc_.guide.width, h = doc_.guide.height;
  if (doc_.selection.empty() || w <= 0 || h <= 0) {
    selection_tex_.clear();
    return;
  }
  ensure_ids();
  std::vector<char> sel(doc_.pattern.instances.size(), 0);
  for (std::uint32_t i : doc_.selection)
    if (i < sel.size()) sel[i] = 1;
  auto selected = [&](int x, int y) {
    const std::int32_t id = ids_[std::size_t(y) * w + x];
    return id >= 0 && std::size_t(id) < sel.size() && sel[id];
  };
  std::vector<std::uint8_t> px(std::size_t(w) * h * 4, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!selected(x, y)) continue;
      const bool edge = x == 0 || y == 0 || x + 1 == w || y + 1 == h || !selected(x + 1, y) || !selected(x - 1, y) ||
                        !selected(x, y + 1) || !selected(x, y - 1);
      std::uint8_t* p = &px[(std::size_t(y) * w + x) * 4];
      p[0] = 255;
      p[1] = edge ? 255 : 210;
      p[2] = edge ? 255 : 0;
      p[3] = edge ? 255 : 150;
    }
  selection_tex_.upload(w, h, px.data());
}

// --- the frame -------------------------------------------------------------------------------

void App::frame(int w, int h) {
  widgets_.clear();
  shortcuts();
  menu_bar();
  const float menu_h = ImGui::GetFrameHeight();
  const float status_h = ImGui::GetFrameHeight() + 6.0f;
  const float panel_w = 420.0f;
  const float body_h = float(h) - menu_h - status_h;

  const ImGuiWindowFlags fixed = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus;
  ImGui::SetNextWindowPos(ImVec2(0, menu_h));
  ImGui::SetNextWindowSize(ImVec2(float(w) - panel_w, body_h));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  // No background: the GL clear colour is the canvas's (kCanvasGrey), one layer less to fill.
  ImGui::Begin("##canvas", nullptr,
               fixed | ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoBackground);
  if (tab_ == Tab::Material) material_->viewport(float(w) - panel_w, body_h);
  else if (tab_ == Tab::Shot) shot_canvas(float(w) - panel_w, body_h);
  else canvas(float(w) - panel_w, body_h);
  ImGui::End();
  ImGui::PopStyleVar();

  ImGui::SetNextWindowPos(ImVec2(float(w) - panel_w, menu_h));
  ImGui::SetNextWindowSize(ImVec2(panel_w, body_h));
  ImGui::Begin("##panel", nullptr, fixed & ~ImGuiWindowFlags_NoScrollbar);  // a scrollbar when a tab overflows
  panel(panel_w, body_h);
  ImGui::End();

  ImGui::SetNextWindowPos(ImVec2(0, float(h) - status_h));
  ImGui::SetNextWindowSize(ImVec2(float(w), status_h));
  ImGui::Begin("##status", nullptr, fixed);
  status_line();
  ImGui::End();

  close_modal();
  open_guide_modal();
}

void App::shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  if (tab_ == Tab::Material) {
    material_->shortcuts();
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) request_close();
    return;
  }
  const bool ctrl = io.KeyCtrl, shift = io.KeyShift;
  auto pressed = [](int key) { return ImGui::IsKeyPressed(key, false); };
  if (ctrl && pressed(GLFW_KEY_S)) submit(json{{"do", "save"}});
  if (ctrl && pressed(GLFW_KEY_Q)) request_close();
  if (ctrl && !shift && pressed(GLFW_KEY_Z)) edit(json{{"do", "undo"}});
  if ((ctrl && shift && pressed(GLFW_KEY_Z)) || (ctrl && pressed(GLFW_KEY_Y))) edit(json{{"do", "redo"}});
  if (ctrl && pressed(GLFW_KEY_D) && !doc_.selection.empty())
    edit(json{{"do", "duplicate"}, {"ids", ids_json()}, {"dx", 0.02}, {"dy", 0.02}});
  if (ctrl && pressed(GLFW_KEY_A)) select_all();
  if (ctrl) return;
  if (pressed(GLFW_KEY_DELETE) && !doc_.selection.empty()) edit(json{{"do", "delete"}, {"ids", ids_json()}});
  if (pressed(GLFW_KEY_L) && !doc_.selection.empty())
    edit(json{{"do", "set_leaf"}, {"ids", ids_json()}, {"locked", true}});
  if (pressed(GLFW_KEY_SPACE)) start_or_toggle();
  if (pressed(GLFW_KEY_ESCAPE) && doc_.run != studio::RunState::Idle) submit(json{{"do", "stop"}});
  if (pressed(GLFW_KEY_R)) reoptimise_region();
}

void App::menu_bar() {
  if (!ImGui::BeginMainMenuBar()) return;
  const bool has_sel = !doc_.selection.empty();
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("New"))
      edit(json{{"do", "new"}, {"width", doc_.params.width}, {"height", doc_.guide.height > 0 ? doc_.guide.height : 512},
                {"value", 0.5}});
    if (ImGui::MenuItem("Open guide image...")) ask_open_guide_ = true;
    if (ImGui::MenuItem("Save", "Ctrl+S")) submit(json{{"do", "save"}});
    if (ImGui::BeginMenu("Export")) {
      for (const char* what : {"pattern", "mask", "soft", "frames", "video"})
        if (ImGui::MenuItem(what)) submit(json{{"do", "export"}, {"what", what}});
      ImGui::EndMenu();
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) request_close();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    if (ImGui::MenuItem("Undo", "Ctrl+Z", false, doc_.can_undo)) edit(json{{"do", "undo"}});
    if (ImGui::MenuItem("Redo", "Ctrl+Shift+Z / Ctrl+Y", false, doc_.can_redo)) edit(json{{"do", "redo"}});
    ImGui::Separator();
    if (ImGui::MenuItem("Delete", "Del", false, has_sel)) edit(json{{"do", "delete"}, {"ids", ids_json()}});
    if (ImGui::MenuItem("Duplicate", "Ctrl+D", false, has_sel))
      edit(json{{"do", "duplicate"}, {"ids", ids_json()}, {"dx", 0.02}, {"dy", 0.02}});
    if (ImGui::MenuItem("Select all", "Ctrl+A")) select_all();
    if (ImGui::MenuItem("Lock", "L", false, has_sel))
      edit(json{{"do", "set_leaf"}, {"ids", ids_json()}, {"locked", true}});
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Optimise")) {
    const char* label = doc_.run == studio::RunState::Running ? "Pause"
                        : doc_.run == studio::RunState::Paused ? "Resume"
                                                                : "Start";
    if (ImGui::MenuItem(label, "Space")) start_or_toggle();
    if (ImGui::MenuItem("Stop", "Esc", false, doc_.run != studio::RunState::Idle)) submit(json{{"do", "stop"}});
    if (ImGui::MenuItem("Re-optimise region", "R", false, !doc_.region.empty())) reoptimise_region();
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

void App::canvas(float cw, float ch) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const int gw = doc_.guide.width, gh = doc_.guide.height;
  ImGui::InvisibleButton("##canvas_area", ImVec2(cw, ch));
  const bool hovered = ImGui::IsItemHovered();
  if (gw <= 0 || gh <= 0) {
    dl->AddText(ImVec2(p0.x + 20, p0.y + 20), rgba(220, 220, 220), "no guide");
    return;
  }
  const float margin = 16.0f;
  const float scale = std::min((cw - 2 * margin) / float(gw), (ch - 2 * margin) / float(gh));
  const float iw = float(gw) * scale, ih = float(gh) * scale;
  const float ox = std::floor(p0.x + (cw - iw) * 0.5f), oy = std::floor(p0.y + (ch - ih) * 0.5f);
  const ImVec2 a(ox, oy), b(ox + iw, oy + ih);

  const bool show_soft = soft_on_canvas_ && soft_tex_.valid();
  const bool show_breeze = breeze_on_canvas_ && breeze_playing_ && breeze_tex_.valid();
  if (show_breeze) {
    dl->AddImage(breeze_tex_.imgui_id(), a, b);
  } else if (show_soft) {
    dl->AddImage(soft_tex_.imgui_id(), a, b);
  } else {
    // one opaque quad: the guide, the light view and the overlays are composited on the CPU
    // (rebuild_overlay) — llvmpipe's fill rate is what limits the frame rate
    if (canvas_tex_.valid()) dl->AddImage(canvas_tex_.imgui_id(), a, b);
  }
  if (selection_tex_.valid()) {
    ImVec2 off(0, 0);
    if (dragging_ && tool_ == Tool::Move && tab_ == Tab::Leaves)
      off = ImVec2(float((drag_x1_ - drag_x0_) * scale), float((drag_y1_ - drag_y0_) * scale));
    dl->AddImage(selection_tex_.imgui_id(), ImVec2(a.x + off.x, a.y + off.y), ImVec2(b.x + off.x, b.y + off.y));
  }
  dl->AddRect(ImVec2(a.x - 1, a.y - 1), ImVec2(b.x + 1, b.y + 1), rgba(90, 90, 100));

  canvas_ox_ = ox;
  canvas_oy_ = oy;
  canvas_scale_ = scale;
  canvas_input(ox, oy, scale, hovered);

  // live previews of the drag
  auto to_screen = [&](double x, double y) { return ImVec2(float(ox + x * scale), float(oy + y * scale)); };
  if (dragging_) {
    if (tab_ == Tab::Guide || (tab_ == Tab::Leaves && (tool_ == Tool::RegionBrush || tool_ == Tool::Lasso))) {
      std::vector<ImVec2> pts;
      for (const auto& p : drag_points_) pts.push_back(to_screen(p[0], p[1]));
      ImU32 col;
      float thick = float(brush_size_ * scale);
      if (tab_ == Tab::Guide) {
        const int v = brush_ == 0 ? 255 : brush_ == 1 ? 0 : int(std::lround(grey_ * 255));
        col = rgba(v, v, v, 200);
      } else if (tool_ == Tool::RegionBrush) {
        col = rgba(255, 140, 0, 110);
      } else {
        col = rgba(255, 230, 0, 255);
        thick = 1.5f;
      }
      if (pts.size() == 1) {
        dl->AddCircleFilled(pts[0], std::max(1.0f, thick * 0.5f), col);
      } else if (pts.size() > 1) {
        dl->AddPolyline(pts.data(), int(pts.size()), col, tool_ == Tool::Lasso && tab_ == Tab::Leaves, thick);
        if (thick > 3) {
          dl->AddCircleFilled(pts.front(), thick * 0.5f, col);
          dl->AddCircleFilled(pts.back(), thick * 0.5f, col);
        }
      }
    } else if (tab_ == Tab::Leaves && (tool_ == Tool::Box || tool_ == Tool::RegionBox)) {
      const ImVec2 q0 = to_screen(std::min(drag_x0_, drag_x1_), std::min(drag_y0_, drag_y1_));
      const ImVec2 q1 = to_screen(std::max(drag_x0_, drag_x1_), std::max(drag_y0_, drag_y1_));
      const ImU32 col = tool_ == Tool::Box ? rgba(255, 230, 0) : rgba(255, 140, 0);
      dl->AddRectFilled(q0, q1, tool_ == Tool::Box ? rgba(255, 230, 0, 40) : rgba(255, 140, 0, 60));
      dl->AddRect(q0, q1, col, 0.0f, 0, 1.5f);
    }
  }
  // brush cursor
  const bool mouse = !(ImGui::GetIO().ConfigFlags & ImGuiConfigFlags_NoMouse);
  if (mouse && hovered && (tab_ == Tab::Guide || (tab_ == Tab::Leaves && tool_ == Tool::RegionBrush)))
    dl->AddCircle(ImGui::GetIO().MousePos, float(brush_size_ * scale * 0.5f), rgba(255, 80, 80, 200), 32, 1.0f);
}

void App::shot_canvas(float cw, float ch) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const int sw = doc_.shot_width, sh = doc_.shot_height;
  ImGui::InvisibleButton("##canvas_area", ImVec2(cw, ch));
  const bool hovered = ImGui::IsItemHovered();
  if (!doc_.shot_open || sw <= 0 || sh <= 0) {
    dl->AddText(ImVec2(p0.x + 20, p0.y + 20), rgba(220, 220, 220),
                "no shot: open one in the Shot tab (a camera of the project's scene.toml)");
    canvas_scale_ = 0;
    return;
  }
  const float margin = 16.0f;
  const float scale = std::min((cw - 2 * margin) / float(sw), (ch - 2 * margin) / float(sh));
  const float iw = float(sw) * scale, ih = float(sh) * scale;
  const float ox = std::floor(p0.x + (cw - iw) * 0.5f), oy = std::floor(p0.y + (ch - ih) * 0.5f);
  const ImVec2 a(ox, oy), b(ox + iw, oy + ih);
  const unsigned lit = shot_view_->draw(show_painting_ ? painting_opacity_ : 0.0f);
  if (lit != 0) {
    // the framebuffer's row 0 is the bottom: flip v
    dl->AddImage(reinterpret_cast<void*>(static_cast<std::uintptr_t>(lit)), a, b, ImVec2(0, 1), ImVec2(1, 0));
  } else {
    if (shot_paint_images_ != doc_.images_version) {
      shot_paint_tex_.upload(doc_.shot_painting, true);
      shot_paint_images_ = doc_.images_version;
    }
    if (shot_paint_tex_.valid()) dl->AddImage(shot_paint_tex_.imgui_id(), a, b);
    dl->AddText(ImVec2(a.x + 8, a.y + 6), rgba(255, 210, 120), "the painting (Render the shot to see it lit)");
  }
  dl->AddRect(ImVec2(a.x - 1, a.y - 1), ImVec2(b.x + 1, b.y + 1), rgba(90, 90, 100));
  canvas_ox_ = ox;
  canvas_oy_ = oy;
  canvas_scale_ = scale;
  canvas_input(ox, oy, scale, hovered);
  if (dragging_ && !drag_points_.empty()) {  // the stroke being drawn
    std::vector<ImVec2> pts;
    for (const auto& p : drag_points_) pts.push_back(ImVec2(float(ox + p[0] * scale), float(oy + p[1] * scale)));
    const int v = brush_ == 0 ? 255 : brush_ == 1 ? 0 : int(std::lround(grey_ * 255));
    const float thick = float(brush_size_ * scale);
    if (pts.size() == 1) dl->AddCircleFilled(pts[0], std::max(1.0f, thick * 0.5f), rgba(v, v, v, 200));
    else dl->AddPolyline(pts.data(), int(pts.size()), rgba(v, v, v, 200), 0, thick);
  }
  const bool mouse = !(ImGui::GetIO().ConfigFlags & ImGuiConfigFlags_NoMouse);
  if (mouse && hovered)
    dl->AddCircle(ImGui::GetIO().MousePos, float(brush_size_ * scale * 0.5f), rgba(255, 80, 80, 200), 32, 1.0f);
}

void App::tab_shot() {
  ImGui::TextWrapped("Paint the camera's view: white = sun, black = shade. The optimiser fits the pattern "
                     "through the pull-back, and the canvas shows the lit shot live.");
  ImGui::InputTextWithHint("Scene", "built-in scene", &shot_scene_);
  ImGui::InputTextWithHint("Camera", "the scene's default", &shot_camera_);
  ImGui::SetNextItemWidth(160);
  ImGui::InputInt2("Size (0 0: render.size)", shot_size_);
  if (ImGui::Button("Open the shot")) {
    json a{{"do", "shot_open"}, {"scene", shot_scene_}, {"camera", shot_camera_}};
    if (shot_size_[0] > 0 && shot_size_[1] > 0) a["size"] = {shot_size_[0], shot_size_[1]};
    edit(a);
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(!doc_.shot_open);
  if (ImGui::Button("Render the shot")) edit(json{{"do", "shot_render"}});
  ImGui::EndDisabled();
  if (doc_.shot_open)
    ImGui::Text("camera %s, %d x %d; guide %d x %d", doc_.shot_camera.c_str(), doc_.shot_width, doc_.shot_height,
                doc_.guide.width, doc_.guide.height);
  ImGui::Separator();
  const double value = brush_controls("White (sun)");
  ImGui::BeginDisabled(!doc_.shot_open);
  if (ImGui::Button("Fill with the brush's value")) submit(json{{"do", "shot_fill"}, {"value", value}});
  ImGui::SameLine();
  if (ImGui::Button("Clear")) submit(json{{"do", "shot_clear"}});
  ImGui::EndDisabled();
  ImGui::Checkbox("Show the painting over the shot", &show_painting_);
  if (show_painting_) ImGui::SliderFloat("Opacity", &painting_opacity_, 0.0f, 1.0f, "%.2f");
  ImGui::Separator();
  using studio::RunState;
  if (ImGui::Button(doc_.run == RunState::Running ? "Pause" : doc_.run == RunState::Paused ? "Resume" : "Optimise"))
    start_or_toggle();
  ImGui::SameLine();
  ImGui::BeginDisabled(doc_.run == RunState::Idle);
  if (ImGui::Button("Stop")) submit(json{{"do", "stop"}});
  ImGui::EndDisabled();
  if (!doc_.history.empty()) ImGui::Text("iteration %d, z = %.4f", doc_.pattern.iterations, doc_.pattern.z);
}

void App::canvas_input(float ox, float oy, float scale, bool hovered) {
  const ImGuiIO& io = ImGui::GetIO();
  const double gx = (io.MousePos.x - ox) / scale, gy = (io.MousePos.y - oy) / scale;
  const bool shot = tab_ == Tab::Shot;  // camera-image pixels: shot_stroke
  const bool paints = tab_ == Tab::Guide || shot;
  const bool leaves = tab_ == Tab::Leaves;
  if (!paints && !leaves) return;
  const int gw = shot ? doc_.shot_width : doc_.guide.width, gh = shot ? doc_.shot_height : doc_.guide.height;

  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    dragging_ = true;
    drag_points_.assign(1, {gx, gy});
    drag_x0_ = drag_x1_ = gx;
    drag_y0_ = drag_y1_ = gy;
    if (leaves && tool_ == Tool::Move && doc_.selection.empty()) {  // grab the leaf under the cursor
      const int id = id_at(gx, gy);
      if (id >= 0) edit(json{{"do", "select"}, {"ids", {id}}});
    }
  }
  if (!dragging_) return;
  if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    drag_x1_ = gx;
    drag_y1_ = gy;
    const auto& last = drag_points_.back();
    if (std::hypot(gx - last[0], gy - last[1]) >= 1.0) drag_points_.push_back({gx, gy});
    return;
  }
  // released: one action
  dragging_ = false;
  const bool click = std::hypot(drag_x1_ - drag_x0_, drag_y1_ - drag_y0_) < 2.0 && drag_points_.size() <= 2;
  if (paints) {
    const double value = brush_ == 0 ? 1.0 : brush_ == 1 ? 0.0 : double(grey_);
    json stroke{{"do", shot ? "shot_stroke" : "stroke"},
                {"points", drag_points_},
                {"size", brush_size_},
                {"softness", brush_softness_},
                {"value", value}};
    if (!shot && live_touch_up_ && touch_up_iterations_ > 0) stroke["reoptimise"] = touch_up_iterations_;
    if (shot) submit(stroke);  // the run goes on with the new pull-back (as the guide's "fill" during a run)
    else edit(stroke);
    return;
  }
  auto centre_px = [&](const ShapeInstance& s) { return std::array<double, 2>{s.x * gw, s.y * gh}; };
  switch (tool_) {
    case Tool::Select: {
      const int id = id_at(drag_x0_, drag_y0_);
      std::set<std::uint32_t> ids;
      if (io.KeyShift) ids.insert(doc_.selection.begin(), doc_.selection.end());
      if (id >= 0) {
        if (io.KeyShift && ids.count(std::uint32_t(id)))
          ids.erase(std::uint32_t(id));
        else
          ids.insert(std::uint32_t(id));
      }
      edit(json{{"do", "select"}, {"ids", std::vector<std::uint32_t>(ids.begin(), ids.end())}});
      break;
    }
    case Tool::Box:
    case Tool::Lasso: {
      std::vector<std::uint32_t> ids;
      if (io.KeyShift) ids = doc_.selection;
      const double x0 = std::min(drag_x0_, drag_x1_), x1 = std::max(drag_x0_, drag_x1_);
      const double y0 = std::min(drag_y0_, drag_y1_), y1 = std::max(drag_y0_, drag_y1_);
      for (std::size_t i = 0; i < doc_.pattern.instances.size(); ++i) {
        const auto c = centre_px(doc_.pattern.instances[i]);
        const bool in = tool_ == Tool::Box ? (c[0] >= x0 && c[0] <= x1 && c[1] >= y0 && c[1] <= y1)
                                           : (drag_points_.size() >= 3 && point_in_polygon(c[0], c[1], drag_points_));
        if (in) ids.push_back(std::uint32_t(i));
      }
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      edit(json{{"do", "select"}, {"ids", ids}});
      break;
    }
    case Tool::Move:
      if (!click && !doc_.selection.empty())
        edit(json{{"do", "move"},
                  {"ids", ids_json()},
                  {"dx", (drag_x1_ - drag_x0_) / gw},
                  {"dy", (drag_y1_ - drag_y0_) / gh}});
      break;
    case Tool::Add:
      edit(json{{"do", "add"}, {"x", drag_x0_ / gw}, {"y", drag_y0_ / gh}});
      break;
    case Tool::RegionBox:
      if (!click)
        edit(json{{"do", "region_rect"},
                  {"rect",
                   {std::min(drag_x0_, drag_x1_), std::min(drag_y0_, drag_y1_), std::max(drag_x0_, drag_x1_),
                    std::max(drag_y0_, drag_y1_)}}});
      break;
    case Tool::RegionBrush:
      edit(json{{"do", "region_stroke"}, {"points", drag_points_}, {"size", brush_size_}});
      break;
  }
}

void App::panel(float, float) {
  if (!ImGui::BeginTabBar("##tabs")) return;
  const char* labels[] = {"Guide", "Optimise", "Parameters", "Leaves", "Soft", "Breeze", "Material", "Shot"};
  for (int i = 0; i < 8; ++i) {
    const ImGuiTabItemFlags flags = (tab_forced_ && int(tab_) == i) ? ImGuiTabItemFlags_SetSelected : 0;
    if (ImGui::BeginTabItem(labels[i], nullptr, flags)) {
      if (!tab_forced_ && int(tab_) != i) {
        tab_ = Tab(i);
        overlay_dirty_ = true;  // outlines belong to the Leaves tab
      }
      switch (Tab(i)) {
        case Tab::Guide: tab_guide(); break;
        case Tab::Optimise: tab_optimise(); break;
        case Tab::Parameters: tab_parameters(); break;
        case Tab::Leaves: tab_leaves(); break;
        case Tab::Soft: tab_soft(); break;
        case Tab::Breeze: tab_breeze(); break;
        case Tab::Material: material_->panel(); break;
        case Tab::Shot: tab_shot(); break;
      }
      ImGui::EndTabItem();
    }
  }
  if (tab_forced_) overlay_dirty_ = true;
  tab_forced_ = false;
  ImGui::EndTabBar();
}

double App::brush_controls(const char* white) {
  // The brush of the Guide and Shot tabs (one brush: the same size and softness in both).
  ImGui::TextUnformatted("Brush (drag on the canvas)");
  ImGui::RadioButton(white, &brush_, 0);
  ImGui::SameLine();
  ImGui::RadioButton("Black", &brush_, 1);
  ImGui::SameLine();
  ImGui::RadioButton("Grey", &brush_, 2);
  ImGui::SliderFloat("Size (px)", &brush_size_, 1.0f, 256.0f, "%.0f", ImGuiSliderFlags_Logarithmic);
  ImGui::SliderFloat("Softness", &brush_softness_, 0.0f, 1.0f, "%.2f");
  ImGui::SliderFloat("Grey level", &grey_, 0.0f, 1.0f, "%.2f");
  return brush_ == 0 ? 1.0 : brush_ == 1 ? 0.0 : double(grey_);
}

void App::tab_guide() {
  const double value = brush_controls("White (light)");
  if (ImGui::Button("Fill with the brush's value")) edit(json{{"do", "fill"}, {"value", value}});
  ImGui::Checkbox("Live: re-optimise under each stroke", &live_touch_up_);
  if (live_touch_up_) {
    ImGui::SetNextItemWidth(100);
    ImGui::InputInt("iterations", &touch_up_iterations_, 10, 100);
    touch_up_iterations_ = std::clamp(touch_up_iterations_, 1, 1000000);
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Load an image as the guide");
  ImGui::InputText("Path", &guide_path_);
  if (ImGui::Button("Load") && !guide_path_.empty()) edit(json{{"do", "load_guide"}, {"path", guide_path_}});
  ImGui::SameLine();
  if (ImGui::Button("Built-in ellipse")) edit(json{{"do", "load_guide"}, {"path", "builtin:ellipse"}});
  ImGui::Separator();
  ImGui::TextUnformatted("Paint over the scene seen from the sun (lightview.png)");
  ImGui::InputTextWithHint("Scene", "built-in scene", &scene_path_);
  if (ImGui::Button("Render the light view")) edit(json{{"do", "lightview"}, {"scene", scene_path_}});
  ImGui::Separator();
  ImGui::Checkbox("Show the mask", &show_mask_);
  if (ImGui::IsItemEdited()) overlay_dirty_ = true;
  ImGui::Text("Guide %d x %d%s", doc_.guide.width, doc_.guide.height,
              !doc_.lightview.empty() ? ", light view under it" : "");
  if (ImGui::Button("Save (guide.png, pattern.json, ...)")) submit(json{{"do", "save"}});
}

void App::tab_optimise() {
  using studio::RunState;
  const RunState run = doc_.run;
  ImGui::BeginDisabled(run == RunState::Running);
  if (ImGui::Button(run == RunState::Paused ? "Resume" : "Start")) start_or_toggle();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(run != RunState::Running);
  if (ImGui::Button("Pause")) submit(json{{"do", "pause"}});
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(run == RunState::Idle);
  if (ImGui::Button("Stop (Esc)")) submit(json{{"do", "stop"}});
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(run != RunState::Idle);
  if (ImGui::Button("Start fresh")) submit(json{{"do", "start"}, {"fresh", true}, {"region", false}});
  ImGui::EndDisabled();
  ImGui::BeginDisabled(doc_.region.empty());
  if (ImGui::Button("Re-optimise region (R)")) reoptimise_region();
  ImGui::SameLine();
  if (ImGui::Button("Clear region")) edit(json{{"do", "region_clear"}});
  ImGui::EndDisabled();
  ImGui::Separator();
  ImGui::TextUnformatted("z per iteration (Figure 3.10)");
  z_plot(ImGui::GetContentRegionAvail().x, 260.0f);
  if (!doc_.history.empty()) {
    const IterationStats& s = doc_.history.back();
    std::size_t rejected = 0;
    for (const auto& it : doc_.history) rejected += it.accepted ? 0 : 1;
    ImGui::Text("iteration %d: z %.6f (candidates %.6f .. %.6f)", s.iteration, s.z_reference, s.z_min, s.z_max);
    ImGui::Text("rejected %zu of %zu iterations", rejected, doc_.history.size());
  }
}

void App::z_plot(float w, float h) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::Dummy(ImVec2(w, h));
  const ImVec2 p1(p0.x + w, p0.y + h);
  dl->AddRectFilled(p0, p1, rgba(24, 24, 28));
  dl->AddRect(p0, p1, rgba(80, 80, 90));
  const auto& hist = doc_.history;
  if (hist.empty()) {
    dl->AddText(ImVec2(p0.x + 8, p0.y + 8), rgba(160, 160, 160), "no iterations yet: Start (Space)");
    return;
  }
  double lo = hist[0].z_min, hi = hist[0].z_max;
  for (const auto& s : hist) {
    lo = std::min({lo, s.z_min, s.z_reference});
    hi = std::max({hi, s.z_max, s.z_reference});
  }
  if (!(hi > lo)) hi = lo + 1e-6;
  const double pad = (hi - lo) * 0.05;
  lo -= pad;
  hi += pad;
  const float left = p0.x + 4, right = p1.x - 4, top = p0.y + 16, bottom = p1.y - 14;
  auto Y = [&](double z) { return float(bottom - (z - lo) / (hi - lo) * (bottom - top)); };
  const std::size_t n = hist.size();
  const std::size_t bins = std::max<std::size_t>(1, std::min<std::size_t>(n, std::size_t(right - left)));
  std::vector<ImVec2> ref;
  ref.reserve(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    const std::size_t i0 = b * n / bins, i1 = std::max(i0 + 1, (b + 1) * n / bins);
    double zmin = hist[i0].z_min, zmax = hist[i0].z_max;
    bool rejected = false;
    for (std::size_t i = i0; i < i1; ++i) {
      zmin = std::min(zmin, hist[i].z_min);
      zmax = std::max(zmax, hist[i].z_max);
      rejected = rejected || !hist[i].accepted;
    }
    const float x = bins == 1 ? (left + right) * 0.5f : left + (right - left) * float(b) / float(bins - 1);
    dl->AddLine(ImVec2(x, Y(zmax)), ImVec2(x, Y(zmin) + 1), rgba(70, 130, 220, 160));  // candidates' spread
    if (rejected) dl->AddLine(ImVec2(x, bottom + 3), ImVec2(x, bottom + 9), rgba(230, 60, 60));
    ref.push_back(ImVec2(x, Y(hist[i1 - 1].z_reference)));
  }
  if (ref.size() > 1) dl->AddPolyline(ref.data(), int(ref.size()), rgba(255, 220, 80), false, 1.5f);
  else dl->AddCircleFilled(ref[0], 2.5f, rgba(255, 220, 80));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.5f", hi);
  dl->AddText(ImVec2(p0.x + 4, p0.y + 1), rgba(170, 170, 170), buf);
  std::snprintf(buf, sizeof buf, "%.5f", lo);
  dl->AddText(ImVec2(p0.x + 60, bottom - 14), rgba(170, 170, 170), buf);
  std::snprintf(buf, sizeof buf, "%zu it", n);
  dl->AddText(ImVec2(right - 60, p0.y + 1), rgba(170, 170, 170), buf);
  // legend
  ImGui::TextColored(ImVec4(1.0f, 0.86f, 0.31f, 1), "reference z");
  ImGui::SameLine();
  ImGui::TextColored(ImVec4(0.27f, 0.51f, 0.86f, 1), "candidates min..max");
  ImGui::SameLine();
  ImGui::TextColored(ImVec4(0.9f, 0.24f, 0.24f, 1), "| rejected");
}

void App::tab_parameters() {
  ImGui::TextWrapped("[pattern] of chiaro.toml. Enter applies a value (validated as in the file).");
  const auto& table = pattern_parameter_table();
  param_table(table, [&](const auto& row) { return table.value_of(row, doc_.params); }, [&](const json& a) { edit(a); });
}

void App::tab_leaves() {
  ImGui::TextUnformatted("Tool (on the canvas)");
  for (int i = 0; i < 7; ++i) {
    int t = int(tool_);
    if (ImGui::RadioButton(kToolLabels[i], &t, i)) tool_ = Tool(t);
    if (i % 2 == 0 && i != 6) ImGui::SameLine(200.0f);
  }
  if (tool_ == Tool::RegionBrush) ImGui::SliderFloat("Brush size (px)", &brush_size_, 1.0f, 256.0f, "%.0f");
  ImGui::Checkbox("Outlines", &show_outlines_);
  if (ImGui::IsItemEdited()) overlay_dirty_ = true;
  ImGui::SameLine();
  ImGui::Checkbox("Mask", &show_mask_);
  if (ImGui::IsItemEdited()) overlay_dirty_ = true;
  ImGui::Separator();
  const bool has = !doc_.selection.empty();
  std::size_t locked = 0;
  for (const auto& s : doc_.pattern.instances) locked += s.locked ? 1 : 0;
  ImGui::Text("%zu leaves (%zu locked, cyan outlines), %zu selected", doc_.pattern.instances.size(), locked,
              doc_.selection.size());
  if (ImGui::Button("Select all (Ctrl+A)")) select_all();
  ImGui::SameLine();
  if (ImGui::Button("Select none")) edit(json{{"do", "select"}, {"ids", json::array()}});
  ImGui::BeginDisabled(!has);
  const json ids = ids_json();
  if (ImGui::Button("Delete (Del)")) edit(json{{"do", "delete"}, {"ids", ids}});
  ImGui::SameLine();
  if (ImGui::Button("Duplicate (Ctrl+D)")) edit(json{{"do", "duplicate"}, {"ids", ids}, {"dx", 0.02}, {"dy", 0.02}});
  ImGui::SetNextItemWidth(90);
  ImGui::InputFloat("##rot", &rotate_step_, 0, 0, "%.1f deg");
  ImGui::SameLine();
  if (ImGui::Button("Rotate +")) edit(json{{"do", "rotate"}, {"ids", ids}, {"degrees", rotate_step_}});
  ImGui::SameLine();
  if (ImGui::Button("Rotate -")) edit(json{{"do", "rotate"}, {"ids", ids}, {"degrees", -rotate_step_}});
  ImGui::SetNextItemWidth(90);
  ImGui::InputFloat("##scale", &scale_step_, 0, 0, "x %.2f");
  ImGui::SameLine();
  if (ImGui::Button("Scale up") && scale_step_ > 0) edit(json{{"do", "scale"}, {"ids", ids}, {"factor", scale_step_}});
  ImGui::SameLine();
  if (ImGui::Button("Scale down") && scale_step_ > 0)
    edit(json{{"do", "scale"}, {"ids", ids}, {"factor", 1.0 / scale_step_}});
  ImGui::SetNextItemWidth(60);
  ImGui::InputFloat("##tx", &tilt_x_, 0, 0, "%.0f");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(60);
  ImGui::InputFloat("##ty", &tilt_y_, 0, 0, "%.0f");
  ImGui::SameLine();
  if (ImGui::Button("Tilt (x, y deg)")) edit(json{{"do", "tilt"}, {"ids", ids}, {"rot_x", tilt_x_}, {"rot_y", tilt_y_}});
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("##layer", &leaf_layer_);
  ImGui::SameLine();
  if (ImGui::Button("Set layer")) edit(json{{"do", "set_leaf"}, {"ids", ids}, {"layer", leaf_layer_}});
  ImGui::SetNextItemWidth(90);
  ImGui::InputInt("##colour", &leaf_colour_);
  ImGui::SameLine();
  if (ImGui::Button("Set palette colour")) edit(json{{"do", "set_leaf"}, {"ids", ids}, {"colour", leaf_colour_}});
  if (ImGui::Button("Lock (L)")) edit(json{{"do", "set_leaf"}, {"ids", ids}, {"locked", true}});
  ImGui::SameLine();
  if (ImGui::Button("Unlock")) edit(json{{"do", "set_leaf"}, {"ids", ids}, {"locked", false}});
  ImGui::EndDisabled();
  if (doc_.selection.size() == 1 && doc_.selection[0] < doc_.pattern.instances.size()) {
    const ShapeInstance& s = doc_.pattern.instances[doc_.selection[0]];
    ImGui::TextWrapped("#%u: x %.4f y %.4f rot %.1f tilt %.1f,%.1f scale %.3f layer %d colour %d%s", doc_.selection[0], s.x,
                       s.y, s.rot_z, s.rot_x, s.rot_y, s.scale, s.layer, s.colour, s.locked ? " locked" : "");
  }
  ImGui::Separator();
  ImGui::BeginDisabled(doc_.region.empty());
  if (ImGui::Button("Re-optimise region (R)")) reoptimise_region();
  ImGui::SameLine();
  if (ImGui::Button("Clear region")) edit(json{{"do", "region_clear"}});
  ImGui::EndDisabled();
}

void App::tab_soft() {
  ImGui::TextWrapped("[soften]: the soft mask of the current pattern (1024 px, recomputed on every change).");
  const SoftenParams& sp = doc_.soften;
  const auto& table = soften_parameter_table();
  param_table(
      table,
      [&](const auto& row) -> json {
        // The keys [soften] reads by hand (a path, a colour): shown, edited in the file.
        if (row.spec.name == "filter") return sp.filter;
        if (row.spec.name == "background") return hex_colour(sp.background);
        return table.value_of(row, sp);
      },
      [&](const json& a) { edit(a); });
  json layers = json::array();
  for (const auto& l : sp.layers) layers.push_back(json{{"distance", l.distance}, {"share", l.share}});
  bool layers_changed = false;
  for (std::size_t i = 0; i < sp.layers.size(); ++i) {
    ImGui::PushID(int(i));
    double d = sp.layers[i].distance, s = sp.layers[i].share;
    ImGui::Text("Layer %zu", i);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(90);
    if (input_double("distance", d)) {
      layers[i]["distance"] = d;
      layers_changed = true;
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(70);
    if (input_double("share", s)) {
      layers[i]["share"] = s;
      layers_changed = true;
    }
    ImGui::PopID();
  }
  if (sp.layers.size() < std::size_t(SoftenParams::kMaxLayers) && ImGui::Button("Add layer")) {
    layers.push_back(json{{"distance", sp.layers.empty() ? 6.0 : sp.layers.back().distance * 2}, {"share", 0.5}});
    layers_changed = true;
  }
  if (sp.layers.size() > 1) {
    ImGui::SameLine();
    if (ImGui::Button("Remove last layer")) {
      layers.erase(layers.size() - 1);
      layers_changed = true;
    }
  }
  if (layers_changed) edit(json{{"do", "set"}, {"key", "soften.layer"}, {"value", layers}});
  std::string pal;
  for (std::size_t i = 0; i < sp.palette.size(); ++i) pal += (i ? "," : "") + hex_colour(sp.palette[i]);
  if (!palette_active_) palette_text_ = pal;
  if (ImGui::InputText("Palette", &palette_text_, ImGuiInputTextFlags_EnterReturnsTrue)) {
    json arr = json::array();
    std::string item;
    for (char c : palette_text_ + ",") {
      if (c == ',') {
        if (!item.empty()) arr.push_back(item);
        item.clear();
      } else if (c != ' ') {
        item += c;
      }
    }
    edit(json{{"do", "set"}, {"key", "soften.palette"}, {"value", arr}});
  }
  palette_active_ = ImGui::IsItemActive();
  for (std::size_t i = 0; i < sp.palette.size(); ++i) {
    ImGui::SameLine();
    ImGui::ColorButton(("##c" + std::to_string(i)).c_str(), ImVec4(sp.palette[i][0], sp.palette[i][1], sp.palette[i][2], 1));
  }
  ImGui::TextDisabled("comma-separated #rrggbb; empty = grey");
  ImGui::Checkbox("Show on the canvas", &soft_on_canvas_);
  if (soft_.busy()) ImGui::TextUnformatted("computing...");
  else if (!replay_ && soft_tex_.valid()) ImGui::Text("computed in %.0f ms", soft_seconds_ * 1000.0);
  if (!soft_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", soft_error_.c_str());
  if (soft_tex_.valid()) {
    const float w = ImGui::GetContentRegionAvail().x;
    ImGui::Image(soft_tex_.imgui_id(), ImVec2(w, w * float(soft_tex_.height()) / float(soft_tex_.width())));
  }
}

void App::tab_breeze() {
  if (ImGui::Button(breeze_playing_ ? "Pause" : "Play")) {
    breeze_playing_ = !breeze_playing_;
    if (breeze_playing_) {
      breeze_version_ = ~std::uint64_t(0);  // (re)start from frame 1
    } else {
      breeze_.stop();
    }
  }
  ImGui::SameLine();
  ImGui::Checkbox("Show on the canvas", &breeze_on_canvas_);
  if (breeze_playing_ && !replay_)
    ImGui::Text("frame %d, shown %.1f frames/s (shot %.1f fps; worker renders %.1f/s)", breeze_frame_, breeze_fps_,
                doc_.motion.fps, breeze_.render_fps());
  const std::string err = breeze_.error();
  if (!err.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", err.c_str());
  ImGui::TextUnformatted("[motion] (Enter applies)");
  const auto& motion = motion_parameter_table();
  param_table(motion, [&](const auto& row) { return motion.value_of(row, doc_.motion); }, [&](const json& a) { edit(a); });
  if (breeze_tex_.valid() && breeze_playing_) {
    const float w = ImGui::GetContentRegionAvail().x;
    ImGui::Image(breeze_tex_.imgui_id(), ImVec2(w, w * float(breeze_tex_.height()) / float(breeze_tex_.width())));
  }
}

void App::status_line() {
  const std::size_t n = doc_.pattern.instances.size();
  const int it = doc_.history.empty() ? doc_.pattern.iterations : doc_.history.back().iteration;
  const double z = doc_.history.empty() ? doc_.pattern.z : doc_.history.back().z_reference;
  ImGui::Text("%s", studio::to_string(doc_.run));
  ImGui::SameLine(90);
  ImGui::Text("z %.6f", z);
  ImGui::SameLine(200);
  ImGui::Text("instances %zu", n);
  ImGui::SameLine(330);
  ImGui::Text("iteration %d", it);
  ImGui::SameLine(450);
  if (replay_) ImGui::TextDisabled("-- it/s");
  else ImGui::Text("%.0f it/s", doc_.iterations_per_s);
  ImGui::SameLine(540);
  ImGui::Text("%s", doc_.unsaved ? "unsaved" : "saved");
  ImGui::SameLine(610);
  const std::string& msg = !message_.empty() ? message_ : doc_.message;
  if (!msg.empty()) ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.4f, 1), "%s", msg.c_str());
}

void App::close_modal() {
  if (ask_close_) {
    ImGui::OpenPopup("Unsaved changes");
    ask_close_ = false;
  }
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted("The project has unsaved changes.");
    const bool save = ImGui::Button("Save");
    note_widget("close/save");
    if (save) {
      if (doc_.run != studio::RunState::Idle) submit(json{{"do", "stop"}});
      submit(json{{"do", "save"}});
      exit_ = message_.empty();
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    const bool discard = ImGui::Button("Discard");
    note_widget("close/discard");
    if (discard) {  // the files stay as last saved; the autosave goes
      if (doc_.run != studio::RunState::Idle) submit(json{{"do", "stop"}});
      submit(json{{"do", "discard"}});
      exit_ = true;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    const bool cancel = ImGui::Button("Cancel");
    note_widget("close/cancel");
    if (cancel) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

void App::note_widget(const std::string& name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  widgets_[name] = {0.5f * (a.x + b.x), 0.5f * (a.y + b.y)};
}

bool App::widget_position(const std::string& name, float& sx, float& sy) const {
  const auto it = widgets_.find(name);
  if (it == widgets_.end()) return false;
  sx = it->second[0];
  sy = it->second[1];
  return true;
}

void App::open_guide_modal() {
  if (ask_open_guide_) {
    ImGui::OpenPopup("Open guide image");
    ask_open_guide_ = false;
  }
  if (ImGui::BeginPopupModal("Open guide image", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted("Image path (relative to the project, or absolute):");
    ImGui::SetNextItemWidth(400);
    const bool enter = ImGui::InputText("##path", &guide_path_, ImGuiInputTextFlags_EnterReturnsTrue);
    if ((ImGui::Button("Open") || enter) && !guide_path_.empty()) {
      edit(json{{"do", "load_guide"}, {"path", guide_path_}});
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

}  // namespace chiaro::studio_app
