// Unit tests of the thermal-wall kernel (SPEC §1): the emitted velocities' moments that every
// wall-stress and heat-flux measurement rests on, checked against values derived from SPEC §1
// by hand: v_x = U + sqrt(T) G → ⟨v_x⟩ = U, ⟨(v_x−U)²⟩ = T; v_z = sqrt(T) G → ⟨v_z²⟩ = T;
// Rayleigh P(|v_y|) = (|v_y|/T) exp(−v_y²/2T) → ⟨|v_y|⟩ = ∫ v²/T e^{−v²/2T} dv = sqrt(πT/2),
// ⟨v_y²⟩ = ∫ v³/T e^{−v²/2T} dv = 2T (m = 1).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granval/sim/thermal_wall.hpp"

using namespace granval::sim;

namespace {

struct Moments {
  double vx = 0, dvx2 = 0, vz2 = 0, vy_abs = 0, vy2 = 0;
  bool sign_ok = true, z_zero = true;
};

Moments sample(const ThermalWall& w, int M, std::uint64_t seed) {
  Rng rng(seed);
  Moments m;
  for (int i = 0; i < M; ++i) {
    const Vec3 v = w.emit(rng);
    m.vx += v.x;
    m.dvx2 += (v.x - w.U) * (v.x - w.U);
    m.vz2 += v.z * v.z;
    m.vy_abs += std::abs(v.y);
    m.vy2 += v.y * v.y;
    m.sign_ok &= (v.y * w.normal > 0);
    m.z_zero &= (v.z == 0.0);
  }
  m.vx /= M, m.dvx2 /= M, m.vz2 /= M, m.vy_abs /= M, m.vy2 /= M;
  return m;
}

}  // namespace

// Emitted flux moments, d = 3, hot moving upper wall (T = 10, U = 3.9, normal −1). Tolerance:
// 5 standard errors for M = 10⁶, from the exact variances: Var v_x = T, Var (v_x−U)² = 2T²,
// Var v_z² = 2T², Var |v_y| = (2 − π/2)T, Var v_y² = ⟨v_y⁴⟩ − 4T² = 8T² − 4T² = 4T².
TEST(ThermalWall, EmittedFluxMoments3D) {
  const ThermalWall w{10.0, 3.9, -1, 3, 1.0};
  const int M = 1000000;
  const Moments m = sample(w, M, 11);
  const double T = w.T, k = 5.0 / std::sqrt(double(M));
  EXPECT_NEAR(m.vx, w.U, k * std::sqrt(T));
  EXPECT_NEAR(m.dvx2, T, k * std::sqrt(2.0) * T);
  EXPECT_NEAR(m.vz2, T, k * std::sqrt(2.0) * T);
  EXPECT_NEAR(m.vy_abs, std::sqrt(std::numbers::pi * T / 2),
              k * std::sqrt((2 - std::numbers::pi / 2) * T));
  EXPECT_NEAR(m.vy2, 2 * T, k * 2 * T);
  EXPECT_TRUE(m.sign_ok);
}

// Same for d = 2 at the cold lower wall (T = 1, U = −3.9, normal +1): v_z stays exactly 0.
TEST(ThermalWall, EmittedFluxMoments2D) {
  const ThermalWall w{1.0, -3.9, +1, 2, 1.0};
  const int M = 1000000;
  const Moments m = sample(w, M, 12);
  const double T = w.T, k = 5.0 / std::sqrt(double(M));
  EXPECT_NEAR(m.vx, w.U, k * std::sqrt(T));
  EXPECT_NEAR(m.dvx2, T, k * std::sqrt(2.0) * T);
  EXPECT_NEAR(m.vy_abs, std::sqrt(std::numbers::pi * T / 2),
              k * std::sqrt((2 - std::numbers::pi / 2) * T));
  EXPECT_NEAR(m.vy2, 2 * T, k * 2 * T);
  EXPECT_TRUE(m.sign_ok);
  EXPECT_TRUE(m.z_zero);
}

// Mass m enters as sqrt(T/m): with m = 4 the variances are T/m (SPEC §1). Same tolerances.
TEST(ThermalWall, MassScalesVariance) {
  const ThermalWall w{2.0, 0.0, +1, 3, 4.0};
  const int M = 400000;
  const Moments m = sample(w, M, 13);
  const double s2 = w.T / w.m, k = 5.0 / std::sqrt(double(M));
  EXPECT_NEAR(m.dvx2, s2, k * std::sqrt(2.0) * s2);
  EXPECT_NEAR(m.vy2, 2 * s2, k * 2 * s2);
}

// reflect() tallies exactly the momentum and energy it gives the gas (Σ m(v_out − v_in) and
// Σ (m/2)(v_out² − v_in²)), which wall stresses and heat fluxes are computed from. Exact up to
// round-off: compared with an independent sum at 1e−9 relative.
TEST(ThermalWall, ReflectTalliesExchange) {
  const ThermalWall w{3.0, 1.5, +1, 3, 2.0};
  Rng rng(5), ref(5);
  WallTally t;
  Vec3 p{};
  double e = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 vin{0.1 * i, -1.0 - 0.01 * i, 0.3};
    const Vec3 vout = w.reflect(vin, rng, t);
    EXPECT_EQ(vout, w.emit(ref));  // reflect draws exactly what emit draws
    p += w.m * (vout - vin);
    e += 0.5 * w.m * (norm2(vout) - norm2(vin));
  }
  EXPECT_EQ(t.hits, 1000);
  EXPECT_NEAR(t.momentum_in.x, p.x, 1e-9 * std::abs(p.x));
  EXPECT_NEAR(t.momentum_in.y, p.y, 1e-9 * std::abs(p.y));
  EXPECT_NEAR(t.energy_in, e, 1e-9 * std::abs(e));
}
