// Scene files: TOML with [render], [sun], [ambient], [[object]] and [[camera]].
#include "chiaro/render/scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/colour.h"
#include "chiaro/core/colour_image.h"
#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/frames.h"
#include "chiaro/core/parameters_read.h"

namespace chiaro::render {

namespace {

// A ConfigSection that also reads vectors and colours.
class Section {
 public:
  Section(const toml::table* table, std::string name, std::string file)
      : table_(table), name_(name), s_(table, std::move(name), std::move(file)) {}

  const std::string& name() const { return name_; }

  ConfigSection& cfg() { return s_; }
  const toml::table* table() const { return table_; }
  std::string where(std::string_view key) const { return s_.where(key); }
  const toml::node* node(std::string_view key) {
    s_.mark_read(key);
    return table_ ? table_->get(key) : nullptr;
  }

  /// An array of `n` finite numbers.
  bool numbers(std::string_view key, float* out, int n) {
    const toml::node* nd = node(key);
    if (!nd) return false;
    const toml::array* arr = nd->as_array();
    if (!arr || int(arr->size()) != n) throw Error(where(key) + ": expected an array of " + std::to_string(n) + " numbers");
    for (int i = 0; i < n; ++i) {
      const toml::node& e = *arr->get(std::size_t(i));
      if (!(e.is_integer() || e.is_floating_point())) {
        throw Error(where(key) + ": expected an array of " + std::to_string(n) + " numbers");
      }
      const double v = *e.value<double>();
      if (!std::isfinite(v)) throw Error(where(key) + ": element " + std::to_string(i) + " is not a finite number");
      out[i] = float(v);
    }
    return true;
  }

  bool vec3(std::string_view key, Vec3& out, bool nonzero = false) {
    float v[3];
    if (!numbers(key, v, 3)) return false;
    out = {v[0], v[1], v[2]};
    if (nonzero && !(length(out) > 1e-12f)) throw Error(where(key) + ": is a zero vector (it must have a direction)");
    return true;
  }

  /// "#rrggbb" (sRGB, decoded unless `decode` is false) or [r, g, b] (as given), each in [0, max].
  bool colour(std::string_view key, Vec3& out, float max, bool decode = true) {
    const toml::node* nd = node(key);
    if (!nd) return false;
    if (nd->is_string()) {
      const Rgb c = parse_colour(*nd->value<std::string>(), where(key));
      out = decode ? Vec3{srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2])} : Vec3{c[0], c[1], c[2]};
      return true;
    }
    float v[3];
    numbers(key, v, 3);
    for (int i = 0; i < 3; ++i) {
      if (!(v[i] >= 0 && v[i] <= max)) {
        throw Error(where(key) + ": component " + std::to_string(i) + " = " + to_text(v[i]) + " is out of range [0, " +
                    to_text(max) + "]");
      }
    }
    out = {v[0], v[1], v[2]};
    return true;
  }

  bool number(std::string_view key, float& out, double min, double max) {
    double v = out;
    if (!s_.read(key, v, min, max)) return false;
    out = float(v);
    return true;
  }

  /// Requires min < value (open lower bound), value <= max.
  bool positive(std::string_view key, float& out, double max) {
    double v = out;
    if (!s_.read(key, v, -1e300, 1e300)) return false;
    if (!(v > 0 && v <= max)) throw Error(where(key) + " = " + to_text(v) + " is out of range (0, " + to_text(max) + "]");
    out = float(v);
    return true;
  }

  void finish() const { s_.finish(); }

 private:
  const toml::table* table_;
  std::string name_;
  ConfigSection s_;
};

// The scalar keys of [render] and [sun], declared once (docs/scene.md explains them; the
// vectors, colours and the mask's path are read by hand below).
const ParamTable<RenderSettings>& render_table() {
  using T = ParamTable<RenderSettings>;
  static const T t("render", {
      T::integer("spp", &RenderSettings::spp, ParamRange::closed(1, 4096), "",
                 "samples per pixel (stratified; > 1 also softens the sun's shadows)"),
      T::seed("seed", &RenderSettings::seed, "the sampling's random seed: the same seed gives the same image"),
      T::text("camera", &RenderSettings::camera, "the [[camera]] to render by name (\"\" = the first)"),
  });
  return t;
}

