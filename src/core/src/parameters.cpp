#include "chiaro/core/parameters.h"

#include <cmath>
#include <cstdio>

namespace chiaro {

namespace {

std::string end_text(double v, bool integer) {
  if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
  if (integer && std::abs(v) < 1e18) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
    return buf;
  }
  return to_text(v);
}

/// A markdown cell: '|' escaped.
std::string cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string ParamRange::text(bool integer) const {
  return std::string(min_open ? "(" : "[") + end_text(min, integer) + ", " + end_text(max, integer) + (max_open ? ")" : "]");
}

std::string_view to_string(ParamType type) {
  switch (type) {
    case ParamType::Int: return "int";
    case ParamType::Seed: return "seed";
    case ParamType::Double: return "float";
    case ParamType::Bool: return "bool";
    case ParamType::Choice: return "choice";
    case ParamType::Text: return "text";
  }
  return "?";
}

std::string ParamSpec::range_text() const {
  switch (type) {
    case ParamType::Int: return range.text(true);
    case ParamType::Double: return range.text(false);
    case ParamType::Seed: return ">= 0";
    case ParamType::Choice: {
      std::string out;
      for (std::string_view c : choices) out += (out.empty() ? "" : " | ") + std::string(c);
      return out;
    }
    case ParamType::Bool: return "true | false";
    case ParamType::Text: return "";
  }
  return "";
}

std::string ParamSpec::value_text(const nlohmann::json& v) {
  if (v.is_number_float()) return to_text(v.get<double>());
  if (v.is_null()) return "";
  return v.dump();
}

std::string parameters_markdown(std::span<const ParamSpec> specs) {
  std::string out = "| key | default | range | unit | meaning |\n|---|---|---|---|---|\n";
  for (const ParamSpec& s : specs) {
    const std::string range = s.range_text();
    out += "| `" + std::string(s.name) + "` | " + cell(ParamSpec::value_text(s.default_value)) + " | " +
           (range.empty() ? "" : "`" + cell(range) + "`") + " | " + cell(s.unit) + " | " + cell(s.doc) + " |\n";
  }
  return out;
}

std::string regenerate_parameter_tables(const std::string& document, const std::string& file,
                                        const std::function<std::span<const ParamSpec>(std::string_view)>& specs_of) {
  static const std::string kBegin = "<!-- parameters: ", kEnd = "<!-- end parameters -->";
  std::string out;
  std::size_t at = 0;
  for (;;) {
    const std::size_t begin = document.find(kBegin, at);
    if (begin == std::string::npos) break;
    const std::size_t name_end = document.find(" -->", begin);
    const std::size_t line_end = document.find('\n', begin);
    if (name_end == std::string::npos || line_end == std::string::npos || name_end > line_end) {
      throw Error(file + ": a '" + kBegin + "SECTION -->' marker must end its line");
    }
    const std::string section = document.substr(begin + kBegin.size(), name_end - begin - kBegin.size());
    const std::size_t end = document.find(kEnd, line_end);
    if (end == std::string::npos) throw Error(file + ": the table of [" + section + "] has no '" + kEnd + "'");
    const std::span<const ParamSpec> specs = specs_of(section);
    if (specs.empty()) throw Error(file + ": no parameter section '" + section + "'");
    out += document.substr(at, line_end + 1 - at);
    out += parameters_markdown(specs);
    at = end;
  }
  out += document.substr(at);
  return out;
}

}  // namespace chiaro
