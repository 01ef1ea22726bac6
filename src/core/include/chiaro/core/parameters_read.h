// chiaro — the readers of a ParamTable (parameters.h): included by the .cpp files that read
// a section, so that the toml++ and JSON reader headers stay out of the tables' headers.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <type_traits>

#include "chiaro/core/config.h"
#include "chiaro/core/json_reader.h"
#include "chiaro/core/overrides.h"
#include "chiaro/core/parameters.h"

namespace chiaro {

template <class S>
void ParamTable<S>::read(ConfigSection& section, S& s) const {
  for (const Row& r : rows_) {
    if (!r.spec.by_hand) read_one(section, r, s);
  }
}

template <class S>
void ParamTable<S>::read(JsonObject& object, S& s) const {
  for (const Row& r : rows_) {
    if (!r.spec.by_hand) read_one(object, r, s);
  }
}

/// Sets the values overrides_document left out of its table (unsigned above 2^63 - 1) into
/// `s`: a seed takes any of them; any other key is refused as its reader refuses a value out
/// of range, an unknown key as unknown ("source: section.key ...").
template <class S>
void assign_wide(const ParamTable<S>& table, const WideValues& wide, const std::string& source, S& s) {
  for (const auto& [key, v] : wide) {
    const typename ParamTable<S>::Row* r = table.find(key);
    const std::string where =
        source + ": " + (table.specs().empty() ? std::string() : std::string(table.specs()[0].section) + ".") + key;
    if (!r) throw Error(where + ": unknown key");
    if (const auto* m = std::get_if<std::uint64_t S::*>(&r->member)) {
      s.**m = v;
    } else if (r->spec.type == ParamType::Int || r->spec.type == ParamType::Double) {
      throw Error(where + " = " + std::to_string(v) + " is out of range " + r->spec.range.text(r->spec.type == ParamType::Int));
    } else {
      throw Error(where + ": expected " + (r->spec.type == ParamType::Bool ? "true or false" : "a string"));
    }
  }
}

template <class S>
void ParamTable<S>::read_one(ConfigSection& section, const Row& r, S& s) {
  const std::string_view key = r.spec.name;
  std::visit(
      [&](auto m) {
        using M = decltype(m);
        if constexpr (std::is_same_v<M, int S::*>) {
          int v = 0;
          if (section.read(key, v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max())) {
            check_range(section.where(key), v, r.spec);
            s.*m = v;
          }
        } else if constexpr (std::is_same_v<M, double S::*> || std::is_same_v<M, float S::*>) {
          double v = 0;
          if (section.read(key, v, -std::numeric_limits<double>::max(), std::numeric_limits<double>::max())) {
            check_range(section.where(key), v, r.spec);
            s.*m = static_cast<std::remove_reference_t<decltype(s.*m)>>(v);
          }
        } else if constexpr (std::is_same_v<M, std::uint64_t S::*> || std::is_same_v<M, bool S::*>) {
          section.read(key, s.*m);
        } else if constexpr (std::is_same_v<M, std::string S::*>) {
          std::string v;
          if (section.read(key, v)) {
            if (r.spec.type == ParamType::Choice) check_choice(section.where(key), v, r.spec);
            s.*m = std::move(v);
          }
        }
      },
      r.member);
}

template <class S>
void ParamTable<S>::read_one(JsonObject& object, const Row& r, S& s) {
  const std::string_view key = r.spec.name;
  const std::optional<JsonValue> value = object.optional(key);
  if (!value) return;
  const std::string where = value->where();
  std::visit(
      [&](auto m) {
        using M = decltype(m);
        if constexpr (std::is_same_v<M, int S::*>) {
          const int v = int(value->integer(std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
          check_range(where, v, r.spec);
          s.*m = v;
        } else if constexpr (std::is_same_v<M, double S::*> || std::is_same_v<M, float S::*>) {
          const double v = value->number(-std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
          check_range(where, v, r.spec);
          s.*m = static_cast<std::remove_reference_t<decltype(s.*m)>>(v);
        } else if constexpr (std::is_same_v<M, std::uint64_t S::*>) {
          s.*m = value->unsigned_integer();
        } else if constexpr (std::is_same_v<M, bool S::*>) {
          s.*m = value->boolean();
        } else if constexpr (std::is_same_v<M, std::string S::*>) {
          std::string v = value->string();
          if (r.spec.type == ParamType::Choice) check_choice(where, v, r.spec);
          s.*m = std::move(v);
        }
      },
      r.member);
}

}  // namespace chiaro
