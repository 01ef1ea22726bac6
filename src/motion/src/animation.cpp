#include "chiaro/motion/animation.h"

#include "chiaro/core/error.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/params.h"

namespace chiaro {

PatternAnimation::PatternAnimation(const Pattern& pattern, const MotionParams& motion, std::optional<SoftenParams> soften,
                                   int width, int height, ExecutionContext& context)
    : pattern_(pattern), motion_(motion), base_(pattern.instances), width_(width), height_(height), pool_(context.pool()) {
  if (width < 1 || height < 1 || width > PatternParams::kMaxSize || height > PatternParams::kMaxSize) {
    throw Error("animate: the mask size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range [1, " +
                std::to_string(PatternParams::kMaxSize) + "]");
  }
  motion_.validate();
  if (soften) {
    soften->validate();
    assign_layers_and_colours(base_, *soften, pattern_.params.seed);
  }
  restart();
  if (soften) softener_ = std::make_unique<Softener>(*soften, width, height, context);
}

PatternAnimation::~PatternAnimation() = default;

void PatternAnimation::restart() {
  breeze_ = std::make_unique<BreezeMotion>(base_, double(pattern_.params.width) / pattern_.params.height, motion_,
                                           pattern_.params.seed, &pool_);
}

AnimationFrame PatternAnimation::frame(int f, bool with_mask, const Job& job) {
  if (f < 0) throw Error("animate: frame " + std::to_string(f) + " is negative");
  if (f < breeze_->frame()) restart();
  const bool render = with_mask && softener_;
  breeze_->seek(f, render ? job.part(0.0, 0.5) : job);
  AnimationFrame out;
  out.number = f;
  out.instances = breeze_->instances();
  out.excitations = breeze_->signal_values();
  if (with_mask) {
    if (softener_) {
      out.mask = softener_->render(pattern_.shapes, out.instances, pattern_.params.shape_size, false, job.part(0.5, 1.0)).mask;
    } else {
      out.mask = render_mask(pattern_.shapes, out.instances,
                             PlaneFrame{width_, height_, pattern_.params.shape_size, pattern_.params.wrap});
    }
  }
  return out;
}

std::size_t animate_frames(PatternAnimation& animation, const std::vector<int>& frames,
                           const std::function<void(AnimationFrame&)>& on_frame,
                           const std::function<bool(int)>& with_mask, const Job& job) {
  std::size_t done = 0;
  for (int f : frames) {
    if (job.cancelled()) return done;
    AnimationFrame frame = animation.frame(f, !with_mask || with_mask(f));
    if (on_frame) on_frame(frame);
    ++done;
    job.report(double(done) / double(frames.size()), "frame " + std::to_string(f));
  }
  if (frames.empty()) job.report(1.0, "no frames");
  return done;
}

}  // namespace chiaro
