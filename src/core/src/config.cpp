#include "chiaro/core/config.h"

#include <cstdint>
#include <limits>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <variant>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"
#include "chiaro/core/overrides.h"

namespace chiaro {

namespace {

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

// The key whose value a parse error at (line, column) is in, as "section.key" (the table
// header above it and the key before '=' on that line), or "" when the error is not in a
// value ("key = <error>"): a TOML value error (an integer beyond 64 bits) then names its key
// as every other error does.
std::string key_at(const std::string& text, std::size_t line, std::size_t column) {
  std::istringstream in(text);
  std::string row, table;
  for (std::size_t n = 1; std::getline(in, row); ++n) {
    const std::string t = trim(row);
    if (n < line) {
      if (t.size() > 2 && t[0] == '[') {  // [table] or [[array.of.tables]], up to its ']'
        const std::string inner = t.substr(t[1] == '[' ? 2 : 1);
        table = trim(inner.substr(0, inner.find(']')));
      }
      continue;
    }
    const std::size_t eq = row.find('=');
    if (eq == std::string::npos || column <= eq + 1 || row.find('#') < eq) return {};
    const std::string key = trim(std::string_view(row).substr(0, eq));
    if (key.empty()) return {};
    return table.empty() ? key : table + "." + key;
  }
  return {};
}

}  // namespace

toml::table parse_config_file(const std::string& path) {
  const std::string text = read_text_file(path, kMaxConfigFileBytes);
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    const std::size_t line = e.source().begin.line, column = e.source().begin.column;
    os << path << ":" << line << ":" << column << ": ";
    if (const std::string key = key_at(text, line, column); !key.empty()) os << key << ": ";
    os << e.description();
    throw Error(os.str());
  }
}

void require_known_sections(const toml::table& root, const std::string& file,
                            std::initializer_list<std::string_view> sections) {
  for (const auto& [key, node] : root) {
    bool known = false;
    for (auto s : sections) known |= (key.str() == s);
    if (!known) throw Error(file + ": unknown section or key '" + std::string(key.str()) + "'");
    if (!node.is_table()) throw Error(file + ": '" + std::string(key.str()) + "' must be a table");
  }
}

toml::table overrides_document(const ParamOverrides& overrides, std::string_view section, WideValues& wide) {
  toml::table inner;
  for (const auto& entry : overrides.values) {
    const auto& key = entry.first;  // (not a structured binding: clang 14 cannot capture one)
    const auto& value = entry.second;
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::uint64_t>) {
            if (v > std::uint64_t(std::numeric_limits<std::int64_t>::max())) {
              wide.emplace_back(key, v);
            } else {
              inner.insert_or_assign(key, std::int64_t(v));
            }
          } else {
            inner.insert_or_assign(key, v);
          }
        },
        value);
  }
  toml::table root;
  root.insert_or_assign(section, std::move(inner));
  return root;
}

ConfigSection::ConfigSection(const toml::table* table, std::string section, std::string file)
    : table_(table), section_(std::move(section)), file_(std::move(file)) {}

std::string ConfigSection::where(std::string_view key) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  if (n && n->source().begin.line > 0) {
    return file_ + ":" + std::to_string(n->source().begin.line) + ": " + section_ + "." + std::string(key);
  }
  return file_ + ": " + section_ + "." + std::string(key);
}

const toml::node* ConfigSection::find(std::string_view key) {
  used_.emplace(key);
  if (!table_) return nullptr;
  return table_->get(key);
}


bool ConfigSection::read(std::string_view key, double& value, double min, double max) {
  const toml::node* n = find(key);
  if (!n) return false;
  double v;
  if (auto f = n->value<double>(); f && (n->is_floating_point() || n->is_integer())) {
    v = *f;
  } else {
    throw Error(where(key) + ": expected a number");
  }
  if (!(v >= min && v <= max)) {
    throw Error(where(key) + " = " + to_text(v) + " is out of range [" + to_text(min) + ", " + to_text(max) + "]");
  }
  value = v;
  return true;
}

bool ConfigSection::read(std::string_view key, int& value, int min, int max) {
  const toml::node* n = find(key);
  if (!n) return false;
  if (!n->is_integer()) throw Error(where(key) + ": expected an integer");
  const std::int64_t v = *n->value<std::int64_t>();
  if (v < min || v > max) {
    throw Error(where(key) + " = " + std::to_string(v) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  value = int(v);
  return true;
}

bool ConfigSection::read(std::string_view key, std::uint64_t& value) {
  const toml::node* n = find(key);
  if (!n) return false;
  if (!n->is_integer()) throw Error(where(key) + ": expected an integer");
  const std::int64_t v = *n->value<std::int64_t>();
  if (v < 0) throw Error(where(key) + " = " + std::to_string(v) + " must not be negative");
  value = std::uint64_t(v);
  return true;
}

bool ConfigSection::read(std::string_view key, bool& value) {
  const toml::node* n = find(key);
  if (!n) return false;
  if (!n->is_boolean()) throw Error(where(key) + ": expected true or false");
  value = *n->value<bool>();
  return true;
}

bool ConfigSection::read(std::string_view key, std::string& value, std::initializer_list<std::string_view> allowed) {
  const toml::node* n = find(key);
  if (!n) return false;
  if (!n->is_string()) throw Error(where(key) + ": expected a string");
  std::string v = *n->value<std::string>();
  if (allowed.size()) {
    bool ok = false;
    std::string list;
    for (auto a : allowed) {
      ok |= (v == a);
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    if (!ok) throw Error(where(key) + " = \"" + v + "\" is not one of: " + list);
  }
  value = std::move(v);
  return true;
}

void ConfigSection::finish() const {
  if (!table_) return;
  for (const auto& [key, node] : *table_) {
    if (!used_.count(key.str())) throw Error(where(key.str()) + ": unknown key");
  }
}

}  // namespace chiaro
