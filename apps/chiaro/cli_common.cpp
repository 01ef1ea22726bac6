#include "cli_common.h"

#include <cstdio>
#include <exception>
#include <regex>

#include "chiaro/core/error.h"

namespace chiaro::cli {

Size parse_size(const std::string& text, const std::string& option, int max) {
  static const std::regex re(R"(^\s*(\d{1,6})\s*[xX]\s*(\d{1,6})\s*$)");
  std::smatch m;
  if (!std::regex_match(text, m, re)) throw Error(option + " '" + text + "': expected WIDTHxHEIGHT, e.g. 512x512");
  Size s{std::stoi(m[1]), std::stoi(m[2])};
  if (s.width < 1 || s.height < 1 || s.width > max || s.height > max) {
    throw Error(option + " '" + text + "': width and height must be in [1, " + std::to_string(max) + "]");
  }
  return s;
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    switch (e.kind()) {
      case ErrorKind::Input: return kBadInput;
      case ErrorKind::Io: return kIoError;
      case ErrorKind::Interrupted: return kInterrupted;
    }
    return kBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory\n");
    return kFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kFailure;
  }
}

void configure_app(CLI::App& app) {
  app.option_defaults()->always_capture_default();
  auto fmt = std::make_shared<CLI::Formatter>();
  fmt->column_width(34);
  app.formatter(fmt);
}

}  // namespace chiaro::cli
