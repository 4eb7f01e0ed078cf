// The `edmd` simulator: builds the box of a Case, warms up, tests for steady state with the
// shared detector (steady_state.hpp), samples blocks of layer profiles through the shared
// LayerSampler (SPEC §6) and the wall fluxes from the ThermalWall tallies, and checkpoints at
// block boundaries (checkpoint.hpp) so that a resumed run is identical to an uninterrupted one.
#include "granval/sim/edmd.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "granval/sim/checkpoint.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/progress.hpp"
#include "granval/sim/run_phase.hpp"
#include "granval/sim/steady_state.hpp"
#include "granval/version.hpp"

namespace granval::sim {
namespace {

// Default snapshot interval: 0.1 λ̄/sqrt(T-/m), about a sixth of the mean free time at T-;
// a snapshot costs ~N adds, less than the ~0.1 N collisions simulated in between.
constexpr double kDefaultSampleInterval = 0.1;
// Default TC time (internal units) when edmd.tc_model is on and edmd.t_c = 0: 10⁻⁴ mean
// free times, small enough not to touch the dilute dynamics (Luding & McNamara 1998).
constexpr double kDefaultTc = 1e-4;
constexpr const char* kCheckpointKind = "edmd/1";

class Runner {
 public:
  Runner(const cases::Case& c, const RunOptions& opt, double cell_occupancy)
      : c_(c), opt_(opt), N_(opt.N.value_or(c.edmd.N)), L_(c.sampling.layers) {
    validate();
    const cases::Physics& ph = c.physics;
    g_ = make_geometry(ph, sigma_for_solid_fraction(ph.d, ph.solid_fraction));
    cfg_.d = ph.d;
    cfg_.sigma = g_.sigma;
    cfg_.alpha = ph.alpha;
    cfg_.walls = ph.walls;
    cfg_.wall_lo = g_.wall_lo();
    cfg_.wall_hi = g_.wall_hi();
    cfg_.Ly = g_.h;
    // Walls act on particle centres, so n̄ = N / (h · area) counts centres in the slab.
    area_ = static_cast<double>(N_) / (g_.n_mean * g_.h);
    if (ph.d == 3) {
      cfg_.Lz = std::sqrt(area_ / c.edmd.aspect);
      cfg_.Lx = c.edmd.aspect * cfg_.Lz;
    } else {
      cfg_.Lx = area_;
    }
    cfg_.cell_occupancy = cell_occupancy;
    cfg_.tc_model = c.edmd.tc_model;
    cfg_.t_c = c.edmd.t_c > 0.0 ? c.edmd.t_c : kDefaultTc;
    dt_ = c.sampling.sample_interval > 0.0 ? c.sampling.sample_interval : kDefaultSampleInterval;
    per_block_ = std::max(1, static_cast<int>(std::lround(c.sampling.block_time / dt_)));
    per_sub_ = std::max(1, static_cast<int>(std::lround(c.sampling.block_time / kSubBlocks / dt_)));
    out_.resize(c.sampling.blocks, L_);
    out_.y_edges.resize(L_ + 1);
    for (int k = 0; k <= L_; ++k) out_.y_edges[k] = -0.5 * g_.h + g_.h * k / L_;
  }

