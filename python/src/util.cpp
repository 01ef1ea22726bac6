// chiaro Python module — arrays <-> chiaro images, keyword arguments <-> TOML tables.
#include <Python.h>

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

Image array_to_image(const py::handle& object, const std::string& what) {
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
  image.pixels.assign(a.data(), a.data() + std::size_t(h) * std::size_t(w) * std::size_t(c));
  return image;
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
