// Internals of the LAMMPS method exposed to its own tests and benchmark. A plain header: no
// LAMMPS or fmt include (DESIGN pitfall), so tests compile with the project's normal flags.
#pragma once

#include <cstdint>
#include <vector>

#include "granval/sim/thermal_wall.hpp"
#include "granval/sim/vec.hpp"

namespace granval::sim::lammps {

// Linear spring-dashpot normal contact (pair gran/hooke, tangential force off) that gives a
// constant restitution α and contact duration t_c: a damped oscillator of reduced mass
// m_eff = m/2 with α = exp(−γ_n t_c / 2) and (π/t_c)² = k_n/m_eff − γ_n²/4, i.e.
//   k_n = m_eff (π² + ln²α) / t_c²,  γ_n = −2 ln α / t_c   (LAMMPS: F = k_n δ − m_eff γ_n v_n).
struct Contact {
  double k_n = 0.0;
  double gamma_n = 0.0;
};
Contact hooke_contact(double alpha, double t_c, double m = 1.0);

// Restitution measured by LAMMPS itself: two spheres (σ = 1, m = 1) approach head-on at
// relative speed g and separate; returns the ratio of relative speeds after/before.
// dt = t_c / steps_per_contact; the surfaces first touch a fraction `phase` ∈ [0, 1) into a
// step. The discrete onset of the contact (the dashpot switches on with the first overlapped
// step) makes the result depend on that phase at O(dt/t_c); in a gas the phase is uniformly
// random, so the bias that matters is the mean over phases (two_body_restitution_mean).
double two_body_restitution(double alpha, double t_c, double steps_per_contact, double phase,
                            double g = 1.0);
double two_body_restitution_mean(double alpha, double t_c, double steps_per_contact, int phases);

// Emission test of fix wall/thermal: `n` non-interacting point particles in a slab of width h
// between walls at temperatures T_lo, T_hi moving at U_lo, U_hi, for `steps` steps of dt.
// Returns the velocities emitted by the lower wall (recorded by the fix) and its tally.
struct WallRun {
  std::vector<Vec3> emitted_lo, emitted_hi;
  WallTally lo, hi;
  double area = 0.0;      // wall area (Lx Lz)
  double duration = 0.0;  // simulated time
};
WallRun wall_emission_run(int n, double h, double T_lo, double U_lo, double T_hi, double U_hi,
                          double dt, std::int64_t steps, std::uint64_t seed);

}  // namespace granval::sim::lammps
