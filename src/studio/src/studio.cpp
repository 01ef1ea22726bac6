// chiaro studio — the model (see studio.h): the document, actions, their log, undo/redo and
// the live optimisation on a worker thread.
#include "chiaro/studio/studio.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <toml++/toml.h>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/exr.h"
#include "chiaro/core/frames.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/motion/animation.h"
#include "chiaro/motion/video.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/memory.h"
#include "chiaro/render/light_view.h"
#include "chiaro/render/light_view_file.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/soften/outputs.h"
#include "chiaro/soften/params.h"
#include "chiaro/soften/soften.h"
#include "chiaro/studio/shot.h"

namespace chiaro::studio {

namespace fs = std::filesystem;
using nlohmann::json;

ProjectPaths::ProjectPaths(const std::string& d)
    : dir(d), config(d + "/chiaro.toml"), guide(d + "/guide.png"), pattern(d + "/pattern.json"),
      region(d + "/region.png"), log(d + "/actions.json"), exports(d + "/out"), autosave(d + "/.autosave"),
      lightview(d + "/lightview.png"), shot(d + "/shot") {}

void require_not_project_file(const ProjectPaths& paths, const std::string& path, const std::string& where) {
  const auto refuse = [&](const std::string& name) {
    throw Error("studio action: " + where + " '" + path + "' is the project's " + name +
                    ": an export must not replace a project file; export into out/",
                ErrorKind::Input);
  };
  const fs::path dir(paths.dir);
  for (const std::string& f : {paths.config, paths.guide, paths.pattern, paths.region, paths.log, paths.lightview,
                               (dir / "lightview.json").string(), (dir / "scene.toml").string(),
                               (dir / "material.json").string(), (dir / "shot/shot.json").string(),
                               (dir / "shot/painting.png").string(), (dir / "shot/weight.exr").string(),
                               (dir / "shot/view.json").string(), (dir / "shot/render.exr").string()}) {
    if (same_file(path, f)) refuse(fs::path(f).filename().string());
  }
  // Anything inside .autosave (its path, normalised, starts with the folder's).
  std::error_code ec;
  const fs::path autosave = fs::weakly_canonical(fs::absolute(paths.autosave), ec);
  const fs::path target = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) return;
  const fs::path rel = target.lexically_relative(autosave);
  if (!rel.empty() && *rel.begin() != "..") refuse(".autosave/" + rel.string());
}

void check_view_action(const nlohmann::json& a) {
  const auto fail = [](const std::string& key, const std::string& why) {
    throw Error("studio action: view." + key + ": " + why, ErrorKind::Input);
  };
  const auto one_of = [&](const std::string& key, const nlohmann::json& v, const auto& names) {
    if (!v.is_string()) fail(key, "must be a string");
    const std::string text = v.get<std::string>();
    std::string all;
    for (const char* n : names) {
      if (text == n) return;
      all += std::string(all.empty() ? "" : ", ") + n;
    }
    fail(key, "\"" + text + "\" is not one of " + all);
  };
  static const std::set<std::string> booleans{"mask",           "outlines",        "play",      "breeze_on_canvas",
                                              "soft_on_canvas", "level_of_detail", "auto_cull", "cull_all",
                                              "painting"};
  static const std::set<std::string> numbers{"size", "softness", "grey"};
  for (const auto& [key, v] : a.items()) {
    if (key == "do" || key == "iteration") continue;
    if (key == "tab") {
      one_of(key, v, kViewTabs);
    } else if (key == "tool") {
      one_of(key, v, kViewTools);
    } else if (key == "brush") {
      one_of(key, v, kViewBrushes);
    } else if (booleans.count(key)) {
      if (!v.is_boolean()) fail(key, "must be true or false");
    } else if (numbers.count(key)) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) fail(key, "must be a finite number");
    } else {
      fail(key, "unknown key (docs/studio.md lists the view keys)");
    }
  }
}

const char* to_string(RunState s) {
  switch (s) {
    case RunState::Idle: return "idle";
    case RunState::Running: return "running";
    case RunState::Paused: return "paused";
  }
  return "?";
}

namespace {

constexpr const char* kGuideSource = "guide.png";  // as a CLI run in the project folder records it
constexpr std::size_t kMaxUndo = 200;
constexpr double kPublishInterval = 1.0 / 60.0;  // seconds between published states during a run
constexpr double kAutosaveInterval = 5.0;        // seconds between autosaves during a run
constexpr float kShotUnpainted = 0.5f;           // a new (or cleared) shot painting: half the sun everywhere

Error bad_action(const std::string& what) { return Error("studio action: " + what, ErrorKind::Input); }

// --- reading an action's parameters (names the JSON path in every message) -------------
struct ActionReader {
  const json& a;
  std::string name;

  std::string where(const std::string& key) const { return name + "." + key; }
  bool has(const std::string& key) const { return a.contains(key); }
  double number(const std::string& key, double fallback, double lo, double hi, bool required = false) const {
    if (!a.contains(key)) {
      if (required) throw bad_action(where(key) + " is required");
      return fallback;
    }
    const json& v = a.at(key);
    if (!v.is_number()) throw bad_action(where(key) + " must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) {
      std::ostringstream m;
      m << where(key) << " = " << d << " is out of range [" << lo << ", " << hi << "]";
      throw bad_action(m.str());
    }
    return d;
  }
  int integer(const std::string& key, int fallback, int lo, int hi, bool required = false) const {
    if (!a.contains(key)) {
      if (required) throw bad_action(where(key) + " is required");
      return fallback;
    }
    const json& v = a.at(key);
    if (!v.is_number_integer()) throw bad_action(where(key) + " must be an integer");
    const auto i = v.get<long long>();
    if (i < lo || i > hi) {
      throw bad_action(where(key) + " = " + std::to_string(i) + " is out of range [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    }
    return int(i);
  }
  bool boolean(const std::string& key, bool fallback) const {
    if (!a.contains(key)) return fallback;
    if (!a.at(key).is_boolean()) throw bad_action(where(key) + " must be true or false");
    return a.at(key).get<bool>();
  }
  std::string string(const std::string& key, const std::string& fallback, bool required = false) const {
    if (!a.contains(key)) {
      if (required) throw bad_action(where(key) + " is required");
      return fallback;
    }
    if (!a.at(key).is_string()) throw bad_action(where(key) + " must be a string");
    return a.at(key).get<std::string>();
  }
  std::vector<std::array<double, 2>> points(const std::string& key) const {
    if (!a.contains(key) || !a.at(key).is_array() || a.at(key).empty()) {
      throw bad_action(where(key) + " must be a non-empty array of [x, y]");
    }
    std::vector<std::array<double, 2>> out;
    for (std::size_t i = 0; i < a.at(key).size(); ++i) {
      const json& p = a.at(key)[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
        throw bad_action(where(key) + "[" + std::to_string(i) + "] must be [x, y]");
      }
      const double x = p[0].get<double>(), y = p[1].get<double>();
      if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > 1e6 || std::abs(y) > 1e6) {
        throw bad_action(where(key) + "[" + std::to_string(i) + "] is not a finite point within 1e6");
      }
      out.push_back({x, y});
    }
    return out;
  }
  /// Indices into `count` instances, sorted and unique.
  std::vector<std::uint32_t> ids(std::size_t count) const {
    if (!a.contains("ids") || !a.at("ids").is_array()) throw bad_action(where("ids") + " must be an array of indices");
    std::vector<std::uint32_t> out;
    for (std::size_t i = 0; i < a.at("ids").size(); ++i) {
      const json& v = a.at("ids")[i];
      if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() >= (long long)count) {
        throw bad_action(where("ids") + "[" + std::to_string(i) + "] is not the index of one of the " +
                         std::to_string(count) + " leaves");
      }
      out.push_back(std::uint32_t(v.get<long long>()));
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  /// Refuses keys the action does not take.
  void only(std::initializer_list<const char*> keys) const {
    for (const auto& [k, v] : a.items()) {
      if (k == "do" || k == "iteration") continue;
      bool known = false;
      for (const char* key : keys) known = known || k == key;
      if (!known) throw bad_action(where(k) + ": unknown key");
    }
  }
};

// --- chiaro.toml as a table: "set" edits it, the CLI's readers validate it ---------------
void toml_insert(toml::table& t, const std::string& key, const json& v, const std::string& where);

/// Appends `v` to a TOML array.
void toml_push(toml::array& arr, const json& v, const std::string& where) {
  if (v.is_boolean()) arr.push_back(v.get<bool>());
  else if (v.is_number_integer()) arr.push_back(v.get<int64_t>());
  else if (v.is_number_unsigned()) arr.push_back(int64_t(v.get<uint64_t>()));
  else if (v.is_number_float()) arr.push_back(v.get<double>());
  else if (v.is_string()) arr.push_back(v.get<std::string>());
  else if (v.is_object()) {
    toml::table t;
    for (const auto& [k, x] : v.items()) toml_insert(t, k, x, where + "." + k);
    arr.push_back(std::move(t));
  } else if (v.is_array()) {
    toml::array inner;
    for (const json& e : v) toml_push(inner, e, where);
    arr.push_back(std::move(inner));
  } else {
    throw bad_action(where + ": a value must be a boolean, number, string, array or table");
  }
}

/// t[key] = v, converted to TOML (arrays of objects become arrays of tables).
void toml_insert(toml::table& t, const std::string& key, const json& v, const std::string& where) {
  if (v.is_boolean()) t.insert_or_assign(key, v.get<bool>());
  else if (v.is_number_integer()) t.insert_or_assign(key, v.get<int64_t>());
  else if (v.is_number_unsigned()) t.insert_or_assign(key, int64_t(v.get<uint64_t>()));
  else if (v.is_number_float()) t.insert_or_assign(key, v.get<double>());
  else if (v.is_string()) t.insert_or_assign(key, v.get<std::string>());
  else if (v.is_array()) {
    toml::array arr;
    for (const json& e : v) toml_push(arr, e, where);
    t.insert_or_assign(key, std::move(arr));
  } else if (v.is_object()) {
    toml::table inner;
    for (const auto& [k, x] : v.items()) toml_insert(inner, k, x, where + "." + k);
    t.insert_or_assign(key, std::move(inner));
  } else {
    throw bad_action(where + ": a value must be a boolean, number, string, array or table");
  }
}

struct Params {
  PatternParams pattern;
  SoftenParams soften;
  MotionParams motion;
};

Params read_params(const toml::table& root, const std::string& file) {
  const ProjectConfig config = project_config(root, file);
  Params p;
  PatternSetupInputs pattern;
  pattern.config = config.table();
  pattern.config_file = file;
  p.pattern = pattern_setup(pattern);
  p.soften = soften_setup(config.soften_inputs());
  read_motion_params(*config.table(), file, p.motion);
  return p;
}

std::string toml_text(const toml::table& t) {
  std::ostringstream s;
  s << "# chiaro studio project: [pattern], [soften] and [motion] (every chiaro command takes it as --config)\n";
  s << t << "\n";
  return s.str();
}

/// Rounds a guide to what a 16-bit PNG holds, so that the file and the memory agree.
void quantise16(Image& guide) {
  for (float& v : guide.pixels) v = float(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f)) / 65535.0f;
}

// The undoable state.
struct Model {
  toml::table config;
  Params params;
  std::vector<std::string> shape_sources{kBuiltinLeaf};
  Image guide, region;
  Pattern pattern;
  std::vector<std::uint32_t> selection;
  Image shot_painting;  ///< the Shot workspace's painting (empty: none); its pull-back is the guide
  bool guide_from_shot = false;  ///< the guide is the shot's pull-back: the optimiser takes its weight n
};

/// Brings `to`'s history up to `from` (the history of run `run_id`): appends the iterations
/// added since, or copies it whole after a new run started.
void append_history(Document& to, const std::vector<IterationStats>& from, std::uint64_t run_id) {
  if (to.run_id != run_id || to.history.size() > from.size()) {
    to.history = from;
    to.run_id = run_id;
  } else {
    to.history.insert(to.history.end(), from.begin() + std::ptrdiff_t(to.history.size()), from.end());
  }
}

}  // namespace

struct Studio::State {
  explicit State(ExecutionContext& c) : context(c) {}

