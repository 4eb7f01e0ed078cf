// The `edmd` simulator: builds the box of a Case, warms up, samples blocks of layer profiles
// through the shared LayerSampler (SPEC §6) and the wall fluxes from the ThermalWall tallies.
#include "granval/sim/edmd.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

#include "granval/sim/geometry.hpp"
#include "granval/sim/progress.hpp"

namespace granval::sim {
namespace {

// Default snapshot interval: 0.1 λ̄/sqrt(T-/m), about a sixth of the mean free time at T-;
// a snapshot costs ~N adds, less than the ~0.1 N collisions simulated in between.
constexpr double kDefaultSampleInterval = 0.1;
// Default TC time (internal units) when edmd.tc_model is on and edmd.t_c = 0: 10⁻⁴ mean
// free times, small enough not to touch the dilute dynamics (Luding & McNamara 1998).
constexpr double kDefaultTc = 1e-4;

WallFlux flux_of(const WallTally& t, double area, double duration) {
  const double s = 1.0 / (area * duration);
  return {t.momentum_in.x * s, t.momentum_in.y * s, t.energy_in * s,
          static_cast<double>(t.hits) * s};
}

}  // namespace

LayerProfiles EdmdSimulator::run(const cases::Case& c, const RunOptions& opt) {
  const cases::Physics& ph = c.physics;
  const cases::Sampling& sm = c.sampling;
  const std::int64_t N = opt.N.value_or(c.edmd.N);
  if (N < 2 * sm.layers)
    throw std::invalid_argument("edmd: N = " + std::to_string(N) + " too small for " +
                                std::to_string(sm.layers) + " layers (need N >= 2 * layers)");
  if (!(c.edmd.aspect > 0.0))
    throw std::invalid_argument("edmd.aspect = " + std::to_string(c.edmd.aspect) +
                                ", expected aspect > 0");
  const auto cpu0 = std::clock();
  const auto wall0 = std::chrono::steady_clock::now();

  const Geometry g = make_geometry(ph, sigma_for_solid_fraction(ph.d, ph.solid_fraction));
  EdmdConfig cfg;
  cfg.d = ph.d;
  cfg.sigma = g.sigma;
  cfg.alpha = ph.alpha;
  cfg.walls = ph.walls;
  cfg.wall_lo = g.wall_lo();
  cfg.wall_hi = g.wall_hi();
  cfg.Ly = g.h;
  // Walls act on particle centres, so n̄ = N / (h · area) counts centres in the slab.
  const double area = static_cast<double>(N) / (g.n_mean * g.h);
  if (ph.d == 3) {
    cfg.Lz = std::sqrt(area / c.edmd.aspect);
    cfg.Lx = c.edmd.aspect * cfg.Lz;
  } else {
    cfg.Lx = area;
  }
  cfg.cell_occupancy = cell_occupancy;
  cfg.tc_model = c.edmd.tc_model;
  cfg.t_c = c.edmd.t_c > 0.0 ? c.edmd.t_c : kDefaultTc;

  Rng rng(opt.seed);
  std::vector<Vec3> r, v;
  const double T0 = ph.walls ? 0.5 * (g.T_lo + g.T_hi) : 1.0;
  EdmdSystem::random_state(cfg, N, T0, ph.walls ? g.U_lo : 0.0, ph.walls ? g.U_hi : 0.0, rng, r, v);
  EdmdSystem sys(cfg, std::move(r), std::move(v), &rng);
  LayerSampler sampler(ph.d, g.h, sm.layers, g.n_mean, N);

  LayerProfiles out;
  out.resize(sm.blocks, sm.layers);
  out.y_edges.resize(sm.layers + 1);
  for (int k = 0; k <= sm.layers; ++k) out.y_edges[k] = -0.5 * g.h + g.h * k / sm.layers;
  RunMeta& m = out.meta;
  m.case_name = c.name;
  m.method = "edmd";
  m.version = std::string(GRANVAL_VERSION) + " (" + GRANVAL_GIT_COMMIT + ")";
  m.seed = opt.seed;
  m.d = ph.d;
  m.alpha = ph.alpha;
  m.h = g.h;
  m.T_lo = g.T_lo;
  m.T_hi = g.T_hi;
  m.U_lo = g.U_lo;
  m.U_hi = g.U_hi;
  m.T_ratio = ph.T_ratio;
  m.dU = ph.dU;
  m.n_mean = g.n_mean;
  m.sigma = g.sigma;
  m.particles = N;

  const double dt = sm.sample_interval > 0.0 ? sm.sample_interval : kDefaultSampleInterval;
  const int per_block = std::max(1, static_cast<int>(std::lround(sm.block_time / dt)));
  const double block_time = per_block * dt;
  const double total = sm.warmup_min + sm.blocks * block_time;
  Progress progress("edmd " + c.name, opt.progress);
  auto coll_pp = [&] { return 2.0 * static_cast<double>(sys.counters().collisions) / N; };

  // Warm-up. TODO(steady_state): use the shared steady-state detector (sim/core) when it lands;
  // until then a fixed warm-up of sampling.warmup_min.
  for (double t = dt; t < sm.warmup_min + 0.5 * dt; t += dt) {
    sys.run_until(t);
    progress.update("warm-up", sys.time(), coll_pp(), sys.time() / total);
  }
  m.warmup_time = sys.time();
  m.block_time = block_time;
  m.steady_state = "fixed warm-up of sampling.warmup_min = " + std::to_string(sm.warmup_min) +
                   " (no steady-state test applied)";

  sys.set_sampler(&sampler);
  const double t_start = sys.time();
  for (int b = 0; b < sm.blocks; ++b) {
    sys.tally_lo() = {};
    sys.tally_hi() = {};
    const double tb = t_start + b * block_time;
    for (int s = 1; s <= per_block; ++s) {
      sys.run_until(tb + s * dt);
      for (std::size_t i = 0; i < sys.size(); ++i) sampler.add(sys.position(i).y, sys.velocity(i));
      sampler.end_snapshot();
      progress.update("sampling", sys.time(), coll_pp(), sys.time() / total);
    }
    sampler.end_block(block_time, b, out);
    out.wall_lo[b] = flux_of(sys.tally_lo(), area, block_time);
    out.wall_hi[b] = flux_of(sys.tally_hi(), area, block_time);
  }
  sys.set_sampler(nullptr);
  progress.finish(sys.time(), coll_pp());

  Cost& cost = m.cost;
  cost.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  cost.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  cost.particles = N;
  cost.collisions = sys.counters().collisions;
  cost.particle_moves = sys.counters().events();
  cost.bytes_per_particle = static_cast<double>(sys.bytes()) / static_cast<double>(N);
  if (cfg.tc_model)
    m.steady_state += "; TC model t_c = " + std::to_string(cfg.t_c) + ", " +
                      std::to_string(sys.counters().tc_activations) + " activations";
  return out;
}

std::unique_ptr<Simulator> make_edmd() {
  return std::make_unique<EdmdSimulator>();
}

}  // namespace granval::sim
