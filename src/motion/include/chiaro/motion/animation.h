// chiaro motion — a pattern animated in a breeze, frame by frame, as masks: what
// `chiaro animate` renders, for hosts too (the studio's preview, Python's frame(n)).
//
// Frame f (1-based as the CLI numbers them; 0 = at rest, the pattern itself) is a pure
// function of the pattern, the motion and soften parameters and the size: the same bytes
// whichever frames were asked for before, in whatever order, and for any thread count.
// Asking for frames in ascending order is cheapest (the breeze advances); an earlier frame
// restarts the breeze from rest.
//
// Thread-safety: one call at a time per PatternAnimation; it runs on the execution context
// it was given (core/context.h) and keeps a reference to it, which must outlive it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "chiaro/core/image.h"
#include "chiaro/core/context.h"
#include "chiaro/motion/breeze.h"
#include "chiaro/pattern/pattern_file.h"
#include "chiaro/soften/params.h"
#include "chiaro/soften/soften.h"

namespace chiaro {

/// One frame of an animation.
struct AnimationFrame {
  int number = 0;                       ///< the frame (1-based; 0 = at rest)
  std::vector<ShapeInstance> instances; ///< the moved instances (layers and colours assigned when soft)
  std::vector<float> excitations;       ///< the raw excitation signals (signal_names() order)
  Image mask;                           ///< the frame's mask; empty when it was not asked for
};

class PatternAnimation {
 public:
  /// `soften` set: each frame's mask is the soft mask (soften.h; instances without a layer
  /// or colour get one from the pattern's seed first); unset: the sharp mask (coverage.h
  /// render_mask: 0 = shadow, 1 = light). `width` x `height`: the mask size, in
  /// [1, PatternParams::kMaxSize]. Throws chiaro::Error on invalid parameters or a kernel
  /// larger than the mask.
  PatternAnimation(const Pattern& pattern, const MotionParams& motion, std::optional<SoftenParams> soften, int width,
                   int height, ExecutionContext& context);
  ~PatternAnimation();
  PatternAnimation(const PatternAnimation&) = delete;
  PatternAnimation& operator=(const PatternAnimation&) = delete;

  /// Frame f (>= 0); its mask only with `with_mask` (the motion is computed either way).
  /// `job` is polled while the breeze advances to f (every few frames) and while the soft
  /// mask renders (soften.h Softener::render); progress: the breeze's share of the way,
  /// then the mask's. When it is cancelled, chiaro::Error (ErrorKind::Interrupted) and the
  /// breeze stays at the frame it reached (the next call goes on from there, or restarts).
  AnimationFrame frame(int f, bool with_mask = true, const Job& job = {});

  /// The instances at rest, as the breeze moves them (layers assigned when soft).
  const std::vector<ShapeInstance>& base() const { return base_; }
  /// Names of the excitation signals (BreezeMotion::signal_names()).
  std::vector<std::string> signal_names() const { return breeze_->signal_names(); }
  int width() const { return width_; }
  int height() const { return height_; }
  bool soft() const { return softener_ != nullptr; }
  /// The shot's last frame (MotionParams::shot_length()).
  int last_frame() const { return motion_.shot_length(); }
  /// The motion parameters (validated).
  const MotionParams& motion() const { return motion_; }
  /// The frame the breeze is at (0 before any frame was asked for).
  int current_frame() const { return breeze_->frame(); }
  /// Each instance's group (BreezeMotion::groups()).
  const std::vector<int>& groups() const { return breeze_->groups(); }

 private:
  void restart();

  const Pattern pattern_;
  MotionParams motion_;
  std::vector<ShapeInstance> base_;
  int width_, height_;
  ThreadPool& pool_;  // the context's: the breeze's set-up runs on it
  std::unique_ptr<BreezeMotion> breeze_;
  std::unique_ptr<Softener> softener_;
};

/// The animate loop: renders `frames` in the given order (ascending is cheapest) and
/// passes each to `on_frame`, on the calling thread (which may take the frame's mask: the
/// loop is done with it). `with_mask(f)` says whether frame f's
/// mask is needed (empty: always; the motion is computed either way, e.g. for a frame a
/// farm already rendered). Cancellation: job.cancel is polled before every frame; when it
/// is set the loop returns, every frame so far having been passed to `on_frame` (none is
/// partial). Progress: after each frame, job.report(done / frames.size(), "frame F"); 1.0
/// last when all are done. Returns the number of frames done (frames.size() unless
/// cancelled). An exception from `on_frame` or `with_mask` propagates.
std::size_t animate_frames(PatternAnimation& animation, const std::vector<int>& frames,
                           const std::function<void(AnimationFrame&)>& on_frame,
                           const std::function<bool(int)>& with_mask = {}, const Job& job = {});

}  // namespace chiaro
