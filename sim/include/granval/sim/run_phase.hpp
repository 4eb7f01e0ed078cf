// What every simulator's run loop shares (DSMC, EDMD, LAMMPS): its phases — warm-up, steady-state
// test blocks (steady_state.hpp), sampling blocks — and the small helpers around them.
#pragma once

#include <cstdio>
#include <ctime>
#include <string>

#include "granval/sim/layer_profiles.hpp"
#include "granval/sim/thermal_wall.hpp"

namespace granval::sim {

enum Phase : int { kWarmup = 0, kTest = 1, kSampling = 2, kDone = 3 };

inline constexpr int kSubBlocks = 8;  // sub-blocks per steady-state test block

// Process CPU time in seconds.
inline double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

// %.6g, for messages and RunMeta::steady_state.
inline std::string format_g(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

// A wall's tallies over `duration` as fluxes per unit area and time.
inline WallFlux wall_flux(const WallTally& t, double area, double duration) {
  const double s = 1.0 / (area * duration);
  return {t.momentum_in.x * s, t.momentum_in.y * s, t.energy_in * s,
          static_cast<double>(t.hits) * s};
}

}  // namespace granval::sim
