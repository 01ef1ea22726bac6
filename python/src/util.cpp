// chiaro Python module — arrays <-> chiaro images, keyword arguments <-> TOML tables.
#include <Python.h>

#include <cmath>

#include <toml++/toml.h>

#include "chiaro/core/error.h"
#include "common.h"

namespace chiaro::py_binding {

py::array image_to_array(Image&& image, bool squeeze_single_channel) {
  auto* owned = new Image(std::move(image));
  py::capsule base(owned, [](void* p) { delete static_cast<Image*>(p); });
  const auto h = py::ssize_t(owned->height), w = py::ssize_t(owned->width), c = py::ssize_t(owned->channels);
  const auto f = py::ssize_t(sizeof(float));
  if (c == 1 && squeeze_single_channel) {
    return py::array_t<float>({h, w}, {w * f, f}, owned->pixels.data(), base);
  }
  return py::array_t<float>({h, w, c}, {w * c * f, c * f, f}, owned->pixels.data(), base);
}

namespace {

std::string type_name(const py::handle& o) { return py::str(py::type::of(o).attr("__name__")); }

}  // namespace

Image array_to_image(const py::handle& object, const std::string& what, bool require_finite) {
  // The dtype decides the scale (OpenImageIO's rule for integer files): uint8 / 255,
  // uint16 / 65535; bool 0/1; float as it is. Other integer dtypes are refused.
  double scale = 1.0;
  if (py::isinstance<py::array>(object)) {
    const py::dtype dt = py::reinterpret_borrow<py::array>(object).dtype();
    const char kind = dt.kind();
    if (kind == 'u' && dt.itemsize() == 1) {
      scale = 1.0 / 255.0;
    } else if (kind == 'u' && dt.itemsize() == 2) {
      scale = 1.0 / 65535.0;
    } else if (kind == 'i' || kind == 'u') {
      throw Error(what + ": an array of " + std::string(py::str(py::handle(dt))) +
                  " has no known scale; give float32 values (as they are), or uint8 / uint16 (read as / 255, / 65535)");
    } else if (kind != 'f' && kind != 'b') {
      throw Error(what + ": expected an array of numbers; got dtype " + std::string(py::str(py::handle(dt))));
    }
  }
  FloatArray a;
  try {
    a = FloatArray::ensure(object);
  } catch (const py::error_already_set&) {
    a = FloatArray();
  }
  if (!a) {
    PyErr_Clear();
    throw Error(what + ": expected an array of numbers (H x W or H x W x C)");
  }
  if (a.ndim() != 2 && a.ndim() != 3) {
    throw Error(what + ": expected an array of shape (H, W) or (H, W, C); got " + std::to_string(a.ndim()) + " dimensions");
  }
  const py::ssize_t h = a.shape(0), w = a.shape(1), c = a.ndim() == 3 ? a.shape(2) : 1;
  if (h < 1 || w < 1 || c < 1) throw Error(what + ": the array is empty");
  if (c > kMaxImageChannels) {
    throw Error(what + ": " + std::to_string(c) + " channels; at most " + std::to_string(kMaxImageChannels));
  }
  if (std::int64_t(h) * std::int64_t(w) > kMaxImagePixels) {
    throw Error(what + ": " + std::to_string(w) + "x" + std::to_string(h) + " pixels; at most " +
                std::to_string(kMaxImagePixels));
  }
  // The one copy: chiaro's Image owns its pixels (a std::vector).
  Image image;
  image.width = int(w);
  image.height = int(h);
  image.channels = int(c);
  const std::size_t n = std::size_t(h) * std::size_t(w) * std::size_t(c);
  image.pixels.assign(a.data(), a.data() + n);
  if (scale != 1.0) {
    for (float& v : image.pixels) v = float(double(v) * scale);
  } else if (require_finite) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(image.pixels[i])) {
        const std::size_t px = i / std::size_t(c);
        throw Error(what + ": the value at row " + std::to_string(px / std::size_t(w)) + ", column " +
                    std::to_string(px % std::size_t(w)) + (c > 1 ? ", channel " + std::to_string(i % std::size_t(c)) : "") +
                    " is not finite (" + to_text(image.pixels[i]) + ")");
      }
    }
  }
  return image;
}

bool is_path(const py::handle& o) { return PyUnicode_Check(o.ptr()) || py::hasattr(o, "__fspath__"); }

