// Tests of the NS (SPEC §3) and Grad (SPEC §4) coefficients and of the closed forms.
#include "granval/theory/coefficients.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace gt = granval::theory;

namespace {
std::vector<double> alphas() {
  std::vector<double> v;
  for (double a = 0.2; a < 1.0 + 1e-9; a += 0.05) v.push_back(std::min(a, 1.0));
  return v;
}
double rel(double x, double ref) {
  return std::abs(x - ref) / std::max(std::abs(ref), 1e-300);
}
}  // namespace

TEST(GradCoefficients, ResidualsBelow1e12OnGrid) {
  // [B.4–B.8] and [G.γ] hold at the returned solution to round-off (< 1e-12 relative to the
  // equations' terms) on α ∈ [0.2, 1], a ∈ [0, 1.5], d = 2, 3, and the solution is reported
  // physical exactly for a < a_Δ (SPEC §4). Grid spacing 0.01 in a includes points within 0.01
  // of a_Δ, where λ* and φ* are large.
  int n_phys = 0, n_not = 0;
  for (int d : {2, 3})
    for (double al : alphas())
      for (int i = 0; i <= 150; ++i) {
        const double a = 0.01 * i;
        const gt::GradResult r = gt::grad(al, a, d);
        if (a < gt::a_Delta(al, d)) {
          ASSERT_TRUE(r.physical) << "d=" << d << " alpha=" << al << " a=" << a << ": " << r.why;
          EXPECT_TRUE(r.why.empty());
          const gt::GradResiduals res = gt::grad_residuals(al, a, d, r.sol);
          for (double x : {res.b4, res.b5, res.b6, res.b7, res.b8, res.g_gamma})
            EXPECT_LT(x, 1e-12) << "d=" << d << " alpha=" << al << " a=" << a;
          ++n_phys;
        } else {
          EXPECT_FALSE(r.physical) << "d=" << d << " alpha=" << al << " a=" << a;
          EXPECT_NE(r.why.find("a_Delta"), std::string::npos) << r.why;
          ++n_not;
        }
      }
  EXPECT_GT(n_phys, 1000);
  EXPECT_GT(n_not, 100);
}

TEST(GradCoefficients, QuadraticMatchesLinearSystem) {
  // The quadratic Q(γ) = Q2γ² + Q1γ + Q0 derived by elimination must equal Δ(γ)·([G.γ]
  // residual) built from an independent Eigen solve of [B.4–B.8] at arbitrary γ (not only at
  // the root). Tolerance 1e-12 relative: round-off of a 5×5 solve with O(1) condition.
  for (int d : {2, 3})
    for (double al : {0.3, 0.7, 0.9, 1.0})
      for (double a : {0.0, 0.2, 0.6, 1.3})
        for (double g : {-0.5, -0.1, 0.0, 0.05, 0.3}) {
          const gt::GradSolution s = gt::grad_linear(al, a, g, d);
          const double dd = d, c0 = (dd - 1) / (dd * (dd + 2));
          const double G = g * s.lambda - c0 * (s.eta * a * a - 0.5 * dd * gt::zeta_star(al, d));
          const gt::GradQuadratic q = gt::grad_quadratic(al, a, d);
          const double Q = (q.q2 * g + q.q1) * g + q.q0;
          const double D = gt::grad_Delta(al, a, g, d);
          EXPECT_NEAR(
              Q, D * G,
              1e-12 * (std::abs(Q) + std::abs(q.q0) + std::abs(q.q1 * g) + std::abs(q.q2 * g * g)))
              << d << " " << al << " " << a << " " << g;
        }
}

