#include "chiaro/core/json_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"

namespace chiaro {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string size_text(std::size_t bytes) {
  constexpr std::size_t kMiB = std::size_t(1) << 20;
  return bytes >= kMiB ? to_text(double(bytes) / double(kMiB)) + " MiB" : std::to_string(bytes) + " bytes";
}

// A key or string value as messages show it: JSON escapes (a key may hold a newline, and a
// message is one line), without the quotes.
std::string shown(const std::string& s) {
  if (std::all_of(s.begin(), s.end(), [](char c) { return c >= 0x20 && c < 0x7f && c != '"' && c != '\\'; })) return s;
  const std::string q = json(s).dump(-1, ' ', false, json::error_handler_t::replace);
  return q.substr(1, q.size() - 2);
}

// What a value is, for "expected X, got Y": the value itself for null, booleans and numbers.
std::string got(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return j.get<bool>() ? "true" : "false";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return j.dump();
    case json::value_t::number_float: return std::isfinite(j.get<double>()) ? j.dump() : "a number beyond the double range";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array";
    case json::value_t::object: return "an object";
    default: return "an unsupported value";
  }
}

// Builds the document from the parser's events, as the library's own builder does, and on
// the way finds the first syntax error with its byte position, bounds the number of values and
// the nesting (the document's memory, and the recursion of whoever walks it) and refuses a key
// repeated in one object, which the library would silently keep the last of. (The library's
// parser callback could see the same events, but its object_end is quadratic in the length of
// an array.)
class Builder : public json::json_sax_t {
 public:
  Builder(const std::string& file, std::size_t max_values) : file_(file), max_values_(max_values) {}

  json document;
  std::size_t error_byte = 0;  ///< where the syntax error is, when `error` is set
  std::string error;

  bool null() override { return add(json(nullptr)); }
  bool boolean(bool v) override { return add(json(v)); }
  bool number_integer(number_integer_t v) override { return add(json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return add(json(v)); }
  bool number_float(number_float_t v, const string_t&) override { return add(json(v)); }
  bool string(string_t& v) override { return add(json(std::move(v))); }
  bool binary(binary_t& v) override { return add(json::binary(std::move(v))); }
  bool start_object(std::size_t) override { return open(json::object()); }
  bool start_array(std::size_t) override { return open(json::array()); }
  bool key(string_t& k) override {
    Level& l = levels_.back();
    if (l.j->contains(k)) throw Error(at(levels_.size() - 1) + ": duplicate key '" + shown(k) + "'");
    l.key = std::move(k);
    return true;
  }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) override {
    error_byte = position;
    error = ex.what();
    return false;
  }

 private:
  struct Level {
    json* j;                 // the open array or object (its place in its parent does not move)
    std::size_t index = 0;   // arrays: the element being read
    std::string key;         // objects: the key being read
  };

