#include "chiaro/core/config.h"

#include <sstream>

#include "chiaro/core/atomic_file.h"
#include "chiaro/core/error.h"

namespace chiaro {

toml::table parse_config_file(const std::string& path) {
  const std::string text = read_text_file(path, kMaxConfigFileBytes);
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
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
