#include "chiaro/soften/params.h"

#include <filesystem>
#include <sstream>

#include <toml++/toml.h>

#include "chiaro/core/config.h"
#include "chiaro/core/parameters_read.h"
#include "chiaro/core/error.h"

namespace chiaro {

namespace {

using SoftenTable = ParamTable<SoftenParams>;

// Every scalar key of [soften], declared once (docs/algorithms.md §2 explains the model);
// the arrays [[soften.layer]] and palette are read by hand below.
const SoftenTable& soften_table() {
  using T = SoftenTable;
  using R = ParamRange;
  static const T t(
      "soften",
      {
          T::real("plane_width", &SoftenParams::plane_width, R::above(0, 1e6), "world units",
                  "the mask plane's width (a scene's [sun] plane_width where a scene is given)"),
          T::real("sun_diameter", &SoftenParams::sun_diameter, R::above(0, kSunAngularDiameterMax), "degrees",
                  "the sun's angular diameter (a scene's [sun] angular_diameter where a scene is given)"),
          T::choice("assign", &SoftenParams::assign, {"random", "size"},
                    "how instances take layers: `random` by the layers' shares, `size` larger instances nearer"),
          T::choice("edge", &SoftenParams::edge, {"mirror", "open"},
                    "what the blur sees beyond the frame: `mirror` the canopy goes on, `open` sky"),
          T::by_hand("filter", ParamType::Text, "",
                     "a filter image instead of the disk (relative to the config file); \"\" = the anti-aliased disk"),
          T::boolean("tile", &SoftenParams::tile, "circular convolution: a seamlessly tileable mask"),
          T::by_hand("background", ParamType::Text, "#ffffff",
                     "colour mode: the colour where no instance is (black for a projector)"),
      });
  return t;
}

}  // namespace

const ParamTable<SoftenParams>& soften_parameter_table() { return soften_table(); }
std::span<const ParamSpec> soften_parameters() { return soften_table().specs(); }

void SoftenParams::validate() const {
  auto range = [](const std::string& key, double v, double lo, double hi, bool open_lo) {
    if (!(open_lo ? v > lo : v >= lo) || !(v <= hi)) {
      throw Error(key + " = " + to_text(v) + " is out of range " + (open_lo ? "(" : "[") + to_text(lo) + ", " + to_text(hi) + "]");
    }
  };
  soften_table().validate(*this);
  if (layers.empty() || int(layers.size()) > kMaxLayers) {
    throw Error("soften.layer: give 1 to 4 layers, not " + std::to_string(layers.size()));
  }
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const std::string at = "soften.layer[" + std::to_string(i) + "]";
    range(at + ".distance", layers[i].distance, 0.0, 1e6, false);
    range(at + ".share", layers[i].share, 0.0, 1e6, true);
  }
}

void read_soften_params(const toml::table& root, const std::string& file, SoftenParams& params) {
  const toml::table* table = root["soften"].as_table();
  ConfigSection s(table, "soften", file);
  soften_table().read(s, params);
  if (s.read("filter", params.filter) && !params.filter.empty()) {
    const std::filesystem::path p(params.filter);
    if (p.is_relative()) params.filter = (std::filesystem::path(file).parent_path() / p).string();
  }
  std::string background;
  if (s.read("background", background)) params.background = parse_colour(background, s.where("background"));
  if (table) {
    if (const toml::node* pal = table->get("palette")) {
      const toml::array* arr = pal->as_array();
      if (!arr) throw Error(s.where("palette") + ": expected a list of colours");
      params.palette.clear();
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const auto text = (*arr)[i].value<std::string>();
        const std::string what = s.where("palette") + "[" + std::to_string(i) + "]";
        if (!text) throw Error(what + ": expected a colour string \"#rrggbb\"");
        params.palette.push_back(parse_colour(*text, what));
      }
      if (params.palette.empty()) throw Error(s.where("palette") + ": the palette is empty");
    }
    if (const toml::node* layers = table->get("layer")) {
      const toml::array* arr = layers->as_array();
      if (!arr) throw Error(s.where("layer") + ": expected [[soften.layer]] tables");
      params.layers.clear();
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const toml::table* lt = (*arr)[i].as_table();
        const std::string name = "soften.layer[" + std::to_string(i) + "]";
        if (!lt) throw Error(file + ": " + name + ": expected a table");
        ConfigSection ls(lt, name, file);
        SoftenLayer layer;
        const bool has_distance = ls.read("distance", layer.distance, 0.0, 1e6);
        ls.read("share", layer.share, 1e-9, 1e6);
        ls.finish();  // an unknown key (a misspelt distance) first
        if (!has_distance) {
          throw Error(file + ": " + name + ".distance: missing (world units from the layer to the receiver)");
        }
        params.layers.push_back(layer);
      }
    }
  }
  s.mark_read("palette");  // read by hand above
  s.mark_read("layer");
  s.finish();
  try {
    params.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
}

