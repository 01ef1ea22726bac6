// chiaro studio — the material workspace (see material.h): the project's scene, painting
// through the library's paint_strokes, the curve, colours, undo, and the files that the
// CLI's shade and paint reproduce.
#include "chiaro/studio/material.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <toml++/toml.h>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/colour.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/core/image.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/core/math.h"
#include "chiaro/material/brightness_file.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/studio/studio.h"

namespace chiaro::studio {

namespace fs = std::filesystem;
using nlohmann::json;
using chiaro::Vec3;

namespace {

constexpr std::size_t kMaxMaterialUndo = 64;

/// "builtin:figure": the demo scene's figure with the interpolative material (the text of
/// examples/studio/figure.toml, so a log that opens it replays anywhere).
constexpr const char* kBuiltinFigure = "builtin:figure";
constexpr const char* kFigureScene = R"([render]
size = [480, 270]
spp = 1
seed = 1
camera = "main"

[sun]
direction = [-0.45, 1.0, 0.35]

[ambient]
sky = [0.09, 0.11, 0.15]
ground = [0.05, 0.045, 0.04]

[[object]]
name = "ground"
primitive = "plane"
scale = [40, 1, 40]
material = { albedo = "#9e968a" }

[[object]]
name = "figure"
primitive = "statue"
rotate = [0, 20, 0]
[object.material]
type = "interpolative"
dim = "#2b2e61"
mid = "#c77350"
high = "#ffedad"
curve = "smooth"

[[camera]]
name = "main"
position = [3.0, 3.1, 3.9]
look_at = [0.15, 0.8, 0.2]
fov = 36
)";

Error bad(const std::string& what) { return Error("studio action: " + what, ErrorKind::Input); }

/// The index of a tone name (dim 0, mid 1, high 2), -1 for another.
int tone_index(const std::string& tone) { return tone == "dim" ? 0 : tone == "mid" ? 1 : tone == "high" ? 2 : -1; }

// Reads an action's parameters; every message names the action and key.
struct Reader {
  const json& a;
  std::string name;
  std::string where(const std::string& k) const { return name + "." + k; }
  bool has_key(const std::string& k) const { return a.contains(k); }
  void only(std::initializer_list<const char*> keys) const {
    for (const auto& [k, v] : a.items()) {
      if (k == "do" || k == "iteration") continue;
      bool known = false;
      for (const char* key : keys) known = known || k == key;
      if (!known) throw bad(where(k) + ": unknown key");
    }
  }
  double number(const std::string& k, double fallback, double lo, double hi, bool required = false) const {
    if (!a.contains(k)) {
      if (required) throw bad(where(k) + " is required");
      return fallback;
    }
    if (!a.at(k).is_number()) throw bad(where(k) + " must be a number");
    const double d = a.at(k).get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) {
      std::ostringstream m;
      m << where(k) << " = " << d << " is out of range [" << lo << ", " << hi << "]";
      throw bad(m.str());
    }
    return d;
  }
  int integer(const std::string& k, int fallback, int lo, int hi, bool required = false) const {
    if (!a.contains(k)) {
      if (required) throw bad(where(k) + " is required");
      return fallback;
    }
    if (!a.at(k).is_number_integer()) throw bad(where(k) + " must be an integer");
    const long long i = a.at(k).get<long long>();
    if (i < lo || i > hi) {
      throw bad(where(k) + " = " + std::to_string(i) + " is out of range [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]");
    }
    return int(i);
  }
  std::string string(const std::string& k, const std::string& fallback, bool required = false) const {
    if (!a.contains(k)) {
      if (required) throw bad(where(k) + " is required");
      return fallback;
    }
    if (!a.at(k).is_string()) throw bad(where(k) + " must be a string");
    return a.at(k).get<std::string>();
  }
  bool boolean(const std::string& k, bool fallback) const {
    if (!a.contains(k)) return fallback;
    if (!a.at(k).is_boolean()) throw bad(where(k) + " must be true or false");
    return a.at(k).get<bool>();
  }
  std::array<int, 2> size(const std::string& k, bool required) const {
    if (!a.contains(k)) {
      if (required) throw bad(where(k) + " is required ([width, height] of the view)");
      return {0, 0};
    }
    const json& v = a.at(k);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
        v[0].get<long long>() < 1 || v[1].get<long long>() < 1 || v[0].get<long long>() > render::kMaxStrokeImageSide ||
        v[1].get<long long>() > render::kMaxStrokeImageSide) {
      throw bad(where(k) + " must be [width, height], integers in [1, " + std::to_string(render::kMaxStrokeImageSide) +
                "]");
    }
    return {int(v[0].get<long long>()), int(v[1].get<long long>())};
  }
  std::vector<Vec2> path(const std::string& k) const {
    if (!a.contains(k) || !a.at(k).is_array() || a.at(k).empty()) throw bad(where(k) + " must be a non-empty array of [x, y]");
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < a.at(k).size(); ++i) {
      const json& p = a.at(k)[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
        throw bad(where(k) + "[" + std::to_string(i) + "] must be [x, y]");
      }
      const double x = p[0].get<double>(), y = p[1].get<double>();
      if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > render::kMaxStrokePosition ||
          std::abs(y) > render::kMaxStrokePosition) {
        throw bad(where(k) + "[" + std::to_string(i) + "] is not a finite position within 1e6");
      }
      out.push_back({float(x), float(y)});
    }
    return out;
  }
};

/// The first line of the scene file the material workspace writes.
constexpr std::string_view kSceneComment = "chiaro studio: the material workspace's scene (written by the studio; docs/studio.md)";

toml::array vec3(Vec3 v) { return toml::array{double(v.x), double(v.y), double(v.z)}; }

bool same_camera(const render::Camera& a, const render::Camera& b) {
  const auto eq = [](Vec3 x, Vec3 y) { return x.x == y.x && x.y == y.y && x.z == y.z; };
  return a.orthographic == b.orthographic && eq(a.position, b.position) && eq(a.forward, b.forward) && eq(a.up, b.up) &&
         a.fov == b.fov && a.width == b.width;
}

