// chiaro Python module — patterns: shapes, instances, PATTERN.json, the optimiser.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

#include <pybind11/operators.h>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/guide.h"
#include "chiaro/core/hash.h"
#include "chiaro/pattern/assembly.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/memory.h"
#include "chiaro/pattern/optimizer.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/params.h"
#include "chiaro/soften/soften.h"
#include "common.h"

namespace chiaro::py_binding {

namespace {

py::object json_to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json python_to_json(const py::handle& o) {
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(o).cast<std::string>());
}

/// PatternParams from an optional TOML file and keyword arguments (which override it),
/// through pattern_setup: names, ranges and messages are the TOML keys'.
struct ParamsSource {
  PatternParams params;
  SoftenParams soften;
  bool has_soften = false;
};

ParamsSource pattern_params_from(const py::object& config, const py::dict& kwargs, const std::string& source) {
  ParamsSource out;
  const ProjectConfig file =
      open_project_config(config.is_none() ? "" : path_arg(config, source + ": config"));
  // The keyword arguments over the file, through the set-up the CLI's flags go through: the
  // same checks and messages as the file's keys (naming `source` and the key).
  const ParamOverrides given = kwargs_to_overrides(kwargs, "pattern", source);
  PatternSetupInputs setup;
  setup.config = file.table();
  setup.config_file = file.file;
  setup.overrides = &given;
  out.params = pattern_setup(setup);
  out.soften = soften_setup(file.soften_inputs());
  out.has_soften = file.given() && file.table()->contains("soften");
  return out;
}

std::vector<ElementalShape> shapes_from(const py::object& shapes, bool orient_auto) {
  std::vector<ElementalShape> out;
  auto one = [&](const py::handle& s) {
    if (py::isinstance<ElementalShape>(s)) {
      out.push_back(s.cast<ElementalShape>());
    } else if (is_path(s)) {
      const std::string source = path_arg(s, "shapes");
      py::gil_scoped_release release;
      out.push_back(shape_from_source(source, orient_auto));
    } else {
      throw Error("shapes: expected a path, \"builtin:leaf\" or a chiaro.Shape; got " +
                  std::string(py::str(py::type::of(s).attr("__name__"))));
    }
  };
  if (PyUnicode_Check(shapes.ptr()) || py::isinstance<ElementalShape>(shapes) || py::hasattr(shapes, "__fspath__")) {
    one(shapes);
  } else {
    for (const py::handle s : shapes) one(s);
  }
  if (out.empty()) throw Error("shapes: at least one shape is needed");
  return out;
}

/// Resolves the guide through the library (pattern/assembly.h resolve_guide), as
/// `chiaro pattern --guide` does: a path or "builtin:ellipse", or an array (recorded as
/// source "array" with its value channel's content hash). Fills params.height when 0.
Image resolve_guide(const py::object& guide, PatternParams& params, GuideInfo& info) {
  ResolvedGuide g;
  if (is_path(guide)) {
    const std::string source = path_arg(guide, "guide");
    py::gil_scoped_release release;
    g = chiaro::resolve_guide(source, params.width, params.height);
  } else {
    const Image image = array_to_image(guide, "guide");
    py::gil_scoped_release release;
    g = chiaro::resolve_guide(image, params.width, params.height, "array");
  }
  params.height = g.image.height;
  info = std::move(g.info);
  return std::move(g.image);
}

/// The Python object behind chiaro.PatternOptimizer.
class Optimizer {
  static constexpr const char* kBusy = "PatternOptimizer: already running in another thread";

 public:
  Optimizer(const py::object& guide, const py::object& shapes, const py::object& config, const py::object& context,
            const py::object& threads, const py::object& max_memory, const py::object& weight, const py::dict& kwargs) {
    ParamsSource src = pattern_params_from(config, kwargs, "PatternOptimizer");
    double max_gb = 0;  // None: the machine's available memory
    if (!max_memory.is_none()) {
      max_gb = py::float_(max_memory).cast<double>();
      if (!(max_gb > 0 && std::isfinite(max_gb))) {
        throw Error("PatternOptimizer: max_memory = " + to_text(max_gb) + " must be a positive number of GB (2^30 bytes)");
      }
    }
    soften_ = src.soften;
    has_soften_ = src.has_soften;
    Image g = resolve_guide(guide, src.params, guide_info_);
    guide_ = g;  // for pickling (state())
    std::vector<ElementalShape> s = shapes_from(shapes, src.params.orient == "auto");
    Image w;  // the weight map: (H, W) at the optimisation size, as --weight (uint8 / uint16 scaled as data images)
    if (!weight.is_none()) {
      ResolvedWeight r;
      if (is_path(weight)) {  // recorded as the CLI's --weight records it (assembly.h resolve_weight)
        const std::string path = path_arg(weight, "PatternOptimizer: weight");
        r = resolve_weight(path, src.params.width, src.params.height, "PatternOptimizer: weight " + path);
      } else {
        Image a = array_to_image(weight, "PatternOptimizer: weight", false);
        if (a.channels != 1) {
          throw Error("PatternOptimizer: weight must have one channel (H, W); got " + std::to_string(a.channels));
        }
        r = resolve_weight(std::move(a), src.params.width, src.params.height, "array", "PatternOptimizer: weight");
      }
      w = std::move(r.image);
      weight_info_ = std::move(r.info);
    }
    context_ = context_for(context, threads);
    py::gil_scoped_release release;
    // A size whose optimisation would not fit is refused before the optimiser allocates.
    const PatternParams& p = src.params;
    check_pattern_memory(estimate_pattern_memory(p.width, p.height, p, context_->threads(), s, 0, false,
                                                 int(src.soften.layers.size()), !w.empty()),
                         p.width, p.height, p, context_->threads(), max_gb, available_memory_bytes(), "max_memory");
    // The soft objective fits the soft mask of [soften] (the config's, or the defaults), as the CLI does.
    SoftModel soft;
    if (src.params.objective == "soft") soft = soft_model(src.soften, src.params.width, src.params.height);
    opt_ = std::make_unique<PatternOptimizer>(std::move(g), std::move(s), src.params, *context_, std::move(soft));
    if (!w.empty()) opt_->set_weight(w);
  }

