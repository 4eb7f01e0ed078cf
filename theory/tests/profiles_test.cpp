// Tests of the analytic profiles of SPEC §5 (theory::Profile).
#include "granval/theory/profiles.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace gt = granval::theory;
using gt::FlowClass;

namespace {

struct Params {
  std::string name;
  double gamma, A, B;
};

// B for given γ, A and Φ (Φ = −2mBγ − A²/2, m = 1).
double B_for(double gamma, double A, double Phi) {
  return -(Phi + 0.5 * A * A) / (2.0 * gamma);
}

std::vector<Params> cases() {
  std::vector<Params> v = {
      {"XTu", 0.02, 0.3, 1.0},      {"XTu A<0", 0.02, -0.3, 1.0},      {"XTu A=0", 0.05, 0.0, 2.0},
      {"LTu", 0.0, 0.3, 1.0},       {"LTu A<0", 0.0, -0.3, 1.0},       {"USF", 0.0, 0.0, 1.5},
      {"CTu/XTy", -0.02, 0.5, 1.0}, {"CTu/XTy A<0", -0.02, -0.5, 1.0}, {"LTy", -0.02, 0.4, 2.0},
      {"CTy", -0.02, 0.1, 1.0},     {"CTy A<0", -0.02, -0.1, 1.0},
  };
  for (double e : {1e-3, 1e-6, 1e-9, 1e-12, 1e-15}) {
    v.push_back({"gamma=+" + std::to_string(e), e, 0.3, 1.0});
    v.push_back({"gamma=-" + std::to_string(e), -e, 0.3, 1.0});
    v.push_back({"gamma=-e,A<0", -e, -0.3, 1.0});
    v.push_back({"Phi=+" + std::to_string(e), -0.02, 0.4, B_for(-0.02, 0.4, e)});
    v.push_back({"Phi=-" + std::to_string(e), -0.02, 0.4, B_for(-0.02, 0.4, -e)});
    v.push_back({"Phi=-e,A<0", -0.02, -0.4, B_for(-0.02, -0.4, -e)});
  }
  return v;
}

double y_ref_qags(const gt::Profile& p, double s1, double s2, double K) {
  struct Ctx {
    const gt::Profile* p;
  } ctx{&p};
  gsl_function F{
      [](double x, void* c) { return std::sqrt(std::max(0.0, static_cast<Ctx*>(c)->p->T(x))); },
      &ctx};
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(2000);
  double r = 0, err = 0;
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  gsl_integration_qags(&F, s1, s2, 0.0, 1e-13, 2000, w, &r, &err);
  gsl_set_error_handler(old);
  gsl_integration_workspace_free(w);
  return r / K;
}

// Reference ∫_0^s sqrt(T)/K by adaptive GSL quadrature (qags, relative 1e-13, handles the
// square-root endpoint behaviour where T → 0), split at the vertex of T: near LTy, sqrt(T) has
// a kink of width w there, which qags over the whole interval resolves only to ~1e-10.
double y_ref(const gt::Profile& p, double s, double K) {
  const double g2 = p.T(1.0) - 2 * p.T(0.0) + p.T(-1.0);  // 2g
  const double s0 = g2 != 0 ? -(p.T(1.0) - p.T(-1.0)) / (2 * g2) : 0.0;
  if (s0 > std::min(0.0, s) && s0 < std::max(0.0, s))
    return y_ref_qags(p, 0.0, s0, K) + y_ref_qags(p, s0, s, K);
  return y_ref_qags(p, 0.0, s, K);
}

// Sample points in the domain of p, within [−40, 40], including points near its ends.
std::vector<double> samples(const gt::Profile& p) {
  const double lo = std::max(p.s_min(), -40.0), hi = std::min(p.s_max(), 40.0);
  std::vector<double> s;
  for (int i = 0; i <= 40; ++i) s.push_back(lo + (hi - lo) * i / 40.0);
  for (double f : {1e-3, 1e-6, 1e-9}) {
    s.push_back(f);
    s.push_back(-f);
  }
  if (std::isfinite(p.s_max())) s.push_back(p.s_max() * (1 - 1e-6));
  if (std::isfinite(p.s_min())) s.push_back(p.s_min() * (1 - 1e-6));
  std::erase_if(s, [&](double x) { return !(x > p.s_min() && x < p.s_max()); });
  return s;
}

constexpr double kK = 1.1;

}  // namespace

