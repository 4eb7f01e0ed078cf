#include "granval/sim/thermal_wall.hpp"

#include <cmath>

namespace granval::sim {

Vec3 ThermalWall::emit(Rng& rng) const {
  // SPEC §1: tangential components Maxwellian about (U, 0); normal speed Rayleigh,
  // |v_y| = sqrt(−2 (T/m) ln ξ) with ξ uniform on (0, 1].
  const double s = std::sqrt(T / m);
  Vec3 v;
  v.x = U + s * rng.normal();
  v.y = normal * s * std::sqrt(-2.0 * std::log(rng.uniform_pos()));
  v.z = (d == 3) ? s * rng.normal() : 0.0;
  return v;
}

Vec3 ThermalWall::reflect(const Vec3& v_in, Rng& rng, WallTally& tally) const {
  const Vec3 v_out = emit(rng);
  ++tally.hits;
  tally.momentum_in += m * (v_out - v_in);
  tally.energy_in += 0.5 * m * (norm2(v_out) - norm2(v_in));
  return v_out;
}

}  // namespace granval::sim
