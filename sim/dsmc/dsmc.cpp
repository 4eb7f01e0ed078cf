// DSMC of SPEC §1 (algorithm and estimators: sim/dsmc/README.md). One step of length dt:
//   1. move: y += v_y dt; a particle crossing a wall is re-emitted by the thermal-wall kernel
//      at the crossing time and continues with the new velocity for the rest of the step
//      (looping if it reaches a wall again); periodic wrap when walls = false (Lees–Edwards:
//      v_x jumps by U+ − U− at the seam);
//   2. the particles are stored in cell order, each cell a range of slots with room to spare:
//      only those that left their cell during the move are taken out and appended to their new
//      cell (a full counting sort only at re-binning, or when a cell runs out of room);
//   3. collisions in every cell by Bird's no-time-counter scheme with the rate ∝ |g| of hard
//      spheres/disks and σ̂ drawn as SPEC §1 says; post-collision velocities by the direct
//      rule with restitution α.
// Cells: equal-particle-count slabs from the measured density, re-binned at every boundary of
// the run (run_driver.hpp), so each cell is λ_local/cells_per_mfp wide (λ ∝ 1/n, and
// ∫ dy/λ = h in λ̄ units). The run protocol is the shared driver's; this file is the physics.
#include "granval/sim/dsmc.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "granval/sim/checkpoint.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/rng.hpp"
#include "granval/sim/run_driver.hpp"
#include "granval/sim/sampler.hpp"
#include "granval/sim/thermal_wall.hpp"

namespace granval::sim {
namespace detail {
namespace {

constexpr int kMinPerCell = 8;        // fewer simulated particles per cell: cells widened
constexpr int kHistPerCell = 64;      // fine density histogram bins per cell (re-binning)
constexpr int kLutPerCell = 8;        // cell lookup table: bins per cell, at least
constexpr int kLutMaxBins = 1 << 22;  // … and bins in all, at most
// Room in each cell beyond its particles when the cells are packed: the counts drift between
// re-binnings (a random walk of ≈ sqrt(arrivals) per step, and the evolving profile of a
// warm-up); a cell that runs out of room triggers a re-pack (DsmcDiagnostics::repacks). System A
// at N = 10⁴ (222 per cell, blocks of 25): 919 re-packs in 12272 steps with 25% and at least 16,
// 2 with 50% and at least 32.
constexpr double kSlack = 0.5;
constexpr std::int64_t kSlackMin = 32;
// Up to this many particles in a cell, the two partners of a candidate pair come from one
// random draw (Rng::two_below): the probability of each index is 1/n_c within a relative
// n_c/2³² ≤ 2.4×10⁻⁴, ≤ 5×10⁻⁶ at the 2×10⁴ of a cell at N = 10⁶; larger cells draw each
// partner from 64 bits (Rng::below). One draw fewer per candidate (≈ 3.8 candidates per
// collision at the usual g_max; each draw waits on the last): +10% in system A.
constexpr std::int64_t kPairFromOneDraw = 1 << 20;

// y[i] += vy[i] tau for i in [s, e) where the result stays in [lo, hi); the others keep their
// y and are listed in out (ascending); returns their count. Branch-free: ~6% of the particles
// leave their cell per step at the usual dt, too many for a predicted branch (the compiler
// turns the scalar select back into branches, hence SSE2, which every x86-64 has).
std::int64_t drift(double* __restrict y, const float* __restrict vy, std::int64_t s, std::int64_t e,
                   double tau, double lo, double hi, std::int64_t* __restrict out) {
  std::int64_t n = 0, i = s;
#if defined(__SSE2__)
  const __m128d t = _mm_set1_pd(tau), l = _mm_set1_pd(lo), u = _mm_set1_pd(hi);
  for (; i + 2 <= e; i += 2) {
    const __m128d y0 = _mm_loadu_pd(y + i);
    const __m128d v = _mm_cvtps_pd(_mm_castsi128_ps(
        _mm_loadl_epi64(reinterpret_cast<const __m128i*>(vy + i))));  // two floats → two doubles
    const __m128d y1 = _mm_add_pd(y0, _mm_mul_pd(v, t));
    const __m128d m = _mm_or_pd(_mm_cmplt_pd(y1, l), _mm_cmpge_pd(y1, u));
    _mm_storeu_pd(y + i, _mm_or_pd(_mm_and_pd(m, y0), _mm_andnot_pd(m, y1)));
    const int bits = _mm_movemask_pd(m);
    out[n] = i;
    n += bits & 1;
    out[n] = i + 1;
    n += bits >> 1;
  }
#endif
  for (; i < e; ++i) {
    const double yy = y[i] + static_cast<double>(vy[i]) * tau;
    if (yy < lo || yy >= hi)
      out[n++] = i;
    else
      y[i] = yy;
  }
  return n;
}

// A particle that changed cell in a pass, on its way to cell `to`.
struct Moved {
  double y;
  float vx, vy, vz;
  int to;
};

// What one pass did in one cell, merged after the pass in cell order (Engine::each_cell).
struct CellWork {
  Rng rng;
  WallTally lo, hi;
  double diss = 0;
  std::int64_t collisions = 0;
  std::vector<Moved> moved;
  // While sampling: the cell's share of the snapshot or of the collisions' sampling, and of
  // the diagnostics' dissipation and ⟨v⁴⟩ per layer.
  std::unique_ptr<LayerSampler> part;
  std::vector<double> diss_layer, v4_layer;
};

// The threads of one run's passes: run(n, f) calls f(k, thread) for k = 0 … n − 1, split into
// one contiguous range of k per thread, the calling thread taking the first; it returns when
// all are done. Workers sleep between passes. With one thread it is a plain loop.
class CellTeam {
 public:
  explicit CellTeam(int threads) : cpu_(static_cast<std::size_t>(std::max(threads, 1)), 0.0) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
  }
  ~CellTeam() {
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  CellTeam(const CellTeam&) = delete;
  CellTeam& operator=(const CellTeam&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  template <class F>
  void run(int n, F&& f) {
    const int T = threads();
    if (T == 1) {
      for (int k = 0; k < n; ++k) f(k, 0);
      return;
    }
    auto job = [&](int t) {
      for (int k = n * t / T, e = n * (t + 1) / T; k < e; ++k) f(k, t);
    };
    ctx_ = &job;  // lives until every worker is done with it (below)
    fn_ = [](void* c, int t) { (*static_cast<decltype(job)*>(c))(t); };
    {
      std::lock_guard<std::mutex> l(m_);
      ++generation_;
      pending_ = T - 1;
    }
    wake_.notify_all();
    job(0);
    std::unique_lock<std::mutex> l(m_);
    done_.wait(l, [this] { return pending_ == 0; });
  }

  // CPU time the workers (not the calling thread) have used so far.
  double worker_cpu_s() const {
    std::lock_guard<std::mutex> l(m_);
    double s = 0;
    for (std::size_t t = 1; t < cpu_.size(); ++t) s += cpu_[t];
    return s;
  }

 private:
  void work(int t) {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> l(m_);
        wake_.wait(l, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      fn_(ctx_, t);
      std::lock_guard<std::mutex> l(m_);
      cpu_[t] = thread_cpu_seconds();
      if (--pending_ == 0) done_.notify_one();
    }
  }

  mutable std::mutex m_;
  std::condition_variable wake_, done_;
  void (*fn_)(void*, int) = nullptr;  // the current pass: fn_(ctx_, thread)
  void* ctx_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::vector<double> cpu_;
  std::vector<std::thread> workers_;
};

}  // namespace

// The DSMC method of the run driver; also the engine behind DsmcStepper.
class Engine final : public RunMethod {
 public:
  // c: the case with RunOptions::N applied (with_particles).
  Engine(const cases::Case& c, std::uint64_t seed, int threads)
      : c_(c),
        seed_(seed),
        g_(make_geometry(c.physics, 1.0)),
        d_(c.physics.d),
        N_(c.dsmc.N),
        layers_(c.sampling.layers),
        setup_(method_setup("dsmc", c, g_.sigma, N_)),
        team_(threads),
        scratch_(static_cast<std::size_t>(team_.threads())) {
    // σ = 1, λ̄ = 1 fix n̄ (geometry.hpp); the simulated column has cross-section A such that
    // N particles represent n̄ h per unit area: A = N/(n̄ h) (each particle is one molecule).
    A_ = static_cast<double>(N_) / (g_.n_mean * g_.h);
    // Total cross-section: π σ² (spheres), 2σ (disks) (SPEC §2).
    sigma_t_ = d_ == 3 ? std::numbers::pi : 2.0;
    wlo_ = g_.wall_lo();
    whi_ = g_.wall_hi();
    M_ = static_cast<int>(std::ceil(c.dsmc.cells_per_mfp * g_.h - 1e-9));
    if (N_ / M_ < kMinPerCell) {
      const int M = static_cast<int>(std::max<std::int64_t>(1, N_ / kMinPerCell));
      std::fprintf(stderr,
                   "dsmc: warning: N = %lld gives < %d particles in each of %d cells; using %d "
                   "cells (wider than lambda/%g)\n",
                   static_cast<long long>(N_), kMinPerCell, M_, M, c.dsmc.cells_per_mfp);
      M_ = M;
    }
    work_.resize(static_cast<std::size_t>(M_));
    const std::size_t LB = static_cast<std::size_t>(c.sampling.blocks) * layers_;
    diag_.dissipation.assign(LB, 0.0);
    diag_.V4.assign(LB, 0.0);
    diag_.t_start.assign(c.sampling.blocks, 0.0);
    diag_.t_end.assign(c.sampling.blocks, 0.0);
    diss_layer_.assign(layers_, 0.0);
    v4_layer_.assign(layers_, 0.0);
  }