const ParamTable<Sun>& sun_table() {
  using T = ParamTable<Sun>;
  static const T t("sun", {
      T::real("intensity", &Sun::intensity, ParamRange::closed(0, 1e6), "",
              "irradiance on a surface facing the sun (π: a white surface facing it has radiance 1)"),
      T::real("angular_diameter", &Sun::angular_diameter, ParamRange::closed(0, kSunAngularDiameterMax), "degrees",
              "the sun's angular diameter (0: hard shadows); the one source of [soften] sun_diameter where the scene is given"),
      T::by_hand("mask", ParamType::Text, "",
                 "the light mask (gobo) image or '####' frame sequence, relative to the scene file"),
      T::real("plane_width", &Sun::plane_width, ParamRange::above(0, 1e6), "world units",
              "the mask plane's width; the one source of [soften] plane_width where the scene is given"),
      T::real("plane_height", &Sun::plane_height, ParamRange::above(0, 1e6), "world units",
              "the mask plane's height (absent: from the mask's aspect; square without a mask)"),
  });
  return t;
}

const ParamTable<GoboControls>& gobo_table() {
  using T = ParamTable<GoboControls>;
  static const T t("sun", {
      T::real("density", &GoboControls::density, ParamRange::closed(0, 1), "",
              "0 = the mask has no effect (white), 1 = the mask as it is"),
      T::boolean("invert", &GoboControls::invert, "use 1 − mask"),
      T::by_hand("wrap", ParamType::Choice, "clamp", "what the sun sees outside the mask plane",
                {"clamp", "black", "repeat", "mirror"}),
      T::by_hand("filter", ParamType::Choice, "bilinear",
                 "how the mask is read between texels: bilinear, or nearest (the texel a point falls in; "
                 "the shot pull-back is then exact, docs/shot.md)",
                 {"bilinear", "nearest"}),
      T::real("rotation", &GoboControls::rotation, ParamRange::closed(-360, 360), "degrees",
              "turns the mask counter-clockwise as seen from the sun"),
      T::real("scale", &GoboControls::scale, ParamRange::above(0, 1e6), "", "> 1 enlarges the mask on the plane"),
  });
  return t;
}

std::string resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(base_dir) / path).lexically_normal().string();
}

/// A texture as RGB: a colour texture (`decode`) in linear light by the one rule of colour
/// images (colour_image.h stored_linear: float files linear, 8/16-bit ones sRGB-decoded); a
/// material's tone textures (not `decode`) as their stored values.
Image rgb_texture(const std::string& path, bool decode) {
  const bool linear = !decode || stored_linear(path);
  Image img = read_image(path);
  Image out(img.width, img.height, 3);
  for (std::size_t p = 0; p < std::size_t(img.width) * img.height; ++p) {
    for (int k = 0; k < 3; ++k) {
      const float v = img.pixels[p * img.channels + std::size_t(img.channels >= 3 ? k : 0)];
      out.pixels[p * 3 + k] = linear ? v : srgb_to_linear(v);
    }
  }
  return out;
}

void apply_transform(TriangleMesh& mesh, const Placement& placement) {
  const Vec3 translate = placement.translate, rotate = placement.rotate, scale = placement.scale;
  const Affine m = make_transform(translate, rotate, scale);
  const Affine r = make_transform({}, rotate, {1, 1, 1});
  for (auto& v : mesh.vertices) {
    const Vec3 p = m.point({v[0], v[1], v[2]});
    v = {p.x, p.y, p.z};
  }
  // Normals by the inverse transpose: rotate(n / scale).
  for (auto& n : mesh.normals) {
    const Vec3 q = normalize(r.vector({n[0] / scale.x, n[1] / scale.y, n[2] / scale.z}));
    n = {q.x, q.y, q.z};
  }
}

