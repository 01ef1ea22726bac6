#include "chiaro/pattern/pattern_file.h"

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <utility>

#include <nlohmann/json.hpp>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/json_reader.h"

namespace chiaro {

using nlohmann::json;

std::string pattern_to_json(const Pattern& p, bool include_timing) {
  json j;
  j["format"] = "chiaro-pattern";
  j["version"] = p.weight.source.empty() ? 4 : Pattern::kVersion;  // 4: cell_size; 5: and a weight
  json shapes = json::array();
  for (const ElementalShape& s : p.shapes) {
    json js;
    js["source"] = s.source;
    js["hash"] = s.hash;
    json v = json::array();
    for (const Vec3& p3 : s.vertices) v.push_back({p3[0], p3[1], p3[2]});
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
    if (s.locked) ji["locked"] = true;
    inst.push_back(std::move(ji));
  }
  j["instances"] = std::move(inst);
  j["parameters"] = p.params;
  j["seed"] = p.params.seed;
  j["guide"] = {{"source", p.guide.source}, {"width", p.guide.width}, {"height", p.guide.height}, {"hash", p.guide.hash}};
  if (!p.weight.source.empty()) {
    j["weight"] = {{"source", p.weight.source}, {"width", p.weight.width}, {"height", p.weight.height}, {"hash", p.weight.hash}};
  }
  j["size"] = {{"width", p.params.width}, {"height", p.params.height}};
  json result = {{"z", p.z}, {"iterations", p.iterations}, {"stop_reason", p.stop_reason}};
  if (include_timing) result["elapsed_s"] = p.elapsed_s;
  j["result"] = std::move(result);
  if (!p.soften.is_null()) j["soften"] = p.soften;
  if (!p.view.is_null()) j["view"] = p.view;  // a shot fit's mask plane (version 4)
  if (!p.shot.painting.empty()) {  // and what it pulled back (ShotRecord)
    j["shot"] = {{"scene", p.shot.scene},       {"scene_hash", p.shot.scene_hash},
                 {"camera", p.shot.camera},     {"painting", p.shot.painting},
                 {"painting_hash", p.shot.painting_hash}, {"weight_hash", p.shot.weight_hash}};
  }
  return j.dump(1) + "\n";
}

namespace {

// Reads the document of a pattern file; every message names `source` and the JSON path.
Pattern read_pattern(const json& doc, const std::string& source) {
  const JsonValue root(doc, source);
  const auto not_a_pattern = [&]() {
    root.fail("not a chiaro pattern file (expected \"format\": \"chiaro-pattern\")");
  };
  if (!doc.is_object()) not_a_pattern();
  JsonObject top = root.object();
  const auto format = top.optional("format");
  if (!format || format->string() != "chiaro-pattern") not_a_pattern();
  const std::int64_t version = top.required("version").integer(std::numeric_limits<std::int64_t>::min(),
                                                                std::numeric_limits<std::int64_t>::max());
  if (version < Pattern::kMinVersion || version > Pattern::kVersion) {
    root.fail("version " + std::to_string(version) + " is not supported (this chiaro reads versions " +
              std::to_string(Pattern::kMinVersion) + " to " + std::to_string(Pattern::kVersion) + ")");
  }
  Pattern p;
  const JsonValue shapes = top.required("shapes");
  const std::size_t shape_count = shapes.array(1, Pattern::kMaxShapes);
  p.shapes.resize(shape_count);
  for (std::size_t i = 0; i < shape_count; ++i) {
    JsonObject js = shapes[i].object();
    ElementalShape& s = p.shapes[i];
    s.source = js.required("source").string();
    js.read("hash", s.hash);
    const JsonValue vertices = js.required("vertices");
    const std::size_t nv = vertices.array(1, Pattern::kMaxVertices);
    s.vertices.resize(nv);
    for (std::size_t k = 0; k < nv; ++k) {
      const JsonValue v = vertices[k];
      v.array(3, 3);
      // Written from floats, so the doubles convert back exactly.
      for (int c = 0; c < 3; ++c) s.vertices[k][c] = float(v[std::size_t(c)].number(-Pattern::kMaxCoordinate, Pattern::kMaxCoordinate));
    }
    const JsonValue triangles = js.required("triangles");
    const std::size_t nt = triangles.array(1, Pattern::kMaxTriangles);
    s.triangles.resize(nt);
    for (std::size_t k = 0; k < nt; ++k) {
      const JsonValue t = triangles[k];
      t.array(3, 3);
      for (std::size_t c = 0; c < 3; ++c) s.triangles[k][c] = std::uint32_t(t[c].integer(0, std::int64_t(nv) - 1));
    }
    js.finish();
  }
  const JsonValue instances = top.required("instances");
  const std::size_t instance_count = instances.array(0, Pattern::kMaxInstances);
  p.instances.resize(instance_count);
  constexpr double lo = -Pattern::kCentreMargin, hi = 1.0 + Pattern::kCentreMargin, rot = Pattern::kMaxRotation;
  for (std::size_t i = 0; i < instance_count; ++i) {
    JsonObject ji = instances[i].object();
    ShapeInstance& s = p.instances[i];
    s.shape = std::uint32_t(ji.required("shape").integer(0, std::int64_t(shape_count) - 1));
    s.x = ji.required("x").number(lo, hi);
    s.y = ji.required("y").number(lo, hi);
    s.rot_x = ji.required("rot_x").number(-rot, rot);
    s.rot_y = ji.required("rot_y").number(-rot, rot);
    s.rot_z = ji.required("rot_z").number(-rot, rot);
    s.scale = ji.required("scale").number(Pattern::kMinScale, Pattern::kMaxScale);
    ji.read("layer", s.layer, -1, Pattern::kMaxLayers - 1);
    ji.read("colour", s.colour, -1, Pattern::kMaxColours - 1);
    if (version >= 2) ji.read("locked", s.locked);  // version 1 has no "locked": finish() refuses it
    ji.finish();
  }
  read_pattern_params(top.required("parameters"), p.params, int(version));  // versions 1 to 3: cell, pixels
  // "seed" and "size" repeat parameters for a reader's convenience: an edit of one alone is refused.
  if (const auto seed = top.optional("seed")) {
    const std::uint64_t v = seed->unsigned_integer();
    if (v != p.params.seed) {
      throw Error(seed->where() + " = " + std::to_string(v) + " differs from parameters.seed = " + std::to_string(p.params.seed));
    }
  }
  if (const auto size = top.optional("size")) {
    JsonObject js = size->object();
    const std::initializer_list<std::pair<const char*, int>> sizes = {{"width", p.params.width}, {"height", p.params.height}};
    for (const auto& [key, want] : sizes) {
      const JsonValue v = js.required(key);
      const std::int64_t got = v.integer(0, PatternParams::kMaxSize);
      if (got != want) {
        throw Error(v.where() + " = " + std::to_string(got) + " differs from parameters." + key + " = " + std::to_string(want));
      }
    }
    js.finish();
  }
  JsonObject g = top.required("guide").object();
  p.guide.source = g.required("source").string();
  p.guide.width = int(g.required("width").integer(0, std::numeric_limits<int>::max()));
  p.guide.height = int(g.required("height").integer(0, std::numeric_limits<int>::max()));
  g.read("hash", p.guide.hash);
  g.finish();
  if (version >= 5) {  // versions 1 to 4 have no "weight": finish() refuses it
    if (const auto weight = top.optional("weight")) {
      JsonObject w = weight->object();
      const JsonValue path = w.required("source");
      p.weight.source = path.string();
      if (p.weight.source.empty()) path.fail("is empty (the weight map's path)");
      p.weight.width = int(w.required("width").integer(1, PatternParams::kMaxSize));
      p.weight.height = int(w.required("height").integer(1, PatternParams::kMaxSize));
      w.read("hash", p.weight.hash);
      w.finish();
    }
  }
  JsonObject r = top.required("result").object();
  p.z = r.required("z").number(0.0, 1.0);
  p.iterations = int(r.required("iterations").integer(0, std::numeric_limits<int>::max()));
  r.read("stop_reason", p.stop_reason);  // informational: how the run ended
  r.read("elapsed_s", p.elapsed_s, 0.0, 1e9);
  r.finish();
  if (version >= 3) {  // versions 1 and 2 have no "soften": finish() refuses it
    if (const auto soften = top.optional("soften")) {
      soften->object();  // an object (its keys are soften's to read)
      p.soften = soften->raw();
    }
  }
  if (version >= 4) {  // a shot fit's mask plane; older versions have none: finish() refuses it
    if (const auto view = top.optional("view")) {
      view->object();  // an object (its keys are the light-view file's to read)
      p.view = view->raw();
    }
    if (const auto shot = top.optional("shot")) {
      JsonObject sh = shot->object();
      const auto nonempty = [&](const char* key, std::string& out) {
        const JsonValue v = sh.required(key);
        out = v.string();
        if (out.empty()) v.fail("is empty");
      };
      nonempty("scene", p.shot.scene);
      sh.read("scene_hash", p.shot.scene_hash);
      nonempty("camera", p.shot.camera);
      nonempty("painting", p.shot.painting);
      sh.read("painting_hash", p.shot.painting_hash);
      sh.read("weight_hash", p.shot.weight_hash);
      sh.finish();
    }
  }
  top.finish();
  return p;
}

}  // namespace

Pattern pattern_from_json(const std::string& text, const std::string& source) {
  return read_pattern(parse_json(text, source), source);
}

void save_pattern(const std::string& path, const Pattern& pattern, bool include_timing) {
  write_text_file(path, pattern_to_json(pattern, include_timing));
}

Pattern load_pattern(const std::string& path) { return read_pattern(read_json_file(path), path); }

}  // namespace chiaro