TEST(Profile, YMatchesQuadratureAllClassesAndLimits) {
  // y(s) = (1/K)∫_0^s sqrt(T) agrees with adaptive quadrature to 1e-10 relative (the accuracy
  // SPEC §5 asks for) for all six classes and through γ → 0 (1e-3 … 1e-15) and Φ → 0± at
  // fixed γ. The quadrature reference is accurate to ~1e-13.
  for (const Params& c : cases()) {
    const gt::Profile p(c.gamma, c.A, c.B, 0.7, kK);
    for (double s : samples(p)) {
      const double ref = y_ref(p, s, kK), val = p.y(s);
      EXPECT_LE(std::abs(val - ref), 1e-10 * std::abs(ref)) << c.name << " s=" << s;
    }
  }
}

TEST(Profile, ApproachesLTuAndLTyForms) {
  // As γ → 0 (Φ < 0) y(s) tends to the LTu form (2/(3AK))[(As+B)^{3/2} − B^{3/2}] (SPEC §5);
  // the deviation is O(γ s²/T), here below 1e-9 relative at γ = ±1e-12 and |s| ≤ 20.
  // As Φ → 0 at fixed γ < 0 it tends to the LTy form sqrt(m|γ|)/(2K)[(s−s̃0)|s−s̃0| −
  // s̃0|s̃0|]·sign, with deviation O(Φ/(γT)), below 1e-9 at |Φ| = 1e-12.
  const double A = 0.3, B = 1.0;
  for (double g : {1e-12, -1e-12}) {
    const gt::Profile p(g, A, B, 0.5, kK);
    for (double s : {-3.0, -1.0, 0.5, 2.0, 20.0}) {
      const double lt = 2.0 / (3.0 * A * kK) * (std::pow(A * s + B, 1.5) - std::pow(B, 1.5));
      EXPECT_LT(std::abs(p.y(s) - lt), 1e-9 * std::abs(lt)) << g << " " << s;
    }
  }
  const double gam = -0.02, A2 = 0.4;
  for (double Phi : {1e-12, -1e-12}) {
    const gt::Profile p(gam, A2, B_for(gam, A2, Phi), 0.5, kK);
    const double st = -A2 / (2.0 * -gam);  // s̃0 = s0, the zero of the LTy form
    auto F = [&](double s) { return (s - st) * std::abs(s - st); };
    for (double s : {-5.0, -1.0, 0.5, 3.0, 20.0}) {
      if (!(s > st)) continue;  // physical side of the LTy zero
      const double ly = std::sqrt(-gam) / (2.0 * kK) * (F(s) - F(0.0));
      EXPECT_LT(std::abs(p.y(s) - ly), 1e-9 * std::abs(ly)) << Phi << " " << s;
    }
  }
}