// Replaces unusable file normals (zero, non-finite) by the area-weighted ones.
void repair_normals(TriangleMesh& mesh) {
  bool bad = mesh.normals.size() != mesh.vertices.size();
  for (const auto& n : mesh.normals) {
    if (bad) break;
    const float l2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    bad = !(l2 > 0.25f && l2 < 4.0f);
  }
  if (bad) {
    mesh.normals.clear();
    ensure_normals(mesh);
  }
}

/// The path of a path-valued key as the one list of them holds it (scene_file_refs, resolved
/// against the scene's folder into Scene::files); the key itself is read through its section
/// (a string, marked as read). Nullopt when the key is absent.
std::optional<std::string> read_path(Section& s, std::string_view key, const std::vector<SceneFileRef>& files) {
  std::string value;
  if (!s.cfg().read(key, value)) return std::nullopt;
  const std::string at = s.name() + "." + std::string(key);
  for (const SceneFileRef& f : files) {
    if (f.key == at) return f.path;
  }
  throw Error(s.where(key) + ": not one of the scene's file keys (scene_file_refs)");  // the reader and the list disagree
}

void read_interpolative(Section& m, SceneObject& obj, const std::vector<SceneFileRef>& files) {
  InterpolativeMaterial im;
  const char* tones[3] = {"dim", "mid", "high"};
  for (int t = 0; t < 3; ++t) {
    Vec3 c{im.colours[std::size_t(t)][0], im.colours[std::size_t(t)][1], im.colours[std::size_t(t)][2]};
    if (m.colour(tones[t], c, 1.0f, false)) im.colours[std::size_t(t)] = {c.x, c.y, c.z};
    const std::string key = std::string(tones[t]) + "_texture";
    if (const std::optional<std::string> texture = read_path(m, key, files)) {
      if (!obj.mesh.has_uvs()) {
        throw Error(m.where(key) + ": the mesh '" + obj.source + "' has no texture coordinates, so it cannot take a texture (use " +
                    tones[t] + " = a colour)");
      }
      im.texture_paths[std::size_t(t)] = *texture;
      try {
        im.textures[std::size_t(t)] = rgb_texture(im.texture_paths[std::size_t(t)], false);
      } catch (const Error& e) {
        throw Error(m.where(key) + ": " + e.what());
      }
    }
  }
  if (const toml::node* c = m.node("curve")) {
    if (c->is_string()) {
      im.curve = parse_curve(*c->value<std::string>(), m.where("curve"));
    } else if (const toml::array* arr = c->as_array()) {
      std::vector<CurvePoint> points;
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const toml::array* p = arr->get(i)->as_array();
        const auto num_of = [&](std::size_t k) -> std::optional<double> {
          if (!p || p->size() != 2) return std::nullopt;
          const toml::node* e = p->get(k);
          if (!(e->is_integer() || e->is_floating_point())) return std::nullopt;
          return e->value<double>();
        };
        const auto x = num_of(0), y = num_of(1);
        if (!x || !y) throw Error(m.where("curve") + ": point " + std::to_string(i) + " is not [x, y]");
        points.push_back({float(*x), float(*y)});
      }
      im.curve = parse_curve(points, m.where("curve"));
    } else {
      throw Error(m.where("curve") + ": expected a preset name (" + "linear, smooth, cel" + ") or [[x, y], ...]");
    }
  }
  m.positive("spacing", im.spacing, 1e6);
  if (const std::optional<std::string> brightness = read_path(m, "brightness", files)) im.brightness_path = *brightness;
  prepare_interpolative(im, obj, m.where(im.brightness_path.empty() ? "spacing" : "brightness"));
  obj.material.interpolative = std::move(im);
}

/// Meshes read by one load_scene, by source: each file is read (and its normals repaired) once.
using MeshCache = std::map<std::string, std::shared_ptr<const TriangleMesh>>;

