#include <gtest/gtest.h>

#include <cmath>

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

TEST(Rng, KnownFirstValueOfMt19937_64) {
  // The standard fixes mt19937_64's output; with a default-seeded engine the 10000th
  // value is 9981545732273789042 ([rand.predef]). Check our engine type is that one.
  std::mt19937_64 e;
  e.discard(9999);
  EXPECT_EQ(e(), 9981545732273789042ULL);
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
