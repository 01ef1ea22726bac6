// chiaro — random numbers.
//
// Mersenne Twister (std::mt19937_64, whose output sequence the C++ standard fixes), with
// our own conversions to uniform and normal variates, so the same seed gives the same
// numbers with any compiler and standard library. Independent streams come from
// (seed, stream, substream) through std::seed_seq (also fixed by the standard).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace chiaro {

class Rng {
 public:
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0, std::uint64_t substream = 0) {
    std::seed_seq seq{std::uint32_t(seed), std::uint32_t(seed >> 32), std::uint32_t(stream),
                      std::uint32_t(stream >> 32), std::uint32_t(substream),
                      std::uint32_t(substream >> 32)};
    engine_.seed(seq);
  }

  std::uint64_t bits() { return engine_(); }

  /// Uniform in [0, 1), 53 bits.
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (Lemire-free simple rejection; unbiased).
  std::uint64_t uniform_int(std::uint64_t n) {
    const std::uint64_t limit = ~std::uint64_t(0) - (~std::uint64_t(0) % n);
    std::uint64_t x;
    do x = engine_(); while (x >= limit);
    return x % n;
  }
  /// Standard normal variate (Box–Muller; one of the pair is discarded, no hidden state).
  double normal() {
    double u1;
    do u1 = uniform(); while (u1 <= 0.0);
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal(double mean, double sd) { return mean + sd * normal(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace chiaro