  LayerProfiles run() {
    const double cpu0 = cpu_seconds();
    const auto wall0 = std::chrono::steady_clock::now();
    rng_ = Rng(opt_.seed);
    sampler_ = std::make_unique<LayerSampler>(c_.physics.d, g_.h, L_, g_.n_mean, N_);
    if (opt_.resume && !opt_.checkpoint_path.empty() &&
        std::filesystem::exists(opt_.checkpoint_path)) {
      load(opt_.checkpoint_path);
    } else {
      std::vector<Vec3> r, v;
      const double T0 = cfg_.walls ? 0.5 * (g_.T_lo + g_.T_hi) : 1.0;
      EdmdSystem::random_state(cfg_, N_, T0, cfg_.walls ? g_.U_lo : 0.0, cfg_.walls ? g_.U_hi : 0.0,
                               rng_, r, v);
      sys_ = std::make_unique<EdmdSystem>(cfg_, std::move(r), std::move(v), &rng_);
    }
    Progress progress("edmd " + c_.name, opt_.progress);
    prog_ = &progress;
    const SteadyCriterion crit{4.0, 4.0, cfg_.walls};
    auto last_ck = std::chrono::steady_clock::now();
    bool stopped = false;
    const auto& sm = c_.sampling;
    while (phase_ != kDone) {
      if (phase_ == kWarmup) {
        if (sys_->time() >= sm.warmup_min - 1e-9) {
          phase_ = cfg_.walls ? kTest : kSampling;
          if (!cfg_.walls) {
            warmup_time_ = sys_->time();
            steady_text_ =
                "not applicable (walls = false: homogeneous cooling); sampling from t = " +
                format_g(warmup_time_);
          }
          continue;
        }
        const double t0 = sys_->time();
        const int n = std::max(
            1, static_cast<int>(std::lround(std::min(sm.block_time, sm.warmup_min - t0) / dt_)));
        for (int s = 1; s <= n; ++s) advance_to(t0 + s * dt_, false);
      } else if (phase_ == kTest) {
        if (sys_->time() >= sm.warmup_max)
          throw std::runtime_error(
              "edmd: case " + c_.name + ": no steady state by t = " + format_g(sys_->time()) +
              " (sampling.warmup_max = " + format_g(sm.warmup_max) + ") after " +
              std::to_string(tests_) + " test blocks; last test: " + last_verdict_);
        LayerProfiles sub;
        sub.resize(kSubBlocks, L_);
        std::vector<double> diss(kSubBlocks);
        for (int s = 0; s < kSubBlocks; ++s) diss[s] = run_block(per_sub_, sub, s);
        const TestBlock tb = summarize(sub, diss);
        ++tests_;
        if (have_prev_) {
          const SteadyVerdict v = compare(prev_, tb, crit);
          last_verdict_ = v.text;
          if (v.steady) {
            phase_ = kSampling;
            warmup_time_ = sys_->time();
            steady_text_ = "steady at t = " + format_g(warmup_time_) + " after " +
                           std::to_string(tests_) + " test blocks of " + format_g(sm.block_time) +
                           ": " + v.text;
          }
        }
        prev_ = tb;
        have_prev_ = true;
      } else {
        run_block(per_block_, out_, blocks_done_);
        ++blocks_done_;
        if (blocks_done_ == sm.blocks) phase_ = kDone;
        if (opt_.stop_after_blocks && blocks_done_ == *opt_.stop_after_blocks && phase_ != kDone)
          stopped = true;
      }
      // Block boundary: predictions made afresh, so the future depends only on what a
      // checkpoint stores (EdmdSystem::resync).
      sys_->resync();
      cpu_s_ += cpu_seconds() - cpu0 - cpu_counted_;
      cpu_counted_ = cpu_seconds() - cpu0;
      const auto now = std::chrono::steady_clock::now();
      wall_s_ += std::chrono::duration<double>(now - wall0).count() - wall_counted_;
      wall_counted_ = std::chrono::duration<double>(now - wall0).count();
      if (!opt_.checkpoint_path.empty() &&
          (stopped ||
           std::chrono::duration<double>(now - last_ck).count() >= opt_.checkpoint_every_s)) {
        save(opt_.checkpoint_path);
        last_ck = now;
      }
      if (stopped) break;
    }
    progress.finish(sys_->time(), coll_pp());
    prog_ = nullptr;

    LayerProfiles p = out_;
    if (stopped) p.keep_blocks(blocks_done_);  // the blocks completed so far
    fill_meta(p.meta, stopped);
    return p;
  }

