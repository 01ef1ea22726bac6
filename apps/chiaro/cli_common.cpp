#include "cli_common.h"

#include <cstdio>
#include <exception>

#include "chiaro/core/error.h"

namespace chiaro::cli {

namespace {

// Parses the decimal digits of text[pos...] up to a non-digit; -1 if none or too long.
int parse_digits(const std::string& text, std::size_t& pos) {
  const std::size_t start = pos;
  long value = 0;
  while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9' && pos - start < 7) {
    value = value * 10 + (text[pos++] - '0');
  }
  return pos == start || (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') ? -1 : int(value);
}

}  // namespace

Size parse_size(const std::string& text, const std::string& option, int max) {
  std::size_t pos = 0;
  const int w = parse_digits(text, pos);
  const bool has_x = pos < text.size() && (text[pos] == 'x' || text[pos] == 'X');
  if (has_x) ++pos;
  const int h = has_x ? parse_digits(text, pos) : -1;
  if (w < 0 || h < 0 || pos != text.size()) {
    throw Error(option + " '" + text + "': expected WIDTHxHEIGHT, e.g. 512x512");
  }
  if (w < 1 || h < 1 || w > max || h > max) {
    throw Error(option + " '" + text + "': width and height must be in [1, " + std::to_string(max) + "]");
  }
  return {w, h};
}

Size size_or(const std::string& text, int width, int height, int max) {
  return text.empty() ? Size{width, height} : parse_size(text, "--size", max);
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