  /// The optimiser of a pickled state (state()): resumed as `chiaro pattern --continue`
  /// resumes a pattern (assembly.h continue_pattern), on the module-wide context.
  explicit Optimizer(const py::tuple& state) {
    if ((state.size() != 7 && state.size() != 8) || state[0].cast<int>() != 1) throw Error("PatternOptimizer: not a pickled chiaro.PatternOptimizer");
    const Pattern p = pattern_from_json(state[1].cast<std::string>(), "<pickle>");
    const py::tuple g = state[2].cast<py::tuple>();
    const int w = g[0].cast<int>(), h = g[1].cast<int>(), c = g[2].cast<int>();
    const std::string pixels = g[3].cast<std::string>();
    if (w != p.params.width || h != p.params.height || c < 1 || pixels.size() != std::size_t(w) * std::size_t(h) * std::size_t(c) * sizeof(float)) {
      throw Error("PatternOptimizer: a pickled guide does not fit its pattern");
    }
    guide_ = Image(w, h, c);
    std::memcpy(guide_.pixels.data(), pixels.data(), pixels.size());
    const nlohmann::json soften = nlohmann::json::parse(state[3].cast<std::string>());
    SoftenSetupInputs in;
    in.recorded = &soften;
    in.recorded_file = "<pickle>";
    soften_ = soften_setup(in);
    has_soften_ = state[4].cast<bool>();
    guide_info_ = p.guide;
    weight_info_ = p.weight;
    const std::string last = state[6].cast<std::string>();
    for (StopReason r : {StopReason::None, StopReason::TargetZ, StopReason::TimeLimit, StopReason::MaxIterations,
                         StopReason::Interrupted}) {
      if (last == to_string(r)) last_ = r;
    }
    context_ = context_for(py::none(), py::none());
    Image region = state[5].is_none() ? Image() : array_to_image(state[5], "PatternOptimizer: region");
    Image weight = state.size() < 8 || state[7].is_none() ? Image() : array_to_image(state[7], "PatternOptimizer: weight");
    py::gil_scoped_release release;
    SoftModel soft;
    if (p.params.objective == "soft") soft = soft_model(soften_, w, h);
    opt_ = std::make_unique<PatternOptimizer>(guide_, p.shapes, p.params, *context_, std::move(soft));
    continue_pattern(*opt_, p, "<pickle>");
    if (!region.empty()) opt_->set_region(region);
    if (!weight.empty()) opt_->set_weight(weight);
  }

  /// The pickled state: the reference as a pattern file (its instances as the optimiser holds
  /// them, the parameters, the iteration count), the guide at the optimisation size, the
  /// [soften] it uses, the region and the last stop reason. The next iteration depends on
  /// nothing else (optimizer.h, "Continuing"), so an unpickled optimiser goes on with the
  /// same bytes.
  py::tuple state() {
    BusyGuard busy(busy_, kBusy);
    Pattern p = make_pattern(*opt_, guide_info_, last_, weight_info_);
    const py::bytes pixels(reinterpret_cast<const char*>(guide_.pixels.data()), guide_.pixels.size() * sizeof(float));
    const py::object region = opt_->has_region() ? image_to_array(opt_->region()) : py::object(py::none());
    const py::object weight = opt_->has_weight() ? image_to_array(opt_->weight()) : py::object(py::none());
    return py::make_tuple(1, pattern_to_json(p, true), py::make_tuple(guide_.width, guide_.height, guide_.channels, pixels),
                          soften_params_json(soften_).dump(), has_soften_, region, std::string(to_string(last_)), weight);
  }

  IterationStats step() {
    BusyGuard busy(busy_, kBusy);
    py::gil_scoped_release release;
    return opt_->step();
  }

