// DSMC of SPEC §1 (algorithm and estimators: sim/dsmc/README.md). One step of length dt:
//   1. move: y += v_y dt; a particle crossing a wall is re-emitted by the thermal-wall kernel
//      at the crossing time and continues with the new velocity for the rest of the step
//      (looping if it reaches a wall again); periodic wrap when walls = false;
//   2. counting sort of the particles by collision cell (O(N), structure of arrays);
//   3. collisions in every cell by Bird's no-time-counter scheme with the rate ∝ |g| of hard
//      spheres/disks and σ̂ drawn as SPEC §1 says; post-collision velocities by the direct
//      rule with restitution α.
// Cells: equal-particle-count slabs from the measured density, re-binned at every block, so
// each cell is λ_local/cells_per_mfp wide (λ ∝ 1/n, and ∫ dy/λ = h in λ̄ units).
#include "granval/sim/dsmc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "granval/sim/checkpoint.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/progress.hpp"
#include "granval/sim/rng.hpp"
#include "granval/sim/run_phase.hpp"
#include "granval/sim/sampler.hpp"
#include "granval/sim/steady_state.hpp"
#include "granval/sim/thermal_wall.hpp"
#include "granval/version.hpp"

namespace granval::sim {
namespace detail {
namespace {

constexpr int kMinPerCell = 8;        // fewer simulated particles per cell: cells widened
constexpr int kHistPerCell = 64;      // fine density histogram bins per cell (re-binning)
constexpr int kLutPerCell = 8;        // cell lookup table: bins per cell, at least
constexpr int kLutMaxBins = 1 << 22;  // … and bins in all, at most
constexpr const char* kCheckpointKind = "dsmc/1";

}  // namespace

class Engine {
 public:
  Engine(const cases::Case& c, const RunOptions& opt)
      : c_(c),
        opt_(opt),
        g_(make_geometry(c.physics, 1.0)),
        d_(c.physics.d),
        N_(opt.N ? *opt.N : c.dsmc.N),
        layers_(c.sampling.layers),
        sampler_(c.physics.d, c.physics.h, std::max(1, c.sampling.layers),
                 make_geometry(c.physics, 1.0).n_mean, std::max<std::int64_t>(1, N_)) {
    validate();
    // σ = 1, λ̄ = 1 fix n̄ (geometry.hpp); the simulated column has cross-section A such that
    // N particles represent n̄ h per unit area: A = N/(n̄ h) (each particle is one molecule).
    A_ = static_cast<double>(N_) / (g_.n_mean * g_.h);
    // Total cross-section: π σ² (spheres), 2σ (disks) (SPEC §2).
    sigma_t_ = d_ == 3 ? std::numbers::pi : 2.0;
    wlo_ = g_.wall_lo();
    whi_ = g_.wall_hi();
    M_ = static_cast<int>(std::ceil(c.dsmc.cells_per_mfp * g_.h - 1e-9));
    if (N_ / M_ < kMinPerCell) {
      const int M = static_cast<int>(N_ / kMinPerCell);
      std::fprintf(stderr,
                   "dsmc: warning: N = %lld gives < %d particles in each of %d cells; using %d "
                   "cells (wider than lambda/%g)\n",
                   static_cast<long long>(N_), kMinPerCell, M_, M, c.dsmc.cells_per_mfp);
      M_ = M;
    }
    out_.resize(c.sampling.blocks, layers_);
    for (int k = 0; k <= layers_; ++k) out_.y_edges.push_back(g_.y_lo + g_.h * k / layers_);
    const std::size_t LB = static_cast<std::size_t>(c.sampling.blocks) * layers_;
    diag_.dissipation.assign(LB, 0.0);
    diag_.V4.assign(LB, 0.0);
    diag_.t_start.assign(c.sampling.blocks, 0.0);
    diag_.t_end.assign(c.sampling.blocks, 0.0);
    diss_layer_.assign(layers_, 0.0);
    v4_layer_.assign(layers_, 0.0);
  }