TEST(Profile, ContinuousAcrossInternalSwitches) {
  // The evaluation switches (i) between the series and closed forms of H at |x| = 1/8,
  // (ii) to the Φ-small form at x = 1, (iii) between Gauss–Legendre and the antiderivative at
  // distance-to-zero = |s|/4, (iv) to the vertex form of XTu at T = T0/2, where x = −2gT/Φ.
  // Across each switch y(s⁺) − y(s⁻) must equal sqrt(T)(s⁺ − s⁻)/K to 1e-13 relative to y
  // (no jump); also y stays within 1e-10 of quadrature there.
  struct Sw {
    std::string what;
    double gamma, A, B, s;
  };
  std::vector<Sw> sw;
  // (i) CTu/XTy: g = 0.02, Φ < 0; x(s) = −2gT/Φ = 1/8 ⇔ T = −Φ/(16g).
  auto s_at_T = [](double g, double A, double B, double T, bool plus) {
    const double disc = A * A - 4 * g * (B - T);
    return (-A + (plus ? 1 : -1) * std::sqrt(disc)) / (2 * g);
  };
  {
    const double gam = -0.02, A = 0.5, B = 1.0, g = -gam, Phi = -2 * B * gam - A * A / 2;
    sw.push_back({"series/closed H", gam, A, B, s_at_T(g, A, B, -Phi / (16 * g), true)});
    sw.push_back({"H / G form", gam, A, B, s_at_T(g, A, B, -Phi / (2 * g), true)});
  }
  {  // (iv) XTu vertex form at T = T0/2, T0 = Φ/(2g); (i) for x < 0 at T = −Φ/(16 g)·(−1)
    const double gam = 0.02, A = 0.3, B = 1.0, g = -gam, Phi = -2 * B * gam - A * A / 2;
    const double T0 = Phi / (2 * g);
    sw.push_back({"XTu vertex", gam, A, B, s_at_T(g, A, B, 0.5 * T0, false)});
    sw.push_back({"XTu vertex, far side", gam, A, B, s_at_T(g, A, B, 0.5 * T0, true)});
  }
  {  // (iii) LTu-like CTu/XTy with a zero at s_r < 0: GL used while |s| ≤ 4|s_r|.
    const double gam = -1e-4, A = 0.3, B = 1.0, g = -gam;
    const double sr = (-A + std::sqrt(A * A - 4 * g * B)) / (2 * g);  // the zero nearest 0
    sw.push_back({"GL/antiderivative", gam, A, B, 4.0 * std::abs(sr)});
  }
  for (const Sw& w : sw) {
    const gt::Profile p(w.gamma, w.A, w.B, 0.5, kK);
    ASSERT_GT(p.T(w.s), 0.0) << w.what;
    const double h = 1e-9 * std::max(1.0, std::abs(w.s));
    const double yp = p.y(w.s + h), ym = p.y(w.s - h);
    const double jump = (yp - ym) - std::sqrt(p.T(w.s)) * 2 * h / kK;
    EXPECT_LT(std::abs(jump), 1e-13 * std::abs(p.y(w.s))) << w.what << " s=" << w.s;
    EXPECT_LT(std::abs(p.y(w.s) - y_ref(p, w.s, kK)), 1e-10 * std::abs(p.y(w.s))) << w.what;
  }
  // Parameter switches: γ through 0 at fixed A, B, and Φ through 0 at fixed γ, A: y changes by
  // O(parameter), i.e. below 1e-12 relative for a step of 1e-14.
  for (double s : {-2.0, 3.0, 15.0}) {
    const double y0 = gt::Profile(0.0, 0.3, 1.0, 0.5, kK).y(s);
    for (double g : {-1e-14, 1e-14})
      EXPECT_LT(std::abs(gt::Profile(g, 0.3, 1.0, 0.5, kK).y(s) - y0), 1e-12 * std::abs(y0)) << s;
    const double yl = gt::Profile(-0.02, 0.4, B_for(-0.02, 0.4, 0.0), 0.5, kK).y(s);
    for (double f : {-1e-14, 1e-14})
      EXPECT_LT(std::abs(gt::Profile(-0.02, 0.4, B_for(-0.02, 0.4, f), 0.5, kK).y(s) - yl),
                1e-12 * std::abs(yl))
          << s;
  }
}

TEST(Profile, IdentitiesAgainstFiniteDifferences) {
  // SPEC §5: ∂²T/∂s² = −2mγ, ∂²T/∂y² = K²T⁻²Φ, T(∂_yT)² = −2K²(Φ + 2mTγ), ∂u/∂s = a.
  // The analytic dT_dy, d2T_dy2 are compared with Richardson-extrapolated central differences
  // of T_of_y (steps 1e-3 and 5e-4 in y), within their own truncation-error estimate.
  int n_fd = 0;
  for (const Params& c : cases()) {
    const double m = 1.3, a = 0.7, C = 0.2;
    const gt::Profile p(c.gamma, c.A, c.B, a, kK, C, m);
    const double Phi = -2.0 * m * c.B * c.gamma - 0.5 * c.A * c.A;
    EXPECT_DOUBLE_EQ(p.Phi(), Phi);
    for (double s : samples(p)) {
      if (std::abs(s) > 30) continue;
      const double T = p.T(s);
      // exact for a quadratic: the FD of T(s) only suffers round-off (step 1e-2)
      const double hs = 1e-2;
      const double d2s = (p.T(s + hs) - 2 * T + p.T(s - hs)) / (hs * hs);
      EXPECT_NEAR(d2s, -2 * m * c.gamma, 1e-10 * std::max(1.0, T)) << c.name;
      EXPECT_NEAR(p.u(s), a * s + C, 1e-15 * (1 + std::abs(a * s)));
      const double Ty = p.dT_dy(s), Tyy = p.d2T_dy2(s);
      EXPECT_NEAR(Tyy, kK * kK * Phi / (T * T), 1e-14 * std::abs(Tyy) + 1e-300);
      EXPECT_NEAR(T * Ty * Ty, -2 * kK * kK * (Phi + 2 * m * T * c.gamma),
                  1e-12 * (std::abs(T * Ty * Ty) + std::abs(kK * kK * Phi)));
      // finite differences of T(y) away from the ends of the domain
      const double y = p.y(s), h = 1e-3;
      if (!(std::isfinite(p.s_of_y(y - 2 * h)) && std::isfinite(p.s_of_y(y + 2 * h)))) continue;
      if (std::min(p.T(p.s_of_y(y - 2 * h)), p.T(p.s_of_y(y + 2 * h))) < 0.1 * T) continue;
      const double T0 = p.T_of_y(y);
      EXPECT_NEAR(T0, T, 1e-12 * T) << c.name;
      auto fd = [&](double hh, double& d1, double& d2) {
        const double Tp = p.T_of_y(y + hh), Tm = p.T_of_y(y - hh);
        d1 = (Tp - Tm) / (2 * hh);
        d2 = (Tp - 2 * T0 + Tm) / (hh * hh);
      };
      double a1, a2, b1, b2;
      fd(h, a1, a2);
      fd(0.5 * h, b1, b2);
      // Richardson: (4 fd(h/2) − fd(h))/3 has error O(h⁴); |fd(h) − fd(h/2)| (≈ ¾ of fd(h)'s
      // O(h²) truncation error) bounds it generously; round-off floor eps·T/h² ≈ 1e-9·T.
      const double r1 = (4 * b1 - a1) / 3, r2 = (4 * b2 - a2) / 3;
      EXPECT_NEAR(r1, Ty, std::abs(a1 - b1) + 1e-9 * T) << c.name << " s=" << s;
      EXPECT_NEAR(r2, Tyy, std::abs(a2 - b2) + 1e-8 * T) << c.name << " s=" << s;
      ++n_fd;
    }
  }
  EXPECT_GT(n_fd, 1000);  // the finite-difference comparison really ran
}

