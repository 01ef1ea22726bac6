// chiaro — keys a host gives over a parameter file (Python's keyword arguments, the CLI's
// flags): a section's set-up reads them with the section's own TOML reader, so that they are
// checked, and worded, as the file's keys are ("PatternOptimizer: pattern.candidates = 0 is
// out of range [1, 1024]"). One kind of overrides for every host.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "chiaro/core/toml_fwd.h"

namespace chiaro {

/// One value a host gives for a key: what a TOML file can hold, and unsigned integers to
/// 2^64 - 1 (seeds; TOML integers are signed 64-bit).
using ParamValue = std::variant<bool, std::int64_t, std::uint64_t, double, std::string>;

/// The keys, in the order given (a key given again replaces its value).
struct ParamOverrides {
  std::string source;  ///< names them in messages: "the command line", "PatternOptimizer"
  std::vector<std::pair<std::string, ParamValue>> values;

  void set(std::string key, ParamValue value) {
    for (auto& [k, v] : values) {
      if (k == key) {
        v = std::move(value);
        return;
      }
    }
    values.emplace_back(std::move(key), std::move(value));
  }
  bool empty() const { return values.empty(); }
};

/// Unsigned values above 2^63 - 1, which a TOML table cannot hold.
using WideValues = std::vector<std::pair<std::string, std::uint64_t>>;

/// `overrides` as a parameter file's root, {section: {key: value, ...}}, for the section's
/// TOML reader. A value above 2^63 - 1 is left out of the table and put in `wide` (the set-up
/// gives it to assign_wide, parameters_read.h). (Defined in config.cpp.)
toml::table overrides_document(const ParamOverrides& overrides, std::string_view section, WideValues& wide);

}  // namespace chiaro
