// Case physics → internal units shared by every simulator: m = 1, T- = 1, lengths in λ̄ (mean
// free path at the mean density, SPEC §1: λ̄ = 1/(√2 π n̄ σ²) for d = 3, 1/(2√2 n̄ σ) for
// d = 2), velocities in sqrt(T-/m), time in λ̄/sqrt(T-/m).
#pragma once

#include "granval/cases/case.hpp"
#include "granval/sim/thermal_wall.hpp"

namespace granval::sim {

struct Geometry {
  int d = 3;
  double alpha = 1.0;
  double h = 15.0;              // wall separation (λ̄)
  double y_lo = -7.5, y_hi = 7.5;
  bool walls = true;
  double T_lo = 1.0, T_hi = 1.0;
  double U_lo = 0.0, U_hi = 0.0;  // sqrt(T-/m) units: U± = sqrt(2)(U_mean ± dU/2)
  double sigma = 1.0;           // diameter
  double n_mean = 0.0;          // n̄, from λ̄ = 1 and sigma

  ThermalWall wall_lo() const { return {T_lo, U_lo, +1, d, 1.0}; }
  ThermalWall wall_hi() const { return {T_hi, U_hi, -1, d, 1.0}; }
};

// n̄ σ^{d−1} that makes λ̄ = 1: 1/(√2 π) for d = 3, 1/(2√2) for d = 2.
double n_sigma_for_unit_mfp(int d);
// Diameter (in λ̄) of particles at solid fraction phi when λ̄ = 1: σ = 6√2 φ (d = 3),
// σ = 8√2 φ / π (d = 2).
double sigma_for_solid_fraction(int d, double phi);
// Mean speed c̄ of a Maxwellian at temperature T (m = 1): sqrt(8T/π) (d = 3), sqrt(πT/2) (d = 2).
// The mean collision rate of a dilute gas is c̄/λ.
double mean_speed(int d, double T);
// The contact time LAMMPS runs case c with: lammps.contact_time, or when that is 0 the default
// 0.02 σ sqrt(m/T_max) (σ from the solid fraction, T_max the hotter wall). Measured soft-sphere
// error (sim/lammps/README.md): the cooling rate of a homogeneous gas falls short of its t_c → 0
// value by ≈ 0.6 t_c sqrt(T/m)/σ, so 0.02 costs ≈ 1.2% at the hottest wall and less elsewhere.
double lammps_contact_time(const cases::Case& c);
// Geometry of a case with particle diameter sigma (DSMC: any, e.g. 1; MD: from the solid
// fraction). n_mean follows from λ̄ = 1.
Geometry make_geometry(const cases::Physics& p, double sigma);

}  // namespace granval::sim
