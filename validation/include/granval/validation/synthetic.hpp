// Synthetic LayerProfiles with known answers, for testing validation::measure (SPEC §5–§6).
// The profile is theory::Profile (SPEC §5: T(s) = −mγ s² + A s + B, u_x = a s + C, ds = ν dy,
// ν = K T^{−1/2}) in the units of SPEC §6 with T(−h/2) = 1 (so B = 1 and
// A = sqrt(−2Φ − 4γ) > 0: T rises from the lower wall), converted to the internal units of
// sim/geometry.hpp (m = 1, T− = 1, λ̄ = 1 at σ = 1). The fluxes follow the definitions of §4
// with the chosen coefficients: P_xy = −η* p a, P_xx = θ_x p, P_yy = θ_y p,
// q_y = −λ0 λ* ∂_yT, q_x = λ0 φ* ∂_yT, p = nT uniform. With p = nT uniform, K =
// p/(n_r T_r) = 1 identically (n_r T_r = p(−h/2)), so the profiles have K = 1; a measured K ≠ 1
// (the seed's 0.994–1.073) can only come from non-uniform p or the near-wall estimators.
// Fields are point values at the layer centres (no layer-averaging error), and each block adds
// independent Gaussian noise of known size (optionally AR(1)-correlated between blocks).
#pragma once

#include <cstdint>

#include "granval/sim/layer_profiles.hpp"
#include "granval/theory/classify.hpp"

namespace granval::validation {

struct SyntheticSpec {
  int d = 3;
  double alpha = 0.9;  // stored in meta only
  // Profile, in SPEC §6 units and Grad's convention.
  double gamma = 0.0, Phi = -0.08, a = 0.36;
  double h = 19.0;  // wall separation in τ_r sqrt(T_r/m)
  // Transport coefficients (Grad convention) used to build the fluxes.
  double eta = 1.2, lambda = 1.1, phi = 1.0, theta_x = 1.15, theta_y = 0.9;  // θ_y := 2 − θ_x, d=2
  double T_r = 1.05;                    // T(−h/2)/T−: temperature jump at the lower wall
  double slip_lo = 0.1, slip_hi = 0.2;  // velocity slips in sqrt(2T−/m)
  int layers = 25, blocks = 16;
  // Noise per block: relative σ for n and T; σ_u = noise·sqrt(T), σ_P = noise·p,
  // σ_q = noise·p·sqrt(T) (internal units).
  double noise = 1e-3;
  double block_corr = 0.0;  // AR(1) coefficient of the noise between consecutive blocks
  std::uint64_t seed = 1;
};

// The values measure() should recover (SPEC §6 units, Grad convention; walls as in WallValues).
struct SyntheticTruth {
  double a, gamma, Phi, K, dT, dT_K1, h;
  double eta, lambda, phi, theta_x, theta_y;
  double T_lo, T_hi, n_lo, n_hi, slip_lo, slip_hi;
  theory::FlowClass cls;
};

// Throws std::invalid_argument if −2Φ − 4γ < 0 (no real A) or T(s) <= 0 inside the channel.
sim::LayerProfiles make_synthetic(const SyntheticSpec& spec, SyntheticTruth* truth = nullptr);

// A spec for each of the six classes (well inside its class at noise 1e−3), for d = 2 or 3.
SyntheticSpec synthetic_example(theory::FlowClass cls, int d = 3);

}  // namespace granval::validation