  ExecutionContext& context;
  ProjectPaths* paths = nullptr;
  Mode mode = Mode::Interactive;

  // --- owned by the thread that applies actions (the worker, or the replaying caller) ---
  Model model;
  std::unique_ptr<MaterialWorkspace> material;  ///< the material workspace (material.h)
  bool guide_saved = false;  ///< guide.png holds model.guide
  std::vector<Model> undo, redo;
  std::unique_ptr<PatternOptimizer> optimizer;  ///< while a run exists (running or paused)
  GuideInfo guide_info;
  RunState run = RunState::Idle;
  int run_start_iteration = 0;
  int run_budget = 0;  ///< iterations this run may take; 0 = until the parameters' criteria
  Image run_region;    ///< the region of the current run (empty = the whole image)
  std::chrono::steady_clock::time_point run_started;
  double run_seconds = 0.0;  ///< optimisation time of this run (not counting pauses)
  std::vector<IterationStats> history;
  std::uint64_t run_id = 0;  ///< changes whenever history is cleared (Document::run_id)
  Image lightview;           ///< the project's lightview.png (not part of the model: no undo)
  // The Shot workspace (shot.h): the scene and camera (shot_open), the pull-back's weight and
  // the camera picture (shot_render); not part of the model (the painting is).
  std::unique_ptr<ShotScene> shot;
  /// The shot's mask plane as PATTERN.json "view" records it (a light-view document; null
  /// without a shot): a pattern fitted to the shot's pull-back records it, so that `chiaro
  /// render --pattern`, Python and the studio light the plane it was fitted on.
  json shot_view;
  Image shot_weight;
  ShotPicture shot_picture;
  std::string message;
  bool unsaved = false;
  json log = json::array();
  std::uintmax_t log_file_bytes = 0;  ///< the log file's size after our last write to it; 0 = unknown
  std::chrono::steady_clock::time_point last_publish, last_autosave;

  // --- shared with the UI thread (guarded by mu) ----------------------------------------
  mutable std::mutex mu;
  std::condition_variable cv;
  Document doc;
  std::deque<json> queue;
  bool busy = false;  ///< the worker is applying an action
  bool quit = false;
  std::thread worker;
  /// Requested (under mu) when a pause, a stop or the close is queued: the iteration in
  /// progress is abandoned (PatternOptimizer::step(job, deadline)) and the action applies at
  /// once. Reset by the worker, under mu with the queue empty, before each iteration.
  CancelToken interrupt;

  // ---------------------------------------------------------------------------------------
  int iteration() const { return optimizer ? optimizer->iterations() : model.pattern.iterations; }

  void sync_pattern_from_optimizer() {
    if (!optimizer) return;
    Pattern p = make_pattern(*optimizer, guide_info, StopReason::None);
    p.stop_reason = model.pattern.stop_reason;
    if (optimizer->soft()) p.soften = soften_params_json(model.params.soften);  // as the CLI records it
    if (model.guide_from_shot && shot) p.view = shot_view;  // the plane it was fitted on (as pattern --shot records it)
    model.pattern = std::move(p);
  }

  Image current_mask() const {
    if (optimizer) return optimizer->reference_mask();
    const PatternParams& pp = model.params.pattern;
    return render_mask(model.pattern.shapes, model.pattern.instances,
                       PlaneFrame{model.guide.width, model.guide.height, pp.shape_size, pp.wrap});
  }

  /// Publishes the model for snapshot(). `images`: the guide or region may have changed (an
  /// action was applied); the iterations of a run change neither, so they publish without.
  void publish(bool images = true) {
    sync_pattern_from_optimizer();
    Image mask = current_mask();
    const double rate = run_seconds > 0 ? double(iteration() - run_start_iteration) / run_seconds : 0.0;
    std::lock_guard lock(mu);
    Document& d = doc;
    ++d.version;
    d.params = model.params.pattern;
    d.soften = model.params.soften;
    d.motion = model.params.motion;
    d.shape_sources = model.shape_sources;
    if (images) {
      d.guide = model.guide;
      d.region = model.region;
      d.lightview = lightview;
      d.shot_open = shot != nullptr;
      d.shot_camera = shot ? shot->setup().camera : std::string();
      d.shot_width = shot ? shot->width() : 0;
      d.shot_height = shot ? shot->height() : 0;
      d.shot_painting = model.shot_painting;
      d.shot_base = shot_picture.base;
      d.shot_sun = shot_picture.sun_unmasked;
      d.shot_uv = shot_picture.gobo_uv;
      d.shot_wrap_black = shot_picture.wrap_black;
      d.shot_nearest = shot_picture.nearest;
      ++d.images_version;
    }
    d.mask = std::move(mask);
    d.pattern = model.pattern;
    d.selection = model.selection;
    d.run = run;
    append_history(d, history, run_id);
    d.iterations_per_s = rate;
    d.can_undo = !undo.empty();
    d.can_redo = !redo.empty();
    d.unsaved = unsaved;
    d.message = message;
    last_publish = std::chrono::steady_clock::now();
  }

