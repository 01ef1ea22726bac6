// chiaro Python module — scenes, light masks and the renderer (chiaro/render).
#include <atomic>
#include <filesystem>
#include <cmath>
#include <cstring>
#include <memory>
#include <unordered_map>

#include <unistd.h>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/material/brush.h"
#include "chiaro/material/interpolative_material.h"
#include "chiaro/material/shading_curve.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/light_view.h"
#include "chiaro/render/paint.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "chiaro/render/shot.h"
#include "chiaro/core/guide.h"
#include "common.h"

#include <toml++/toml.h>

namespace chiaro::py_binding {

namespace {

using render::LightMask;
using render::Scene;
using chiaro::Vec3;
using chiaro::dot;

std::string fspath(const py::handle& o) { return py::str(py::module_::import("os").attr("fspath")(o)); }

/// Renderers alive per scene (touched with the GIL held): a scene's objects, which a
/// Renderer's BVH borrows, may change only while none is alive.
std::unordered_map<const Scene*, int> g_renderers;

void require_no_renderer(const Scene& scene, const char* what) {
  const auto it = g_renderers.find(&scene);
  if (it != g_renderers.end() && it->second > 0) {
    throw Error(std::string("Scene.") + what + ": a Renderer of this scene is alive (it traces the objects as they were); "
                "change the objects first, or delete the Renderer");
  }
}

/// Renders in progress per scene (GIL held when touched): the sun, the render settings and
/// the edits may change between renders, never during one.
std::unordered_map<const Scene*, int> g_rendering;

void require_not_rendering(const Scene& scene, const char* what) {
  const auto it = g_rendering.find(&scene);
  if (it != g_rendering.end() && it->second > 0) {
    throw Error(std::string("Scene.") + what + ": a Renderer is rendering this scene in another thread; wait for it");
  }
}

/// The same check for a Renderer call that edits the brightness (`what`: "Renderer.dab").
void require_no_render_of(const Scene& scene, const std::string& what) {
  const auto it = g_rendering.find(&scene);
  if (it != g_rendering.end() && it->second > 0) {
    throw Error(what + ": a Renderer is rendering this scene in another thread; wait for it");
  }
}

/// Marks a scene as being rendered for its lifetime (construct and destroy with the GIL).
struct Rendering {
  const Scene* scene;
  explicit Rendering(const Scene* s) : scene(s) { ++g_rendering[s]; }
  ~Rendering() {
    if (--g_rendering[scene] <= 0) g_rendering.erase(scene);
  }
  Rendering(const Rendering&) = delete;
  Rendering& operator=(const Rendering&) = delete;
};

struct PyShotGuide {
  py::array guide, weight;
  py::dict view;
  std::size_t samples = 0, unseen = 0;
  bool scene_plane = true;
  int width = 0, height = 0;
};

Vec3 vec3_of(const py::handle& o, const char* what) {
  std::vector<float> v;
  try {
    v = o.cast<std::vector<float>>();
  } catch (const py::cast_error&) {
    throw Error(std::string(what) + ": expected three numbers");
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
    throw Error(std::string(what) + ": expected three finite numbers");
  }
  return {v[0], v[1], v[2]};
}

Vec3 unit(Vec3 v, const char* what) {
  const float n = std::sqrt(dot(v, v));
  if (!(n > 1e-12f)) throw Error(std::string(what) + ": must not be zero");
  return v * (1.0f / n);
}

/// The element type and width of a row type: std::array<E, K>, Vec2 or Vec3.
template <class T>
struct RowTraits;
template <class E, std::size_t K>
struct RowTraits<std::array<E, K>> {
  using Element = E;
  static constexpr std::size_t width = K;
};
template <>
struct RowTraits<Vec2> {
  using Element = float;
  static constexpr std::size_t width = 2;
};
template <>
struct RowTraits<Vec3> {
  using Element = float;
  static constexpr std::size_t width = 3;
};

/// Rows as an (N, k) array (one copy: the rows are packed, so it is a memcpy).
template <class T>
py::array rows_array(const std::vector<T>& rows) {
  using E = typename RowTraits<T>::Element;
  constexpr std::size_t K = RowTraits<T>::width;
  static_assert(sizeof(T) == K * sizeof(E), "rows must be packed");
  py::array_t<E> a({py::ssize_t(rows.size()), py::ssize_t(K)});
  if (!rows.empty()) std::memcpy(a.mutable_data(), rows.data(), rows.size() * sizeof(T));
  return a;
}

/// Reads an (N, k) array of `what` into rows of type T.
template <class T>
std::vector<T> rows_of(const py::handle& o, const std::string& what) {
  using E = typename RowTraits<T>::Element;
  constexpr std::size_t K = RowTraits<T>::width;
  const auto a = py::array_t<E, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a || a.ndim() != 2 || a.shape(1) != py::ssize_t(K)) {
    throw Error(what + ": expected an array of shape (N, " + std::to_string(K) + ")");
  }
  std::vector<T> out(std::size_t(a.shape(0)));
  const E* d = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t k = 0; k < K; ++k) {
      out[i][int(k)] = d[K * i + k];
      if constexpr (std::is_floating_point_v<E>) {
        if (!std::isfinite(out[i][int(k)])) throw Error(what + ": row " + std::to_string(i) + " is not finite");
      }
    }
  }
  return out;
}

/// The index of object `object` (an index or a name) of `scene`.
std::size_t object_index(const Scene& scene, const py::object& object) {
  if (PyUnicode_Check(object.ptr())) {
    const std::string name = object.cast<std::string>();
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      if (scene.objects[i].name == name) return i;
    }
    std::string names;
    for (const auto& o : scene.objects) names += (names.empty() ? "" : ", ") + o.name;
    throw Error("the scene has no object '" + name + "' (objects: " + names + ")");
  }
  if (PyBool_Check(object.ptr()) || !PyIndex_Check(object.ptr())) {
    throw py::type_error("object: expected an index or a name; got " + std::string(py::str(py::type::of(object).attr("__name__"))));
  }
  const long long i = int_arg(object, "object", -(1LL << 62), 1LL << 62);
  if (i < 0 || std::size_t(i) >= scene.objects.size()) {
    throw Error("object index " + std::to_string(i) + " is out of range (the scene has " +
                std::to_string(scene.objects.size()) + " objects)");
  }
  return std::size_t(i);
}

/// The interpolative material of object `object`; throws for another material.
InterpolativeMaterial& interpolative_of(Scene& scene, const py::object& object) {
  render::SceneObject& o = scene.objects[object_index(scene, object)];
  if (!o.material.interpolative) throw Error("object '" + o.name + "' does not have the interpolative material");
  return *o.material.interpolative;
}

