#include <gtest/gtest.h>

#include <fftw3.h>

#include <cmath>
#include <complex>

#include "chiaro/core/error.h"
#include "chiaro/motion/excitation.h"
#include "chiaro/motion/fcm.h"
#include "chiaro/motion/oscillator.h"

using namespace chiaro;

namespace {

// Periodogram bins 0..N/2 of a real signal (an independent FFT, not the generator's).
std::vector<std::complex<double>> spectrum_of(const std::vector<float>& x) {
  const int n = int(x.size());
  std::vector<double> in(x.begin(), x.end());
  std::vector<std::complex<double>> out(std::size_t(n / 2 + 1));
  fftw_plan plan = fftw_plan_dft_r2c_1d(n, in.data(), reinterpret_cast<fftw_complex*>(out.data()), FFTW_ESTIMATE);
  fftw_execute(plan);
  fftw_destroy_plan(plan);
  return out;
}

double loglog_slope(const std::vector<std::complex<double>>& s, double df) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double p = std::norm(s[i]);
    if (p <= 0) continue;
    const double lx = std::log(double(i) * df), ly = std::log(p);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

TEST(Excitation, PowerSpectrumSlopeIsMinusTwoBeta) {
  for (double beta : {1.0, 2.0}) {
    SCOPED_TRACE(beta);
    ExcitationParams p;
    p.frames = 1 << 15;
    p.beta = beta;
    Rng rng(42);
    const auto x = make_excitation(p, rng);
    EXPECT_NEAR(loglog_slope(spectrum_of(x), p.fps / p.frames), -2 * beta, 0.15);
  }
}

TEST(Excitation, ZeroMeanUnitPeakUniformPhasesContinuousWrap) {
  ExcitationParams p;
  p.frames = 4096;
  p.beta = 2.0;
  Rng rng(7);
  const auto x = make_excitation(p, rng);
  double mean = 0, peak = 0, mean_step = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mean += x[i];
    peak = std::max(peak, double(std::abs(x[i])));
    if (i) mean_step += std::abs(x[i] - x[i - 1]);
  }
  mean_step /= double(x.size() - 1);
  EXPECT_NEAR(mean / double(x.size()), 0.0, 1e-6);  // bin 0 is zero
  EXPECT_NEAR(peak, 1.0, 1e-6);
  const auto s = spectrum_of(x);
  EXPECT_NEAR(std::abs(s[0]), 0.0, 1e-3);
  // Phases: chi-square over 8 equal bins of [-pi, pi].
  int counts[8] = {};
  for (std::size_t i = 1; i + 1 < s.size(); ++i) ++counts[std::min(7, int((std::arg(s[i]) + M_PI) / (2 * M_PI) * 8))];
  const double expected = double(s.size() - 2) / 8;
  double chi2 = 0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 24.3);  // 7 degrees of freedom, p = 0.001
  // Wrap-around: the step from the last frame to the first is an ordinary step.
  EXPECT_LT(std::abs(x.back() - x.front()), 5 * mean_step);
}

TEST(Excitation, SameSeedSameSignalAndBadParameters) {
  ExcitationParams p;
  Rng a(3), b(3), c(4);
  EXPECT_EQ(make_excitation(p, a), make_excitation(p, b));
  EXPECT_NE(make_excitation(p, c), make_excitation(p, a));
  p.beta = 0;
  EXPECT_THROW(make_excitation(p, a), Error);
}

TEST(Oscillator, StepResponseMatchesClosedForm) {
  const double fn = 1.0, zeta = 0.1, dt = 1.0 / 30;
  const Oscillator osc(fn, zeta, dt);
  const std::vector<float> load(300, 1.0f);  // a unit step at t = 0 (static deflection 1)
  const auto u = osc.respond(load);
  const double w = 2 * M_PI * fn, wd = w * std::sqrt(1 - zeta * zeta);
  double worst = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double t = double(i) * dt;
    const double exact = 1 - std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    worst = std::max(worst, std::abs(u[i] - exact));
  }
  EXPECT_LT(worst, 0.01);  // 1% of the static deflection
  EXPECT_EQ(u[0], 0.0f);   // at rest at frame 0
}

TEST(Oscillator, HarmonicLoadAtAndAwayFromResonance) {
  const double fn = 1.0, zeta = 0.05, dt = 1.0 / 30;
  // Away from resonance below and above; at 30 steps/s a load of f Hz has 30/f samples
  // per period, and its piecewise-linear form loses (sin x / x)^2, x = pi f / 30, of its
  // amplitude (0.7% at 1.4 Hz).
  for (double r : {1.0, 0.6, 1.4}) {
    SCOPED_TRACE(r);
    const Oscillator osc(fn, zeta, dt);
    std::vector<float> load(30 * 80);
    for (std::size_t i = 0; i < load.size(); ++i) load[i] = float(std::sin(2 * M_PI * r * fn * double(i) * dt));
    const auto u = osc.respond(load);
    double amplitude = 0;
    for (std::size_t i = u.size() - 30 * 10; i < u.size(); ++i) amplitude = std::max(amplitude, double(std::abs(u[i])));
    const double expected = 1 / std::sqrt((1 - r * r) * (1 - r * r) + (2 * zeta * r) * (2 * zeta * r));
    if (r == 1.0) {
      EXPECT_NEAR(expected, 1 / (2 * zeta), 1e-12);
    }
    EXPECT_NEAR(amplitude / expected, 1.0, 0.01);
  }
  EXPECT_THROW(Oscillator(1.0, 1.0, dt), Error);
  EXPECT_THROW(Oscillator(1.0, 0.0, dt), Error);
  EXPECT_THROW(Oscillator(0.0, 0.1, dt), Error);
}

TEST(Fcm, FindsTwoSeparatedClouds) {
  Rng rng(1);
  std::vector<Point2> pts;
  for (int i = 0; i < 100; ++i) pts.push_back({rng.normal(0, 0.5), rng.normal(0, 0.5)});
  for (int i = 0; i < 100; ++i) pts.push_back({rng.normal(10, 0.5), rng.normal(10, 0.5)});
  Rng init(2);
  const FuzzyClusters c = fuzzy_c_means(pts, 2, 2.0, init);
  std::vector<Point2> centres = c.centres;
  std::sort(centres.begin(), centres.end());
  EXPECT_NEAR(centres[0][0], 0, 0.2);
  EXPECT_NEAR(centres[0][1], 0, 0.2);
  EXPECT_NEAR(centres[1][0], 10, 0.2);
  EXPECT_NEAR(centres[1][1], 10, 0.2);
  for (const auto& row : c.membership) {
    double sum = 0;
    for (double u : row) {
      ASSERT_GE(u, 0.0);
      ASSERT_LE(u, 1.0);
      sum += u;
    }
    ASSERT_NEAR(sum, 1.0, 1e-9);
  }
  EXPECT_THROW(fuzzy_c_means(pts, 0, 2.0, init), Error);
  EXPECT_THROW(fuzzy_c_means(pts, 2, 1.0, init), Error);
}

TEST(Fcm, AssignmentFrequenciesFollowMemberships) {
  FuzzyClusters c;
  c.centres = {{0, 0}, {1, 1}, {2, 2}};
  c.membership.assign(20000, {0.2, 0.5, 0.3});
  Rng rng(9);
  const auto g = assign_by_membership(c, rng);
  int counts[3] = {};
  for (int x : g) ++counts[x];
  for (int j = 0; j < 3; ++j) {
    const double p = c.membership[0][std::size_t(j)];
    EXPECT_NEAR(counts[j] / 20000.0, p, 4 * std::sqrt(p * (1 - p) / 20000));
  }
}
