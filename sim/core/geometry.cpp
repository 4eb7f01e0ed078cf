#include "granval/sim/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granval::sim {

double n_sigma_for_unit_mfp(int d) {
  // SPEC §1–§2: λ̄ = 1/(√2 π n̄ σ²) (d = 3), 1/(2√2 n̄ σ) (d = 2).
  if (d == 3) return 1.0 / (std::numbers::sqrt2 * std::numbers::pi);
  if (d == 2) return 1.0 / (2.0 * std::numbers::sqrt2);
  throw std::invalid_argument("d must be 2 or 3");
}

double sigma_for_solid_fraction(int d, double phi) {
  // d = 3: φ = n̄ π σ³/6 with n̄σ² = 1/(√2π) → σ = 6√2 φ.
  // d = 2: φ = n̄ π σ²/4 with n̄σ = 1/(2√2) → σ = 8√2 φ/π.
  if (d == 3) return 6.0 * std::numbers::sqrt2 * phi;
  if (d == 2) return 8.0 * std::numbers::sqrt2 * phi / std::numbers::pi;
  throw std::invalid_argument("d must be 2 or 3");
}

double mean_speed(int d, double T) {
  return d == 3 ? std::sqrt(8.0 * T / std::numbers::pi) : std::sqrt(std::numbers::pi * T / 2.0);
}

double lammps_contact_time(const cases::Case& c) {
  if (c.lammps.contact_time > 0.0) return c.lammps.contact_time;
  const Geometry g = make_geometry(c.physics, 1.0);
  return 0.02 * sigma_for_solid_fraction(c.physics.d, c.physics.solid_fraction) /
         std::sqrt(std::max(g.T_lo, g.T_hi));
}

Geometry make_geometry(const cases::Physics& p, double sigma) {
  Geometry g;
  g.d = p.d;
  g.alpha = p.alpha;
  g.h = p.h;
  g.y_lo = -0.5 * p.h;
  g.y_hi = 0.5 * p.h;
  g.walls = p.walls;
  g.T_lo = 1.0;
  g.T_hi = p.walls ? p.T_ratio : 1.0;
  // Case velocities are in sqrt(2T-/m); internal ones in sqrt(T-/m).
  g.U_lo = std::numbers::sqrt2 * (p.U_mean - 0.5 * p.dU);
  g.U_hi = std::numbers::sqrt2 * (p.U_mean + 0.5 * p.dU);
  g.sigma = sigma;
  g.n_mean = n_sigma_for_unit_mfp(p.d) / std::pow(sigma, p.d - 1);
  return g;
}

}  // namespace granval::sim