  const MethodSetup& setup() const { return setup_; }

  // ---- RunMethod ----
  void start_fresh() override {
    init_particles();
    t_ = 0;
    rebin_pending_ = true;
  }

  // Whole steps of equal length dt ≤ dt_max (the re-binned step) that end exactly at
  // t + duration: n = ceil(duration/dt_max − 10⁻⁹), dt = duration/n. (Steps of dt_max until
  // t ≥ t + duration would make a block up to one step longer than its nominal duration; in
  // homogeneous cooling at dt_per_tcoll = 0.2 that skewed Haff's-law fits by +2%, see
  // sim/dsmc/README.md.) With a sampler, m = max(1, ⌊n/s⌋) snapshots s = sample_every steps
  // apart, centred: the snapshot in step j (0-based) shows the velocities after j steps, and
  // the mean of those j is n/2, the middle of the segment.
  SegmentResult advance(double duration, Segment kind, LayerSampler* sampler,
                        const Tick& tick) override {
    if (rebin_pending_) {
      rebin();
      rebin_pending_ = false;
    }
    const auto n =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(duration / dt_max_ - 1e-9)));
    dt_ = duration / static_cast<double>(n);
    smp_ = sampler;
    diag_on_ = sampler != nullptr && kind == Segment::sample;
    if (smp_ && !work_.front().part) {
      for (CellWork& w : work_) {
        w.part = std::make_unique<LayerSampler>(d_, g_.h, layers_, g_.n_mean, N_);
        w.diss_layer.assign(layers_, 0.0), w.v4_layer.assign(layers_, 0.0);
      }
    }
    tally_lo_ = {}, tally_hi_ = {};
    diss_total_ = 0;
    const std::int64_t s = sample_every_;
    const std::int64_t m = sampler ? std::max<std::int64_t>(1, n / s) : 0;
    std::int64_t next = (n - s * (m - 1)) / 2, taken = 0;
    const double t0 = t_;
    for (std::int64_t j = 0; j < n; ++j) {
      const bool snap = taken < m && j == next;
      if (snap) next += s, ++taken;
      step(snap, j > 0);
      t_ = t0 + static_cast<double>(j + 1) * dt_;
      tick();
    }
    finish_step();
    t_ = t0 + duration;
    smp_ = nullptr;
    diag_on_ = false;
    return {duration, tally_lo_, tally_hi_, diss_total_};
  }

  double time() const override { return t_; }
  double collisions_per_particle() const override {
    return 2.0 * static_cast<double>(collisions_) / static_cast<double>(N_);
  }
  void boundary() override { rebin_pending_ = true; }
  void end_block(int b, const LayerProfiles& out) override {
    // A run to a tolerance samples past sampling.blocks (RunOptions::check): the diagnostics grow.
    const auto need = static_cast<std::size_t>(b) + 1;
    if (diag_.t_start.size() < need) {
      diag_.t_start.resize(need, 0.0), diag_.t_end.resize(need, 0.0);
      diag_.dissipation.resize(need * layers_, 0.0), diag_.V4.resize(need * layers_, 0.0);
    }
    close_diagnostics(b, out);
    diag_.t_start[b] = out.t_start[b];
    diag_.t_end[b] = out.t_end[b];
    std::fill(diss_layer_.begin(), diss_layer_.end(), 0.0);
    std::fill(v4_layer_.begin(), v4_layer_.end(), 0.0);
    snapshots_in_block_ = 0;
  }

