#include "workers.h"

#include <chrono>
#include <exception>
#include <memory>
#include <vector>

#include "chiaro/core/error.h"
#include "chiaro/motion/animation.h"
#include "chiaro/soften/outputs.h"
#include "chiaro/soften/soften.h"

namespace chiaro::studio_app {

namespace {
double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}
}  // namespace

// --- SoftPreview --------------------------------------------------------------------------

SoftPreview::SoftPreview(ExecutionContext& context) : context_(context), thread_([this] { loop(); }) {}

SoftPreview::~SoftPreview() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void SoftPreview::request(std::uint64_t version, const Pattern& pattern, const SoftenParams& params, int width,
                          int height) {
  {
    std::lock_guard lock(mutex_);
    pending_ = Request{version, pattern, params, width, height};
    busy_ = true;
  }
  cv_.notify_all();
}

bool SoftPreview::take(Result& out) {
  std::lock_guard lock(mutex_);
  if (!result_) return false;
  out = std::move(*result_);
  result_.reset();
  return true;
}

void SoftPreview::loop() {
  for (;;) {
    Request req;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return quit_ || pending_.has_value(); });
      if (quit_) return;
      req = std::move(*pending_);
      pending_.reset();
    }
    Result r;
    r.version = req.version;
    const double t0 = now_s();
    try {
      // One Softener kept across requests: a [soften] change reuses its FFT plans and buffers.
      if (!softener_ || softener_->width() != req.width || softener_->height() != req.height) {
        softener_.reset();
        softener_ = std::make_unique<Softener>(req.params, req.width, req.height, context_);
      } else {
        softener_->set_params(req.params);
      }
      std::vector<ShapeInstance> instances = req.pattern.instances;
      r.mask = soften_pattern(*softener_, req.pattern, instances).mask;
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.seconds = now_s() - t0;
    std::lock_guard lock(mutex_);
    result_ = std::move(r);
    busy_ = pending_.has_value();
  }
}

// --- BreezePlayer -------------------------------------------------------------------------

BreezePlayer::BreezePlayer(ExecutionContext& context) : context_(context), thread_([this] { loop(); }) {}

BreezePlayer::~BreezePlayer() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    ++generation_;
  }
  cv_.notify_all();
  thread_.join();
}

void BreezePlayer::start(const Pattern& pattern, const MotionParams& motion, int width, int height) {
  {
    std::lock_guard lock(mutex_);
    inputs_ = Inputs{pattern, motion, width, height};
    ++generation_;
    frames_.clear();
    error_.clear();
    running_ = true;
  }
  cv_.notify_all();
}

void BreezePlayer::stop() {
  {
    std::lock_guard lock(mutex_);
    inputs_.reset();
    ++generation_;
    frames_.clear();
    running_ = false;
  }
  cv_.notify_all();
}

bool BreezePlayer::pop(Frame& out) {
  {
    std::lock_guard lock(mutex_);
    if (frames_.empty()) return false;
    out = std::move(frames_.front());
    frames_.pop_front();
  }
  cv_.notify_all();  // room for the worker
  return true;
}

std::string BreezePlayer::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void BreezePlayer::loop() {
  for (;;) {
    Inputs in;
    std::uint64_t gen;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return quit_ || inputs_.has_value(); });
      if (quit_) return;
      in = std::move(*inputs_);
      inputs_.reset();
      gen = generation_;
    }
    try {
      PatternAnimation anim(in.pattern, in.motion, std::nullopt, in.width, in.height, context_);
      const int last = anim.last_frame();
      double t_prev = now_s();
      for (int f = 1;; f = f >= last ? 1 : f + 1) {
        {
          std::unique_lock lock(mutex_);
          cv_.wait(lock, [&] { return quit_ || generation_ != gen || frames_.size() < kQueue; });
          if (quit_ || generation_ != gen) break;
        }
        AnimationFrame frame = anim.frame(f, true);
        const double t = now_s();
        const double dt = t - t_prev;
        t_prev = t;
        if (dt > 0) render_fps_ = 0.8 * render_fps_.load() + 0.2 / dt;
        std::lock_guard lock(mutex_);
        if (generation_ != gen) break;
        frames_.push_back(Frame{f, std::move(frame.mask)});
      }
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      if (generation_ == gen) {
        error_ = e.what();
        running_ = false;
      }
    }
  }
}

}  // namespace chiaro::studio_app
