// The thermal (diffuse) wall of SPEC §1 — the one wall kernel shared by every in-house
// simulator. A particle that hits a wall at temperature T and velocity U e_x is re-emitted
// into the gas with v_x = U + sqrt(T/m) G, v_z = sqrt(T/m) G (d = 3 only) and |v_y| from the
// Rayleigh density (m|v_y|/T) exp(-m v_y² / 2T). Each wall tallies the momentum and energy it
// gives the gas, so wall stresses and heat fluxes are measured exactly (not by sampling).
#pragma once

#include <cstdint>

#include "granval/sim/rng.hpp"
#include "granval/sim/vec.hpp"

namespace granval::sim {

struct WallTally {
  std::int64_t hits = 0;
  Vec3 momentum_in;          // Σ m (v_out − v_in): momentum given to the gas
  double energy_in = 0.0;    // Σ (m/2)(v_out² − v_in²): energy given to the gas

  WallTally& operator+=(const WallTally& o) {
    hits += o.hits;
    momentum_in += o.momentum_in;
    energy_in += o.energy_in;
    return *this;
  }
};

struct ThermalWall {
  double T = 1.0;            // wall temperature (internal units, T- = 1)
  double U = 0.0;            // wall velocity along x (internal units, sqrt(T-/m))
  int normal = +1;           // direction of the gas seen from the wall: +1 lower wall, −1 upper
  int d = 3;                 // 2: v_z stays 0
  double m = 1.0;

  // Velocity of a particle emitted from this wall into the gas (sign of v_y == normal).
  Vec3 emit(Rng& rng) const;
  // Re-emits a particle that arrived with v_in, adding the exchange to `tally`.
  Vec3 reflect(const Vec3& v_in, Rng& rng, WallTally& tally) const;
};

}  // namespace granval::sim