 private:
  void validate() const {
    const auto bad = [&](const std::string& what) {
      throw std::invalid_argument("edmd: case " + c_.name + ": " + what);
    };
    const cases::Physics& ph = c_.physics;
    if (ph.d != 2 && ph.d != 3) bad("physics.d = " + std::to_string(ph.d) + ", expected 2 or 3");
    if (!(ph.alpha > 0 && ph.alpha <= 1))
      bad("physics.alpha = " + format_g(ph.alpha) + ", expected 0 < alpha <= 1");
    if (!(ph.h > 0)) bad("physics.h = " + format_g(ph.h) + ", expected h > 0");
    if (!(ph.T_ratio > 0)) bad("physics.T_ratio = " + format_g(ph.T_ratio) + ", expected > 0");
    if (!(ph.solid_fraction > 0 && ph.solid_fraction < 0.3))
      bad("physics.solid_fraction = " + format_g(ph.solid_fraction) +
          ", expected 0 < solid_fraction < 0.3 (random insertion)");
    if (!(c_.edmd.aspect > 0)) bad("edmd.aspect = " + format_g(c_.edmd.aspect) + ", expected > 0");
    if (c_.edmd.t_c < 0) bad("edmd.t_c = " + format_g(c_.edmd.t_c) + ", expected >= 0");
    if (L_ < 1) bad("sampling.layers must be >= 1");
    if (c_.sampling.blocks < 1) bad("sampling.blocks must be >= 1");
    if (!(c_.sampling.block_time > 0)) bad("sampling.block_time must be > 0");
    if (N_ < 10LL * L_)
      bad("edmd.N = " + std::to_string(N_) + " too small for " + std::to_string(L_) +
          " layers (need >= 10 per layer)");
    if (N_ > (1LL << 31) - 1) bad("edmd.N = " + std::to_string(N_) + " exceeds 2^31 - 1");
    if (opt_.stop_after_blocks && *opt_.stop_after_blocks < 1)
      bad("stop_after_blocks must be >= 1");
  }

  double coll_pp() const {
    return 2.0 * static_cast<double>(sys_->counters().collisions) / static_cast<double>(N_);
  }

  void advance_to(double t, bool sample) {
    sys_->run_until(t);
    if (sample) {
      for (std::size_t i = 0; i < sys_->size(); ++i)
        sampler_->add(sys_->position(i).y, sys_->velocity(i));
      sampler_->end_snapshot();
    }
    const double total = c_.sampling.warmup_min + c_.sampling.blocks * per_block_ * dt_;
    const char* phase = phase_ == kWarmup ? "warm-up" : phase_ == kTest ? "steady?" : "sampling";
    const double done = phase_ == kSampling
                            ? c_.sampling.warmup_min + (blocks_done_ * per_block_ * dt_)
                            : std::min(sys_->time(), c_.sampling.warmup_min);
    prog_->update(phase, sys_->time(), coll_pp(), std::min(1.0, done / total));
  }

  // One block of `snaps` snapshots into block b of `out`; returns the energy dissipated in
  // collisions per unit wall area per unit time (steady-state energy balance).
  double run_block(int snaps, LayerProfiles& out, int b) {
    sys_->tally_lo() = {};
    sys_->tally_hi() = {};
    const double e0 = sys_->counters().energy_lost;
    const double t0 = sys_->time();
    sys_->set_sampler(sampler_.get());
    for (int s = 1; s <= snaps; ++s) advance_to(t0 + s * dt_, true);
    sys_->set_sampler(nullptr);
    const double duration = sys_->time() - t0;
    sampler_->end_block(duration, b, out);
    out.wall_lo[b] = wall_flux(sys_->tally_lo(), area_, duration);
    out.wall_hi[b] = wall_flux(sys_->tally_hi(), area_, duration);
    return (sys_->counters().energy_lost - e0) / (area_ * duration);
  }

