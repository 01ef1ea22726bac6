#include "chiaro/render/paint.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "chiaro/material/hsv.h"

namespace chiaro::render {

namespace {

using nlohmann::json;

const char* mode_name(BrushMode m) {
  return m == BrushMode::Increase ? "increase" : m == BrushMode::Decrease ? "decrease" : "restore";
}

float number(const json& j, const std::string& where, double lo, double hi) {
  if (!j.is_number()) throw Error(where + ": expected a number");
  const double v = j.get<double>();
  if (!(v >= lo && v <= hi)) {
    throw Error(where + " = " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return float(v);
}

}  // namespace

std::vector<Stroke> load_strokes(const std::string& path) {
  const std::string text = read_text_file(path);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!root.is_object() || root.value("format", std::string()) != "chiaro-strokes") {
    throw Error(path + ": not a chiaro stroke file (expected \"format\": \"chiaro-strokes\")");
  }
  if (!root.contains("version") || root["version"] != 1) {
    throw Error(path + ": unsupported stroke file version " + (root.contains("version") ? root["version"].dump() : "(none)") +
                " (this chiaro reads version 1)");
  }
  for (const auto& [key, value] : root.items()) {
    if (key != "format" && key != "version" && key != "strokes") throw Error(path + ": unknown key '" + key + "'");
  }
  if (!root.contains("strokes") || !root["strokes"].is_array()) throw Error(path + ": \"strokes\" must be a list");
  std::vector<Stroke> strokes;
  for (std::size_t i = 0; i < root["strokes"].size(); ++i) {
    const json& j = root["strokes"][i];
    const std::string at = path + ": strokes[" + std::to_string(i) + "]";
    if (!j.is_object()) throw Error(at + ": expected an object");
    Stroke s;
    for (const auto& [key, value] : j.items()) {
      const std::string w = at + "." + key;
      if (key == "camera") {
        if (!value.is_string() || value.get<std::string>().empty()) throw Error(w + ": expected a camera name");
        s.camera = value.get<std::string>();
      } else if (key == "size") {
        if (!value.is_array() || value.size() != 2 || !value[0].is_number_integer() || !value[1].is_number_integer() ||
            value[0].get<int>() < 1 || value[1].get<int>() < 1) {
          throw Error(w + ": expected [width, height] in pixels");
        }
        s.width = value[0].get<int>();
        s.height = value[1].get<int>();
      } else if (key == "mode") {
        if (!value.is_string()) throw Error(w + ": expected increase, decrease or restore");
        s.mode = parse_brush_mode(value.get<std::string>(), w);
      } else if (key == "radius") {
        s.radius = number(value, w, 0, 1e6);
        if (!(s.radius > 0)) throw Error(w + ": must be positive");
      } else if (key == "amount") {
        s.amount = number(value, w, 0, 1);
      } else if (key == "alpha") {
        s.alpha = number(value, w, 0, 1);
      } else if (key == "path") {
        if (!value.is_array() || value.empty()) throw Error(w + ": expected a non-empty list of [x, y] positions");
        for (std::size_t k = 0; k < value.size(); ++k) {
          const json& p = value[k];
          if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
            throw Error(w + "[" + std::to_string(k) + "]: expected [x, y]");
          }
          const float x = p[0].get<float>(), y = p[1].get<float>();
          if (!std::isfinite(x) || !std::isfinite(y)) throw Error(w + "[" + std::to_string(k) + "]: not finite");
          s.path.push_back({x, y});
        }
      } else {
        throw Error(at + ": unknown key '" + key + "'");
      }
    }
    if (s.camera.empty()) throw Error(at + ": \"camera\" is missing");
    if (s.path.empty()) throw Error(at + ": \"path\" is missing");
    strokes.push_back(std::move(s));
  }
  return strokes;
}

void save_strokes(const std::string& path, const std::vector<Stroke>& strokes) {
  json root;
  root["format"] = "chiaro-strokes";
  root["version"] = 1;
  root["strokes"] = json::array();
  for (const Stroke& s : strokes) {
    json j;
    j["camera"] = s.camera;
    if (s.width > 0) j["size"] = {s.width, s.height};
    j["mode"] = mode_name(s.mode);
    j["radius"] = s.radius;
    j["amount"] = s.amount;
    j["alpha"] = s.alpha;
    j["path"] = json::array();
    for (const auto& p : s.path) j["path"].push_back({p[0], p[1]});
    root["strokes"].push_back(j);
  }
  write_text_file(path, root.dump(1) + "\n");
}

std::size_t interpolative_object(const Scene& scene, const std::string& name) {
  std::vector<std::size_t> found;
  std::string list;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (!scene.objects[i].material.interpolative) continue;
    found.push_back(i);
    list += (list.empty() ? "" : ", ") + scene.objects[i].name;
    if (!name.empty() && scene.objects[i].name == name) return i;
  }
  if (!name.empty()) {
    for (const auto& o : scene.objects) {
      if (o.name == name) throw Error("object '" + name + "' does not have the interpolative material (those that do: " + (list.empty() ? "none" : list) + ")");
    }
    throw Error("scene '" + scene.path + "' has no object named '" + name + "'");
  }
  if (found.empty()) throw Error("scene '" + scene.path + "' has no object with the interpolative material");
  if (found.size() > 1) throw Error("scene '" + scene.path + "' has several interpolative objects (" + list + "): choose one with --object");
  return found.front();
}