  // At a boundary the cells are re-binned from the positions, and the per-block accumulators
  // and tallies are empty: the particles, the clock, the counters (the step number moves/N
  // seeds the random streams) and the diagnostics of the blocks so far are the whole state.
  void save(Checkpoint& k) override {
    k.f64["y"] = live(y_), k.f64["vx"] = live(vx_), k.f64["vy"] = live(vy_),
    k.f64["vz"] = live(vz_);  // the velocities' floats exactly
    k.put("t", t_);
    k.put_int("collisions", collisions_), k.put_int("moves", moves_);
    k.f64["diag_dissipation"] = diag_.dissipation, k.f64["diag_V4"] = diag_.V4;
    k.f64["diag_t_start"] = diag_.t_start, k.f64["diag_t_end"] = diag_.t_end;
  }

  void load(const Checkpoint& k) override {
    resize_particles();
    y_ = k.array("y");
    const std::vector<double> vx = k.array("vx"), vy = k.array("vy"), vz = k.array("vz");
    if (static_cast<std::int64_t>(y_.size()) != N_ || vx.size() != y_.size() ||
        vy.size() != y_.size() || vz.size() != y_.size())
      throw CheckpointMismatch("dsmc: checkpoint particle count differs");
    require_in(y_, g_.y_lo, g_.y_hi, "y");
    const double vmax = std::numeric_limits<float>::max();
    require_in(vx, -vmax, vmax, "vx"), require_in(vy, -vmax, vmax, "vy");
    require_in(vz, -vmax, vmax, "vz");
    vx_.assign(vx.begin(), vx.end()), vy_.assign(vy.begin(), vy.end());
    vz_.assign(vz.begin(), vz.end());
    t_ = k.get("t");
    collisions_ = k.get_int("collisions"), moves_ = k.get_int("moves");
    require_in(std::vector<double>{t_}, 0.0, std::numeric_limits<double>::max(), "t");
    require_in(std::vector<std::int64_t>{collisions_, moves_}, std::int64_t{0},
               std::numeric_limits<std::int64_t>::max(), "collisions, moves");
    diag_.dissipation = k.array("diag_dissipation"), diag_.V4 = k.array("diag_V4");
    diag_.t_start = k.array("diag_t_start"), diag_.t_end = k.array("diag_t_end");
    require_finite(diag_.dissipation, "diag_dissipation"), require_finite(diag_.V4, "diag_V4");
    require_finite(diag_.t_start, "diag_t_start"), require_finite(diag_.t_end, "diag_t_end");
    rebin_pending_ = true;
  }

  std::string fingerprint() const override {
    return "cells_per_mfp=" + format_g(c_.dsmc.cells_per_mfp) +
           " dt_per_tcoll=" + format_g(c_.dsmc.dt_per_tcoll);
  }

  double helper_cpu_s() const override { return team_.worker_cpu_s(); }

  void fill_meta(RunMeta& m) const override {
    m.cost.collisions = collisions_;
    m.cost.particle_moves = moves_;
    m.cost.bytes_per_particle = bytes_per_particle();
  }

  const DsmcDiagnostics& diagnostics() {
    diag_.cells = M_;
    diag_.dt = dt_;
    diag_.min_particles_per_cell = static_cast<double>(N_) / M_;
    diag_.repacks = repacks_;
    diag_.steps = moves_ / N_;
    return diag_;
  }

  // Benchmark hooks (DsmcStepper): re-bin, then `time` of a warm-up segment or, with sample,
  // of a sampling block into a scratch sampler (diagnostics discarded).
  void bench_advance(double time, bool sample) {
    rebin_pending_ = true;
    const Tick none = [] {};
    if (!sample) {
      advance(time, Segment::warmup, nullptr, none);
      return;
    }
    LayerSampler scratch(d_, g_.h, layers_, g_.n_mean, N_);
    advance(time, Segment::sample, &scratch, none);
    std::fill(diss_layer_.begin(), diss_layer_.end(), 0.0);
    std::fill(v4_layer_.begin(), v4_layer_.end(), 0.0);
    snapshots_in_block_ = 0;
  }
  std::int64_t moves() const { return moves_; }
  std::int64_t collisions() const { return collisions_; }
  int cells() const { return M_; }
  // Storage per particle: y, v_x, v_y, v_z in slots with the cells' spare room, and the
  // scratch lists.
  double bytes_per_particle() const {
    double bytes = static_cast<double>((sizeof(double) + 3 * sizeof(float)) * y_.capacity()) +
                   sizeof(std::int64_t) * static_cast<double>(arrivals_.capacity());
    for (const CellWork& w : work_)
      bytes += sizeof(Moved) * static_cast<double>(w.moved.capacity());
    for (const auto& v : scratch_)
      bytes += sizeof(std::int64_t) * static_cast<double>(v.capacity());
    return bytes / static_cast<double>(N_);
  }
  double dt() const { return dt_; }

 private:
  // Fresh start: uniform density; Maxwellian velocities about the linear interpolation of the
  // wall temperatures and velocities (homogeneous: T = 1, u = 0 exactly).
  void init_particles() {
    Rng rng(seed_);  // the steps draw from per-cell streams (each_cell)
    resize_particles();
    const InitialState& start = *setup_.start;
    Vec3 mom{};
    for (std::int64_t i = 0; i < N_; ++i) {
      const double yy = start.draw_y(rng);
      const double u = start.u(yy);
      const double s = std::sqrt(start.T(yy));
      y_[i] = yy;
      vx_[i] = u + s * rng.normal();
      vy_[i] = s * rng.normal();
      vz_[i] = d_ == 3 ? s * rng.normal() : 0.0;
      mom += Vec3{vx_[i], vy_[i], vz_[i]};
    }
    if (!g_.walls) {  // zero total momentum (conserved without walls), then T = 1 exactly
      mom *= 1.0 / static_cast<double>(N_);
      double e = 0;
      for (std::int64_t i = 0; i < N_; ++i) {
        vx_[i] -= mom.x, vy_[i] -= mom.y, vz_[i] -= mom.z;
        e += vx_[i] * vx_[i] + vy_[i] * vy_[i] + vz_[i] * vz_[i];
      }
      const double scale = 1.0 / std::sqrt(e / (d_ * static_cast<double>(N_)));
      for (std::int64_t i = 0; i < N_; ++i) vx_[i] *= scale, vy_[i] *= scale, vz_[i] *= scale;
    }
  }