py::array float_vector(const std::vector<float>& v) {
  py::array_t<float> a(py::ssize_t(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// A stroke document's JSON text from a list of stroke dicts (the file's "strokes"
/// entries; numpy numbers and arrays allowed), for render::parse_strokes.
std::string strokes_json(const py::object& strokes, const std::string& source) {
  py::list entries;
  try {
    for (const py::handle s : strokes) entries.append(s);
  } catch (const py::error_already_set&) {
    throw Error(source + ": strokes must be a stroke file's path or a list of stroke dicts");
  }
  py::dict doc;
  doc["format"] = "chiaro-strokes";
  doc["version"] = 1;
  doc["strokes"] = entries;
  const py::cpp_function plain([](const py::handle& o) -> py::object {
    if (py::hasattr(o, "tolist")) return o.attr("tolist")();  // numpy scalars and arrays
    throw py::type_error("objects of type " + std::string(py::str(py::type::of(o).attr("__name__"))) + " are not JSON values");
  });
  try {
    return py::module_::import("json").attr("dumps")(doc, py::arg("default") = plain, py::arg("allow_nan") = false)
        .cast<std::string>();
  } catch (py::error_already_set& e) {
    const std::string what = py::str(e.value());
    throw Error(source + ": the strokes are not JSON values (" + what + ")");
  }
}

py::dict stroke_dict(const render::Stroke& s) {
  py::dict d;
  d["camera"] = s.camera;
  if (s.width > 0) d["size"] = py::make_tuple(s.width, s.height);
  d["mode"] = s.mode == BrushMode::Increase ? "increase" : s.mode == BrushMode::Decrease ? "decrease" : "restore";
  d["radius"] = s.radius;
  d["amount"] = s.amount;
  d["alpha"] = s.alpha;
  if (s.falloff != BrushFalloff::Smooth) d["falloff"] = brush_falloff_name(s.falloff);
  py::list path;
  for (const auto& p : s.path) path.append(py::make_tuple(p[0], p[1]));
  d["path"] = path;
  return d;
}

/// A LightMask from an array (H, W) or (H, W, 1-4), framed by the scene's sun as a file would be.
std::shared_ptr<LightMask> light_mask_of_array(const py::handle& image, const Scene& scene, const std::string& what) {
  Image img = array_to_image(image, what);
  if (img.channels > 4) throw Error(what + ": the image has " + std::to_string(img.channels) + " channels (1 to 4)");
  const double aspect = render::plane_aspect(scene.sun, img.width, img.height, "array");
  return std::make_shared<LightMask>(std::move(img), render::mask_frame(scene.sun, aspect), scene.sun.gobo, "array");
}

PyShotGuide shot_guide_py(const std::shared_ptr<Scene>& scene, const py::object& camera, const py::object& painting,
                          const py::object& size, const py::object& spp, const py::object& unseen_value,
                          double unseen_weight, const py::object& context, const py::object& threads) {
  const std::string what = "shot_guide";
  require_not_rendering(*scene, "shot_guide");
  std::vector<long long> wh;
  try {
    wh = size.cast<std::vector<long long>>();
  } catch (const py::cast_error&) {
    throw Error(what + ": size: expected (width, height)");
  }
  if (wh.size() != 2) throw Error(what + ": size: expected (width, height)");
  render::ShotOptions so;
  so.mask_width = int(int_arg(py::int_(wh[0]), what + ": size width", 1, render::LightViewFile::kMaxPixels));
  so.mask_height = int(int_arg(py::int_(wh[1]), what + ": size height", 1, render::LightViewFile::kMaxPixels));
  if (!spp.is_none()) so.spp = int(int_arg(spp, what + ": spp", 1, render::kMaxSpp));
  if (!unseen_value.is_none()) so.unseen_value = float(number_arg(unseen_value, what + ": unseen_value", 0, 1));
  so.unseen_weight = float(number_arg(py::float_(unseen_weight), what + ": unseen_weight", 0, 1e6));
  const std::string cam_name = camera.is_none() ? std::string() : camera.cast<std::string>();
  const render::Camera& cam = scene->camera(cam_name);
  Image v;
  if (is_path(painting)) {
    const std::string path = path_arg(painting, what + ": painting");
    py::gil_scoped_release release;
    v = load_guide(path);
  } else {
    v = value_channel(array_to_image(painting, what + ": painting"));
  }
  const std::shared_ptr<ExecutionContext> ctx = context_for(context, threads);
  SignalJob job;
  render::ShotGuide shot;
  {
    Rendering rendering(scene.get());
    py::gil_scoped_release release;
    render::Renderer renderer(*scene, *ctx);
    try {
      shot = render::shot_guide(renderer, cam, v, so, job.job());
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::Interrupted) throw;
    }
  }
  job.rethrow();
  if (shot.guide.empty()) throw Error(what + ": interrupted", ErrorKind::Interrupted);
  PyShotGuide out;
  out.width = shot.guide.width;
  out.height = shot.guide.height;
  out.samples = shot.samples;
  out.unseen = shot.unseen;
  out.scene_plane = shot.scene_plane;
  out.view = py::module_::import("json").attr("loads")(
      render::light_view_to_json(render::shot_view_file(*scene, shot, "guide.exr")));
  out.guide = image_to_array(std::move(shot.guide));
  out.weight = image_to_array(std::move(shot.weight));
  return out;
}

/// The Python object behind chiaro.Renderer: holds the scene, the context and the masks
/// it renders with (shared_ptrs), so each outlives the C++ Renderer that borrows it.
class PyRenderer {
  static constexpr const char* kBusy = "Renderer: already rendering in another thread";

 public:
  PyRenderer(std::shared_ptr<Scene> scene, const py::object& context, const py::object& threads)
      : scene_(std::move(scene)), context_(context_for(context, threads)) {
    {
      py::gil_scoped_release release;
      renderer_ = std::make_unique<render::Renderer>(*scene_, *context_);
    }
    ++g_renderers[scene_.get()];
  }
  ~PyRenderer() {
    renderer_.reset();
    if (--g_renderers[scene_.get()] <= 0) g_renderers.erase(scene_.get());
  }
  PyRenderer(const PyRenderer&) = delete;
  PyRenderer& operator=(const PyRenderer&) = delete;

  /// The mask a call renders with: None = the scene's sun.mask (none when it has none),
  /// False = no mask, a path or a chiaro.LightMask.
  std::shared_ptr<const LightMask> mask_of(const py::object& mask, bool scene_default) {
    if (mask.is_none()) {
      if (!scene_default || scene_->sun.mask.empty()) return nullptr;
      // Read for every call: the sun (hence the frame) and sun.mask may change between calls.
      const std::string path = scene_->sun.mask;
      py::gil_scoped_release release;
      return std::make_shared<LightMask>(render::load_light_mask(path, scene_->sun));
    }
    if (PyBool_Check(mask.ptr())) {
      if (mask.cast<bool>()) throw Error("Renderer: mask=True is not a mask (None: the scene's, False: none, a path or a LightMask)");
      return nullptr;
    }
    if (py::isinstance<LightMask>(mask)) return mask.cast<std::shared_ptr<LightMask>>();
    if (py::isinstance<py::array>(mask)) return light_mask_of_array(mask, *scene_, "Renderer: mask");
    if (is_path(mask)) {
      const std::string path = path_arg(mask, "Renderer: mask");
      py::gil_scoped_release release;
      return std::make_shared<LightMask>(render::load_light_mask(path, scene_->sun));
    }
    throw Error("Renderer: mask must be None, False, a path, an array or a chiaro.LightMask; got " +
                std::string(py::str(py::type::of(mask).attr("__name__"))));
  }

  static render::BrightnessView view_of(const std::string& v) {
    if (v == "edited") return render::BrightnessView::Edited;
    if (v == "default") return render::BrightnessView::Default;
    if (v == "lambert") return render::BrightnessView::Lambert;
    throw Error("Renderer: view = \"" + v + "\" is not one of: edited, default, lambert");
  }

  static unsigned aov_groups(const py::object& aovs) {
    if (aovs.is_none()) return render::kAovsAll;
    static const std::pair<const char*, unsigned> kGroups[] = {
        {"beauty", render::kAovsBeauty}, {"sun", render::kAovsSun},       {"sun_unmasked", render::kAovsSunUnmasked},
        {"ambient", render::kAovsAmbient}, {"mask", render::kAovsMask},   {"albedo", render::kAovsAlbedo},
        {"normal", render::kAovsNormal}, {"depth", render::kAovsDepth}, {"brightness", render::kAovsBrightness},
        {"gobo_uv", render::kAovsGoboUv}};
    unsigned bits = 0;
    const auto one = [&](const std::string& g) {
      for (const auto& [name, bit] : kGroups) {
        if (g == name) {
          bits |= bit;
          return;
        }
      }
      throw Error("Renderer: aovs: \"" + g +
                  "\" is not one of: beauty, sun, sun_unmasked, ambient, mask, albedo, normal, depth, brightness, gobo_uv");
    };
    if (PyUnicode_Check(aovs.ptr())) {
      one(aovs.cast<std::string>());
    } else {
      for (const py::handle g : aovs) one(py::str(g));
    }
    if (bits == 0) throw Error("Renderer: aovs: choose at least one group");
    return bits;
  }

  render::RenderOptions options(const py::object& width, const py::object& height, const py::object& spp,
                                const py::object& seed, const std::string& view, const py::object& aovs) const {
    render::RenderOptions ro;
    ro.aovs = aov_groups(aovs);
    ro.width = width.is_none() ? scene_->render.width : int(int_arg(width, "Renderer: width", 1, 32768));
    ro.height = height.is_none() ? scene_->render.height : int(int_arg(height, "Renderer: height", 1, 32768));
    ro.spp = spp.is_none() ? scene_->render.spp : int(int_arg(spp, "Renderer: spp", 1, 4096));
    ro.seed = seed.is_none() ? scene_->render.seed : seed_arg(seed, "Renderer: seed");
    ro.brightness = view_of(view);
    if (ro.width < 1 || ro.height < 1 || ro.width > 32768 || ro.height > 32768) {
      throw Error("Renderer: size " + std::to_string(ro.width) + "x" + std::to_string(ro.height) +
                  " is out of range [1, 32768]");
    }
    if (ro.spp < 1) throw Error("Renderer: spp must be at least 1; got " + std::to_string(ro.spp));
    return ro;
  }

  py::dict render_camera(const py::object& camera, const py::object& width, const py::object& height,
                         const py::object& spp, const py::object& seed, const py::object& mask, const std::string& view,
                         const py::object& aovs, const py::object& pattern) {
    BusyGuard busy(busy_, kBusy);
    const render::RenderOptions ro = options(width, height, spp, seed, view, aovs);
    const std::string name = camera.is_none() ? std::string() : camera.cast<std::string>();
    const render::Camera& cam = scene_->camera(name);
    const std::shared_ptr<const LightMask> m = pattern.is_none() ? mask_of(mask, true) : pattern_mask(pattern, mask);
    return run(render::camera_view(cam, ro.width, ro.height), ro, m);
  }

  /// render(pattern=...): the pattern's mask (rendered at its optimisation size; or `mask`, an
  /// image made from it: a path or an array) on the plane render::pattern_plane says, as
  /// `chiaro render --pattern [--mask]` lights it; the recorded plane's warning is a UserWarning.
  std::shared_ptr<const LightMask> pattern_mask(const py::object& pattern, const py::object& mask) {
    Pattern loaded;
    const Pattern* p = nullptr;
    std::string source = "the pattern";
    if (py::isinstance<Pattern>(pattern)) {
      p = pattern.cast<const Pattern*>();
    } else if (is_path(pattern)) {
      source = path_arg(pattern, "Renderer: pattern");
      loaded = load_pattern(source);
      p = &loaded;
    } else {
      throw py::type_error("Renderer: pattern must be a chiaro.Pattern or a path to PATTERN.json; got " +
                  std::string(py::str(py::type::of(pattern).attr("__name__"))));
    }
    const render::PatternPlane plane = render::pattern_plane(*p, *scene_, source);
    if (!plane.warning.empty() && PyErr_WarnEx(PyExc_UserWarning, ("chiaro: " + plane.warning).c_str(), 1) != 0) {
      throw py::error_already_set();
    }
    Image image;
    std::string name = source;
    if (mask.is_none()) {
      image = render_mask(p->shapes, p->instances, PlaneFrame{p->params.width, p->params.height, p->params.shape_size, p->params.wrap});
    } else if (py::isinstance<py::array>(mask) && !PyBool_Check(mask.ptr())) {
      image = array_to_image(mask, "Renderer: mask");
      if (image.channels > 4) throw Error("Renderer: mask: the image has " + std::to_string(image.channels) + " channels (1 to 4)");
      name = "array";
    } else if (is_path(mask)) {
      name = path_arg(mask, "Renderer: mask");
      std::error_code ec;
      if (!std::filesystem::exists(name, ec)) throw Error("light mask '" + name + "': no such file");
      image = read_image(name);
    } else {
      throw Error("Renderer: with pattern, mask must be None (the pattern's mask) or an image made from it (a path or "
                  "an array, e.g. its soft mask); got " + std::string(py::str(py::type::of(mask).attr("__name__"))));
    }
    return std::make_shared<LightMask>(render::pattern_light_mask(std::move(image), plane, *scene_, name));
  }

  py::dict render_light_view(const py::object& width, const py::object& height, const py::object& spp,
                             const py::object& seed, const py::object& mask, const std::string& view,
                             const py::object& aovs) {
    BusyGuard busy(busy_, kBusy);
    const std::shared_ptr<const LightMask> m = mask_of(mask, false);
    // The frame and size as `chiaro lightview` chooses them (render/light_view.h).
    int w = width.is_none() ? 0 : int(int_arg(width, "Renderer: width", 1, 32768));
    int h = height.is_none() ? 0 : int(int_arg(height, "Renderer: height", 1, 32768));
    if ((!width.is_none() && (w < 1 || w > 32768)) || (!height.is_none() && (h < 1 || h > 32768))) {
      throw Error("Renderer: size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range [1, 32768]");
    }
    if (w == 0 && h > 0) w = m ? m->width() : 1024;
    const render::LightViewPlan plan = render::plan_light_view(*scene_, m, "mask", w, h);
    const render::RenderOptions ro =
        options(py::int_(plan.width), py::int_(plan.height), spp.is_none() ? py::int_(1) : spp, seed, view, aovs);
    const render::MaskFrame frame = plan.frame;
    return run(render::light_view(frame, renderer_->light_view_lift(frame)), ro, m);
  }

  py::array default_brightness(const py::object& object, const py::object& mask) {
    BusyGuard busy(busy_, kBusy);
    const std::size_t i = object_index(*scene_, object);
    const std::shared_ptr<const LightMask> m = mask_of(mask, true);
    std::vector<float> values;
    {
      Rendering rendering(scene_.get());
      py::gil_scoped_release release;
      values = renderer_->default_brightness(i, m.get());
    }
    return float_vector(values);
  }

  /// The interpolative object a brush call names: None = the only one (as `chiaro paint`
  /// without --object), a name or an index.
  std::size_t paint_object(const py::object& object) const {
    if (object.is_none()) return render::interpolative_object(*scene_, "");
    if (PyUnicode_Check(object.ptr())) return render::interpolative_object(*scene_, object.cast<std::string>());
    const std::size_t i = object_index(*scene_, object);
    if (!scene_->objects[i].material.interpolative) {
      throw Error("object '" + scene_->objects[i].name + "' does not have the interpolative material");
    }
    return i;
  }

  /// f_s of object `i` for `m`, brought up to date with the GIL released (the scene marked
  /// as rendered meanwhile, so no edit can slip in); then, with the GIL held, checks that no
  /// other Renderer renders the scene, so the caller may edit it until it lets the GIL go.
  const std::vector<float>& fresh_defaults(std::size_t i, const LightMask* m, const std::string& what) {
    require_no_render_of(*scene_, what);
    {
      Rendering rendering(scene_.get());
      py::gil_scoped_release release;
      (void)renderer_->default_brightness(i, m);
    }
    require_no_render_of(*scene_, what);
    return renderer_->default_brightness(i, m);  // up to date: no recomputation
  }

  std::size_t dab(const py::object& object, const py::object& position, const std::string& mode, float radius,
                  float amount, float alpha, const std::string& falloff, const py::object& mask) {
    BusyGuard busy(busy_, kBusy);
    const std::size_t i = paint_object(object);
    const BrushMode bm = parse_brush_mode(mode, "Renderer.dab: mode");
    const BrushFalloff bf = parse_brush_falloff(falloff, "Renderer.dab: falloff");
    const Vec3 c = vec3_of(position, "Renderer.dab: position");
    const std::shared_ptr<const LightMask> m = mask_of(mask, true);
    const std::vector<float>& defaults = fresh_defaults(i, m.get(), "Renderer.dab");
    InterpolativeMaterial& im = *scene_->objects[i].material.interpolative;
    const bool had_edits = im.has_edits;
    if (!had_edits) {  // the edits start at f_s, as paint_strokes'
      im.samples.set_values(defaults);
      im.has_edits = true;
    }
    try {
      return apply_dab(im.samples, defaults, {c.x, c.y, c.z}, radius, bm, amount, alpha, bf);
    } catch (...) {  // a bad radius, amount or alpha: nothing changed
      if (!had_edits) {
        std::fill(im.samples.values().begin(), im.samples.values().end(), 0.0f);
        im.has_edits = false;
      }
      throw;
    }
  }

  py::object pick(float x, float y, const py::object& camera, const py::object& width, const py::object& height) {
    BusyGuard busy(busy_, kBusy);
    const std::string name = camera.is_none() ? std::string() : camera.cast<std::string>();
    const render::Camera& cam = scene_->camera(name);
    const int w = width.is_none() ? scene_->render.width : int(int_arg(width, "Renderer.pick: width", 1, 32768));
    const int h = height.is_none() ? scene_->render.height : int(int_arg(height, "Renderer.pick: height", 1, 32768));
    if (w < 1 || h < 1 || w > 32768 || h > 32768) {
      throw Error("Renderer.pick: size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range [1, 32768]");
    }
    if (!std::isfinite(x) || !std::isfinite(y)) throw Error("Renderer.pick: x and y must be finite");
    const render::Renderer::Pick p = renderer_->pick(render::camera_view(cam, w, h), w, h, x, y);
    if (!p.hit) return py::none();
    py::dict d;
    d["object"] = p.object;
    d["name"] = scene_->objects[p.object].name;
    d["triangle"] = p.triangle;
    d["uv"] = py::make_tuple(p.u, p.v);
    d["position"] = py::make_tuple(p.position.x, p.position.y, p.position.z);
    return d;
  }

  py::dict paint(const py::object& strokes, const py::object& object, const py::object& mask) {
    BusyGuard busy(busy_, kBusy);
    std::string source;
    std::vector<render::Stroke> list;
    if (PyUnicode_Check(strokes.ptr()) || py::hasattr(strokes, "__fspath__")) {
      source = fspath(strokes);
      list = render::load_strokes(source);
    } else {
      source = "Renderer.paint";
      list = render::parse_strokes(strokes_json(strokes, source), source);
    }
    const std::size_t i = paint_object(object);
    for (std::size_t k = 0; k < list.size(); ++k) {  // every camera exists before any work (as the CLI)
      try {
        (void)scene_->camera(list[k].camera);
      } catch (const Error& e) {
        throw Error(source + ": strokes[" + std::to_string(k) + "].camera: " + e.what());
      }
    }
    const std::shared_ptr<const LightMask> m = mask_of(mask, true);
    (void)fresh_defaults(i, m.get(), "Renderer.paint");
    const render::PaintResult r = render::paint_strokes(*renderer_, *scene_, i, list, m.get());
    py::dict d;
    d["dabs"] = r.dabs;
    d["missed"] = r.missed;
    d["samples_changed"] = r.samples_changed;
    return d;
  }

  void cancel() { cancel_.store(true); }
  bool complete() const { return complete_; }
  int rows_done() const { return rows_done_; }
  py::object partial() const { return partial_; }
  render::Renderer& get() { return *renderer_; }
  const std::shared_ptr<Scene>& scene() const { return scene_; }
  std::shared_ptr<ExecutionContext> context() const { return context_; }

 private:

  py::dict run(const render::View& v, const render::RenderOptions& ro, const std::shared_ptr<const LightMask>& m) {
    cancel_.store(false);
    partial_ = py::none();
    SignalJob job;
    Job j = job.job();
    CancelToken& token = job.token();
    const auto signal_progress = j.progress;
    j.progress = [&](double f, std::string_view s) {
      signal_progress(f, s);
      if (cancel_.load()) token.request();
    };
    render::RenderStats stats;
    Image aovs;
    {
      Rendering rendering(scene_.get());  // released after the GIL is taken back
      py::gil_scoped_release release;
      aovs = renderer_->render(v, ro, m.get(), &stats, j);
    }
    complete_ = stats.complete;
    rows_done_ = stats.rows_done;
    py::dict out = to_dict(std::move(aovs));
    if (!stats.complete) {
      partial_ = out;
      job.rethrow();  // Ctrl-C: KeyboardInterrupt; the rows done are in Renderer.partial
    }
    return out;
  }

  static py::dict to_dict(Image&& aovs) {
    std::vector<std::string> names = aovs.channel_names;
    if (names.size() != std::size_t(aovs.channels)) names = render::aov_channel_names();
    const py::array all = image_to_array(std::move(aovs), false);
    py::dict d;
    const py::object ellipsis = py::module_::import("builtins").attr("Ellipsis");
    for (std::size_t c = 0; c < names.size(); ++c) {
      d[py::str(names[c])] = all[py::make_tuple(ellipsis, py::int_(c))];  // a view of channel c
    }
    return d;
  }

  std::shared_ptr<Scene> scene_;
  std::shared_ptr<ExecutionContext> context_;
  std::unique_ptr<render::Renderer> renderer_;  // last: destroyed before what it borrows
  py::object partial_ = py::none();
  bool complete_ = false;
  int rows_done_ = 0;
  std::atomic<bool> cancel_{false}, busy_{false};
};

/// The object-space mesh of Scene.add_object's arrays, checked: triangles name vertices,
/// uvs and normals have a row per vertex; normals made unit (default: area-weighted).
TriangleMesh mesh_of_arrays(const std::string& what, const py::object& vertices, const py::object& triangles,
                            const py::object& normals, const py::object& uvs) {
  TriangleMesh mesh;
  mesh.vertices = rows_of<Vec3>(vertices, what + ": vertices");
  mesh.triangles = triangle_rows(triangles, what + ": triangles", mesh.vertices.size());
  if (mesh.triangles.empty()) throw Error(what + ": no triangles");
  if (!uvs.is_none()) {
    mesh.uvs = rows_of<Vec2>(uvs, what + ": uvs");
    if (mesh.uvs.size() != mesh.vertices.size()) throw Error(what + ": uvs must have one row per vertex");
  }
  if (!normals.is_none()) {
    mesh.normals = rows_of<Vec3>(normals, what + ": normals");
    if (mesh.normals.size() != mesh.vertices.size()) throw Error(what + ": normals must have one row per vertex");
    for (auto& n : mesh.normals) {
      const float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(l > 0)) throw Error(what + ": a normal is zero");
      if (std::abs(l - 1.0f) > 1e-4f) {  // unit normals are kept as given (bit for bit, as a file's)
        n = {n.x / l, n.y / l, n.z / l};
      }
    }
  } else {
    render::ensure_normals(mesh);
  }
  return mesh;
}

/// Scene.add_object's scale: a number or three, each non-zero.
Vec3 scale_of(const py::object& scale, const std::string& what) {
  Vec3 sc{1, 1, 1};
  if (PyFloat_Check(scale.ptr()) || PyLong_Check(scale.ptr())) {
    const float k = scale.cast<float>();
    sc = {k, k, k};
  } else {
    sc = vec3_of(scale, (what + ": scale").c_str());
  }
  if (!(std::abs(sc.x) > 1e-12f && std::abs(sc.y) > 1e-12f && std::abs(sc.z) > 1e-12f)) {
    throw Error(what + ": scale must be non-zero and finite");
  }
  return sc;
}

/// Places `obj` by a host's object-to-world matrix `transform` (Blender's matrix_world)
/// instead of its placement, which must be the identity.
void place_by_transform(render::SceneObject& obj, const py::object& transform, const std::string& what) {
  const auto same = [](Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
  const render::Placement& pl = obj.placement;
  if (!(same(pl.translate, Vec3{}) && same(pl.rotate, Vec3{}) && same(pl.scale, Vec3{1, 1, 1}))) {
    throw Error(what + ": give transform or translate/rotate/scale, not both");
  }
  const auto rows = rows_of<std::array<double, 4>>(transform, what + ": transform");
  if (rows.size() != 4 || rows[3][0] != 0 || rows[3][1] != 0 || rows[3][2] != 0 || rows[3][3] != 1) {
    throw Error(what + ": transform must be a 4x4 affine matrix (last row 0, 0, 0, 1)");
  }
  double a[3][3];
  for (int i = 0; i < 3; ++i) for (int j = 0; j < 3; ++j) a[i][j] = rows[std::size_t(i)][std::size_t(j)];
  // Cofactors: det * inverse transpose, the normals' matrix up to scale.
  double c[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      c[i][j] = a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1];
    }
  }
  const double det = a[0][0] * c[0][0] + a[0][1] * c[0][1] + a[0][2] * c[0][2];
  if (!(std::abs(det) > 1e-18) || !std::isfinite(det)) throw Error(what + ": transform is singular");
  const double sign = det > 0 ? 1.0 : -1.0;
  TriangleMesh placed = *obj.object_mesh;
  for (auto& v : placed.vertices) {
    const double x = v[0], y = v[1], z = v[2];
    for (int i = 0; i < 3; ++i) {
      v[std::size_t(i)] = float(a[i][0] * x + a[i][1] * y + a[i][2] * z + rows[std::size_t(i)][3]);
    }
  }
  for (auto& n : placed.normals) {
    double q[3];
    for (int i = 0; i < 3; ++i) q[i] = sign * (c[i][0] * n[0] + c[i][1] * n[1] + c[i][2] * n[2]);
    const double l = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    for (int i = 0; i < 3; ++i) n[std::size_t(i)] = float(q[i] / l);
  }
  obj.mesh = std::move(placed);
}