void read_object(const toml::table& t, int index, const std::string& file, Scene& scene, MeshCache& cache) {
  Section s(&t, "object[" + std::to_string(index) + "]", file);
  SceneObject obj;
  obj.name = "object" + std::to_string(index);
  s.cfg().read("name", obj.name);
  std::string primitive;
  const std::optional<std::string> mesh = read_path(s, "mesh", scene.files);
  const bool has_mesh = mesh.has_value();
  const bool has_primitive = s.cfg().read("primitive", primitive, {"plane", "box", "sphere", "statue"});
  if (has_mesh == has_primitive) {
    throw Error(s.where(has_mesh ? "primitive" : "mesh") + ": give exactly one of 'mesh' (a file) or 'primitive'");
  }
  obj.source = has_mesh ? *mesh : "primitive:" + primitive;
  std::shared_ptr<const TriangleMesh>& shared = cache[obj.source];
  if (!shared) {
    TriangleMesh read;
    if (has_mesh) {
      try {
        read = load_mesh(obj.source);
      } catch (const Error& e) {
        cache.erase(obj.source);
        throw Error(s.where("mesh") + ": " + e.what());
      }
    } else {
      read = primitive_mesh(primitive);
    }
    repair_normals(read);
    shared = std::make_shared<const TriangleMesh>(std::move(read));
  }
  obj.object_mesh = shared;
  Vec3 translate{}, rotate{}, scale{1, 1, 1};
  s.vec3("translate", translate);
  s.vec3("rotate", rotate);
  if (const toml::node* n = s.node("scale"); n && (n->is_integer() || n->is_floating_point())) {
    const float k = float(*n->value<double>());
    scale = {k, k, k};
  } else if (n) {
    s.vec3("scale", scale);
  }
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(scale[i]) > 1e-12f) || !std::isfinite(scale[i])) {
      throw Error(s.where("scale") + ": must be non-zero and finite");
    }
  }
  obj.placement = {translate, rotate, scale};
  place_object(obj);

  if (const toml::node* mn = s.node("material")) {
    const toml::table* mt = mn->as_table();
    if (!mt) throw Error(s.where("material") + ": expected a table (albedo, texture)");
    Section m(mt, "object[" + std::to_string(index) + "].material", file);
    std::string type = "lambert";
    m.cfg().read("type", type, {"lambert", "interpolative"});
    if (type == "interpolative") read_interpolative(m, obj, scene.files);
    m.colour("albedo", obj.material.albedo, 1.0f);
    if (const std::optional<std::string> texture = read_path(m, "texture", scene.files)) {
      if (!obj.mesh.has_uvs()) {
        throw Error(m.where("texture") + ": the mesh '" + obj.source +
                    "' has no texture coordinates, so it cannot take a texture (use albedo)");
      }
      obj.material.texture_path = *texture;
      try {
        obj.material.texture = rgb_texture(obj.material.texture_path, true);
      } catch (const Error& e) {
        throw Error(m.where("texture") + ": " + e.what());
      }
    }
    m.finish();
  }
  s.finish();
  for (const auto& other : scene.objects) {
    if (other.name == obj.name) throw Error(s.where("name") + ": another object is already named '" + obj.name + "'");
  }
  scene.objects.push_back(std::move(obj));
}

void read_camera(const toml::table& t, int index, const std::string& file, Scene& scene) {
  Section s(&t, "camera[" + std::to_string(index) + "]", file);
  Camera cam;
  if (!s.cfg().read("name", cam.name) || cam.name.empty()) throw Error(s.where("name") + ": every camera needs a name");
  std::string type = "perspective";
  s.cfg().read("type", type, {"perspective", "orthographic"});
  cam.orthographic = type == "orthographic";
  if (!s.vec3("position", cam.position)) throw Error(s.where("position") + ": missing (the camera's position)");
  Vec3 look_at{}, direction{};
  const bool has_look = s.vec3("look_at", look_at);
  const bool has_dir = s.vec3("direction", direction, true);
  if (has_look == has_dir) throw Error(s.where(has_look ? "direction" : "look_at") + ": give exactly one of look_at or direction");
  const Vec3 forward = has_look ? look_at - cam.position : direction;
  if (!(length(forward) > 1e-9f)) throw Error(s.where("look_at") + ": is the camera's own position (no view direction)");
  cam.forward = normalize(forward);
  s.vec3("up", cam.up, true);
  Vec3 r, u;
  if (!camera_basis(cam.forward, cam.up, r, u)) throw Error(s.where("up") + ": is parallel to the view direction");
  s.number("fov", cam.fov, 0.01, 179.0);
  s.positive("width", cam.width, 1e6);
  s.finish();
  for (const auto& other : scene.cameras) {
    if (other.name == cam.name) throw Error(s.where("name") + ": another camera is already named '" + cam.name + "'");
  }
  scene.cameras.push_back(cam);
}

