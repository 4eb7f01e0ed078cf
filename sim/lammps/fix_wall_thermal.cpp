#include "fix_wall_thermal.hpp"

#include <algorithm>
#include <cmath>

#include "atom.h"
#include "error.h"
#include "modify.h"
#include "update.h"

namespace granval::sim::lammps {

using namespace LAMMPS_NS;

FixWallThermal::FixWallThermal(LAMMPS* lmp, int narg, char** arg) : Fix(lmp, narg, arg) {
  if (narg != 11)
    error->all(FLERR,
               "fix wall/thermal: expected 8 arguments: y_lo T_lo U_lo y_hi T_hi U_hi d seed, "
               "got {}",
               narg - 3);
  y_lo_ = utils::numeric(FLERR, arg[3], false, lmp);
  const double T_lo = utils::numeric(FLERR, arg[4], false, lmp);
  const double U_lo = utils::numeric(FLERR, arg[5], false, lmp);
  y_hi_ = utils::numeric(FLERR, arg[6], false, lmp);
  const double T_hi = utils::numeric(FLERR, arg[7], false, lmp);
  const double U_hi = utils::numeric(FLERR, arg[8], false, lmp);
  const int d = utils::inumeric(FLERR, arg[9], false, lmp);
  const bigint seed = utils::bnumeric(FLERR, arg[10], false, lmp);
  if (!(y_hi_ > y_lo_))
    error->all(FLERR, "fix wall/thermal: y_hi = {} must exceed y_lo = {}", y_hi_, y_lo_);
  if (!(T_lo > 0.0) || !(T_hi > 0.0))
    error->all(FLERR, "fix wall/thermal: wall temperatures must be > 0, got {} and {}", T_lo, T_hi);
  if (d != 2 && d != 3) error->all(FLERR, "fix wall/thermal: d = {}, expected 2 or 3", d);
  if (!atom->rmass_flag)
    error->all(FLERR, "fix wall/thermal: needs per-atom mass (atom_style sphere)");
  lo_ = ThermalWall{T_lo, U_lo, +1, d, 1.0};
  hi_ = ThermalWall{T_hi, U_hi, -1, d, 1.0};
  rng_.reseed(static_cast<std::uint64_t>(seed));
}

int FixWallThermal::setmask() {
  return FixConst::POST_INTEGRATE;
}

void FixWallThermal::post_integrate() {
  double** x = atom->x;
  double** v = atom->v;
  const double* rmass = atom->rmass;
  const int* mask = atom->mask;
  const tagint* tag = atom->tag;
  const double dt = update->dt;
  crossed_.clear();
  for (int i = 0; i < atom->nlocal; ++i)
    if ((mask[i] & groupbit) && (x[i][1] < y_lo_ || x[i][1] > y_hi_)) crossed_.push_back(i);
  // ID order: the random numbers must not depend on the memory order of the atoms.
  if (crossed_.size() > 1)
    std::sort(crossed_.begin(), crossed_.end(), [tag](int a, int b) { return tag[a] < tag[b]; });
  for (const int i : crossed_) {
    const bool below = x[i][1] < y_lo_;
    ThermalWall w = below ? lo_ : hi_;
    w.m = rmass[i];
    const double y_wall = below ? y_lo_ : y_hi_;
    const Vec3 v_in{v[i][0], v[i][1], v[i][2]};
    // Time since the centre crossed the wall, at the velocity of the drift just made.
    double t_over = v_in.y != 0.0 ? (x[i][1] - y_wall) / v_in.y : 0.0;
    t_over = std::clamp(t_over, 0.0, dt);
    const Vec3 v_out = w.reflect(v_in, rng_, below ? tally_lo_ : tally_hi_);
    x[i][0] += (v_out.x - v_in.x) * t_over;
    x[i][1] = y_wall + v_out.y * t_over;
    // LAMMPS owns [lo, hi) with boundary f: an atom left exactly on y_hi (t_over or v_out.y
    // rounding to 0) would be lost at the next exchange.
    if (x[i][1] >= y_hi_) x[i][1] = std::nextafter(y_hi_, y_lo_);
    x[i][2] += (v_out.z - v_in.z) * t_over;
    v[i][0] = v_out.x;
    v[i][1] = v_out.y;
    v[i][2] = v_out.z;
    if (record) (below ? emitted_lo : emitted_hi).push_back(v_out);
  }
}

FixGranvalHook::FixGranvalHook(LAMMPS* lmp, int narg, char** arg) : Fix(lmp, narg, arg) {
  if (narg != 3) error->all(FLERR, "fix granval/hook: takes no arguments");
  nevery = 1;
}

int FixGranvalHook::setmask() {
  return FixConst::END_OF_STEP;
}

void FixGranvalHook::end_of_step() {
  if (callback) callback();
}

namespace {
template <class T>
Fix* create(LAMMPS* lmp, int narg, char** arg) {
  return new T(lmp, narg, arg);
}
}  // namespace

void register_styles(LAMMPS* lmp) {
  (*lmp->modify->fix_map)["wall/thermal"] = &create<FixWallThermal>;
  (*lmp->modify->fix_map)["granval/hook"] = &create<FixGranvalHook>;
}

}  // namespace granval::sim::lammps
