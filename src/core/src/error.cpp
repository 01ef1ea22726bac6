#include "chiaro/core/error.h"

#include <cstdio>
#include <mutex>

namespace chiaro {

void check_failed(const char* file, int line, const std::string& what) {
  throw InternalError("internal error: " + std::string(file) + ":" + std::to_string(line) + ": " + what);
}

namespace {

std::mutex& sink_mutex() {
  static std::mutex m;
  return m;
}

WarningSink& sink() {
  static WarningSink s;
  return s;
}

}  // namespace

void warn(const std::string& text) {
  WarningSink s;
  {
    std::lock_guard lock(sink_mutex());
    s = sink();
  }
  if (s) {
    s(text);
  } else {
    std::fprintf(stderr, "warning: %s\n", text.c_str());
  }
}

WarningSink set_warning_sink(WarningSink s) {
  std::lock_guard lock(sink_mutex());
  WarningSink old = std::move(sink());
  sink() = std::move(s);
  return old;
}

std::string to_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace chiaro