void read_sun(const toml::table* t, const std::string& file, const std::vector<SceneFileRef>& files, Sun& sun) {
  Section s(t, "sun", file);
  if (s.vec3("direction", sun.direction, true)) sun.direction = normalize(sun.direction);
  if (!(sun.direction.y > 1e-6f)) {
    throw Error(s.where("direction") + ": the sun is at or below the horizon (y = " + to_text(sun.direction.y) +
                "); its direction points from the scene towards the sun and needs y > 0");
  }
  s.colour("colour", sun.colour, 1e6f);
  sun_table().read(s.cfg(), sun);
  gobo_table().read(s.cfg(), sun.gobo);
  if (const std::optional<std::string> mask = read_path(s, "mask", files)) {
    sun.mask = *mask;
    std::error_code ec;
    if (!has_frame_marker(sun.mask) && !std::filesystem::is_regular_file(sun.mask, ec)) {
      throw Error(s.where("mask") + ": " + (std::filesystem::is_directory(sun.mask, ec) ? "is a folder, not a file '"
                                                                                         : "no such file '") +
                  sun.mask + "'");
    }
  }
  s.vec3("centre", sun.centre);
  s.vec3("up", sun.up, true);
  if (length(cross(normalize(sun.up), sun.direction)) < 1e-4f) {
    throw Error(s.where("up") + ": is parallel to sun.direction, so the mask plane has no up direction");
  }
  GoboControls& g = sun.gobo;
  std::string wrap = "clamp";
  if (s.cfg().read("wrap", wrap, {"clamp", "black", "repeat", "mirror"})) {
    g.wrap = wrap == "black" ? GoboControls::Wrap::Black
             : wrap == "repeat" ? GoboControls::Wrap::Repeat
             : wrap == "mirror" ? GoboControls::Wrap::Mirror
                                : GoboControls::Wrap::Clamp;
  }
  std::string filter = "bilinear";
  if (s.cfg().read("filter", filter, {"bilinear", "nearest"})) {
    g.filter = filter == "nearest" ? GoboControls::Filter::Nearest : GoboControls::Filter::Bilinear;
  }
  if (t && t->contains("plane_width") && t->contains("centre")) sun.plane_given = true;
  float offset[2];
  if (s.numbers("offset", offset, 2)) {
    g.offset_u = offset[0];
    g.offset_v = offset[1];
  }
  s.colour("tint", g.tint, 1e6f);
  s.finish();
}

void read_ambient(const toml::table* t, const std::string& file, Ambient& a) {
  Section s(t, "ambient", file);
  Vec3 c;
  const bool has_colour = s.colour("colour", c, 1e6f);
  const bool has_sky = s.colour("sky", a.sky, 1e6f);
  const bool has_ground = s.colour("ground", a.ground, 1e6f);
  if (has_colour && (has_sky || has_ground)) {
    throw Error(s.where("colour") + ": give either colour (a constant fill) or sky and ground (a hemisphere), not both");
  }
  if (has_colour) a.sky = a.ground = c;
  s.finish();
}

void read_render(const toml::table* t, const std::string& file, RenderSettings& r) {
  Section s(t, "render", file);
  if (const toml::node* n = s.node("size")) {
    const toml::array* arr = n->as_array();
    if (!arr || arr->size() != 2 || !arr->get(0)->is_integer() || !arr->get(1)->is_integer()) {
      throw Error(s.where("size") + ": expected [width, height] in pixels");
    }
    const auto w = *arr->get(0)->value<std::int64_t>(), h = *arr->get(1)->value<std::int64_t>();
    if (w < 1 || h < 1 || w > 32768 || h > 32768) {
      throw Error(s.where("size") + " = [" + std::to_string(w) + ", " + std::to_string(h) +
                  "] is out of range (1 to 32768 pixels each way)");
    }
    r.width = int(w);
    r.height = int(h);
  }
  render_table().read(s.cfg(), r);
  s.colour("background", r.background, 1e6f);
  s.finish();
}

