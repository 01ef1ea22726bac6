#include "chiaro/core/interrupt.h"

#include <csignal>

#include <atomic>

namespace chiaro {

namespace {
std::atomic<int> g_interrupts{0};

extern "C" void on_signal(int sig) {
  if (g_interrupts.fetch_add(1) >= 1) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}
}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool interrupt_requested() { return g_interrupts.load(std::memory_order_relaxed) > 0; }
void request_interrupt() { g_interrupts.store(1); }
void clear_interrupt() { g_interrupts.store(0); }

}  // namespace chiaro
