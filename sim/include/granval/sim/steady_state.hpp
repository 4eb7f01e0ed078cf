// Steady-state detection shared by the in-house simulators (criterion documented in
// sim/README.md). After the minimum warm-up a simulator runs test blocks, each split into
// sub-blocks (LayerProfiles with one "block" per sub-block); summarize() turns a test block
// into layer means of T and u_x with standard errors from the sub-block spread, and the wall
// balances (SPEC §2 exact steady-state relations integrated over the slab):
//   x momentum: px_lo + px_hi = 0 (what one wall gives, the other takes),
//   energy:     E_lo + E_hi = D (wall input = loss in inelastic collisions), per unit area
//               and time.
// compare() declares steady state when the block-to-block change of the T and u_x profiles is
// consistent with noise (χ²/dof below 1 + k·sqrt(2/dof)) and both balances hold within
// `balance_sigmas` standard errors.
#pragma once

#include <string>
#include <vector>

#include "granval/sim/layer_profiles.hpp"

namespace granval::sim {

struct TestBlock {
  std::vector<double> T, T_err, ux, ux_err;  // per layer
  double momentum = 0, momentum_err = 0;     // px_lo + px_hi and its standard error
  double energy = 0, energy_err = 0;         // E_lo + E_hi − D and its standard error
  double energy_scale = 0;                   // |E_lo| + |E_hi| (for reporting)
};

struct SteadyCriterion {
  double chi2_sigmas = 4.0;     // k in χ²/dof < 1 + k sqrt(2/dof)
  double balance_sigmas = 4.0;  // |balance| < balance_sigmas · error
  bool check_balances = true;   // false for periodic (wall-less) systems
};

struct SteadyVerdict {
  bool steady = false;
  double chi2_T = 0, chi2_ux = 0;  // per degree of freedom
  int dof = 0;
  double z_momentum = 0, z_energy = 0;
  std::string text;  // one line: the numbers and the outcome
};

// sub: S ≥ 2 sub-blocks of one test block; dissipation[s]: energy lost in collisions per unit
// wall area per unit time in sub-block s (0 for elastic gases).
TestBlock summarize(const LayerProfiles& sub, const std::vector<double>& dissipation);
SteadyVerdict compare(const TestBlock& prev, const TestBlock& cur, const SteadyCriterion& c = {});

}  // namespace granval::sim