std::unique_ptr<render::LightMask> scene_mask(const render::Scene& scene) {
  if (scene.sun.mask.empty()) return nullptr;
  if (has_frame_marker(scene.sun.mask)) {
    throw Error("light mask '" + scene.sun.mask + "': the material workspace takes one mask frame, not a sequence");
  }
  return std::make_unique<render::LightMask>(render::load_light_mask(scene.sun.mask, scene.sun));
}

}  // namespace

render::Camera OrbitCamera::camera(const std::string& name) const {
  const float y = yaw * kPiF / 180.0f, p = pitch * kPiF / 180.0f;
  render::Camera c;
  c.name = name;
  c.position = target + Vec3{std::cos(p) * std::sin(y), std::sin(p), std::cos(p) * std::cos(y)} * distance;
  // As the scene reader: forward = normalize(direction), the direction written as it is.
  c.forward = chiaro::normalize(target - c.position);
  c.up = {0, 1, 0};
  c.fov = fov;
  return c;
}

const char* to_string(MaterialView v) {
  switch (v) {
    case MaterialView::Edited: return "edited";
    case MaterialView::Default: return "default";
    case MaterialView::Lambert: return "lambert";
    case MaterialView::Split: return "split";
  }
  return "?";
}

struct MaterialWorkspace::Impl {
  Impl(std::string dir, ExecutionContext& c) : project(std::move(dir)), context(c) {}

  std::string project;
  ExecutionContext& context;

  // --- the open scene (owned by the applying thread) ----------------------------------------
  bool open = false;
  std::string scene_path;  ///< project/scene.toml
  toml::table table;       ///< its content, as the studio writes it
  std::unique_ptr<render::Scene> scene;
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<render::LightMask> mask;
  std::size_t object = 0;
  std::shared_ptr<const MaterialGeometry> geometry;

  OrbitCamera orbit;
  std::string look_through;
  MaterialView view = MaterialView::Edited;
  BrushSettings brush;
  std::string last_rendering;
  int view_cameras = 0;  ///< "studio_view_N" cameras added for strokes
  HsvStep hsv;           ///< the document's HSV step (material.json keeps it for reopening)
  /// The tones' textures as published: textures[t] holds the image of im().textures[t]
  /// (null when it is empty), replaced only when that tone's texture changes, so
  /// snapshots share it.
  std::array<std::shared_ptr<const Image>, 3> textures;

  // The stroke segment: the strokes since `base` (null: f_s), what an export writes.
  struct Segment {
    std::shared_ptr<const std::vector<float>> base;
    std::vector<render::Stroke> strokes;
  } segment;

  struct Undo {
    std::vector<float> values;
    bool has_edits = false;
    ShadingCurve curve;
    std::array<Rgb, 3> colours;
    std::array<std::string, 3> texture_paths;
    std::array<std::shared_ptr<const Image>, 3> textures;  ///< the published images (null = none)
    HsvStep hsv;
    Segment segment;
  };
  std::vector<Undo> undo, redo;

  // --- published (guarded by mu) ---------------------------------------------------------------
  mutable std::mutex mu;
  MaterialDocument doc;

  InterpolativeMaterial& im() { return *scene->objects[object].material.interpolative; }

  void require_open(const std::string& what) const {
    if (!open) throw Error(what + ": no scene is open in the material workspace (mat_open first)", ErrorKind::Input);
  }

  render::Camera current_camera() const {
    if (!look_through.empty()) return scene->camera(look_through);
    return orbit.camera("studio_orbit");
  }

  // --- scene.toml ------------------------------------------------------------------------------
  toml::table& object_material() {
    toml::array* objs = table.get_as<toml::array>("object");
    if (!objs || object >= objs->size() || !objs->get(object)->is_table()) {
      throw Error(scene_path + ": [[object]] " + std::to_string(object) + " is missing");
    }
    toml::table& o = *objs->get(object)->as_table();
    if (!o.get_as<toml::table>("material")) o.insert_or_assign("material", toml::table{});
    return *o.get_as<toml::table>("material");
  }
  void write_material_keys() {
    toml::table& m = object_material();
    toml::array pts;
    for (const CurvePoint& p : im().curve.points()) pts.push_back(toml::array{double(p.x), double(p.y)});
    m.insert_or_assign("curve", std::move(pts));
    const char* tones[3] = {"dim", "mid", "high"};
    for (int t = 0; t < 3; ++t) {
      const Rgb& c = im().colours[std::size_t(t)];
      m.insert_or_assign(tones[t], toml::array{double(c[0]), double(c[1]), double(c[2])});
      const std::string key = std::string(tones[t]) + "_texture";
      const std::string& tex = im().texture_paths[std::size_t(t)];
      if (tex.empty()) {
        m.erase(key);
      } else {
        const fs::path rel = fs::absolute(tex).lexically_normal().lexically_relative(fs::absolute(project).lexically_normal());
        m.insert_or_assign(key, rel.empty() ? tex : rel.generic_string());
      }
    }
  }
  void add_camera_table(const render::Camera& c, const Vec3& direction) {
    if (!table.get_as<toml::array>("camera")) table.insert_or_assign("camera", toml::array{});
    toml::array& cams = *table.get_as<toml::array>("camera");
    for (std::size_t i = 0; i < cams.size(); ++i) {  // replace a camera of the same name
      const toml::table* t = cams.get(i)->as_table();
      if (t && t->get_as<std::string>("name") && t->get_as<std::string>("name")->get() == c.name) {
        cams.erase(cams.begin() + std::ptrdiff_t(i));
        break;
      }
    }
    toml::table t;
    t.insert_or_assign("name", c.name);
    t.insert_or_assign("position", vec3(c.position));
    t.insert_or_assign("direction", vec3(direction));
    t.insert_or_assign("up", vec3(c.up));
    t.insert_or_assign("fov", double(c.fov));
    cams.push_back(std::move(t));
  }
  void write_scene() {
    write_material_keys();
    render::write_scene_file(scene_path, table, kSceneComment);
  }

