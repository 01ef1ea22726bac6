// chiaro Python module — the interpolative material's shading curve (chiaro/material).
#include "chiaro/core/error.h"
#include "chiaro/material/shading_curve.h"
#include "common.h"

namespace chiaro::py_binding {

void init_material(py::module_& m) {
  py::class_<ShadingCurve>(m, "ShadingCurve",
                           "ShadingCurve(points_or_preset='linear')\n\n"
                           "The shading curve f_s of the interpolative material: the Lambert term n.l in [0, 1] to\n"
                           "the brightness s in [0, 1], a monotone cubic through control points (x, y), or a preset\n"
                           "name ('linear', 'smooth', 'cel'). Points need distinct x and non-decreasing y\n"
                           "(chiaro.InputError otherwise, with the library's message). Immutable; thread-safe.")
      .def(py::init([](const py::object& spec) {
             if (PyUnicode_Check(spec.ptr())) return ShadingCurve::preset(spec.cast<std::string>(), "ShadingCurve");
             std::vector<CurvePoint> points;
             for (const py::handle p : spec) {
               const auto xy = p.cast<std::pair<float, float>>();
               points.push_back({xy.first, xy.second});
             }
             return ShadingCurve(std::move(points), "ShadingCurve");
           }),
           py::arg("points_or_preset") = "linear")
      .def_static("preset_names", &ShadingCurve::preset_names, "The preset names.")
      .def(
          "evaluate",
          [](const ShadingCurve& c, const py::object& x) -> py::object {
            if (PyFloat_Check(x.ptr()) || PyLong_Check(x.ptr())) return py::float_(c.eval(x.cast<float>()));
            const FloatArray a = FloatArray::ensure(x);
            if (!a) throw Error("ShadingCurve.evaluate: expected a number or an array of numbers");
            py::array_t<float> out(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
            const float* in = a.data();
            float* o = out.mutable_data();
            for (py::ssize_t i = 0; i < a.size(); ++i) o[i] = c.eval(in[i]);
            return py::object(std::move(out));
          },
          py::arg("x"),
          "evaluate(x) -> float | numpy.ndarray\n\nf_s at x (a number or an array, elementwise; x is clamped to [0, 1]).")
      .def("__call__", [](const ShadingCurve& c, float x) { return c.eval(x); }, py::arg("x"), "f_s(x) for one number.")
      .def_property_readonly(
          "points",
          [](const ShadingCurve& c) {
            std::vector<std::pair<float, float>> p;
            for (const CurvePoint& q : c.points()) p.emplace_back(q.x, q.y);
            return p;
          },
          "The control points (x, y), sorted by x.")
      .def_property_readonly("tangents", &ShadingCurve::tangents, "The Hermite tangent at each control point.");
}

}  // namespace chiaro::py_binding
