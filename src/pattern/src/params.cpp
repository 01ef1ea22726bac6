#include "chiaro/pattern/params.h"

#include <algorithm>
#include <sstream>
#include <initializer_list>
#include <string_view>

#include "chiaro/core/config.h"
#include "chiaro/core/error.h"
#include "chiaro/core/json_reader.h"

namespace chiaro {

namespace {

// (The arrays of namespace-scope initializer_lists live as long as the lists.)
const std::initializer_list<std::string_view> kOrients{"auto", "none"};
const std::initializer_list<std::string_view> kObjectives{"sharp", "soft"};

// One table of every parameter: name, member, range. Shared by TOML, JSON and validation.
template <class Visitor>
void visit_params(PatternParams& p, Visitor&& v) {
  v("width", p.width, 1, PatternParams::kMaxSize);
  v("height", p.height, 0, PatternParams::kMaxSize);
  v("seed", p.seed);
  v("cell", p.cell, 2, 512);
  v("lambda_create", p.lambda_create, 0.0, 1.0);
  v("lambda_increase", p.lambda_increase, 0.0, 1.0);
  v("lambda_reduce", p.lambda_reduce, -1.0, 0.0);
  v("lambda_delete", p.lambda_delete, -1.0, 0.0);
  v("candidates", p.candidates, 1, 1024);
  v("shape_size", p.shape_size, 1e-4, 1.0);
  v("scale_min", p.scale_min, 1e-3, 100.0);
  v("scale_max", p.scale_max, 1e-3, 100.0);
  v("scale_step", p.scale_step, 0.0, 10.0);
  v("adjust_fraction", p.adjust_fraction, 0.0, 1.0);
  v("tilt_max", p.tilt_max, 0.0, 90.0);
  v("orient", p.orient, kOrients);
  v("wrap", p.wrap);
  v("perturb_fraction", p.perturb_fraction, 0.0, 1.0);
  v("perturb_translate", p.perturb_translate, 0.0, 1.0);
  v("perturb_rotate", p.perturb_rotate, 0.0, 180.0);
  v("perturb_tilt", p.perturb_tilt, 0.0, 90.0);
  v("initial_instances", p.initial_instances, 0, 1000000);
  v("target_z", p.target_z, 0.0, 1.0);
  v("time_limit", p.time_limit, 0.0, 1e6);
  v("max_iterations", p.max_iterations, 0, 1000000000);
  v("objective", p.objective, kObjectives);
  v("merge", p.merge);
}

void range_check(const char* key, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    throw Error(std::string("pattern.") + key + " = " + to_text(v) + " is out of range [" + to_text(lo) + ", " + to_text(hi) + "]");
  }
}

}  // namespace

void PatternParams::validate() const {
  PatternParams copy = *this;
  struct {
    void operator()(const char* k, int& v, int lo, int hi) const { range_check(k, v, lo, hi); }
    void operator()(const char* k, double& v, double lo, double hi) const { range_check(k, v, lo, hi); }
    void operator()(const char*, std::uint64_t&) const {}
    void operator()(const char*, bool&) const {}
    void operator()(const char* k, std::string& v, std::initializer_list<std::string_view> allowed) const {
      if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
        std::string list;
        for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        throw Error(std::string("pattern.") + k + " = \"" + v + "\" is not one of: " + list);
      }
    }
  } check;
  visit_params(copy, check);
  if (!(-1.0 < lambda_delete && lambda_delete <= lambda_reduce && lambda_reduce <= 0.0 && 0.0 <= lambda_increase &&
        lambda_increase <= lambda_create && lambda_create < 1.0)) {
    throw Error("pattern thresholds must satisfy -1 < lambda_delete <= lambda_reduce <= 0 <= lambda_increase <= "
                "lambda_create < 1; got lambda_delete = " + to_text(lambda_delete) + ", lambda_reduce = " +
                to_text(lambda_reduce) + ", lambda_increase = " + to_text(lambda_increase) +
                ", lambda_create = " + to_text(lambda_create));
  }
  if (scale_min > scale_max) {
    throw Error("pattern.scale_min = " + to_text(scale_min) + " must not exceed pattern.scale_max = " + to_text(scale_max));
  }
}

void read_pattern_params(const toml::table& root, const std::string& file, PatternParams& params) {
  ConfigSection section(root["pattern"].as_table(), "pattern", file);
  struct {
    ConfigSection& s;
    void operator()(const char* k, int& v, int lo, int hi) const { s.read(k, v, lo, hi); }
    void operator()(const char* k, double& v, double lo, double hi) const { s.read(k, v, lo, hi); }
    void operator()(const char* k, std::uint64_t& v) const { s.read(k, v); }
    void operator()(const char* k, bool& v) const { s.read(k, v); }
    void operator()(const char* k, std::string& v, std::initializer_list<std::string_view> allowed) const { s.read(k, v, allowed); }
  } reader{section};
  visit_params(params, reader);
  section.finish();
  try {
    params.validate();
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
}

void to_json(nlohmann::json& j, const PatternParams& p) {
  j = nlohmann::json::object();
  PatternParams copy = p;
  struct {
    nlohmann::json& j;
    void operator()(const char* k, int& v, int, int) const { j[k] = v; }
    void operator()(const char* k, double& v, double, double) const { j[k] = v; }
    void operator()(const char* k, std::uint64_t& v) const { j[k] = v; }
    void operator()(const char* k, bool& v) const {
      if (!v || std::string_view(k) != "merge") j[k] = v;  // merge: only when not the default
    }
    void operator()(const char* k, std::string& v, std::initializer_list<std::string_view> allowed) const {
      if (v != *allowed.begin() || std::string_view(k) != "objective") j[k] = v;  // objective: only when not the default
    }
  } writer{j};
  visit_params(copy, writer);
}

void read_pattern_params(const JsonValue& value, PatternParams& params) {
  JsonObject object = value.object();
  struct {
    JsonObject& o;
    void operator()(const char* k, int& v, int lo, int hi) const { o.read(k, v, lo, hi); }
    void operator()(const char* k, double& v, double lo, double hi) const { o.read(k, v, lo, hi); }
    void operator()(const char* k, std::uint64_t& v) const { o.read(k, v); }
    void operator()(const char* k, bool& v) const { o.read(k, v); }
    void operator()(const char* k, std::string& v, std::initializer_list<std::string_view> allowed) const { o.read(k, v, allowed); }
  } reader{object};
  visit_params(params, reader);
  object.finish();
  try {
    params.validate();
  } catch (const Error& e) {
    value.fail(e.what());
  }
}

void from_json(const nlohmann::json& j, PatternParams& p) { read_pattern_params(JsonValue(j, "pattern parameters"), p); }

}  // namespace chiaro
