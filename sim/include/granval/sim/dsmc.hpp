// Direct simulation Monte Carlo of a dilute granular gas of inelastic smooth hard spheres
// (d = 3) or disks (d = 2) between two thermal walls (SPEC §1), or in a periodic box without
// walls (homogeneous cooling, physics.walls = false). One-dimensional in space (y), d velocity
// components. Bird's no-time-counter scheme in collision cells of λ_local/cells_per_mfp,
// re-binned from the density profile at every boundary of the run (run_driver.hpp). Details,
// units, estimators, knobs and defaults: sim/dsmc/README.md.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "granval/sim/simulator.hpp"

namespace granval::sim {

// What a DSMC run measures beyond LayerProfiles (for tests and reports): per sampling block
// and layer, row-major [blocks][layers] like LayerProfiles::data.
struct DsmcDiagnostics {
  std::vector<double> dissipation;  // energy lost in collisions per unit volume per unit time
  std::vector<double> V4;  // ⟨|V|⁴⟩ (m = 1), V = v − u of the layer, from the particles
  std::vector<double> t_start, t_end;  // = LayerProfiles::t_start, t_end (kept for callers)
  int cells = 0;                       // collision cells
  double dt = 0;                       // time step of the last segment
  double min_particles_per_cell = 0;   // N / cells
  std::int64_t repacks = 0;            // full re-sorts because a cell ran out of room
  std::int64_t steps = 0;              // time steps so far
};

class DsmcSimulator final : public Simulator {
 public:
  std::string_view name() const override { return "dsmc"; }
  // The shared run driver (run_driver.hpp) with the DSMC method. The case is trusted to be
  // range-checked (cases::load_case / check_case; with RunOptions::N it is checked again).
  // Throws std::runtime_error when no steady state is reached by sampling.warmup_max or the
  // density piles up in a collision cell. With RunOptions::stop_after_blocks = k the run stops
  // after k sampling blocks, writes the checkpoint and returns the first k blocks.
  LayerProfiles run(const cases::Case& c, const RunOptions& opt) override;
  // Of the last run().
  const DsmcDiagnostics& diagnostics() const { return diag_; }

 private:
  DsmcDiagnostics diag_;
};

std::unique_ptr<Simulator> make_dsmc();

namespace detail {
class Engine;
}

// The DSMC engine without the run protocol (no steady-state detection, blocks or output), for
// benchmarks and profiles: initialised like run() (RunOptions::seed, N), then advanced.
class DsmcStepper {
 public:
  DsmcStepper(const cases::Case& c, const RunOptions& opt);
  ~DsmcStepper();
  // Re-bins the cells, then advances by `time` in equal steps of at most the re-binned dt, as
  // a run's segment does; with sample, takes snapshots as a sampling block does.
  void advance(double time, bool sample);
  std::int64_t moves() const;       // particle advances so far
  std::int64_t collisions() const;  // binary collisions so far
  int cells() const;
  double dt() const;  // step of the last advance
  // Particle storage: y, v_x, v_y, v_z, with the collision cells' spare slots.
  double bytes_per_particle() const;

 private:
  std::unique_ptr<cases::Case> case_;
  std::unique_ptr<detail::Engine> e_;
};

}  // namespace granval::sim
