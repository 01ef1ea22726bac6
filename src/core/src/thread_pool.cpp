#include "chiaro/core/thread_pool.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <string>
#include <system_error>

#include "chiaro/core/error.h"

namespace chiaro {

namespace {

// Workers and the caller spin this long for new work (or for the last items) before they
// sleep: waking a sleeping thread can take longer than a whole small job (an FFT pass).
constexpr auto kSpin = std::chrono::microseconds(300);

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  std::this_thread::yield();
#else
  std::this_thread::yield();
#endif
}

// The pool and worker index the current thread works for (a pool worker, or a caller inside
// parallel_for): a parallel_for of the same pool from there is nested and runs inline.
struct Membership {
  const ThreadPool* pool = nullptr;
  int worker = -1;
};
thread_local Membership t_member;

// Sets t_member for a scope and restores the previous one (a caller of pool A may be a
// worker of pool B).
class MemberScope {
 public:
  MemberScope(const ThreadPool* pool, int worker) : saved_(t_member) { t_member = {pool, worker}; }
  ~MemberScope() { t_member = saved_; }
  MemberScope(const MemberScope&) = delete;
  MemberScope& operator=(const MemberScope&) = delete;

 private:
  Membership saved_;
};

}  // namespace

int ThreadPool::current_worker() const { return t_member.pool == this ? t_member.worker : -1; }

int ThreadPool::hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

ThreadPool::ThreadPool(int threads) {
  if (threads < 0 || threads > kMaxThreads) {
    throw Error("thread count " + std::to_string(threads) + " is out of range [0, " + std::to_string(kMaxThreads) +
                "] (0 = all cores)");
  }
  if (threads == 0) threads = std::min(hardware_threads(), kMaxThreads);
  try {
    for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
  } catch (const std::system_error& e) {
    // The system refused a thread (a process or memory limit): stop the started ones, as
    // destroying a joinable std::thread would terminate the process.
    const std::size_t started = workers_.size();
    stop_workers();
    throw Error("cannot start " + std::to_string(threads) + " threads (started " + std::to_string(started + 1) +
                "): " + e.what() + "; use fewer threads");
  }
}

void ThreadPool::stop_workers() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
  workers_.clear();
}

ThreadPool::~ThreadPool() { stop_workers(); }

void ThreadPool::run_items(int worker) {
  // Items are claimed from ticket_ = (generation << 32) | next index, so a thread that
  // arrives late, after its job was finished by the others, can never claim an item of a
  // newer job while holding the old job's function.
  std::uint64_t t = ticket_.load(std::memory_order_acquire);
  const std::uint64_t gen = t >> 32;
  const std::function<void(std::size_t, int)>* job = job_.load(std::memory_order_acquire);
  const std::size_t count = count_.load(std::memory_order_acquire);
  for (;;) {
    if ((t >> 32) != gen || (t & 0xffffffffu) >= count) return;
    if (!ticket_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
    (*job)(std::size_t(t & 0xffffffffu), worker);
    if (finished_.fetch_add(1, std::memory_order_acq_rel) + 1 == count) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_.notify_all();
    }
    t = ticket_.load(std::memory_order_acquire);
  }
}

void ThreadPool::worker_loop(int worker) {
  const MemberScope member(this, worker);
  unsigned seen = 0;
  for (;;) {
    const auto spin_until = std::chrono::steady_clock::now() + kSpin;
    auto generation = [&] { return unsigned(ticket_.load(std::memory_order_acquire) >> 32); };
    while (generation() == seen && std::chrono::steady_clock::now() < spin_until) relax();
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation() != seen; });
      if (stop_) return;
      seen = generation();
    }
    run_items(worker);
  }
}

void ThreadPool::parallel_for(std::size_t n, const std::function<void(std::size_t, int)>& fn) {
  if (n == 0) return;
  CHIARO_CHECK(n < (std::size_t(1) << 32));
  if (const int self = current_worker(); self >= 0) {
    // Nested: the workers are busy with the outer call (or this thread is one of them).
    for (std::size_t i = 0; i < n; ++i) fn(i, self);
    return;
  }
  const std::lock_guard<std::mutex> turn(call_mutex_);
  const MemberScope member(this, 0);
  if (workers_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  run_job(n, fn);
}

void ThreadPool::run_job(std::size_t n, const std::function<void(std::size_t, int)>& fn) {
  // Exceptions in fn are captured and the first one rethrown here after all items ran.
  std::exception_ptr error;
  std::mutex error_mutex;
  const std::function<void(std::size_t, int)> guarded = [&](std::size_t i, int w) {
    try {
      fn(i, w);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_.store(&guarded, std::memory_order_release);
    count_.store(n, std::memory_order_release);
    finished_.store(0, std::memory_order_release);
    const std::uint64_t gen = (ticket_.load(std::memory_order_acquire) >> 32) + 1;
    ticket_.store((gen & 0xffffffffu) << 32, std::memory_order_release);  // new generation, next index 0
  }
  wake_.notify_all();
  run_items(0);
  const auto spin_until = std::chrono::steady_clock::now() + kSpin;
  while (finished_.load(std::memory_order_acquire) < n && std::chrono::steady_clock::now() < spin_until) relax();
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_.load(std::memory_order_acquire) == n; });
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace chiaro