  // The action log on disk is one action a line between "[" and "]" (docs/studio.md, "The
  // action log"). The first record of a session writes it whole (atomically); each later one
  // overwrites its closing "\n]\n" with ",\n" ACTION "\n]\n" in one write, so a record costs
  // the same at any log length (rewriting the whole log made a replay quadratic). If the file
  // is not what was last written, or the write fails, the log is written whole again.
  void write_log() {
    if (!paths) return;
    std::string text = "[\n";
    for (std::size_t i = 0; i < log.size(); ++i) text += (i ? ",\n" : "") + log[i].dump();
    text += "\n]\n";
    log_file_bytes = 0;
    write_text_file(paths->log, text);
    log_file_bytes = text.size();
  }
  bool append_log(const json& action) {
    if (!paths || log_file_bytes < 4 || log.size() < 2) return false;
    const int fd = ::open(paths->log.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) return false;
    struct stat st {};
    const std::string tail = ",\n" + action.dump() + "\n]\n";
    const bool ok = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && std::uintmax_t(st.st_size) == log_file_bytes &&
                    ::pwrite(fd, tail.data(), tail.size(), off_t(log_file_bytes - 3)) == ssize_t(tail.size());
    ::close(fd);
    if (ok) log_file_bytes += tail.size() - 3;
    return ok;
  }
  void record(json action) {
    action["iteration"] = iteration();
    log.push_back(std::move(action));
    if (!append_log(log.back())) write_log();
  }

  // --- undo ------------------------------------------------------------------------------
  void checkpoint() {
    sync_pattern_from_optimizer();
    undo.push_back(model);
    if (undo.size() > kMaxUndo) undo.erase(undo.begin());
    redo.clear();
  }
  void end_run_silently() {
    sync_pattern_from_optimizer();
    optimizer.reset();
    run = RunState::Idle;
  }

  // --- files -------------------------------------------------------------------------------
  void save_guide() {
    write_image(paths->guide, model.guide, PixelDepth::UInt16);
    guide_saved = true;
  }
  /// Writes the model into the files of `f` (the project, or its autosave) all or none;
  /// chiaro.toml last, so that its presence marks a complete set. A pattern that was never
  /// optimised (no shapes yet) has no pattern.json, and a region since cleared no
  /// region.png: a file left from before is removed.
  void write_model(const ProjectPaths& f) {
    sync_pattern_from_optimizer();
    const bool has_pattern = !model.pattern.shapes.empty();
    FileSet files;
    files.stage(f.guide, [&](const std::string& tmp) { write_image(tmp, model.guide, PixelDepth::UInt16); });
    if (has_pattern) files.stage_text(f.pattern, pattern_to_json(model.pattern, false));
    if (!model.region.empty()) {
      files.stage(f.region, [&](const std::string& tmp) { write_image(tmp, model.region, PixelDepth::UInt8); });
    }
    if (!model.shot_painting.empty()) {
      fs::create_directories(f.shot);
      files.stage(f.shot + "/painting.png",
                  [&](const std::string& tmp) { write_image(tmp, model.shot_painting, PixelDepth::UInt16); });
    }
    files.stage_text(f.config, toml_text(model.config));
    files.commit();
    std::error_code ec;
    if (!has_pattern) fs::remove(f.pattern, ec);
    if (model.region.empty()) fs::remove(f.region, ec);
    if (model.shot_painting.empty()) fs::remove(f.shot + "/painting.png", ec);
  }
  void save_all() {
    write_model(*paths);
    guide_saved = true;
    unsaved = false;
    remove_autosave();
  }

  void new_project(int w, int h, float value) {
    Model m;
    m.config.insert_or_assign("pattern", toml::table{{"width", w}, {"height", h}});
    m.params = read_params(m.config, paths->config);
    m.guide = Image(w, h, 1, value);
    quantise16(m.guide);
    m.pattern.params = m.params.pattern;
    model = std::move(m);
    guide_saved = false;
  }

  /// The model held by the files of `f` (a project folder, or its autosave); throws
  /// chiaro::Error naming a file that is corrupt.
  static Model read_model(const ProjectPaths& f) {
    Model m;
    const bool has_guide = fs::exists(f.guide);
    if (fs::exists(f.config)) m.config = parse_config_file(f.config);
    Params p = read_params(m.config, f.config);
    if (has_guide) {
      ResolvedGuide g = resolve_guide(f.guide, p.pattern.width, p.pattern.height);
      m.guide = std::move(g.image);
    } else {
      m.guide = Image(p.pattern.width, p.pattern.height ? p.pattern.height : p.pattern.width, 1, 0.5f);
    }
    quantise16(m.guide);
    p.pattern.width = m.guide.width;
    p.pattern.height = m.guide.height;
    m.params = p;
    if (fs::exists(f.pattern)) {
      m.pattern = load_pattern(f.pattern);
      if (m.pattern.params.width != m.guide.width || m.pattern.params.height != m.guide.height) {
        throw Error(f.pattern + ": the pattern was optimised at " + std::to_string(m.pattern.params.width) + "x" +
                        std::to_string(m.pattern.params.height) + " but the guide is " +
                        std::to_string(m.guide.width) + "x" + std::to_string(m.guide.height),
                    ErrorKind::Input);
      }
    } else {
      m.pattern.params = p.pattern;
    }
    if (fs::exists(f.region)) {
      Image r = read_image(f.region);
      if (r.width != m.guide.width || r.height != m.guide.height) {
        throw Error(f.region + ": the region must be the guide's size", ErrorKind::Input);
      }
      m.region = Image(r.width, r.height, 1);
      for (std::size_t i = 0; i < m.region.pixels.size(); ++i) m.region.pixels[i] = r.pixels[i * r.channels] > 0 ? 1.f : 0.f;
    }
    if (fs::exists(f.shot + "/painting.png")) {
      m.shot_painting = value_channel(read_image(f.shot + "/painting.png"));
      quantise16(m.shot_painting);
    }
    return m;
  }

  /// The scene seen from the sun at the guide's size, as `chiaro lightview [--scene SCENE]
  /// --size WxH --spp SPP -o PROJECT/lightview.png` writes it (the image and its view file,
  /// both or neither; a lightview.json that lightview did not write is not replaced).
  /// `scene`: relative to the project; "" = the built-in scene.
  void render_lightview(std::string scene_path, int spp) {
    if (!scene_path.empty() && !fs::path(scene_path).is_absolute()) scene_path = (fs::path(paths->dir) / scene_path).string();
    const render::Scene scene = scene_path.empty() ? render::builtin_scene() : render::load_scene(scene_path);
    const render::LightViewPlan plan = render::plan_light_view(scene, "", model.guide.width, model.guide.height);
    render::require_replaceable_view_file(paths->lightview);  // before the render, not after
    render::Renderer renderer(scene, context);
    render::RenderOptions ro;
    ro.spp = spp;
    ro.seed = scene.render.seed;
    ro.aovs = unsigned(render::kAovsBeauty);
    render::write_light_view(paths->lightview, render::render_light_view(renderer, plan, ro, nullptr), scene, plan);
    lightview = read_image(paths->lightview);  // as a later session reads it
  }

  void open_project() {
    fs::create_directories(paths->dir);
    if (fs::exists(paths->lightview)) {  // optional: an unreadable one is shown as a message
      try {
        lightview = read_image(paths->lightview);
      } catch (const Error& e) {
        message = e.what();
      }
    }
    if (!fs::exists(paths->config) && !fs::exists(paths->guide) && !fs::exists(paths->pattern)) {
      new_project(512, 512, 0.5f);
    } else {
      model = read_model(*paths);
      guide_saved = fs::exists(paths->guide);
    }
    // Work a session did not save (it crashed, or was killed): its autosave becomes the
    // current state, one undo step away from the saved files.
    const ProjectPaths autosaved(paths->autosave);
    if (mode == Mode::Interactive && fs::exists(autosaved.config)) {
      Model recovered;
      try {
        recovered = read_model(autosaved);
      } catch (const Error& e) {
        message = std::string("the autosave of an earlier session could not be read (") + e.what() + "); it is kept in " +
                  paths->autosave;
        return;
      }
      checkpoint();
      model = std::move(recovered);
      guide_saved = false;
      unsaved = true;
      message = "recovered the unsaved work of an earlier session (Save keeps it; Undo returns to the saved files)";
    }
  }

  /// Writes the unsaved state into the autosave folder (interactive sessions only).
  void autosave() {
    if (mode != Mode::Interactive || !unsaved) return;
    fs::create_directories(paths->autosave);
    write_model(ProjectPaths(paths->autosave));
    last_autosave = std::chrono::steady_clock::now();
  }
  void remove_autosave() {
    std::error_code ec;
    fs::remove_all(paths->autosave, ec);
  }