  /// Adds the orbit camera as a scene camera (for strokes and renderings) named `name`, or
  /// returns the scene camera looked through.
  std::string camera_for(const std::string& wanted) {
    if (!look_through.empty() && wanted.empty()) return look_through;
    const render::Camera cam = current_camera();
    std::string name = wanted;
    if (name.empty()) {
      for (const render::Camera& c : scene->cameras) {  // the same view again: the same camera
        if (c.name.rfind("studio_view_", 0) == 0 && same_camera(c, cam)) return c.name;
      }
      for (;;) {
        name = "studio_view_" + std::to_string(++view_cameras);
        bool used = false;
        for (const render::Camera& c : scene->cameras) used = used || c.name == name;
        if (!used) break;
      }
    }
    render::Camera c = cam;
    c.name = name;
    const Vec3 direction = look_through.empty() ? orbit.target - c.position : c.forward;
    bool replaced = false;
    for (render::Camera& e : scene->cameras) {
      if (e.name == name) {
        e = c;
        replaced = true;
      }
    }
    if (!replaced) scene->cameras.push_back(c);
    add_camera_table(c, direction);
    return name;
  }

  // --- opening ---------------------------------------------------------------------------------
  /// The project's record of the painted object (material.json), for open_existing.
  std::string record_path() const { return (fs::path(project) / "material.json").string(); }
  /// Writes material.json: the painted object `name` and the HSV step `h`.
  void write_record(const std::string& name, const HsvStep& h) const {
    const json rec{{"format", "chiaro-studio-material"},
                   {"object", name},
                   {"hsv", {{"enabled", h.enabled}, {"threshold", double(h.threshold)}, {"percent", double(h.percent)}}}};
    write_text_file(record_path(), rec.dump() + "\n");
  }

  /// `first_if_several`: with no object named and several interpolative ones, the first
  /// (a project from before material.json); else that is an error naming them.
  void open_scene(const std::string& source, const std::string& object_name, bool first_if_several = false) {
    const std::string target = (fs::path(project) / "scene.toml").string();
    std::error_code ec;
    const bool same = fs::exists(source) && fs::exists(target) && fs::equivalent(source, target, ec);
    const bool builtin = source == kBuiltinFigure;
    if (!fs::exists(source) && !builtin) throw Error("scene '" + source + "' does not exist", ErrorKind::Input);
    // The built-in figure is the studio's own text; a file is read as every scene file is
    // (its size capped, a syntax error named by file, line and column).
    toml::table t = builtin ? toml::parse(std::string_view(kFigureScene), std::string_view("builtin:figure"))
                            : parse_config_file(source);
    if (!same && !builtin) {  // the project's own copy, every relative path rebased onto the project folder
      render::rebase_scene_files(t, fs::path(source).parent_path().string(), project);
    }
    // Read it as the CLI will: written first (never over the input), then loaded from there.
    const std::string text = render::scene_file_text(t, kSceneComment);
    // Validate before anything is written: load from a temporary next to the target.
    const std::string tmp = temporary_path_for(target);
    std::unique_ptr<render::Scene> sc;
    try {
      write_text_file(tmp, text);
      sc = std::make_unique<render::Scene>(render::load_scene(tmp));
      fs::remove(tmp, ec);
    } catch (...) {
      fs::remove(tmp, ec);
      throw;
    }
    std::size_t obj = 0;
    if (first_if_several && object_name.empty()) {
      obj = sc->objects.size();
      for (std::size_t i = 0; i < sc->objects.size() && obj == sc->objects.size(); ++i)
        if (sc->objects[i].material.interpolative) obj = i;
      if (obj == sc->objects.size()) obj = render::interpolative_object(*sc, "");  // none: its message
    } else {
      obj = render::interpolative_object(*sc, object_name);
    }
    std::unique_ptr<render::LightMask> mk = scene_mask(*sc);
    write_text_file(target, text);
    write_record(sc->objects[obj].name, hsv);
    sc->path = target;
    // The loaded paths name the temporary's folder = the project folder: the same files.
    install(std::move(t), std::move(sc), std::move(mk), obj, target);
  }

