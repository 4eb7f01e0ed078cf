// Unit tests of the initial state (initial_state.hpp): the theory start meets the walls'
// temperatures and velocities, its drawn heights follow n(y) = p/T(y) (the pressure is uniform,
// SPEC §5), and "linear" is the uniform gas with linear T and u_x.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "granval/cases/load.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/initial_state.hpp"

using namespace granval;
using namespace granval::sim;

namespace {

Geometry system_geometry(const char* name) {
  const cases::Case c = cases::load_case(std::string(GRANVAL_SOURCE_DIR) + "/cases/" + name);
  return make_geometry(c.physics, 1.0);
}

// Fraction of N heights drawn in each of L equal layers.
std::vector<double> histogram(const InitialState& s, const Geometry& g, int L, int N) {
  Rng rng(7);
  std::vector<double> f(L, 0.0);
  for (int i = 0; i < N; ++i) {
    const double y = s.draw_y(rng);
    EXPECT_GE(y, g.y_lo);
    EXPECT_LE(y, g.y_hi);
    f[std::min(L - 1, static_cast<int>((y - g.y_lo) / g.h * L))] += 1.0 / N;
  }
  return f;
}

}  // namespace

TEST(InitialState, TheoryStartMeetsTheWallsAndDrawsTheDensity) {
  const Geometry g = system_geometry("system_E.toml");
  const InitialState s(g, cases::Sampling::Start::theory);
  EXPECT_NE(s.description().find("theory"), std::string::npos) << s.description();
  // The walls' values, to the tabulation's interpolation error (2048 points).
  EXPECT_NEAR(s.T(g.y_lo), g.T_lo, 1e-9);
  EXPECT_NEAR(s.T(g.y_hi), g.T_hi, 1e-3 * g.T_hi);
  EXPECT_NEAR(s.u(g.y_lo), g.U_lo, 1e-3);
  EXPECT_NEAR(s.u(g.y_hi), g.U_hi, 1e-3);
  // Heights follow n ∝ 1/T: layer k holds ∫ T^{-1} dy / ∫ T^{-1} dy (midpoint sums of 1/T on
  // 64 points per layer). Binomial error of a fraction f from N draws: sqrt(f(1−f)/N) ≈ 1e-3;
  // 5σ.
  const int L = 10, N = 200000;
  const std::vector<double> f = histogram(s, g, L, N);
  std::vector<double> w(L, 0.0);
  double total = 0.0;
  for (int k = 0; k < L; ++k)
    for (int j = 0; j < 64; ++j) {
      const double y = g.y_lo + g.h * (k + (j + 0.5) / 64.0) / L;
      w[k] += 1.0 / s.T(y), total += 1.0 / s.T(y);
    }
  for (int k = 0; k < L; ++k) {
    const double expect = w[k] / total;
    EXPECT_NEAR(f[k], expect, 5.0 * std::sqrt(expect * (1 - expect) / N)) << "layer " << k;
  }
  // And the density is not uniform (T_ratio = 10 for system E: the cold side holds more).
  EXPECT_GT(f[0], 2.0 * f[L - 1]);
}

TEST(InitialState, LinearStartIsUniformWithLinearTemperatureAndVelocity) {
  const Geometry g = system_geometry("system_E.toml");
  const InitialState s(g, cases::Sampling::Start::linear);
  EXPECT_NE(s.description().find("linear"), std::string::npos) << s.description();
  const double mid = 0.5 * (g.y_lo + g.y_hi);
  EXPECT_NEAR(s.T(mid), 0.5 * (g.T_lo + g.T_hi), 1e-9);
  EXPECT_NEAR(s.u(mid), 0.5 * (g.U_lo + g.U_hi), 1e-9);
  const int L = 10, N = 200000;
  for (double f : histogram(s, g, L, N)) EXPECT_NEAR(f, 0.1, 5.0 * std::sqrt(0.09 / N));
}
