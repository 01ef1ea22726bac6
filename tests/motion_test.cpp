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

// --- the breeze ---------------------------------------------------------------------

#include "chiaro/motion/breeze.h"
#include "chiaro/core/config.h"
#include "helpers.h"

namespace {

std::vector<ShapeInstance> grid_instances(int n) {
  std::vector<ShapeInstance> v;
  for (int i = 0; i < n; ++i) {
    ShapeInstance s;
    s.x = (i % 17) / 17.0 + 0.02;
    s.y = (i / 17) / double((n + 16) / 17) + 0.02;
    s.rot_z = i * 7.0;
    v.push_back(s);
  }
  return v;
}

}  // namespace

TEST(Breeze, MotionStaysWithinItsRanges) {
  MotionParams p;
  p.frames = 2000;
  p.group_along = 0.05;  // large excitations, so confinement has to act
  p.instance_tilt = 40;
  const auto base = grid_instances(120);
  BreezeMotion m(base, 1.0, p, 3);
  EXPECT_EQ(m.group_count(), 6);  // 120 instances / 20 per group
  double max_group = 0, max_tilt = 0, max_move = 0;
  for (int f = 0; f < 2000; ++f) {
    m.advance();
    const auto& g = m.group_offsets();
    for (std::size_t k = 0; k + 1 < g.size(); k += 2) max_group = std::max(max_group, std::hypot(g[k], g[k + 1]));
    const auto& o = m.instance_offsets();
    for (std::size_t k = 0; k < o.size(); ++k) {
      if (k % 5 < 2) max_tilt = std::max(max_tilt, std::abs(o[k]));
      if (k % 5 >= 3) max_move = std::max(max_move, std::abs(o[k]));
    }
  }
  EXPECT_LE(max_group, p.group_range + 1e-12);
  EXPECT_GT(max_group, 0.5 * p.group_range);  // it does move
  EXPECT_LE(max_tilt, p.instance_tilt_range);
  EXPECT_LE(max_move, p.instance_translate_range);
  // The instances stay within base + the two ranges.
  const auto now = m.instances();
  for (std::size_t i = 0; i < now.size(); ++i) {
    ASSERT_LE(std::abs(now[i].x - base[i].x), p.group_range + p.instance_translate_range + 1e-12);
  }
}

TEST(Breeze, FrameRangesAndSeeds) {
  MotionParams p;
  p.frames = 200;
  const auto base = grid_instances(60);
  BreezeMotion a(base, 1.5, p, 9), b(base, 1.5, p, 9), c(base, 1.5, p, 10);
  EXPECT_EQ(a.instances(), base);  // frame 0: at rest
  for (int f = 0; f < 250; ++f) a.advance();  // past N: the excitation wraps
  b.seek(250);
  EXPECT_EQ(a.instances(), b.instances());
  c.seek(250);
  EXPECT_NE(c.instances(), a.instances());
  EXPECT_THROW(b.seek(10), Error);
  EXPECT_EQ(a.signal_names().size(), a.signal_values().size());
  EXPECT_EQ(a.signal_names()[0], "group0_along");
  EXPECT_EQ(a.signal_names().back(), "inst59_y");
}

TEST(Breeze, BadParametersNameTheKey) {
  test::TempDir dir;
  auto error = [&](const std::string& toml) -> std::string {
    test::write_file(dir.file("m.toml"), toml);
    return test::error_of([&] {
      MotionParams p;
      read_motion_params(parse_config_file(dir.file("m.toml")), dir.file("m.toml"), p);
    });
  };
  EXPECT_NE(error("[motion]\nbeta_group = 0\n").find("motion.beta_group"), std::string::npos);
  EXPECT_NE(error("[motion]\nbeta_instance = -1\n").find("motion.beta_instance"), std::string::npos);
  EXPECT_NE(error("[motion]\ngroup_damping = 1.0\n").find("motion.group_damping"), std::string::npos);
  EXPECT_NE(error("[motion]\ninstance_damping = 0\n").find("motion.instance_damping"), std::string::npos);
  EXPECT_NE(error("[motion]\nwindspeed = 3\n").find("motion.windspeed: unknown key"), std::string::npos);
  EXPECT_EQ(error("[motion]\nframes = 100\nwind_direction = 45\n"), "");
}

// Class 3 (issue 28): the excitation's length is at most 10^5 frames (10^6 ran past 60 s at
// 5.5 GB before frame 1; a longer shot repeats it), and a breeze whose signals would exceed
// kMaxExcitationSamples is refused, naming motion.frames, before they are made.
TEST(Breeze, TheExcitationLengthIsBoundedAndSoAreItsSignals) {
  MotionParams p;
  p.frames = 1000000;
  EXPECT_NE(test::error_of([&] { p.validate(); }).find("frames"), std::string::npos);
  p.frames = 100000;
  EXPECT_NO_THROW(p.validate());
  // 400 instances: 20 groups -> 40 + 2000 signals of 10^5 frames = 2.04e8 samples > 2^27.
  const std::string e = test::error_of([&] { BreezeMotion(grid_instances(400), 1.0, p, 1); });
  EXPECT_NE(e.find("motion.frames = 100000"), std::string::npos) << e;
  EXPECT_NE(e.find("2040 excitation signals"), std::string::npos) << e;
  EXPECT_NE(e.find("motion.length"), std::string::npos) << e;
  p.frames = 2000;  // the default: 2040 x 2000 samples
  EXPECT_NO_THROW(BreezeMotion(grid_instances(400), 1.0, p, 1));
}