nlohmann::json soften_params_json(const SoftenParams& params) {
  if (params.colour()) throw Error("soften: a palette (colour mode) cannot be recorded for the soft objective (grey only)");
  nlohmann::json j = {{"plane_width", params.plane_width}, {"sun_diameter", params.sun_diameter}, {"assign", params.assign},
                      {"edge", params.edge}, {"tile", params.tile}};
  if (!params.filter.empty()) j["filter"] = params.filter;
  nlohmann::json layers = nlohmann::json::array();
  for (const SoftenLayer& l : params.layers) layers.push_back({{"distance", l.distance}, {"share", l.share}});
  j["layer"] = std::move(layers);
  return j;
}

void read_soften_params(const JsonValue& value, SoftenParams& params) {
  JsonObject o = value.object();
  soften_table().read(o, params);
  o.read("filter", params.filter);
  if (const auto layers = o.optional("layer")) {
    const std::size_t n = layers->array(1, SoftenParams::kMaxLayers);
    params.layers.clear();
    for (std::size_t i = 0; i < n; ++i) {
      JsonObject lo = (*layers)[i].object();
      SoftenLayer layer;
      lo.read("distance", layer.distance, 0.0, 1e6);
      lo.read("share", layer.share, 1e-9, 1e6);
      lo.finish();
      params.layers.push_back(layer);
    }
  }
  o.finish();
  try {
    params.validate();
  } catch (const Error& e) {
    value.fail(e.what());
  }
}

std::string soften_difference(const SoftenParams& a, const SoftenParams& b) {
  auto num = [](const std::string& key, double x, double y) {
    return x == y ? std::string() : "soften." + key + " = " + to_text(x) + " / " + to_text(y);
  };
  std::string d;
  if (!(d = num("plane_width", a.plane_width, b.plane_width)).empty()) return d;
  if (!(d = num("sun_diameter", a.sun_diameter, b.sun_diameter)).empty()) return d;
  if (a.edge != b.edge) return "soften.edge = \"" + a.edge + "\" / \"" + b.edge + "\"";
  if (a.tile != b.tile) return std::string("soften.tile = ") + (a.tile ? "true" : "false") + " / " + (b.tile ? "true" : "false");
  if (a.filter != b.filter) return "soften.filter = \"" + a.filter + "\" / \"" + b.filter + "\"";
  if (a.colour() != b.colour()) return std::string("soften.palette: ") + (a.colour() ? "colour" : "grey") + " / " + (b.colour() ? "colour" : "grey");
  if (a.layers.size() != b.layers.size()) {
    return "soften.layer: " + std::to_string(a.layers.size()) + " / " + std::to_string(b.layers.size()) + " layers";
  }
  for (std::size_t i = 0; i < a.layers.size(); ++i) {
    const std::string at = "layer[" + std::to_string(i) + "].";
    if (!(d = num(at + "distance", a.layers[i].distance, b.layers[i].distance)).empty()) return d;
    if (!(d = num(at + "share", a.layers[i].share, b.layers[i].share)).empty()) return d;
  }
  return {};
}