/// The interpolative material of Scene.add_object's keywords (dim, mid, high, curve,
/// spacing, brightness), not yet prepared for its mesh.
InterpolativeMaterial interpolative_material(const std::string& what, const py::object& dim, const py::object& mid,
                                             const py::object& high, const py::object& curve, float spacing,
                                             const py::object& brightness) {
  InterpolativeMaterial im;
  const py::object tones[3] = {dim, mid, high};
  const char* names[3] = {"dim", "mid", "high"};
  for (int t = 0; t < 3; ++t) {
    if (tones[t].is_none()) continue;
    const Vec3 c = vec3_of(tones[t], (what + ": " + names[t]).c_str());
    im.colours[std::size_t(t)] = {c.x, c.y, c.z};
  }
  if (!curve.is_none()) {
    if (py::isinstance<ShadingCurve>(curve)) {
      im.curve = curve.cast<ShadingCurve>();
    } else if (PyUnicode_Check(curve.ptr())) {
      im.curve = ShadingCurve::preset(curve.cast<std::string>(), what + ": curve");
    } else {
      std::vector<CurvePoint> points;
      try {
        for (const py::handle p : curve) {
          const auto xy = p.cast<std::pair<float, float>>();
          points.push_back({xy.first, xy.second});
        }
      } catch (const py::error_already_set&) {
        throw Error(what + ": curve must be a ShadingCurve, a preset name or a list of (x, y) points");
      } catch (const py::cast_error&) {
        throw Error(what + ": curve must be a ShadingCurve, a preset name or a list of (x, y) points");
      }
      im.curve = ShadingCurve(std::move(points), what + ": curve");
    }
  }
  if (!(spacing >= 0 && spacing <= 1e6)) throw Error(what + ": spacing must be in [0, 1e6] (0: automatic)");
  im.spacing = spacing;
  if (!brightness.is_none()) {
    im.brightness_path = path_arg(brightness, what + ": brightness");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(im.brightness_path, ec)) {
      throw Error(what + ": brightness: no such file '" + im.brightness_path + "'");
    }
  }
  return im;
}

