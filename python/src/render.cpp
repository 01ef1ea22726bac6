// chiaro Python module — scenes, light masks and the renderer (chiaro/render).
#include <atomic>
#include <cmath>
#include <memory>

#include "chiaro/core/error.h"
#include "chiaro/material/interpolative_material.h"
#include "chiaro/render/light_mask.h"
#include "chiaro/render/renderer.h"
#include "chiaro/render/scene.h"
#include "common.h"

namespace chiaro::py_binding {

namespace {

using render::LightMask;
using render::Scene;

std::string fspath(const py::handle& o) { return py::str(py::module_::import("os").attr("fspath")(o)); }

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
  const long long i = object.cast<long long>();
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

/// The Python object behind chiaro.Renderer: holds the scene, the context and the masks
/// it renders with (shared_ptrs), so each outlives the C++ Renderer that borrows it.
class PyRenderer {
 public:
  PyRenderer(std::shared_ptr<Scene> scene, const py::object& context, const py::object& threads)
      : scene_(std::move(scene)), context_(context_for(context, threads)) {
    py::gil_scoped_release release;
    renderer_ = std::make_unique<render::Renderer>(*scene_, *context_);
  }

  /// The mask a call renders with: None = the scene's sun.mask (none when it has none),
  /// False = no mask, a path or a chiaro.LightMask.
  std::shared_ptr<const LightMask> mask_of(const py::object& mask, bool scene_default) {
    if (mask.is_none()) {
      if (!scene_default || scene_->sun.mask.empty()) return nullptr;
      if (!scene_mask_) {
        const std::string path = scene_->sun.mask;
        py::gil_scoped_release release;
        scene_mask_ = std::make_shared<LightMask>(render::load_light_mask(path, scene_->sun));
      }
      return scene_mask_;
    }
    if (PyBool_Check(mask.ptr())) {
      if (mask.cast<bool>()) throw Error("Renderer: mask=True is not a mask (None: the scene's, False: none, a path or a LightMask)");
      return nullptr;
    }
    if (py::isinstance<LightMask>(mask)) return mask.cast<std::shared_ptr<LightMask>>();
    if (PyUnicode_Check(mask.ptr()) || py::hasattr(mask, "__fspath__")) {
      const std::string path = fspath(mask);
      py::gil_scoped_release release;
      return std::make_shared<LightMask>(render::load_light_mask(path, scene_->sun));
    }
    throw Error("Renderer: mask must be None, False, a path or a chiaro.LightMask; got " +
                std::string(py::str(py::type::of(mask).attr("__name__"))));
  }

  static render::BrightnessView view_of(const std::string& v) {
    if (v == "edited") return render::BrightnessView::Edited;
    if (v == "default") return render::BrightnessView::Default;
    if (v == "lambert") return render::BrightnessView::Lambert;
    throw Error("Renderer: view = \"" + v + "\" is not one of: edited, default, lambert");
  }

  render::RenderOptions options(const py::object& width, const py::object& height, const py::object& spp,
                                const py::object& seed, const std::string& view) const {
    render::RenderOptions ro;
    ro.width = width.is_none() ? scene_->render.width : width.cast<int>();
    ro.height = height.is_none() ? scene_->render.height : height.cast<int>();
    ro.spp = spp.is_none() ? scene_->render.spp : spp.cast<int>();
    ro.seed = seed.is_none() ? scene_->render.seed : seed.cast<std::uint64_t>();
    ro.brightness = view_of(view);
    if (ro.width < 1 || ro.height < 1 || ro.width > 32768 || ro.height > 32768) {
      throw Error("Renderer: size " + std::to_string(ro.width) + "x" + std::to_string(ro.height) +
                  " is out of range [1, 32768]");
    }
    if (ro.spp < 1) throw Error("Renderer: spp must be at least 1; got " + std::to_string(ro.spp));
    return ro;
  }

  py::dict render_camera(const py::object& camera, const py::object& width, const py::object& height,
                         const py::object& spp, const py::object& seed, const py::object& mask, const std::string& view) {
    Busy busy(*this);
    const render::RenderOptions ro = options(width, height, spp, seed, view);
    const std::string name = camera.is_none() ? std::string() : camera.cast<std::string>();
    const render::Camera& cam = scene_->camera(name);
    const std::shared_ptr<const LightMask> m = mask_of(mask, true);
    return run(render::camera_view(cam, ro.width, ro.height), ro, m);
  }

  py::dict render_light_view(const py::object& width, const py::object& height, const py::object& spp,
                             const py::object& seed, const py::object& mask, const std::string& view) {
    Busy busy(*this);
    const std::shared_ptr<const LightMask> m = mask_of(mask, false);
    // The frame: the mask's, else the sun's plane for the image's aspect (as `chiaro lightview`).
    py::object w = width, h = height;
    if (m && w.is_none()) w = py::int_(m->width());
    if (m && h.is_none()) h = py::int_(std::max(1, int(std::lround(w.cast<double>() * m->height() / m->width()))));
    if (w.is_none()) w = py::int_(1024);
    double aspect = 0;
    if (!m && scene_->sun.plane_height > 0) aspect = render::plane_aspect(scene_->sun, 0, 0, "");
    if (h.is_none()) h = py::int_(std::max(1, int(std::lround(w.cast<double>() * (aspect > 0 ? aspect : 1.0)))));
    const render::RenderOptions ro = options(w, h, spp.is_none() ? py::int_(1) : spp, seed, view);
    const render::MaskFrame frame = m ? m->frame() : render::mask_frame(scene_->sun, aspect > 0 ? aspect : double(ro.height) / ro.width);
    return run(render::light_view(frame, renderer_->light_view_lift(frame)), ro, m);
  }