SunSetup read_scene_sun_setup(const std::string& scene_file) {
  const toml::table root = parse_config_file(scene_file);
  SunSetup setup;
  setup.file = scene_file;
  const toml::node* sun = root.get("sun");
  if (sun && !sun->is_table()) {
    throw Error(scene_file + ":" + std::to_string(sun->source().begin.line) + ": 'sun' must be a table [sun]");
  }
  ConfigSection s(sun ? sun->as_table() : nullptr, "sun", scene_file);
  s.read("angular_diameter", setup.sun_diameter, 0.0, kSunAngularDiameterMax);  // the scene reader's range
  if (s.read("plane_width", setup.plane_width, 0.0, 1e6) && !(setup.plane_width > 0.0)) {
    throw Error(s.where("plane_width") + " = " + to_text(setup.plane_width) + " must be > 0");
  }
  return setup;  // no finish(): the other [sun] keys are the renderer's
}

void use_scene_sun_setup(SoftenParams& params, const SunSetup& scene, const toml::table* config,
                         const std::string& config_file) {
  const toml::table* soften = config ? (*config)["soften"].as_table() : nullptr;
  auto check = [&](const char* soften_key, const char* sun_key, double scene_value) {
    const toml::node* n = soften ? soften->get(soften_key) : nullptr;
    if (!n) return;
    const double given = n->value<double>().value_or(scene_value);  // its type was checked by read_soften_params
    if (float(given) != float(scene_value)) {
      throw Error(config_file + ":" + std::to_string(n->source().begin.line) + ": soften." + soften_key + " = " +
                  to_text(given) + " disagrees with " + scene.file + ": sun." + sun_key + " = " + to_text(scene_value) +
                  ": the scene is the source of both; remove soften." + soften_key + " or make them agree");
    }
  };
  check("sun_diameter", "angular_diameter", scene.sun_diameter);
  check("plane_width", "plane_width", scene.plane_width);
  if (!(scene.sun_diameter > 0.0)) {
    throw Error(scene.file + ": sun.angular_diameter = 0: a point sun casts hard shadows, there is no blur to soften a "
                "mask with (give the sun a diameter, e.g. 0.53)");
  }
  params.sun_diameter = scene.sun_diameter;
  params.plane_width = scene.plane_width;
  params.validate();
}

void use_recorded_plane(SoftenParams& params, const nlohmann::json& view, const std::string& source) {
  if (view.is_null()) return;
  const auto width = view.is_object() ? view.find("width") : view.end();
  if (width == view.end() || !width->is_number() || !(width->get<double>() > 0.0) || !(width->get<double>() <= 1e6)) {
    throw Error(source + ": view.width must be a number in (0, 1e6] (the width of the mask plane the pattern was fitted on)");
  }
  params.plane_width = width->get<double>();
  params.validate();
}

SoftenParams soften_setup(const SoftenSetupInputs& in) {
  SoftenParams params;
  if (in.recorded && !in.recorded->is_null()) {
    const nlohmann::json doc = {{"soften", *in.recorded}};  // so that messages name the path "soften.key"
    const JsonValue root(doc, in.recorded_file);
    JsonObject top = root.object();
    read_soften_params(top.required("soften"), params);
  }
  if (in.config) read_soften_params(*in.config, in.config_file, params);
  if (in.overrides) read_soften_params(*in.overrides, in.overrides_source, params);
  if (!in.scene_file.empty()) {
    const SunSetup scene = read_scene_sun_setup(in.scene_file);
    use_scene_sun_setup(params, scene, in.config, in.config_file);
    if (in.overrides) use_scene_sun_setup(params, scene, in.overrides, in.overrides_source);
  }
  if (in.recorded_view) use_recorded_plane(params, *in.recorded_view, in.recorded_file);
  return params;
}

SoftenSetupInputs ProjectConfig::soften_inputs() const {
  SoftenSetupInputs in;
  in.config = table();
  if (in.config) in.config_file = file;
  return in;
}

ProjectConfig project_config(toml::table root, const std::string& file) {
  require_known_sections(root, file, {"pattern", "soften", "motion"});
  return ProjectConfig{file, std::make_shared<const toml::table>(std::move(root))};
}

ProjectConfig open_project_config(const std::string& file) {
  if (file.empty()) return {};
  return project_config(parse_config_file(file), file);
}

}  // namespace chiaro