/// Scene.add_object: an object from arrays; returns its index.
std::size_t add_object(Scene& s, const std::string& name, const py::object& vertices, const py::object& triangles,
                       const py::object& normals, const py::object& uvs, const py::object& translate,
                       const py::object& rotate, const py::object& scale, const py::object& albedo,
                       const std::string& material, const py::object& dim, const py::object& mid,
                       const py::object& high, const py::object& curve, float spacing, const py::object& brightness,
                       const py::object& transform) {
  require_no_renderer(s, "add_object");
  require_not_rendering(s, "add_object");
  if (material != "lambert" && material != "interpolative") {
    throw Error("Scene.add_object('" + name + "'): material = \"" + material + "\" is not one of: lambert, interpolative");
  }
  const std::string what = "Scene.add_object('" + name + "')";
  render::SceneObject obj;
  obj.name = name;
  obj.source = "array";
  obj.object_mesh = std::make_shared<const TriangleMesh>(mesh_of_arrays(what, vertices, triangles, normals, uvs));
  const Vec3 sc = scale_of(scale, what);
  obj.placement = {vec3_of(translate, (what + ": translate").c_str()), vec3_of(rotate, (what + ": rotate").c_str()), sc};
  if (transform.is_none()) {
    render::place_object(obj);
  } else {
    place_by_transform(obj, transform, what);
  }
  obj.material.albedo = vec3_of(albedo, (what + ": albedo").c_str());
  for (int i = 0; i < 3; ++i) {
    if (!(obj.material.albedo[i] >= 0.0f && obj.material.albedo[i] <= 1.0f)) {
      throw Error(what + ": albedo component " + std::to_string(i) + " = " + to_text(obj.material.albedo[i]) +
                  " is out of range [0, 1] (as a scene file's object.material.albedo)");
    }
  }
  if (!(spacing >= 0 && spacing <= 1e6)) throw Error(what + ": spacing must be in [0, 1e6] (0: automatic)");
  if (material != "interpolative") {
    const char* only[] = {"dim", "mid", "high", "curve", "brightness"};
    const py::object given[] = {dim, mid, high, curve, brightness};
    for (int k = 0; k < 5; ++k) {
      if (!given[k].is_none()) throw Error(what + ": " + only[k] + " is for material='interpolative' only");
    }
    if (spacing != 0) throw Error(what + ": spacing is for material='interpolative' only");
  }
  if (material == "interpolative") {
    InterpolativeMaterial im = interpolative_material(what, dim, mid, high, curve, spacing, brightness);
    {
      py::gil_scoped_release release;
      prepare_interpolative(im, obj.own_mesh(), obj.mesh);
    }
    obj.material.interpolative = std::move(im);
  }
  s.objects.push_back(std::move(obj));
  return s.objects.size() - 1;
}

