// chiaro Python module — the parameter registry: every scalar key of [pattern], [soften],
// [motion], [render] and [sun] as its library declares it (chiaro/core/parameters.h).
// python/chiaro/__init__.py turns these into chiaro.parameters() and the signatures of the
// calls that take the keys as keyword arguments.
#include <cmath>

#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/params.h"
#include "chiaro/render/scene.h"
#include "chiaro/soften/params.h"
#include "common.h"

namespace chiaro::py_binding {

namespace {

// The sections, in the order of docs/parameters.md.
const std::pair<const char*, std::span<const ParamSpec> (*)()> kSections[] = {
    {"pattern", &pattern_parameters}, {"soften", &soften_parameters}, {"motion", &motion_parameters},
    {"render", &render::render_parameters}, {"sun", &render::sun_parameters},
};

py::object json_value(const nlohmann::json& j) {
  if (j.is_null()) return py::none();
  if (j.is_boolean()) return py::bool_(j.get<bool>());
  if (j.is_number_unsigned()) return py::int_(j.get<std::uint64_t>());
  if (j.is_number_integer()) return py::int_(j.get<std::int64_t>());
  if (j.is_number_float()) return py::float_(j.get<double>());
  return py::str(j.get<std::string>());
}

py::object bound(double v) { return std::isinf(v) ? py::object(py::none()) : py::object(py::float_(v)); }

py::dict describe(const ParamSpec& s) {
  py::dict d;
  d["section"] = std::string(s.section);
  d["name"] = std::string(s.name);
  d["type"] = std::string(to_string(s.type));
  d["default"] = json_value(s.default_value);
  const bool numeric = s.type == ParamType::Int || s.type == ParamType::Double;
  d["min"] = numeric ? bound(s.range.min) : py::object(py::none());
  d["max"] = numeric ? bound(s.range.max) : py::object(py::none());
  d["min_open"] = numeric && s.range.min_open;
  d["max_open"] = numeric && s.range.max_open;
  py::list choices;
  for (std::string_view c : s.choices) choices.append(std::string(c));
  d["choices"] = py::tuple(choices);
  d["range"] = s.range_text();
  d["unit"] = std::string(s.unit);
  d["doc"] = std::string(s.doc);
  return d;
}

}  // namespace

void init_parameters(py::module_& m) {
  m.def(
      "_parameter_sections",
      [] {
        py::list out;
        for (const auto& [name, specs] : kSections) out.append(name);
        return py::tuple(out);
      },
      "The sections of the parameter registry, in the order of docs/parameters.md.");
  m.def(
      "_parameters",
      [](const std::string& section) {
        for (const auto& [name, specs] : kSections) {
          if (section != name) continue;
          py::list out;
          for (const ParamSpec& s : specs()) out.append(describe(s));
          return out;
        }
        std::string known;
        for (const auto& [name, specs] : kSections) known += (known.empty() ? "" : ", ") + std::string(name);
        throw Error("parameters: no section '" + section + "' (known: " + known + ")");
      },
      py::arg("section"), "The keys of one section as dicts (see chiaro.parameters).");
}

}  // namespace chiaro::py_binding
