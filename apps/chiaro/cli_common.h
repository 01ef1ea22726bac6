// chiaro CLI — shared plumbing: exit codes, size parsing, the error boundary.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace chiaro::cli {

/// Exit codes, the same for every command.
enum ExitCode : int {
  kOk = 0,
  kFailure = 1,      ///< internal error
  kBadInput = 2,     ///< bad argument, parameter or input file
  kIoError = 3,      ///< reading or writing failed on a valid path
  kInterrupted = 130 ///< Ctrl-C / SIGTERM; complete outputs were written
};

struct Size {
  int width = 0, height = 0;
};

/// Parses "WxH" (both in [1, max]); throws chiaro::Error naming `option`.
Size parse_size(const std::string& text, const std::string& option, int max);

/// parse_size(text) when `text` is given, else {width, height}.
Size size_or(const std::string& text, int width, int height, int max);

/// Runs `body` and turns exceptions into "error: ..." on stderr and an exit code.
int guarded(const std::function<int()>& body);

/// A CLI11 formatter that shows every option's default.
void configure_app(CLI::App& app);

}  // namespace chiaro::cli