/// A host's vector (a numpy array, a Blender Vector): as a tuple, for kwargs_to_toml.
py::object plain_vector(const py::handle& v) {
  if (PyUnicode_Check(v.ptr()) || PyList_Check(v.ptr()) || PyTuple_Check(v.ptr())) return py::reinterpret_borrow<py::object>(v);
  if (py::hasattr(v, "tolist")) return v.attr("tolist")();
  if (py::hasattr(v, "__iter__")) return py::tuple(py::reinterpret_borrow<py::object>(v));
  return py::reinterpret_borrow<py::object>(v);
}

bool is_vector_key(const std::string& k) {
  return k == "direction" || k == "up" || k == "colour" || k == "centre" || k == "offset" || k == "tint" || k == "background";
}

/// Scene.set_sun(**keys): through the library's [sun] reader (render::read_sun_table).
void set_sun(Scene& s, const py::kwargs& kwargs) {
  require_not_rendering(s, "set_sun");
  const std::string source = "Scene.set_sun";
  py::dict given;
  bool clear_mask = false, auto_height = false;
  for (auto [k, v] : kwargs) {
    const std::string key = py::str(k);
    if (v.is_none()) continue;
    if (key == "mask") {
      const std::string path = path_arg(v, source + ": mask");
      if (path.empty()) clear_mask = true;
      else given[k] = path;
      continue;
    }
    if (key == "plane_height" && (PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr())) && PyFloat_AsDouble(v.ptr()) == 0.0) {
      auto_height = true;  // 0: from the mask's aspect (a file leaves the key out)
      continue;
    }
    given[k] = is_vector_key(key) ? plain_vector(v) : py::reinterpret_borrow<py::object>(v);
  }
  const toml::table root = kwargs_to_toml(given, "sun", source);
  render::Sun sun = s.sun;
  if (clear_mask) sun.mask.clear();
  if (auto_height) sun.plane_height = 0.0f;
  render::read_sun_table(root["sun"].as_table(), source, "", sun);
  s.sun = sun;
}

const char* wrap_name(render::GoboControls::Wrap w) {
  using W = render::GoboControls::Wrap;
  return w == W::Black ? "black" : w == W::Repeat ? "repeat" : w == W::Mirror ? "mirror" : "clamp";
}

py::dict sun_dict(const Scene& s) {
  const render::Sun& sun = s.sun;
  const auto v3 = [](Vec3 v) { return py::make_tuple(v.x, v.y, v.z); };
  py::dict d;
  d["direction"] = v3(sun.direction);
  d["up"] = v3(sun.up);
  d["intensity"] = sun.intensity;
  d["colour"] = v3(sun.colour);
  d["angular_diameter"] = sun.angular_diameter;
  d["centre"] = v3(sun.centre);
  d["plane_width"] = sun.plane_width;
  d["plane_height"] = sun.plane_height;
  d["mask"] = sun.mask;
  d["density"] = sun.gobo.density;
  d["invert"] = sun.gobo.invert;
  d["wrap"] = wrap_name(sun.gobo.wrap);
  d["filter"] = sun.gobo.filter == render::GoboControls::Filter::Nearest ? "nearest" : "bilinear";
  d["offset"] = py::make_tuple(sun.gobo.offset_u, sun.gobo.offset_v);
  d["rotation"] = sun.gobo.rotation;
  d["scale"] = sun.gobo.scale;
  d["tint"] = v3(sun.gobo.tint);
  return d;
}

/// Scene.set_render(**keys): through the library's [render] reader.
void set_render(Scene& s, const py::kwargs& kwargs) {
  require_not_rendering(s, "set_render");
  const std::string source = "Scene.set_render";
  py::dict given;
  py::object width = py::none(), height = py::none();
  std::optional<std::uint64_t> seed;  // TOML integers stop at 2^63 - 1; seeds go to 2^64 - 1
  for (auto [k, v] : kwargs) {
    const std::string key = py::str(k);
    if (v.is_none()) continue;
    if (key == "seed") seed = seed_arg(v, source + ": seed");
    else if (key == "width") width = py::reinterpret_borrow<py::object>(v);
    else if (key == "height") height = py::reinterpret_borrow<py::object>(v);
    else given[k] = is_vector_key(key) ? plain_vector(v) : py::reinterpret_borrow<py::object>(v);
  }
  if (kwargs.contains("size")) throw Error(source + ": give width and height (not size)");
  if (!width.is_none() || !height.is_none()) {
    given["size"] = py::make_tuple(width.is_none() ? py::object(py::int_(s.render.width)) : width,
                                   height.is_none() ? py::object(py::int_(s.render.height)) : height);
  }
  const toml::table root = kwargs_to_toml(given, "render", source);
  render::RenderSettings r = s.render;
  render::read_render_table(root["render"].as_table(), source, r);
  if (seed) r.seed = *seed;
  s.render = r;
}

using SceneClass = py::class_<Scene, std::shared_ptr<Scene>>;

/// Scene's constructors and the calls that build and set it up: load, Scene(), add_object,
/// add_camera, set_sun, set_ambient, set_render, builtin.
void def_scene_building(SceneClass& scene) {
  scene
      .def_static(
          "load",
          [](const py::object& path) {
            const std::string p = fspath(path);
            py::gil_scoped_release release;
            return std::make_shared<Scene>(render::load_scene(p));
          },
          py::arg("path"),
          "Scene.load(path) -> Scene\n\nReads and validates a scene file (meshes and textures loaded); raises\n"
          "chiaro.InputError naming the file, line and key.")
      .def(py::init([]() {
             auto s = std::make_shared<Scene>();
             s->path = "array";
             return s;
           }),
           "Scene()\n\nAn empty scene (no objects, no cameras, the default sun) to build from arrays, as a\n"
           "host like Blender has it: add_object, add_camera, set_sun, set_render.")
      .def(
          "add_object", &add_object,
          py::arg("name"), py::arg("vertices"), py::arg("triangles"), py::kw_only(), py::arg("normals") = py::none(),
          py::arg("uvs") = py::none(), py::arg("translate") = py::make_tuple(0, 0, 0),
          py::arg("rotate") = py::make_tuple(0, 0, 0), py::arg("scale") = 1.0,
          py::arg("albedo") = py::make_tuple(0.8, 0.8, 0.8), py::arg("material") = "lambert", py::arg("dim") = py::none(),
          py::arg("mid") = py::none(), py::arg("high") = py::none(), py::arg("curve") = py::none(),
          py::arg("spacing") = 0.0f, py::arg("brightness") = py::none(), py::arg("transform") = py::none(),
          "add_object(name, vertices, triangles, *, normals=None, uvs=None, translate=(0, 0, 0),\n"
          "           rotate=(0, 0, 0), scale=1.0, albedo=(0.8, 0.8, 0.8), material='lambert',\n"
          "           dim=None, mid=None, high=None, curve=None, spacing=0, brightness=None,\n"
          "           transform=None) -> int\n\n"
          "transform: a 4x4 object-to-world matrix (column vectors, as Blender's matrix_world)\n"
          "instead of translate/rotate/scale; normals go by its inverse transpose.\n"
          "material='interpolative' gives the object the interpolative material as [object.material]\n"
          "type = \"interpolative\": dim/mid/high colours (values as written, sRGB), curve (a\n"
          "ShadingCurve, preset name or points; default 'smooth'), spacing (0: automatic) and a\n"
          "brightness .cbrt file to load.\n"
          "Adds a Lambert object from arrays in object space: vertices (N, 3), triangles (M, 3)\n"
          "indices, normals (N, 3) (default: area-weighted), uvs (N, 2); placed as an [[object]]:\n"
          "scale (a number or three), then rotate about X, Y, Z (degrees), then translate; albedo\n"
          "linear. Returns the object's index. Refused while a Renderer of this scene is alive.")
      .def(
          "add_camera",
          [](Scene& s, const std::string& name, const py::object& position, const py::object& look_at,
             const py::object& direction, const py::object& up, float fov, bool orthographic, float width) {
            require_not_rendering(s, "add_camera");
            const std::string what = "Scene.add_camera('" + name + "')";
            render::Camera c;
            c.name = name;
            c.orthographic = orthographic;
            c.position = vec3_of(position, (what + ": position").c_str());
            if (look_at.is_none() == direction.is_none()) throw Error(what + ": give exactly one of look_at and direction");
            c.forward = direction.is_none() ? unit(vec3_of(look_at, (what + ": look_at").c_str()) - c.position, (what + ": look_at - position").c_str())
                                            : unit(vec3_of(direction, (what + ": direction").c_str()), (what + ": direction").c_str());
            c.up = unit(vec3_of(up, (what + ": up").c_str()), (what + ": up").c_str());
            if (!(fov > 0 && fov < 180)) throw Error(what + ": fov must be in (0, 180) degrees");
            if (!(width > 0)) throw Error(what + ": width must be positive");
            c.fov = fov;
            c.width = width;
            for (const auto& other : s.cameras) {
              if (other.name == name) throw Error(what + ": the scene has a camera of that name");
            }
            s.cameras.push_back(c);
          },
          py::arg("name"), py::kw_only(), py::arg("position"), py::arg("look_at") = py::none(),
          py::arg("direction") = py::none(), py::arg("up") = py::make_tuple(0, 1, 0), py::arg("fov") = 40.0f,
          py::arg("orthographic") = false, py::arg("width") = 4.0f,
          "add_camera(name, *, position, look_at=None, direction=None, up=(0, 1, 0), fov=40,\n"
          "           orthographic=False, width=4)\n\nAdds a camera as a [[camera]] table.")
      .def("set_sun", &set_sun,
           "set_sun(*, direction=None, up=None, intensity=None, colour=None, angular_diameter=None,\n"
           "        centre=None, plane_width=None, plane_height=None, mask=None, density=None,\n"
           "        invert=None, wrap=None, offset=None, rotation=None, scale=None, tint=None, filter=None)\n\n"
           "Changes the [sun] keys given (None or absent: unchanged), read and validated as a scene\n"
           "file's [sun] (the same ranges and messages, docs/scene.md; chiaro.parameters('sun')):\n"
           "direction towards the sun (above the horizon, y > 0), the mask plane's up, centre,\n"
           "plane_width and plane_height (0: from the mask's aspect), colour (linear [r, g, b] or\n"
           "'#rrggbb'), the mask path ('' = none; relative to the working directory), and the gobo\n"
           "controls density, invert, wrap ('clamp', 'black', 'repeat', 'mirror'), offset (u, v),\n"
           "rotation, scale and tint, and the look-up filter ('bilinear', 'nearest'). An unknown keyword raises chiaro.InputError naming it; on any\n"
           "error the sun is unchanged. Allowed between renders: each render reads the sun anew.\n"
           "Scene.sun gives every key's value.")
      .def_property_readonly("sun", &sun_dict,
                             "The [sun] as a dict of set_sun's keywords (set_sun(**scene.sun) changes nothing).")
      .def(
          "set_ambient",
          [](Scene& s, const py::object& colour, const py::object& sky, const py::object& ground) {
            require_not_rendering(s, "set_ambient");
            render::Ambient a = s.ambient;
            if (!colour.is_none()) a.sky = a.ground = vec3_of(colour, "Scene.set_ambient: colour");
            if (!sky.is_none()) a.sky = vec3_of(sky, "Scene.set_ambient: sky");
            if (!ground.is_none()) a.ground = vec3_of(ground, "Scene.set_ambient: ground");
            s.ambient = a;
          },
          py::kw_only(), py::arg("colour") = py::none(), py::arg("sky") = py::none(), py::arg("ground") = py::none(),
          "set_ambient(*, colour=None, sky=None, ground=None)\n\n"
          "The [ambient] fill (linear): colour sets sky and ground alike.")
      .def("set_render", &set_render,
           "set_render(*, width=None, height=None, spp=None, seed=None, camera=None, background=None)\n\n"
           "Changes the [render] keys given, validated as a scene file's [render] (width and height\n"
           "are its size = [width, height]; the same ranges and messages).")
      .def_static("builtin", []() { return std::make_shared<Scene>(render::builtin_scene()); },
                  "Scene.builtin() -> Scene\n\nThe built-in demo scene (camera 'main', no mask).");
}