  std::string run(const py::object& time_limit, const py::object& max_iterations, const py::object& target_z,
                  const py::object& callback) {
    BusyGuard busy(busy_, kBusy);
    cancel_.reset();
    const PatternParams& p = opt_->params();
    const bool per_call_time = !time_limit.is_none(), per_call_iterations = !max_iterations.is_none();
    const double limit_s = per_call_time ? number_arg(time_limit, "PatternOptimizer.run: time_limit", 0, 1e9) : p.time_limit;
    const long long limit_it = per_call_iterations
                                   ? int_arg(max_iterations, "PatternOptimizer.run: max_iterations", 0, 1000000000000LL)
                                   : p.max_iterations;
    const double tz = target_z.is_none() ? p.target_z : number_arg(target_z, "PatternOptimizer.run: target_z", 0, 1);
    if (!callback.is_none() && !PyCallable_Check(callback.ptr())) {
      throw py::type_error("PatternOptimizer.run: callback must be callable; got " +
                           std::string(py::str(py::type::of(callback).attr("__name__"))));
    }
    const auto t0 = std::chrono::steady_clock::now();
    const int it0 = opt_->iterations();
    for (;;) {
      StopReason r = StopReason::None;
      const double since = per_call_time ? std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
                                         : opt_->elapsed_s();
      const long long done = per_call_iterations ? opt_->iterations() - it0 : opt_->iterations();
      if (tz > 0.0 && opt_->z() < tz) r = StopReason::TargetZ;
      else if (limit_it > 0 && done >= limit_it) r = StopReason::MaxIterations;
      else if (limit_s > 0.0 && since >= limit_s) r = StopReason::TimeLimit;
      else if (cancel_.requested()) r = StopReason::Interrupted;
      if (r != StopReason::None) {
        last_ = r;
        return to_string(r);
      }
      // cancel() and the optimiser's own time limit stop an iteration inside it (it is then
      // abandoned, and the next turn of the loop returns); a per-call time_limit is a time
      // slice, checked between iterations, so that repeated short calls still progress.
      const auto deadline =
          !per_call_time && limit_s > 0.0
              ? std::chrono::steady_clock::now() +
                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(limit_s - since))
              : std::chrono::steady_clock::time_point::max();
      std::optional<IterationStats> step;
      {
        py::gil_scoped_release release;
        Job job;
        job.cancel = &cancel_;
        step = opt_->step(job, deadline);
      }
      if (!step) continue;  // abandoned: the time limit or cancel(), seen at the top of the loop
      const IterationStats stats = *step;
      if (!callback.is_none()) {
        try {
          if (callback_stops(callback(stats), "PatternOptimizer.run: callback")) cancel_.request();
        } catch (...) {  // an exception in the callback (Ctrl-C included) stops the run
          last_ = StopReason::Interrupted;
          throw;
        }
      }
      if (!check_signals()) {  // Ctrl-C: the reference is complete; keep it, raise KeyboardInterrupt
        last_ = StopReason::Interrupted;
        throw py::error_already_set();
      }
    }
  }

  void cancel() { cancel_.request(); }

  Pattern pattern() const {
    Pattern p = make_pattern(*opt_, guide_info_, last_, weight_info_);  // "weight" recorded as the CLI records it
    if (has_soften_) assign_layers_and_colours(p.instances, soften_, p.params.seed);
    if (opt_->soft()) p.soften = soften_params_json(soften_);  // the [soften] it fitted, as the CLI records it
    return p;
  }

  PatternOptimizer& get() { return *opt_; }
  const GuideInfo& guide_info() const { return guide_info_; }
  void set_instances(std::vector<ShapeInstance> instances) {
    BusyGuard busy(busy_, kBusy);
    opt_->set_instances(std::move(instances));
  }

  /// set_region(rect=...) or set_region(mask=...): exactly one of them.
  void set_region(const py::object& rect, const py::object& mask) {
    if (rect.is_none() == mask.is_none()) {
      throw Error("PatternOptimizer.set_region: give exactly one of rect=(x0, y0, x1, y1) or mask=array");
    }
    BusyGuard busy(busy_, kBusy);
    if (!rect.is_none()) {
      std::vector<int> r;
      try {
        r = rect.cast<std::vector<int>>();
      } catch (const py::cast_error&) {
        throw Error("PatternOptimizer.set_region: rect must be four integers (x0, y0, x1, y1)");
      }
      if (r.size() != 4) throw Error("PatternOptimizer.set_region: rect must be four integers (x0, y0, x1, y1)");
      opt_->set_region(r[0], r[1], r[2], r[3]);
      return;
    }
    Image m = array_to_image(mask, "region mask");
    if (m.channels != 1) {
      throw Error("PatternOptimizer.set_region: the mask must have one channel (H, W); got " + std::to_string(m.channels));
    }
    if (m.width != opt_->width() || m.height != opt_->height()) {
      throw Error("PatternOptimizer.set_region: the mask is " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                  ", the optimisation size is " + std::to_string(opt_->width()) + "x" + std::to_string(opt_->height()));
    }
    opt_->set_region(m);
  }

  void clear_region() {
    BusyGuard busy(busy_, kBusy);
    opt_->clear_region();
  }

