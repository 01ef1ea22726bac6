// chiaro — the parameter registry: every scalar key of a parameter section ([pattern],
// [soften], [motion], [render], [sun]) is declared once, in its library, as one row of a
// ParamTable: name, type, range, unit and one doc line, bound to the member of the
// library's parameter struct that holds it. The default is the member's initialiser (the
// table reads it from a default-constructed struct), so it too is written once.
//
// From the table come the TOML reader (ConfigSection), the JSON reader (JsonObject), range
// validation, JSON writing and the description (ParamSpec) that hosts show: the Python
// module (chiaro.parameters), the studio's Parameters tab, the Blender panel and the
// tables of docs/parameters.md (parameters_markdown; a test compares them).
//
// Messages name the section and key: "c.toml:3: pattern.cell = 1 is out of range [2, 512]".
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "chiaro/core/error.h"

namespace chiaro {

class ConfigSection;
class JsonObject;

/// An interval of numbers, each end closed or open. An integer range prints its ends as
/// integers ("[0, 1000000000]"), a real one as to_text does ("(0, 1e+06]").
struct ParamRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;

  static constexpr ParamRange closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi]
  static constexpr ParamRange above(double lo, double hi) { return {lo, hi, true, false}; }
  /// [lo, hi)
  static constexpr ParamRange below(double lo, double hi) { return {lo, hi, false, true}; }
  static constexpr ParamRange open(double lo, double hi) { return {lo, hi, true, true}; }

  bool contains(double v) const {
    return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
  }
  bool bounded() const { return min > -std::numeric_limits<double>::infinity() || max < std::numeric_limits<double>::infinity(); }
  /// "[2, 512]", "(0, 1]"; `integer`: the ends without exponents.
  std::string text(bool integer = false) const;
};

enum class ParamType {
  Int,     ///< a TOML / JSON integer in `range`
  Seed,    ///< an integer in [0, 2^64 - 1]
  Double,  ///< a finite number in `range`
  Bool,
  Choice,  ///< a string, one of `choices`
  Text,    ///< a string (a path, a colour "#rrggbb")
};

/// The name of a type as docs and the Python module show it: "int", "seed", "float", "bool",
/// "choice", "text".
std::string_view to_string(ParamType type);

/// The description of one key, as hosts show it. The strings are the table's (static).
struct ParamSpec {
  std::string_view section;  ///< "pattern"
  std::string_view name;     ///< "cell"
  ParamType type = ParamType::Double;
  ParamRange range;                        ///< Int, Double
  std::vector<std::string_view> choices;   ///< Choice (the first is not necessarily the default)
  std::string_view unit;                   ///< "px", "degrees", "s", "plane widths", ... or ""
  std::string_view doc;                    ///< one line
  nlohmann::json default_value;            ///< the struct's initialiser
  /// The key is read by hand by its section's reader (a colour, a path resolved against the
  /// file): the table describes it but its generic reads skip it.
  bool by_hand = false;
  /// Written to JSON only when it differs from the default (keys added after files of an
  /// older format existed: those files stay byte-identical when re-written).
  bool omit_default = false;

  /// "[2, 512]", "auto | none", "" (bool, text, seed: ">= 0").
  std::string range_text() const;
  /// The value `v` as a doc or a GUI shows it ("0.04", "\"auto\"", "true").
  static std::string value_text(const nlohmann::json& v);
};

/// The parameter table of one section, bound to the struct S that holds its values.
template <class S>
class ParamTable {
 public:
  using Member =
      std::variant<std::monostate, int S::*, std::uint64_t S::*, double S::*, float S::*, bool S::*, std::string S::*>;

  /// One row: the description and the member it reads and writes.
  struct Row {
    ParamSpec spec;
    Member member;
  };

  static Row integer(std::string_view name, int S::*m, ParamRange r, std::string_view unit, std::string_view doc) {
    return row(name, ParamType::Int, m, r, {}, unit, doc);
  }
  static Row real(std::string_view name, double S::*m, ParamRange r, std::string_view unit, std::string_view doc) {
    return row(name, ParamType::Double, m, r, {}, unit, doc);
  }
  /// A number held as a float (the scene's): read as a double, range-checked, then rounded.
  static Row real(std::string_view name, float S::*m, ParamRange r, std::string_view unit, std::string_view doc) {
    return row(name, ParamType::Double, m, r, {}, unit, doc);
  }
  static Row seed(std::string_view name, std::uint64_t S::*m, std::string_view doc) {
    return row(name, ParamType::Seed, m, {0, 18446744073709551615.0}, {}, "", doc);
  }
  static Row boolean(std::string_view name, bool S::*m, std::string_view doc) {
    return row(name, ParamType::Bool, m, {}, {}, "", doc);
  }
  static Row choice(std::string_view name, std::string S::*m, std::vector<std::string_view> choices, std::string_view doc) {
    return row(name, ParamType::Choice, m, {}, std::move(choices), "", doc);
  }
  static Row text(std::string_view name, std::string S::*m, std::string_view doc) {
    return row(name, ParamType::Text, m, {}, {}, "", doc);
  }
  /// A key its reader reads by hand (`default_value` as the reader's default shows it).
  static Row by_hand(std::string_view name, ParamType type, nlohmann::json default_value, std::string_view doc,
                     std::vector<std::string_view> choices = {}) {
    Row r = row(name, type, std::monostate{}, {}, std::move(choices), "", doc);
    r.spec.by_hand = true;
    r.spec.default_value = std::move(default_value);
    return r;
  }
  /// This row, written to JSON only when not at its default.
  static Row omit_default(Row r) {
    r.spec.omit_default = true;
    return r;
  }

