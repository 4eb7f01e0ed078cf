#include "granval/validation/synthetic.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "granval/sim/geometry.hpp"
#include "granval/theory/profiles.hpp"

namespace granval::validation {

using sim::Field;

sim::LayerProfiles make_synthetic(const SyntheticSpec& s, SyntheticTruth* truth) {
  if (s.d != 2 && s.d != 3) throw std::invalid_argument("make_synthetic: d must be 2 or 3");
  if (s.layers < 3 || s.blocks < 1)
    throw std::invalid_argument("make_synthetic: need >= 3 layers and >= 1 block");
  const double A2 = -2.0 * s.Phi - 4.0 * s.gamma;  // Φ = −2Bγ − A²/2 with B = 1 (SPEC §5)
  if (A2 < 0)
    throw std::invalid_argument(fmt::format(
        "make_synthetic: −2Φ − 4γ = {} < 0: no profile with T(−h/2) = 1 (T (∂_yT)² < 0)", A2));
  const double A = std::sqrt(A2);
  const int d = s.d;
  const double theta_y = d == 2 ? 2.0 - s.theta_x : s.theta_y;
  // Profile with s = 0 at the lower wall; C centres u_x in the channel.
  const theory::Profile prof0(s.gamma, A, 1.0, s.a, 1.0, 0.0);  // K = 1 (see header)
  const double s_hi = prof0.s_of_y(s.h);
  const theory::Profile prof(s.gamma, A, 1.0, s.a, 1.0, -0.5 * s.a * s_hi);

  const int L = s.layers;
  std::vector<double> ys(L), ss(L);  // reduced y from the lower wall, and s, at layer centres
  for (int i = 0; i < L; ++i) {
    ys[i] = (i + 0.5) * s.h / L;
    ss[i] = prof.s_of_y(ys[i]);
    if (!(prof.T(ss[i]) > 0))
      throw std::invalid_argument("make_synthetic: T(s) <= 0 inside the channel");
  }
  if (!(prof.T(s_hi) > 0)) throw std::invalid_argument("make_synthetic: T(h/2) <= 0");

  // Internal units: σ = 1, n̄ from λ̄ = 1; n = n_r/T*, n_r such that the layer mean is n̄.
  const double sigma = 1.0;
  const double n_mean = sim::n_sigma_for_unit_mfp(d);
  double mean_nstar = 0;
  for (int i = 0; i < L; ++i) mean_nstar += 1.0 / prof.T(ss[i]) / L;
  const double n_r = n_mean / mean_nstar;
  const double Lambda =
      (d + 2) / 8.0 * std::tgamma(d / 2.0) * std::pow(std::numbers::pi, -(d - 1) / 2.0);
  const double ell_r = Lambda / (n_r * std::pow(sigma, d - 1));  // SPEC §6 length unit
  const double h_int = s.h * ell_r;
  const double vr = std::sqrt(s.T_r);                     // velocity unit sqrt(T_r/m)
  const double p = n_r * s.T_r;                           // uniform pressure
  const double lam_pref = d * (d + 2) / (2.0 * (d - 1));  // λ0 = lam_pref η0/m (§2)

  sim::LayerProfiles P;
  P.resize(s.blocks, L);
  P.y_edges.resize(L + 1);
  for (int i = 0; i <= L; ++i) P.y_edges[i] = -0.5 * h_int + i * h_int / L;
  auto& m = P.meta;
  m.case_name = "synthetic";
  m.method = "synthetic";
  m.seed = s.seed;
  m.d = d;
  m.alpha = s.alpha;
  m.h = h_int;
  m.n_mean = n_mean;
  m.sigma = sigma;
  m.T_lo = 1.0;
  const double T_hi_gas = s.T_r * prof.T(s_hi);
  m.T_hi = std::max(1.0, 1.05 * T_hi_gas);
  m.T_ratio = m.T_hi;
  const double vw = std::numbers::sqrt2;  // sqrt(2T−/m)
  m.U_lo = vr * prof.u(0.0) - s.slip_lo * vw;
  m.U_hi = vr * prof.u(s_hi) + s.slip_hi * vw;
  m.dU = (m.U_hi - m.U_lo) / vw;
  m.particles = 1000 * L;
  m.block_time = 1.0;
  m.steady_state = "synthetic";

  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> G(0.0, 1.0);
  // AR(1) noise per (field, layer) between blocks.
  std::vector<double> state(static_cast<std::size_t>(sim::kFieldCount) * L, 0.0);
  const double rho = s.block_corr, innov = std::sqrt(1.0 - rho * rho);
  auto noise = [&](Field f, int i, int b) {
    double& e = state[static_cast<std::size_t>(f) * L + i];
    e = b == 0 ? G(rng) : rho * e + innov * G(rng);
    return s.noise * e;
  };
  for (int b = 0; b < s.blocks; ++b)
    for (int i = 0; i < L; ++i) {
      const double Ts = prof.T(ss[i]);
      const double T = s.T_r * Ts, n = n_r / Ts, u = vr * prof.u(ss[i]);
      const double dTdy = s.T_r / ell_r * prof.dT_dy(ss[i]);  // internal ∂_yT
      const double lam0 = lam_pref * std::sqrt(T) * Lambda / std::pow(sigma, d - 1);
      const double sq = p * std::sqrt(T);
      P.at(Field::n, b, i) = n * (1.0 + noise(Field::n, i, b));
      P.at(Field::T, b, i) = T * (1.0 + noise(Field::T, i, b));
      P.at(Field::ux, b, i) = u + std::sqrt(T) * noise(Field::ux, i, b);
      P.at(Field::Pxx, b, i) = s.theta_x * p + p * noise(Field::Pxx, i, b);
      P.at(Field::Pyy, b, i) = theta_y * p + p * noise(Field::Pyy, i, b);
      P.at(Field::Pzz, b, i) =
          d == 3 ? (3.0 - s.theta_x - theta_y) * p + p * noise(Field::Pzz, i, b) : 0.0;
      P.at(Field::Pxy, b, i) = -s.eta * p * s.a + p * noise(Field::Pxy, i, b);
      P.at(Field::qy, b, i) = -lam0 * s.lambda * dTdy + sq * noise(Field::qy, i, b);
      P.at(Field::qx, b, i) = lam0 * s.phi * dTdy + sq * noise(Field::qx, i, b);
      P.at(Field::coll_rate, b, i) = n * std::sqrt(T) / Lambda;  // ν, a stand-in
      P.at(Field::n_particles, b, i) = 1000.0;
    }

  if (truth) {
    SyntheticTruth& t = *truth;
    t.a = s.a;
    t.gamma = s.gamma;
    t.Phi = s.Phi;
    t.K = 1.0;
    t.h = s.h;
    t.dT_K1 = (prof.T(s_hi) - 1.0) / s.h;  // SPEC §5 end with T_r = 1 in §6 units
    t.dT = t.dT_K1;
    t.eta = s.eta;
    t.lambda = A2 > 0 ? s.lambda : std::numeric_limits<double>::quiet_NaN();
    t.phi = A2 > 0 ? s.phi : std::numeric_limits<double>::quiet_NaN();
    t.theta_x = s.theta_x;
    t.theta_y = theta_y;
    t.T_lo = s.T_r;
    t.T_hi = T_hi_gas;
    t.n_lo = n_r / n_mean;
    t.n_hi = n_r / prof.T(s_hi) / n_mean;
    t.slip_lo = s.slip_lo;
    t.slip_hi = s.slip_hi;
    t.cls = theory::classify(s.gamma, s.Phi);
  }
  return P;
}

SyntheticSpec synthetic_example(theory::FlowClass cls, int d) {
  using theory::FlowClass;
  SyntheticSpec s;
  s.d = d;
  // (γ, Φ, a) per class of SPEC §5; A² = −2Φ − 4γ > 0 in every non-USF case.
  switch (cls) {
    case FlowClass::XTu:
      s.gamma = 0.01, s.Phi = -0.10, s.a = 0.45;
      break;
    case FlowClass::LTu:
      s.gamma = 0.0, s.Phi = -0.08, s.a = 0.36;
      break;
    case FlowClass::USF:
      s.gamma = 0.0, s.Phi = 0.0, s.a = 0.50;
      break;
    case FlowClass::CTu_XTy:
      s.gamma = -0.01, s.Phi = -0.05, s.a = 0.30;
      break;
    case FlowClass::LTy:
      s.gamma = -0.02, s.Phi = 0.0, s.a = 0.25;
      break;
    case FlowClass::CTy:
      s.gamma = -0.03, s.Phi = 0.025, s.a = 0.20;
      break;
    default:
      throw std::invalid_argument("synthetic_example: no example for an Undefined class");
  }
  return s;
}

}  // namespace granval::validation
