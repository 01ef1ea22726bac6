// chiaro — one execution context per host, and what every long call takes: a cancellation
// token and a progress callback.
//
// A host (the CLI, a GUI, Blender's Python, a Jupyter kernel) makes one ExecutionContext and
// passes it by reference to every stage (PatternOptimizer, Renderer, soften, composite, ...).
// The stages keep a reference: the context must outlive every stage built on it. All the
// threads chiaro starts are the context's pool workers (threads() - 1 of them, started in
// the constructor); see docs/threads.md for what else may run (Embree's BVH build).
//
// Long calls take a `const Job&` (default `{}`: not cancellable, no progress):
//   - Job::cancel: polled between units of work (an optimiser iteration, a rendered row, a
//     frame, a pyramid level); when it is set the call stops within one unit. What it then
//     returns or throws is stated by each call (e.g. PatternOptimizer::run returns
//     StopReason::Interrupted; calls with nothing sensible to return throw
//     Error(ErrorKind::Interrupted)). The token is only read, never reset, by chiaro.
//   - Job::progress: called on the thread that made the long call (never on a pool worker),
//     between units, with a fraction in [0, 1] that never decreases within one call and a
//     short message ("iteration 120", "row 37/512"). A call that completes reports exactly
//     1.0 last. The callback must be quick; an exception it throws propagates out of the
//     long call, which then leaves its state as if cancelled at that point.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string_view>

#include "chiaro/core/thread_pool.h"

namespace chiaro {

/// A cancellation request: set from any thread, or from a signal handler (request() is one
/// store to a lock-free atomic). Not copyable; share it by pointer (Job::cancel).
class CancelToken {
 public:
  CancelToken() = default;
  CancelToken(const CancelToken&) = delete;
  CancelToken& operator=(const CancelToken&) = delete;

  void request() noexcept { flag_.store(true, std::memory_order_relaxed); }
  bool requested() const noexcept { return flag_.load(std::memory_order_relaxed); }
  /// Clears the request (for the next job). Not while a call that polls the token runs, or
  /// that call may or may not see the cancellation.
  void reset() noexcept { flag_.store(false, std::memory_order_relaxed); }

 private:
  static_assert(std::atomic<bool>::is_always_lock_free, "CancelToken must be async-signal-safe");
  std::atomic<bool> flag_{false};
};

/// fraction in [0, 1], non-decreasing within a call; message: what is being done now. Called
/// on the thread that made the long call.
using ProgressFn = std::function<void(double fraction, std::string_view message)>;

/// What every long call takes besides its inputs. Cheap to copy; the token it points to must
/// outlive the call.
struct Job {
  const CancelToken* cancel = nullptr;
  ProgressFn progress;  ///< called on the calling thread; may be empty
  /// Called on the calling thread between the steps of one unit of progress (each pass of
  /// an FFT convolution): a host that can look for an interruption only on its own thread
  /// (Python's Ctrl-C) requests the token from it. May be empty.
  std::function<void()> poll;

  bool cancelled() const { return cancel != nullptr && cancel->requested(); }
  /// Calls poll (if set); then, like throw_if_cancelled, throws when cancelled().
  void check_in(std::string_view what) const;
  /// Calls progress (if set) with the fraction clamped to [0, 1].
  void report(double fraction, std::string_view message) const;
  /// Throws Error(`what` + ": interrupted", ErrorKind::Interrupted) when cancelled().
  void throw_if_cancelled(std::string_view what) const;
  /// The same token, with progress mapped from [0, 1] onto [begin, end] of this job's
  /// progress: for a call made of stages (a composite of several levels, frames of a
  /// sequence). The result refers to this job's callback: it must not outlive *this.
  Job part(double begin, double end) const;
};

/// How the context treats process-wide thread limits (TBB's, which Embree uses).
enum class ProcessThreads {
  /// Leave them alone (the default, for a library inside a host): chiaro bounds its own
  /// Embree builds to the context's threads without setting a process-wide limit.
  Untouched,
  /// Opt-in for a process that owns itself (the CLI): a Renderer on this context also
  /// configures Embree with `threads=N`, which sets TBB's process-wide limit
  /// (tbb::global_control max_allowed_parallelism) to N for as long as that Renderer lives.
  Limit,
};

/// One per host; passed by reference to every stage, which keeps the reference (the context
/// must outlive them). Thread safety: threads(), pool() and process_threads() are safe from
/// any thread; the pool serialises concurrent parallel_for calls (see thread_pool.h), so two
/// stages on one context may run at the same time from two host threads, taking turns for
/// the workers.
class ExecutionContext {
 public:
  /// `threads` in all, the calling thread included (threads - 1 pool workers are started
  /// here); 0 = hardware concurrency (at most ThreadPool::kMaxThreads). Throws chiaro::Error
  /// outside [0, ThreadPool::kMaxThreads] or if the system refuses a thread.
  explicit ExecutionContext(int threads = 0, ProcessThreads process = ProcessThreads::Untouched);
  ~ExecutionContext();
  ExecutionContext(const ExecutionContext&) = delete;
  ExecutionContext& operator=(const ExecutionContext&) = delete;

  int threads() const { return pool_.size(); }
  ThreadPool& pool() { return pool_; }
  ProcessThreads process_threads() const { return process_; }

 private:
  ThreadPool pool_;
  ProcessThreads process_;
};

}  // namespace chiaro