/// What a Scene tells (path, objects, cameras, render_settings, mask, __repr__) and the
/// edited brightness of its interpolative objects.
void def_scene_contents(SceneClass& scene) {
  scene
      .def_readonly("path", &Scene::path, "The scene file, or 'built-in'.")
      .def_property_readonly(
          "objects", [](const Scene& s) { std::vector<std::string> n; for (const auto& o : s.objects) n.push_back(o.name); return n; },
          "The objects' names, in order (object index = position).")
      .def_property_readonly(
          "cameras", [](const Scene& s) { std::vector<std::string> n; for (const auto& c : s.cameras) n.push_back(c.name); return n; },
          "The cameras' names.")
      .def_property_readonly(
          "render_settings",
          [](const Scene& s) {
            py::dict d;
            d["width"] = s.render.width;
            d["height"] = s.render.height;
            d["spp"] = s.render.spp;
            d["seed"] = s.render.seed;
            d["camera"] = s.render.camera;
            d["background"] = py::make_tuple(s.render.background.x, s.render.background.y, s.render.background.z);
            return d;
          },
          "The [render] table: dict(width, height, spp, seed, camera, background) (set_render's keywords).")
      .def_property_readonly("mask", [](const Scene& s) { return s.sun.mask; }, "sun.mask: the light mask's path ('' = none).")
      .def(
          "brightness",
          [](Scene& s, const py::object& object) -> py::object {
            const InterpolativeMaterial& im = interpolative_of(s, object);
            if (!im.has_edits) return py::none();
            return float_vector(im.samples.values());
          },
          py::arg("object"),
          "brightness(object) -> numpy.ndarray (N,) float32 | None\n\n"
          "The edited brightness of an interpolative object (by index or name), one value per\n"
          "sample in the order of Renderer.default_brightness (a copy); None when it has no edits\n"
          "(the edited view shows the default brightness then).")
      .def(
          "sample_positions",
          [](Scene& s, const py::object& object) {
            const InterpolativeMaterial& im = interpolative_of(s, object);
            py::dict d;
            d["positions"] = rows_array(im.samples.positions());
            d["normals"] = rows_array(im.samples.normals());
            return d;
          },
          py::arg("object"),
          "sample_positions(object) -> dict\n\n"
          "Where an interpolative object's brightness samples lie: dict(positions (N, 3), normals\n"
          "(N, 3)) float32, world space (the placed mesh), in the order of Scene.brightness (copies).\n"
          "A dab changes the samples within its radius of its position.")
      .def(
          "set_brightness",
          [](Scene& s, const py::object& object, const py::object& values) {
            require_not_rendering(s, "set_brightness");
            InterpolativeMaterial& im = interpolative_of(s, object);
            if (values.is_none()) {
              std::fill(im.samples.values().begin(), im.samples.values().end(), 0.0f);
              im.has_edits = false;
              return;
            }
            const FloatArray a = FloatArray::ensure(values);
            if (!a || a.ndim() != 1 || std::size_t(a.shape(0)) != im.samples.sample_count()) {
              throw Error("Scene.set_brightness: expected an array of " + std::to_string(im.samples.sample_count()) +
                          " values (one per sample)");
            }
            const float* d = a.data();
            for (py::ssize_t k = 0; k < a.shape(0); ++k) {
              if (!(d[k] >= 0.0f && d[k] <= 1.0f)) {
                throw Error("Scene.set_brightness: value " + std::to_string(k) + " is not in [0, 1]");
              }
            }
            std::copy(d, d + a.shape(0), im.samples.values().begin());
            im.has_edits = true;
          },
          py::arg("object"), py::arg("values"),
          "set_brightness(object, values)\n\n"
          "Replaces the edits of an interpolative object by `values` (N,) in [0, 1] (None: no\n"
          "edits). Not while a Renderer of this scene is rendering.")
      .def(
          "load_brightness",
          [](Scene& s, const py::object& object, const py::object& path) {
            require_not_rendering(s, "load_brightness");
            render::SceneObject& o = s.objects[object_index(s, object)];
            InterpolativeMaterial& im = interpolative_of(s, object);
            const std::string p = fspath(path);
            load_edits(im, p, o.own_mesh(), o.mesh);  // with the GIL: no render may start meanwhile
          },
          py::arg("object"), py::arg("path"),
          "load_brightness(object, path)\n\n"
          "Replaces the edits by a .cbrt file (version 2, or version 1 as old files were painted),\n"
          "as the material's `brightness` key; the scene is unchanged on error.")
      .def(
          "save_brightness",
          [](Scene& s, const py::object& object, const py::object& path) {
            const InterpolativeMaterial& im = interpolative_of(s, object);
            const std::string p = fspath(path);
            py::gil_scoped_release release;
            save_edits(p, im);
          },
          py::arg("object"), py::arg("path"),
          "save_brightness(object, path)\n\n"
          "Writes the edits as a version 2 .cbrt, atomically (chiaro.InputError without edits).")
      .def("__repr__", [](const Scene& s) {
        return "Scene('" + s.path + "', " + std::to_string(s.objects.size()) + " objects, " + std::to_string(s.cameras.size()) +
               " cameras)";
      });
}

/// The number of [[name]] tables of a scene file's root.
std::size_t array_tables(const toml::table& root, const char* name) {
  const toml::array* a = root[name].as_array();
  return a ? a->size() : 0;
}

/// A Scene's pickled state, by its file form (docs/python.md, "Pickling"): the scene file's
/// text as the library writes it, the file's absolute path (its relative paths resolve
/// against that folder in any process), and what a host changes after loading it: the sun,
/// the render settings, the ambient fill and the brightness edits. The built-in scene is
/// "built-in" with no text; a scene built from arrays has no file form.
py::tuple scene_state(const Scene& s) {
  std::string path, text;
  std::size_t objects = 0, cameras = 0;
  if (s.path == "built-in") {
    path = s.path;
    const Scene builtin = render::builtin_scene();
    objects = builtin.objects.size();
    cameras = builtin.cameras.size();
  } else if (s.path == "array") {
    throw py::type_error("cannot pickle a chiaro.Scene built from arrays (Scene()): it has no file form; "
                         "pickle the arrays it was built from, or load it from a scene file");
  } else {
    path = std::filesystem::absolute(s.path).lexically_normal().string();
    const toml::table root = parse_config_file(s.path);
    text = render::scene_file_text(root, "chiaro: a pickled scene");
    objects = array_tables(root, "object");
    cameras = array_tables(root, "camera");
  }
  if (s.objects.size() != objects || s.cameras.size() != cameras) {
    throw py::type_error("cannot pickle the chiaro.Scene of '" + s.path + "': objects or cameras were added to it (" +
                         std::to_string(s.objects.size()) + " objects, " + std::to_string(s.cameras.size()) +
                         " cameras; its file form has " + std::to_string(objects) + " and " + std::to_string(cameras) +
                         ")");
  }
  py::dict sun = sun_dict(s);
  if (!s.sun.mask.empty()) sun["mask"] = std::filesystem::absolute(s.sun.mask).lexically_normal().string();
  py::dict render;
  render["width"] = s.render.width;
  render["height"] = s.render.height;
  render["spp"] = s.render.spp;
  render["seed"] = s.render.seed;
  if (!s.render.camera.empty()) render["camera"] = s.render.camera;
  render["background"] = py::make_tuple(s.render.background.x, s.render.background.y, s.render.background.z);
  const auto v3 = [](Vec3 v) { return py::make_tuple(v.x, v.y, v.z); };
  py::list edits;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const auto& im = s.objects[i].material.interpolative;
    if (im && im->has_edits) edits.append(py::make_tuple(i, float_vector(im->samples.values())));
  }
  return py::make_tuple(1, path, text, sun, render, py::make_tuple(v3(s.ambient.sky), v3(s.ambient.ground)), edits);
}

