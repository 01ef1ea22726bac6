// chiaro — the one project exception type.
//
// Conventions (whole library): the library throws chiaro::Error for every failure a user
// can cause (bad file, bad parameter, unwritable output); the message already names the
// file or the key. Programming errors are caught by CHIARO_CHECK, which throws
// chiaro::InternalError with both values: a library embedded in a host (a GUI, Blender's
// Python) never aborts the host's process.
#pragma once

#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace chiaro {

/// What kind of failure an Error reports; the CLI maps it to an exit code.
enum class ErrorKind {
  Input,        ///< bad argument, parameter, or input file content (exit 2)
  Io,           ///< an I/O failure on a path that was valid (exit 3)
  Interrupted,  ///< the user stopped the run (exit 130)
};

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, ErrorKind kind = ErrorKind::Input)
      : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

/// A broken internal invariant (a bug in chiaro, not in the input): see CHIARO_CHECK.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Throws InternalError("internal error: FILE:LINE: WHAT").
[[noreturn]] void check_failed(const char* file, int line, const std::string& what);

/// A warning: something the library read or did that the user should know but that is no
/// error (a deprecated key converted). Goes to the process's warning sink: by default
/// "warning: TEXT" on stderr; a host may install its own (the Python module: warnings.warn).
void warn(const std::string& text);
using WarningSink = std::function<void(const std::string& text)>;
/// Installs `sink` (empty: the default) for the whole process; returns the previous one
/// (empty when it was the default). Thread-safe; the sink runs on the thread that warns.
WarningSink set_warning_sink(WarningSink sink);

/// A number as messages show it (`std::ostream << v`: 6 significant digits).
std::string to_text(double v);

}  // namespace chiaro

/// Internal invariant: `CHIARO_CHECK_OP(a, <, b)` throws InternalError naming both values.
#define CHIARO_CHECK_OP(a, op, b)                                                   \
  do {                                                                              \
    if (!((a)op(b))) {                                                              \
      std::ostringstream chiaro_check_os_;                                          \
      chiaro_check_os_ << #a " " #op " " #b " failed: " << (a) << " vs " << (b);    \
      ::chiaro::check_failed(__FILE__, __LINE__, chiaro_check_os_.str());           \
    }                                                                               \
  } while (0)
#define CHIARO_CHECK(cond)                                                   \
  do {                                                                       \
    if (!(cond)) ::chiaro::check_failed(__FILE__, __LINE__, #cond " failed"); \
  } while (0)
