#include "chiaro/render/paint.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include <nlohmann/json.hpp>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/colour.h"
#include "chiaro/core/error.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/material/hsv.h"

namespace chiaro::render {

namespace {

using nlohmann::json;

const char* mode_name(BrushMode m) {
  return m == BrushMode::Increase ? "increase" : m == BrushMode::Decrease ? "decrease" : "restore";
}

}  // namespace

namespace {

std::vector<Stroke> strokes_of(const json& doc, const std::string& path) {
  const JsonValue root(doc, path);
  const auto not_strokes = [&]() { root.fail("not a chiaro stroke file (expected \"format\": \"chiaro-strokes\")"); };
  if (!doc.is_object()) not_strokes();
  JsonObject top = root.object();
  const auto format = top.optional("format");
  if (!format || format->string() != "chiaro-strokes") not_strokes();
  const std::int64_t version = top.required("version").integer(std::numeric_limits<std::int64_t>::min(),
                                                                std::numeric_limits<std::int64_t>::max());
  if (version != 1) root.fail("unsupported stroke file version " + std::to_string(version) + " (this chiaro reads version 1)");
  const JsonValue list = top.required("strokes");
  const std::size_t n = list.array(0, kMaxStrokes);
  top.finish();
  std::vector<Stroke> strokes(n);
  for (std::size_t i = 0; i < n; ++i) {
    JsonObject j = list[i].object();
    Stroke& s = strokes[i];
    if (const auto camera = j.optional("camera")) {
      s.camera = camera->string();
      if (s.camera.empty()) camera->fail("expected a camera name");
    }
    if (const auto size = j.optional("size")) {
      size->array(2, 2);
      s.width = int((*size)[0].integer(1, kMaxStrokeImageSide));
      s.height = int((*size)[1].integer(1, kMaxStrokeImageSide));
    }
    if (const auto mode = j.optional("mode")) s.mode = parse_brush_mode(mode->string({"increase", "decrease", "restore"}), mode->where());
    if (const auto radius = j.optional("radius")) {
      s.radius = float(radius->number(0, 1e6));
      if (!(s.radius > 0)) throw Error(radius->where() + " = " + to_text(s.radius) + " must be positive");
    }
    if (const auto amount = j.optional("amount")) s.amount = float(amount->number(0, 1));
    if (const auto alpha = j.optional("alpha")) s.alpha = float(alpha->number(0, 1));
    if (const auto falloff = j.optional("falloff"))
      s.falloff = parse_brush_falloff(falloff->string({"smooth", "linear", "constant"}), falloff->where());
    if (const auto positions = j.optional("path")) {
      const std::size_t count = positions->array(1, kMaxStrokePositions);
      s.path.resize(count);
      for (std::size_t k = 0; k < count; ++k) {
        const JsonValue p = (*positions)[k];
        p.array(2, 2);
        s.path[k] = {float(p[0].number(-kMaxStrokePosition, kMaxStrokePosition)),
                     float(p[1].number(-kMaxStrokePosition, kMaxStrokePosition))};
      }
    }
    j.finish();
    if (s.camera.empty()) list[i].fail("\"camera\" is missing");
    if (s.path.empty()) list[i].fail("\"path\" is missing");
  }
  return strokes;
}

}  // namespace

std::vector<Stroke> load_strokes(const std::string& path) { return strokes_of(read_json_file(path), path); }

std::vector<Stroke> parse_strokes(const std::string& text, const std::string& file) {
  return strokes_of(parse_json(text, file), file);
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
    if (s.falloff != BrushFalloff::Smooth) j["falloff"] = brush_falloff_name(s.falloff);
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
  if (found.size() > 1) throw Error("scene '" + scene.path + "' has several interpolative objects (" + list + "): choose one by name (object)");
  return found.front();
}

PaintResult paint_strokes(Renderer& renderer, Scene& scene, std::size_t object, const std::vector<Stroke>& strokes,
                          const LightMask* mask) {
  if (object >= scene.objects.size() || !scene.objects[object].material.interpolative) {
    throw Error("paint: object " + std::to_string(object) + " does not have the interpolative material");
  }
  InterpolativeMaterial& im = *scene.objects[object].material.interpolative;
  for (std::size_t i = 0; i < strokes.size(); ++i) {  // every camera exists before any change
    try {
      (void)scene.camera(strokes[i].camera);
    } catch (const Error& e) {
      throw Error("strokes[" + std::to_string(i) + "]: " + e.what());
    }
  }
  const std::vector<float>& defaults = renderer.default_brightness(object, mask);
  if (!im.has_edits) {  // the edits start at f_s
    im.samples.set_values(defaults);
    im.has_edits = true;
  }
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
      result.samples_changed += apply_dab(im.samples, defaults, {hit.position.x, hit.position.y, hit.position.z},
                                          s.radius, s.mode, s.amount, s.alpha, s.falloff);
    }
  }
  return result;
}

std::size_t hsv_adjust_render(Image& aovs, float threshold, float percent) {
  const int beauty = channel_index(aovs, "beauty.R"), sy = channel_index(aovs, "s.Y"), sa = channel_index(aovs, "s.A");
  if (beauty < 0 || sy < 0 || sa < 0) {
    throw Error("the HSV step needs the beauty and s AOVs of a render (RenderOptions::aovs)");
  }
  const std::size_t n = std::size_t(aovs.width) * aovs.height, stride = std::size_t(aovs.channels);
  Image colour(aovs.width, aovs.height, 3), s(aovs.width, aovs.height, 1);
  for (std::size_t p = 0; p < n; ++p) {
    const float* px = &aovs.pixels[p * stride];
    for (int k = 0; k < 3; ++k) colour.pixels[p * 3 + k] = linear_to_srgb(px[beauty + k]);
    const float cov = px[sa];
    s.pixels[p] = cov > 0 ? px[sy] / cov : 0.0f;
  }
  const Image before = colour;
  hsv_adjust(colour, s, threshold, percent);
  std::size_t changed = 0;
  for (std::size_t p = 0; p < n; ++p) {
    float* px = &aovs.pixels[p * stride];
    const float cov = px[sa];
    if (!(cov > 0)) continue;
    bool moved = false;
    for (int k = 0; k < 3; ++k) {
      const float a = before.pixels[p * 3 + k], b = colour.pixels[p * 3 + k];
      if (a == b) continue;
      moved = true;
      px[beauty + k] = srgb_to_linear(a + cov * (b - a));
    }
    changed += moved;
  }
  return changed;
}

}  // namespace chiaro::render