int line_of(const toml::node& n) { return int(n.source().begin.line); }

}  // namespace

void read_sun_table(const toml::table* table, const std::string& file, const std::string& dir, Sun& sun) {
  toml::table root;
  if (table) root.insert("sun", *table);
  std::vector<SceneFileRef> files = scene_file_refs(root);  // the one list of path keys, as load_scene
  for (SceneFileRef& f : files) f.path = resolve(dir, f.path);
  read_sun(table, file, files, sun);
}

void read_render_table(const toml::table* table, const std::string& file, RenderSettings& render) {
  read_render(table, file, render);
}

std::span<const ParamSpec> render_parameters() { return render_table().specs(); }

std::span<const ParamSpec> sun_parameters() {
  static const std::vector<ParamSpec> all = [] {
    std::vector<ParamSpec> v(sun_table().specs().begin(), sun_table().specs().end());
    v.insert(v.end(), gobo_table().specs().begin(), gobo_table().specs().end());
    return v;
  }();
  return all;
}

void place_object(SceneObject& obj) {
  if (!obj.object_mesh) return;
  obj.mesh = *obj.object_mesh;
  apply_transform(obj.mesh, obj.placement);
  if (obj.material.interpolative && obj.material.interpolative->samples.face_count() > 0) {
    place_samples(*obj.material.interpolative, *obj.object_mesh, obj.mesh);
  }
}

Vec3 sample_texture(const Image& texture, float u, float v) {
  const Rgb c = texture_rgb(texture, u, v);
  return {c[0], c[1], c[2]};
}

