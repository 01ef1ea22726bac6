#include "chiaro/core/math.h"
#include "chiaro/motion/excitation.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <mutex>
#include <string>

#include "chiaro/core/error.h"
#include "chiaro/core/fftw_lock.h"

namespace chiaro {

ExcitationMaker::ExcitationMaker(const ExcitationParams& p) : params_(p) {
  const int n = p.frames;
  if (n < 2 || !(p.fps > 0) || !(p.beta > 0) || !(p.deviation >= 0)) {
    throw Error("excitation: need frames >= 2, fps > 0, beta > 0, deviation >= 0");
  }
  const int bins = n / 2 + 1;
  const double df = p.fps / n;
  mean_.assign(std::size_t(bins), 0.0);
  for (int i = 1; i < bins; ++i) mean_[std::size_t(i)] = 1.0 / std::pow(i * df, p.beta);
  // Planned on arrays of its own; make() runs it on others (FFTW's new-array execute, which
  // is thread-safe; FFTW_UNALIGNED: any alignment, the same algorithm as a plan per signal).
  std::vector<std::complex<float>> spectrum(static_cast<std::size_t>(bins));
  std::vector<float> x(static_cast<std::size_t>(n));
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  plan_ = fftwf_plan_dft_c2r_1d(n, reinterpret_cast<fftwf_complex*>(spectrum.data()), x.data(),
                                FFTW_ESTIMATE | FFTW_UNALIGNED);
  if (!plan_) throw Error("excitation: FFTW could not plan a transform of " + std::to_string(n));
}

ExcitationMaker::~ExcitationMaker() {
  std::lock_guard<std::mutex> lock(fftw_planner_mutex());
  fftwf_destroy_plan(static_cast<fftwf_plan>(plan_));
}

std::vector<float> ExcitationMaker::make(Rng& rng) const {
  const int n = params_.frames;
  const int bins = n / 2 + 1;
  std::vector<std::complex<float>> spectrum(std::size_t(bins), 0.0f);
  for (int i = 1; i < bins; ++i) {
    const double mu = mean_[std::size_t(i)];
    const double magnitude = std::max(0.0, rng.normal(mu, params_.deviation * mu));
    const double phase = rng.uniform(-kPi, kPi);
    if (n % 2 == 0 && i == n / 2) {
      spectrum[std::size_t(i)] = float(magnitude * std::cos(phase));  // Nyquist bin is real
    } else {
      spectrum[std::size_t(i)] = std::polar(float(magnitude), float(phase));
    }
  }
  std::vector<float> x(static_cast<std::size_t>(n));
  fftwf_execute_dft_c2r(static_cast<fftwf_plan>(plan_), reinterpret_cast<fftwf_complex*>(spectrum.data()), x.data());
  float peak = 0.0f;
  for (float v : x) peak = std::max(peak, std::abs(v));
  if (peak > 0.0f) {
    for (float& v : x) v /= peak;
  }
  return x;
}

std::vector<float> make_excitation(const ExcitationParams& p, Rng& rng) { return ExcitationMaker(p).make(rng); }

}  // namespace chiaro