TEST(GradCoefficients, SmallShearMatchesClosedForms) {
  // The general path at a = 1e-6 … 1e-8 agrees with the a → 0 closed forms of SPEC §4 to 1e-8
  // (relative). The deviation is O(a²) (all quantities even in a, φ*/a too), so 1e-8 is loose.
  for (int d : {2, 3})
    for (double al : alphas()) {
      const gt::GradSolution c = gt::grad_a0(al, d);
      EXPECT_DOUBLE_EQ(c.gamma, gt::gamma0(al, d));
      for (double a : {1e-6, 1e-7, 1e-8}) {
        const gt::GradResult r = gt::grad(al, a, d);
        ASSERT_TRUE(r.physical);
        // γ − γ0 = O(a²); at α = 1, γ0 = 0 and γ ≈ 0.1 a² ≤ 1e-13, hence the absolute floor.
        EXPECT_LT(std::abs(r.sol.gamma - c.gamma), 1e-8 * std::abs(c.gamma) + 1e-12)
            << d << " " << al;
        EXPECT_LT(rel(r.sol.eta, c.eta), 1e-8) << d << " " << al;
        EXPECT_LT(rel(r.sol.lambda, c.lambda), 1e-8);
        EXPECT_LT(rel(r.sol.theta_x, c.theta_x), 1e-8);
        EXPECT_LT(rel(r.sol.theta_y, c.theta_y), 1e-8);
        EXPECT_LT(rel(r.sol.phi / a, c.phi), 1e-8) << d << " " << al;
      }
      // a = 0 itself (the 5×5 system [B.4–B.8] is singular there; the scaled one is not).
      const gt::GradResult r0 = gt::grad(al, 0.0, d);
      ASSERT_TRUE(r0.physical);
      EXPECT_EQ(r0.sol.phi, 0.0);
      EXPECT_LT(rel(r0.sol.eta, c.eta), 1e-12);
    }
}

TEST(GradCoefficients, SpecReferenceValuesD3Alpha09) {
  // SPEC §4 quotes, for d = 3, α = 0.9: η*(a→0) = 1.228645, φ*/a = 3.242375 (7 digits: ±5e-7),
  // a_LTu ≈ 0.3587, a_Δ = 1.0209 (±5e-5). These check the formulas, not the code against itself.
  const gt::GradSolution c = gt::grad_a0(0.9, 3);
  EXPECT_NEAR(c.eta, 1.228645, 5e-7);
  EXPECT_NEAR(c.phi, 3.242375, 5e-7);
  EXPECT_NEAR(gt::a_LTu(0.9, 3), 0.3587, 5e-5);
  EXPECT_NEAR(gt::a_Delta(0.9, 3), 1.0209, 5e-5);
  // The seed's printed (3d²−10d+4) in φ*/a is a typo: with it the closed form misses the limit
  // of the general path by far more than round-off.
  const double phi_general = gt::grad(0.9, 1e-7, 3).sol.phi / 1e-7;
  EXPECT_NEAR(phi_general, 3.242375, 5e-7);
  const double d = 3, z = gt::zeta_star(0.9, 3), b1 = gt::beta1(0.9, 3), b2 = gt::beta2(0.9, 3);
  const double bb = b1 + z, d2 = (d + 2) * (d + 2);
  const double R =
      (d2 * b1 + (3 * d * d + 10 * d - 4) * z) / (d2 * b1 + 2 * (d * d + 3 * d - 2) * z);
  const double phi_typo =
      R * (d + 4) *
      (d * d2 * b1 * b1 + b1 * (d2 * (d - 1) * b2 + 2 * d * d * (2 * d + 7) * z) +
       d * z * (3 * (d + 2) * (d - 1) * b2 + (3 * d * d - 10 * d + 4) * z)) /
      ((d - 1) * d2 * (d + 2) * b2 * b2 * bb * bb);
  EXPECT_GT(std::abs(phi_typo - phi_general), 1e-3) << phi_typo;
  RecordProperty("phi_over_a_typo_formula", std::to_string(phi_typo));
}

TEST(GradCoefficients, ADeltaIsWhereDeltaVanishesOnPhysicalBranch) {
  // SPEC §4's closed form a_Δ is checked against the elimination: at a = a_Δ both Δ(γ = 0) and
  // Q0 vanish (so γ = 0 is a root of [G.γ] and λ* = Nλ/Δ diverges); just below a_Δ the physical
  // γ tends to 0⁺ and λ*, φ* grow like 1/(a_Δ − a). Tolerances: round-off of O(1) terms, 1e-12.
  for (int d : {2, 3})
    for (double al : alphas()) {
      const double aD = gt::a_Delta(al, d);
      const gt::GradQuadratic q = gt::grad_quadratic(al, aD, d);
      EXPECT_NEAR(gt::grad_Delta(al, aD, 0.0, d), 0.0, 1e-12) << d << " " << al;
      EXPECT_NEAR(q.q0, 0.0, 1e-12) << d << " " << al;
      const gt::GradResult r1 = gt::grad(al, aD * (1 - 1e-4), d);
      const gt::GradResult r2 = gt::grad(al, aD * (1 - 1e-6), d);
      ASSERT_TRUE(r1.physical && r2.physical);
      EXPECT_GT(r2.sol.gamma, 0.0);
      EXPECT_LT(r2.sol.gamma, r1.sol.gamma);
      EXPECT_NEAR(r2.sol.lambda / r1.sol.lambda, 100.0, 1.0) << d << " " << al;  // ∝ 1/(a_Δ − a)
      // Residuals stay at round-off down to 1 − a/a_Δ = 1e-6 (Newton polish of the full system).
      for (const gt::GradResult* r : {&r1, &r2}) {
        const double a = (r == &r1) ? aD * (1 - 1e-4) : aD * (1 - 1e-6);
        const gt::GradResiduals res = gt::grad_residuals(al, a, d, r->sol);
        for (double x : {res.b4, res.b5, res.b6, res.b7, res.b8, res.g_gamma})
          EXPECT_LT(x, 1e-12) << d << " " << al << " " << a;
      }
    }
}

