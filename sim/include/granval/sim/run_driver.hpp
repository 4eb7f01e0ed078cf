// The run driver shared by every simulator (DESIGN: "one run driver … serve every simulator; a
// method supplies only its physics"). It owns the protocol of a run — warm-up to
// sampling.warmup_min, steady-state test blocks of kSubBlocks sub-blocks judged by
// steady_state.hpp until steady (error at sampling.warmup_max), sampling.blocks sampling
// blocks — and everything around it: the LayerSampler and the output LayerProfiles (with each
// block's start and end time), wall fluxes from the method's exact tallies, the steady-state
// text, CPU and wall time, one progress line on stderr, checkpoints at the loop's boundaries,
// RunOptions::stop_after_blocks, and the common RunMeta fields and checkpoint fingerprint.
// A method implements RunMethod; its Simulator::run builds it and calls run_driver().
// Details and the checkpoint cadence: sim/README.md.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "granval/cases/case.hpp"
#include "granval/cases/load.hpp"
#include "granval/sim/checkpoint.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/initial_state.hpp"
#include "granval/sim/layer_profiles.hpp"
#include "granval/sim/sampler.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/sim/thermal_wall.hpp"

namespace granval::sim {

inline constexpr int kSubBlocks = 8;  // sub-blocks per steady-state test block

// What a stretch of simulated time is for.
enum class Segment : int { warmup, test, sample };
std::string_view segment_name(Segment s);  // "warm-up", "steady?", "sampling" (progress line)

// What a method reports of one advance().
struct SegmentResult {
  double duration = 0.0;    // simulated time actually covered (the method's time grid)
  WallTally lo, hi;         // exchanges with the walls during the segment (exact tallies)
  double dissipated = 0.0;  // energy lost in inelastic collisions during it (m = 1, all N)
};

// Facts of a run that the driver needs from the method and that never change during it.
struct MethodSetup {
  std::string name;   // "dsmc": meta.method, progress label, checkpoint kind "<name>/2"
  Geometry geometry;  // internal units with the method's particle diameter
  std::int64_t particles = 0;
  double area = 0.0;  // cross-section A = N/(n̄ h) of the column: fluxes are per unit of A
  // The gas start_fresh() draws (sampling.start); its description() is RunMeta::start.
  std::shared_ptr<const InitialState> start;
};
// The setup of a method with diameter sigma and N particles for case c (A = N/(n̄ h)); builds
// the initial state once (theory::couette_state for sampling.start = "theory").
MethodSetup method_setup(std::string name, const cases::Case& c, double sigma, std::int64_t N);

// CPU time of the calling thread (the driver charges a run with its thread's, plus the
// method's helper threads', RunMethod::helper_cpu_s).
double thread_cpu_seconds();

// The physics of one method. The driver calls start_fresh() or load() once, then advance()
// segment after segment; boundary() at every boundary of its loop (after a warm-up segment, a
// whole test block, a sampling block), where it may then call save().
class RunMethod {
 public:
  using Tick = std::function<void()>;
  virtual ~RunMethod() = default;

  // Initial state from RunOptions::seed.
  virtual void start_fresh() = 0;
  // Advances by `duration` as exactly as the method's time grid allows and returns what it
  // covered. With a sampler, takes snapshots into it (spread evenly over the segment) and adds
  // the collisions and collisional transfer; kind says which phase the segment belongs to.
  // Calls tick() every so often (cheap: the driver's progress line).
  virtual SegmentResult advance(double duration, Segment kind, LayerSampler* sampler,
                                const Tick& tick) = 0;
  virtual double time() const = 0;                     // simulated time
  virtual double collisions_per_particle() const = 0;  // so far, warm-up included (progress)
  // At a boundary: make the future depend only on what save() stores (EDMD re-predicts its
  // events, DSMC re-bins its cells, LAMMPS re-neighbours), so a resumed run is bit-identical.
  virtual void boundary() {}
  // After sampling block `block` of `out` is closed (out.t_start/t_end set): method diagnostics.
  virtual void end_block(int block, const LayerProfiles& out) {
    (void)block;
    (void)out;
  }
  // The method's own state at a boundary; its keys must not be the driver's (run_driver.cpp
  // refuses a collision).
  virtual void save(Checkpoint& k) = 0;
  virtual void load(const Checkpoint& k) = 0;
  // The method's part of the checkpoint fingerprint: its knobs and derived resolution.
  virtual std::string fingerprint() const = 0;
  // The method's RunMeta additions: version suffix, steady-state suffix (appended to the
  // driver's text), cost.collisions, cost.particle_moves, cost.bytes_per_particle.
  virtual void fill_meta(RunMeta& m) const = 0;
  // CPU time of the method's own helper threads since it was made (the driver charges the run
  // with its thread's CPU time plus this).
  virtual double helper_cpu_s() const { return 0.0; }
};

// Runs the protocol of sim/README.md for case c (already carrying RunOptions::N, see
// with_particles) and returns the profiles. Throws std::invalid_argument for bad RunOptions,
// std::runtime_error for a checkpoint of another run and for no steady state by warmup_max.
LayerProfiles run_driver(const cases::Case& c, const RunOptions& opt, const MethodSetup& setup,
                         RunMethod& method);

// The case a method runs: c, or with RunOptions::N as the method's particle number (member
// `settings` of Case: &Case::dsmc, &Case::edmd, &Case::lammps), range-checked again by the
// case loader's checker (cases::check_case throws cases::CaseError).
template <class Settings>
cases::Case with_particles(const cases::Case& c, const RunOptions& opt,
                           Settings cases::Case::*settings) {
  if (!opt.N) return c;
  cases::Case k = c;
  (k.*settings).N = *opt.N;
  cases::check_case(k);
  return k;
}

// %.6g, for messages, fingerprints and RunMeta::steady_state.
inline std::string format_g(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

}  // namespace granval::sim