  py::object region() {
    BusyGuard busy(busy_, kBusy);
    if (!opt_->has_region()) return py::none();
    return image_to_array(opt_->region());
  }

  py::object weight() {
    BusyGuard busy(busy_, kBusy);
    if (!opt_->has_weight()) return py::none();
    return image_to_array(opt_->weight());
  }

  double z_in_region() {
    BusyGuard busy(busy_, kBusy);
    return opt_->z_in_region();
  }

 private:
  std::shared_ptr<ExecutionContext> context_;  // before opt_: outlives it
  std::unique_ptr<PatternOptimizer> opt_;
  GuideInfo guide_info_;
  GuideInfo weight_info_;  ///< the weight map's record ("weight"; source empty: none)
  Image guide_;  ///< the guide at the optimisation size, as the optimiser was given it
  SoftenParams soften_;
  bool has_soften_ = false;
  StopReason last_ = StopReason::None;
  CancelToken cancel_;  ///< cancel() and the callback's True: polled inside iterations too
  std::atomic<bool> busy_{false};
};

py::array vertices_array(const ElementalShape& s) {
  py::array_t<float> a({py::ssize_t(s.vertices.size()), py::ssize_t(3)});
  float* d = a.mutable_data();
  std::memcpy(d, s.vertices.data(), s.vertices.size() * sizeof(Vec3));  // Vec3 is 3 packed floats
  return a;
}

py::array triangles_array(const ElementalShape& s) {
  py::array_t<std::uint32_t> a({py::ssize_t(s.triangles.size()), py::ssize_t(3)});
  std::uint32_t* d = a.mutable_data();
  for (std::size_t i = 0; i < s.triangles.size(); ++i) std::copy(s.triangles[i].begin(), s.triangles[i].end(), d + 3 * i);
  return a;
}

std::string instance_repr(const ShapeInstance& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "Instance(shape=%u, x=%.6g, y=%.6g, rot_x=%.6g, rot_y=%.6g, rot_z=%.6g, scale=%.6g, layer=%d, colour=%d%s)",
                s.shape, s.x, s.y, s.rot_x, s.rot_y, s.rot_z, s.scale, s.layer, s.colour, s.locked ? ", locked=True" : "");
  return buf;
}

py::array render_pattern_mask(const Pattern& p, const py::object& width, const py::object& height) {
  const int w = width.is_none() ? p.params.width : int(int_arg(width, "render_mask: width", 1, PatternParams::kMaxSize));
  const int h = height.is_none() ? (width.is_none() ? p.params.height
                                                     : std::max(1, int(std::lround(double(w) * p.params.height / p.params.width))))
                                 : int(int_arg(height, "render_mask: height", 1, PatternParams::kMaxSize));
  if (w < 1 || h < 1 || w > PatternParams::kMaxSize || h > PatternParams::kMaxSize) {
    throw Error("render_mask: size " + std::to_string(w) + "x" + std::to_string(h) + " is out of range [1, " +
                std::to_string(PatternParams::kMaxSize) + "]");
  }
  Image mask;
  {
    py::gil_scoped_release release;
    mask = render_mask(p.shapes, p.instances, PlaneFrame{w, h, p.params.shape_size, p.params.wrap});
  }
  return image_to_array(std::move(mask));
}

/// chiaro.Instance: one shape instance on the mask plane.
void init_instance(py::module_& m) {
  py::class_<ShapeInstance>(m, "Instance",
                            "One instance of an elemental shape on the mask plane.\n\n"
                            "x, y: centre in normalised plane coordinates (x across the width, y down the height);\n"
                            "rot_x, rot_y: tilts (degrees); rot_z: in-plane rotation (degrees, counter-clockwise seen\n"
                            "from the light); scale: size relative to shape_size; layer, colour: soften layer and\n"
                            "palette index (-1 = not assigned); locked: the optimiser never changes it. Plain values:\n"
                            "edit, then set the list back.")
      .def(py::init([](std::uint32_t shape, double x, double y, double rot_x, double rot_y, double rot_z, double scale,
                       int layer, int colour, bool locked) {
             return ShapeInstance{shape, x, y, rot_x, rot_y, rot_z, scale, layer, colour, locked};
           }),
           py::arg("shape") = 0, py::arg("x") = 0.5, py::arg("y") = 0.5, py::arg("rot_x") = 0.0, py::arg("rot_y") = 0.0,
           py::arg("rot_z") = 0.0, py::arg("scale") = 1.0, py::arg("layer") = -1, py::arg("colour") = -1,
           py::arg("locked") = false)
      .def_readwrite("shape", &ShapeInstance::shape, "Index into the pattern's shapes.")
      .def_readwrite("x", &ShapeInstance::x, "Centre across the width, [0, 1].")
      .def_readwrite("y", &ShapeInstance::y, "Centre down the height, [0, 1].")
      .def_readwrite("rot_x", &ShapeInstance::rot_x, "Tilt about the plane's x axis, degrees.")
      .def_readwrite("rot_y", &ShapeInstance::rot_y, "Tilt about the plane's y axis, degrees.")
      .def_readwrite("rot_z", &ShapeInstance::rot_z, "In-plane rotation, degrees.")
      .def_readwrite("scale", &ShapeInstance::scale, "Size relative to shape_size.")
      .def_readwrite("layer", &ShapeInstance::layer, "Soften layer; -1 = not assigned.")
      .def_readwrite("colour", &ShapeInstance::colour, "Palette index; -1 = not assigned.")
      .def_readwrite("locked", &ShapeInstance::locked, "The optimiser never deletes, grows, shrinks or perturbs it.")
      .def(py::self == py::self)
      .def("__repr__", &instance_repr)
      .def(py::pickle([](const ShapeInstance& s) { return py::make_tuple(s.shape, s.x, s.y, s.rot_x, s.rot_y, s.rot_z, s.scale, s.layer, s.colour, s.locked); },
                      [](const py::tuple& t) {
                        return ShapeInstance{t[0].cast<std::uint32_t>(), t[1].cast<double>(), t[2].cast<double>(),
                                             t[3].cast<double>(), t[4].cast<double>(), t[5].cast<double>(),
                                             t[6].cast<double>(), t[7].cast<int>(), t[8].cast<int>(),
                                             t.size() > 9 && t[9].cast<bool>()};
                      }));
}