TEST(GradCoefficients, GammaVanishesAtALTu) {
  // [§4 a_LTu] is the root of γ(α, a): |γ(a_LTu)| < 1e-12 (round-off of the quadratic root).
  for (int d : {2, 3})
    for (double al : alphas()) {
      const gt::GradResult r = gt::grad(al, gt::a_LTu(al, d), d);
      ASSERT_TRUE(r.physical);
      EXPECT_LT(std::abs(r.sol.gamma), 1e-12) << d << " " << al;
    }
}

TEST(GradCoefficients, ElasticLimit) {
  // SPEC §4: α → 1, a → 0 gives θ → 1, λ* → 1, η* → 1, γ → 0, φ*/a → (2d−1)(d+4)/((d−1)(d+2)).
  // At α = 1 exactly and a = 1e-7 the deviations are O(a²) = 1e-14; tolerance 1e-10.
  for (int d : {2, 3}) {
    const double dd = d, a = 1e-7;
    const gt::GradResult r = gt::grad(1.0, a, d);
    ASSERT_TRUE(r.physical);
    EXPECT_NEAR(r.sol.theta_x, 1.0, 1e-10);
    EXPECT_NEAR(r.sol.theta_y, 1.0, 1e-10);
    EXPECT_NEAR(r.sol.lambda, 1.0, 1e-10);
    EXPECT_NEAR(r.sol.eta, 1.0, 1e-10);
    EXPECT_NEAR(r.sol.gamma, 0.0, 1e-10);
    EXPECT_NEAR(r.sol.phi / a, (2 * dd - 1) * (dd + 4) / ((dd - 1) * (dd + 2)), 1e-10);
    const gt::GradSolution c = gt::grad_a0(1.0, d);
    EXPECT_NEAR(c.phi, (2 * dd - 1) * (dd + 4) / ((dd - 1) * (dd + 2)), 1e-14);
    EXPECT_EQ(gt::a_LTu(1.0, d), 0.0);
    EXPECT_EQ(gt::dT_LTy_max(1.0, d), 0.0);
  }
}

TEST(GradCoefficients, GammaIncreasingOnZeroToALTu) {
  // SPEC §4 inverts γ(α, a) = −δT*²/4 on [0, a_LTu]; that needs γ strictly increasing there.
  for (int d : {2, 3})
    for (double al : alphas()) {
      if (al == 1.0) continue;  // a_LTu = 0
      const double aU = gt::a_LTu(al, d);
      double prev = gt::grad(al, 0.0, d).sol.gamma;
      for (int i = 1; i <= 200; ++i) {
        const double g = gt::grad(al, aU * i / 200.0, d).sol.gamma;
        EXPECT_GT(g, prev) << d << " " << al << " " << i;
        prev = g;
      }
    }
}

TEST(GradCoefficients, BeyondADeltaAndComplexRootsReported) {
  // Outside Grad's physical range no number is returned and `why` says which limit applies:
  // a ≥ a_Δ (SPEC §4), and in addition "complex" where the roots of [G.γ] are complex
  // (a ≥ a_complex, which SPEC puts at 1.44–2.25; always beyond a_Δ).
  for (int d : {2, 3})
    for (double al : alphas()) {
      const double aD = gt::a_Delta(al, d), ac = gt::a_complex(al, d);
      EXPECT_GT(ac, aD) << d << " " << al;
      EXPECT_GT(ac, 1.4);
      EXPECT_LT(ac, 2.3);
      const gt::GradResult at = gt::grad(al, aD, d);
      EXPECT_FALSE(at.physical);
      EXPECT_EQ(at.why.find("complex"), std::string::npos) << at.why;
      const gt::GradResult beyond = gt::grad(al, 1.001 * ac, d);
      EXPECT_FALSE(beyond.physical);
      EXPECT_NE(beyond.why.find("complex"), std::string::npos) << beyond.why;
      // The discriminant really changes sign at a_complex.
      for (double f : {0.999, 1.001}) {
        const gt::GradQuadratic q = gt::grad_quadratic(al, f * ac, d);
        const double disc = q.q1 * q.q1 - 4 * q.q2 * q.q0;
        EXPECT_EQ(disc > 0, f < 1.0) << d << " " << al;
      }
    }
  EXPECT_THROW(gt::dT_LTy(0.9, 1.5, 3), std::domain_error);
}

