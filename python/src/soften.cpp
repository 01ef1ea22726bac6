// chiaro Python module — the soft mask (chiaro/soften) and the breeze (chiaro/motion).
#include <cmath>
#include <memory>

#include <toml++/toml.h>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/motion/animation.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/params.h"
#include "chiaro/soften/soften.h"
#include "common.h"

namespace chiaro::py_binding {

namespace {

/// [soften] from an optional TOML file, then keyword arguments (soften_setup); [motion] too
/// when `motion` is given; the pattern's recorded plane (a shot fit's) gives plane_width.
SoftenParams read_config(const Pattern& pattern, const py::object& config, const py::dict& kwargs,
                         const std::string& source, MotionParams* motion = nullptr) {
  const ProjectConfig file =
      open_project_config(config.is_none() ? "" : path_arg(config, source + ": config"));
  SoftenSetupInputs setup = file.soften_inputs();
  setup.recorded_view = &pattern.view;  // a shot fit's plane sizes the blur (as the CLI's)
  setup.recorded_file = source + ": pattern";
  toml::table given;
  if (!kwargs.empty()) {
    given = kwargs_to_toml(kwargs, "soften", source);
    setup.overrides = &given;
    setup.overrides_source = source;
  }
  SoftenParams params = soften_setup(setup);
  if (motion && file.given()) read_motion_params(*file.table(), file.file, *motion);
  return params;
}

std::pair<int, int> size_of(const Pattern& p, const py::object& width, const py::object& height, const char* what) {
  const int w = width.is_none() ? p.params.width
                                 : int(int_arg(width, std::string(what) + ": width", 1, PatternParams::kMaxSize));
  const int h = height.is_none() ? (width.is_none() ? p.params.height
                                                     : std::max(1, int(std::lround(double(w) * p.params.height / p.params.width))))
                                 : int(int_arg(height, std::string(what) + ": height", 1, PatternParams::kMaxSize));
  if (w < 1 || h < 1 || w > PatternParams::kMaxSize || h > PatternParams::kMaxSize) {
    throw Error(std::string(what) + ": size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range [1, " +
                std::to_string(PatternParams::kMaxSize) + "]");
  }
  return {w, h};
}

Pattern pattern_of(const py::object& o) {
  if (py::isinstance<Pattern>(o)) return o.cast<Pattern>();
  if (py::hasattr(o, "pattern") && !PyUnicode_Check(o.ptr())) return o.attr("pattern")().cast<Pattern>();
  if (!is_path(o)) {
    throw py::type_error("pattern: expected a chiaro.Pattern, a PatternOptimizer or a PATTERN.json path; got " +
                         std::string(py::str(py::type::of(o).attr("__name__"))));
  }
  const std::string path = path_arg(o, "pattern");
  py::gil_scoped_release release;
  return load_pattern(path);
}

py::list arrays(std::vector<Image>& images) {
  py::list l;
  for (Image& i : images) l.append(image_to_array(std::move(i)));
  return l;
}

/// chiaro.Breeze: a pattern moving in the breeze, softened frame by frame — a
/// PatternAnimation (motion/animation.h), the one `chiaro animate` and the studio render.
class Breeze {
 public:
  Breeze(const py::object& pattern, const py::object& config, const py::object& width, const py::object& height,
         const py::object& context, const py::object& threads, const py::dict& soften, const py::dict& motion) {
    const Pattern p = pattern_of(pattern);
    MotionParams motion_params;
    const SoftenParams soften_params = read_config(p, config, soften, "Breeze", &motion_params);
    if (!motion.empty()) read_motion_params(kwargs_to_toml(motion, "motion", "Breeze"), "Breeze", motion_params);
    const auto [w, h] = size_of(p, width, height, "Breeze");
    context_ = context_for(context, threads);
    py::gil_scoped_release release;
    animation_ = std::make_unique<PatternAnimation>(p, motion_params, soften_params, w, h, *context_);
  }

