// fix wall/thermal: the thermal (diffuse) walls of SPEC §1 for LAMMPS, built on the project's
// one wall kernel (sim::ThermalWall). This build of LAMMPS has no EXTRA-FIX package (so no
// fix wall/reflect/stochastic) and no PLUGIN package, so the style is registered at run time
// by register_styles(), which inserts its factory into Modify::fix_map.
//
//   fix ID group wall/thermal y_lo T_lo U_lo y_hi T_hi U_hi d seed
//
// A particle whose centre has crossed y_lo (y_hi) after the position update is re-emitted by
// the wall kernel (v_x = U + sqrt(T/m) G, v_z = sqrt(T/m) G, Rayleigh |v_y|) and travels the
// time it spent beyond the wall with the new velocity — "the rest of the step continues with
// the new velocity" (SPEC §1). Each wall keeps its own exact tally of hits, momentum and energy
// given to the gas. Atoms that cross in the same step are re-emitted in the order of their
// atom IDs, so the wall's random numbers go to the same atoms whatever LAMMPS's memory order
// (which atom sorting and a checkpoint restart change). Only for one MPI rank (the driver runs
// serial LAMMPS).
//
// This file includes LAMMPS headers: compile it only inside sim/lammps/ (DESIGN pitfall).
#pragma once

#include <functional>
#include <vector>

#include "fix.h"
#include "granval/sim/rng.hpp"
#include "granval/sim/thermal_wall.hpp"

namespace granval::sim::lammps {

class FixWallThermal : public LAMMPS_NS::Fix {
 public:
  FixWallThermal(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg);
  int setmask() override;
  void post_integrate() override;

  double y_lo() const { return y_lo_; }
  double y_hi() const { return y_hi_; }
  WallTally& tally_lo() { return tally_lo_; }
  WallTally& tally_hi() { return tally_hi_; }
  Rng& rng() { return rng_; }  // the wall's random stream (checkpoints)
  // Test hook: when on, every emitted velocity is appended to emitted_lo / emitted_hi.
  bool record = false;
  std::vector<Vec3> emitted_lo, emitted_hi;

 private:
  double y_lo_ = 0.0, y_hi_ = 0.0;
  ThermalWall lo_, hi_;
  WallTally tally_lo_, tally_hi_;
  Rng rng_;
  std::vector<int> crossed_;  // scratch: local indices of the atoms beyond a wall this step
};

// fix ID group granval/hook: calls `callback` at the end of every step (the driver's sampler).
class FixGranvalHook : public LAMMPS_NS::Fix {
 public:
  FixGranvalHook(LAMMPS_NS::LAMMPS* lmp, int narg, char** arg);
  int setmask() override;
  void end_of_step() override;
  std::function<void()> callback;
};

// Makes `wall/thermal` and `granval/hook` known to this LAMMPS instance.
void register_styles(LAMMPS_NS::LAMMPS* lmp);

}  // namespace granval::sim::lammps
