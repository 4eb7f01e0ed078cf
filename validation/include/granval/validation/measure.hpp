// From LayerProfiles to the reduced quantities of SPEC §4–§6, each with a standard error
// (DESIGN: validation::measure). One measurement path for every simulator.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "granval/sim/layer_profiles.hpp"
#include "granval/theory/classify.hpp"

namespace granval::validation {

// A measured number and its standard error (NaN when not available).
struct Value {
  double value = std::numeric_limits<double>::quiet_NaN();
  double err = std::numeric_limits<double>::quiet_NaN();
};

struct MeasureOptions {
  int skip_cold = 2;       // boundary layers excluded at the cold wall (y = −h/2)
  int skip_hot = 4;        // … and at the hot wall (y = +h/2)
  int degree = 5;          // polynomial degree of the u_x(y) and T(u_x) fits (the seed's)
  double sign_sigmas = 2.0;  // a sign is significant when |value| > sign_sigmas · err
};

struct WallValues {
  Value T_lo, T_hi;        // bulk T extrapolated to y = ∓h/2, over T−
  Value n_lo, n_hi;        // bulk n extrapolated to y = ∓h/2, over n̄
  Value slip_lo, slip_hi;  // (u_x(−h/2) − U−)/sqrt(2T−/m), (U+ − u_x(h/2))/sqrt(2T−/m)
};

struct Classification {
  theory::FlowClass cls = theory::FlowClass::Undefined;
  double confidence = 0.0;     // probability-like, in [0, 1]
  std::string reason;          // which sign decided what, e.g. "γ = −0.012 ± 0.002 (<0, 6σ); …"
};

struct Measured {
  std::string case_name, method;
  std::uint64_t seed = 0;
  int d = 3;
  double alpha = 1.0, T_ratio = 1.0, dU = 0.0;
  // Reduced in the units of SPEC §6 (m, T_r = T(−h/2), τ_r = 1/ν(−h/2)) where applicable.
  Value a, gamma, Phi, K, dT, p;
  Value eta, lambda, theta_x, theta_y, phi;
  WallValues walls;
  Classification classification;
  std::vector<int> bulk_layers;   // layer indices used
  int degree = 5;
  std::string convention;         // transport-coefficient convention (SPEC §2), stated in output
  std::string notes;              // extrapolation method, warnings (e.g. block correlation)
  sim::Cost cost;
};

// Throws std::invalid_argument on bad input (too few bulk layers, NaN in profiles, …).
Measured measure(const sim::LayerProfiles& p, const MeasureOptions& opt = {});

}  // namespace granval::validation
