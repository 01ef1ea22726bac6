// chiaro-studio — the previews' background threads: the soft mask ([soften]) and the breeze
// ([motion]). Each is one thread owned by the app (started in the constructor, joined in
// the destructor); their parallel work goes through the app's ExecutionContext, whose pool
// they share with the optimiser (they take turns, core/context.h). The UI thread only
// posts requests and polls results: no call here waits for a computation, except the
// destructors (for at most the one computation in progress).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "chiaro/core/context.h"
#include "chiaro/core/image.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/params.h"
#include "chiaro/soften/soften.h"

namespace chiaro::studio_app {

/// The soft preview: latest wins. request() replaces any request not yet started; the
/// result of the last finished one is taken with take().
class SoftPreview {
 public:
  struct Result {
    std::uint64_t version = 0;  ///< the request's version
    Image mask;                 ///< empty on error
    double seconds = 0.0;       ///< how long the computation took
    std::string error;
  };

  explicit SoftPreview(ExecutionContext& context);
  ~SoftPreview();
  SoftPreview(const SoftPreview&) = delete;
  SoftPreview& operator=(const SoftPreview&) = delete;

  /// Asks for the soft mask of `pattern` with `params` at width x height (`version` is the
  /// caller's tag, returned with the result). The copies are the worker's.
  void request(std::uint64_t version, const Pattern& pattern, const SoftenParams& params, int width, int height);
  /// Moves a new result into `out`; false when none finished since the last take().
  bool take(Result& out);
  bool busy() const { return busy_.load(); }

 private:
  struct Request {
    std::uint64_t version;
    Pattern pattern;
    SoftenParams params;
    int width, height;
  };
  void loop();

  ExecutionContext& context_;
  std::unique_ptr<Softener> softener_;  ///< the worker thread's
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Request> pending_;
  std::optional<Result> result_;
  std::atomic<bool> busy_{false};
  bool quit_ = false;
  std::thread thread_;
};

/// The breeze: frames of a PatternAnimation (sharp masks) rendered ahead into a short queue;
/// the UI shows them at the shot's fps.
class BreezePlayer {
 public:
  struct Frame {
    int number = 0;
    Image mask;
  };

  explicit BreezePlayer(ExecutionContext& context);
  ~BreezePlayer();
  BreezePlayer(const BreezePlayer&) = delete;
  BreezePlayer& operator=(const BreezePlayer&) = delete;

  /// (Re)starts the animation from frame 1 with these inputs (mask width x height).
  void start(const Pattern& pattern, const MotionParams& motion, int width, int height);
  /// Stops rendering (the frames queued are dropped).
  void stop();
  bool running() const { return running_.load(); }
  /// Pops the next rendered frame, if there is one.
  bool pop(Frame& out);
  /// The last error (e.g. invalid motion parameters), "" when none.
  std::string error() const;
  /// Frames rendered per second by the worker (over its last frames).
  double render_fps() const { return render_fps_.load(); }

 private:
  struct Inputs {
    Pattern pattern;
    MotionParams motion;
    int width, height;
  };
  void loop();

  ExecutionContext& context_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Inputs> inputs_;  ///< a new start() for the worker
  std::uint64_t generation_ = 0;  ///< bumped by start() and stop(): the worker drops older frames
  std::deque<Frame> frames_;
  std::string error_;
  std::atomic<bool> running_{false};
  std::atomic<double> render_fps_{0.0};
  bool quit_ = false;
  std::thread thread_;
  static constexpr std::size_t kQueue = 8;
};

}  // namespace chiaro::studio_app