std::string path_arg(const py::handle& o, const std::string& what) {
  if (PyUnicode_Check(o.ptr())) return o.cast<std::string>();
  if (py::hasattr(o, "__fspath__")) {
    const py::object p = py::module_::import("os").attr("fspath")(o);
    if (PyUnicode_Check(p.ptr())) return p.cast<std::string>();
    throw py::type_error(what + ": expected a str or os.PathLike path of str; got one of " + type_name(p));
  }
  throw py::type_error(what + ": expected a path (str or os.PathLike); got " + type_name(o));
}

long long int_arg(const py::handle& o, const std::string& what, long long min, long long max) {
  if (PyBool_Check(o.ptr()) || PyFloat_Check(o.ptr()) || !PyIndex_Check(o.ptr())) {
    throw py::type_error(what + ": expected an integer; got " + type_name(o) +
                         (PyFloat_Check(o.ptr()) ? " " + std::string(py::repr(o)) : std::string()));
  }
  const py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(o.ptr()));
  if (!i) throw py::error_already_set();
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0 || v < min || v > max) {
    throw Error(what + " = " + std::string(py::str(i)) + " is out of range [" + std::to_string(min) + ", " +
                std::to_string(max) + "]");
  }
  return v;
}

std::uint64_t seed_arg(const py::handle& o, const std::string& what) {
  if (PyBool_Check(o.ptr()) || PyFloat_Check(o.ptr()) || !PyIndex_Check(o.ptr())) {
    throw py::type_error(what + ": expected an integer; got " + type_name(o));
  }
  const py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(o.ptr()));
  if (!i) throw py::error_already_set();
  const unsigned long long v = PyLong_AsUnsignedLongLong(i.ptr());
  if (v == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {
    PyErr_Clear();
    throw Error(what + " = " + std::string(py::str(i)) + " is out of range [0, 18446744073709551615]");
  }
  return std::uint64_t(v);
}

double number_arg(const py::handle& o, const std::string& what, double min, double max) {
  if (PyBool_Check(o.ptr()) || !(PyFloat_Check(o.ptr()) || PyIndex_Check(o.ptr()) || py::isinstance<py::float_>(o))) {
    throw py::type_error(what + ": expected a number; got " + type_name(o));
  }
  const double v = PyFloat_AsDouble(o.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw Error(what + ": the number does not fit in a double");
  }
  if (!std::isfinite(v) || v < min || v > max) {
    throw Error(what + " = " + to_text(v) + " is out of range [" + to_text(min) + ", " + to_text(max) + "]");
  }
  return v;
}

std::vector<std::array<std::uint32_t, 3>> triangle_rows(const py::handle& o, const std::string& what,
                                                        std::size_t vertex_count) {
  const py::array any = py::array::ensure(o);
  if (!any) {
    PyErr_Clear();
    throw Error(what + ": expected an array of shape (M, 3) of vertex indices");
  }
  const char kind = any.dtype().kind();
  if (kind != 'i' && kind != 'u' && any.size() > 0) {
    throw Error(what + ": vertex indices must be integers; got dtype " + std::string(py::str(py::handle(any.dtype()))));
  }
  using Int64Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  Int64Array a;
  if (kind == 'u' && any.dtype().itemsize() == 8) {
    // uint64 beyond 2^63 would wrap to negative int64: check as unsigned first.
    const auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(any);
    for (py::ssize_t i = 0; i < u.size(); ++i) {
      if (u.data()[i] >= vertex_count) {
        throw Error(what + ": triangle " + std::to_string(i / 3) + " names vertex " + std::to_string(u.data()[i]) +
                    " of " + std::to_string(vertex_count));
      }
    }
  }
  a = Int64Array::ensure(any);
  if (!a || a.ndim() != 2 || a.shape(1) != 3) throw Error(what + ": expected an array of shape (M, 3) of vertex indices");
  std::vector<std::array<std::uint32_t, 3>> out(std::size_t(a.shape(0)));
  const std::int64_t* d = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int64_t v = d[3 * i + k];
      if (v < 0 || std::uint64_t(v) >= vertex_count) {
        throw Error(what + ": triangle " + std::to_string(i) + " names vertex " + std::to_string(v) + " of " +
                    std::to_string(vertex_count));
      }
      out[i][k] = std::uint32_t(v);
    }
  }
  return out;
}

bool callback_stops(const py::handle& result, const std::string& what) {
  if (result.is_none()) return false;
  if (PyBool_Check(result.ptr())) return result.ptr() == Py_True;
  const py::object np_bool = py::module_::import("numpy").attr("bool_");
  if (py::isinstance(result, np_bool)) return result.cast<bool>();
  throw py::type_error(what + ": the callback returned " + type_name(result) + "; expected None, False (go on) or True (stop)");
}

