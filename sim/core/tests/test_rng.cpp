// Unit tests of sim::Rng (xoshiro256++): the distributions every simulator draws from, and
// exact state save/restore (what checkpoints rely on for bit-identical resume).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "granval/sim/rng.hpp"

using granval::sim::Rng;

// Same seed → same stream; different seed → different stream (DESIGN: reproducibility).
TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.next();
    ASSERT_EQ(x, b.next());
    differs |= (x != c.next());
  }
  EXPECT_TRUE(differs);
}

// Restoring a saved state (including the cached Box–Muller deviate) continues the stream
// exactly: a checkpoint taken between the two deviates of a pair must not lose one.
TEST(Rng, StateRoundTripIsExact) {
  Rng a(7);
  a.normal();  // leaves a cached deviate
  const Rng::State s = a.state();
  std::vector<double> ref;
  for (int i = 0; i < 100; ++i) ref.push_back(i % 3 ? a.normal() : a.uniform());
  Rng b(999);
  b.set_state(s);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(ref[i], i % 3 ? b.normal() : b.uniform());
}

// uniform(): mean 1/2 and variance 1/12, uniform_pos() never 0. Tolerance 5 standard errors
// of the sample mean/variance for M = 10⁶ draws (statistical; fixed seed).
TEST(Rng, UniformMoments) {
  Rng r(1);
  const int M = 1000000;
  double s = 0, s2 = 0;
  for (int i = 0; i < M; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_GT(r.uniform_pos(), 0.0);
    s += u;
    s2 += u * u;
  }
  const double mean = s / M, var = s2 / M - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / M));
  // Var of (u−½)² for U(0,1) is 1/80 − 1/144 = 1/180.
  EXPECT_NEAR(var, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / M));
}

// normal(): mean 0, variance 1, fourth moment 3 (Gaussian). Tolerances: 5 standard errors
// (Var(G²) = 2, Var(G⁴) = 105 − 9 = 96), statistical.
TEST(Rng, NormalMoments) {
  Rng r(2);
  const int M = 1000000;
  double s = 0, s2 = 0, s4 = 0;
  for (int i = 0; i < M; ++i) {
    const double g = r.normal();
    s += g;
    s2 += g * g;
    s4 += g * g * g * g;
  }
  EXPECT_NEAR(s / M, 0.0, 5 / std::sqrt(M));
  EXPECT_NEAR(s2 / M, 1.0, 5 * std::sqrt(2.0 / M));
  EXPECT_NEAR(s4 / M, 3.0, 5 * std::sqrt(96.0 / M));
}

// below(n): values in [0, n) and equally frequent. χ² over n = 7 bins with 6 dof; the 1e−4
// upper quantile of χ²(6) is 27.9 (statistical; fixed seed).
TEST(Rng, BelowIsUniformInRange) {
  Rng r(3);
  const int n = 7, M = 700000;
  std::vector<int> count(n, 0);
  for (int i = 0; i < M; ++i) {
    const auto k = r.below(n);
    ASSERT_LT(k, static_cast<std::uint64_t>(n));
    ++count[k];
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - M / n) * (c - M / n) / double(M / n);
  EXPECT_LT(chi2, 27.9);
}
