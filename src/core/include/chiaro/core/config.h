// chiaro — parameter files (TOML, through toml++).
//
// A file holds one table per stage ([pattern], later [soften], [motion], ...). Readers go
// through ConfigSection, which validates every value's type and range and, at finish(),
// rejects keys it was never asked for, so a misspelt key is an error, never ignored.
// Every message names the file, the line and the key ("cfg.toml:3: pattern.cell: ...").
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <string>
#include <string_view>

#include <toml++/toml.h>

namespace chiaro {

/// The largest parameter or scene file parse_config_file reads (16 MiB).
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t(16) << 20;

/// Parses a TOML file (at most kMaxConfigFileBytes); throws chiaro::Error with the file, line and column of a syntax error.
toml::table parse_config_file(const std::string& path);

/// Throws if `root` has a top-level key not in `sections`.
void require_known_sections(const toml::table& root, const std::string& file,
                            std::initializer_list<std::string_view> sections);

class ConfigSection {
 public:
  /// `table` may be null (section absent): every read then leaves its value unchanged.
  ConfigSection(const toml::table* table, std::string section, std::string file);

  /// Each read returns true if the key is present; the value must lie in [min, max].
  bool read(std::string_view key, double& value, double min, double max);
  bool read(std::string_view key, int& value, int min, int max);
  bool read(std::string_view key, std::uint64_t& value);
  bool read(std::string_view key, bool& value);
  /// With `allowed` non-empty, the string must be one of them.
  bool read(std::string_view key, std::string& value, std::initializer_list<std::string_view> allowed = {});

  /// For keys a caller reads by hand (arrays, sub-tables): counts `key` as known.
  void mark_read(std::string_view key) { used_.emplace(key); }

  /// Throws naming the first key that no read asked for.
  void finish() const;

  /// "file:line: section.key" for messages ("file: section.key" when the key is absent).
  std::string where(std::string_view key) const;

 private:
  const toml::node* find(std::string_view key);

  const toml::table* table_;
  std::string section_, file_;
  std::set<std::string, std::less<>> used_;
};

}  // namespace chiaro
