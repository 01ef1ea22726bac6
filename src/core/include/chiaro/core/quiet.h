// chiaro — keeping third-party diagnostics out of the user's terminal.
#pragma once

#include <string>

namespace chiaro {

/// Some codecs (libpng) print their own diagnostics on stderr before OpenImageIO reports
/// the error; chiaro reports it once, in its own words. Silences file descriptor 2 for the
/// object's lifetime.
class SilenceStderr {
 public:
  SilenceStderr();
  ~SilenceStderr();
  SilenceStderr(const SilenceStderr&) = delete;
  SilenceStderr& operator=(const SilenceStderr&) = delete;

 private:
  int saved_ = -1;
};

/// A library's message on one line: trailing newlines dropped, inner ones turned into "; ".
std::string one_line(std::string message);

}  // namespace chiaro