/// chiaro.Shape: an elemental shape, loaded or from arrays.
void init_shape(py::module_& m) {
  py::class_<ElementalShape>(m, "Shape",
                             "An elemental shape: a triangle mesh normalised into shape space (bounding box centred\n"
                             "on the origin, longest side in x/y = 1).")
      .def_static(
          "load",
          [](const py::object& source_object, const std::string& orient) {
            const std::string source = path_arg(source_object, "Shape.load: source");
            if (orient != "auto" && orient != "none") throw Error("Shape.load: orient = \"" + orient + "\" is not one of: auto, none");
            py::gil_scoped_release release;
            return shape_from_source(source, orient == "auto");
          },
          py::arg("source"), py::arg("orient") = "auto",
          "Shape.load(source, orient='auto') -> Shape\n\n"
          "Loads a mesh file (any Assimp format) or 'builtin:leaf' and normalises it; orient 'auto'\n"
          "turns its flattest axis towards the light, as [pattern] orient = \"auto\".")
      .def_static(
          "from_mesh",
          [](const py::object& vertices_object, const py::object& triangles, const std::string& source,
             const std::string& orient) {
            const auto vertices = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(vertices_object);
            if (!vertices || vertices.ndim() != 2 || vertices.shape(1) != 3) {
              PyErr_Clear();
              throw Error("Shape.from_mesh: vertices must have shape (N, 3)");
            }
            if (orient != "auto" && orient != "none") throw Error("Shape.from_mesh: orient = \"" + orient + "\" is not one of: auto, none");
            TriangleMesh mesh;
            const float* v = vertices.data();
            for (py::ssize_t i = 0; i < vertices.shape(0); ++i) {
              if (!std::isfinite(v[3 * i]) || !std::isfinite(v[3 * i + 1]) || !std::isfinite(v[3 * i + 2])) {
                throw Error("Shape.from_mesh: vertex " + std::to_string(i) + " is not finite");
              }
              mesh.vertices.push_back({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
            }
            mesh.triangles = triangle_rows(triangles, "Shape.from_mesh: triangles", mesh.vertices.size());
            if (mesh.triangles.empty()) throw Error("Shape.from_mesh: no triangles");
            return make_shape(mesh, source, orient == "auto");
          },
          py::arg("vertices"), py::arg("triangles"), py::arg("source") = "array", py::arg("orient") = "auto",
          "Shape.from_mesh(vertices, triangles, source='array', orient='auto') -> Shape\n\n"
          "A shape from arrays: vertices (N, 3) float, triangles (M, 3) vertex indices.")
      .def_readonly("source", &ElementalShape::source, "'builtin:leaf' or the mesh file's path.")
      .def_readonly("hash", &ElementalShape::hash, "Content hash of the source file ('' for built-ins).")
      .def_property_readonly("vertices", &vertices_array, "Normalised vertices, (N, 3) float32 (a copy).")
      .def_property_readonly("triangles", &triangles_array, "Triangles, (M, 3) uint32 (a copy).")
      .def("__repr__", [](const ElementalShape& s) {
        return "Shape('" + s.source + "', " + std::to_string(s.triangles.size()) + " triangles)";
      })
      .def(py::pickle(  // the normalised mesh as it is (no file is read again): exact
          [](const ElementalShape& s) {
            py::list v, t;
            for (const Vec3& p : s.vertices) v.append(py::make_tuple(p.x, p.y, p.z));
            for (const auto& tri : s.triangles) t.append(py::make_tuple(tri[0], tri[1], tri[2]));
            return py::make_tuple(s.source, s.hash, v, t);
          },
          [](const py::tuple& state) {
            if (state.size() != 4) throw Error("Shape: not a pickled chiaro.Shape");
            ElementalShape s;
            s.source = state[0].cast<std::string>();
            s.hash = state[1].cast<std::string>();
            for (const py::handle p : state[2].cast<py::list>()) {
              const auto xyz = p.cast<std::tuple<float, float, float>>();
              s.vertices.push_back({std::get<0>(xyz), std::get<1>(xyz), std::get<2>(xyz)});
            }
            for (const py::handle p : state[3].cast<py::list>()) s.triangles.push_back(p.cast<std::array<std::uint32_t, 3>>());
            return s;
          }));
}

/// chiaro.IterationStats: one iteration's log row.
void init_iteration_stats(py::module_& m) {
  py::class_<IterationStats>(m, "IterationStats", "One iteration's figures (the optimiser's log row).")
      .def_readonly("iteration", &IterationStats::iteration, "1-based iteration number.")
      .def_readonly("elapsed_s", &IterationStats::elapsed_s, "Seconds since the optimisation started.")
      .def_readonly("z_reference", &IterationStats::z_reference, "z of the reference after this iteration.")
      .def_readonly("z_min", &IterationStats::z_min, "Lowest z among the candidates.")
      .def_readonly("z_max", &IterationStats::z_max, "Highest z among the candidates.")
      .def_readonly("accepted", &IterationStats::accepted, "The best candidate became the reference.")
      .def_readonly("instances", &IterationStats::instances, "Instances in the reference.")
      .def("__repr__", [](const IterationStats& s) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "IterationStats(iteration=%d, z_reference=%.6f, accepted=%s, instances=%zu)",
                      s.iteration, s.z_reference, s.accepted ? "True" : "False", s.instances);
        return std::string(buf);
      });
}