  void resize_particles() {
    each_array([&](auto& v) { v.assign(static_cast<std::size_t>(N_), 0); });
    packed_ = false;
  }

  // The particles in slot order, without the free slots of each cell (checkpoints, re-binning).
  template <class T>
  std::vector<double> live(const std::vector<T>& a) const {
    if (!packed_) return {a.begin(), a.end()};
    std::vector<double> out;
    out.reserve(static_cast<std::size_t>(N_));
    for (int k = 0; k < M_; ++k)
      out.insert(out.end(), a.begin() + base_[k], a.begin() + base_[k] + n_[k]);
    return out;
  }

  // Packed → contiguous slots 0 … N−1, in the same order (the re-binning's input): each
  // cell's particles shift down over the free slots below them, in place (a copy through
  // live() costs fresh pages at every re-binning: bench_dsmc ran 19% slower with it).
  void unpack() {
    if (!packed_) return;
    std::int64_t to = 0;
    for (int k = 0; k < M_; ++k) {
      if (to != base_[k])  // std::copy to a lower, overlapping range is defined
        each_array([&](auto& v) {
          std::copy(v.begin() + base_[k], v.begin() + base_[k] + n_[k], v.begin() + to);
        });
      to += n_[k];
    }
    each_array([&](auto& v) { v.resize(static_cast<std::size_t>(to)); });
    packed_ = false;
  }

  // Contiguous → packed: a counting sort by cell, each cell's range of slots with kSlack room
  // to spare. The order within a cell is the input order.
  void pack() {
    const auto n = static_cast<std::int64_t>(y_.size());
    std::vector<std::int32_t> cell(static_cast<std::size_t>(n));
    std::vector<std::int64_t> cnt(M_, 0);
    for (std::int64_t i = 0; i < n; ++i) ++cnt[cell[i] = cell_of(y_[i])];
    base_.assign(M_ + 1, 0);
    for (int k = 0; k < M_; ++k)
      base_[k + 1] =
          base_[k] + cnt[k] + std::max(kSlackMin, static_cast<std::int64_t>(kSlack * cnt[k]));
    n_.assign(M_, 0);
    arrivals_.assign(M_, 0);
    // Into fresh arrays (free slots zero): keeping them between packs would save ≈ 5% of
    // bench_dsmc's time, which re-bins every 2 time units, for twice the memory.
    const auto cap = static_cast<std::size_t>(base_[M_]);
    std::vector<double> y(cap, 0.0);
    std::vector<float> vx(cap, 0.0f), vy(cap, 0.0f), vz(cap, 0.0f);
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t p = base_[cell[i]] + n_[cell[i]]++;
      y[p] = y_[i], vx[p] = vx_[i], vy[p] = vy_[i], vz[p] = vz_[i];
    }
    y_.swap(y), vx_.swap(vx), vy_.swap(vy), vz_.swap(vz);
    packed_ = true;
  }

  // Cell of height y: a lookup table whose bins are at most half the narrowest cell wide, so a
  // bin holds at most one cell edge and one comparison finishes the search.
  int cell_of(double y) const {
    const int b = std::clamp(static_cast<int>((y - g_.y_lo) * lut_scale_), 0, lut_bins_ - 1);
    return lut_[b] + (y >= lut_next_[b] ? 1 : 0);
  }

  // New collision cells from the current particle positions (equal counts per cell), and the
  // longest time step from the shortest local mean collision time λ_c / c̄_c of the cells.
  void rebin() {
    unpack();
    edges_.assign(M_ + 1, 0.0);
    edges_[0] = g_.y_lo;
    edges_[M_] = g_.y_hi;
    if (g_.walls) {
      const int G = kHistPerCell * M_;
      std::vector<std::int64_t> hist(G, 0);
      const double s = G / g_.h;
      for (std::int64_t i = 0; i < N_; ++i)
        ++hist[std::clamp(static_cast<int>((y_[i] - g_.y_lo) * s), 0, G - 1)];
      // Edge k at the position where the cumulative count reaches k N / M (linear in a bin).
      std::int64_t cum = 0;
      int k = 1;
      for (int b = 0; b < G && k < M_; ++b) {
        while (k < M_ && cum + hist[b] >= static_cast<double>(N_) * k / M_) {
          const double need = static_cast<double>(N_) * k / M_ - cum;
          const double frac = hist[b] > 0 ? need / hist[b] : 0.0;
          edges_[k] = g_.y_lo + (b + frac) / s;
          ++k;
        }
        cum += hist[b];
      }
      for (; k < M_; ++k) edges_[k] = g_.y_hi;
      for (int j = 1; j <= M_; ++j)  // strictly increasing
        edges_[j] = std::max(edges_[j], edges_[j - 1] + 1e-9 * g_.h / M_);
      edges_[M_] = std::max(edges_[M_], g_.y_hi);
    } else {
      for (int j = 1; j < M_; ++j) edges_[j] = g_.y_lo + g_.h * j / M_;
    }
    width_.resize(M_);
    for (int j = 0; j < M_; ++j) width_[j] = edges_[j + 1] - edges_[j];
    double wmin = g_.h;
    for (int j = 0; j < M_; ++j) wmin = std::min(wmin, width_[j]);
    lut_bins_ = static_cast<int>(std::min(std::ceil(2.0 * g_.h / wmin), double(kLutMaxBins)));
    lut_bins_ = std::max(lut_bins_, kLutPerCell * M_);
    if (2.0 * g_.h / wmin > kLutMaxBins)
      throw std::runtime_error("dsmc: case " + c_.name + ": a collision cell narrower than " +
                               format_g(2.0 * g_.h / kLutMaxBins) + " (density spike?)");
    lut_.assign(lut_bins_, 0);
    lut_next_.assign(lut_bins_, 0.0);
    lut_scale_ = lut_bins_ / g_.h;
    for (int b = 0, k = 0; b < lut_bins_; ++b) {
      const double ylo = g_.y_lo + b / lut_scale_;
      while (k < M_ - 1 && edges_[k + 1] <= ylo) ++k;
      lut_[b] = k;
      lut_next_[b] = k < M_ - 1 ? edges_[k + 1] : std::numeric_limits<double>::infinity();
    }
    // Per-cell n and T → ν = c̄/λ (λ = n̄/n in λ̄ units; c̄ = sqrt(8T/π) for d = 3,
    // sqrt(πT/2) for d = 2), and the initial majorant of |g|.
    std::vector<double> cnt(M_, 0), sx(M_, 0), sy(M_, 0), sz(M_, 0), s2(M_, 0);
    for (std::int64_t i = 0; i < N_; ++i) {
      const int k = cell_of(y_[i]);
      cnt[k] += 1;
      sx[k] += vx_[i], sy[k] += vy_[i], sz[k] += vz_[i];
      s2[k] += vx_[i] * vx_[i] + vy_[i] * vy_[i] + vz_[i] * vz_[i];
    }
    gmax_.assign(M_, 0.0);
    double nu_max = 0;
    for (int k = 0; k < M_; ++k) {
      double T = 1.0;
      if (cnt[k] >= 2)
        T = std::max(1e-12, (s2[k] - (sx[k] * sx[k] + sy[k] * sy[k] + sz[k] * sz[k]) / cnt[k]) /
                                (d_ * cnt[k]));
      const double n = std::max(cnt[k], 1.0) / (A_ * width_[k]);
      const double lambda = g_.n_mean / n;
      nu_max = std::max(nu_max, mean_speed(d_, T) / lambda);
      gmax_[k] = 4.0 * std::sqrt(2.0 * T);  // ratchets up when exceeded (Bird)
    }
    dt_max_ = c_.dsmc.dt_per_tcoll / nu_max;
    sample_every_ =
        c_.sampling.sample_interval > 0
            ? std::max<std::int64_t>(1, std::llround(c_.sampling.sample_interval / dt_max_))
            : std::max<std::int64_t>(1, std::llround(0.5 / c_.dsmc.dt_per_tcoll));
    pack();
  }

