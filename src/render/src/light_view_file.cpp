#include "chiaro/render/light_view_file.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/json_reader.h"

namespace chiaro::render {

namespace {

nlohmann::json vec_json(Vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

Vec3 read_vec(const JsonValue& v, bool unit) {
  v.array(3, 3);
  const Vec3 out{float(v[0].number(-1e30, 1e30)), float(v[1].number(-1e30, 1e30)), float(v[2].number(-1e30, 1e30))};
  if (unit && !(std::abs(length(out) - 1.0f) <= 1e-3f)) {
    v.fail("expected a unit vector, got one of length " + to_text(length(out)));
  }
  return out;
}

std::string note_text() {
  return std::string(kLightViewNote) + " centre + right*((x+0.5)/W-0.5)*width + up*(0.5-(y+0.5)/H)*height";
}

}  // namespace

std::string light_view_to_json(const LightViewFile& view) {
  nlohmann::json j;
  j["version"] = LightViewFile::kVersion;
  j["scene"] = view.scene;
  j["image"] = view.image;
  j["pixels"] = {view.pixels_width, view.pixels_height};
  j["centre"] = vec_json(view.frame.centre);
  j["right"] = vec_json(view.frame.right);
  j["up"] = vec_json(view.frame.up);
  j["sun_direction"] = vec_json(-view.frame.forward);
  j["width"] = view.frame.width;
  j["height"] = view.frame.height;
  j["mask"] = view.mask.empty() ? nlohmann::json() : nlohmann::json(view.mask);
  j["note"] = note_text();
  return j.dump(2) + "\n";
}

LightViewFile light_view_from_json(const std::string& text, const std::string& source) {
  const nlohmann::json doc = parse_json(text, source);
  const JsonValue root(doc, source);
  JsonObject o = root.object();
  LightViewFile v;
  const JsonValue version = o.required("version");
  if (version.integer(1, 1000000) != LightViewFile::kVersion) {
    version.fail("version " + std::to_string(version.integer(1, 1000000)) + " is not supported (this chiaro reads " +
                 std::to_string(LightViewFile::kVersion) + ")");
  }
  v.scene = o.required("scene").string();
  v.image = o.required("image").string();
  const JsonValue pixels = o.required("pixels");
  pixels.array(2, 2);
  v.pixels_width = int(pixels[0].integer(1, LightViewFile::kMaxPixels));
  v.pixels_height = int(pixels[1].integer(1, LightViewFile::kMaxPixels));
  v.frame.centre = read_vec(o.required("centre"), false);
  v.frame.right = read_vec(o.required("right"), true);
  v.frame.up = read_vec(o.required("up"), true);
  v.frame.forward = -read_vec(o.required("sun_direction"), true);
  v.frame.width = float(o.required("width").number(1e-30, 1e30));
  v.frame.height = float(o.required("height").number(1e-30, 1e30));
  const JsonValue mask = o.required("mask");
  if (!mask.raw().is_null()) v.mask = mask.string();
  const JsonValue note = o.required("note");
  if (note.string().rfind(kLightViewNote, 0) != 0) note.fail("expected the note \"" + note_text() + "\"");
  o.finish();
  return v;
}

void save_light_view(const std::string& path, const LightViewFile& view) { write_text_file(path, light_view_to_json(view)); }

LightViewFile load_light_view(const std::string& path) {
  return light_view_from_json(read_text_file(path), path);
}

bool is_light_view_file(const std::string& path) {
  try {
    const nlohmann::json j = nlohmann::json::parse(read_text_file(path));
    return j.is_object() && j.contains("centre") && j.contains("note") && j["note"].is_string() &&
           j["note"].get<std::string>().rfind(kLightViewNote, 0) == 0;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace chiaro::render