TEST(Profile, SOfYInvertsY) {
  // s_of_y is the inverse of the monotone map y(s): s_of_y(y(s)) = s to 1e-12 (relative to
  // max(1, |s|); Newton converges quadratically to round-off), and y outside the range is NaN.
  for (const Params& c : cases()) {
    const gt::Profile p(c.gamma, c.A, c.B, 0.5, kK);
    for (double s : samples(p)) {
      if (std::abs(s) < 1e-12) continue;
      const double back = p.s_of_y(p.y(s));
      // near a zero of T, dy/ds → 0 and s is ill-conditioned in y: allow the propagated error
      const double cond = 1e-13 * std::abs(p.y(s)) * kK / std::sqrt(std::max(p.T(s), 1e-300));
      EXPECT_NEAR(back, s, 1e-12 * std::max(1.0, std::abs(s)) + cond) << c.name << " s=" << s;
    }
  }
  const gt::Profile xtu(0.02, 0.3, 1.0, 0.5, kK);
  EXPECT_TRUE(std::isnan(xtu.y(xtu.s_max() + 1.0)));
  EXPECT_TRUE(std::isnan(xtu.s_of_y(xtu.y(xtu.s_max()) * 1.01 + 1.0)));
  EXPECT_EQ(xtu.y(0.0), 0.0);
  EXPECT_THROW(gt::Profile(0.01, 0.1, -1.0, 0.5, kK), std::invalid_argument);
}

TEST(Profile, ClassOfEachExample) {
  // flow_class follows SPEC §5 from the signs of γ and Φ (Φ computed by the Profile).
  EXPECT_EQ(gt::Profile(0.02, 0.3, 1.0, 0.5, kK).flow_class(), FlowClass::XTu);
  EXPECT_EQ(gt::Profile(0.0, 0.3, 1.0, 0.5, kK).flow_class(), FlowClass::LTu);
  EXPECT_EQ(gt::Profile(0.0, 0.0, 1.0, 0.5, kK).flow_class(), FlowClass::USF);
  EXPECT_EQ(gt::Profile(-0.02, 0.5, 1.0, 0.5, kK).flow_class(), FlowClass::CTu_XTy);
  EXPECT_EQ(gt::Profile(-0.125, 0.5, 0.5, 0.5, kK).flow_class(), FlowClass::LTy);  // Φ = 0
  EXPECT_EQ(gt::Profile(-0.02, 0.1, 1.0, 0.5, kK).flow_class(), FlowClass::CTy);
  // The identities of the shape: T(s) has a maximum for XTu, ∂²_yT > 0 for CTy (SPEC §5 names).
  EXPECT_LT(gt::Profile(0.02, 0.3, 1.0, 0.5, kK).d2T_dy2(0.0), 0.0);
  EXPECT_GT(gt::Profile(-0.02, 0.1, 1.0, 0.5, kK).d2T_dy2(0.0), 0.0);
}