  // Re-emission of a particle that left [y_lo, y_hi] during the step: the wall kernel acts at
  // the crossing time and the particle flies on for the rest of the step (SPEC §1).
  double wall_flight(std::int64_t i, double tau, CellWork& w) {
    double yy = y_[i], rem = tau;
    Vec3 v{vx_[i], vy_[i], vz_[i]};
    for (;;) {
      const double yn = yy + v.y * rem;
      if (yn < g_.y_lo) {
        rem = std::max(0.0, rem - (g_.y_lo - yy) / v.y);
        v = wlo_.reflect(v, w.rng, w.lo);
        yy = g_.y_lo;
      } else if (yn > g_.y_hi) {
        rem = std::max(0.0, rem - (g_.y_hi - yy) / v.y);
        v = whi_.reflect(v, w.rng, w.hi);
        yy = g_.y_hi;
      } else {
        yy = yn;
        break;
      }
    }
    vx_[i] = v.x, vy_[i] = v.y, vz_[i] = v.z;
    return yy;
  }

  // Free flight for tau of the particles of cell k (walls or periodic wrap). The common case,
  // a particle that stays within its cell, is one multiply-add and two compares; the others
  // (listed in scratch) take the wall kernel or the wrap, and with kRelocate those now in
  // another cell are moved to w.moved and their slots refilled from the end of the cell.
  // Raw pointers and local copies in the hot loop: stores through double pointers could
  // otherwise alias members and force reloads every iteration.
  template <bool kRelocate>
  void move_cell(int k, double tau, CellWork& w, std::vector<std::int64_t>& scratch) {
    const std::int64_t s = base_[k], e = s + n_[k];
    const double lo = edges_[k], hi = edges_[k + 1];
    scratch.resize(static_cast<std::size_t>(std::max<std::int64_t>(n_[k], 1)));
    std::int64_t* out = scratch.data();
    const std::int64_t nout = drift(y_.data(), vy_.data(), s, e, tau, lo, hi, out);
    if (nout == 0) return;
    const double ylo = g_.y_lo, yhi = g_.y_hi, h = g_.h;
    // Lees–Edwards (walls = false, ΔU ≠ 0): the periodic images above move at U+ − U− relative
    // to the box, so a particle crossing the top re-enters at the bottom that much slower.
    const double shear_jump = g_.U_hi - g_.U_lo;
    std::int64_t left = 0;  // of out[0 … left), those that changed cell (ascending slots)
    for (std::int64_t o = 0; o < nout; ++o) {
      const std::int64_t i = out[o];
      double yy = y_[i] + vy_[i] * tau;
      if (yy < ylo || yy > yhi) {
        if (g_.walls) {
          yy = wall_flight(i, tau, w);
        } else {
          const double wraps = std::floor((yy - ylo) / h);
          yy -= h * wraps;
          vx_[i] -= wraps * shear_jump;
          if (yy >= yhi) yy = ylo;  // round-off at the seam
        }
      }
      y_[i] = yy;
      if constexpr (kRelocate) {
        const int to = cell_of(yy);
        if (to != k) {
          w.moved.push_back({y_[i], vx_[i], vy_[i], vz_[i], to});
          out[left++] = i;
        }
      }
    }
    // Remove from the highest slot down, each filled from the cell's last particle (already
    // moved this step, or itself leaving and then removed first).
    std::int64_t last = e - 1;
    for (std::int64_t o = left - 1; o >= 0; --o, --last) {
      const std::int64_t i = out[o];
      y_[i] = y_[last], vx_[i] = vx_[last], vy_[i] = vy_[last], vz_[i] = vz_[last];
    }
    n_[k] -= left;
  }

  // Appends the particles that changed cell to their new cells, in the order they left; if a
  // cell has no room for its arrivals, re-packs everything (same cells) with fresh room.
  void settle_moved() {
    bool fits = true;
    for (int k = 0; k < M_; ++k) arrivals_[k] = 0;
    for (const CellWork& w : work_)
      for (const Moved& m : w.moved) ++arrivals_[m.to];
    for (int k = 0; k < M_ && fits; ++k) fits = n_[k] + arrivals_[k] <= base_[k + 1] - base_[k];
    if (fits) {
      for (const CellWork& w : work_)
        for (const Moved& m : w.moved) {
          const std::int64_t p = base_[m.to] + n_[m.to]++;
          y_[p] = m.y, vx_[p] = m.vx, vy_[p] = m.vy, vz_[p] = m.vz;
        }
    } else {
      unpack();
      for (const CellWork& w : work_)
        for (const Moved& m : w.moved)
          y_.push_back(m.y), vx_.push_back(m.vx), vy_.push_back(m.vy), vz_.push_back(m.vz);
      pack();
      ++repacks_;
    }
    for (CellWork& w : work_) w.moved.clear();
  }