/// The Scene of scene_state: the text written to a temporary folder with its relative paths
/// rebased onto it (render::rebase_scene_files), loaded, then the host's changes put back.
std::shared_ptr<Scene> scene_from_state(const py::tuple& state) {
  if (state.size() != 7 || state[0].cast<int>() != 1) throw Error("Scene: not a pickled chiaro.Scene");
  const std::string path = state[1].cast<std::string>(), text = state[2].cast<std::string>();
  std::shared_ptr<Scene> s;
  if (path == "built-in") {
    s = std::make_shared<Scene>(render::builtin_scene());
  } else {
    namespace fs = std::filesystem;
    toml::table root;
    try {
      root = toml::parse(text, path);
    } catch (const toml::parse_error& e) {
      throw Error("Scene: a pickled scene of '" + path + "' is not valid TOML: " + std::string(e.description()));
    }
    static std::atomic<unsigned> counter{0};
    const fs::path dir = fs::temp_directory_path() / ("chiaro-scene-" + std::to_string(::getpid()) + "-" +
                                                      std::to_string(counter++));
    fs::create_directories(dir);
    struct Remove {
      fs::path dir;
      ~Remove() {
        std::error_code ec;
        fs::remove_all(dir, ec);
      }
    } remove{dir};
    render::rebase_scene_files(root, fs::path(path).parent_path().string(), dir.string());
    const std::string file = (dir / fs::path(path).filename()).string();
    render::write_scene_file(file, root, "chiaro: an unpickled scene");
    {
      py::gil_scoped_release release;
      s = std::make_shared<Scene>(render::load_scene(file));
    }
    s->path = path;
    for (render::SceneFileRef& f : s->files) f.path = fs::path(f.path).lexically_normal().string();
  }
  set_sun(*s, py::reinterpret_borrow<py::kwargs>(state[3]));
  set_render(*s, py::reinterpret_borrow<py::kwargs>(state[4]));
  const py::tuple ambient = state[5].cast<py::tuple>();
  s->ambient.sky = vec3_of(ambient[0], "Scene: ambient");
  s->ambient.ground = vec3_of(ambient[1], "Scene: ambient");
  for (const py::handle e : state[6].cast<py::list>()) {
    const py::tuple edit = e.cast<py::tuple>();
    InterpolativeMaterial& im = interpolative_of(*s, edit[0]);
    const std::vector<float> values = edit[1].cast<std::vector<float>>();
    if (values.size() != im.samples.sample_count()) throw Error("Scene: a pickled scene's brightness does not fit its object");
    std::copy(values.begin(), values.end(), im.samples.values().begin());
    im.has_edits = true;
  }
  return s;
}

void init_scene(py::module_& m) {
  SceneClass scene(m, "Scene",
                   "A scene: objects, the sun with its light mask plane, ambient fill, cameras and\n"
                   "render settings. Scene.load(path) reads the TOML scene as `chiaro render --scene`.");
  def_scene_building(scene);
  def_scene_contents(scene);
  scene.def(py::pickle(&scene_state, &scene_from_state));
}

void init_light_mask(py::module_& m) {
  py::class_<LightMask, std::shared_ptr<LightMask>>(m, "LightMask",
                                                     "A light mask on a scene's mask plane (framed by the scene's sun).")
      .def_static(
          "load",
          [](const py::object& path, const Scene& scene) {
            const std::string p = fspath(path);
            py::gil_scoped_release release;
            return std::make_shared<LightMask>(render::load_light_mask(p, scene.sun));
          },
          py::arg("path"), py::arg("scene"),
          "LightMask.load(path, scene) -> LightMask\n\nReads a mask image for the scene's sun (its aspect checked against\n"
          "sun.plane_height); the LightMask keeps no reference to the scene.")
      .def(py::init([](const py::object& image, const Scene& scene) { return light_mask_of_array(image, scene, "LightMask image"); }),
           py::arg("image"), py::arg("scene"),
           "LightMask(image, scene)\n\nA mask from an array (H, W) grey or (H, W, 3/4) RGB(A), transmissions in [0, 1] (a\n"
           "soft mask from chiaro.soften, a Breeze frame), framed by the scene's sun as a file would be.\n"
           "The values are copied.")
      .def_property_readonly("width", &LightMask::width, "Mask width, pixels.")
      .def_property_readonly("height", &LightMask::height, "Mask height, pixels.");
}