  // "file: path" of the value being read at depth n.
  std::string at(std::size_t n) const {
    std::string path;
    for (std::size_t i = 0; i < n; ++i) {
      if (levels_[i].j->is_object()) {
        path += (path.empty() ? "" : ".") + shown(levels_[i].key);
      } else {
        path += "[" + std::to_string(levels_[i].index) + "]";
      }
    }
    return path.empty() ? file_ : file_ + ": " + path;
  }
  // Puts v where the parser is; returns where it went.
  json* put(json&& v) {
    if (++values_ > max_values_) {
      throw Error(at(levels_.size()) + ": more than " + std::to_string(max_values_) + " values in one document");
    }
    if (levels_.empty()) {
      document = std::move(v);
      return &document;
    }
    Level& l = levels_.back();
    if (l.j->is_array()) {
      l.j->push_back(std::move(v));
      return &l.j->back();
    }
    json& slot = (*l.j)[l.key];
    slot = std::move(v);
    return &slot;
  }
  void next() {
    if (!levels_.empty() && levels_.back().j->is_array()) ++levels_.back().index;
  }
  bool add(json&& v) {
    put(std::move(v));
    next();
    return true;
  }
  bool open(json&& container) {
    if (levels_.size() >= std::size_t(kMaxJsonDepth)) {
      throw Error(at(levels_.size()) + ": nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    json* j = put(std::move(container));
    levels_.push_back({j, 0, {}});
    return true;
  }
  bool close() {
    levels_.pop_back();
    next();
    return true;
  }

  const std::string& file_;
  std::size_t max_values_;
  std::size_t values_ = 0;
  std::vector<Level> levels_;
};

[[noreturn]] void syntax_error(const std::string& text, const std::string& file, std::size_t byte, std::string what) {
  // The library's message without its "[json.exception.parse_error.101] parse error at line 2,
  // column 13: " prefix (chiaro puts the position in front), cut to a line's length, in ASCII.
  if (!what.empty() && what[0] == '[') what.erase(0, std::min(what.size(), what.find("] ") + 2));
  if (what.rfind("parse error", 0) == 0 && what.find(": ") != std::string::npos) what.erase(0, what.find(": ") + 2);
  if (what.size() > 200) what = what.substr(0, 200) + "...";
  for (char& c : what) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  // The line and column (1-based, as the TOML messages) of the last byte the parser read.
  const std::size_t last = std::min(byte, text.size()) == 0 ? 0 : std::min(byte, text.size()) - 1;
  const std::size_t line = 1 + std::size_t(std::count(text.begin(), text.begin() + std::ptrdiff_t(last), '\n'));
  const std::size_t nl = last == 0 ? std::string::npos : text.rfind('\n', last - 1);
  const std::size_t column = last - (nl == std::string::npos ? 0 : nl + 1) + 1;
  throw Error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": not valid JSON: " + what);
}

}  // namespace

json parse_json(const std::string& text, const std::string& file, std::size_t max_values) {
  Builder builder(file, max_values);
  if (!json::sax_parse(text, &builder)) syntax_error(text, file, builder.error_byte, builder.error);
  return std::move(builder.document);
}

json read_json_file(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  require_regular_file(path);
  const auto too_large = [&](const std::string& size) {
    return Error(path + ": the file is " + size + ", more than the " + size_text(max_bytes) + " a JSON file may have");
  };
  std::string text;
  if (fs::is_regular_file(path, ec)) {
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > max_bytes) throw too_large(size_text(std::size_t(size)));
    if (!ec) text.reserve(std::size_t(size));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  // Read at most max_bytes + 1 bytes, whatever the file is (a pipe has no size, a file may grow).
  std::vector<char> buffer(std::size_t(1) << 16);
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    text.append(buffer.data(), std::size_t(in.gcount()));
    if (text.size() > max_bytes) throw too_large("larger than that");
  }
  if (in.bad()) throw Error("cannot read '" + path + "': read error", ErrorKind::Io);
  return parse_json(text, path);
}

// ---- JsonValue

JsonValue::JsonValue(const json& doc, std::string file)
    : j_(&doc), file_(std::make_shared<const std::string>(std::move(file))) {}

std::string JsonValue::where() const { return path_.empty() ? *file_ : *file_ + ": " + path_; }

void JsonValue::fail(const std::string& what) const { throw Error(where() + ": " + what); }

void JsonValue::expected(const char* what) const { fail(std::string("expected ") + what + ", got " + got(*j_)); }

double JsonValue::number(double min, double max) const {
  if (!j_->is_number()) expected("a number");
  const double v = j_->get<double>();
  if (!std::isfinite(v)) expected("a finite number");
  if (!(v >= min && v <= max)) {
    throw Error(where() + " = " + to_text(v) + " is out of range [" + to_text(min) + ", " + to_text(max) + "]");
  }
  return v;
}

