// The initial state of a run (initial_state.hpp).
#include "granval/sim/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "granval/theory/couette.hpp"

namespace granval::sim {

namespace {
constexpr int kGrid = 2048;  // tabulation of n, T, u across the gap (linear interpolation)
}

InitialState::InitialState(const Geometry& g, cases::Sampling::Start start) : g_(g) {
  T_.assign(kGrid + 1, 1.0);
  u_.assign(kGrid + 1, 0.0);
  std::vector<double>& n = n_;
  n.assign(kGrid + 1, 1.0);
  const auto y_at = [&](int i) { return g.y_lo + g.h * i / kGrid; };
  text_ = "uniform gas at rest, T = 1 (no walls)";
  if (g.walls) {
    std::optional<theory::CouetteState> st;
    if (start == cases::Sampling::Start::theory)
      st = theory::couette_state(g.alpha, g.d, g.T_lo, g.T_hi, g.U_lo, g.U_hi, g.h,
                                 g.n_mean * std::pow(g.sigma, g.d - 1));
    for (int i = 0; i <= kGrid; ++i) {
      const double y = y_at(i), f = (y - g.y_lo) / g.h;
      T_[i] = st ? st->T_at(y) : g.T_lo + (g.T_hi - g.T_lo) * f;
      u_[i] = st ? st->u_at(y) : g.U_lo + (g.U_hi - g.U_lo) * f;
      n[i] = st ? st->n_at(y) : 1.0;
    }
    char b[160];
    if (st)
      std::snprintf(b, sizeof b, "theory: Couette-Fourier state (a = %.4g, gamma = %.4g from %s)",
                    st->a, st->profile.gamma(), st->gamma_source.c_str());
    else
      std::snprintf(b, sizeof b, "linear: uniform density, T and u_x linear between the walls%s",
                    start == cases::Sampling::Start::theory ? " (theory has no state here)" : "");
    text_ = b;
  }
  // Cumulative distribution of the heights (trapezoids), normalised to 1.
  cdf_.assign(kGrid + 1, 0.0);
  for (int i = 1; i <= kGrid; ++i) cdf_[i] = cdf_[i - 1] + 0.5 * (n[i - 1] + n[i]);
  const double mean = cdf_.back() / kGrid;
  for (double& c : cdf_) c /= cdf_.back();
  for (double& x : n) x /= mean;
}

double InitialState::interp(const std::vector<double>& f, double y) const {
  const double x = std::clamp((y - g_.y_lo) / g_.h * kGrid, 0.0, double(kGrid));
  const int i = std::min(static_cast<int>(x), kGrid - 1);
  return f[i] + (f[i + 1] - f[i]) * (x - i);
}

double InitialState::T(double y) const {
  return interp(T_, y);
}
double InitialState::u(double y) const {
  return interp(u_, y);
}
double InitialState::n(double y) const {
  return interp(n_, y);
}

double InitialState::draw_y(Rng& rng) const {
  const double p = rng.uniform();
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), p);
  const int i = std::clamp(static_cast<int>(it - cdf_.begin()) - 1, 0, kGrid - 1);
  const double w = cdf_[i + 1] - cdf_[i];
  const double frac = w > 0 ? (p - cdf_[i]) / w : 0.5;
  return std::min(g_.y_hi, g_.y_lo + g_.h * (i + frac) / kGrid);
}

}  // namespace granval::sim