/// chiaro.Pattern: a saved pattern (PATTERN.json).
void init_pattern_document(py::module_& m) {
  py::class_<Pattern>(m, "Pattern",
                      "A saved pattern (PATTERN.json): shapes, instances, parameters, guide and result.\n"
                      "Pattern.load(path) / save(path) read and write the same bytes as the chiaro CLI.")
      .def(py::init<>())
      .def_static(
          "load",
          [](const py::object& path_object) {
            const std::string path = path_arg(path_object, "Pattern.load: path");
            py::gil_scoped_release release;
            return load_pattern(path);
          },
          py::arg("path"), "Pattern.load(path) -> Pattern\n\nReads PATTERN.json; raises chiaro.InputError naming the JSON path.")
      .def_static("from_json", &pattern_from_json, py::arg("text"), py::arg("source") = "<string>",
                  "Pattern.from_json(text, source='<string>') -> Pattern\n\nParses a pattern document; `source` names it in messages.")
      .def("to_json", &pattern_to_json, py::arg("include_timing") = true,
           "to_json(include_timing=True) -> str\n\nThe PATTERN.json text (without elapsed_s when include_timing is False).")
      .def(
          "save",
          [](const Pattern& p, const py::object& path_object, bool include_timing) {
            const std::string path = path_arg(path_object, "Pattern.save: path");
            py::gil_scoped_release release;
            save_pattern(path, p, include_timing);
          },
          py::arg("path"), py::arg("include_timing") = true,
          "save(path, include_timing=True)\n\nWrites PATTERN.json atomically (the CLI's bytes; --no-timing = include_timing=False).")
      .def("render_mask", &render_pattern_mask, py::arg("width") = py::none(), py::arg("height") = py::none(),
           "render_mask(width=None, height=None) -> numpy.ndarray (H, W)\n\n"
           "The sharp mask (0 = shadow, 1 = light) at any size (default: the optimisation size; a\n"
           "width alone keeps the aspect ratio), as `chiaro pattern --from P.json --mask M`.")
      .def_readwrite("shapes", &Pattern::shapes, "The elemental shapes (list of Shape).")
      .def_readwrite("instances", &Pattern::instances, "The instances (a list copy: edit it and set it back).")
      .def_property(
          "params", [](const Pattern& p) { nlohmann::json j; to_json(j, p.params); return json_to_python(j); },
          [](Pattern& p, const py::dict& d) { from_json(python_to_json(d), p.params); },
          "The optimisation parameters as a dict of the [pattern] keys (set: validated as the file's).")
      .def_property(
          "guide",
          [](const Pattern& p) {
            py::dict d;
            d["source"] = p.guide.source;
            d["width"] = p.guide.width;
            d["height"] = p.guide.height;
            d["hash"] = p.guide.hash;
            return d;
          },
          [](Pattern& p, const py::dict& d) {
            p.guide.source = d["source"].cast<std::string>();
            p.guide.width = d["width"].cast<int>();
            p.guide.height = d["height"].cast<int>();
            p.guide.hash = d["hash"].cast<std::string>();
          },
          "The guide's record: dict(source, width, height, hash).")
      .def_readwrite("z", &Pattern::z, "The goal z of the result.")
      .def_readwrite("iterations", &Pattern::iterations, "Iterations run.")
      .def_readwrite("stop_reason", &Pattern::stop_reason, "Why the optimisation stopped.")
      .def_readwrite("elapsed_s", &Pattern::elapsed_s, "Optimisation time, seconds.")
      .def_property_readonly("width", [](const Pattern& p) { return p.params.width; }, "Optimisation width, pixels.")
      .def_property_readonly("height", [](const Pattern& p) { return p.params.height; }, "Optimisation height, pixels.")
      .def(py::pickle(  // by its file form, PATTERN.json (timing included)
          [](const Pattern& p) { return py::make_tuple(pattern_to_json(p, true)); },
          [](const py::tuple& state) {
            if (state.size() != 1) throw Error("Pattern: not a pickled chiaro.Pattern");
            return pattern_from_json(state[0].cast<std::string>(), "<pickle>");
          }))
      .def("__repr__", [](const Pattern& p) {
        return "Pattern(" + std::to_string(p.instances.size()) + " instances, " + std::to_string(p.shapes.size()) +
               " shapes, " + std::to_string(p.params.width) + "x" + std::to_string(p.params.height) + ", z=" + to_text(p.z) + ")";
      });
}