namespace {


std::string where(const std::string& source, const std::string& section, const std::string& key) {
  return source + ": " + section + "." + key;
}

bool to_node(const py::handle& v, toml::array& out, const std::string& at);

/// Inserts `v` under `key` into `table`; returns false for an unsupported type.
bool insert_value(toml::table& table, const std::string& key, const py::handle& v, const std::string& at) {
  if (PyBool_Check(v.ptr())) {
    table.insert_or_assign(key, v.cast<bool>());
  } else if (PyLong_Check(v.ptr()) || (PyIndex_Check(v.ptr()) && !PyFloat_Check(v.ptr()))) {
    long long n = PyLong_AsLongLong(py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr())).ptr());
    if (n == -1 && PyErr_Occurred()) {
      PyErr_Clear();
      throw Error(at + ": the integer does not fit in 64 bits");
    }
    table.insert_or_assign(key, static_cast<std::int64_t>(n));
  } else if (PyFloat_Check(v.ptr()) || py::isinstance<py::float_>(v)) {
    table.insert_or_assign(key, v.cast<double>());
  } else if (PyUnicode_Check(v.ptr())) {
    table.insert_or_assign(key, v.cast<std::string>());
  } else if (PyDict_Check(v.ptr())) {
    toml::table sub;
    for (auto [k, item] : v.cast<py::dict>()) {
      const std::string name = py::str(k);
      if (!insert_value(sub, name, item, at + "." + name)) throw Error(at + "." + name + ": unsupported value type");
    }
    table.insert_or_assign(key, std::move(sub));
  } else if (PyList_Check(v.ptr()) || PyTuple_Check(v.ptr())) {
    toml::array arr;
    for (const py::handle item : v) {
      if (!to_node(item, arr, at)) throw Error(at + ": unsupported value type in the list");
    }
    table.insert_or_assign(key, std::move(arr));
  } else {
    return false;
  }
  return true;
}

bool to_node(const py::handle& v, toml::array& out, const std::string& at) {
  toml::table holder;
  if (!insert_value(holder, "v", v, at)) return false;
  out.push_back(std::move(*holder.get("v")));
  return true;
}

}  // namespace

ParamOverrides kwargs_to_overrides(const py::dict& kwargs, const std::string& section, const std::string& source) {
  ParamOverrides out;
  out.source = source;
  for (auto [k, v] : kwargs) {
    const std::string key = py::str(k);
    if (v.is_none()) continue;  // None = the default
    const std::string at = where(source, section, key);
    if (PyBool_Check(v.ptr())) {
      out.set(key, v.cast<bool>());
    } else if (PyLong_Check(v.ptr()) || (PyIndex_Check(v.ptr()) && !PyFloat_Check(v.ptr()))) {
      const py::object n = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
      if (!n) throw py::error_already_set();
      int overflow = 0;
      const long long i = PyLong_AsLongLongAndOverflow(n.ptr(), &overflow);
      if (overflow == 0) {
        out.set(key, std::int64_t(i));
      } else {
        const unsigned long long u = overflow > 0 ? PyLong_AsUnsignedLongLong(n.ptr()) : 0;
        if (overflow < 0 || (u == static_cast<unsigned long long>(-1) && PyErr_Occurred())) {
          PyErr_Clear();
          throw Error(at + " = " + std::string(py::str(n)) + ": the integer does not fit in 64 bits");
        }
        out.set(key, std::uint64_t(u));
      }
    } else if (PyFloat_Check(v.ptr()) || py::isinstance<py::float_>(v)) {
      out.set(key, v.cast<double>());
    } else if (PyUnicode_Check(v.ptr())) {
      out.set(key, v.cast<std::string>());
    } else {
      throw Error(at + ": unsupported value type " + std::string(py::str(py::type::of(v).attr("__name__"))));
    }
  }
  return out;
}

toml::table kwargs_to_toml(const py::dict& kwargs, const std::string& section, const std::string& source) {
  toml::table inner;
  for (auto [k, v] : kwargs) {
    const std::string key = py::str(k);
    if (v.is_none()) continue;  // None = the default
    const std::string at = where(source, section, key);
    if (!insert_value(inner, key, v, at)) {
      throw Error(at + ": unsupported value type " + std::string(py::str(py::type::of(v).attr("__name__"))));
    }
  }
  toml::table root;
  root.insert_or_assign(section, std::move(inner));
  return root;
}

bool check_signals() { return PyErr_CheckSignals() == 0; }

}  // namespace chiaro::py_binding