  ParamTable(std::string_view section, std::vector<Row> rows) : rows_(std::move(rows)) {
    static const S defaults{};  // (static: GCC 12 warns of the variant's unused alternatives otherwise)
    for (Row& r : rows_) {
      r.spec.section = section;
      if (!r.spec.by_hand) r.spec.default_value = value_of(r, defaults);
      specs_.push_back(r.spec);
    }
  }

  std::span<const ParamSpec> specs() const { return specs_; }
  const std::vector<Row>& rows() const { return rows_; }

  /// Reads every key of the table that `section` holds into `s` (type and range checked;
  /// keys read by hand are left to the caller). Does not call finish().
  /// (Defined in chiaro/core/parameters_read.h, which the readers include: the toml++ and
  /// reader headers stay out of every header that declares a table.)
  void read(ConfigSection& section, S& s) const;

  /// The same for a JSON object (a pattern file's "parameters").
  void read(JsonObject& object, S& s) const;

  /// Throws chiaro::Error "section.key = v is out of range [a, b]" (or "is not one of: ...")
  /// for the first value outside its declared range.
  void validate(const S& s) const {
    for (const Row& r : rows_) {
      const std::string key = std::string(r.spec.section) + "." + std::string(r.spec.name);
      std::visit(
          [&](auto m) {
            using M = decltype(m);
            if constexpr (std::is_same_v<M, int S::*> || std::is_same_v<M, double S::*> || std::is_same_v<M, float S::*>) {
              check_range(key, double(s.*m), r.spec);
            } else if constexpr (std::is_same_v<M, std::string S::*>) {
              if (r.spec.type == ParamType::Choice) check_choice(key, s.*m, r.spec);
            }
          },
          r.member);
    }
  }

  /// Writes every member of the table (not the keys read by hand) under its name.
  void write(nlohmann::json& j, const S& s) const {
    for (const Row& r : rows_) {
      if (r.spec.by_hand) continue;
      nlohmann::json v = value_of(r, s);
      if (r.spec.omit_default && v == r.spec.default_value) continue;
      j[std::string(r.spec.name)] = std::move(v);
    }
  }

  /// The row named `name`, or null.
  const Row* find(std::string_view name) const {
    for (const Row& r : rows_) {
      if (r.spec.name == name) return &r;
    }
    return nullptr;
  }

  /// The value of a row's member in `s` as JSON (null for keys read by hand).
  static nlohmann::json value_of(const Row& r, const S& s) {
    return std::visit(
        [&](auto m) -> nlohmann::json {
          if constexpr (std::is_same_v<decltype(m), std::monostate>) {
            return nullptr;
          } else {
            return s.*m;
          }
        },
        r.member);
  }

 private:
  static Row row(std::string_view name, ParamType type, Member m, ParamRange r, std::vector<std::string_view> choices,
                 std::string_view unit, std::string_view doc) {
    Row out;
    out.spec.name = name;
    out.spec.type = type;
    out.spec.range = r;
    out.spec.choices = std::move(choices);
    out.spec.unit = unit;
    out.spec.doc = doc;
    out.member = m;
    return out;
  }

  static void check_range(const std::string& where, double v, const ParamSpec& spec) {
    if (!spec.range.contains(v)) {
      const bool integer = spec.type == ParamType::Int;
      throw Error(where + " = " + (integer ? std::to_string(static_cast<long long>(v)) : to_text(v)) +
                  " is out of range " + spec.range.text(integer));
    }
  }
  static void check_choice(const std::string& where, const std::string& v, const ParamSpec& spec) {
    for (std::string_view c : spec.choices) {
      if (v == c) return;
    }
    std::string list;
    for (std::string_view c : spec.choices) list += (list.empty() ? "" : ", ") + std::string(c);
    throw Error(where + " = \"" + v + "\" is not one of: " + list);
  }

  static void read_one(ConfigSection& section, const Row& r, S& s);
  static void read_one(JsonObject& object, const Row& r, S& s);

  std::vector<Row> rows_;
  std::vector<ParamSpec> specs_;
};

/// The markdown table of a section's keys (| key | default | range | unit | meaning |), as
/// docs/parameters.md holds it between the markers
/// `<!-- parameters: SECTION -->` and `<!-- end parameters -->`.
std::string parameters_markdown(std::span<const ParamSpec> specs);

/// `document` with the text between every pair of markers of a section in `sections`
/// replaced by that section's table (the tables' source: `specs_of(section)`); throws
/// chiaro::Error naming `file` for a marker without its end or an unknown section.
std::string regenerate_parameter_tables(const std::string& document, const std::string& file,
                                        const std::function<std::span<const ParamSpec>(std::string_view)>& specs_of);

}  // namespace chiaro