/// chiaro.PatternOptimizer: the optimisation, step by step or run.
void init_optimizer(py::module_& m) {
  py::class_<Optimizer>(m, "PatternOptimizer",
                        "PatternOptimizer(guide='builtin:ellipse', shapes=('builtin:leaf',), *, config=None, context=None, threads=None, max_memory=None, **params)\n\n"
                        "The stochastic optimisation of a shape pattern against a guide (chiaro pattern).\n\n"
                        "guide: an image path, 'builtin:ellipse', or a numpy array (H, W) or (H, W, C) whose HSV\n"
                        "value is used (white = light); it is resampled to the rendering size as the CLI does.\n"
                        "shapes: mesh paths, 'builtin:leaf' or chiaro.Shape objects (one, or a list).\n"
                        "config: a TOML file whose [pattern] (and [soften]) tables are read first.\n"
                        "params: the [pattern] keys as keyword arguments (width, height, seed, cell,\n"
                        "lambda_create, ..., candidates, max_iterations, time_limit, target_z), with the same\n"
                        "defaults, ranges and messages (chiaro.InputError).\n"
                        "context: the chiaro.Context to run on (default: the module-wide one); threads: a private\n"
                        "context of that many threads instead (0 = all cores). The result depends on neither.\n"
                        "max_memory: GB (2^30 bytes) the optimisation may need at most (default: the machine's\n"
                        "available memory); a size whose estimated peak is above it raises chiaro.InputError\n"
                        "naming the estimate, before anything is allocated (chiaro pattern --max-memory).\n"
                        "weight: a per-pixel weight map (H, W) at the optimisation size (chiaro pattern --weight):\n"
                        "z = sum W |V - V'| / sum W, W = 0 leaves a pixel free; float32 as it is (uint8 / uint16\n"
                        "scaled as data images; only ratios count), or a path (a 1-channel data image, read as\n"
                        "--weight reads it). Negative, NaN or all-zero maps raise chiaro.InputError (a ValueError)\n"
                        "naming weight. The saved pattern records it as the CLI does (\"weight\": a path with its\n"
                        "file hash, the same bytes as --weight; an array as source \"array\" with its content hash).\n\n"
                        "Same guide, shapes, parameters and seed: the same pattern as the CLI, byte for byte.\n"
                        "Thread safety: one call at a time per optimiser (a second thread gets chiaro.InputError);\n"
                        "cancel() may be called from any thread.")
      .def(py::init([](const py::object& guide, const py::object& shapes, const py::object& config,
                       const py::object& context, const py::object& threads, const py::object& max_memory,
                       const py::object& weight, const py::kwargs& params) {
             return std::make_unique<Optimizer>(guide, shapes, config, context, threads, max_memory, weight, params);
           }),
           py::arg("guide") = kBuiltinGuide, py::arg("shapes") = py::make_tuple("builtin:leaf"), py::kw_only(),
           py::arg("config") = py::none(), py::arg("context") = py::none(), py::arg("threads") = py::none(),
           py::arg("max_memory") = py::none(), py::arg("weight") = py::none())
      .def("step", &Optimizer::step,
           "step() -> IterationStats\n\nRuns one iteration (the GIL is released while it runs).")
      .def("run", &Optimizer::run, py::kw_only(), py::arg("time_limit") = py::none(), py::arg("max_iterations") = py::none(),
           py::arg("target_z") = py::none(), py::arg("callback") = py::none(),
           "run(*, time_limit=None, max_iterations=None, target_z=None, callback=None) -> str\n\n"
           "Iterates until a stop criterion holds and returns why ('target_z', 'time_limit',\n"
           "'max_iterations', 'interrupted'). Unset criteria are the parameters' (totals since the\n"
           "start, as the CLI); a time_limit or max_iterations given here is a budget for this call.\n"
           "The parameters' time_limit and cancel() stop the run inside an iteration (it is abandoned,\n"
           "changing nothing); a time_limit given here is checked between iterations (a time slice:\n"
           "repeated short calls still progress).\n"
           "callback(stats) is called after every iteration with the GIL held; returning True stops.\n"
           "The GIL is released during iterations. Ctrl-C raises KeyboardInterrupt within one\n"
           "iteration; the optimiser keeps the best pattern so far (save it, or run again).")
      .def("cancel", &Optimizer::cancel,
           "Stops a run() in progress within milliseconds, abandoning its current iteration (any thread).")
      .def("reference_mask", [](Optimizer& o) { return image_to_array(o.get().reference_mask()); },
           "reference_mask() -> numpy.ndarray (H, W) float32\n\nThe current reference (0 = shadow, 1 = light), as `--mask` writes it.")
      .def_property("instances", [](Optimizer& o) { return o.get().instances(); }, &Optimizer::set_instances,
                    "The reference's instances, a list copy. Assign a list to replace the reference\n"
                    "(raises chiaro.InputError for a shape index out of range).")
      .def("set_region", &Optimizer::set_region, py::kw_only(), py::arg("rect") = py::none(), py::arg("mask") = py::none(),
           "set_region(*, rect=None, mask=None)\n\n"
           "Optimises only inside a region of the optimisation size (the studio's \"re-optimise here\"):\n"
           "rect=(x0, y0, x1, y1), the pixels [x0, x1) x [y0, y1) clipped to the image; or mask=array\n"
           "(H, W) of the optimisation size, values in [0, 1], a pixel > 0 being inside. Give exactly\n"
           "one. Instances not wholly inside are frozen and no change may leave the region, so the\n"
           "reference mask outside it stays the same. Raises chiaro.InputError for an empty region,\n"
           "a wrong size, or while a run() is going in another thread.")
      .def("clear_region", &Optimizer::clear_region, "clear_region()\n\nOptimises the whole image again.")
      .def_property_readonly("region", &Optimizer::region,
                             "The region as an (H, W) float32 array, 1 inside and 0 outside (a copy); None when\n"
                             "there is none.")
      .def_property_readonly("weight", &Optimizer::weight,
                             "The weight map as the optimiser uses it ((H, W) float32, quantised to 255 levels of\n"
                             "its largest value; a copy); None without one, or for a constant map (which weighs\n"
                             "nothing: the unweighted result, byte for byte).")
      .def_property_readonly("z_in_region", &Optimizer::z_in_region,
                             "z over the region's pixels only (the whole image's z without a region).")
      .def_property_readonly("shapes", [](Optimizer& o) { return o.get().shapes(); }, "The elemental shapes.")
      .def_property_readonly(
          "params", [](Optimizer& o) { nlohmann::json j; to_json(j, o.get().params()); return json_to_python(j); },
          "The parameters in use, as a dict of the [pattern] keys.")
      .def_property_readonly("z", [](Optimizer& o) { return o.get().z(); }, "The reference's goal z.")
      .def_property_readonly("iterations", [](Optimizer& o) { return o.get().iterations(); }, "Iterations run so far.")
      .def_property_readonly("elapsed_s", [](Optimizer& o) { return o.get().elapsed_s(); }, "Seconds since the first iteration.")
      .def_property_readonly("threads", [](Optimizer& o) { return o.get().threads(); }, "Threads of its context.")
      .def_property_readonly("width", [](Optimizer& o) { return o.get().params().width; }, "Rendering width, pixels.")
      .def_property_readonly("height", [](Optimizer& o) { return o.get().params().height; }, "Rendering height, pixels.")
      .def("pattern", &Optimizer::pattern,
           "pattern() -> Pattern\n\nThe result as the CLI assembles it for PATTERN.json (with layers and colours\n"
           "assigned when config has a [soften] table).")
      .def(
          "save",
          [](const Optimizer& o, const py::object& path_object, bool include_timing) {
            const std::string path = path_arg(path_object, "PatternOptimizer.save: path");
            const Pattern p = o.pattern();
            py::gil_scoped_release release;
            save_pattern(path, p, include_timing);
          },
          py::arg("path"), py::arg("include_timing") = true,
          "save(path, include_timing=True)\n\nWrites PATTERN.json: the same bytes as `chiaro pattern -o` (--no-timing:\n"
          "include_timing=False).")
      .def(py::pickle(  // the reference, guide, parameters and iteration count, resumed as --continue does
          [](Optimizer& o) { return o.state(); },
          [](const py::tuple& state) { return std::make_unique<Optimizer>(state); }));
}

}  // namespace

void init_pattern(py::module_& m) {
  init_instance(m);
  init_shape(m);
  init_iteration_stats(m);
  init_pattern_document(m);
  init_optimizer(m);

  m.def(
      "render_mask",
      [](const Pattern& p, const py::object& width, const py::object& height) { return render_pattern_mask(p, width, height); },
      py::arg("pattern"), py::arg("width") = py::none(), py::arg("height") = py::none(),
      "render_mask(pattern, width=None, height=None) -> numpy.ndarray (H, W)\n\nSee Pattern.render_mask.");
}

}  // namespace chiaro::py_binding
