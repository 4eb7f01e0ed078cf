#include "granval/sim/steady_state.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace granval::sim {
namespace {

// Mean and standard error of the mean of S values.
void mean_err(const std::vector<double>& x, double& mean, double& err) {
  const double S = static_cast<double>(x.size());
  mean = 0;
  for (double v : x) mean += v;
  mean /= S;
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  err = std::sqrt(var / (S - 1) / S);
}

}  // namespace

TestBlock summarize(const LayerProfiles& sub, const std::vector<double>& dissipation) {
  const int S = sub.n_blocks, L = sub.n_layers;
  if (S < 2) throw std::invalid_argument("steady_state: a test block needs >= 2 sub-blocks");
  if (static_cast<int>(dissipation.size()) != S)
    throw std::invalid_argument("steady_state: one dissipation value per sub-block");
  TestBlock t;
  t.T.resize(L), t.T_err.resize(L), t.ux.resize(L), t.ux_err.resize(L);
  std::vector<double> x(S);
  for (int k = 0; k < L; ++k) {
    for (int s = 0; s < S; ++s) x[s] = sub.at(Field::T, s, k);
    mean_err(x, t.T[k], t.T_err[k]);
    for (int s = 0; s < S; ++s) x[s] = sub.at(Field::ux, s, k);
    mean_err(x, t.ux[k], t.ux_err[k]);
  }
  for (int s = 0; s < S; ++s) x[s] = sub.wall_lo[s].px + sub.wall_hi[s].px;
  mean_err(x, t.momentum, t.momentum_err);
  double scale = 0;
  for (int s = 0; s < S; ++s) {
    x[s] = sub.wall_lo[s].energy + sub.wall_hi[s].energy - dissipation[s];
    scale += (std::abs(sub.wall_lo[s].energy) + std::abs(sub.wall_hi[s].energy)) / S;
  }
  mean_err(x, t.energy, t.energy_err);
  t.energy_scale = scale;
  return t;
}

SteadyVerdict compare(const TestBlock& prev, const TestBlock& cur, const SteadyCriterion& c) {
  const std::size_t L = cur.T.size();
  if (prev.T.size() != L) throw std::invalid_argument("steady_state: layer counts differ");
  SteadyVerdict v;
  int used = 0;
  for (std::size_t k = 0; k < L; ++k) {
    const double eT = prev.T_err[k] * prev.T_err[k] + cur.T_err[k] * cur.T_err[k];
    const double eu = prev.ux_err[k] * prev.ux_err[k] + cur.ux_err[k] * cur.ux_err[k];
    if (!(eT > 0) || !(eu > 0)) continue;  // empty layer: no information
    v.chi2_T += (cur.T[k] - prev.T[k]) * (cur.T[k] - prev.T[k]) / eT;
    v.chi2_ux += (cur.ux[k] - prev.ux[k]) * (cur.ux[k] - prev.ux[k]) / eu;
    ++used;
  }
  v.dof = used;
  if (used == 0) {
    v.text = "no layer with a measurable error";
    return v;
  }
  v.chi2_T /= used;
  v.chi2_ux /= used;
  const double lim = 1.0 + c.chi2_sigmas * std::sqrt(2.0 / used);
  bool ok = v.chi2_T < lim && v.chi2_ux < lim;
  auto z = [](double x, double e) { return e > 0 ? x / e : (x == 0 ? 0.0 : INFINITY); };
  if (c.check_balances) {
    v.z_momentum = z(cur.momentum, cur.momentum_err);
    v.z_energy = z(cur.energy, cur.energy_err);
    ok = ok && std::abs(v.z_momentum) < c.balance_sigmas && std::abs(v.z_energy) < c.balance_sigmas;
  }
  v.steady = ok;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "chi2/dof(T) = %.2f, chi2/dof(ux) = %.2f (dof %d, limit %.2f); momentum "
                "balance %.2f sigma, energy balance %.2f sigma (limit %.1f)%s",
                v.chi2_T, v.chi2_ux, used, lim, v.z_momentum, v.z_energy, c.balance_sigmas,
                c.check_balances ? "" : " [not checked: no walls]");
  v.text = buf;
  return v;
}

}  // namespace granval::sim