  // --- the optimisation --------------------------------------------------------------------
  /// A new optimiser on the current guide (saved first, so that the pattern file records its
  /// hash and the optimiser reads it as `chiaro pattern --guide guide.png` does): fresh from
  /// the guide (the CLI's start), or continuing the current pattern's instances and iteration
  /// count (`chiaro pattern --continue`), restricted to `region` when it is not empty.
  void build_optimizer(bool fresh, const Image& region) {
    if (!guide_saved) save_guide();
    PatternParams params = model.params.pattern;
    params.width = model.guide.width;
    params.height = model.guide.height;
    const bool continuing = !fresh && (!model.pattern.instances.empty() || model.pattern.iterations > 0) &&
                            !model.pattern.shapes.empty();
    PatternAssembly a = continuing ? assemble_continuation(model.pattern, params, paths->guide, paths->pattern, &context)
                                   : assemble_pattern(paths->guide, model.shape_sources, params, &context);
    a.guide.info.source = kGuideSource;
    guide_info = a.guide.info;
    // A size whose optimisation would not fit the machine's memory is refused before it allocates.
    const PatternMemoryEstimate memory =
        estimate_pattern_memory(a.params.width, a.params.height, a.params, context.threads(), a.shapes,
                                continuing ? model.pattern.instances.size() : 0, !region.empty(),
                                int(model.params.soften.layers.size()));
    check_pattern_memory(memory, a.params.width, a.params.height, a.params, context.threads(), 0,
                         available_memory_bytes(), "");
    // The soft objective fits the soft mask of the project's [soften], as `chiaro pattern`.
    SoftModel soft;
    if (a.params.objective == "soft") soft = soft_model(model.params.soften, a.params.width, a.params.height);
    optimizer = std::make_unique<PatternOptimizer>(std::move(a.guide.image), std::move(a.shapes), a.params, context,
                                                   std::move(soft));
    if (continuing) continue_pattern(*optimizer, model.pattern, paths->pattern);
    if (!region.empty()) optimizer->set_region(region);
    // The shot's pull-back fits with its weight n (docs/shot.md): where the camera sees more.
    if (model.guide_from_shot && shot && shot_weight.width == a.params.width && shot_weight.height == a.params.height) {
      optimizer->set_weight(shot_weight);
    }
  }

  /// `budget` > 0: the run ends after that many iterations (besides the parameters' criteria).
  void start_run(bool fresh, const Image& region, int budget, bool checkpointed = false) {
    if (!checkpointed) checkpoint();
    end_run_silently();
    build_optimizer(fresh, region);
    run_region = region;
    model.pattern.stop_reason.clear();
    run = RunState::Running;
    run_start_iteration = optimizer->iterations();
    run_budget = budget;
    run_seconds = 0.0;
    run_started = std::chrono::steady_clock::now();
    history.clear();
    ++run_id;
    unsaved = true;
  }

  /// After the guide changed during a run: the run goes on from where it is, on the new guide.
  void rebuild_on_new_guide() {  // (or new parameters)
    if (!optimizer) return;
    sync_pattern_from_optimizer();
    build_optimizer(false, run_region);
  }

  /// The stop criteria of PatternOptimizer::run (time counts only while running), or the
  /// run's budget.
  StopReason criterion() const {
    // A run with a budget (start.iterations, a stroke's reoptimise) takes exactly that many.
    if (run_budget > 0) {
      return optimizer->iterations() - run_start_iteration >= run_budget ? StopReason::MaxIterations : StopReason::None;
    }
    const PatternParams& p = optimizer->params();
    if (p.target_z > 0.0 && optimizer->z() < p.target_z) return StopReason::TargetZ;
    if (p.max_iterations > 0 && optimizer->iterations() >= p.max_iterations) return StopReason::MaxIterations;
    if (mode == Mode::Interactive && p.time_limit > 0.0 && run_seconds >= p.time_limit) return StopReason::TimeLimit;
    return StopReason::None;
  }

  void finish_run(StopReason reason, bool log_it) {
    if (optimizer) optimizer->end_stage();  // a run that ends in the coarse stage: its pattern at the full size
    sync_pattern_from_optimizer();
    model.pattern.stop_reason = to_string(reason);
    optimizer.reset();
    run = RunState::Idle;
    if (log_it) record(json{{"do", "end"}, {"reason", to_string(reason)}});
  }