  void install(toml::table t, std::unique_ptr<render::Scene> sc, std::unique_ptr<render::LightMask> mk,
               std::size_t obj, const std::string& target) {
    renderer.reset();
    table = std::move(t);
    scene = std::move(sc);
    mask = std::move(mk);
    object = obj;
    scene_path = target;
    renderer = std::make_unique<render::Renderer>(*scene, context);
    build_geometry();
    open = true;
    look_through.clear();
    frame();
    undo.clear();
    redo.clear();
    segment = {};
    if (im().has_edits) segment.base = std::make_shared<const std::vector<float>>(im().samples.values());
    view_cameras = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      textures[k] = im().textures[k].empty() ? nullptr : std::make_shared<const Image>(im().textures[k]);
    }
  }

  /// What the viewport draws, from the scene as placed (and the renderer's light).
  void build_geometry() {
    auto g = std::make_shared<MaterialGeometry>();
    for (const render::SceneObject& o : scene->objects) {
      MaterialGeometry::Object go;
      go.name = o.name;
      for (const Vec3& v : o.mesh.vertices) go.positions.insert(go.positions.end(), {v[0], v[1], v[2]});
      for (const Vec3& n : o.mesh.normals) go.normals.insert(go.normals.end(), {n[0], n[1], n[2]});
      for (const auto& tri : o.mesh.triangles) go.indices.insert(go.indices.end(), {tri[0], tri[1], tri[2]});
      if (o.mesh.has_uvs()) {
        go.uvs.reserve(2 * o.mesh.uvs.size());
        for (const Vec2& uv : o.mesh.uvs) go.uvs.insert(go.uvs.end(), {uv[0], uv[1]});
      }
      go.albedo = {o.material.albedo.x, o.material.albedo.y, o.material.albedo.z};
      g->objects.push_back(std::move(go));
    }
    g->painted = object;
    g->samples = im().samples;
    // The Lambert term: f_s of the linear curve (clamp(L, 0, 1)), the renderer's own light.
    const ShadingCurve curve = im().curve;
    im().curve = ShadingCurve::linear();
    g->lambert = renderer->default_brightness(object, mask.get());
    im().curve = curve;
    Vec3 lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
    for (const Vec3& v : scene->objects[object].mesh.vertices) {
      lo = {std::min(lo.x, v[0]), std::min(lo.y, v[1]), std::min(lo.z, v[2])};
      hi = {std::max(hi.x, v[0]), std::max(hi.y, v[1]), std::max(hi.z, v[2])};
    }
    g->lo = lo;
    g->hi = hi;
    g->scene_cameras = scene->cameras;
    g->sun = {scene->sun.direction.x, scene->sun.direction.y, scene->sun.direction.z};
    geometry = std::move(g);
  }

  /// mat_place: the painted object moved, rotated or scaled; its samples (and edits) move
  /// with it (object-space layout), the renderer is rebuilt for the new positions.
  void place(const Reader& r) {
    render::Placement pl = scene->objects[object].placement;
    const auto vec = [&](const char* key, Vec3& out) {
      if (!r.has_key(key)) return;
      const json& v = r.a.at(key);
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
        throw bad(r.where(key) + " must be [x, y, z]");
      }
      const Vec3 x{v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
      if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z) || std::abs(x.x) > 1e6f ||
          std::abs(x.y) > 1e6f || std::abs(x.z) > 1e6f) {
        throw bad(r.where(key) + " must be finite, within 1e6");
      }
      out = x;
    };
    vec("translate", pl.translate);
    vec("rotate", pl.rotate);
    if (r.has_key("scale")) {
      const float k = float(r.number("scale", 1, -1e6, 1e6));
      if (!(std::abs(k) > 1e-6f)) throw bad(r.where("scale") + " must be non-zero");
      pl.scale = {k, k, k};
    }
    render::SceneObject moved = scene->objects[object];
    moved.placement = pl;
    render::place_object(moved);  // throws before any change
    renderer.reset();
    scene->objects[object] = std::move(moved);
    renderer = std::make_unique<render::Renderer>(*scene, context);
    toml::array* objs = table.get_as<toml::array>("object");
    toml::table& o = *objs->get(object)->as_table();
    o.insert_or_assign("translate", vec3(pl.translate));
    o.insert_or_assign("rotate", vec3(pl.rotate));
    o.insert_or_assign("scale", vec3(pl.scale));
    build_geometry();
    if (im().has_edits) {  // strokes picked on the old placement replay only from here
      segment.base = std::make_shared<const std::vector<float>>(im().samples.values());
      segment.strokes.clear();
    }
  }

  void frame() {
    const Vec3 c = (geometry->lo + geometry->hi) * 0.5f;
    const float r = std::max(0.5f * chiaro::length(geometry->hi - geometry->lo), 1e-3f);
    orbit.target = c;
    orbit.distance = r / std::sin(0.5f * orbit.fov * kPiF / 180.0f);
  }

  // --- undo ---------------------------------------------------------------------------------------
  Undo state() {
    Undo u;
    u.values = im().samples.values();
    u.has_edits = im().has_edits;
    u.curve = im().curve;
    u.colours = im().colours;
    u.texture_paths = im().texture_paths;
    u.textures = textures;
    u.hsv = hsv;
    u.segment = segment;
    return u;
  }
  void restore(Undo u) {
    im().samples.values() = std::move(u.values);
    im().has_edits = u.has_edits;
    im().curve = std::move(u.curve);
    im().colours = u.colours;
    im().texture_paths = std::move(u.texture_paths);
    for (std::size_t t = 0; t < 3; ++t) {
      if (u.textures[t] != textures[t]) im().textures[t] = u.textures[t] ? *u.textures[t] : Image{};
    }
    textures = std::move(u.textures);
    hsv = u.hsv;
    segment = std::move(u.segment);
  }
  void checkpoint() {
    undo.push_back(state());
    if (undo.size() > kMaxMaterialUndo) undo.erase(undo.begin());
    redo.clear();
  }

  const std::vector<float>& defaults() { return renderer->default_brightness(object, mask.get()); }

  void set_curve(ShadingCurve c) {
    checkpoint();
    if (im().has_edits) {  // f_s changes: the strokes so far cannot be replayed from it
      segment.base = std::make_shared<const std::vector<float>>(im().samples.values());
      segment.strokes.clear();
    }
    im().curve = std::move(c);
  }

  std::string out_path(const Reader& r, const std::string& key, const std::string& fallback) const {
    std::string p = r.string(key, fallback);
    if (p.empty()) throw bad(r.where(key) + " must not be empty");
    if (!fs::path(p).is_absolute()) p = (fs::path(project) / p).string();
    require_not_project_file(ProjectPaths(project), p, r.where(key));
    return p;
  }
  /// Refuses to write over one of the scene's inputs (meshes, textures, the mask, the
  /// brightness file) or the scene itself.
  void require_not_input(const std::string& out, const std::string& what) const {
    std::vector<std::string> inputs{scene_path, scene->sun.mask};
    for (const auto& o : scene->objects) {
      inputs.push_back(o.source);
      inputs.push_back(o.material.texture_path);
      if (o.material.interpolative) {
        for (const auto& p : o.material.interpolative->texture_paths) inputs.push_back(p);
        inputs.push_back(o.material.interpolative->brightness_path);
      }
    }
    std::error_code ec;
    for (const std::string& in : inputs) {
      if (in.empty() || !fs::exists(in, ec) || !fs::exists(out, ec)) continue;
      if (fs::equivalent(in, out, ec)) throw Error(what + " '" + out + "' is an input of the scene ('" + in + "')");
    }
  }

  void save_brightness_file() {
    const std::string name = scene->objects[object].name;
    const fs::path dir = fs::path(project) / "brightness";
    fs::create_directories(dir);
    const std::string path = (dir / (name + kBrightnessExtension)).string();
    if (!im().has_edits) {  // nothing painted yet: f_s is the brightness
      im().samples.set_values(defaults());
      im().has_edits = true;
    }
    save_edits(path, im());
    im().brightness_path = path;
    object_material().insert_or_assign("brightness", "brightness/" + name + kBrightnessExtension);
    write_scene();
  }

  // --- actions ------------------------------------------------------------------------------------
  /// The tone `key` names (required): 0 dim, 1 mid, 2 high.
  static int tone(const Reader& r, const std::string& key) {
    const std::string name = r.string(key, "", true);
    const int t = tone_index(name);
    if (t < 0) throw bad(r.where(key) + " = \"" + name + "\" is not dim, mid or high");
    return t;
  }

  // Each handler validates before it changes the document (the table below dispatches to it);
  // it returns whether the action is to be logged.
  bool do_open(const Reader& r) {
    r.only({"scene", "object"});
    std::string src = r.string("scene", "", true);
    if (src != kBuiltinFigure && !fs::path(src).is_absolute()) src = (fs::path(project) / src).string();
    open_scene(src, r.string("object", ""));
    return true;
  }
  /// Orbit, pan and zoom move the free camera only.
  void require_free_camera(const std::string& what) const {
    if (!look_through.empty()) {
      throw Error(what + ": the view looks through camera '" + look_through + "' (locked); mat_look {} frees it");
    }
  }
  bool do_orbit(const Reader& r) {
    require_free_camera(r.name);
    r.only({"yaw", "pitch"});
    orbit.yaw = float(std::fmod(orbit.yaw + r.number("yaw", 0, -1e4, 1e4), 360.0));
    orbit.pitch = float(std::clamp(orbit.pitch + r.number("pitch", 0, -1e4, 1e4), -89.0, 89.0));
    return true;
  }
  bool do_pan(const Reader& r) {
    require_free_camera(r.name);
    r.only({"x", "y"});  // in view heights
    const render::Camera c = current_camera();
    const Vec3 right = chiaro::normalize(chiaro::cross(c.forward, c.up));
    const Vec3 up = chiaro::cross(right, c.forward);
    const float h = 2.0f * orbit.distance * std::tan(0.5f * orbit.fov * kPiF / 180.0f);
    orbit.target = orbit.target + (right * float(r.number("x", 0, -100, 100)) + up * float(r.number("y", 0, -100, 100))) * h;
    return true;
  }
  bool do_zoom(const Reader& r) {
    require_free_camera(r.name);
    r.only({"factor"});
    orbit.distance = float(std::clamp(orbit.distance * r.number("factor", 1, 1e-3, 1e3), 1e-3, 1e6));
    return true;
  }
  bool do_frame(const Reader& r) {
    r.only({});
    look_through.clear();
    frame();
    return true;
  }
  bool do_look(const Reader& r) {
    r.only({"camera"});
    const std::string name = r.string("camera", "");
    if (!name.empty()) (void)scene->camera(name);  // throws listing the cameras
    look_through = name;
    return true;
  }
  bool do_view(const Reader& r) {
    r.only({"view"});
    const std::string v = r.string("view", "", true);
    if (v == "edited") view = MaterialView::Edited;
    else if (v == "default") view = MaterialView::Default;
    else if (v == "lambert") view = MaterialView::Lambert;
    else if (v == "split") view = MaterialView::Split;
    else throw bad(r.where("view") + " = \"" + v + "\" is not one of edited, default, lambert, split");
    return true;
  }
  bool do_brush(const Reader& r) {
    r.only({"mode", "radius", "units", "amount", "alpha", "falloff"});
    BrushSettings b = brush;
    if (r.has_key("mode")) b.mode = parse_brush_mode(r.string("mode", ""), r.where("mode"));
    if (r.has_key("falloff")) b.falloff = parse_brush_falloff(r.string("falloff", ""), r.where("falloff"));
    if (r.has_key("units")) {
      const std::string u = r.string("units", "");
      if (u != "world" && u != "screen") throw bad(r.where("units") + " = \"" + u + "\" is not world or screen");
      b.screen_units = u == "screen";
    }
    b.radius = float(r.number("radius", b.radius, 1e-6, 1e6));
    b.amount = float(r.number("amount", b.amount, 0, 1));
    b.alpha = float(r.number("alpha", b.alpha, 0, 1));
    brush = b;
    return true;
  }
  bool do_stroke(const Reader& r) {
    r.only({"size", "path"});
    const auto size = r.size("size", true);
    render::Stroke s;
    s.width = size[0];
    s.height = size[1];
    s.path = r.path("path");
    s.mode = brush.mode;
    s.amount = brush.amount;
    s.alpha = brush.alpha;
    s.falloff = brush.falloff;
    s.radius = brush.radius;
    const render::Camera cam = current_camera();
    const render::View v = render::camera_view(cam, s.width, s.height);
    if (brush.screen_units) {  // pixels -> world units at the first hit
      float world = 0;
      for (const auto& p : s.path) {
        const auto hit = renderer->pick(v, s.width, s.height, p[0], p[1]);
        if (!hit.hit) continue;
        const float depth = chiaro::dot(hit.position - v.position, v.forward);
        world = brush.radius * 2.0f * depth * v.half_height / float(s.height);
        break;
      }
      if (!(world > 0)) return false;  // the stroke hit nothing: nothing to paint, nothing logged
      s.radius = world;
    }
    checkpoint();
    s.camera = camera_for("");
    render::paint_strokes(*renderer, *scene, object, {s}, mask.get());
    segment.strokes.push_back(std::move(s));
    return true;
  }
  bool do_curve(const Reader& r) {
    const std::string& what = r.name;
    r.only({"op", "index", "x", "y", "preset"});
    const std::string op = r.string("op", "", true);
    std::vector<CurvePoint> pts = im().curve.points();
    if (op == "preset") {
      set_curve(ShadingCurve::preset(r.string("preset", "", true), r.where("preset")));
      return true;
    }
    if (op == "move" || op == "remove") {
      const int i = r.integer("index", 0, 0, int(pts.size()) - 1, true);
      if (op == "remove") {
        if (pts.size() <= 2) throw Error(what + ": a curve keeps at least two points");
        pts.erase(pts.begin() + i);
      } else {
        // Kept monotone: x strictly between the neighbours', y between their y.
        const float eps = 1e-3f;
        const float xlo = i > 0 ? pts[std::size_t(i) - 1].x + eps : 0.0f;
        const float xhi = i + 1 < int(pts.size()) ? pts[std::size_t(i) + 1].x - eps : 1.0f;
        const float ylo = i > 0 ? pts[std::size_t(i) - 1].y : 0.0f;
        const float yhi = i + 1 < int(pts.size()) ? pts[std::size_t(i) + 1].y : 1.0f;
        CurvePoint& p = pts[std::size_t(i)];
        p.x = std::clamp(float(r.number("x", p.x, 0, 1)), std::min(xlo, xhi), std::max(xlo, xhi));
        p.y = std::clamp(float(r.number("y", p.y, 0, 1)), ylo, yhi);
      }
    } else if (op == "add") {
      const float x = float(r.number("x", 0, 0, 1, true));
      for (const CurvePoint& p : pts) {
        if (std::abs(p.x - x) < 1e-3f) throw Error(what + ": a point at x = " + std::to_string(x) + " exists");
      }
      float ylo = 0, yhi = 1;
      for (const CurvePoint& p : pts) {
        if (p.x < x) ylo = std::max(ylo, p.y);
        else yhi = std::min(yhi, p.y);
      }
      const float y = std::clamp(float(r.number("y", im().curve.eval(x), 0, 1)), ylo, yhi);
      pts.push_back({x, y});
    } else {
      throw bad(r.where("op") + " = \"" + op + "\" is not one of move, add, remove, preset");
    }
    set_curve(ShadingCurve(pts, what));
    return true;
  }
  bool do_colour(const Reader& r) {
    const json& a = r.a;
    r.only({"tone", "value"});
    const int t = tone(r, "tone");
    Rgb c{};
    if (a.contains("value") && a.at("value").is_string()) {
      c = parse_colour(a.at("value").get<std::string>(), r.where("value"));
    } else if (a.contains("value") && a.at("value").is_array() && a.at("value").size() == 3) {
      for (int k = 0; k < 3; ++k) {
        const json& e = a.at("value")[std::size_t(k)];
        if (!e.is_number() || !(e.get<double>() >= 0 && e.get<double>() <= 1)) {
          throw bad(r.where("value") + " must be \"#rrggbb\" or [r, g, b] in [0, 1]");
        }
        c[std::size_t(k)] = float(e.get<double>());
      }
    } else {
      throw bad(r.where("value") + " must be \"#rrggbb\" or [r, g, b] in [0, 1]");
    }
    checkpoint();
    im().colours[std::size_t(t)] = c;
    return true;
  }
  bool do_place(const Reader& r) {
    r.only({"translate", "rotate", "scale"});
    place(r);
    return true;
  }
  bool do_texture(const Reader& r) {
    r.only({"tone", "path"});
    const int t = tone(r, "tone");
    std::string p = r.string("path", "", true);
    Image rgb;
    if (!p.empty()) {  // as the scene reader: RGB as stored (grey replicated), through the UVs
      if (!fs::path(p).is_absolute()) p = (fs::path(project) / p).string();
      if (!scene->objects[object].mesh.has_uvs()) {
        throw Error(r.name + ": the mesh of '" + scene->objects[object].name + "' has no texture coordinates");
      }
      const Image img = read_image(p);
      rgb = Image(img.width, img.height, 3);
      for (std::size_t q = 0; q < std::size_t(img.width) * std::size_t(img.height); ++q) {
        for (int k = 0; k < 3; ++k) {
          rgb.pixels[q * 3 + std::size_t(k)] = img.pixels[q * std::size_t(img.channels) + std::size_t(img.channels >= 3 ? k : 0)];
        }
      }
    }
    checkpoint();
    im().texture_paths[std::size_t(t)] = p;
    textures[std::size_t(t)] = rgb.empty() ? nullptr : std::make_shared<const Image>(rgb);
    im().textures[std::size_t(t)] = std::move(rgb);
    return true;
  }
  bool do_swap(const Reader& r) {  // two tones' colours and textures; the brightness stays
    r.only({"a", "b"});
    const auto ta = std::size_t(tone(r, "a")), tb = std::size_t(tone(r, "b"));
    if (ta == tb) throw bad(r.where("b") + " names the same tone as " + r.where("a"));
    checkpoint();
    std::swap(im().colours[ta], im().colours[tb]);
    std::swap(im().texture_paths[ta], im().texture_paths[tb]);
    std::swap(im().textures[ta], im().textures[tb]);
    std::swap(textures[ta], textures[tb]);
    return true;
  }
  bool do_hsv(const Reader& r) {
    r.only({"enabled", "threshold", "percent"});
    HsvStep h = hsv;
    h.enabled = r.boolean("enabled", h.enabled);
    h.threshold = float(r.number("threshold", h.threshold, 0, 1));
    h.percent = float(r.number("percent", h.percent, 0, 100));
    if (h == hsv) return true;  // nothing changes: no undo step
    write_record(scene->objects[object].name, h);  // first: a failed write changes nothing
    checkpoint();
    hsv = h;
    return true;
  }
  bool do_save_brightness(const Reader& r) {
    r.only({"path"});
    if (r.has_key("path")) {  // a copy: the scene keeps naming brightness/OBJ.cbrt
      const std::string path = out_path(r, "path", "");
      if (fs::path(path).extension() != kBrightnessExtension) throw bad(r.where("path") + " must end in .cbrt");
      require_not_input(path, r.name);
      fs::create_directories(fs::path(path).parent_path());
      InterpolativeMaterial m = im();
      if (!m.has_edits) {
        m.samples.set_values(defaults());
        m.has_edits = true;
      }
      save_edits(path, m);
      return true;
    }
    save_brightness_file();
    return true;
  }
  bool do_load_brightness(const Reader& r) {
    r.only({"path"});
    std::string p = r.string("path", "", true);
    if (!fs::path(p).is_absolute()) p = (fs::path(project) / p).string();
    InterpolativeMaterial m = im();
    const render::SceneObject& o = scene->objects[object];
    load_edits(m, p, o.own_mesh(), o.mesh);  // throws, nothing changed
    checkpoint();
    im().samples = std::move(m.samples);
    im().has_edits = true;
    segment.base = std::make_shared<const std::vector<float>>(im().samples.values());
    segment.strokes.clear();
    return true;
  }
  bool do_render(const Reader& r) {
    const std::string& what = r.name;
    r.only({"name", "path", "size", "spp", "view", "hsv"});
    // The seed's HSV step (`chiaro shade --hsv-adjust THRESHOLD,PERCENT`): [threshold, percent].
    // Without its own "hsv": the document's step when it is enabled.
    Vec2 step = hsv.enabled ? Vec2{hsv.threshold, hsv.percent} : Vec2{-1.0f, 0.0f};
    if (r.has_key("hsv")) {
      const json& v = r.a.at("hsv");
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
          !(v[0].get<double>() >= 0 && v[0].get<double>() <= 1) || !(v[1].get<double>() >= 0 && v[1].get<double>() <= 100)) {
        throw bad(r.where("hsv") + " must be [threshold in 0-1, percent in 0-100]");
      }
      step = {v[0].get<float>(), v[1].get<float>()};
    }
    const std::string name = r.string("name", "", true);
    if (name.empty() || name.find_first_of(" /\\\"'") != std::string::npos) {
      throw bad(r.where("name") + " must be a camera name without spaces, slashes or quotes");
    }
    for (const render::Camera& c : geometry->scene_cameras) {  // studio_* cameras are the studio's own
      if (c.name == name && name.rfind("studio_", 0) != 0) {
        throw Error(what + ": '" + name + "' is a camera of the scene as opened (choose another name; a name starting " +
                    "with studio_ may replace a camera the studio wrote)");
      }
    }
    const std::string path = out_path(r, "path", "out/" + name + ".png");
    const std::string ext = fs::path(path).extension().string();
    if (ext != ".png" && ext != ".tif" && ext != ".tiff") throw bad(r.where("path") + " must end in .png or .tif");
    const auto size = r.size("size", false);
    const int spp = r.integer("spp", 0, 1, 4096);
    const std::string v = r.string("view", "edited");
    if (v != "edited" && v != "default" && v != "lambert") throw bad(r.where("view") + " is not edited, default or lambert");
    require_not_input(path, what);
    // The files first (the view as a named camera, the brightness), then the image from
    // those files exactly as `chiaro shade` reads them.
    camera_for(name);
    if (im().has_edits) save_brightness_file();
    else write_scene();
    render_files(name, path, size, spp, v, step);
    last_rendering = path;
    return true;
  }
  bool do_export_strokes(const Reader& r) {
    r.only({"path", "base"});
    const std::string path = out_path(r, "path", "out/strokes.json");
    const std::string base = out_path(r, "base", "out/strokes_base.cbrt");
    require_not_input(path, r.name);
    require_not_input(base, r.name);
    fs::create_directories(fs::path(path).parent_path());
    fs::create_directories(fs::path(base).parent_path());
    InterpolativeMaterial m = im();
    m.samples.set_values(segment.base ? *segment.base : defaults());
    m.has_edits = true;
    write_scene();  // the strokes' cameras
    save_edits(base, m);
    render::save_strokes(path, segment.strokes);
    return true;
  }
  bool do_undo_or_redo(const Reader& r) {
    r.only({});
    auto& from = r.name == "mat_undo" ? undo : redo;
    auto& to = r.name == "mat_undo" ? redo : undo;
    if (from.empty()) return false;
    if (!(from.back().hsv == hsv)) write_record(scene->objects[object].name, from.back().hsv);
    to.push_back(state());
    restore(std::move(from.back()));
    from.pop_back();
    return true;
  }

  /// One row of the table of the material actions: what the public ActionInfo says, the
  /// handler, whether it needs an open scene, and whether the material's look (curve,
  /// colours, textures) reaches scene.toml after it.
  struct Action {
    ActionInfo info;
    bool (Impl::*handler)(const Reader&);
    bool needs_scene = true;
    bool writes_look = false;
  };
  /// The material actions, in docs/studio.md's order.
  static const std::vector<Action>& actions() {
    using U = UndoKind;
    constexpr ReplayRule A = ReplayRule::Apply;
    static const std::vector<Action> rows = {
        {{"mat_open", U::Clears, A, "opens a scene's interpolative object into the project"}, &Impl::do_open, false},
        {{"mat_orbit", U::None, A, "orbits the free camera"}, &Impl::do_orbit},
        {{"mat_pan", U::None, A, "pans the free camera"}, &Impl::do_pan},
        {{"mat_zoom", U::None, A, "zooms the free camera"}, &Impl::do_zoom},
        {{"mat_frame", U::None, A, "frames the painted object (the free camera)"}, &Impl::do_frame},
        {{"mat_look", U::None, A, "looks through a scene camera, or the free one"}, &Impl::do_look},
        {{"mat_view", U::None, A, "what the view shows: edited, default, lambert, split"}, &Impl::do_view},
        {{"mat_brush", U::None, A, "the brush's mode, radius, units, amount, alpha, falloff"}, &Impl::do_brush},
        {{"mat_stroke", U::Step, A, "paints dabs with the brush through the current camera"}, &Impl::do_stroke},
        {{"mat_curve", U::Step, A, "edits the shading curve f_s"}, &Impl::do_curve, true, true},
        {{"mat_colour", U::Step, A, "sets a tone's colour"}, &Impl::do_colour, true, true},
        {{"mat_texture", U::Step, A, "sets or removes a tone's texture"}, &Impl::do_texture, true, true},
        {{"mat_swap", U::Step, A, "swaps two tones' colours and textures"}, &Impl::do_swap, true, true},
        {{"mat_hsv", U::Step, A, "the document's HSV step"}, &Impl::do_hsv},
        {{"mat_save_brightness", U::None, A, "writes the brightness (brightness/OBJECT.cbrt, or a copy)"},
         &Impl::do_save_brightness},
        {{"mat_load_brightness", U::Step, A, "loads a brightness file of the object's mesh"}, &Impl::do_load_brightness},
        {{"mat_place", U::None, A, "places the painted object anew in scene.toml"}, &Impl::do_place},
        {{"mat_render", U::None, A, "saves a rendering through a new camera (chiaro shade's bytes)"}, &Impl::do_render},
        {{"mat_export_strokes", U::None, A, "exports the strokes and their base (chiaro paint's input)"},
         &Impl::do_export_strokes},
        {{"mat_undo", U::History, A, "undoes the last material step"}, &Impl::do_undo_or_redo, true, true},
        {{"mat_redo", U::History, A, "redoes the last undone material step"}, &Impl::do_undo_or_redo, true, true},
    };
    return rows;
  }

  bool apply(const json& a) {
    const std::string what = a.at("do").get<std::string>();
    const Reader r{a, what};
    const Action* act = find_action(actions(), what);
    if (!act || act->needs_scene) require_open(what);
    if (!act) throw bad("\"" + what + "\" is not a material action");
    return (this->*act->handler)(r);
  }

  void render_files(const std::string& camera, const std::string& path, std::array<int, 2> size, int spp,
                    const std::string& v, Vec2 step) {
    render::Scene sc = render::load_scene(scene_path);
    const render::Camera& cam = sc.camera(camera);
    const std::unique_ptr<render::LightMask> mk = scene_mask(sc);
    const int w = size[0] > 0 ? size[0] : sc.render.width, h = size[0] > 0 ? size[1] : sc.render.height;
    render::Renderer rr(sc, context);
    render::RenderOptions ro;
    ro.width = w;
    ro.height = h;
    ro.spp = spp > 0 ? spp : sc.render.spp;
    ro.seed = sc.render.seed;
    ro.aovs = step[0] >= 0 ? unsigned(render::kAovsBeauty | render::kAovsBrightness) : unsigned(render::kAovsBeauty);
    ro.brightness = v == "default" ? render::BrightnessView::Default
                    : v == "lambert" ? render::BrightnessView::Lambert
                                     : render::BrightnessView::Edited;
    Image aovs = rr.render(render::camera_view(cam, w, h), ro, mk.get());
    if (step[0] >= 0) render::hsv_adjust_render(aovs, step[0], step[1]);
    fs::create_directories(fs::path(path).parent_path());
    write_image(path, render::beauty_srgb(aovs));
  }

  void publish() {
    MaterialDocument d;
    d.open = open;
    if (open) {
      d.scene = scene_path;
      d.object = scene->objects[object].name;
      d.geometry = geometry;
      if (im().has_edits) d.edited = std::make_shared<const std::vector<float>>(im().samples.values());
      d.curve = im().curve.points();
      for (int t = 0; t < 3; ++t) d.colours[std::size_t(t)] = im().colours[std::size_t(t)];
      d.texture_paths = im().texture_paths;
      d.textures = textures;
      d.hsv = hsv;
      d.placement = scene->objects[object].placement;
      d.orbit = orbit;
      d.look_through = look_through;
      d.camera = current_camera();
      d.view = view;
      d.brush = brush;
      d.strokes = segment.strokes.size();
      d.can_undo = !undo.empty();
      d.can_redo = !redo.empty();
      d.last_rendering = last_rendering;
    }
    std::lock_guard lock(mu);
    d.version = doc.version + 1;
    doc = std::move(d);
  }
};

