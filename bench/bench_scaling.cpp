// Cost against particle number (issue 15): CPU time per particle and unit of simulated time,
// N = 10⁴ … 10⁶, for
//   DSMC: the elastic Couette workload of bench_dsmc (α = 1, T 1:1, ΔU = 2, h = 15,
//         dt = 0.05 τ_min, sampling blocks as a run takes them);
//   EDMD: the periodic workload of bench_edmd (φ = 0.007, α = 1, cube, default cells).
// Each is warmed up untimed, then timed in chunks; CPU time by std::clock() around the timed
// loop (one core). bench/scripts/scaling_fit.py fits cost ∝ N^p to the JSON and draws the figure.
// BM_EdmdRegions: the bound of memory-local event processing (below).
//   build/bin/bench_scaling --benchmark_format=json > scaling.json
#include <benchmark/benchmark.h>

#include <cmath>
#include <ctime>
#include <memory>

#include "granval/sim/dsmc.hpp"
#include "granval/sim/edmd.hpp"
#include "granval/sim/geometry.hpp"
#include "sim_testing.hpp"

using namespace granval;

namespace {

void report(benchmark::State& st, double cpu, double particle_time, double bytes) {
  st.counters["N"] = static_cast<double>(st.range(0));
  st.counters["ns_per_particle_time"] = 1e9 * cpu / particle_time;
  st.counters["bytes_per_particle"] = bytes;
}

void BM_DsmcScaling(benchmark::State& st) {
  cases::Case c = sim::testkit::make_case("elastic_couette",
                                          {.alpha = 1.0, .T_ratio = 1.0, .dU = 2.0, .h = 15.0}, {});
  c.dsmc.dt_per_tcoll = 0.05;
  const std::int64_t N = st.range(0);
  sim::DsmcStepper s(c, sim::testkit::quiet(1, N));
  s.advance(10.0, false);
  const auto m0 = s.moves();
  double simulated = 0;
  const std::clock_t t0 = std::clock();
  for (auto _ : st) {
    s.advance(2.0, true);
    simulated += 2.0;
  }
  const double cpu = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
  report(st, cpu, simulated * static_cast<double>(N), s.bytes_per_particle());
  st.counters["moves_per_cpu_s"] = static_cast<double>(s.moves() - m0) / cpu;
  st.counters["dt"] = s.dt();
  st.counters["cells"] = s.cells();
}

// The periodic φ = 0.007 elastic cube of N spheres (mean free path 1).
sim::EdmdConfig periodic_cube(std::int64_t N) {
  sim::EdmdConfig cfg;
  cfg.sigma = sim::sigma_for_solid_fraction(3, 0.007);
  cfg.alpha = 1.0;
  cfg.walls = false;
  const double n = sim::n_sigma_for_unit_mfp(3) / (cfg.sigma * cfg.sigma);
  cfg.Lx = cfg.Ly = cfg.Lz = std::cbrt(static_cast<double>(N) / n);
  return cfg;
}

void BM_EdmdScaling(benchmark::State& st) {
  const std::int64_t N = st.range(0);
  const sim::EdmdConfig cfg = periodic_cube(N);
  sim::Rng rng(1);
  std::vector<sim::Vec3> r, v;
  sim::EdmdSystem::random_state(cfg, N, 1.0, 0.0, 0.0, rng, r, v);
  auto sys = std::make_unique<sim::EdmdSystem>(cfg, r, v, &rng);
  sys->run_until(2.0);  // leave the random initial state (not timed)
  const double tstart = sys->time();
  double t = tstart;
  const std::clock_t t0 = std::clock();
  for (auto _ : st) {
    t += 0.25;
    sys->run_until(t);
  }
  const double cpu = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
  report(st, cpu, (t - tstart) * static_cast<double>(N),
         static_cast<double>(sys->bytes()) / static_cast<double>(N));
}

// What memory-local event processing could give at most (the idealised bound of a scheme
// that takes events region by region, e.g. bounded-lag windows): N/10⁴ independent periodic
// boxes of 10⁴ particles each (the workload above at N = 10⁴, the same total memory as one box
// of N), advanced in turn by `window` (range(1)/100) time units each, round after round. No
// coupling between the regions, so no synchronisation cost: a lower bound on the cost of such
// a scheme, not a simulation of one system.
void BM_EdmdRegions(benchmark::State& st) {
  constexpr std::int64_t kRegion = 10000;
  const std::int64_t N = st.range(0);
  const double window = static_cast<double>(st.range(1)) / 100.0;
  const sim::EdmdConfig cfg = periodic_cube(kRegion);
  const std::int64_t K = N / kRegion;
  std::vector<sim::Rng> rngs;
  for (std::int64_t k = 0; k < K; ++k) rngs.emplace_back(static_cast<std::uint64_t>(k + 1));
  std::vector<std::unique_ptr<sim::EdmdSystem>> boxes;
  double bytes = 0;
  for (std::int64_t k = 0; k < K; ++k) {
    std::vector<sim::Vec3> r, v;
    sim::EdmdSystem::random_state(cfg, kRegion, 1.0, 0.0, 0.0, rngs[k], r, v);
    boxes.push_back(std::make_unique<sim::EdmdSystem>(cfg, r, v, &rngs[k]));
    boxes.back()->run_until(2.0);  // leave the random initial state (not timed)
    bytes += static_cast<double>(boxes.back()->bytes());
  }
  const double tstart = boxes.front()->time();
  double t = tstart;
  const std::clock_t t0 = std::clock();
  for (auto _ : st) {
    t += window;
    for (auto& b : boxes) b->run_until(t);
  }
  const double cpu = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
  report(st, cpu, (t - tstart) * static_cast<double>(N), bytes / static_cast<double>(N));
}

// N = 10⁴, 3×10⁴, …, 10⁶ for both.
void sizes(benchmark::internal::Benchmark* b) {
  for (const std::int64_t N : {10000, 30000, 100000, 300000, 1000000}) b->Arg(N);
  b->Unit(benchmark::kMillisecond)->MinTime(3.0);
}

}  // namespace

BENCHMARK(BM_DsmcScaling)->Apply(sizes);
BENCHMARK(BM_EdmdScaling)->Apply(sizes);
BENCHMARK(BM_EdmdRegions)
    ->ArgsProduct({{10000, 30000, 100000, 300000, 1000000}, {5, 25}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

BENCHMARK_MAIN();