TEST(GradCoefficients, PhysicalRootIsLargerAndOtherRootUnphysical) {
  // SPEC §4: the physical root is the larger real root; the other is negative (≈ −0.25…−0.7)
  // and is not a state. Checked on the grid below a_Δ: other root < physical root and < 0,
  // and Δ > 0, λ* > 0 on the physical branch.
  double other_min = 0, other_max = -1e9;
  for (int d : {2, 3})
    for (double al : alphas())
      for (double f = 0.0; f < 0.999; f += 0.02) {
        const double a = f * gt::a_Delta(al, d);
        const gt::GradResult r = gt::grad(al, a, d);
        ASSERT_TRUE(r.physical);
        const gt::GradQuadratic q = gt::grad_quadratic(al, a, d);
        const double other = -q.q1 / q.q2 - r.sol.gamma;  // sum of the roots is −Q1/Q2
        EXPECT_LT(other, r.sol.gamma);
        EXPECT_LT(other, -0.1);
        other_min = std::min(other_min, other);
        other_max = std::max(other_max, other);
        EXPECT_GT(gt::grad_Delta(al, a, r.sol.gamma, d), 0.0);
        EXPECT_GT(r.sol.lambda, 0.0);
      }
  RecordProperty("other_root_min", std::to_string(other_min));
  RecordProperty("other_root_max", std::to_string(other_max));
}

TEST(NSCoefficients, ElasticLimitAndLinearGamma) {
  // SPEC §3 at α = 1: ζ* = 0, β1 = β2 = 1, so η*_NS = κ*_NS = λ*_NS = 1 and μ*_NS = 0 (exact).
  // γ_NS is linear in a² (tested by the second difference in a², round-off 1e-14) and vanishes
  // at a² = dζ*/(2η*_NS).
  for (int d : {2, 3}) {
    const gt::NSCoefficients n = gt::ns_coefficients(1.0, d);
    EXPECT_EQ(n.zeta, 0.0);
    EXPECT_DOUBLE_EQ(n.eta, 1.0);
    EXPECT_DOUBLE_EQ(n.kappa, 1.0);
    EXPECT_DOUBLE_EQ(n.mu, 0.0);
    EXPECT_DOUBLE_EQ(n.lambda, 1.0);
    for (double al : {0.3, 0.9}) {
      const gt::NSCoefficients m = gt::ns_coefficients(al, d);
      EXPECT_DOUBLE_EQ(m.lambda, m.kappa - m.mu);
      const double g0 = gt::gamma_ns(al, 0, d), g1 = gt::gamma_ns(al, 1, d),
                   g2 = gt::gamma_ns(al, std::sqrt(2.0), d);
      EXPECT_NEAR(g2 - 2 * g1 + g0, 0.0, 1e-14);
      EXPECT_NEAR(gt::gamma_ns(al, std::sqrt(d * m.zeta / (2 * m.eta)), d), 0.0, 1e-15);
      EXPECT_LT(g0, 0.0);
    }
    EXPECT_EQ(gt::ns_convention(3).c_eta, 1.016);
  }
  EXPECT_THROW(gt::ns_coefficients(1.2, 3), std::invalid_argument);
  EXPECT_THROW(gt::ns_coefficients(0.9, 4), std::invalid_argument);
  EXPECT_THROW(gt::grad(0.9, -0.1, 3), std::invalid_argument);
}

