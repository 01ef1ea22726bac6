#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "chiaro/core/rng.h"

using chiaro::Rng;

TEST(Rng, SameSeedSameSequence) {
  Rng a(7, 3, 9), b(7, 3, 9);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.bits(), b.bits());
}

TEST(Rng, StreamsDiffer) {
  Rng a(7, 3, 9), b(7, 3, 10), c(8, 3, 9);
  int same_b = 0, same_c = 0;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.bits();
    same_b += x == b.bits();
    same_c += x == c.bits();
  }
  EXPECT_EQ(same_b, 0);
  EXPECT_EQ(same_c, 0);
}

TEST(Rng, SplitMix64KnownValues) {
  // SplitMix64 from state 0 (Vigna's reference splitmix64.c): the first outputs are
  // 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f.
  constexpr std::uint64_t gamma = 0x9e3779b97f4a7c15ULL;
  EXPECT_EQ(Rng::mix(1 * gamma), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(Rng::mix(2 * gamma), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(Rng::mix(3 * gamma), 0x06c45d188009454fULL);
  // The stream key is hashed as the header says; the sequence then steps by gamma.
  const std::uint64_t seed = 42, stream = 7, substream = 3;
  std::uint64_t state = Rng::mix(Rng::mix(Rng::mix(seed + gamma) ^ (stream + gamma)) ^ (substream + gamma));
  Rng r(seed, stream, substream);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.bits(), Rng::mix(state += gamma));
}

TEST(Rng, NeighbouringStreamsAreUncorrelated) {
  // Stages key streams by consecutive integers (iterations, pixels): the first draws of
  // neighbouring streams must not be correlated. Correlation of n pairs: sd 1/sqrt(n).
  const int n = 100000;
  for (const bool sub : {false, true}) {
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
      const double x = sub ? Rng(1, 5, std::uint64_t(i)).uniform() : Rng(1, std::uint64_t(i)).uniform();
      const double y = sub ? Rng(1, 5, std::uint64_t(i) + 1).uniform() : Rng(1, std::uint64_t(i) + 1).uniform();
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    }
    const double cov = sxy / n - sx / n * sy / n;
    const double r = cov / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
    EXPECT_LT(std::abs(r), 5 / std::sqrt(double(n))) << (sub ? "substreams" : "streams");
  }
}

TEST(Rng, UniformFloatRange) {
  Rng r(9);
  double sum = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const float u = r.uniform_float();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    ASSERT_EQ(u * 16777216.0f, std::floor(u * 16777216.0f));  // 24 bits exactly
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
}

TEST(Rng, UniformMomentsAndRange) {
  Rng r(1);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Standard error of the mean: sqrt(1/12 / n) = 6.5e-4; allow 5 sigma.
  EXPECT_NEAR(mean, 0.5, 5 * 6.5e-4);
  EXPECT_NEAR(var, 1.0 / 12.0, 2e-3);
}

TEST(Rng, NormalMoments) {
  Rng r(2);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal(3.0, 2.0);
    sum += x;
    sum2 += (x - 3.0) * (x - 3.0);
    sum4 += std::pow((x - 3.0) / 2.0, 4);
  }
  EXPECT_NEAR(sum / n, 3.0, 5 * 2.0 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 4.0, 0.05);
  EXPECT_NEAR(sum4 / n, 3.0, 0.1);  // kurtosis of a normal distribution
}

TEST(Rng, UniformIntIsUnbiased) {
  Rng r(3);
  int counts[7] = {};
  const int n = 70000;
  for (int i = 0; i < n; ++i) ++counts[r.uniform_int(7)];
  double chi2 = 0;
  for (int c : counts) chi2 += (c - n / 7.0) * (c - n / 7.0) / (n / 7.0);
  EXPECT_LT(chi2, 22.46);  // chi-square, 6 degrees of freedom, p = 0.001
}
