// The LAMMPS granular cross-check (sim/lammps/README.md): soft inelastic spheres (pair
// gran/hooke, fixed restitution α) between the thermal walls of SPEC §1, run through liblammps,
// sampled by the shared LayerSampler into the same LayerProfiles as every other method. A plain
// interface: no LAMMPS or fmt header is reachable from here (DESIGN pitfall).
#pragma once

#include <memory>

#include "granval/sim/simulator.hpp"

namespace granval::sim {

std::unique_ptr<Simulator> make_lammps();

}  // namespace granval::sim