  // One step: the free flight (with a snapshot at mid-flight when sampling), then the
  // collisions. The collisions of a step are done cell by cell in the next step's pass, each
  // cell just before its particles fly (its data is then in cache once for both), and those of
  // the segment's last step by finish_step(): the same sequence as move, collide, move, …,
  // because a cell's collisions involve only its own particles, and those that changed cell
  // join their new cell only after every cell has flown. A snapshot step flies each cell dt/2,
  // samples it and flies it on dt/2 in the same pass (the second half from its own stream): a
  // cell's sample depends on its own particles only, so this is the snapshot of all particles
  // at mid-flight, the same trajectories as separate passes for each half and the snapshot (as
  // fast at 2×10⁵, where the particles fit the L3 cache), with two thread hand-offs fewer.
  void step(bool snap, bool collide_first) {
    const std::uint64_t step = current_step();
    each_cell(Pass::fly, [&](int k, CellWork& w, std::vector<std::int64_t>& scratch) {
      if (collide_first) collide_cell(k, w);
      if (!snap) {
        move_cell<true>(k, dt_, w, scratch);
        return;
      }
      move_cell<false>(k, 0.5 * dt_, w, scratch);
      sample_cell(k, w);
      w.rng.reseed(stream_seed(seed_, step, static_cast<std::uint64_t>(k), Pass::fly_on));
      move_cell<true>(k, 0.5 * dt_, w, scratch);
    });
    if (snap) {
      smp_->end_snapshot();
      if (diag_on_) ++snapshots_in_block_;
    }
    settle_moved();
    moves_ += N_;
  }
  void finish_step() {
    each_cell(Pass::collide,
              [&](int k, CellWork& w, std::vector<std::int64_t>&) { collide_cell(k, w); });
  }

  // The passes of a step and their random streams: each cell draws from its own stream, seeded
  // by (run seed, step, cell, pass; fly_on: the second half of a snapshot step's flight), so a
  // pass gives the same result on any number of threads and in any order of the cells. What a
  // pass adds up (wall tallies, dissipation, collision counts, the collisions' sampling) is
  // kept per cell and merged in cell order afterwards.
  enum class Pass : std::uint64_t { fly = 1, fly_on = 2, collide = 3 };
  std::uint64_t current_step() const { return static_cast<std::uint64_t>(moves_ / N_); }
  template <class F>
  void each_cell(Pass pass, F&& f) {
    const std::uint64_t step = current_step();
    team_.run(M_, [&](int k, int thread) {
      CellWork& w = work_[k];
      w.rng.reseed(stream_seed(seed_, step, static_cast<std::uint64_t>(k), pass));
      f(k, w, scratch_[thread]);
    });
    for (CellWork& w : work_) {
      tally_lo_ += w.lo, tally_hi_ += w.hi;
      diss_total_ += w.diss;
      collisions_ += w.collisions;
      w.lo = {}, w.hi = {}, w.diss = 0, w.collisions = 0;
      if (smp_) merge_part(w);
    }
  }