  void fill_meta(RunMeta& m, bool stopped) const {
    const cases::Physics& ph = c_.physics;
    m.case_name = c_.name;
    m.method = "edmd";
    m.version = std::string(GRANVAL_VERSION) + " (" + granval::git_commit() + ")";
    m.seed = opt_.seed;
    m.d = ph.d;
    m.alpha = ph.alpha;
    m.h = g_.h;
    m.T_lo = g_.T_lo;
    m.T_hi = g_.T_hi;
    m.U_lo = g_.U_lo;
    m.U_hi = g_.U_hi;
    m.T_ratio = ph.T_ratio;
    m.dU = ph.dU;
    m.n_mean = g_.n_mean;
    m.sigma = g_.sigma;
    m.particles = N_;
    m.warmup_time = warmup_time_;
    m.block_time = per_block_ * dt_;
    const EdmdCounters& k = sys_->counters();
    m.steady_state = steady_text_;
    if (cfg_.tc_model)
      m.steady_state += "; TC model t_c = " + format_g(cfg_.t_c) + ": " +
                        std::to_string(k.tc_activations) + " activations";
    if (stopped)
      m.steady_state += "; stopped after " + std::to_string(blocks_done_) +
                        " blocks (stop_after_blocks), checkpoint " + opt_.checkpoint_path;
    m.cost.cpu_s = cpu_s_;
    m.cost.wall_s = wall_s_;
    m.cost.particles = N_;
    m.cost.collisions = k.collisions;
    m.cost.particle_moves = k.events();
    m.cost.bytes_per_particle = static_cast<double>(sys_->bytes()) / static_cast<double>(N_);
  }

  std::string fingerprint() const {
    const cases::Physics& ph = c_.physics;
    return "edmd case=" + c_.name + " d=" + std::to_string(ph.d) + " alpha=" + format_g(ph.alpha) +
           " T_ratio=" + format_g(ph.T_ratio) + " dU=" + format_g(ph.dU) +
           " U_mean=" + format_g(ph.U_mean) + " h=" + format_g(ph.h) +
           " walls=" + std::to_string(ph.walls) + " phi=" + format_g(ph.solid_fraction) +
           " N=" + std::to_string(N_) + " aspect=" + format_g(c_.edmd.aspect) +
           " tc=" + std::to_string(c_.edmd.tc_model) + "/" + format_g(cfg_.t_c) +
           " layers=" + std::to_string(L_) + " blocks=" + std::to_string(c_.sampling.blocks) +
           " block_time=" + format_g(c_.sampling.block_time) + " dt=" + format_g(dt_) +
           " seed=" + std::to_string(opt_.seed) + " occ=" + format_g(cfg_.cell_occupancy);
  }

  // The whole state at a block boundary, right after resync().
  void save(const std::string& path) {
    Checkpoint k;
    k.kind = kCheckpointKind;
    k.str["fingerprint"] = fingerprint();
    k.str["steady_state"] = steady_text_;
    k.str["last_verdict"] = last_verdict_;
    const EdmdState st = sys_->state();
    std::vector<double> r, v;
    for (std::size_t i = 0; i < st.r.size(); ++i) {
      r.insert(r.end(), {st.r[i].x, st.r[i].y, st.r[i].z});
      v.insert(v.end(), {st.v[i].x, st.v[i].y, st.v[i].z});
    }
    k.f64["r"] = r, k.f64["v"] = v, k.f64["t_last"] = st.t_last;
    k.i64["count"] = st.count, k.i64["cell"] = st.cell;
    k.i64["grid"] = {st.grid[0], st.grid[1], st.grid[2]};
    k.put("now", st.now);
    const EdmdCounters& c = st.counters;
    k.i64["counters"] = {c.collisions, c.crossings,      c.wall_hits,
                         c.stale,      c.tc_activations, c.sorts};
    k.put("energy_lost", c.energy_lost);
    k.put("warmup_time", warmup_time_), k.put("cpu_s", cpu_s_), k.put("wall_s", wall_s_);
    k.put_int("phase", phase_), k.put_int("blocks_done", blocks_done_);
    k.put_int("tests", tests_), k.put_int("have_prev", have_prev_ ? 1 : 0);
    k.put_rng("rng", rng_.state());
    k.put_tally("tally_lo", sys_->tally_lo()), k.put_tally("tally_hi", sys_->tally_hi());
    k.put_sampler("sampler", *sampler_);
    k.put_profiles(out_);
    k.put_test_block("prev", prev_);
    write_checkpoint(path, k);
  }

