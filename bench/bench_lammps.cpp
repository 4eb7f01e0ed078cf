// Cost of the LAMMPS cross-check (sim/lammps/): atom-steps per second of a whole run through
// sim::make_simulator("lammps") (set-up, integration, wall fix, sampling), for the default
// contact time and resolution. Results in bench/RESULTS.md, "LAMMPS cross-check cost".
#include <benchmark/benchmark.h>

#include <cmath>
#include <stdexcept>

#include "granval/cases/case.hpp"
#include "granval/sim/simulator.hpp"

namespace {

using namespace granval;

// args: N, walls (0 = homogeneous cooling, 1 = the CI cross-check geometry), sampling layers.
void BM_LammpsRun(benchmark::State& state) {
  cases::Case c;
  c.name = "bench_lammps";
  c.physics.alpha = 0.9;
  c.physics.walls = state.range(1) != 0;
  c.physics.T_ratio = c.physics.walls ? 2.0 : 1.0;
  c.physics.dU = c.physics.walls ? 3.0 : 0.0;
  c.physics.h = 6.0;
  c.sampling.layers = 12;
  c.sampling.blocks = 2;
  c.sampling.warmup_min = 0.5;
  c.sampling.block_time = 1.0;
  c.lammps.N = state.range(0);
  std::unique_ptr<sim::Simulator> s;
  try {
    s = sim::make_simulator("lammps");
  } catch (const std::invalid_argument& e) {
    state.SkipWithError(e.what());
    return;
  }
  sim::RunOptions opt;
  opt.progress = false;
  double atom_steps = 0, cpu = 0;
  for (auto _ : state) {
    const sim::LayerProfiles p = s->run(c, opt);
    atom_steps += static_cast<double>(p.meta.cost.particle_moves);
    cpu += p.meta.cost.cpu_s;
  }
  state.counters["atom_steps_per_cpu_s"] = atom_steps / cpu;
  state.counters["atom_steps_per_s"] = benchmark::Counter(atom_steps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LammpsRun)
    ->Args({2000, 0})
    ->Args({800, 1})
    ->Args({8000, 1})
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
