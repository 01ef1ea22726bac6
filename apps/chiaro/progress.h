// chiaro CLI — progress on stderr: a live bar on a terminal, plain periodic lines
// otherwise (logs of a render farm), nothing with --quiet.
#pragma once

#include <chrono>
#include <string>

namespace chiaro::cli {

class Progress {
 public:
  /// `total` 0 = unknown (no bar, no ETA).
  Progress(std::string label, long total, bool quiet);
  ~Progress();
  /// done: units finished; detail: extra text (e.g. "z=0.071 instances=812").
  void update(long done, const std::string& detail, bool force = false);
  /// Ends the bar's line.
  void finish(const std::string& detail);

 private:
  std::string label_;
  long total_;
  bool quiet_, tty_, open_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace chiaro::cli
