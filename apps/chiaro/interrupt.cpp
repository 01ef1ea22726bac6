#include "interrupt.h"

#include <csignal>

#include <atomic>
#include <utility>

namespace chiaro::cli {

namespace {
CancelToken g_token;
std::atomic<int> g_signals{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free counter");

extern "C" void on_signal(int sig) {
  g_token.request();
  if (g_signals.fetch_add(1) >= 1) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}
}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

Job interrupt_job(ProgressFn progress) {
  Job job;
  job.cancel = &g_token;
  job.progress = std::move(progress);
  return job;
}

}  // namespace chiaro::cli
