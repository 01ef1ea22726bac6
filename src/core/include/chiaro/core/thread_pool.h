// chiaro — a small persistent thread pool for deterministic data parallelism.
//
// parallel_for(n, fn) calls fn(i, worker) for every i in [0, n), each exactly once, and
// returns when all are done. `worker` in [0, size()) identifies the calling thread, so fn
// can use per-worker scratch memory. Which worker runs which i varies from run to run:
// results must depend on i only (write them to slot i), never on the worker.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace chiaro {

class ThreadPool {
 public:
  /// The most workers a pool takes. More threads than that only wait on each other (each
  /// job wakes them all), and a count like 1100 is a typo, not a machine.
  static constexpr int kMaxThreads = 256;

  /// `threads` workers in all, the calling thread included; 0 = hardware concurrency (at
  /// most kMaxThreads). Throws chiaro::Error outside [0, kMaxThreads].
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return int(workers_.size()) + 1; }

  void parallel_for(std::size_t n, const std::function<void(std::size_t i, int worker)>& fn);

  static int hardware_threads();

 private:
  void worker_loop(int worker);
  void stop_workers();
  void run_items(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<const std::function<void(std::size_t, int)>*> job_{nullptr};
  std::atomic<std::size_t> count_{0}, finished_{0};
  std::atomic<std::uint64_t> ticket_{0};  ///< (generation << 32) | next item
  bool stop_ = false;  ///< guarded by mutex_
};

}  // namespace chiaro