PaintResult paint_strokes(Renderer& renderer, Scene& scene, std::size_t object, const std::vector<Stroke>& strokes) {
  if (object >= scene.objects.size() || !scene.objects[object].material.interpolative) {
    throw Error("paint: object " + std::to_string(object) + " does not have the interpolative material");
  }
  InterpolativeMaterial& im = *scene.objects[object].material.interpolative;
  if (!im.initialised) renderer.initialise_brightness(nullptr);
  PaintResult result;
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    const Stroke& s = strokes[i];
    const Camera* cam = nullptr;
    try {
      cam = &scene.camera(s.camera);
    } catch (const Error& e) {
      throw Error("strokes[" + std::to_string(i) + "]: " + e.what());
    }
    const int w = s.width > 0 ? s.width : scene.render.width, h = s.height > 0 ? s.height : scene.render.height;
    const View view = camera_view(*cam, w, h);
    for (const auto& p : s.path) {
      const Renderer::Pick hit = renderer.pick(view, w, h, p[0], p[1]);
      if (!hit.hit || hit.object != object) {
        ++result.missed;
        continue;
      }
      ++result.dabs;
      result.samples_changed += apply_dab(im.samples, im.defaults.values(), {hit.position.x, hit.position.y, hit.position.z},
                                          s.radius, s.mode, s.amount, s.alpha);
    }
  }
  return result;
}

std::size_t hsv_adjust_render(Image& aovs, float threshold, float percent) {
  CHIARO_CHECK_OP(aovs.channels, ==, int(kAovChannels));
  const std::size_t n = std::size_t(aovs.width) * aovs.height;
  Image colour(aovs.width, aovs.height, 3), s(aovs.width, aovs.height, 1);
  for (std::size_t p = 0; p < n; ++p) {
    const float* px = &aovs.pixels[p * kAovChannels];
    for (int k = 0; k < 3; ++k) colour.pixels[p * 3 + k] = linear_to_srgb(px[kBeauty + k]);
    const float cov = px[kBrightnessCoverage];
    s.pixels[p] = cov > 0 ? px[kBrightness] / cov : 0.0f;
  }
  const Image before = colour;
  hsv_adjust(colour, s, threshold, percent);
  std::size_t changed = 0;
  for (std::size_t p = 0; p < n; ++p) {
    float* px = &aovs.pixels[p * kAovChannels];
    const float cov = px[kBrightnessCoverage];
    if (!(cov > 0)) continue;
    bool moved = false;
    for (int k = 0; k < 3; ++k) {
      const float a = before.pixels[p * 3 + k], b = colour.pixels[p * 3 + k];
      if (a == b) continue;
      moved = true;
      px[kBeauty + k] = srgb_to_linear(a + cov * (b - a));
    }
    changed += moved;
  }
  return changed;
}

}  // namespace chiaro::render
