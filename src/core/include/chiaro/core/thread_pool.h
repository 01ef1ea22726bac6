// chiaro — a small persistent thread pool for deterministic data parallelism.
//
// parallel_for(n, fn) calls fn(i, worker) for every i in [0, n), each exactly once, and
// returns when all are done. `worker` in [0, size()) identifies the calling thread, so fn
// can use per-worker scratch memory. Which worker runs which i varies from run to run:
// results must depend on i only (write them to slot i), never on the worker.
//
// Thread safety: parallel_for may be called from any number of threads at once. Calls from
// different threads are serialised: one runs on the workers while the others wait for
// their turn (first come, first served is not promised). A call made from inside fn (from a
// worker, or from the calling thread while it helps) is nested: it runs inline on that
// thread, sequentially, with `worker` = that thread's own worker index, so it cannot
// deadlock waiting for workers that are busy with the outer call. At any instant no two
// threads run fn with the same `worker`, so per-worker scratch indexed by `worker` is
// safe. Do not nest calls of two pools in opposite orders from two threads (pool A's fn
// calling pool B while B's fn calls A): that can deadlock, like two mutexes. size() and
// hardware_threads() are safe from any thread. The destructor must not run while a call is
// in progress.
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

  /// The worker index of the calling thread in this pool while it runs one of this pool's
  /// items (a worker, or a thread inside parallel_for); -1 otherwise.
  int current_worker() const;

  static int hardware_threads();

 private:
  void worker_loop(int worker);
  void stop_workers();
  void run_items(int worker);
  void run_job(std::size_t n, const std::function<void(std::size_t, int)>& fn);

  std::vector<std::thread> workers_;
  std::mutex call_mutex_;  ///< held by the one parallel_for that uses the workers
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<const std::function<void(std::size_t, int)>*> job_{nullptr};
  std::atomic<std::size_t> count_{0}, finished_{0};
  std::atomic<std::uint64_t> ticket_{0};  ///< (generation << 32) | next item
  bool stop_ = false;  ///< guarded by mutex_
};

}  // namespace chiaro