  /// Frame `n` checked against the shot: [0, shot_length].
  int frame_number(const py::object& n, const char* what) const {
    return int(int_arg(n, std::string(what) + ": n", 0, animation_->last_frame()));
  }

  py::array frame(const py::object& n, const py::object& progress) {
    const int f = frame_number(n, "Breeze.frame");
    Image mask;
    SignalJob sj(progress, "Breeze.frame: progress");
    try {
      py::gil_scoped_release release;
      mask = std::move(animation_->frame(f, true, sj.job()).mask);
    } catch (const Error&) {
      sj.rethrow();  // Ctrl-C: KeyboardInterrupt rather than the library's Interrupted
      throw;
    }
    sj.rethrow();
    return image_to_array(std::move(mask));
  }

  AnimationFrame motion_only(int f) {
    AnimationFrame out;
    SignalJob sj;
    try {
      py::gil_scoped_release release;
      out = animation_->frame(f, false, sj.job());
    } catch (const Error&) {
      sj.rethrow();
      throw;
    }
    sj.rethrow();
    return out;
  }

  std::vector<ShapeInstance> instances(const py::object& n) { return motion_only(frame_number(n, "Breeze.instances")).instances; }

  py::dict excitations(const py::object& n) {
    const std::vector<float> values = motion_only(frame_number(n, "Breeze.excitations")).excitations;
    py::dict d;
    const auto names = animation_->signal_names();
    for (std::size_t i = 0; i < names.size(); ++i) d[py::str(names[i])] = values[i];
    return d;
  }

  int shot_length() const { return animation_->last_frame(); }
  double fps() const { return animation_->motion().fps; }
  int current() const { return animation_->current_frame(); }
  std::vector<int> groups() const { return animation_->groups(); }
  std::pair<int, int> shape() const { return {animation_->height(), animation_->width()}; }
  int width() const { return animation_->width(); }
  int height() const { return animation_->height(); }

