// Validation (CI size): the LAMMPS soft-sphere cross-check against DSMC on one sheared
// Couette–Fourier case. Both methods solve the same SPEC §1 problem (same walls, same α), so
// their bulk reduced shear rate a = ν⁻¹ ∂_y u_x (SPEC §2) must agree. The estimator is the same
// function applied to both LayerProfiles, so its own approximations cancel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/sim/lammps.hpp"
#include "granval/sim/simulator.hpp"
#if GRANVAL_HAVE_DSMC
#include "granval/sim/dsmc.hpp"
#endif

namespace granval::sim {
namespace {

// A small, quickly steady case: h = 6 λ̄, T+/T− = 2, ΔU = 3 sqrt(2T−/m), α = 0.9.
cases::Case cross_check_case() {
  cases::Case c;
  c.name = "lammps_vs_dsmc_ci";
  c.physics.alpha = 0.9;
  c.physics.T_ratio = 2.0;
  c.physics.dU = 3.0;
  c.physics.h = 6.0;
  c.sampling.layers = 12;
  c.sampling.blocks = 6;
  c.sampling.warmup_min = 40.0;
  c.sampling.warmup_max = 400.0;
  c.sampling.block_time = 10.0;
  c.lammps.N = 1600;
  c.dsmc.N = 40000;
  return c;
}

// Bulk reduced shear rate of one block: a = Δu / Δs over the bulk layers, with
// ds = ν dy and ν = p/η0 = n σ² sqrt(T) / (c_η Λ_3) (SPEC §2, d = 3, c_η = 1.016; the
// constant cancels in the comparison). n σ² = (n/n̄)/(√2 π) since λ̄ = 1.
double bulk_a(const LayerProfiles& p, int b, int skip) {
  const double c_eta = 1.016, Lambda3 = 5.0 / (16.0 * std::sqrt(std::numbers::pi));
  const int k0 = skip, k1 = p.n_layers - 1 - skip;
  auto nu = [&](int k) {
    const double ns2 =
        p.at(Field::n, b, k) / p.meta.n_mean / (std::numbers::sqrt2 * std::numbers::pi);
    return ns2 * std::sqrt(p.at(Field::T, b, k)) / (c_eta * Lambda3);
  };
  double s = 0.0;
  for (int k = k0; k < k1; ++k)
    s += 0.5 * (nu(k) + nu(k + 1)) * (p.y_center(k + 1) - p.y_center(k));
  return (p.at(Field::ux, b, k1) - p.at(Field::ux, b, k0)) / s;
}

struct MeanErr {
  double mean, err;
};
// Mean and standard error of per-block values f(b).
template <class F>
MeanErr block_stats(const LayerProfiles& p, F f) {
  std::vector<double> a;
  for (int b = 0; b < p.n_blocks; ++b) a.push_back(f(b));
  double m = 0, v = 0;
  for (double x : a) m += x;
  m /= a.size();
  for (double x : a) v += (x - m) * (x - m);
  return {m, std::sqrt(v / (a.size() - 1) / a.size())};
}

// Shear stress from the exact wall tallies, px_lo = +P_xy, px_hi = −P_xy (momentum balance),
// in units of n̄ T−: the methods' absolute densities differ (n̄ = n̄σ²/σ² with σ = 1 in DSMC
// and σ = 6√2 φ in LAMMPS; λ̄ = 1 in both).
double wall_Pxy(const LayerProfiles& p, int b) {
  return 0.5 * (p.wall_lo[b].px - p.wall_hi[b].px) / p.meta.n_mean;
}

// Mean temperature of the bulk layers.
double bulk_T(const LayerProfiles& p, int b, int skip) {
  double s = 0;
  for (int k = skip; k < p.n_layers - skip; ++k) s += p.at(Field::T, b, k);
  return s / (p.n_layers - 2 * skip);
}

TEST(LammpsVsDsmc, BulkReducedShearRateAgrees) {
  // a from LAMMPS (1600 soft spheres, default t_c) and DSMC (40 000 particles) on the same case
  // must agree within 3% plus 2 combined standard errors of 6 block means. The 3% is the
  // method difference allowed by the brief: soft-sphere error ≈ 0.6 t_c sqrt(T/m)/σ ≤ 1.2%
  // (measured in homogeneous cooling, README.md) plus the finite-density (Enskog) shift of
  // MD at φ = 0.007, ≈ 1–2% in ν and η, that Boltzmann-level DSMC does not have.
#if !GRANVAL_HAVE_DSMC
  GTEST_SKIP() << "dsmc method not built";
#else
  const cases::Case c = cross_check_case();
  RunOptions opt;
  opt.seed = 2024;
  opt.progress = false;
  const LayerProfiles lm = make_lammps()->run(c, opt);
  const LayerProfiles ds = make_dsmc()->run(c, opt);
  const int skip = 2;  // boundary layers excluded at each wall (SPEC §6: 1–2 cold, 2–4 hot)
  const auto a_of = [skip](const LayerProfiles& p) {
    return block_stats(p, [&](int b) { return bulk_a(p, b, skip); });
  };
  const auto P_of = [](const LayerProfiles& p) {
    return block_stats(p, [&](int b) { return wall_Pxy(p, b); });
  };
  const auto T_of = [skip](const LayerProfiles& p) {
    return block_stats(p, [&](int b) { return bulk_T(p, b, skip); });
  };
  const MeanErr al = a_of(lm), ad = a_of(ds), Pl = P_of(lm), Pd = P_of(ds), Tl = T_of(lm),
                Td = T_of(ds);
  std::printf("a: lammps %.4f ± %.4f, dsmc %.4f ± %.4f (%+.2f%%)\n", al.mean, al.err, ad.mean,
              ad.err, 100.0 * (al.mean / ad.mean - 1.0));
  std::printf("P_xy/n̄ (walls): lammps %.5f ± %.5f, dsmc %.5f ± %.5f (%+.2f%%)\n", Pl.mean, Pl.err,
              Pd.mean, Pd.err, 100.0 * (Pl.mean / Pd.mean - 1.0));
  std::printf("bulk T: lammps %.4f ± %.4f, dsmc %.4f ± %.4f (%+.2f%%); lammps %.1f cpu s\n",
              Tl.mean, Tl.err, Td.mean, Td.err, 100.0 * (Tl.mean / Td.mean - 1.0),
              lm.meta.cost.cpu_s);
  EXPECT_GT(ad.mean, 10.0 * ad.err);  // a sheared state, clearly resolved
  EXPECT_NEAR(al.mean, ad.mean, 0.03 * ad.mean + 2.0 * std::hypot(al.err, ad.err));
  // The same 3% + 2σ rule for the two quantities a is built from: the momentum flux the walls
  // drive through the gas and the bulk temperature.
  EXPECT_NEAR(Pl.mean, Pd.mean, 0.03 * std::abs(Pd.mean) + 2.0 * std::hypot(Pl.err, Pd.err));
  EXPECT_NEAR(Tl.mean, Td.mean, 0.03 * Td.mean + 2.0 * std::hypot(Tl.err, Td.err));
#endif
}

}  // namespace
}  // namespace granval::sim
