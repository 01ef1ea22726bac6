#include "chiaro/core/context.h"

#include <algorithm>
#include <string>

#include "chiaro/core/error.h"

namespace chiaro {

void Job::report(double fraction, std::string_view message) const {
  if (!progress) return;
  if (!(fraction >= 0.0)) fraction = 0.0;  // NaN too
  progress(std::min(fraction, 1.0), message);
}

void Job::throw_if_cancelled(std::string_view what) const {
  if (cancelled()) throw Error(std::string(what) + ": interrupted", ErrorKind::Interrupted);
}

void Job::check_in(std::string_view what) const {
  if (poll) poll();
  throw_if_cancelled(what);
}

Job Job::part(double begin, double end) const {
  Job sub;
  sub.cancel = cancel;
  sub.poll = poll;
  if (progress) {
    const ProgressFn* outer = &progress;
    sub.progress = [outer, begin, end](double f, std::string_view message) {
      (*outer)(begin + (end - begin) * std::clamp(f, 0.0, 1.0), message);
    };
  }
  return sub;
}

ExecutionContext::ExecutionContext(int threads, ProcessThreads process) : pool_(threads), process_(process) {}
ExecutionContext::~ExecutionContext() = default;

}  // namespace chiaro