std::int64_t JsonValue::integer(std::int64_t min, std::int64_t max) const {
  if (!j_->is_number_integer()) expected("an integer");  // not for 2.5, 2.0, 1e20 or true
  const auto out_of_range = [&](const std::string& v) {
    throw Error(where() + " = " + v + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  };
  if (j_->is_number_unsigned()) {
    const std::uint64_t u = j_->get<std::uint64_t>();
    if (u > std::uint64_t(std::numeric_limits<std::int64_t>::max()) || std::int64_t(u) > max) out_of_range(std::to_string(u));
    if (std::int64_t(u) < min) out_of_range(std::to_string(u));
    return std::int64_t(u);
  }
  const std::int64_t v = j_->get<std::int64_t>();
  if (v < min || v > max) out_of_range(std::to_string(v));
  return v;
}

std::uint64_t JsonValue::unsigned_integer() const {
  if (!j_->is_number_integer()) expected("an integer");
  if (!j_->is_number_unsigned() && j_->get<std::int64_t>() < 0) {
    throw Error(where() + " = " + std::to_string(j_->get<std::int64_t>()) + " must not be negative");
  }
  return j_->get<std::uint64_t>();
}

bool JsonValue::boolean() const {
  if (!j_->is_boolean()) expected("true or false");
  return j_->get<bool>();
}

std::string JsonValue::string(std::initializer_list<std::string_view> allowed) const {
  if (!j_->is_string()) expected("a string");
  std::string v = j_->get<std::string>();
  if (allowed.size()) {
    std::string list;
    bool ok = false;
    for (auto a : allowed) {
      ok |= (v == a);
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    if (!ok) throw Error(where() + " = \"" + shown(v) + "\" is not one of: " + list);
  }
  return v;
}

std::size_t JsonValue::array(std::size_t min_size, std::size_t max_size) const {
  if (!j_->is_array()) expected("an array");
  const std::size_t n = j_->size();
  const auto elements = [](std::size_t k) { return std::to_string(k) + (k == 1 ? " element" : " elements"); };
  if (min_size == max_size && n != min_size) fail("expected " + elements(min_size) + ", got " + std::to_string(n));
  if (n < min_size) fail("expected at least " + elements(min_size) + ", got " + std::to_string(n));
  if (n > max_size) fail(elements(n) + ", more than the " + std::to_string(max_size) + " allowed");
  return n;
}

JsonValue JsonValue::operator[](std::size_t i) const {
  if (!j_->is_array()) expected("an array");
  if (i >= j_->size()) fail("has no element " + std::to_string(i));
  return JsonValue((*j_)[i], file_, path_ + "[" + std::to_string(i) + "]");
}

JsonObject JsonValue::object() const {
  if (!j_->is_object()) expected("an object");
  return JsonObject(*this);
}

// ---- JsonObject

std::optional<JsonValue> JsonObject::optional(std::string_view key) {
  used_.emplace(key);
  const json& j = value_.raw();
  const auto it = j.find(std::string(key));
  if (it == j.end()) return std::nullopt;
  const std::string k = shown(std::string(key));
  return JsonValue(*it, value_.file_, value_.path_.empty() ? k : value_.path_ + "." + k);
}

JsonValue JsonObject::required(std::string_view key) {
  std::optional<JsonValue> v = optional(key);
  if (!v) value_.fail("\"" + shown(std::string(key)) + "\" is missing");
  return *v;
}

bool JsonObject::read(std::string_view key, double& value, double min, double max) {
  const auto v = optional(key);
  if (v) value = v->number(min, max);
  return bool(v);
}

bool JsonObject::read(std::string_view key, int& value, int min, int max) {
  const auto v = optional(key);
  if (v) value = int(v->integer(min, max));
  return bool(v);
}

bool JsonObject::read(std::string_view key, std::uint64_t& value) {
  const auto v = optional(key);
  if (v) value = v->unsigned_integer();
  return bool(v);
}

bool JsonObject::read(std::string_view key, bool& value) {
  const auto v = optional(key);
  if (v) value = v->boolean();
  return bool(v);
}

bool JsonObject::read(std::string_view key, std::string& value, std::initializer_list<std::string_view> allowed) {
  const auto v = optional(key);
  if (v) value = v->string(allowed);
  return bool(v);
}

void JsonObject::finish() const {
  for (const auto& [key, v] : value_.raw().items()) {
    if (!used_.count(key)) value_.fail("unknown key '" + shown(key) + "'");
  }
}

}  // namespace chiaro
