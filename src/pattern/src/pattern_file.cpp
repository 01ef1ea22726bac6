#include "chiaro/pattern/pattern_file.h"

#include <nlohmann/json.hpp>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"

namespace chiaro {

using nlohmann::json;

std::string pattern_to_json(const Pattern& p, bool include_timing) {
  json j;
  j["format"] = "chiaro-pattern";
  j["version"] = Pattern::kVersion;
  json shapes = json::array();
  for (const ElementalShape& s : p.shapes) {
    json js;
    js["source"] = s.source;
    js["hash"] = s.hash;
    json v = json::array();
    for (const Vec3f& p3 : s.vertices) v.push_back({p3[0], p3[1], p3[2]});
    js["vertices"] = std::move(v);
    json t = json::array();
    for (const auto& tri : s.triangles) t.push_back({tri[0], tri[1], tri[2]});
    js["triangles"] = std::move(t);
    shapes.push_back(std::move(js));
  }
  j["shapes"] = std::move(shapes);
  json inst = json::array();
  for (const ShapeInstance& s : p.instances) {
    json ji = {{"shape", s.shape}, {"x", s.x}, {"y", s.y}, {"rot_x", s.rot_x}, {"rot_y", s.rot_y},
               {"rot_z", s.rot_z}, {"scale", s.scale}};
    if (s.layer >= 0) ji["layer"] = s.layer;
    if (s.colour >= 0) ji["colour"] = s.colour;
    inst.push_back(std::move(ji));
  }
  j["instances"] = std::move(inst);
  j["parameters"] = p.params;
  j["seed"] = p.params.seed;
  j["guide"] = {{"source", p.guide.source}, {"width", p.guide.width}, {"height", p.guide.height}, {"hash", p.guide.hash}};
  j["size"] = {{"width", p.params.width}, {"height", p.params.height}};
  json result = {{"z", p.z}, {"iterations", p.iterations}, {"stop_reason", p.stop_reason}};
  if (include_timing) result["elapsed_s"] = p.elapsed_s;
  j["result"] = std::move(result);
  return j.dump(1) + "\n";
}

Pattern pattern_from_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error("cannot read pattern '" + source + "': " + e.what());
  }
  Pattern p;
  try {
    if (!j.is_object() || j.value("format", "") != "chiaro-pattern") {
      throw Error("cannot read pattern '" + source + "': not a chiaro pattern file");
    }
    const int version = j.at("version").get<int>();
    if (version != Pattern::kVersion) {
      throw Error("cannot read pattern '" + source + "': version " + std::to_string(version) +
                  " is not supported (this chiaro reads version " + std::to_string(Pattern::kVersion) + ")");
    }
    for (const json& js : j.at("shapes")) {
      ElementalShape s;
      s.source = js.at("source").get<std::string>();
      s.hash = js.value("hash", "");
      for (const json& v : js.at("vertices")) s.vertices.push_back({v.at(0).get<float>(), v.at(1).get<float>(), v.at(2).get<float>()});
      for (const json& t : js.at("triangles")) {
        std::array<std::uint32_t, 3> tri{t.at(0).get<std::uint32_t>(), t.at(1).get<std::uint32_t>(), t.at(2).get<std::uint32_t>()};
        for (auto idx : tri) {
          if (idx >= s.vertices.size()) throw Error("cannot read pattern '" + source + "': triangle index out of range");
        }
        s.triangles.push_back(tri);
      }
      p.shapes.push_back(std::move(s));
    }
    if (p.shapes.empty()) throw Error("cannot read pattern '" + source + "': no shapes");
    for (const json& ji : j.at("instances")) {
      ShapeInstance s;
      s.shape = ji.at("shape").get<std::uint32_t>();
      if (s.shape >= p.shapes.size()) throw Error("cannot read pattern '" + source + "': instance shape index out of range");
      s.x = ji.at("x").get<double>();
      s.y = ji.at("y").get<double>();
      s.rot_x = ji.at("rot_x").get<double>();
      s.rot_y = ji.at("rot_y").get<double>();
      s.rot_z = ji.at("rot_z").get<double>();
      s.scale = ji.at("scale").get<double>();
      s.layer = ji.value("layer", -1);
      s.colour = ji.value("colour", -1);
      if (s.layer < -1 || s.colour < -1) throw Error("cannot read pattern '" + source + "': negative layer or colour");
      p.instances.push_back(s);
    }
    try {
      p.params = j.at("parameters").get<PatternParams>();
    } catch (const Error& e) {
      throw Error("cannot read pattern '" + source + "': " + e.what());
    }
    const json& g = j.at("guide");
    p.guide = {g.at("source").get<std::string>(), g.at("width").get<int>(), g.at("height").get<int>(),
               g.value("hash", "")};
    const json& r = j.at("result");
    p.z = r.at("z").get<double>();
    p.iterations = r.at("iterations").get<int>();
    p.stop_reason = r.value("stop_reason", "");
    p.elapsed_s = r.value("elapsed_s", 0.0);
  } catch (const json::exception& e) {
    throw Error("cannot read pattern '" + source + "': " + e.what());
  }
  return p;
}

void save_pattern(const std::string& path, const Pattern& pattern, bool include_timing) {
  write_text_file(path, pattern_to_json(pattern, include_timing));
}

Pattern load_pattern(const std::string& path) { return pattern_from_json(read_text_file(path), path); }

}  // namespace chiaro