void prepare_interpolative(InterpolativeMaterial& m, const SceneObject& obj, const std::string& what) {
  try {
    chiaro::prepare_interpolative(m, obj.own_mesh(), obj.mesh);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

void prepare_interpolative(InterpolativeMaterial& m, const TriangleMesh& mesh, const std::string& what) {
  try {
    chiaro::prepare_interpolative(m, mesh, mesh);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

const Camera& Scene::camera(const std::string& name) const {
  const std::string& want = name.empty() ? render.camera : name;
  if (want.empty() && !cameras.empty()) return cameras.front();
  for (const auto& c : cameras) {
    if (c.name == want) return c;
  }
  std::string list;
  for (const auto& c : cameras) list += (list.empty() ? "" : ", ") + c.name;
  throw Error("scene '" + path + "' has no camera named '" + want + "' (cameras: " + (list.empty() ? "none" : list) + ")");
}

std::vector<SceneFileRef> scene_file_refs(const toml::table& root) {
  std::vector<SceneFileRef> refs;
  auto add = [&](const toml::table* t, const std::string& at, const char* key, int object, const char* what) {
    if (!t) return;
    if (const auto* v = t->get_as<std::string>(key)) refs.push_back({at + "." + key, v->get(), object, what});
  };
  if (const toml::array* objects = root["object"].as_array()) {
    for (std::size_t i = 0; i < objects->size(); ++i) {
      const toml::table* ot = objects->get(i)->as_table();
      const std::string at = "object[" + std::to_string(i) + "]";
      add(ot, at, "mesh", int(i), "mesh");
      const toml::table* mt = ot ? ot->get_as<toml::table>("material") : nullptr;
      for (const char* k : {"texture", "dim_texture", "mid_texture", "high_texture"}) add(mt, at + ".material", k, int(i), "texture");
      add(mt, at + ".material", "brightness", int(i), "brightness");
    }
  }
  add(root["sun"].as_table(), "sun", "mask", -1, "mask");
  return refs;
}

void rebase_scene_files(toml::table& root, const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  const fs::path to_dir = fs::absolute(to).lexically_normal();
  for (const SceneFileRef& f : scene_file_refs(root)) {
    toml::value<std::string>* v = root.at_path(f.key).as_string();
    if (!v || v->get().empty() || fs::path(v->get()).is_absolute()) continue;
    const fs::path abs = fs::absolute(fs::path(from) / v->get()).lexically_normal();
    const fs::path rel = abs.lexically_relative(to_dir);
    *v = rel.empty() ? abs.string() : rel.generic_string();
  }
}

std::string scene_file_text(const toml::table& root, std::string_view comment) {
  std::ostringstream os;
  os << "# " << comment << "\n"
     << toml::toml_formatter(root, toml::toml_formatter::default_flags & ~toml::format_flags::allow_literal_strings)
     << "\n";
  return os.str();
}

void write_scene_file(const std::string& path, const toml::table& root, std::string_view comment) {
  write_text_file(path, scene_file_text(root, comment));
}

Scene load_scene(const std::string& path) {
  const toml::table root = parse_config_file(path);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  Scene scene;
  scene.path = path;
  scene.sun = Sun{};
  scene.sun.direction = normalize(Vec3{-0.45f, 1.0f, 0.35f});
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    const bool table = k == "render" || k == "sun" || k == "ambient";
    const bool array = k == "object" || k == "camera" || k == "light";
    if (!table && !array) {
      throw Error(path + ":" + std::to_string(line_of(node)) + ": unknown section '" + k +
                  "' (known: render, sun, ambient, [[object]], [[camera]], [[light]])");
    }
    if (table && !node.is_table()) throw Error(path + ":" + std::to_string(line_of(node)) + ": '" + k + "' must be a table [" + k + "]");
    if (array && !node.is_array_of_tables()) {
      throw Error(path + ":" + std::to_string(line_of(node)) + ": '" + k + "' must be an array of tables [[" + k + "]]");
    }
  }
  read_render(root["render"].as_table(), path, scene.render);
  // The files it names, the one list of its path-valued keys (the readers take their paths from it).
  scene.files = scene_file_refs(root);
  for (SceneFileRef& f : scene.files) f.path = resolve(dir, f.path);
  read_sun(root["sun"].as_table(), path, scene.files, scene.sun);
  read_ambient(root["ambient"].as_table(), path, scene.ambient);
  if (const toml::array* lights = root["light"].as_array()) {
    for (std::size_t i = 0; i < lights->size(); ++i) {
      Section s(lights->get(i)->as_table(), "light[" + std::to_string(i) + "]", path);
      BrightnessLight l;
      std::string type;
      if (!s.cfg().read("type", type, {"directional", "point"})) throw Error(s.where("type") + ": missing (directional or point)");
      l.point = type == "point";
      if (l.point) {
        if (!s.vec3("position", l.position)) throw Error(s.where("position") + ": missing (the point light's position)");
        s.cfg().read("inverse_square", l.inverse_square);
      } else {
        if (!s.vec3("direction", l.direction, true)) throw Error(s.where("direction") + ": missing (towards the light)");
        l.direction = normalize(l.direction);
      }
      s.number("intensity", l.intensity, 0.0, 1e6);
      s.finish();
      scene.lights.push_back(l);
    }
  }
  if (const toml::array* objects = root["object"].as_array()) {
    MeshCache meshes;
    for (std::size_t i = 0; i < objects->size(); ++i) {
      read_object(*objects->get(i)->as_table(), int(i), path, scene, meshes);
    }
  }
  if (scene.objects.empty()) throw Error(path + ": the scene has no [[object]]");
  if (const toml::array* cameras = root["camera"].as_array()) {
    for (std::size_t i = 0; i < cameras->size(); ++i) read_camera(*cameras->get(i)->as_table(), int(i), path, scene);
  }
  if (scene.cameras.empty()) throw Error(path + ": the scene has no [[camera]]");
  if (!scene.render.camera.empty()) {
    try {
      (void)scene.camera(scene.render.camera);
    } catch (const Error& e) {
      const toml::node* n = root["render"]["camera"].node();
      throw Error(path + ":" + std::to_string(n ? line_of(*n) : 0) + ": render.camera: " + e.what());
    }
  }
  return scene;
}

}  // namespace chiaro::render
