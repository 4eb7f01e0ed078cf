// LayerProfiles: what every simulator produces and validation::measure consumes (DESIGN data
// flow). Per sampling block and per layer, time-averaged hydrodynamic fields, in internal units:
// m = 1, T- = 1 (the wall at y = −h/2), lengths in λ̄ (mean free path at the mean density),
// time in λ̄/sqrt(T-/m). Layers are equal slabs of [−h/2, h/2] in y.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace granval::sim {

// Per-layer fields stored for each block. P_ij is the full pressure tensor (kinetic plus, for
// MD/DEM, collisional transfer); q_i the heat flux (SPEC §2 definitions). For d = 2 the z
// components are zero. `coll_rate` is collisions per particle per unit time in the layer
// (each binary collision counts for both partners), `n_particles` the mean number of
// simulated particles in the layer (what sets its statistical weight).
enum class Field : int {
  n, ux, uy, uz, T, Pxx, Pyy, Pzz, Pxy, Pxz, Pyz, qx, qy, qz, coll_rate, n_particles,
  count_
};
inline constexpr int kFieldCount = static_cast<int>(Field::count_);
std::string_view field_name(Field f);  // "n", "ux", ... as used in HDF5 and JSON

// Exchange with the walls during one block, per unit wall area per unit time (from the wall
// kernel's exact tallies): momentum and energy given to the gas.
struct WallFlux {
  double px = 0.0;       // x momentum into the gas: +P_xy at the lower wall, −P_xy at the upper
  double py = 0.0;
  double energy = 0.0;   // energy into the gas (heat + work)
  double hits = 0.0;     // hits per unit area per unit time
};

struct Cost {
  double cpu_s = 0.0;
  double wall_s = 0.0;
  std::int64_t particles = 0;
  std::int64_t collisions = 0;      // collisions over the whole run (warm-up included)
  std::int64_t particle_moves = 0;  // particle advances (DSMC) or events (MD)
  double bytes_per_particle = 0.0;
};

struct RunMeta {
  std::string case_name;
  std::string method;        // "dsmc" | "edmd" | "lammps" | "synthetic"
  std::string version;       // granval version and git commit when known
  std::uint64_t seed = 0;
  int d = 3;
  double alpha = 1.0;
  double h = 15.0;           // in λ̄
  double T_lo = 1.0, T_hi = 1.0;   // wall temperatures at y = −h/2, +h/2
  double U_lo = 0.0, U_hi = 0.0;   // wall velocities (sqrt(T-/m))
  double T_ratio = 1.0;      // case values, for reporting
  double dU = 0.0;           // (U+ − U−)/sqrt(2T−/m)
  double n_mean = 0.0;       // mean number density n̄ (internal units)
  double sigma = 0.0;        // particle diameter (internal units; n̄σ^{d−1} fixed by λ̄ = 1)
  std::int64_t particles = 0;
  double warmup_time = 0.0;  // simulated time spent before the first block
  double block_time = 0.0;   // simulated time per block, as run (LayerProfiles::t_start/t_end)
  std::string steady_state;  // how steady state was declared (criterion and outcome)
  std::string start;         // the gas the run started from (InitialState::description)
  // Why sampling ended: "sampling.blocks = 16 blocks", "enough after 23 blocks: …", "CPU
  // budget of 60 s reached after 9 blocks" (RunOptions::check, max_cpu_s).
  std::string stop;
  Cost cost;
};

struct LayerProfiles {
  RunMeta meta;
  int n_layers = 0;
  int n_blocks = 0;
  std::vector<double> y_edges;                          // n_layers + 1 edges, −h/2 … h/2
  std::array<std::vector<double>, kFieldCount> data;    // each n_blocks × n_layers, row-major
  std::vector<WallFlux> wall_lo, wall_hi;               // one entry per block
  // Simulated time at the start and the end of each block, as run (one entry per block). The
  // blocks follow each other: t_start[b + 1] = t_end[b], t_start[0] = meta.warmup_time.
  std::vector<double> t_start, t_end;

  void resize(int blocks, int layers);                 // zero-filled (block times too)
  void keep_blocks(int blocks);                        // drop every block from `blocks` on
  double& at(Field f, int block, int layer) {
    return data[static_cast<int>(f)][static_cast<std::size_t>(block) * n_layers + layer];
  }
  double at(Field f, int block, int layer) const {
    return data[static_cast<int>(f)][static_cast<std::size_t>(block) * n_layers + layer];
  }
  double y_center(int layer) const { return 0.5 * (y_edges[layer] + y_edges[layer + 1]); }
  // Mean over blocks of one field in one layer (plain average of block means).
  double mean(Field f, int layer) const;
};

}  // namespace granval::sim
