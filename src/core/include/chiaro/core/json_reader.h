// chiaro — JSON input files (through nlohmann-json), read with the discipline of the TOML
// files (config.h): every value is checked for its type and range, required keys must be
// present, keys no reader asked for are refused, a key repeated in one object is refused,
// and every message names the file and the JSON path of the value:
//   "p.json: instances[60].rot_y: expected a number, got null"
//   "p.json: instances[3].scale = -5 is out of range [1e-06, 100]"
//   "p.json: instances[3]: unknown key 'speed'"        "p.json:2:14: not valid JSON: ..."
//
// Use: `nlohmann::json doc = read_json_file(path); JsonValue root(doc, path);`, then
// `JsonObject o = root.object(); o.read("radius", r, 0, 1); o.required("path").array(1, n);
// ... o.finish();`. Integers are JSON integers only (2.5, 2.0, true and 1e20 are refused),
// numbers are finite, strings are strings; an array's size is checked against a cap before
// its elements are read. All failures are chiaro::Error (ErrorKind::Input).
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace chiaro {

/// The largest JSON file chiaro reads, bytes (256 MiB): a hostile file cannot make the
/// parser take unbounded memory (a parsed document takes up to ~16x its text).
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t(256) << 20;
/// The deepest nesting of arrays and objects a document may have (chiaro's own files: 5).
inline constexpr int kMaxJsonDepth = 64;
/// The most values (numbers, strings, arrays, objects ...) a document may have: 2^25, more
/// than a 256 MiB file chiaro writes holds, so that a file of "[0,0,0,..." takes at most
/// ~1 GB parsed instead of 16 times its size.
inline constexpr std::size_t kMaxJsonValues = std::size_t(1) << 25;

/// Reads and parses a JSON file. Throws chiaro::Error naming the file when it cannot be
/// read, is larger than `max_bytes`, is not valid JSON ("file:line:column: not valid JSON:
/// ..."), nests deeper than kMaxJsonDepth, has more than kMaxJsonValues values or repeats a
/// key in one object.
nlohmann::json read_json_file(const std::string& path, std::size_t max_bytes = kMaxJsonFileBytes);
/// The same for text in memory; `file` names it in messages.
nlohmann::json parse_json(const std::string& text, const std::string& file, std::size_t max_values = kMaxJsonValues);

class JsonObject;

/// One value of a parsed document and its JSON path. Cheap to copy; the document must
/// outlive it. The checked conversions throw "file: path: expected ..., got ...".
class JsonValue {
 public:
  /// The root of `doc`; `file` names the document in messages.
  JsonValue(const nlohmann::json& doc, std::string file);

  const nlohmann::json& raw() const { return *j_; }  ///< the value itself, for what the reads do not cover
  const std::string& path() const { return path_; }  ///< "instances[60].rot_y"; "" at the root
  std::string where() const;                          ///< "file: path" ("file" at the root)
  /// Throws chiaro::Error(where() + ": " + what).
  [[noreturn]] void fail(const std::string& what) const;

  /// A finite number in [min, max] (JSON integers are numbers too).
  double number(double min, double max) const;
  /// A JSON integer in [min, max].
  std::int64_t integer(std::int64_t min, std::int64_t max) const;
  /// A JSON integer in [0, 2^64 - 1] (seeds).
  std::uint64_t unsigned_integer() const;
  bool boolean() const;
  /// A string; with `allowed` non-empty, one of them.
  std::string string(std::initializer_list<std::string_view> allowed = {}) const;
  /// An array of `min_size` to `max_size` elements; returns its size.
  std::size_t array(std::size_t min_size, std::size_t max_size) const;
  /// Element `i` of an array (after array()), path "path[i]".
  JsonValue operator[](std::size_t i) const;
  /// An object, read key by key.
  JsonObject object() const;

 private:
  friend class JsonObject;
  JsonValue(const nlohmann::json& j, std::shared_ptr<const std::string> file, std::string path)
      : j_(&j), file_(std::move(file)), path_(std::move(path)) {}
  [[noreturn]] void expected(const char* what) const;

  const nlohmann::json* j_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
};

/// A JSON object whose keys are read one by one (as ConfigSection reads a TOML table);
/// finish() refuses the keys that were never asked for.
class JsonObject {
 public:
  /// The value of `key`; throws "file: path: \"key\" is missing" when absent.
  JsonValue required(std::string_view key);
  /// The value of `key` when present.
  std::optional<JsonValue> optional(std::string_view key);
  /// Each read returns true if the key is present (else `value` is unchanged) and checks
  /// it as the JsonValue conversion of the same type does.
  bool read(std::string_view key, double& value, double min, double max);
  bool read(std::string_view key, int& value, int min, int max);
  bool read(std::string_view key, std::uint64_t& value);
  bool read(std::string_view key, bool& value);
  bool read(std::string_view key, std::string& value, std::initializer_list<std::string_view> allowed = {});

  /// Throws "file: path: unknown key 'k'" naming the first key (in key order) no call asked for.
  void finish() const;

  const JsonValue& value() const { return value_; }

 private:
  friend class JsonValue;
  explicit JsonObject(JsonValue value) : value_(std::move(value)) {}

  JsonValue value_;
  std::set<std::string, std::less<>> used_;
};

}  // namespace chiaro
