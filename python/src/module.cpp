// chiaro Python module — the extension chiaro._chiaro (see python/chiaro/__init__.py).
#include "chiaro/core/error.h"
#include "chiaro/core/sun.h"
#include "common.h"

PYBIND11_MODULE(_chiaro, m) {
  m.doc() = "chiaro's C++ core: images, patterns, soft masks, the breeze, scenes, the renderer and composite (see help(chiaro)).";
  m.attr("__version__") = CHIARO_VERSION;
  // The sun's angular diameter (degrees): its default and the largest any reader accepts
  // (core/sun.h), for hosts that clamp their own sun (the Blender add-on).
  m.attr("SUN_ANGULAR_DIAMETER") = chiaro::kSunAngularDiameter;
  m.attr("SUN_ANGULAR_DIAMETER_MAX") = chiaro::kSunAngularDiameterMax;
  chiaro::py_binding::init_errors(m);
  chiaro::py_binding::init_context(m);
  chiaro::py_binding::init_images(m);
  chiaro::py_binding::init_pattern(m);
  chiaro::py_binding::init_soften(m);
  chiaro::py_binding::init_material(m);
  chiaro::py_binding::init_render(m);
  chiaro::py_binding::init_composite(m);
  chiaro::py_binding::init_parameters(m);
  // The library's warnings (a former key converted) are Python warnings (FutureWarning: shown
  // by default; a filter may turn them into errors, which the reading call then raises).
  chiaro::set_warning_sink([](const std::string& text) {
    pybind11::gil_scoped_acquire gil;
    if (PyErr_WarnEx(PyExc_FutureWarning, ("chiaro: " + text).c_str(), 1) != 0) throw pybind11::error_already_set();
  });
}
