// chiaro pattern — coarse to fine (docs/algorithms.md §1.9): above params.working_size the
// optimiser first fits a pattern at the working size, then refines it at the full size. The
// stage is part of the stepping state: step() runs it, so run(), Python and the studio share it.
//
// The coarse stage is an optimiser of its own on the guide resampled (an area average of the
// quantised guide, the same aspect ratio) to the working size on the longer side, with the
// same parameters; this optimiser steps it until its share is spent (90 % of max_iterations,
// 80 % of time_limit of the time spent in step(), or z below target_z). Its instances are
// plane fractions, like a saved pattern's, so the full-size stage continues from them
// exactly as `--continue` does: set_instances, then the coarse stage's iteration count, from
// which the candidates' random streams (seed, iteration, k) go on. Both stages are functions
// of the seed, the parameters and the guide (under an iteration budget, whether run() or
// repeated step()s drive them): the same bytes for any thread count.
#include <algorithm>
#include <cmath>

#include "chiaro/core/error.h"
#include "chiaro/pattern/coverage.h"
#include "chiaro/pattern/optimizer.h"

namespace chiaro {

namespace {

/// Area-averaging weights from n source samples onto m <= n: output i covers the source
/// interval [i n / m, (i + 1) n / m).
struct BoxWeights {
  std::vector<int> first;       ///< per output its first source sample
  std::vector<int> count;       ///< per output its sample count
  std::vector<double> weights;  ///< per output `count` weights summing to 1, concatenated
  std::vector<std::size_t> at;  ///< per output the start of its weights
};

BoxWeights box_weights(int n, int m) {
  BoxWeights w;
  const double s = double(n) / double(m);
  for (int i = 0; i < m; ++i) {
    const double a = i * s, b = (i + 1) * s;
    const int j0 = int(std::floor(a)), j1 = std::min(n, int(std::ceil(b)));
    w.first.push_back(j0);
    w.count.push_back(j1 - j0);
    w.at.push_back(w.weights.size());
    for (int j = j0; j < j1; ++j) w.weights.push_back((std::min(b, double(j + 1)) - std::max(a, double(j))) / s);
  }
  return w;
}

/// The quantised guide (width x height, 0..65535) averaged over areas onto w x h <= it.
Image downsample_guide(const std::vector<std::uint16_t>& guide_q, int width, int height, int w, int h) {
  const BoxWeights bx = box_weights(width, w), by = box_weights(height, h);
  std::vector<double> rows(std::size_t(w) * height);  // horizontal pass, then vertical
  for (int y = 0; y < height; ++y) {
    const std::uint16_t* src = guide_q.data() + std::size_t(y) * width;
    for (int x = 0; x < w; ++x) {
      double v = 0;
      const double* wt = bx.weights.data() + bx.at[std::size_t(x)];
      for (int k = 0; k < bx.count[std::size_t(x)]; ++k) v += wt[k] * double(src[bx.first[std::size_t(x)] + k]);
      rows[std::size_t(y) * w + x] = v;
    }
  }
  Image out(w, h, 1);
  for (int y = 0; y < h; ++y) {
    const double* wt = by.weights.data() + by.at[std::size_t(y)];
    for (int x = 0; x < w; ++x) {
      double v = 0;
      for (int k = 0; k < by.count[std::size_t(y)]; ++k) v += wt[k] * rows[std::size_t(by.first[std::size_t(y)] + k) * w + x];
      out.pixels[std::size_t(y) * w + x] = float(v / 65535.0);
    }
  }
  return out;
}

/// With weights (optimizer.h, "Weights"): the quantised weights averaged over the same areas
/// as downsample_guide's (`weight`), and the guide averaged with them, sum w V / sum w (the
/// unweighted average where sum w = 0), so that a pixel of weight 0 changes nothing.
Image downsample_weighted(const std::vector<std::uint16_t>& guide_q, const std::vector<std::uint8_t>& weight_q,
                          int width, int height, int w, int h, Image& weight) {
  const BoxWeights bx = box_weights(width, w), by = box_weights(height, h);
  std::vector<double> rows(std::size_t(w) * height * 3);  // per row sums of w V, w and V
  for (int y = 0; y < height; ++y) {
    const std::size_t o = std::size_t(y) * width;
    for (int x = 0; x < w; ++x) {
      double wv = 0, ws = 0, v = 0;
      const double* wt = bx.weights.data() + bx.at[std::size_t(x)];
      for (int k = 0; k < bx.count[std::size_t(x)]; ++k) {
        const std::size_t i = o + std::size_t(bx.first[std::size_t(x)] + k);
        wv += wt[k] * double(weight_q[i]) * double(guide_q[i]);
        ws += wt[k] * double(weight_q[i]);
        v += wt[k] * double(guide_q[i]);
      }
      double* r = rows.data() + (std::size_t(y) * w + x) * 3;
      r[0] = wv;
      r[1] = ws;
      r[2] = v;
    }
  }
  Image out(w, h, 1);
  weight = Image(w, h, 1);
  for (int y = 0; y < h; ++y) {
    const double* wt = by.weights.data() + by.at[std::size_t(y)];
    for (int x = 0; x < w; ++x) {
      double wv = 0, ws = 0, v = 0;
      for (int k = 0; k < by.count[std::size_t(y)]; ++k) {
        const double* r = rows.data() + (std::size_t(by.first[std::size_t(y)] + k) * w + x) * 3;
        wv += wt[k] * r[0];
        ws += wt[k] * r[1];
        v += wt[k] * r[2];
      }
      out.pixels[std::size_t(y) * w + x] = float((ws > 0 ? wv / ws : v) / 65535.0);
      weight.pixels[std::size_t(y) * w + x] = float(ws);
    }
  }
  return out;
}

}  // namespace

bool PatternOptimizer::coarse_to_fine() const {
  // A fresh optimisation of the sharp objective on the whole image, without locks, above the
  // working size, with an iteration, time or z limit to share between the stages.
  const int ws = params_.working_size;
  if (ws <= 0 || std::max(width_, height_) <= ws || iteration_ != 0 || soft() || has_region() || !frozen_.empty()) {
    return false;
  }
  if (params_.max_iterations > 0 && int(0.9 * params_.max_iterations) < 1) return false;  // no iteration to share
  return params_.max_iterations > 0 || params_.time_limit > 0.0 || params_.target_z > 0.0;
}

bool PatternOptimizer::coarse_spent() const {
  if (!coarse_) return false;
  if (coarse_iterations_ > 0 && coarse_->iterations() >= coarse_iterations_) return true;
  if (params_.time_limit > 0.0 && active_s() >= 0.8 * params_.time_limit) return true;
  return params_.target_z > 0.0 && coarse_->z() < params_.target_z;
}

void PatternOptimizer::update_stage() {
  if (!staged_) {
    staged_ = true;
    if (coarse_to_fine()) {
      const int ws = params_.working_size;
      const double s = double(ws) / double(std::max(width_, height_));
      const int w = std::max(1, int(std::lround(width_ * s))), h = std::max(1, int(std::lround(height_ * s)));
      PatternParams p = params_;
      p.width = w;
      p.height = h;
      p.working_size = 0;
      p.initial_instances = 0;  // the reference is handed over below
      // The stages' shares are this optimiser's to count (coarse_spent); the coarse
      // optimiser only steps.
      coarse_iterations_ = params_.max_iterations > 0 ? int(0.9 * params_.max_iterations) : 0;
      p.max_iterations = coarse_iterations_;
      p.time_limit = 0.0;
      p.target_z = 0.0;
      if (weight_q_.empty()) {
        coarse_ = std::make_unique<PatternOptimizer>(downsample_guide(guide_q_, width_, height_, w, h), shapes_, p, context_);
      } else {  // the weight averaged as the guide, the guide with it (downsample_weighted)
        Image weight;
        Image guide = downsample_weighted(guide_q_, weight_q_, width_, height_, w, h, weight);
        coarse_ = std::make_unique<PatternOptimizer>(std::move(guide), shapes_, p, context_);
        coarse_->set_weight(weight);
      }
      coarse_->set_instances(reference_);
      if (stop_hook_) coarse_->set_stop_hook(stop_hook_, hook_every_);
    }
  }
  if (coarse_spent()) end_stage();
}

void PatternOptimizer::drop_stage() {
  if (!coarse_) return;
  iteration_ = coarse_->iterations();
  coarse_.reset();
}

void PatternOptimizer::end_stage() {
  if (!coarse_) return;
  // The full-size reference continues from the coarse pattern, its iteration count and streams.
  std::vector<ShapeInstance> instances = coarse_->instances();
  const int n = coarse_->iterations();
  coarse_.reset();
  set_instances(std::move(instances));
  iteration_ = n;
}

std::optional<IterationStats> PatternOptimizer::step(const Job& job, Clock::time_point deadline) {
  const auto t0 = Clock::now();
  if (start_ns_ < 0) start_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count();
  struct Active {  // the time of this call counts as active, handovers included
    PatternOptimizer& o;
    Clock::time_point t0;
    ~Active() { o.active_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count(); }
  } active{*this, t0};
  update_stage();
  if (!coarse_) return step_here(job, deadline);
  std::optional<IterationStats> stats = coarse_->step(job, deadline);
  if (!stats) return stats;  // abandoned: the coarse stage goes on at the next step
  stats->elapsed_s = elapsed_s();  // the whole run's clock
  active_ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
  active.t0 = Clock::now();  // (counted up to here; the handover's time counts below)
  if (coarse_spent()) end_stage();  // right after the step that spends the share
  return stats;
}

}  // namespace chiaro