  LayerProfiles run(DsmcDiagnostics& diag_out) {
    const double cpu0 = cpu_seconds();
    const auto wall0 = std::chrono::steady_clock::now();
    const bool resumed = opt_.resume && !opt_.checkpoint_path.empty() &&
                         std::filesystem::exists(opt_.checkpoint_path);
    if (resumed)
      load(opt_.checkpoint_path);
    else
      init();
    Progress prog("dsmc " + c_.name, opt_.progress);
    prog_ = &prog;
    auto last_ck = std::chrono::steady_clock::now();
    const SteadyCriterion crit{4.0, 4.0, g_.walls};
    bool stopped = false;

    while (phase_ != kDone) {
      if (phase_ == kWarmup) {
        if (t_ >= c_.sampling.warmup_min) {
          if (g_.walls) {
            phase_ = kTest;
          } else {
            phase_ = kSampling;
            warmup_time_ = t_;
            steady_text_ =
                "not applicable (walls = false: homogeneous cooling); sampling from t = " +
                format_g(t_);
          }
          continue;
        }
        rebin();
        run_segment(std::min(c_.sampling.block_time, c_.sampling.warmup_min - t_), nullptr, 0);
      } else if (phase_ == kTest) {
        if (t_ >= c_.sampling.warmup_max)
          throw std::runtime_error(
              "dsmc: case " + c_.name + ": no steady state by t = " + format_g(t_) +
              " (sampling.warmup_max = " + format_g(c_.sampling.warmup_max) + ") after " +
              std::to_string(tests_) + " test blocks; last test: " + last_verdict_);
        LayerProfiles sub;
        sub.resize(kSubBlocks, layers_);
        std::vector<double> diss(kSubBlocks);
        rebin();
        for (int s = 0; s < kSubBlocks; ++s) {
          run_segment(c_.sampling.block_time / kSubBlocks, &sub, s);
          diss[s] = last_dissipation_;
        }
        const TestBlock tb = summarize(sub, diss);
        ++tests_;
        if (have_prev_) {
          const SteadyVerdict v = compare(prev_, tb, crit);
          last_verdict_ = v.text;
          if (v.steady) {
            phase_ = kSampling;
            warmup_time_ = t_;
            steady_text_ = "steady at t = " + format_g(t_) + " after " + std::to_string(tests_) +
                           " test blocks of " + format_g(c_.sampling.block_time) + ": " + v.text;
          }
        }
        prev_ = tb;
        have_prev_ = true;
      } else {
        rebin();
        diag_.t_start[blocks_done_] = t_;
        run_segment(c_.sampling.block_time, &out_, blocks_done_);
        diag_.t_end[blocks_done_] = t_;
        ++blocks_done_;
        if (blocks_done_ == c_.sampling.blocks) phase_ = kDone;
        if (opt_.stop_after_blocks && blocks_done_ == *opt_.stop_after_blocks && phase_ != kDone) {
          stopped = true;
        }
      }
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
    prog.finish(t_, 2.0 * static_cast<double>(collisions_) / static_cast<double>(N_));
    prog_ = nullptr;

    LayerProfiles p = out_;
    if (stopped) p.keep_blocks(blocks_done_);  // the blocks completed so far
    fill_meta(p.meta, stopped);
    diag_.cells = M_;
    diag_.dt = dt_;
    diag_.min_particles_per_cell = static_cast<double>(N_) / M_;
    diag_out = diag_;
    return p;
  }

  // Benchmark hooks (DsmcStepper): fresh state, then whole steps of the run's kind.
  void bench_init() { init(); }
  void bench_advance(double time, bool sample) {
    rebin();
    if (!sample) {
      run_segment(time, nullptr, 0);
      return;
    }
    LayerProfiles scratch;
    scratch.resize(1, layers_);
    run_segment(time, &scratch, 0);
  }
  std::int64_t moves() const { return moves_; }
  std::int64_t collisions() const { return collisions_; }
  int cells() const { return M_; }
  double dt() const { return dt_; }

 private:
  void validate() const {
    const auto bad = [&](const std::string& what) {
      throw std::invalid_argument("dsmc: case " + c_.name + ": " + what);
    };
    if (d_ != 2 && d_ != 3) bad("physics.d = " + std::to_string(d_) + ", expected 2 or 3");
    if (!(c_.physics.alpha > 0 && c_.physics.alpha <= 1))
      bad("physics.alpha = " + format_g(c_.physics.alpha) + ", expected 0 < alpha <= 1");
    if (!(c_.physics.h > 0)) bad("physics.h = " + format_g(c_.physics.h) + ", expected h > 0");
    if (!(c_.physics.T_ratio > 0)) bad("physics.T_ratio must be > 0");
    if (layers_ < 1) bad("sampling.layers must be >= 1");
    if (c_.sampling.blocks < 1) bad("sampling.blocks must be >= 1");
    if (!(c_.sampling.block_time > 0)) bad("sampling.block_time must be > 0");
    if (!(c_.dsmc.cells_per_mfp > 0)) bad("dsmc.cells_per_mfp must be > 0");
    if (!(c_.dsmc.dt_per_tcoll > 0 && c_.dsmc.dt_per_tcoll <= 1))
      bad("dsmc.dt_per_tcoll = " + format_g(c_.dsmc.dt_per_tcoll) +
          ", expected 0 < dt_per_tcoll <= 1");
    if (N_ < 10LL * layers_ || N_ < 2LL * kMinPerCell)
      bad("dsmc.N = " + std::to_string(N_) + " too small for " + std::to_string(layers_) +
          " layers (need >= 10 per layer)");
    if (N_ > (1LL << 31) - 1) bad("dsmc.N = " + std::to_string(N_) + " exceeds 2^31 - 1");
    if (opt_.stop_after_blocks && *opt_.stop_after_blocks < 1)
      bad("stop_after_blocks must be >= 1");
  }

  // Fresh start: uniform density; Maxwellian velocities about the linear interpolation of the
  // wall temperatures and velocities (homogeneous: T = 1, u = 0 exactly).
  void init() {
    rng_.reseed(opt_.seed);
    resize_particles();
    Vec3 mom{};
    for (std::int64_t i = 0; i < N_; ++i) {
      const double yy = g_.y_lo + g_.h * rng_.uniform();
      const double f = (yy - g_.y_lo) / g_.h;
      const double T = g_.walls ? g_.T_lo + (g_.T_hi - g_.T_lo) * f : 1.0;
      const double u = g_.walls ? g_.U_lo + (g_.U_hi - g_.U_lo) * f : 0.0;
      const double s = std::sqrt(T);
      y_[i] = yy;
      vx_[i] = u + s * rng_.normal();
      vy_[i] = s * rng_.normal();
      vz_[i] = d_ == 3 ? s * rng_.normal() : 0.0;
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
    phase_ = kWarmup;
  }

  void resize_particles() {
    const auto n = static_cast<std::size_t>(N_);
    for (auto* v : {&y_, &vx_, &vy_, &vz_, &by_, &bvx_, &bvy_, &bvz_}) v->assign(n, 0.0);
    ci_.assign(n, 0);
  }

  // Cell of height y: a lookup table whose bins are at most half the narrowest cell wide, so a
  // bin holds at most one cell edge and one comparison finishes the search.
  int cell_of(double y) const {
    const int b = std::clamp(static_cast<int>((y - g_.y_lo) * lut_scale_), 0, lut_bins_ - 1);
    return lut_[b] + (y >= lut_next_[b] ? 1 : 0);
  }

  // New collision cells from the current particle positions (equal counts per cell), and the
  // time step from the shortest local mean collision time λ_c / c̄_c of the cells.
  void rebin() {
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
      const double cbar =
          d_ == 3 ? std::sqrt(8.0 * T / std::numbers::pi) : std::sqrt(std::numbers::pi * T / 2.0);
      nu_max = std::max(nu_max, cbar / lambda);
      gmax_[k] = 4.0 * std::sqrt(2.0 * T);  // ratchets up when exceeded (Bird)
    }
    dt_ = c_.dsmc.dt_per_tcoll / nu_max;
    sample_every_ = c_.sampling.sample_interval > 0
                        ? std::max<std::int64_t>(1, std::llround(c_.sampling.sample_interval / dt_))
                        : std::max<std::int64_t>(1, std::llround(0.5 / c_.dsmc.dt_per_tcoll));
  }

  // Re-emission of a particle that left [y_lo, y_hi] during the step: the wall kernel acts at
  // the crossing time and the particle flies on for the rest of the step (SPEC §1).
  double wall_flight(std::int64_t i, double tau) {
    double yy = y_[i], rem = tau;
    Vec3 v{vx_[i], vy_[i], vz_[i]};
    for (;;) {
      const double yn = yy + v.y * rem;
      if (yn < g_.y_lo) {
        rem = std::max(0.0, rem - (g_.y_lo - yy) / v.y);
        v = wlo_.reflect(v, rng_, tally_lo_);
        yy = g_.y_lo;
      } else if (yn > g_.y_hi) {
        rem = std::max(0.0, rem - (g_.y_hi - yy) / v.y);
        v = whi_.reflect(v, rng_, tally_hi_);
        yy = g_.y_hi;
      } else {
        yy = yn;
        break;
      }
    }
    vx_[i] = v.x, vy_[i] = v.y, vz_[i] = v.z;
    return yy;
  }

  // Free flight of every particle for tau (walls or periodic wrap); with count, also the
  // cell index and the per-cell counts for the sort.
  // Raw pointers and local copies in the hot loops: stores through int/int64 pointers could
  // otherwise alias members (lut_bins_, moves_) and force reloads every iteration.
  template <bool kCount>
  void move(double tau) {
    const double ylo = g_.y_lo, yhi = g_.y_hi, h = g_.h, scale = lut_scale_;
    const bool walls = g_.walls;
    const int bmax = lut_bins_ - 1;
    double* __restrict y = y_.data();
    const double* __restrict vy = vy_.data();
    const int* __restrict lut = lut_.data();
    const double* __restrict next = lut_next_.data();
    std::int32_t* __restrict ci = ci_.data();
    std::int64_t* __restrict count = count_.data();
    const std::int64_t n = N_;
    for (std::int64_t i = 0; i < n; ++i) {
      double yy = y[i] + vy[i] * tau;
      if (yy < ylo || yy > yhi) [[unlikely]] {
        if (walls) {
          yy = wall_flight(i, tau);
        } else {
          yy -= h * std::floor((yy - ylo) / h);
          if (yy >= yhi) yy = ylo;  // round-off at the seam
        }
      }
      y[i] = yy;
      if constexpr (kCount) {
        const int b = std::min(static_cast<int>((yy - ylo) * scale), bmax);  // yy >= ylo
        const int k = lut[b] + (yy >= next[b] ? 1 : 0);
        ci[i] = k;
        ++count[k + 1];
      }
    }
  }

  void step(bool snap) {
    // 1. move (with a snapshot at mid-flight when sampling), cell index, counts
    count_.assign(M_ + 1, 0);
    if (snap) {
      move<false>(0.5 * dt_);
      snapshot();
      move<true>(0.5 * dt_);
    } else {
      move<true>(dt_);
    }
    moves_ += N_;
    // 2. counting sort into cells
    for (int k = 0; k < M_; ++k) count_[k + 1] += count_[k];
    start_ = count_;
    {
      std::int64_t* __restrict off = count_.data();
      const std::int32_t* __restrict ci = ci_.data();
      const double* __restrict y = y_.data(), * __restrict vx = vx_.data(), * __restrict vy = vy_.data(), * __restrict vz = vz_.data();
      double* __restrict by = by_.data(), * __restrict bvx = bvx_.data(), * __restrict bvy = bvy_.data(), * __restrict bvz = bvz_.data();
      const std::int64_t n = N_;
      for (std::int64_t i = 0; i < n; ++i) {
        const std::int64_t p = off[ci[i]]++;
        by[p] = y[i], bvx[p] = vx[i], bvy[p] = vy[i], bvz[p] = vz[i];
      }
    }
    y_.swap(by_), vx_.swap(bvx_), vy_.swap(bvy_), vz_.swap(bvz_);
    // 3. collisions
    for (int k = 0; k < M_; ++k) collide_cell(k);
  }

  // Bird's NTC in one cell: candidates ½ n_c (n_c − 1) σ_T g_max dt / V_c (stochastically
  // rounded), each accepted with probability |g|/g_max.
  void collide_cell(int k) {
    const std::int64_t s = start_[k], nc = start_[k + 1] - s;
    if (nc < 2) return;
    const double Vc = A_ * width_[k];
    const double expect = 0.5 * static_cast<double>(nc) * static_cast<double>(nc - 1) * sigma_t_ *
                          gmax_[k] * dt_ / Vc;
    const auto ncand = static_cast<std::int64_t>(expect + rng_.uniform());
    const double alpha = g_.alpha;
    for (std::int64_t c = 0; c < ncand; ++c) {
      const std::int64_t ir = static_cast<std::int64_t>(rng_.below(nc));
      std::int64_t jr = static_cast<std::int64_t>(rng_.below(nc - 1));
      if (jr >= ir) ++jr;
      const std::int64_t i = s + ir, j = s + jr;
      const double gx = vx_[i] - vx_[j], gy = vy_[i] - vy_[j], gz = vz_[i] - vz_[j];
      const double g = std::sqrt(gx * gx + gy * gy + gz * gz);
      if (g > gmax_[k]) gmax_[k] = g;
      if (rng_.uniform() * gmax_[k] >= g) continue;
      // σ̂ about ĝ with density ∝ ĝ·σ̂ on the hemisphere (SPEC §1).
      double sx, sy, sz, cth;
      const double gxn = gx / g, gyn = gy / g, gzn = gz / g;
      if (d_ == 3) {
        // cos θ = sqrt(U), azimuth uniform; orthonormal basis ⊥ ĝ (Duff et al. 2017).
        const double u = rng_.uniform();
        cth = std::sqrt(u);
        const double sth = std::sqrt(1.0 - u);
        // Uniform azimuth without sin/cos: a uniform point in the unit disk, angle doubled.
        double a1, a2, r2;
        do {
          a1 = 2.0 * rng_.uniform() - 1.0;
          a2 = 2.0 * rng_.uniform() - 1.0;
          r2 = a1 * a1 + a2 * a2;
        } while (r2 > 1.0 || r2 == 0.0);
        const double cp = (a1 * a1 - a2 * a2) / r2, sp = 2.0 * a1 * a2 / r2;
        const double sign = std::copysign(1.0, gzn);
        const double a = -1.0 / (sign + gzn), b = gxn * gyn * a;
        const double e1x = 1.0 + sign * gxn * gxn * a, e1y = sign * b, e1z = -sign * gxn;
        const double e2x = b, e2y = sign + gyn * gyn * a, e2z = -gyn;
        sx = cth * gxn + sth * (cp * e1x + sp * e2x);
        sy = cth * gyn + sth * (cp * e1y + sp * e2y);
        sz = cth * gzn + sth * (cp * e1z + sp * e2z);
      } else {
        // sin θ = 2U − 1 (uniform impact parameter), σ̂ = cos θ ĝ + sin θ ĝ⊥.
        const double sth = 2.0 * rng_.uniform() - 1.0;
        cth = std::sqrt(1.0 - sth * sth);
        sx = cth * gxn - sth * gyn;
        sy = cth * gyn + sth * gxn;
        sz = 0.0;
      }
      // SPEC §1: v1' = v1 − ½(1+α)(σ̂·g)σ̂, v2' = v2 + ½(1+α)(σ̂·g)σ̂, σ̂·g = |g| cos θ > 0.
      const double sg = g * cth;
      const double f = 0.5 * (1.0 + alpha) * sg;
      vx_[i] -= f * sx, vy_[i] -= f * sy, vz_[i] -= f * sz;
      vx_[j] += f * sx, vy_[j] += f * sy, vz_[j] += f * sz;
      ++collisions_;
      // Energy lost: (m/4)(1 − α²)(σ̂·g)² (m = 1).
      const double loss = 0.25 * (1.0 - alpha * alpha) * sg * sg;
      diss_total_ += loss;
      if (sampling_) {
        // Booked at the partners' own heights (i and j are exchangeable random picks, so the
        // collision is counted at y_i; the loss is split between y_i and y_j): booking at the
        // pair midpoint would pile collisions up at cell centres, visible as ±10% ripples
        // when cells are wider than layers (hot side).
        sampler_.add_collision(y_[i]);
        diss_layer_[sampler_.layer_of(y_[i])] += 0.5 * loss;
        diss_layer_[sampler_.layer_of(y_[j])] += 0.5 * loss;
        // Collisional transfer between the partners' heights (cells have a finite width):
        // i gives j the momentum f σ̂ and the energy ΔE_j + loss/2, so that with the loss split
        // as above each particle's energy change is booked where it is; the sampled P_ij and
        // q_i include this transfer, as for MD.
        // ΔE_j = ½(v_j'² − v_j²) = f σ̂·v_j' − f²/2, v_j' = v_j + f σ̂ already stored.
        const double dEj = f * (sx * vx_[j] + sy * vy_[j] + sz * vz_[j]) - 0.5 * f * f;
        sampler_.add_collisional(y_[i], {0.0, y_[j] - y_[i], 0.0}, {f * sx, f * sy, f * sz},
                                 dEj + 0.5 * loss);
      }
    }
  }

  // A snapshot of the particles in the middle of a free flight (step() moves dt/2, calls this,
  // then moves dt/2): the momentum flux through a plane during a flight is the density of the
  // flying particles, so sampling at the step boundary (after collisions) biases P_xy by
  // −(dt/2) ∂_y⟨n v_x v_y²⟩ ≈ −(dt/2) P_yy ∂_y u_x (6% at dt = 0.2 τ_min in system A; measured).
  void snapshot() {
    for (std::int64_t i = 0; i < N_; ++i) {
      const Vec3 v{vx_[i], vy_[i], vz_[i]};
      sampler_.add(y_[i], v);
      const double v2 = norm2(v);
      v4_layer_[sampler_.layer_of(y_[i])] += v2 * v2;
    }
    sampler_.end_snapshot();
    ++snapshots_in_block_;
  }

  // Advances by at least `duration` (whole steps). With `out`, samples into block b of it
  // (profiles, wall fluxes; and the diagnostics when out is the run's output).
  void run_segment(double duration, LayerProfiles* out, int b) {
    const double t0 = t_;
    sampling_ = out != nullptr;
    tally_lo_ = {}, tally_hi_ = {};
    diss_total_ = 0;
    std::int64_t st = 0;
    const double total_est =
        std::max(c_.sampling.warmup_min, warmup_time_ > 0 ? warmup_time_ : t_) +
        c_.sampling.blocks * c_.sampling.block_time;
    while (t_ - t0 < duration) {
      ++st;
      step(sampling_ && st % sample_every_ == 0);
      t_ += dt_;
      if (prog_)
        prog_->update(phase_ == kWarmup ? "warm-up"
                      : phase_ == kTest ? "steady?"
                                        : "sampling",
                      t_, 2.0 * static_cast<double>(collisions_) / static_cast<double>(N_),
                      std::min(1.0, t_ / total_est));
    }
    const double dur = t_ - t0;
    last_dissipation_ = diss_total_ / (A_ * dur);
    if (sampling_) {
      if (snapshots_in_block_ == 0)
        throw std::logic_error("dsmc: a block shorter than one sampling interval");
      sampler_.end_block(dur, b, *out);
      const auto flux = [&](const WallTally& w) {
        return WallFlux{w.momentum_in.x / (A_ * dur), w.momentum_in.y / (A_ * dur),
                        w.energy_in / (A_ * dur), static_cast<double>(w.hits) / (A_ * dur)};
      };
      out->wall_lo[b] = flux(tally_lo_);
      out->wall_hi[b] = flux(tally_hi_);
      if (out == &out_) close_diagnostics(b, dur);
      std::fill(diss_layer_.begin(), diss_layer_.end(), 0.0);
      std::fill(v4_layer_.begin(), v4_layer_.end(), 0.0);
      snapshots_in_block_ = 0;
    }
    tally_lo_ = {}, tally_hi_ = {};
    diss_total_ = 0;
    sampling_ = false;
  }

  // Per layer: dissipation per unit volume and time; ⟨|V|⁴⟩ from the raw ⟨v⁴⟩ and the block's
  // moments: ⟨v⁴⟩ = ⟨V⁴⟩ + 4u_iu_j⟨V_iV_j⟩ + 4u_i⟨V²V_i⟩ + 2u²⟨V²⟩ + u⁴, with
  // ⟨V_iV_j⟩ = P_ij/n, ⟨V²V_i⟩ = 2q_i/n, ⟨V²⟩ = dT (m = 1, SPEC §2).
  void close_diagnostics(int b, double dur) {
    const double dy = g_.h / layers_;
    for (int k = 0; k < layers_; ++k) {
      const std::size_t at = static_cast<std::size_t>(b) * layers_ + k;
      diag_.dissipation[at] = diss_layer_[k] / (A_ * dy * dur);
      const double C = out_.at(Field::n_particles, b, k) * snapshots_in_block_;
      const double n = out_.at(Field::n, b, k);
      if (C <= 0 || n <= 0) continue;
      const double v4 = v4_layer_[k] / C;
      const double u[3] = {out_.at(Field::ux, b, k), out_.at(Field::uy, b, k),
                           out_.at(Field::uz, b, k)};
      const double P[3][3] = {
          {out_.at(Field::Pxx, b, k), out_.at(Field::Pxy, b, k), out_.at(Field::Pxz, b, k)},
          {out_.at(Field::Pxy, b, k), out_.at(Field::Pyy, b, k), out_.at(Field::Pyz, b, k)},
          {out_.at(Field::Pxz, b, k), out_.at(Field::Pyz, b, k), out_.at(Field::Pzz, b, k)}};
      const double q[3] = {out_.at(Field::qx, b, k), out_.at(Field::qy, b, k),
                           out_.at(Field::qz, b, k)};
      double uPu = 0, uq = 0;
      for (int i = 0; i < 3; ++i) {
        uq += u[i] * q[i];
        for (int j = 0; j < 3; ++j) uPu += u[i] * u[j] * P[i][j];
      }
      const double u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
      diag_.V4[at] =
          v4 - 4.0 * uPu / n - 8.0 * uq / n - 2.0 * u2 * d_ * out_.at(Field::T, b, k) - u2 * u2;
    }
  }

  void fill_meta(RunMeta& m, bool stopped) const {
    m.case_name = c_.name;
    m.method = "dsmc";
    m.version = std::string(GRANVAL_VERSION) + " " + granval::git_commit();
    m.seed = opt_.seed;
    m.d = d_;
    m.alpha = g_.alpha;
    m.h = g_.h;
    m.T_lo = g_.T_lo, m.T_hi = g_.T_hi, m.U_lo = g_.U_lo, m.U_hi = g_.U_hi;
    m.T_ratio = c_.physics.T_ratio;
    m.dU = c_.physics.dU;
    m.n_mean = g_.n_mean;
    m.sigma = g_.sigma;
    m.particles = N_;
    m.warmup_time = warmup_time_;
    m.block_time = c_.sampling.block_time;
    m.steady_state = steady_text_;
    if (stopped)
      m.steady_state += "; stopped after " + std::to_string(blocks_done_) +
                        " blocks (stop_after_blocks), checkpoint " + opt_.checkpoint_path;
    m.cost.cpu_s = cpu_s_;
    m.cost.wall_s = wall_s_;
    m.cost.particles = N_;
    m.cost.collisions = collisions_;
    m.cost.particle_moves = moves_;
    // y, v_x, v_y, v_z and their sort buffers (8 doubles) plus the cell index (int32).
    m.cost.bytes_per_particle = DsmcStepper::bytes_per_particle();
  }

  std::string fingerprint() const {
    return c_.name + " d=" + std::to_string(d_) + " alpha=" + format_g(g_.alpha) +
           " h=" + format_g(g_.h) + " T_ratio=" + format_g(c_.physics.T_ratio) +
           " dU=" + format_g(c_.physics.dU) + " walls=" + std::to_string(g_.walls) +
           " N=" + std::to_string(N_) + " layers=" + std::to_string(layers_) +
           " blocks=" + std::to_string(c_.sampling.blocks) +
           " block_time=" + format_g(c_.sampling.block_time) +
           " seed=" + std::to_string(opt_.seed) +
           " cells_per_mfp=" + format_g(c_.dsmc.cells_per_mfp) +
           " dt_per_tcoll=" + format_g(c_.dsmc.dt_per_tcoll) +
           " sample_interval=" + format_g(c_.sampling.sample_interval);
  }

  // The whole state at a block boundary (sampler accumulators and tallies are empty there but
  // are stored too, so the format does not depend on that).
  void save(const std::string& path) {
    Checkpoint k;
    k.kind = kCheckpointKind;
    k.str["fingerprint"] = fingerprint();
    k.str["steady_state"] = steady_text_;
    k.str["last_verdict"] = last_verdict_;
    k.f64["y"] = y_, k.f64["vx"] = vx_, k.f64["vy"] = vy_, k.f64["vz"] = vz_;
    k.f64["edges"] = edges_, k.f64["gmax"] = gmax_;
    k.put("t", t_), k.put("dt", dt_), k.put("warmup_time", warmup_time_);
    k.put("cpu_s", cpu_s_), k.put("wall_s", wall_s_);
    k.put_int("phase", phase_), k.put_int("blocks_done", blocks_done_);
    k.put_int("tests", tests_), k.put_int("have_prev", have_prev_ ? 1 : 0);
    k.put_int("collisions", collisions_), k.put_int("moves", moves_);
    k.put_int("cells", M_), k.put_int("sample_every", sample_every_);
    k.put_rng("rng", rng_.state());
    k.put_tally("tally_lo", tally_lo_), k.put_tally("tally_hi", tally_hi_);
    k.put_sampler("sampler", sampler_);
    k.f64["diss_layer"] = diss_layer_, k.f64["v4_layer"] = v4_layer_;
    k.put_int("snapshots_in_block", snapshots_in_block_);
    k.put_profiles(out_);
    k.f64["diag_dissipation"] = diag_.dissipation, k.f64["diag_V4"] = diag_.V4;
    k.f64["diag_t_start"] = diag_.t_start, k.f64["diag_t_end"] = diag_.t_end;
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
    resize_particles();
    y_ = k.array("y"), vx_ = k.array("vx"), vy_ = k.array("vy"), vz_ = k.array("vz");
    if (static_cast<std::int64_t>(y_.size()) != N_)
      throw std::runtime_error(path + ": checkpoint particle count differs");
    edges_ = k.array("edges"), gmax_ = k.array("gmax");
    t_ = k.get("t"), dt_ = k.get("dt"), warmup_time_ = k.get("warmup_time");
    cpu_s_ = k.get("cpu_s"), wall_s_ = k.get("wall_s");
    phase_ = static_cast<int>(k.get_int("phase"));
    blocks_done_ = static_cast<int>(k.get_int("blocks_done"));
    tests_ = static_cast<int>(k.get_int("tests"));
    have_prev_ = k.get_int("have_prev") != 0;
    collisions_ = k.get_int("collisions"), moves_ = k.get_int("moves");
    M_ = static_cast<int>(k.get_int("cells"));
    sample_every_ = k.get_int("sample_every");
    rng_.set_state(k.get_rng("rng"));
    tally_lo_ = k.get_tally("tally_lo"), tally_hi_ = k.get_tally("tally_hi");
    k.get_sampler("sampler", sampler_);
    diss_layer_ = k.array("diss_layer"), v4_layer_ = k.array("v4_layer");
    snapshots_in_block_ = k.get_int("snapshots_in_block");
    k.get_profiles(out_);
    diag_.dissipation = k.array("diag_dissipation"), diag_.V4 = k.array("diag_V4");
    diag_.t_start = k.array("diag_t_start"), diag_.t_end = k.array("diag_t_end");
    prev_ = k.get_test_block("prev");
    steady_text_ = k.text("steady_state");
    last_verdict_ = k.text("last_verdict");
  }

  const cases::Case& c_;
  const RunOptions& opt_;
  Geometry g_;
  int d_;
  std::int64_t N_;
  int layers_;
  LayerSampler sampler_;
  double A_ = 0, sigma_t_ = 0;
  ThermalWall wlo_, whi_;
  Rng rng_;
  // particles (structure of arrays) and the sort buffers
  std::vector<double> y_, vx_, vy_, vz_, by_, bvx_, bvy_, bvz_;
  std::vector<std::int32_t> ci_;
  // collision cells
  int M_ = 1;
  std::vector<double> edges_, width_, gmax_;
  std::vector<int> lut_;
  std::vector<double> lut_next_;  // upper edge of the cell lut_[b]
  int lut_bins_ = 1;
  double lut_scale_ = 1;
  std::vector<std::int64_t> count_, start_;
  double dt_ = 0;
  std::int64_t sample_every_ = 1;  // default: every ½ shortest collision time
  // run state
  double t_ = 0, warmup_time_ = 0;
  int phase_ = kWarmup, blocks_done_ = 0, tests_ = 0;
  bool have_prev_ = false;
  TestBlock prev_;
  std::string steady_text_, last_verdict_ = "(none yet)";
  WallTally tally_lo_, tally_hi_;
  bool sampling_ = false;
  double diss_total_ = 0, last_dissipation_ = 0;
  std::vector<double> diss_layer_, v4_layer_;
  std::int64_t snapshots_in_block_ = 0;
  std::int64_t collisions_ = 0, moves_ = 0;
  double cpu_s_ = 0, wall_s_ = 0, cpu_counted_ = 0, wall_counted_ = 0;
  Progress* prog_ = nullptr;
  LayerProfiles out_;
  DsmcDiagnostics diag_;
};

}  // namespace detail

LayerProfiles DsmcSimulator::run(const cases::Case& c, const RunOptions& opt) {
  detail::Engine e(c, opt);
  return e.run(diag_);
}

DsmcStepper::DsmcStepper(const cases::Case& c, const RunOptions& opt)
    : case_(std::make_unique<cases::Case>(c)), opt_(std::make_unique<RunOptions>(opt)) {
  opt_->progress = false;
  e_ = std::make_unique<detail::Engine>(*case_, *opt_);
  e_->bench_init();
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
double DsmcStepper::bytes_per_particle() {
  return 8.0 * sizeof(double) + sizeof(std::int32_t);
}

std::unique_ptr<Simulator> make_dsmc() {
  return std::make_unique<DsmcSimulator>();
}

}  // namespace granval::sim