  /// One iteration of the running optimisation; ends the run when a criterion holds.
  /// Returns false when the run ended (before or after the step).
  /// `interruptible`: a queued pause or stop (interrupt) abandons the iteration (not while
  /// the worker itself runs the run to its end: do_wait).
  bool step_once(bool interruptible = true) {
    if (run != RunState::Running) return false;
    if (StopReason r = criterion(); r != StopReason::None) {
      finish_run(r, true);
      return false;
    }
    const auto t0 = std::chrono::steady_clock::now();
    // The interactive time limit also stops an iteration inside it; a pause, a stop or the
    // close (interrupt) abandons it. An abandoned iteration changes nothing (nor the log).
    auto deadline = std::chrono::steady_clock::time_point::max();
    if (run_budget <= 0 && mode == Mode::Interactive && optimizer->params().time_limit > 0.0) {
      deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(optimizer->params().time_limit - run_seconds));
    }
    Job job;
    job.cancel = interruptible ? &interrupt : nullptr;
    const std::optional<IterationStats> s = optimizer->step(job, deadline);
    run_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!s) return true;  // the action that interrupted it, or the time limit, is seen next
    history.push_back(*s);
    if (StopReason r = criterion(); r != StopReason::None) {
      finish_run(r, true);
      return false;
    }
    return true;
  }

  // --- leaf edits ----------------------------------------------------------------------------
  template <class F>
  void edit_leaves(const std::vector<std::uint32_t>& ids, F&& f) {
    checkpoint();
    sync_pattern_from_optimizer();
    for (std::uint32_t i : ids) f(model.pattern.instances[i]);
    if (optimizer) optimizer->set_instances(model.pattern.instances);
    unsaved = true;
  }
  static void clamp_leaf(ShapeInstance& s) {
    const double lo = -Pattern::kCentreMargin, hi = 1.0 + Pattern::kCentreMargin;
    s.x = std::clamp(s.x, lo, hi);
    s.y = std::clamp(s.y, lo, hi);
    s.scale = std::clamp(s.scale, Pattern::kMinScale, Pattern::kMaxScale);
    s.rot_x = std::clamp(s.rot_x, -90.0, 90.0);
    s.rot_y = std::clamp(s.rot_y, -90.0, 90.0);
    s.rot_z = std::fmod(s.rot_z, 360.0);
  }

  // --- exports --------------------------------------------------------------------------------
  /// The path of an export (relative ones in the project folder); never a project file.
  std::string export_path(const ActionReader& r, const std::string& fallback) const {
    std::string p = r.string("path", fallback);
    if (p.empty()) throw bad_action(r.where("path") + " is empty");
    p = fs::path(p).is_absolute() ? p : (fs::path(paths->dir) / p).string();
    require_not_project_file(*paths, p, r.where("path"));
    return p;
  }

  /// The frames an export names ("frames", default the whole shot), as `chiaro animate --frames`.
  static std::vector<int> shot_frames(const ActionReader& r, const PatternAnimation& anim) {
    return parse_frame_spec(r.string("frames", "1-" + std::to_string(anim.last_frame())), 1, anim.last_frame());
  }

  void export_files(const ActionReader& r) {
    sync_pattern_from_optimizer();
    const std::string what = r.string("what", "", true);
    const Pattern& p = model.pattern;
    if (what == "pattern") {
      r.only({"what", "path"});
      const std::string path = export_path(r, "out/pattern.json");
      fs::create_directories(fs::path(path).parent_path());
      save_pattern(path, p, false);
    } else if (what == "mask") {
      r.only({"what", "path"});
      const std::string path = export_path(r, "out/mask.png");
      fs::create_directories(fs::path(path).parent_path());
      const Image mask = render_mask(p.shapes, p.instances, PlaneFrame{p.params.width, p.params.height,
                                                                       p.params.shape_size, p.params.wrap});
      write_atomically(path, [&](const std::string& tmp) { write_image(tmp, mask, PixelDepth::UInt8); });
    } else if (what == "soft") {
      r.only({"what", "path"});
      const std::string path = export_path(r, "out/mask_soft.png");
      fs::create_directories(fs::path(path).parent_path());
      std::vector<ShapeInstance> instances = p.instances;
      const SoftMask soft = soften_pattern(model.params.soften, p, instances, p.params.width, p.params.height, context);
      FileSet files;
      stage_soft_outputs(files, soft, path, "", PixelDepth::UInt8);
      files.commit();
    } else if (what == "frames") {
      r.only({"what", "path", "frames"});
      const std::string tmpl = export_path(r, "out/frames/mask.####.png");
      check_frame_template(tmpl);
      fs::create_directories(fs::path(tmpl).parent_path());
      PatternAnimation anim(p, model.params.motion, model.params.soften, p.params.width, p.params.height, context);
      const std::vector<int> frames = shot_frames(r, anim);
      for (const int n : frames) require_not_project_file(*paths, frame_path(tmpl, n), r.where("path"));
      animate_frames(anim, frames, [&](const AnimationFrame& f) {
        write_atomically(frame_path(tmpl, f.number),
                         [&](const std::string& tmp) { write_image(tmp, f.mask, PixelDepth::UInt8); });
      });
    } else if (what == "video") {
      r.only({"what", "path", "frames"});
      const std::string path = export_path(r, "out/breeze.mp4");
      require_video_path(path, r.where("path"));
      if (!program_on_path("ffmpeg")) {
        throw Error("export video needs the ffmpeg command (Debian package ffmpeg); it was not found on PATH");
      }
      fs::create_directories(fs::path(path).parent_path());
      PatternAnimation anim(p, model.params.motion, model.params.soften, p.params.width, p.params.height, context);
      const std::vector<int> frames = shot_frames(r, anim);
      VideoEncoder video(path, p.params.width, p.params.height, model.params.soften.colour() ? 3 : 1,
                         model.params.motion.fps);
      animate_frames(anim, frames, [&](const AnimationFrame& f) { video.frame(f.mask); });
      video.finish();
    } else {
      throw bad_action(r.where("what") + " = \"" + what + "\" is not one of pattern, mask, soft, frames, video");
    }
  }

  // --- the actions (the table below dispatches each to its handler) -------------------------
  // Each handler validates before it changes the model, or restores it; it returns whether the
  // action is to be logged.
  // The app's actions: checked here too, so that a replay without a display refuses what
  // the app would; logged, nothing else.
  bool do_view(const ActionReader& r) {
    check_view_action(r.a);
    return true;
  }
  bool do_screenshot(const ActionReader& r) {
    r.only({"path"});
    if (r.string("path", "", true).empty()) throw bad_action(r.where("path") + " is empty");
    return true;
  }

  bool do_wait(const ActionReader& r) {
    r.only({});
    while (step_once(false)) {
    }
    return false;
  }
  bool do_new(const ActionReader& r) {
    r.only({"width", "height", "value"});
    const int w = r.integer("width", 512, 1, PatternParams::kMaxSize);
    const int h = r.integer("height", 512, 1, PatternParams::kMaxSize);
    const float v = float(r.number("value", 0.5, 0.0, 1.0));
    checkpoint();
    end_run_silently();
    new_project(w, h, v);
    unsaved = true;
    return true;
  }
  bool do_load_guide(const ActionReader& r) {
    r.only({"path"});
    std::string path = r.string("path", "", true);
    if (path != kBuiltinGuide && !fs::path(path).is_absolute()) path = (fs::path(paths->dir) / path).string();
    ResolvedGuide g = resolve_guide(path, model.guide.width, model.guide.height, &context);
    checkpoint();
    model.guide = std::move(g.image);
    model.guide_from_shot = false;
    quantise16(model.guide);
    guide_saved = false;
    unsaved = true;
    rebuild_on_new_guide();
    return true;
  }
  /// The guide painted by stroke or fill becomes the model's (one undo step); `reoptimise` > 0:
  /// then a run of that many iterations inside `touched` (the live touch-up).
  bool commit_guide(Image guide, int reoptimise, const Image& touched) {
    quantise16(guide);
    checkpoint();
    model.guide = std::move(guide);
    model.guide_from_shot = false;
    guide_saved = false;
    unsaved = true;
    if (reoptimise > 0) {
      if (run != RunState::Idle) finish_run(StopReason::Interrupted, false);
      start_run(false, touched, reoptimise, true);
    } else {
      rebuild_on_new_guide();
    }
    return true;
  }
  bool do_stroke(const ActionReader& r) {
    Image guide = model.guide;
    int reoptimise = 0;
    Image touched;
    r.only({"points", "size", "softness", "value", "reoptimise", "margin"});
    const auto points = r.points("points");
    const double size = r.number("size", 0, 0.5, 4096, true);
    paint_stroke(guide, points, size, r.number("softness", 0.5, 0, 1), float(r.number("value", 1.0, 0, 1, true)));
    reoptimise = r.integer("reoptimise", 0, 0, 1000000);
    if (reoptimise > 0) {
      // The live touch-up: re-optimise only around the stroke (its footprint grown by the margin).
      touched = Image(guide.width, guide.height, 1, 0.0f);
      paint_stroke(touched, points, size + 2 * r.number("margin", size / 2, 0, 4096), 0.0, 1.0f);
    }
    return commit_guide(std::move(guide), reoptimise, touched);
  }
  bool do_fill(const ActionReader& r) {
    Image guide = model.guide;
    r.only({"value"});
    std::fill(guide.pixels.begin(), guide.pixels.end(), float(r.number("value", 0, 0, 1, true)));
    return commit_guide(std::move(guide), 0, Image());
  }
  bool do_set(const ActionReader& r) {
    const json& a = r.a;
    r.only({"key", "value"});
    const std::string key = r.string("key", "", true);
    const auto dot = key.find('.');
    if (dot == std::string::npos || !a.contains("value")) throw bad_action("set needs key \"table.key\" and value");
    const std::string table = key.substr(0, dot), name = key.substr(dot + 1);
    if (table != "pattern" && table != "soften" && table != "motion") {
      throw bad_action("set.key \"" + key + "\": the table must be pattern, soften or motion");
    }
    if (table == "pattern" && (name == "width" || name == "height")) {
      throw bad_action("set.key \"" + key + "\": the size is the guide's (use new or load_guide)");
    }
    toml::table config = model.config;
    if (!config.contains(table)) config.insert(table, toml::table{});
    toml_insert(*config[table].as_table(), name, a.at("value"), "set.value");
    Params p = read_params(config, paths->config);
    checkpoint();
    model.config = std::move(config);
    model.params = p;
    if (table == "pattern") {
      if (optimizer) rebuild_on_new_guide();  // a run goes on with the new parameters
      else model.pattern.params = p.pattern;
    }
    unsaved = true;
    return true;
  }
  bool do_shapes(const ActionReader& r) {
    const json& a = r.a;
    r.only({"sources"});
    if (!a.contains("sources") || !a.at("sources").is_array() || a.at("sources").empty()) {
      throw bad_action("shapes.sources must be a non-empty array of shape sources");
    }
    std::vector<std::string> sources;
    for (const json& s : a.at("sources")) {
      if (!s.is_string()) throw bad_action("shapes.sources must hold strings");
      std::string src = s.get<std::string>();
      if (src != kBuiltinLeaf && !fs::path(src).is_absolute()) src = (fs::path(paths->dir) / src).string();
      sources.push_back(src);
    }
    load_shapes(sources, model.params.pattern);  // validates
    checkpoint();
    model.shape_sources = sources;
    unsaved = true;
    return true;
  }
  bool do_start(const ActionReader& r) {
    r.only({"fresh", "region", "iterations"});
    const bool use_region = r.boolean("region", false);
    if (use_region && model.region.empty()) throw Error("start: there is no region (paint one first)", ErrorKind::Input);
    start_run(r.boolean("fresh", false), use_region ? model.region : Image(), r.integer("iterations", 0, 0, 1000000000));
    return true;
  }
  bool do_pause(const ActionReader& r) {
    r.only({});
    if (run != RunState::Running) return false;
    run = RunState::Paused;
    return true;
  }
  bool do_resume(const ActionReader& r) {
    r.only({});
    if (run != RunState::Paused) return false;
    run = RunState::Running;
    return true;
  }
  bool do_stop(const ActionReader& r) {
    r.only({});
    if (run == RunState::Idle) return false;
    finish_run(StopReason::Interrupted, false);
    return true;
  }
  bool do_end(const ActionReader& r) {
    r.only({"reason"});
    if (run == RunState::Idle) return false;  // the replay's own criterion ended it already
    sync_pattern_from_optimizer();
    model.pattern.stop_reason = r.string("reason", "interrupted");
    optimizer.reset();
    run = RunState::Idle;
    return true;
  }
  bool do_undo_or_redo(const ActionReader& r) {
    r.only({});
    auto& from = r.name == "undo" ? undo : redo;
    auto& to = r.name == "undo" ? redo : undo;
    if (from.empty()) return false;
    end_run_silently();
    to.push_back(model);
    model = std::move(from.back());
    from.pop_back();
    guide_saved = false;
    unsaved = true;
    return true;
  }
  bool do_save(const ActionReader& r) {
    r.only({});
    save_all();
    return true;
  }
  bool do_discard(const ActionReader& r) {  // closing without saving: the autosave goes too
    r.only({});
    remove_autosave();
    unsaved = false;
    return true;
  }
  bool do_export(const ActionReader& r) {
    export_files(r);
    return true;
  }
  // --- the Shot workspace (docs/studio.md): a camera's view painted, pulled back into the guide ---
  static json shot_setup_json(const ShotSetup& s) {
    return json{{"format", "chiaro-studio-shot"}, {"scene", s.scene}, {"camera", s.camera},
                {"size", {s.width, s.height}}, {"spp", s.spp}};
  }
  /// The shot's files that depend only on the scene, the camera and the sizes: shot.json,
  /// weight.exr (n) and view.json (the plane), all or none.
  void write_shot_files(const render::ShotGuide& g) {
    fs::create_directories(paths->shot);
    FileSet files;
    Image w = g.weight;
    w.channel_names = {"Y"};
    files.stage(paths->shot + "/weight.exr", [&](const std::string& tmp) { write_exr(tmp, w, {false}); });
    files.stage_text(paths->shot + "/view.json", render::light_view_to_json(shot->view_file("../guide.png")));
    files.stage_text(paths->shot + "/shot.json", shot_setup_json(shot->setup()).dump(2) + "\n");
    files.commit();
  }
  /// The shot as it stands (shot_open first; the guide still at the size it was opened at).
  ShotScene& open_shot(const std::string& action) {
    if (!shot) throw bad_action(action + ": no shot is open (shot_open first)");
    if (shot->mask_width() != model.guide.width || shot->mask_height() != model.guide.height) {
      throw bad_action(action + ": the guide is now " + std::to_string(model.guide.width) + "x" +
                       std::to_string(model.guide.height) + ", the shot was opened at " +
                       std::to_string(shot->mask_width()) + "x" + std::to_string(shot->mask_height()) +
                       ": shot_open again");
    }
    return *shot;
  }
  /// The painting becomes the model's and its pull-back the guide (one undo step); a run goes
  /// on with the new guide.
  bool commit_shot(Image painting, const render::ShotGuide& g) {
    checkpoint();
    model.shot_painting = std::move(painting);
    model.guide_from_shot = true;
    model.guide = g.guide;
    model.guide.channel_names.clear();
    quantise16(model.guide);
    guide_saved = false;
    unsaved = true;
    rebuild_on_new_guide();
    return true;
  }
  bool paint_shot(const std::string& action, Image painting) {
    ShotScene& s = open_shot(action);
    quantise16(painting);
    const render::ShotGuide g = s.pull_back(painting);
    return commit_shot(std::move(painting), g);
  }
  bool do_shot_open(const ActionReader& r) {
    r.only({"scene", "camera", "size", "spp"});
    ShotSetup setup;
    setup.scene = r.string("scene", "");
    setup.camera = r.string("camera", "");
    setup.spp = r.integer("spp", 1, 1, render::kMaxSpp);
    if (r.has("size")) {
      const json& v = r.a.at("size");
      if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer()) {
        throw bad_action(r.where("size") + " must be [width, height] (integers)");
      }
      setup.width = std::clamp(v[0].get<int>(), 0, render::kMaxRenderSize + 1);
      setup.height = std::clamp(v[1].get<int>(), 0, render::kMaxRenderSize + 1);
      if (setup.width < 1 || setup.height < 1) throw bad_action(r.where("size") + " must be at least 1x1");
    }
    auto opened = std::make_unique<ShotScene>(paths->dir, setup, model.guide.width, model.guide.height, context);
    if (setup.camera.empty()) setup.camera = opened->setup().camera;
    // Keep the painting when it fits the camera's image; else a new, unpainted (grey) one.
    Image painting = model.shot_painting;
    if (painting.width != opened->width() || painting.height != opened->height()) {
      painting = Image(opened->width(), opened->height(), 1, kShotUnpainted);
    }
    quantise16(painting);
    const render::ShotGuide g = opened->pull_back(painting);
    shot = std::move(opened);
    shot_view = json::parse(render::light_view_to_json(shot->view_file("mask.png")));
    shot_picture = ShotPicture();
    shot_weight = g.weight;
    write_shot_files(g);
    return commit_shot(std::move(painting), g);
  }
  bool do_shot_render(const ActionReader& r) {
    r.only({});
    ShotScene& s = open_shot(r.name);
    ShotPicture p = s.picture();
    fs::create_directories(paths->shot);
    render::write_aov_exr(paths->shot + "/render.exr", s.aovs(), false);
    shot_picture = std::move(p);
    return true;
  }
  bool do_shot_stroke(const ActionReader& r) {
    r.only({"points", "size", "softness", "value"});
    const auto points = r.points("points");
    const double size = r.number("size", 0, 0.5, 4096, true);
    const double softness = r.number("softness", 0.5, 0, 1);
    const float value = float(r.number("value", 1.0, 0, 1, true));
    const ShotScene& s = open_shot(r.name);
    Image painting = model.shot_painting;  // (none after undoing shot_open: a new one)
    if (painting.width != s.width() || painting.height != s.height()) {
      painting = Image(s.width(), s.height(), 1, kShotUnpainted);
    }
    paint_stroke(painting, points, size, softness, value);
    return paint_shot(r.name, std::move(painting));
  }
  bool do_shot_fill(const ActionReader& r) {
    r.only({"value"});
    const float value = float(r.number("value", 0, 0, 1, true));
    const ShotScene& s = open_shot(r.name);
    return paint_shot(r.name, Image(s.width(), s.height(), 1, value));
  }
  bool do_shot_clear(const ActionReader& r) {
    r.only({});
    const ShotScene& s = open_shot(r.name);
    return paint_shot(r.name, Image(s.width(), s.height(), 1, kShotUnpainted));
  }
  /// A project with shot/shot.json: the shot opened again (its picture rendered again) as the
  /// session that wrote it left it; a failure is a message, not an error.
  void reopen_shot() {
    const std::string file = paths->shot + "/shot.json";
    if (!fs::exists(file)) return;
    try {
      const json j = read_json_file(file);
      ShotSetup setup;
      if (!j.is_object() || j.value("format", "") != "chiaro-studio-shot") throw Error(file + ": not a studio shot file");
      setup.scene = j.at("scene").get<std::string>();
      setup.camera = j.at("camera").get<std::string>();
      setup.width = j.at("size").at(0).get<int>();
      setup.height = j.at("size").at(1).get<int>();
      setup.spp = std::clamp(j.at("spp").get<int>(), 1, render::kMaxSpp);
      auto opened = std::make_unique<ShotScene>(paths->dir, setup, model.guide.width, model.guide.height, context);
      model.guide_from_shot = !model.shot_painting.empty();  // (as saved: a guide painted after it is not told apart)
      if (model.shot_painting.width != opened->width() || model.shot_painting.height != opened->height()) {
        model.shot_painting = Image(opened->width(), opened->height(), 1, kShotUnpainted);
        quantise16(model.shot_painting);
      }
      shot_weight = opened->pull_back(model.shot_painting).weight;
      if (fs::exists(paths->shot + "/render.exr")) shot_picture = opened->picture();
      shot = std::move(opened);
      shot_view = json::parse(render::light_view_to_json(shot->view_file("mask.png")));
    } catch (const std::exception& e) {
      shot.reset();
      shot_view = json();
      message = std::string("the shot could not be opened again: ") + e.what();
    }
  }

  bool do_lightview(const ActionReader& r) {
    r.only({"scene", "spp"});
    render_lightview(r.string("scene", ""), r.integer("spp", 1, 1, 1 << 16));
    return true;
  }
  /// The region as it is (an empty one: all 0 at the guide's size), for region_* to add to.
  Image region_to_edit() const {
    return model.region.empty() ? Image(model.guide.width, model.guide.height, 1, 0.0f) : model.region;
  }
  bool commit_region(Image region) {
    checkpoint();
    model.region = std::move(region);  // a run keeps the region it started with
    unsaved = true;
    return true;
  }
  bool do_region_rect(const ActionReader& r) {
    const json& a = r.a;
    Image region = region_to_edit();
    r.only({"rect"});
    const json& rc = a.contains("rect") ? a.at("rect") : json();
    if (!rc.is_array() || rc.size() != 4) throw bad_action("region_rect.rect must be [x0, y0, x1, y1]");
    int v[4];
    for (int i = 0; i < 4; ++i) {
      if (!rc[i].is_number()) throw bad_action("region_rect.rect must hold numbers");
      v[i] = int(std::lround(std::clamp(rc[i].get<double>(), -1e6, 1e6)));
    }
    const int x0 = std::max(0, std::min(v[0], v[2])), x1 = std::min(region.width, std::max(v[0], v[2]));
    const int y0 = std::max(0, std::min(v[1], v[3])), y1 = std::min(region.height, std::max(v[1], v[3]));
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) region.at(x, y) = 1.0f;
    return commit_region(std::move(region));
  }
  bool do_region_stroke(const ActionReader& r) {
    Image region = region_to_edit();
    r.only({"points", "size"});
    Image painted = region;
    paint_stroke(painted, r.points("points"), r.number("size", 0, 0.5, 4096, true), 0.0, 1.0f);
    for (std::size_t i = 0; i < region.pixels.size(); ++i) region.pixels[i] = painted.pixels[i] > 0.5f ? 1.f : 0.f;
    return commit_region(std::move(region));
  }
  bool do_region_clear(const ActionReader& r) {
    r.only({});
    return commit_region(Image());
  }
  // Leaf edits and selection: on the pattern as the optimiser has it.
  std::size_t leaf_count() {
    sync_pattern_from_optimizer();
    return model.pattern.instances.size();
  }
  bool do_select(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids"});
    model.selection = r.ids(n);
    return true;
  }
  bool do_add(const ActionReader& r) {
    sync_pattern_from_optimizer();
    r.only({"x", "y", "shape", "rot_z", "scale"});
    if (model.pattern.shapes.empty()) {
      model.pattern.shapes = load_shapes(model.shape_sources, model.params.pattern);
    }
    ShapeInstance s;
    s.x = r.number("x", 0.5, -Pattern::kCentreMargin, 1 + Pattern::kCentreMargin, true);
    s.y = r.number("y", 0.5, -Pattern::kCentreMargin, 1 + Pattern::kCentreMargin, true);
    s.shape = std::uint32_t(r.integer("shape", 0, 0, int(model.pattern.shapes.size()) - 1));
    s.rot_z = r.number("rot_z", 0, -Pattern::kMaxRotation, Pattern::kMaxRotation);
    s.scale = r.number("scale", 1, Pattern::kMinScale, Pattern::kMaxScale);
    checkpoint();
    model.pattern.instances.push_back(s);
    model.selection = {std::uint32_t(model.pattern.instances.size() - 1)};
    if (optimizer) optimizer->set_instances(model.pattern.instances);
    unsaved = true;
    return true;
  }
  bool do_delete(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids"});
    const auto ids = r.ids(n);
    checkpoint();
    for (auto it = ids.rbegin(); it != ids.rend(); ++it) model.pattern.instances.erase(model.pattern.instances.begin() + *it);
    model.selection.clear();
    if (optimizer) optimizer->set_instances(model.pattern.instances);
    unsaved = true;
    return true;
  }
  bool do_duplicate(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids", "dx", "dy"});
    const auto ids = r.ids(n);
    const double dx = r.number("dx", 0.02, -2, 2), dy = r.number("dy", 0.02, -2, 2);
    checkpoint();
    model.selection.clear();
    for (std::uint32_t i : ids) {
      ShapeInstance s = model.pattern.instances[i];
      s.x += dx;
      s.y += dy;
      s.locked = false;
      clamp_leaf(s);
      model.pattern.instances.push_back(s);
      model.selection.push_back(std::uint32_t(model.pattern.instances.size() - 1));
    }
    if (optimizer) optimizer->set_instances(model.pattern.instances);
    unsaved = true;
    return true;
  }
  bool do_move(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids", "dx", "dy"});
    const double dx = r.number("dx", 0, -2, 2), dy = r.number("dy", 0, -2, 2);
    edit_leaves(r.ids(n), [&](ShapeInstance& s) { s.x += dx; s.y += dy; clamp_leaf(s); });
    return true;
  }
  bool do_rotate(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids", "degrees"});
    const double d = r.number("degrees", 0, -360, 360, true);
    edit_leaves(r.ids(n), [&](ShapeInstance& s) { s.rot_z += d; clamp_leaf(s); });
    return true;
  }
  bool do_tilt(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids", "rot_x", "rot_y"});
    const double tx = r.number("rot_x", 0, -180, 180), ty = r.number("rot_y", 0, -180, 180);
    edit_leaves(r.ids(n), [&](ShapeInstance& s) { s.rot_x += tx; s.rot_y += ty; clamp_leaf(s); });
    return true;
  }
  bool do_scale(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids", "factor"});
    const double f = r.number("factor", 1, 1e-3, 1e3, true);
    edit_leaves(r.ids(n), [&](ShapeInstance& s) { s.scale *= f; clamp_leaf(s); });
    return true;
  }
  bool do_set_leaf(const ActionReader& r) {
    const std::size_t n = leaf_count();
    r.only({"ids", "layer", "colour", "locked"});
    const auto ids = r.ids(n);
    const bool has_layer = r.has("layer"), has_colour = r.has("colour"), has_locked = r.has("locked");
    const int layer = r.integer("layer", -1, -1, Pattern::kMaxLayers - 1);
    const int colour = r.integer("colour", -1, -1, Pattern::kMaxColours - 1);
    const bool locked = r.boolean("locked", false);
    edit_leaves(ids, [&](ShapeInstance& s) {
      if (has_layer) s.layer = layer;
      if (has_colour) s.colour = colour;
      if (has_locked) s.locked = locked;
    });
    return true;
  }

  /// One row of the table of the pattern workspace's actions: what the public ActionInfo says,
  /// and the handler (null: nothing for the model to do, the action is logged as it is).
  struct Action {
    ActionInfo info;
    bool (State::*handler)(const ActionReader&) = nullptr;
  };
  /// The pattern workspace's actions, in docs/studio.md's order (the material's: material_workspace.cpp).
  static const std::vector<Action>& actions() {
    using U = UndoKind;
    using R = ReplayRule;
    static const std::vector<Action> rows = {
        {{"open", U::None, R::Session, "marks the start of an interactive session"}, nullptr},
        {{"new", U::Step, R::Apply, "a new project: a plain guide of width x height, default parameters"}, &State::do_new},
        {{"load_guide", U::Step, R::Apply, "an image (or builtin:ellipse) resampled into the guide"}, &State::do_load_guide},
        {{"stroke", U::Step, R::Apply, "paints the guide with the brush; reoptimise: the live touch-up"}, &State::do_stroke},
        {{"fill", U::Step, R::Apply, "fills the guide with one value"}, &State::do_fill},
        {{"set", U::Step, R::Apply, "sets one key of [pattern], [soften] or [motion]"}, &State::do_set},
        {{"shapes", U::Step, R::Apply, "the shape sources of the pattern"}, &State::do_shapes},
        {{"start", U::Run, R::Apply, "starts a run (fresh, in the region, N iterations)"}, &State::do_start},
        {{"pause", U::None, R::Apply, "pauses the run"}, &State::do_pause},
        {{"resume", U::None, R::Apply, "resumes the paused run"}, &State::do_resume},
        {{"stop", U::None, R::Apply, "ends the run"}, &State::do_stop},
        {{"end", U::None, R::Recorded, "the run ended by itself (written by the studio)"}, &State::do_end},
        {{"wait", U::None, R::ReplayOnly, "lets the run go until it ends by itself"}, &State::do_wait},
        {{"select", U::None, R::Apply, "selects leaves"}, &State::do_select},
        {{"move", U::Step, R::Apply, "moves leaves in the plane"}, &State::do_move},
        {{"rotate", U::Step, R::Apply, "rotates leaves in the plane"}, &State::do_rotate},
        {{"tilt", U::Step, R::Apply, "tilts leaves out of the plane"}, &State::do_tilt},
        {{"scale", U::Step, R::Apply, "scales leaves"}, &State::do_scale},
        {{"delete", U::Step, R::Apply, "deletes leaves"}, &State::do_delete},
        {{"duplicate", U::Step, R::Apply, "duplicates leaves (the copies become the selection)"}, &State::do_duplicate},
        {{"add", U::Step, R::Apply, "adds a leaf"}, &State::do_add},
        {{"set_leaf", U::Step, R::Apply, "sets leaves' layer, colour or lock"}, &State::do_set_leaf},
        {{"region_rect", U::Step, R::Apply, "adds a rectangle to the region"}, &State::do_region_rect},
        {{"region_stroke", U::Step, R::Apply, "adds a stroke to the region"}, &State::do_region_stroke},
        {{"region_clear", U::Step, R::Apply, "clears the region"}, &State::do_region_clear},
        {{"undo", U::History, R::Apply, "undoes the last step (ends a run)"}, &State::do_undo_or_redo},
        {{"redo", U::History, R::Apply, "redoes the last undone step"}, &State::do_undo_or_redo},
        {{"save", U::None, R::Apply, "writes the project's files and removes the autosave"}, &State::do_save},
        {{"discard", U::None, R::Apply, "closing without saving: removes the autosave"}, &State::do_discard},
        {{"lightview", U::None, R::Apply, "renders the light view into lightview.png"}, &State::do_lightview},
        {{"shot_open", U::Step, R::Apply, "opens the Shot workspace on a camera of a scene; the guide becomes the pull-back"}, &State::do_shot_open},
        {{"shot_render", U::None, R::Apply, "renders the camera picture (and its AOVs) that the Shot tab re-lights live"}, &State::do_shot_render},
        {{"shot_stroke", U::Step, R::Apply, "paints the shot with the brush; the guide becomes its pull-back"}, &State::do_shot_stroke},
        {{"shot_fill", U::Step, R::Apply, "fills the shot's painting with one value"}, &State::do_shot_fill},
        {{"shot_clear", U::Step, R::Apply, "the shot's painting back to unpainted (mid-grey)"}, &State::do_shot_clear},
        {{"export", U::None, R::Apply, "writes the pattern, a mask, the soft mask, frames or the video"}, &State::do_export},
        {{"view", U::None, R::App, "the app's own view state"}, &State::do_view},
        {{"screenshot", U::None, R::App, "the app writes the window to a file"}, &State::do_screenshot},
    };
    return rows;
  }

  // --- applying one action -------------------------------------------------------------------
  /// Applies `a`; returns whether it is to be logged. Throws on failure (nothing changed:
  /// every action validates before it changes the model, or restores it).
  bool apply(const json& a) {
    const std::string what = a.at("do").get<std::string>();
    const ActionReader r{a, what};
    if (MaterialWorkspace::is_action(what)) return material->apply(a);
    const Action* act = find_action(actions(), what);
    if (!act) throw bad_action("\"" + what + "\" is not an action");
    const bool logged = act->handler ? (this->*act->handler)(r) : true;
    return logged && act->info.replay != ReplayRule::ReplayOnly;
  }

  /// Applies and logs one action; a failure restores nothing (apply validates first) and is
  /// rethrown in Replay, shown in Interactive.
  void apply_and_log(const json& a) {
    try {
      message.clear();
      if (apply(a)) {
        json logged = a;
        logged.erase("iteration");
        record(std::move(logged));
      }
      if (run != RunState::Running) autosave();
    } catch (const Error& e) {
      if (mode == Mode::Replay) throw;
      message = e.what();
    } catch (const std::exception& e) {
      if (mode == Mode::Replay) throw Error(std::string("studio: ") + e.what());
      message = std::string("studio: ") + e.what();
    }
    publish();
  }

  void worker_loop() {
    std::unique_lock lock(mu);
    for (;;) {
      cv.wait(lock, [&] { return quit || !queue.empty() || run == RunState::Running; });
      if (!queue.empty()) {  // actions submitted before the Studio is destroyed still apply
        json a = std::move(queue.front());
        queue.pop_front();
        busy = true;
        lock.unlock();
        apply_and_log(a);
        lock.lock();
        busy = false;
        cv.notify_all();
        continue;
      }
      if (quit) break;
      interrupt.reset();  // the queue is empty: nothing asked to interrupt this iteration yet
      lock.unlock();
      bool going = true;
      try {
        going = step_once();
      } catch (const std::exception& e) {
        end_run_silently();
        message = std::string("optimisation failed: ") + e.what();
        going = false;
      }
      const auto now = std::chrono::steady_clock::now();
      const bool due = std::chrono::duration<double>(now - last_publish).count() >= kPublishInterval;
      if (!going || due) publish(/*images=*/false);
      if (!going || std::chrono::duration<double>(now - last_autosave).count() >= kAutosaveInterval) {
        try {
          autosave();
        } catch (const std::exception& e) {
          message = std::string("autosave failed: ") + e.what();
        }
      }
      lock.lock();
      if (!going) cv.notify_all();
    }
  }
};