TEST(PhaseDiagram, ALTyInvertsGammaAndMatchesExactInversion) {
  // a_LTy (GSL brent on [0, a_LTu]) solves γ(α, a) = −δT*²/4 to round-off (1e-12), and agrees
  // with the exact inversion: Q(γ; a²) = 0 is a quadratic in t = a² at fixed γ (coefficients
  // from t = 0, 1, 2), whose root in [0, a_LTu²] is a_LTy². Brent's x tolerance is 1e-15.
  for (int d : {2, 3})
    for (double al : {0.3, 0.6, 0.9, 0.95})
      for (double frac : {0.0, 0.1, 0.5, 0.9, 0.999}) {
        const double dT = frac * gt::dT_LTy_max(al, d);
        const auto aL = gt::a_LTy(al, dT, d);
        ASSERT_TRUE(aL.has_value());
        EXPECT_GE(*aL, 0.0);
        EXPECT_LE(*aL, gt::a_LTu(al, d));
        const double target = -0.25 * dT * dT;
        EXPECT_NEAR(gt::grad(al, *aL, d).sol.gamma, target, 1e-12);
        auto Q = [&](double t) {
          const gt::GradQuadratic q = gt::grad_quadratic(al, std::sqrt(t), d);
          return (q.q2 * target + q.q1) * target + q.q0;
        };
        const double f0 = Q(0), f1 = Q(1), f2 = Q(2);
        const double A = 0.5 * (f2 - 2 * f1 + f0), B = f1 - f0 - A, C = f0;
        const double disc = std::sqrt(B * B - 4 * A * C);
        double best = 1e9;
        for (double t : {(-B + disc) / (2 * A), (-B - disc) / (2 * A)})
          if (t >= -1e-14) best = std::min(best, std::abs(std::sqrt(std::max(t, 0.0)) - *aL));
        EXPECT_LT(best, 1e-9) << d << " " << al << " " << frac;
      }
  EXPECT_FALSE(gt::a_LTy(0.9, 1.01 * gt::dT_LTy_max(0.9, 3), 3).has_value());
  EXPECT_DOUBLE_EQ(*gt::a_LTy(0.9, 0.0, 3), gt::a_LTu(0.9, 3));  // δT* = 0: USF at a_LTu
  EXPECT_THROW(gt::a_LTy(0.9, -0.1, 3), std::invalid_argument);
  // dT_LTy is 2 sqrt(|γ|) for γ < 0 and 0 beyond a_LTu.
  EXPECT_NEAR(gt::dT_LTy(0.9, 0.0, 3), gt::dT_LTy_max(0.9, 3), 1e-15);
  EXPECT_EQ(gt::dT_LTy(0.9, 0.5, 3), 0.0);
}

TEST(PhaseDiagram, AlphaMaxLTy) {
  // alpha_max_LTy(δT*) is the largest α with dT_LTy_max(α) ≥ δT*: dT_LTy_max rises to a peak at
  // alpha_peak_LTy and decreases beyond it (checked on a grid); at the result it equals δT* (to
  // 1e-12) and just above it LTy is impossible (a_LTy = nullopt). Values between dT_LTy_max(0+)
  // and the peak (0.62 for d = 3) exercise the non-monotone part.
  // SPEC §4, d = 3: ≈ 0.9997 at δT* = 0.015 (4 digits: ±5e-5). SPEC's "≈ 0.967 at 0.15" is not
  // asserted: Grad gives 0.96634 (reported to the lead; see theory/README.md).
  for (int d : {2, 3}) {
    const double pk = gt::alpha_peak_LTy(d), vmax = gt::dT_LTy_max(pk, d);
    for (int i = 1; i <= 100; ++i) {
      const double al = 0.01 * i, v = gt::dT_LTy_max(al, d), w = gt::dT_LTy_max(al - 0.005, d);
      EXPECT_LE(v, vmax);
      if (al - 0.005 > pk) {
        EXPECT_LT(v, w) << d << " " << al;
      }
      if (al < pk) {
        EXPECT_GT(v, w) << d << " " << al;
      }
    }
    for (double dT : {0.015, 0.05, 0.15, 0.25, 0.5 * (gt::dT_LTy_max(1e-3, d) + vmax)}) {
      const auto am = gt::alpha_max_LTy(dT, d);
      ASSERT_TRUE(am.has_value());
      EXPECT_NEAR(gt::dT_LTy_max(*am, d), dT, 1e-12);
      EXPECT_LT(gt::dT_LTy_max(std::min(1.0, *am + 1e-6), d), dT);
      EXPECT_TRUE(gt::a_LTy(*am - 1e-6, dT, d).has_value());
      EXPECT_FALSE(gt::a_LTy(std::min(1.0, *am + 1e-6), dT, d).has_value());
    }
  }
  EXPECT_NEAR(*gt::alpha_max_LTy(0.015, 3), 0.9997, 5e-5);
  EXPECT_GT(*gt::alpha_max_LTy(0.15, 3), 0.96);
  EXPECT_FALSE(gt::alpha_max_LTy(5.0, 3).has_value());
  EXPECT_FALSE(gt::alpha_max_LTy(1.0001 * gt::dT_LTy_max(gt::alpha_peak_LTy(2), 2), 2));
}
