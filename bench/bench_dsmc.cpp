// DSMC cost (results in bench/RESULTS.md, section DSMC): particle moves and collisions per
// CPU second, measured with std::clock() around the timed loop (one core), and the storage per
// particle. Workloads:
//   SystemA:        SPEC §7 system A (d = 3, α = 0.9, T+/T− = 10, ΔU = 5.5, h = 15),
//                   N = 2×10⁵, the case defaults (cells λ/3, dt = dt_per_tcoll τ_min, snapshots
//                   every ½ τ_min: sim/dsmc/README.md);
//   ElasticCouette: α = 1, equal walls, ΔU = 2, dt = 0.05 τ_min so that collisions are ≈ 2.4%
//                   of moves (the SPARTA comparison workload), a snapshot every 10 steps
//                   (½ τ_min); ElasticCouetteUnsampled: the same without sampling.
// Each starts from the run's initial state, is advanced 20 time units untimed, then timed in
// chunks of 2 time units (re-binning at each chunk, as a run does at each boundary).
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>

#include "granval/sim/dsmc.hpp"
#include "sim_testing.hpp"

using namespace granval;
using sim::testkit::make_case;

namespace {

const cases::Case kSystemA = make_case("system_A", {.T_ratio = 10.0, .dU = 5.5, .h = 15.0}, {});

cases::Case elastic_couette() {
  cases::Case c =
      make_case("elastic_couette", {.alpha = 1.0, .T_ratio = 1.0, .dU = 2.0, .h = 15.0}, {});
  c.dsmc.dt_per_tcoll = 0.05;
  return c;
}

void run(benchmark::State& state, const cases::Case& c, int threads = 1, bool sample = true) {
  sim::RunOptions o = sim::testkit::quiet(1, state.range(0));
  o.threads = threads;
  sim::DsmcStepper s(c, o);
  s.advance(20.0, false);
  const auto m0 = s.moves(), c0 = s.collisions();
  const std::clock_t t0 = std::clock();
  const auto w0 = std::chrono::steady_clock::now();
  for (auto _ : state) s.advance(2.0, sample);
  const double cpu = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double moves = static_cast<double>(s.moves() - m0);
  const double coll = static_cast<double>(s.collisions() - c0);
  state.counters["moves_per_cpu_s"] = moves / cpu;  // std::clock(): all threads
  state.counters["moves_per_wall_s"] = moves / wall;
  state.counters["collisions_per_cpu_s"] = coll / cpu;
  state.counters["collisions_per_move"] = coll / moves;
  state.counters["bytes_per_particle"] = s.bytes_per_particle();
  state.counters["cells"] = s.cells();
  state.counters["dt"] = s.dt();
}

void BM_DsmcSystemA(benchmark::State& state) {
  run(state, kSystemA);
}
void BM_DsmcElasticCouette(benchmark::State& state) {
  run(state, elastic_couette());
}
// The same without sampling: what compare.sh's SPARTA figure measures (its first run, the
// equilibration, has no sampling fixes; its sampled second run is 13–20% slower), for
// bench/scripts/compare_dsmc_phases.sh.
void BM_DsmcElasticCouetteUnsampled(benchmark::State& state) {
  run(state, elastic_couette(), 1, false);
}
// One run on range(1) threads (RunOptions::threads): the speed-up is the ratio of
// moves_per_wall_s at 2 and 1 threads, measured in one run on an otherwise idle machine.
void BM_DsmcThreads(benchmark::State& state) {
  run(state, state.range(2) ? kSystemA : elastic_couette(), static_cast<int>(state.range(1)));
}

}  // namespace

BENCHMARK(BM_DsmcSystemA)->Arg(200000)->Arg(20000)->Unit(benchmark::kMillisecond)->MinTime(5.0);
BENCHMARK(BM_DsmcElasticCouette)
    ->Arg(200000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(5.0);

BENCHMARK(BM_DsmcElasticCouetteUnsampled)->Arg(200000)->Unit(benchmark::kMillisecond)->MinTime(5.0);

BENCHMARK(BM_DsmcThreads)
    ->ArgNames({"N", "threads", "systemA"})
    ->ArgsProduct({{200000}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(5.0)
    ->UseRealTime();

BENCHMARK_MAIN();