Studio::Studio(const std::string& dir, ExecutionContext& context, Mode mode)
    : paths_(dir), mode_(mode), state_(std::make_unique<State>(context)) {
  State& s = *state_;
  s.paths = &paths_;
  s.mode = mode;
  s.open_project();
  s.reopen_shot();
  s.material = std::make_unique<MaterialWorkspace>(dir, context);
  try {
    s.material->open_existing();
  } catch (const Error& e) {
    s.message = std::string("material workspace: ") + e.what();
  }
  if (mode == Mode::Interactive) {
    if (fs::exists(paths_.log)) {
      try {
        s.log = read_json_file(paths_.log);  // bounded: depth, values, size (json_reader.h)
      } catch (const Error&) {
        throw;
      } catch (const std::exception& e) {
        throw Error(paths_.log + ": not a studio action log: " + e.what(), ErrorKind::Input);
      }
      if (!s.log.is_array()) throw Error(paths_.log + ": an action log is a JSON array", ErrorKind::Input);
    }
    s.record(json{{"do", "open"}});
  }
  s.publish();
  s.last_autosave = std::chrono::steady_clock::now();
  if (mode == Mode::Interactive) s.worker = std::thread([this] { state_->worker_loop(); });
}

Studio::~Studio() {
  State& s = *state_;
  if (s.worker.joinable()) {
    {
      std::lock_guard lock(s.mu);
      s.quit = true;
      s.interrupt.request();
    }
    s.cv.notify_all();
    s.worker.join();
  }
  try {
    if (s.run != RunState::Idle) {
      s.finish_run(StopReason::Interrupted, false);
      s.record(json{{"do", "stop"}});
    }
  } catch (const std::exception& e) {
    // A destructor must not throw; say what was lost instead of losing it silently.
    std::fprintf(stderr, "chiaro studio: on close, the run could not be finished and logged: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "chiaro studio: on close, the run could not be finished and logged (unknown error)\n");
  }
}

namespace {
void check_action(const json& a) {
  if (!a.is_object()) throw bad_action("an action must be a JSON object");
  if (!a.contains("do") || !a.at("do").is_string()) throw bad_action("an action needs \"do\": NAME");
  const std::string name = a.at("do").get<std::string>();
  if (!find_action(Studio::actions(), name) && !MaterialWorkspace::is_action(name)) {
    throw bad_action("\"" + name + "\" is not an action (docs/studio.md lists them)");
  }
  if (a.contains("iteration") && (!a.at("iteration").is_number_integer() || a.at("iteration").get<long long>() < 0)) {
    throw bad_action(name + ".iteration must be an integer >= 0");
  }
}
}  // namespace

const std::vector<ActionInfo>& Studio::actions() {
  static const std::vector<ActionInfo> infos = action_infos(State::actions());
  return infos;
}

void Studio::submit(const json& action) {
  check_action(action);
  State& s = *state_;
  if (mode_ == Mode::Replay) {
    s.apply_and_log(action);
    return;
  }
  {
    std::lock_guard lock(s.mu);
    s.queue.push_back(action);
    const std::string name = action.at("do").get<std::string>();
    if (name == "pause" || name == "stop") s.interrupt.request();  // now, not after the iteration
  }
  s.cv.notify_all();
}

bool Studio::snapshot(Document& out) const {
  std::lock_guard lock(state_->mu);
  const Document& d = state_->doc;
  if (out.version == d.version) return false;
  out.version = d.version;
  out.params = d.params;
  out.soften = d.soften;
  out.motion = d.motion;
  out.shape_sources = d.shape_sources;
  if (out.images_version != d.images_version) {
    out.guide = d.guide;
    out.region = d.region;
    out.lightview = d.lightview;
    out.shot_open = d.shot_open;
    out.shot_camera = d.shot_camera;
    out.shot_width = d.shot_width;
    out.shot_height = d.shot_height;
    out.shot_painting = d.shot_painting;
    out.shot_base = d.shot_base;
    out.shot_sun = d.shot_sun;
    out.shot_uv = d.shot_uv;
    out.shot_wrap_black = d.shot_wrap_black;
    out.shot_nearest = d.shot_nearest;
    out.images_version = d.images_version;
  }
  out.mask = d.mask;
  out.pattern = d.pattern;
  out.selection = d.selection;
  out.run = d.run;
  append_history(out, d.history, d.run_id);
  out.iterations_per_s = d.iterations_per_s;
  out.can_undo = d.can_undo;
  out.can_redo = d.can_redo;
  out.unsaved = d.unsaved;
  out.message = d.message;
  return true;
}

bool Studio::material_snapshot(MaterialDocument& out) const { return state_->material->snapshot(out); }

MaterialWorkspace& Studio::material() { return *state_->material; }

void Studio::replay(const std::string& log_path, const std::function<void(const json&)>& on_action) {
  json log;
  try {
    log = read_json_file(log_path);  // bounded: an action nested 10^5 deep is refused, not recursed into
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(log_path + ": not a studio action log: " + e.what(), ErrorKind::Input);
  }
  try {
    replay(log, on_action);
  } catch (const Error& e) {
    throw Error(log_path + ": " + e.what(), e.kind());
  }
}

void Studio::replay(const json& actions, const std::function<void(const json&)>& on_action) {
  if (mode_ != Mode::Replay) throw Error("studio: replay needs a Studio in Mode::Replay");
  if (!actions.is_array()) throw bad_action("an action log is a JSON array");
  State& s = *state_;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const json& a = actions[i];
    try {
      check_action(a);
      if (a.contains("iteration")) {
        const long long target = a.at("iteration").get<long long>();
        while (s.run == RunState::Running && s.iteration() < target && s.step_once()) {
        }
      }
      s.apply_and_log(a);
    } catch (const Error& e) {
      throw Error("action " + std::to_string(i) + ": " + e.what(), e.kind());
    }
    if (on_action) on_action(a);
  }
}

void Studio::flush() {
  State& s = *state_;
  if (mode_ == Mode::Replay) return;
  std::unique_lock lock(s.mu);
  s.cv.wait(lock, [&] { return s.queue.empty() && !s.busy; });
}

void Studio::wait_idle() {
  State& s = *state_;
  if (mode_ == Mode::Replay) return;
  std::unique_lock lock(s.mu);
  s.cv.wait(lock, [&] { return s.queue.empty() && !s.busy && s.doc.run != RunState::Running; });
}

}  // namespace chiaro::studio