  void load(const std::string& path) {
    const Checkpoint k = read_checkpoint(path);
    if (k.kind != kCheckpointKind)
      throw std::runtime_error(path + ": checkpoint kind '" + k.kind + "', expected " +
                               kCheckpointKind);
    if (k.text("fingerprint") != fingerprint())
      throw std::runtime_error(path + ": checkpoint is of another run: '" + k.text("fingerprint") +
                               "', this run: '" + fingerprint() + "'");
    EdmdState st;
    const auto& r = k.array("r");
    const auto& v = k.array("v");
    if (r.size() != 3 * static_cast<std::size_t>(N_) || v.size() != r.size())
      throw std::runtime_error(path + ": checkpoint particle count differs");
    for (std::size_t i = 0; i < r.size(); i += 3) {
      st.r.push_back({r[i], r[i + 1], r[i + 2]});
      st.v.push_back({v[i], v[i + 1], v[i + 2]});
    }
    st.t_last = k.array("t_last");
    st.count = k.int_array("count");
    st.cell = k.int_array("cell");
    const auto& grid = k.int_array("grid");
    if (grid.size() != 3) throw std::runtime_error(path + ": checkpoint has no cell grid");
    for (int a = 0; a < 3; ++a) st.grid[a] = static_cast<int>(grid[a]);
    st.now = k.get("now");
    const auto& c = k.int_array("counters");
    if (c.size() != 6) throw std::runtime_error(path + ": bad counters");
    st.counters = {c[0], c[1], c[2], c[3], c[4], c[5], k.get("energy_lost")};
    rng_.set_state(k.get_rng("rng"));
    sys_ = std::make_unique<EdmdSystem>(cfg_, st, &rng_);
    sys_->tally_lo() = k.get_tally("tally_lo");
    sys_->tally_hi() = k.get_tally("tally_hi");
    k.get_sampler("sampler", *sampler_);
    warmup_time_ = k.get("warmup_time"), cpu_s_ = k.get("cpu_s"), wall_s_ = k.get("wall_s");
    phase_ = static_cast<int>(k.get_int("phase"));
    blocks_done_ = static_cast<int>(k.get_int("blocks_done"));
    tests_ = static_cast<int>(k.get_int("tests"));
    have_prev_ = k.get_int("have_prev") != 0;
    k.get_profiles(out_);
    prev_ = k.get_test_block("prev");
    steady_text_ = k.text("steady_state");
    last_verdict_ = k.text("last_verdict");
  }

  const cases::Case& c_;
  const RunOptions& opt_;
  std::int64_t N_;
  int L_;
  Geometry g_;
  EdmdConfig cfg_;
  double area_ = 0.0, dt_ = 0.1;
  int per_block_ = 1, per_sub_ = 1;
  Rng rng_;
  std::unique_ptr<EdmdSystem> sys_;
  std::unique_ptr<LayerSampler> sampler_;
  Progress* prog_ = nullptr;
  LayerProfiles out_;
  int phase_ = kWarmup, blocks_done_ = 0, tests_ = 0;
  bool have_prev_ = false;
  TestBlock prev_;
  double warmup_time_ = 0.0, cpu_s_ = 0.0, wall_s_ = 0.0, cpu_counted_ = 0.0, wall_counted_ = 0.0;
  std::string steady_text_, last_verdict_ = "(none yet)";
};

}  // namespace

LayerProfiles EdmdSimulator::run(const cases::Case& c, const RunOptions& opt) {
  return Runner(c, opt, cell_occupancy).run();
}

std::unique_ptr<Simulator> make_edmd() {
  return std::make_unique<EdmdSimulator>();
}

}  // namespace granval::sim
