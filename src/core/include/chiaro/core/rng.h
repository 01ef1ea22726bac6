// chiaro — random numbers: the one generator every stage uses.
//
// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014; it passes BigCrush): a 64-bit Weyl sequence through a bijective mixing
// function. It is written out here, with our own conversions to uniform and normal
// variates, so the same seed gives the same numbers with any compiler and standard library.
//
// Streams: `Rng(seed, stream, substream)` starts at a state hashed from the three numbers,
// and costs three mixes to make, so a stage can make one per unit of work that must not
// depend on scheduling (a candidate of an iteration, a pixel, a layer): that is how every
// result is the same bytes for any thread count. An Rng is a value; one object is not
// shared between threads.
#pragma once

#include <cmath>
#include <cstdint>

namespace chiaro {

class Rng {
 public:
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0, std::uint64_t substream = 0)
      : state_(mix(mix(mix(seed + kGamma) ^ (stream + kGamma)) ^ (substream + kGamma))) {}

  /// 64 uniformly distributed bits.
  std::uint64_t bits() { return mix(state_ += kGamma); }

  /// Uniform in [0, 1), 53 bits.
  double uniform() { return double(bits() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform in [0, 1) as a float, 24 bits (every value exactly representable).
  float uniform_float() { return float(bits() >> 40) * 0x1.0p-24f; }
  /// Uniform integer in [0, n), n > 0 (simple rejection; unbiased).
  std::uint64_t uniform_int(std::uint64_t n) {
    const std::uint64_t limit = ~std::uint64_t(0) - (~std::uint64_t(0) % n);
    std::uint64_t x;
    do x = bits(); while (x >= limit);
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

  /// SplitMix64's mixing function (a bijection of 64-bit words); also a good hash.
  static constexpr std::uint64_t mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

 private:
  static constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ULL;  ///< 2^64 / golden ratio, odd
  std::uint64_t state_;
};

}  // namespace chiaro
