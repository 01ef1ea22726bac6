// chiaro pattern — coarse to fine (docs/algorithms.md §1.9): above params.working_size the
// optimiser first fits a pattern at the working size, then refines it at the full size.
//
// The coarse stage is an optimiser of its own on the guide resampled (an area average of the
// quantised guide, the same aspect ratio) to the working size on the longer side, with the
// same parameters but 90 % of max_iterations and 80 % of time_limit (of the whole run's
// clock). Its instances are plane fractions, like a saved pattern's, so the full-size stage
// continues from them exactly as `--continue` does: set_instances, then set_iterations(n) at
// the coarse stage's iteration count, from which the candidates' random streams (seed,
// iteration, k) go on. Both stages are functions of the seed, the parameters and the guide:
// the same bytes for any thread count.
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

}  // namespace

bool PatternOptimizer::coarse_to_fine() const {
  // A fresh run of the sharp objective on the whole image, without locks, above the working
  // size, with an iteration or time limit to share between the stages.
  const int ws = params_.working_size;
  if (ws <= 0 || std::max(width_, height_) <= ws || iteration_ != 0 || soft() || has_region() || !frozen_.empty()) {
    return false;
  }
  if (params_.max_iterations > 0 && int(0.9 * params_.max_iterations) < 1) return false;  // no iteration to share
  return params_.max_iterations > 0 || params_.time_limit > 0.0 || params_.target_z > 0.0;
}

StopReason PatternOptimizer::run_coarse(const std::function<void(const IterationStats&)>& on_iteration, const Job& job) {
  const int ws = params_.working_size;
  const double s = double(ws) / double(std::max(width_, height_));
  const int w = std::max(1, int(std::lround(width_ * s))), h = std::max(1, int(std::lround(height_ * s)));
  PatternParams p = params_;
  p.width = w;
  p.height = h;
  p.working_size = 0;
  p.initial_instances = 0;  // the reference is handed over below
  p.max_iterations = params_.max_iterations > 0 ? int(0.9 * params_.max_iterations) : 0;
  // 80 % of the run's time (its clock started before the coarse optimiser was made); never
  // 0, which would be "off".
  if (params_.time_limit > 0.0) p.time_limit = std::max(1e-9, 0.8 * params_.time_limit - elapsed_s());
  coarse_ = std::make_unique<PatternOptimizer>(downsample_guide(guide_q_, width_, height_, w, h), shapes_, p, context_);
  coarse_->set_instances(reference_);
  // Progress as the whole run's: its iterations and time against the whole run's limits.
  Job part;
  part.cancel = job.cancel;
  if (job.progress) {
    part.progress = [&](double, std::string_view message) {
      if (message == "done") return;  // the coarse stage's end is not the run's
      double f = 0.0;
      if (params_.max_iterations > 0) f = std::max(f, double(coarse_->iterations()) / params_.max_iterations);
      if (params_.time_limit > 0.0) f = std::max(f, elapsed_s() / params_.time_limit);
      job.report(std::min(f, 1.0), message);
    };
  }
  const StopReason stop = coarse_->run(
      [&](const IterationStats& stats) {
        if (!on_iteration) return;
        IterationStats st = stats;
        st.elapsed_s = elapsed_s();  // the whole run's clock
        on_iteration(st);
      },
      part);
  // The full-size reference continues from the coarse pattern, its iteration count and streams.
  std::vector<ShapeInstance> instances = coarse_->instances();
  const int n = coarse_->iterations();
  coarse_.reset();
  set_instances(std::move(instances));
  set_iterations(n);
  return stop;
}

}  // namespace chiaro