  static std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t step, std::uint64_t cell,
                                   Pass pass) {
    // splitmix64's finaliser over the packed key; reseed() expands it through splitmix64.
    auto mix = [](std::uint64_t z) {
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return z ^ (z >> 31);
    };
    std::uint64_t z = mix(seed + 0x9e3779b97f4a7c15ULL);
    z = mix(z ^ step);
    z = mix(z ^ (cell << 8 | static_cast<std::uint64_t>(pass)));
    return z;
  }

  // Bird's NTC in one cell: candidates ½ n_c (n_c − 1) σ_T g_max dt / V_c (stochastically
  // rounded), each accepted with probability |g|/g_max.
  void collide_cell(int k, CellWork& w) {
    const std::int64_t s = base_[k], nc = n_[k];
    if (nc < 2) return;
    const double Vc = A_ * width_[k];
    const double expect = 0.5 * static_cast<double>(nc) * static_cast<double>(nc - 1) * sigma_t_ *
                          gmax_[k] * dt_ / Vc;
    const auto ncand = static_cast<std::int64_t>(expect + w.rng.uniform());
    const double alpha = g_.alpha;
    // Candidates in batches: the pairs of a batch are drawn first and their velocities
    // prefetched, so that the cache misses of a batch overlap instead of queuing one by one.
    constexpr int kBatch = 16;
    std::int64_t pi[kBatch], pj[kBatch];
    const bool one_draw = nc <= kPairFromOneDraw;
    for (std::int64_t c0 = 0; c0 < ncand; c0 += kBatch) {
      const int nb = static_cast<int>(std::min<std::int64_t>(kBatch, ncand - c0));
      for (int b = 0; b < nb; ++b) {
        std::int64_t ir, jr;
        if (one_draw) {
          const auto r =
              w.rng.two_below(static_cast<std::uint64_t>(nc), static_cast<std::uint64_t>(nc - 1));
          ir = static_cast<std::int64_t>(r[0]), jr = static_cast<std::int64_t>(r[1]);
        } else {
          ir = static_cast<std::int64_t>(w.rng.below(nc));
          jr = static_cast<std::int64_t>(w.rng.below(nc - 1));
        }
        if (jr >= ir) ++jr;
        pi[b] = s + ir, pj[b] = s + jr;
        for (const std::int64_t q : {pi[b], pj[b]}) {
          __builtin_prefetch(&vx_[q]), __builtin_prefetch(&vy_[q]), __builtin_prefetch(&vz_[q]);
          if (smp_) __builtin_prefetch(&y_[q]);  // for book_collision
        }
      }
      for (int b = 0; b < nb; ++b) collide_pair(k, pi[b], pj[b], alpha, w);
    }
  }

  // One NTC candidate pair of cell k: accepted with probability |g|/g_max (g_max ratchets up
  // when exceeded), then the collision. The test compares squares: a rejected pair (most of
  // them) costs no square root.
  void collide_pair(int k, std::int64_t i, std::int64_t j, double alpha, CellWork& w) {
    const double gx = double{vx_[i]} - vx_[j], gy = double{vy_[i]} - vy_[j],
                 gz = double{vz_[i]} - vz_[j];
    const double g2 = gx * gx + gy * gy + gz * gz;
    if (g2 > gmax_[k] * gmax_[k]) gmax_[k] = std::sqrt(g2);
    const double ug = w.rng.uniform() * gmax_[k];
    if (ug * ug >= g2) return;
    {
      // SPEC §1: v1' = v1 − ½(1+α)(σ̂·g)σ̂, v2' = v2 + ½(1+α)(σ̂·g)σ̂, with σ̂ of density
      // ∝ ĝ·σ̂ on the hemisphere ĝ·σ̂ > 0; (px, py, pz) = ½(1+α)(σ̂·g)σ̂, sg2 = (σ̂·g)².
      double px, py, pz, sg2;
      if (d_ == 3) {
        // n̂ = ĝ − 2(ĝ·σ̂)σ̂, the elastic scattering direction, is uniform on the sphere exactly
        // when σ̂ has the density above (cos θ = ĝ·σ̂ = sqrt(U) gives ĝ·n̂ = 1 − 2U: isotropic
        // hard-sphere scattering). So draw n̂ (Marsaglia 1972: a uniform point in the unit
        // disk) and use w = g − |g| n̂ = 2|g|(ĝ·σ̂)σ̂ = 2(σ̂·g)σ̂ and |w|² = 2(g² − |g| n̂·g)
        // = 4(σ̂·g)²: two square roots and no division per collision (drawing σ̂ about ĝ
        // took three roots and six divisions).
        double a1, a2, r2;
        do {
          a1 = 2.0 * w.rng.uniform() - 1.0;
          a2 = 2.0 * w.rng.uniform() - 1.0;
          r2 = a1 * a1 + a2 * a2;
        } while (r2 > 1.0);
        const double s = 2.0 * std::sqrt(1.0 - r2);
        const double nx = a1 * s, ny = a2 * s, nz = 1.0 - 2.0 * r2;
        const double g = std::sqrt(g2);
        const double c = 0.25 * (1.0 + alpha);
        px = c * (gx - g * nx), py = c * (gy - g * ny), pz = c * (gz - g * nz);
        sg2 = 0.5 * (g2 - g * (nx * gx + ny * gy + nz * gz));
      } else {
        // sin θ = 2U − 1 (uniform impact parameter), σ̂ = cos θ ĝ + sin θ ĝ⊥ with
        // ĝ⊥ = (−ĝ_y, ĝ_x); (σ̂·g)σ̂ = cos θ (cos θ g + sin θ g⊥) needs no |g|.
        const double sth = 2.0 * w.rng.uniform() - 1.0;
        const double cth = std::sqrt(1.0 - sth * sth);
        const double c = 0.5 * (1.0 + alpha) * cth;
        px = c * (cth * gx - sth * gy), py = c * (cth * gy + sth * gx), pz = 0.0;
        sg2 = g2 * cth * cth;
      }
      vx_[i] -= px, vy_[i] -= py, vz_[i] -= pz;
      vx_[j] += px, vy_[j] += py, vz_[j] += pz;
      ++w.collisions;
      // Energy lost: (m/4)(1 − α²)(σ̂·g)² (m = 1).
      const double loss = 0.25 * (1.0 - alpha * alpha) * sg2;
      w.diss += loss;
      if (smp_) book_collision(i, j, {px, py, pz}, loss, w);
    }
  }

  // The sampling of collision (i, j), at the partners' own heights (i and j are exchangeable
  // random picks, so the collision is counted at y_i; the loss is split between y_i and y_j):
  // booking at the pair midpoint would pile collisions up at cell centres, visible as ±10%
  // ripples when cells are wider than layers (hot side). Out of line, so that collide_pair
  // stays small enough to be inlined into collide_cell's loop: sampled steps 1% faster than
  // with this inlined (bench/RESULTS.md).
  [[gnu::noinline]] void book_collision(std::int64_t i, std::int64_t j, const Vec3& p, double loss,
                                        CellWork& w) {
    if (diag_on_) {
      w.diss_layer[smp_->layer_of(y_[i])] += 0.5 * loss;
      w.diss_layer[smp_->layer_of(y_[j])] += 0.5 * loss;
    }
    // Collisional transfer between the partners' heights (cells have a finite width): i gives
    // j the momentum p and the energy ΔE_j + loss/2, so that with the loss split as above each
    // particle's energy change is booked where it is; the sampled P_ij and q_i include this
    // transfer, as for MD. ΔE_j = ½(v_j'² − v_j²) = p·v_j' − p²/2, v_j' = v_j + p already
    // stored.
    const double dEj =
        p.x * vx_[j] + p.y * vy_[j] + p.z * vz_[j] - 0.5 * (p.x * p.x + p.y * p.y + p.z * p.z);
    w.part->add_collision_along_y(y_[i], y_[j] - y_[i], p, dEj + 0.5 * loss);
  }

  // A cell's share of the sampling into the run's sampler (after each pass, in cell order).
  void merge_part(CellWork& w) {
    smp_->merge_from(*w.part);
    if (!diag_on_) return;
    for (int l = 0; l < layers_; ++l) {
      diss_layer_[l] += w.diss_layer[l], v4_layer_[l] += w.v4_layer[l];
      w.diss_layer[l] = w.v4_layer[l] = 0.0;
    }
  }

  // Cell k's share of a snapshot of the particles in the middle of a free flight (step()
  // moves dt/2, calls this, then moves dt/2): the momentum flux through a plane during a flight
  // is the density of the flying particles, so sampling at the step boundary (after
  // collisions) biases P_xy by −(dt/2) ∂_y⟨n v_x v_y²⟩ ≈ −(dt/2) P_yy ∂_y u_x (6% at
  // dt = 0.2 τ_min in system A; measured).
  void sample_cell(int k, CellWork& w) {
    const std::int64_t s = base_[k];
    w.part->add(&y_[s], &vx_[s], &vy_[s], &vz_[s], n_[k], diag_on_ ? w.v4_layer.data() : nullptr);
  }

  // Per layer: dissipation per unit volume and time; ⟨|V|⁴⟩ from the raw ⟨v⁴⟩ and the block's
  // moments: ⟨v⁴⟩ = ⟨V⁴⟩ + 4u_iu_j⟨V_iV_j⟩ + 4u_i⟨V²V_i⟩ + 2u²⟨V²⟩ + u⁴, with
  // ⟨V_iV_j⟩ = P_ij/n, ⟨V²V_i⟩ = 2q_i/n, ⟨V²⟩ = dT (m = 1, SPEC §2).
  void close_diagnostics(int b, const LayerProfiles& out) {
    const double dur = out.t_end[b] - out.t_start[b];
    const double dy = g_.h / layers_;
    for (int k = 0; k < layers_; ++k) {
      const std::size_t at = static_cast<std::size_t>(b) * layers_ + k;
      diag_.dissipation[at] = diss_layer_[k] / (A_ * dy * dur);
      const double C = out.at(Field::n_particles, b, k) * snapshots_in_block_;
      const double n = out.at(Field::n, b, k);
      if (C <= 0 || n <= 0) continue;
      const double v4 = v4_layer_[k] / C;
      const double u[3] = {out.at(Field::ux, b, k), out.at(Field::uy, b, k),
                           out.at(Field::uz, b, k)};
      const double P[3][3] = {
          {out.at(Field::Pxx, b, k), out.at(Field::Pxy, b, k), out.at(Field::Pxz, b, k)},
          {out.at(Field::Pxy, b, k), out.at(Field::Pyy, b, k), out.at(Field::Pyz, b, k)},
          {out.at(Field::Pxz, b, k), out.at(Field::Pyz, b, k), out.at(Field::Pzz, b, k)}};
      const double q[3] = {out.at(Field::qx, b, k), out.at(Field::qy, b, k),
                           out.at(Field::qz, b, k)};
      double uPu = 0, uq = 0;
      for (int i = 0; i < 3; ++i) {
        uq += u[i] * q[i];
        for (int j = 0; j < 3; ++j) uPu += u[i] * u[j] * P[i][j];
      }
      const double u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
      diag_.V4[at] =
          v4 - 4.0 * uPu / n - 8.0 * uq / n - 2.0 * u2 * d_ * out.at(Field::T, b, k) - u2 * u2;
    }
  }

  const cases::Case& c_;
  std::uint64_t seed_;
  Geometry g_;
  int d_;
  std::int64_t N_;
  int layers_;
  MethodSetup setup_;  // the driver's facts of this run, with the initial state
  double A_ = 0, sigma_t_ = 0;
  ThermalWall wlo_, whi_;
  // Particles (structure of arrays). Packed: cell k holds slots base_[k] … base_[k] + n_[k] − 1
  // of base_[k] … base_[k + 1] − 1; otherwise (after a fresh start or a load, until the
  // re-binning) slots 0 … N − 1. Positions in double, velocities in float: every velocity is
  // computed in double and rounded once when stored (relative 2⁻²⁴ ≈ 6×10⁻⁸, unbiased), so a
  // collision conserves momentum and energy to ≈ 10⁻⁷ of the pair's instead of 10⁻¹⁶ (the
  // sums over a run then wander by ≈ 10⁻⁷ sqrt(collisions) of one particle's: far below the
  // noise of any sampled quantity), while a cell's velocities take half the cache (at N = 10⁶,
  // 22 000 particles per cell: 270 kB, within L2) and a step streams 20 bytes per particle, not
  // 32 (bench/RESULTS.md). Positions stay exact to 10⁻¹⁶: the wall and cell-edge tests, and
  // the drift of y over 10⁵ steps, need no error analysis.
  std::vector<double> y_;
  std::vector<float> vx_, vy_, vz_;
  template <class F>
  void each_array(F&& f) {
    f(y_), f(vx_), f(vy_), f(vz_);
  }
  bool packed_ = false;
  std::vector<std::int64_t> base_, n_;
  std::vector<CellWork> work_;                      // per cell: one pass's results
  CellTeam team_;                                   // the threads of the passes
  std::vector<std::vector<std::int64_t>> scratch_;  // per thread: slots that left their cell
  std::vector<std::int64_t> arrivals_;              // scratch: per cell, particles moved in
  std::int64_t repacks_ = 0;                        // re-packs for want of room (not at re-binning)
  // collision cells
  int M_ = 1;
  std::vector<double> edges_, width_, gmax_;
  std::vector<int> lut_;
  std::vector<double> lut_next_;  // upper edge of the cell lut_[b]
  int lut_bins_ = 1;
  double lut_scale_ = 1;
  bool rebin_pending_ = true;
  double dt_max_ = 0;              // step bound from the last re-binning
  double dt_ = 0;                  // step of the current segment (≤ dt_max_, divides it exactly)
  std::int64_t sample_every_ = 1;  // default: every ½ shortest collision time
  double t_ = 0;
  // the current segment
  LayerSampler* smp_ = nullptr;  // the driver's sampler while sampling, else null
  bool diag_on_ = false;         // a sampling block: diagnostics accumulate too
  WallTally tally_lo_, tally_hi_;
  double diss_total_ = 0;
  std::vector<double> diss_layer_, v4_layer_;
  std::int64_t snapshots_in_block_ = 0;
  std::int64_t collisions_ = 0, moves_ = 0;
  DsmcDiagnostics diag_;
};

}  // namespace detail