  py::array default_brightness(const py::object& object, const py::object& mask) {
    Busy busy(*this);
    const std::size_t i = object_index(*scene_, object);
    const std::shared_ptr<const LightMask> m = mask_of(mask, true);
    std::vector<float> values;
    {
      py::gil_scoped_release release;
      values = renderer_->default_brightness(i, m.get());
    }
    return float_vector(values);
  }

  void cancel() { cancel_.store(true); }
  bool complete() const { return complete_; }
  int rows_done() const { return rows_done_; }
  py::object partial() const { return partial_; }
  render::Renderer& get() { return *renderer_; }
  const std::shared_ptr<Scene>& scene() const { return scene_; }
  std::shared_ptr<ExecutionContext> context() const { return context_; }

 private:
  struct Busy {
    PyRenderer& r;
    explicit Busy(PyRenderer& rr) : r(rr) {
      if (r.busy_.exchange(true)) throw Error("Renderer: already rendering in another thread");
    }
    ~Busy() { r.busy_.store(false); }
  };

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
  std::shared_ptr<const LightMask> scene_mask_;
  std::unique_ptr<render::Renderer> renderer_;  // last: destroyed before what it borrows
  py::object partial_ = py::none();
  bool complete_ = false;
  int rows_done_ = 0;
  std::atomic<bool> cancel_{false}, busy_{false};
};

}  // namespace

void init_render(py::module_& m) {
  py::class_<Scene, std::shared_ptr<Scene>>(m, "Scene",
                                             "A scene: objects, the sun with its light mask plane, ambient fill, cameras and\n"
                                             "render settings. Scene.load(path) reads the TOML scene as `chiaro render --scene`.")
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
      .def_static("builtin", []() { return std::make_shared<Scene>(render::builtin_scene()); },
                  "Scene.builtin() -> Scene\n\nThe built-in demo scene (camera 'main', no mask).")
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
            return d;
          },
          "The [render] table: dict(width, height, spp, seed, camera).")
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
          "set_brightness",
          [](Scene& s, const py::object& object, const py::object& values) {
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
            render::SceneObject& o = s.objects[object_index(s, object)];
            InterpolativeMaterial& im = interpolative_of(s, object);
            const std::string p = fspath(path);
            py::gil_scoped_release release;
            load_edits(im, p, o.own_mesh(), o.mesh);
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
      .def_property_readonly("width", &LightMask::width, "Mask width, pixels.")
      .def_property_readonly("height", &LightMask::height, "Mask height, pixels.");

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
           py::arg("mask") = py::none(), py::arg("view") = "edited",
           "render(camera=None, *, width=None, height=None, spp=None, seed=None, mask=None, view='edited') -> dict\n\n"
           "Renders a camera (None: the scene's default) as `chiaro render`: unset values are the\n"
           "scene's [render] settings. mask: None = the scene's sun.mask, False = none (--no-mask),\n"
           "a path or a chiaro.LightMask. view: how interpolative objects show ('edited', 'default'\n"
           "brightness, 'lambert'). Returns {channel name: (H, W) float32}.")
      .def("light_view", &PyRenderer::render_light_view, py::kw_only(), py::arg("width") = py::none(),
           py::arg("height") = py::none(), py::arg("spp") = py::none(), py::arg("seed") = py::none(),
           py::arg("mask") = false, py::arg("view") = "edited",
           "light_view(*, width=None, height=None, spp=1, seed=None, mask=False, view='edited') -> dict\n\n"
           "The orthographic view from the sun framed exactly as the mask plane (`chiaro lightview`):\n"
           "mask False = none (the plane framed by sun.plane_height, else by width x height), a path\n"
           "or a LightMask (its frame; the size defaults to the mask's). Returns {channel: array}.")
      .def("default_brightness", &PyRenderer::default_brightness, py::arg("object"), py::arg("mask") = py::none(),
           "default_brightness(object, mask=None) -> numpy.ndarray (N,) float32\n\n"
           "The default brightness f_s of an interpolative object's samples (by index or name) under\n"
           "the scene's sun and lights and `mask` (None: the scene's sun.mask, False: none, a path or\n"
           "a LightMask); computed when its inputs changed, else the Renderer's cached values (a copy).")
      .def("cancel", &PyRenderer::cancel, "Stops a render in progress within one row (any thread).")
      .def_property_readonly("complete", &PyRenderer::complete, "Whether the last render finished every row.")
      .def_property_readonly("rows_done", &PyRenderer::rows_done, "Rows [0, rows_done) of the last render are rendered.")
      .def_property_readonly("partial", &PyRenderer::partial,
                             "The last render's result when it was stopped (Ctrl-C or cancel()); else None.")
      .def_property_readonly("scene", &PyRenderer::scene, "The scene (kept alive by the Renderer).")
      .def_property_readonly("context", &PyRenderer::context, "The context it runs on.")
      .def_property_readonly("threads", [](PyRenderer& r) { return r.get().threads(); }, "Threads of its context.");

  m.def("aov_channel_names", []() { return render::aov_channel_names(); },
        "aov_channel_names() -> list[str]\n\nThe AOV channels of a render, in order (the keys of Renderer.render's dict).");
  m.def("exr_channel_names", &render::exr_channel_names,
        "exr_channel_names() -> list[str]\n\nThe channels of `chiaro render -o x.exr`: R, G, B, A, then the AOVs.");
}

}  // namespace chiaro::py_binding
