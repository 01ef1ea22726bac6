#include "chiaro/core/math.h"
#include "chiaro/motion/excitation.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <mutex>

#include "chiaro/core/error.h"
#include "chiaro/core/fftw_lock.h"

namespace chiaro {

std::vector<float> make_excitation(const ExcitationParams& p, Rng& rng) {
  const int n = p.frames;
  if (n < 2 || !(p.fps > 0) || !(p.beta > 0) || !(p.deviation >= 0)) {
    throw Error("excitation: need frames >= 2, fps > 0, beta > 0, deviation >= 0");
  }
  const int bins = n / 2 + 1;
  std::vector<std::complex<float>> spectrum(std::size_t(bins), 0.0f);
  const double df = p.fps / n;
  for (int i = 1; i < bins; ++i) {
    const double mu = 1.0 / std::pow(i * df, p.beta);
    const double magnitude = std::max(0.0, rng.normal(mu, p.deviation * mu));
    const double phase = rng.uniform(-kPi, kPi);
    if (n % 2 == 0 && i == n / 2) {
      spectrum[std::size_t(i)] = float(magnitude * std::cos(phase));  // Nyquist bin is real
    } else {
      spectrum[std::size_t(i)] = std::polar(float(magnitude), float(phase));
    }
  }
  std::vector<float> x(static_cast<std::size_t>(n));
  {
    fftwf_plan plan;
    {
      std::lock_guard<std::mutex> lock(fftw_planner_mutex());
      plan = fftwf_plan_dft_c2r_1d(n, reinterpret_cast<fftwf_complex*>(spectrum.data()), x.data(),
                                   FFTW_ESTIMATE | FFTW_UNALIGNED);
    }
    if (!plan) throw Error("excitation: FFTW could not plan a transform of " + std::to_string(n));
    fftwf_execute(plan);
    std::lock_guard<std::mutex> lock(fftw_planner_mutex());
    fftwf_destroy_plan(plan);
  }
  float peak = 0.0f;
  for (float v : x) peak = std::max(peak, std::abs(v));
  if (peak > 0.0f) {
    for (float& v : x) v /= peak;
  }
  return x;
}

}  // namespace chiaro