LayerProfiles DsmcSimulator::run(const cases::Case& c, const RunOptions& opt) {
  const cases::Case k = with_particles(c, opt, &cases::Case::dsmc);
  detail::Engine e(k, opt.seed, opt.threads);
  const MethodSetup& s = e.setup();
  LayerProfiles p = run_driver(k, opt, s, e);
  diag_ = e.diagnostics();
  return p;
}

DsmcStepper::DsmcStepper(const cases::Case& c, const RunOptions& opt)
    : case_(std::make_unique<cases::Case>(with_particles(c, opt, &cases::Case::dsmc))) {
  e_ = std::make_unique<detail::Engine>(*case_, opt.seed, opt.threads);
  e_->start_fresh();
}
DsmcStepper::~DsmcStepper() = default;
void DsmcStepper::advance(double time, bool sample) {
  e_->bench_advance(time, sample);
}
std::int64_t DsmcStepper::moves() const {
  return e_->moves();
}
std::int64_t DsmcStepper::collisions() const {
  return e_->collisions();
}
int DsmcStepper::cells() const {
  return e_->cells();
}
double DsmcStepper::dt() const {
  return e_->dt();
}
double DsmcStepper::bytes_per_particle() const {
  return e_->bytes_per_particle();
}

std::unique_ptr<Simulator> make_dsmc() {
  return std::make_unique<DsmcSimulator>();
}

}  // namespace granval::sim
