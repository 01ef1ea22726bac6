#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace chiaro::cli {

Progress::Progress(std::string label, long total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(::isatty(2) == 1),
      start_(std::chrono::steady_clock::now()), last_(start_ - std::chrono::hours(1)) {}

Progress::~Progress() {
  if (open_) std::fputc('\n', stderr);
}

void Progress::update(long done, const std::string& detail, bool force) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  if (!force && since_last < (tty_ ? 0.1 : 2.0)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const bool settled = elapsed > 0.5;  // a rate over the first moments means nothing
  const double rate = settled ? double(done) / elapsed : 0.0;
  char eta[32] = "";
  if (total_ > 0 && rate > 0 && done < total_) std::snprintf(eta, sizeof eta, " ETA %.1fs", double(total_ - done) / rate);
  char rate_text[32] = "";
  if (settled) std::snprintf(rate_text, sizeof rate_text, " %.1f/s", rate);
  if (tty_) {
    std::string bar;
    if (total_ > 0) {
      const int width = 24, filled = int(double(width) * double(done) / double(total_));
      bar = "[" + std::string(std::size_t(std::min(filled, width)), '#') +
            std::string(std::size_t(width - std::min(filled, width)), '.') + "] ";
    }
    std::fprintf(stderr, "\r\033[K%s %s%ld%s%s%s%s  %s", label_.c_str(), bar.c_str(), done, total_ > 0 ? "/" : "",
                 total_ > 0 ? std::to_string(total_).c_str() : "", rate_text, eta, detail.c_str());
    open_ = true;
  } else {
    std::fprintf(stderr, "%s: %ld%s%s%s%s %s\n", label_.c_str(), done, total_ > 0 ? "/" : "",
                 total_ > 0 ? std::to_string(total_).c_str() : "", rate_text, eta, detail.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish(const std::string& detail) {
  if (quiet_) return;
  if (open_) std::fputc('\n', stderr);
  open_ = false;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s: done in %.2fs %s\n", label_.c_str(), elapsed, detail.c_str());
}

}  // namespace chiaro::cli