MaterialWorkspace::MaterialWorkspace(std::string project_dir, ExecutionContext& context)
    : impl_(std::make_unique<Impl>(std::move(project_dir), context)) {
  impl_->publish();
}

MaterialWorkspace::~MaterialWorkspace() = default;

bool MaterialWorkspace::is_action(const std::string& name) { return find_action(Impl::actions(), name) != nullptr; }

const std::vector<ActionInfo>& MaterialWorkspace::actions() {
  static const std::vector<ActionInfo> infos = action_infos(Impl::actions());
  return infos;
}

bool MaterialWorkspace::apply(const json& action) {
  bool logged = false;
  try {
    logged = impl_->apply(action);
    // The look of the material reaches scene.toml at once, so a reopened project has it.
    const Impl::Action* act = find_action(Impl::actions(), action.at("do").get<std::string>());
    if (impl_->open && act && act->writes_look) impl_->write_scene();
  } catch (...) {
    impl_->publish();
    throw;
  }
  impl_->publish();
  return logged;
}

void MaterialWorkspace::open_existing() {
  const std::string target = (fs::path(impl_->project) / "scene.toml").string();
  if (!fs::exists(target)) return;
  // The painted object as recorded at mat_open (a scene may have several interpolative ones).
  std::string name;
  HsvStep hsv;  // a record from before the HSV step was kept: the default step
  const std::string record = impl_->record_path();
  if (fs::exists(record)) {
    const nlohmann::json doc = read_json_file(record);  // outlives root
    const JsonValue root(doc, record);
    JsonObject o = root.object();
    if (const auto f = o.optional("format"); !f || f->string() != "chiaro-studio-material")
      root.fail("not the studio's record of the painted object (expected \"format\": \"chiaro-studio-material\")");
    name = o.required("object").string();
    if (const auto h = o.optional("hsv")) {
      JsonObject ho = h->object();
      ho.read("enabled", hsv.enabled);
      double threshold = hsv.threshold, percent = hsv.percent;
      ho.read("threshold", threshold, 0, 1);
      ho.read("percent", percent, 0, 100);
      ho.finish();
      hsv.threshold = float(threshold);
      hsv.percent = float(percent);
    }
    o.finish();
  }
  const HsvStep before = impl_->hsv;
  impl_->hsv = hsv;  // open_scene writes the record with it
  try {
    impl_->open_scene(target, name, name.empty());
  } catch (const Error& e) {
    impl_->hsv = before;
    if (name.empty()) throw;
    throw Error(record + ": the painted object '" + name + "': " + e.what(), e.kind());
  } catch (...) {
    impl_->hsv = before;
    throw;
  }
  impl_->publish();
}

bool MaterialWorkspace::snapshot(MaterialDocument& out) const {
  std::lock_guard lock(impl_->mu);
  if (out.version == impl_->doc.version) return false;
  out = impl_->doc;
  return true;
}

const render::Scene* MaterialWorkspace::scene() const { return impl_->open ? impl_->scene.get() : nullptr; }

std::vector<float> MaterialWorkspace::brightness() {
  impl_->require_open("brightness");
  return impl_->im().has_edits ? impl_->im().samples.values() : impl_->defaults();
}

const std::vector<float>& MaterialWorkspace::defaults() {
  impl_->require_open("defaults");
  return impl_->defaults();
}

render::Renderer::Pick MaterialWorkspace::pick(float x, float y, int w, int h) const {
  impl_->require_open("pick");
  return impl_->renderer->pick(render::camera_view(impl_->current_camera(), w, h), w, h, x, y);
}

}  // namespace chiaro::studio
