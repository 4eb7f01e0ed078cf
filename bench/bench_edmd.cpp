// EDMD speed: collisions and events per CPU-second for N ≈ 10⁴ spheres at φ = 0.007 and 0.05,
// elastic and α = 0.9, fully periodic and between the thermal walls of system E (SPEC §7:
// T+/T− = 10, ΔU = 14, h = 15 λ̄). Results and commands: bench/RESULTS.md, section EDMD.
//   build-*/bin/bench_edmd --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "granval/sim/edmd.hpp"
#include "granval/sim/geometry.hpp"

namespace {

using namespace granval::sim;

// args: phi × 1000, alpha × 100, walls (0/1), cell occupancy × 100.
EdmdConfig make_config(const benchmark::State& st, std::int64_t N) {
  EdmdConfig cfg;
  const double phi = st.range(0) / 1000.0;
  cfg.sigma = sigma_for_solid_fraction(3, phi);
  cfg.alpha = st.range(1) / 100.0;
  cfg.walls = st.range(2) != 0;
  cfg.cell_occupancy = st.range(3) / 100.0;
  const double n = n_sigma_for_unit_mfp(3) / (cfg.sigma * cfg.sigma);
  if (cfg.walls) {
    cfg.Ly = 15.0;
    const double U = std::numbers::sqrt2 * 7.0;  // ΔU = 14 in sqrt(2T−/m)
    cfg.wall_lo = {1.0, -U, +1, 3, 1.0};
    cfg.wall_hi = {10.0, U, -1, 3, 1.0};
    cfg.Lx = cfg.Lz = std::sqrt(static_cast<double>(N) / (n * cfg.Ly));
  } else {
    cfg.Lx = cfg.Ly = cfg.Lz = std::cbrt(static_cast<double>(N) / n);
  }
  return cfg;
}

void BM_Edmd(benchmark::State& st) {
  const std::int64_t N = 10000;
  const EdmdConfig cfg = make_config(st, N);
  Rng rng(1);
  std::vector<Vec3> r, v;
  const double T0 = cfg.walls ? 5.5 : 1.0;
  EdmdSystem::random_state(cfg, N, T0, cfg.walls ? cfg.wall_lo.U : 0.0,
                           cfg.walls ? cfg.wall_hi.U : 0.0, rng, r, v);
  auto sys = std::make_unique<EdmdSystem>(cfg, r, v, &rng);
  sys->run_until(5.0);  // leave the random initial state (not timed)
  const EdmdCounters c0 = sys->counters();
  double t = sys->time();
  for (auto _ : st) {
    t += 0.5;
    sys->run_until(t);
  }
  const EdmdCounters& c = sys->counters();
  st.counters["collisions/s"] = benchmark::Counter(
      static_cast<double>(c.collisions - c0.collisions), benchmark::Counter::kIsRate);
  st.counters["events/s"] = benchmark::Counter(static_cast<double>(c.events() - c0.events()),
                                               benchmark::Counter::kIsRate);
  st.counters["events/coll"] = static_cast<double>(c.events() - c0.events()) /
                               static_cast<double>(c.collisions - c0.collisions);
  const auto nc = sys->cells();
  st.counters["cells"] = static_cast<double>(nc[0]) * nc[1] * nc[2];
}

// Main table: φ ∈ {0.007, 0.05} × α ∈ {1, 0.9} × {periodic, walls}, default occupancy 0.35.
BENCHMARK(BM_Edmd)
    ->ArgNames({"phi_e3", "alpha_e2", "walls", "occ_e2"})
    ->ArgsProduct({{7, 50}, {100, 90}, {0, 1}, {35}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
// Cell-size study at φ = 0.007 with walls (system E): mean particles per cell.
BENCHMARK(BM_Edmd)
    ->ArgNames({"phi_e3", "alpha_e2", "walls", "occ_e2"})
    ->ArgsProduct({{7}, {90}, {1}, {20, 35, 50, 100, 200}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
// Cell-size study at φ = 0.05, periodic.
BENCHMARK(BM_Edmd)
    ->ArgNames({"phi_e3", "alpha_e2", "walls", "occ_e2"})
    ->ArgsProduct({{50}, {100}, {0}, {20, 35, 50, 100}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