void init_renderer(py::module_& m) {
  py::class_<PyRenderer>(m, "Renderer",
                         "Renderer(scene, context=None, *, threads=None)\n\n"
                         "The Embree ray tracer of a scene (chiaro render / lightview). Builds the BVH once; keeps\n"
                         "the scene and the context alive. context: a chiaro.Context (default: the module-wide\n"
                         "one); threads: a private context of that many threads. The result depends on neither.\n\n"
                         "Results are dicts of (H, W) float32 arrays keyed by the AOV channel names of the EXR\n"
                         "(beauty.R, beauty.G, beauty.B, beauty.A, sun.R, ..., N.X, N.Y, N.Z, Z, s.Y, s.A); the\n"
                         "arrays are views of one buffer (no copy). The same scene, camera, size, spp and seed give\n"
                         "the same values as the float EXR of `chiaro render`.\n\n"
                         "Cancellation: the GIL is released while rendering. Ctrl-C stops a render within one row\n"
                         "and raises KeyboardInterrupt; cancel() (any thread) stops it and the call returns the\n"
                         "image with rows [0, rows_done) rendered, the others 0, and complete False. Either way\n"
                         "`partial` holds the incomplete result.\n"
                         "Thread safety: one call at a time per Renderer (a second thread gets chiaro.InputError).")
      .def(py::init([](std::shared_ptr<Scene> scene, const py::object& context, const py::object& threads) {
             if (!scene) throw Error("Renderer: scene is None");
             return std::make_unique<PyRenderer>(std::move(scene), context, threads);
           }),
           py::arg("scene"), py::arg("context") = py::none(), py::kw_only(), py::arg("threads") = py::none())
      .def("render", &PyRenderer::render_camera, py::arg("camera") = py::none(), py::kw_only(), py::arg("width") = py::none(),
           py::arg("height") = py::none(), py::arg("spp") = py::none(), py::arg("seed") = py::none(),
           py::arg("mask") = py::none(), py::arg("view") = "edited", py::arg("aovs") = py::none(),
           py::arg("pattern") = py::none(),
           "render(camera=None, *, width=None, height=None, spp=None, seed=None, mask=None, view='edited',\n"
           "       aovs=None, pattern=None) -> dict\n\n"
           "Renders a camera (None: the scene's default) as `chiaro render`: unset values are the\n"
           "scene's [render] settings. mask: None = the scene's sun.mask, False = none (--no-mask),\n"
           "a path, an array (H, W[, C]) framed by the sun, or a chiaro.LightMask. view: how interpolative objects show ('edited', 'default'\n"
           "brightness, 'lambert'). aovs: the groups to compute (None: all; or some of 'beauty', 'sun',\n"
           "'sun_unmasked', 'ambient', 'mask', 'albedo', 'normal', 'depth', 'brightness', 'gobo_uv'): the others are\n"
           "neither allocated nor computed. pattern: a chiaro.Pattern or a PATTERN.json path, lit as\n"
           "`chiaro render --pattern`: its mask at its optimisation size (or mask, a path or an array made\n"
           "from it) on the plane it records (a shot fit's \"view\" wins over the scene's plane, with a\n"
           "UserWarning naming both; another sun direction raises), else on the scene's plane; the\n"
           "scene's sun.mask is not used. Returns {channel name: (H, W) float32}.")
      .def("light_view", &PyRenderer::render_light_view, py::kw_only(), py::arg("width") = py::none(),
           py::arg("height") = py::none(), py::arg("spp") = py::none(), py::arg("seed") = py::none(),
           py::arg("mask") = false, py::arg("view") = "edited", py::arg("aovs") = py::none(),
           "light_view(*, width=None, height=None, spp=1, seed=None, mask=False, view='edited', aovs=None) -> dict\n\n"
           "The orthographic view from the sun framed exactly as the mask plane, as `chiaro lightview`\n"
           "frames it: mask False = not lit through a mask (the plane's aspect from sun.plane_height,\n"
           "else the scene's sun.mask image, else width x height), a path, an array or a LightMask (its frame).\n"
           "The size defaults to the mask's, else 1024 wide; a size that does not frame the plane raises\n"
           "chiaro.InputError. Returns {channel: array}.")
      .def("default_brightness", &PyRenderer::default_brightness, py::arg("object"), py::arg("mask") = py::none(),
           "default_brightness(object, mask=None) -> numpy.ndarray (N,) float32\n\n"
           "The default brightness f_s of an interpolative object's samples (by index or name) under\n"
           "the scene's sun and lights and `mask` (None: the scene's sun.mask, False: none, a path or\n"
           "a LightMask); computed when its inputs changed, else the Renderer's cached values (a copy).")
      .def("dab", &PyRenderer::dab, py::arg("object"), py::arg("position"), py::arg("mode") = "increase", py::kw_only(),
           py::arg("radius") = 0.1f, py::arg("amount") = 0.2f, py::arg("alpha") = 1.0f, py::arg("falloff") = "smooth",
           py::arg("mask") = py::none(),
           "dab(object, position, mode='increase', *, radius=0.1, amount=0.2, alpha=1.0, falloff='smooth', mask=None)\n"
           "-> int\n\n"
           "One brush dab on an interpolative object's edited brightness (object: index, name, or None\n"
           "for the scene's only interpolative object) at a world-space point `position` (x, y, z), as\n"
           "one position of a `chiaro paint` stroke. Each sample at world distance d < radius moves\n"
           "towards a target by alpha * w(d), w(d) = (1 - d^2/radius^2)^2 for falloff 'smooth', 1 - d/radius\n"
           "for 'linear', 1 for 'constant' (chiaro.brush_falloff):\n"
           "target = min(s + amount, 1) for 'increase', max(s - amount, 0) for 'decrease', the default\n"
           "brightness f_s for 'restore'. Samples at d >= radius keep their bits. Edits start at f_s\n"
           "(under the scene's sun, lights and `mask`: None = sun.mask, False = none, a path or a\n"
           "LightMask) when the object has none. radius > 0 (world units), amount and alpha in [0, 1]\n"
           "(chiaro.InputError otherwise; nothing changes then). Returns the number of samples changed.\n"
           "Not while a Renderer renders this scene. Save with Scene.save_brightness.")
      .def("pick", &PyRenderer::pick, py::arg("x"), py::arg("y"), py::arg("camera") = py::none(), py::kw_only(),
           py::arg("width") = py::none(), py::arg("height") = py::none(),
           "pick(x, y, camera=None, *, width=None, height=None) -> dict | None\n\n"
           "The surface seen through image position (x, y) (pixels, origin at the top-left corner,\n"
           "continuous: pixel centres at +0.5) of a width x height image (default: the scene's render\n"
           "size) of a camera (None: the scene's default), as a stroke's positions are cast:\n"
           "dict(object=index, name, triangle, uv=(u, v) barycentrics, position=(x, y, z) world), or\n"
           "None where nothing is hit. dab(pick(...)['position']) is one dab of a stroke.")
      .def("paint", &PyRenderer::paint, py::arg("strokes"), py::arg("object") = py::none(), py::kw_only(),
           py::arg("mask") = py::none(),
           "paint(strokes, object=None, *, mask=None) -> dict\n\n"
           "Applies strokes as `chiaro paint` does (the same samples, so Scene.save_brightness writes\n"
           "the bytes the CLI writes): strokes is a stroke file (path) or a list of stroke dicts as\n"
           "in the file's \"strokes\" array: camera (required), size=(w, h) (default: render size),\n"
           "mode ('increase', 'decrease', 'restore'; default 'increase'), radius (world units,\n"
           "default 0.1), amount (0.2), alpha (1.0), falloff ('smooth', 'linear', 'constant'; default\n"
           "'smooth'), path=[(x, y), ...] pixel positions (required);\n"
           "validated as the file (chiaro.InputError naming the JSON path). Each position is picked\n"
           "through the camera and dabbed where it hits the object (object: index, name or None for\n"
           "the only interpolative one). Edits start at f_s (mask as in dab). Returns\n"
           "dict(dabs, missed, samples_changed).")
      .def("cancel", &PyRenderer::cancel, "Stops a render in progress within one row (any thread).")
      .def_property_readonly("complete", &PyRenderer::complete, "Whether the last render finished every row.")
      .def_property_readonly("rows_done", &PyRenderer::rows_done, "Rows [0, rows_done) of the last render are rendered.")
      .def_property_readonly("partial", &PyRenderer::partial,
                             "The last render's result when it was stopped (Ctrl-C or cancel()); else None.")
      .def_property_readonly("scene", &PyRenderer::scene, "The scene (kept alive by the Renderer).")
      .def_property_readonly("context", &PyRenderer::context, "The context it runs on.")
      .def_property_readonly("threads", [](PyRenderer& r) { return r.get().threads(); }, "Threads of its context.");
}

/// The module's functions of meshes, brushes, stroke files and AOV channels.
void init_render_functions(py::module_& m) {
  m.def(
      "primitive_mesh",
      [](const std::string& name) {
        const TriangleMesh mesh = render::primitive_mesh(name);
        py::dict d;
        d["vertices"] = rows_array(mesh.vertices);
        d["triangles"] = rows_array(mesh.triangles);
        d["normals"] = rows_array(mesh.normals);
        d["uvs"] = rows_array(mesh.uvs);
        return d;
      },
      py::arg("name"),
      "primitive_mesh(name) -> dict\n\nThe procedural mesh of a scene's `primitive = name` ('plane', 'box', 'sphere',\n"
      "'statue'): dict(vertices (N, 3), triangles (M, 3) uint32, normals (N, 3), uvs (N, 2) or (0, 2)).");
  m.def(
      "brush_falloff",
      [](float d, float radius, const std::string& falloff) {
        return brush_falloff(d, radius, parse_brush_falloff(falloff, "brush_falloff: falloff"));
      },
      py::arg("d"), py::arg("radius"), py::arg("falloff") = "smooth",
      "brush_falloff(d, radius, falloff='smooth') -> float\n\nThe dab falloff w(d) for d < radius, 0 beyond:\n"
      "(1 - d^2/radius^2)^2 ('smooth'), 1 - d/radius ('linear'), 1 ('constant').");
  m.def(
      "load_strokes",
      [](const py::object& path) {
        py::list out;
        for (const render::Stroke& s : render::load_strokes(fspath(path))) out.append(stroke_dict(s));
        return out;
      },
      py::arg("path"),
      "load_strokes(path) -> list[dict]\n\nReads a stroke file (`chiaro paint --strokes`), validated; one dict per stroke with\n"
      "camera, size (when the file gives one), mode, radius, amount, alpha and path.");
  m.def(
      "save_strokes",
      [](const py::object& path, const py::object& strokes) {
        const std::string p = fspath(path);
        const std::vector<render::Stroke> list = render::parse_strokes(strokes_json(strokes, "save_strokes"), "save_strokes");
        render::save_strokes(p, list);
      },
      py::arg("path"), py::arg("strokes"),
      "save_strokes(path, strokes)\n\nWrites stroke dicts (as Renderer.paint takes them, validated the same way) as a stroke\n"
      "file for `chiaro paint --strokes`, atomically.");
  py::class_<PyShotGuide>(m, "ShotGuide",
                          "The pull-back of a painting over a camera's view (chiaro.shot_guide, `chiaro shot`).")
      .def_readonly("guide", &PyShotGuide::guide, "The mask-space guide Ḡ, (H, W) float32 in [0, 1].")
      .def_readonly("weight", &PyShotGuide::weight, "The weight n: camera pixels per texel, (H, W) float32.")
      .def_readonly("view", &PyShotGuide::view,
                    "The mask plane's frame as a VIEW.json dict (centre, right, up, width, height, pixels, ...).")
      .def_readonly("samples", &PyShotGuide::samples, "The sunlit camera samples counted.")
      .def_readonly("unseen", &PyShotGuide::unseen, "Texels no sample reads (filled with unseen_value, unseen_weight).")
      .def_readonly("scene_plane", &PyShotGuide::scene_plane,
                    "True: the scene's mask plane; False: framed on what the camera sees.")
      .def("__repr__", [](const PyShotGuide& g) {
        return "<chiaro.ShotGuide " + std::to_string(g.width) + "x" + std::to_string(g.height) + ", " +
               std::to_string(g.samples) + " samples>";
      });
  m.def("shot_guide", &shot_guide_py, py::arg("scene"), py::arg("camera"), py::arg("painting"), py::arg("size"),
        py::kw_only(), py::arg("spp") = py::none(), py::arg("unseen_value") = py::none(), py::arg("unseen_weight") = 0.02,
        py::arg("context") = py::none(), py::arg("threads") = py::none(),
        "shot_guide(scene, camera, painting, size, *, spp=None, unseen_value=None, unseen_weight=0.02, context=None,\n"
        "           threads=None) -> ShotGuide\n\n"
        "The pull-back of `painting` (a path or an array; its value V, no sRGB decoding, any size of the camera\n"
        "image's aspect) through camera `camera` (a name, None = the default) of `scene` onto a mask of\n"
        "size = (width, height), as `chiaro shot` (docs/shot.md): .guide, .weight ((H, W) float32) and .view.");
  m.def("aov_channel_names", []() { return render::aov_channel_names(); },
        "aov_channel_names() -> list[str]\n\nThe AOV channels of a render, in order (the keys of Renderer.render's dict).");
  m.def("exr_channel_names", &render::exr_channel_names,
        "exr_channel_names() -> list[str]\n\nThe channels of `chiaro render -o x.exr`: R, G, B, A, then the AOVs.");
}

}  // namespace

void init_render(py::module_& m) {
  init_scene(m);
  init_light_mask(m);
  init_renderer(m);
  init_render_functions(m);
}

}  // namespace chiaro::py_binding