 private:
  std::shared_ptr<ExecutionContext> context_;  // before animation_: outlives it
  std::unique_ptr<PatternAnimation> animation_;
};

}  // namespace

void init_soften(py::module_& m) {
  m.def(
      "soften",
      [](const py::object& pattern, const py::object& width, const py::object& height, const py::object& config,
         const py::object& context, const py::object& threads, bool keep_layers, bool reassign,
         const py::object& progress, const py::kwargs& kwargs) -> py::object {
        Pattern p = pattern_of(pattern);
        const SoftenParams params = read_config(p, config, kwargs, "soften");
        const auto [w, h] = size_of(p, width, height, "soften");
        std::vector<ShapeInstance> instances = p.instances;
        if (reassign) {
          for (ShapeInstance& s : instances) s.layer = s.colour = -1;
        }
        const std::shared_ptr<ExecutionContext> ctx = context_for(context, threads);
        SoftMask soft;
        SignalJob sj(progress, "soften: progress");
        try {
          py::gil_scoped_release release;
          assign_layers_and_colours(instances, params, p.params.seed);
          Softener softener(params, w, h, *ctx, sj.job());  // polled (it reports no progress)
          soft = softener.render(p.shapes, instances, p.params.shape_size, keep_layers, sj.job());
        } catch (const Error&) {
          sj.rethrow();  // Ctrl-C: KeyboardInterrupt rather than the library's Interrupted
          throw;
        }
        sj.rethrow();
        if (!keep_layers) return image_to_array(std::move(soft.mask));
        py::dict d;
        d["mask"] = image_to_array(std::move(soft.mask));
        d["sharp"] = arrays(soft.sharp);
        d["soft"] = arrays(soft.soft);
        d["instances"] = instances;
        return d;
      },
      py::arg("pattern"), py::kw_only(), py::arg("width") = py::none(), py::arg("height") = py::none(),
      py::arg("config") = py::none(), py::arg("context") = py::none(), py::arg("threads") = py::none(),
      py::arg("keep_layers") = false, py::arg("reassign") = false, py::arg("progress") = py::none(),
      "soften(pattern, *, width=None, height=None, config=None, context=None, threads=None,\n"
      "       keep_layers=False, reassign=False, progress=None, **params) -> numpy.ndarray | dict\n\n"
      "The soft sun-shadow mask of a pattern (a chiaro.Pattern, a PatternOptimizer or a\n"
      "PATTERN.json path), as `chiaro soften`: (H, W) float32 in grey mode, (H, W, 3) with a\n"
      "palette. params: the [soften] keys (plane_width, sun_diameter, edge, assign, filter,\n"
      "tile, palette=['#rrggbb', ...], background, layer=[{'distance': 6, 'share': 0.5}, ...]),\n"
      "after those of config. keep_layers=True returns dict(mask, sharp=[...], soft=[...],\n"
      "instances) with each layer's images. Size default: the pattern's; a width alone keeps\n"
      "the aspect ratio. The GIL is released while it renders. progress(fraction, message) is\n"
      "called with the GIL after each layer (returning True stops: chiaro.Interrupted); Ctrl-C\n"
      "stops it within one pass of a blur's transforms (KeyboardInterrupt).");

  py::class_<Breeze>(m, "Breeze",
                     "Breeze(pattern, *, config=None, width=None, height=None, context=None, threads=None, soften={},\n"
                     "       **motion)\n\n"
                     "A pattern moving in a breeze, as `chiaro animate`: frame(n) is the soft mask of frame n\n"
                     "(the same values as the CLI's frame n). motion: the [motion] keys as keyword arguments;\n"
                     "soften: a dict of [soften] keys; config: a TOML file read first. The motion runs forward:\n"
                     "asking for an earlier frame replays it from rest (frames in order are cheapest).\n"
                     "One call at a time per object.")
      .def(py::init([](const py::object& pattern, const py::object& config, const py::object& width, const py::object& height,
                       const py::object& context, const py::object& threads, const py::dict& soften, const py::kwargs& motion) {
             return std::make_unique<Breeze>(pattern, config, width, height, context, threads, soften, motion);
           }),
           py::arg("pattern"), py::kw_only(), py::arg("config") = py::none(), py::arg("width") = py::none(),
           py::arg("height") = py::none(), py::arg("context") = py::none(), py::arg("threads") = py::none(),
           py::arg("soften") = py::dict())
      .def("frame", &Breeze::frame, py::arg("n"), py::kw_only(), py::arg("progress") = py::none(),
           "frame(n, *, progress=None) -> numpy.ndarray (H, W) or (H, W, 3)\n\n"
           "The soft mask of frame n, 0 (at rest) to shot_length (chiaro.InputError beyond; the GIL\n"
           "is released while it runs). progress(fraction, message) is called with the GIL as the\n"
           "breeze advances and as the mask renders (returning True stops: chiaro.Interrupted);\n"
           "Ctrl-C stops it within a few frames of the breeze or one pass of a blur (KeyboardInterrupt).")
      .def("instances", &Breeze::instances, py::arg("n"), "instances(n) -> list[Instance]\n\nThe instances at frame n.")
      .def("excitations", &Breeze::excitations, py::arg("n"),
           "excitations(n) -> dict[str, float]\n\nEvery excitation signal's raw value at frame n (the CLI's --excitations columns).")
      .def_property_readonly("shot_length", &Breeze::shot_length, "Frames in the shot ([motion] length, or frames).")
      .def_property_readonly("fps", &Breeze::fps, "Frames per second.")
      .def_property_readonly("current_frame", &Breeze::current, "The frame the motion is at.")
      .def_property_readonly("groups", &Breeze::groups, "Each instance's group.")
      .def_property_readonly("shape", &Breeze::shape, "(height, width) of the frames: frame(n).shape[:2], numpy's order.")
      .def_property_readonly("width", &Breeze::width, "Frame width, pixels.")
      .def_property_readonly("height", &Breeze::height, "Frame height, pixels.");
}

}  // namespace chiaro::py_binding
