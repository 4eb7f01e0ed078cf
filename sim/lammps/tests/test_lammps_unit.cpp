// Unit tests of the LAMMPS method's pieces: the spring-dashpot contact that sets α, the wall
// fix's emission law and tallies, the driver's momentum bookkeeping on a short run, and the
// shared run machinery it uses (steady-state detection, collision census, checkpoint/resume).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <string>

#include "granval/cases/case.hpp"
#include "granval/cases/load.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/lammps.hpp"
#include "granval/sim/simulator.hpp"
#include "lammps_internal.hpp"
#include "sim_expect.hpp"
#include "sim_testing.hpp"

namespace granval::sim::lammps {
namespace {

using testkit::particle_mean_per_block;
using testkit::quiet;
using testkit::stat;

TEST(LammpsContact, HookeParametersGiveAlphaAndContactTime) {
  // The closed form k_n, γ_n of a damped oscillator (reduced mass m/2) must give back
  // α = exp(−γ_n t_c/2) and half-period π/ω = t_c; pure algebra, so to rounding (1e-12).
  for (double alpha : {0.5, 0.7, 0.9, 0.99}) {
    const Contact c = hooke_contact(alpha, 0.01);
    const double omega = std::sqrt(c.k_n / 0.5 - 0.25 * c.gamma_n * c.gamma_n);
    EXPECT_NEAR(std::exp(-0.5 * c.gamma_n * 0.01), alpha, 1e-12);
    EXPECT_NEAR(std::numbers::pi / omega, 0.01, 1e-12);
  }
}

TEST(LammpsContact, TwoBodyRestitutionAlpha09) {
  // LAMMPS's integration of a head-on gran/hooke contact at the default t_c/dt = 20, averaged
  // over 64 onset phases (a gas samples them uniformly), must reproduce α = 0.9 within 0.5%
  // (the brief's bound). Measured bias −1.2e-4 (README.md); single collisions scatter by up to
  // +1% because the discrete onset and end of the contact depend on the phase.
  EXPECT_NEAR(two_body_restitution_mean(0.9, 0.01, 20.0, 64), 0.9, 0.005 * 0.9);
}

TEST(LammpsContact, TwoBodyRestitutionAlpha07) {
  // As above for α = 0.7, whose dashpot is 3.4× stronger: measured bias −2.7e-3 at t_c/dt = 20,
  // −1.2e-3 at 50 (README.md); the bound is the brief's 0.5%.
  EXPECT_NEAR(two_body_restitution_mean(0.7, 0.01, 20.0, 64), 0.7, 0.005 * 0.7);
}

TEST(LammpsContact, RestitutionScatterShrinksWithResolution) {
  // The phase-to-phase scatter of α comes from where in a step the contact starts and ends, a
  // first-order effect in dt/t_c: from 20 to 50 steps per contact it must shrink by ≈ 2.5
  // (measured 2.7); asserting at least 2× leaves room for the O(dt²) remainder.
  auto spread = [](double spc) {
    double lo = 1.0, hi = 0.0;
    for (int k = 0; k < 16; ++k) {
      const double a = two_body_restitution(0.7, 0.01, spc, (k + 0.5) / 16);
      lo = std::min(lo, a), hi = std::max(hi, a);
    }
    return hi - lo;
  };
  const double s20 = spread(20.0), s50 = spread(50.0);
  EXPECT_GT(s20, 0.0);
  EXPECT_LT(s50, 0.5 * s20);
}

TEST(LammpsWall, EmittedVelocityMoments) {
  // fix wall/thermal must emit from each wall with that wall's T and U (SPEC §1): ⟨v_x⟩ = U,
  // Var v_x = Var v_z = T, v_y into the gas with ⟨|v_y|⟩ = sqrt(πT/2), ⟨v_y²⟩ = 2T. Tolerance:
  // 5 standard errors of the mean from the exact variances (T, T, (2 − π/2)T, 4T²), so a
  // correct fix fails with probability < 1e-5 per moment.
  const double T_lo = 1.0, U_lo = -1.0, T_hi = 4.0, U_hi = 2.0;
  const WallRun r = wall_emission_run(1000, 1.0, T_lo, U_lo, T_hi, U_hi, 0.004, 2500, 7);
  struct Side {
    const std::vector<Vec3>& v;
    double T, U, sign;
  };
  for (const Side& s :
       {Side{r.emitted_lo, T_lo, U_lo, +1.0}, Side{r.emitted_hi, T_hi, U_hi, -1.0}}) {
    const double n = static_cast<double>(s.v.size());
    ASSERT_GT(n, 5000.0);
    double mx = 0, mz = 0, my = 0, mxx = 0, mzz = 0, myy = 0;
    bool inward = true;
    for (const Vec3& v : s.v) {
      mx += v.x, mz += v.z, my += s.sign * v.y;
      mxx += (v.x - s.U) * (v.x - s.U), mzz += v.z * v.z, myy += v.y * v.y;
      inward = inward && s.sign * v.y > 0.0;
    }
    mx /= n, mz /= n, my /= n, mxx /= n, mzz /= n, myy /= n;
    EXPECT_TRUE(inward);
    const double se = 5.0 / std::sqrt(n);
    EXPECT_NEAR(mx, s.U, se * std::sqrt(s.T));
    EXPECT_NEAR(mz, 0.0, se * std::sqrt(s.T));
    EXPECT_NEAR(my, std::sqrt(std::numbers::pi * s.T / 2.0),
                se * std::sqrt((2.0 - std::numbers::pi / 2.0) * s.T));
    EXPECT_NEAR(mxx, s.T, se * std::sqrt(2.0) * s.T);
    EXPECT_NEAR(mzz, s.T, se * std::sqrt(2.0) * s.T);
    EXPECT_NEAR(myy, 2.0 * s.T, se * 2.0 * s.T);
  }
  // The tallies count every emission.
  EXPECT_EQ(r.lo.hits, static_cast<std::int64_t>(r.emitted_lo.size()));
  EXPECT_EQ(r.hi.hits, static_cast<std::int64_t>(r.emitted_hi.size()));
}

// The run of a driver test: blocks, warm-up window, block time and particles.
struct Run {
  int blocks = 6;
  double warmup_min = 20.0, warmup_max = 2000.0, block_time = 10.0;
  std::int64_t N = 400;
};

// A short sheared case for the driver tests: pure Couette (T+ = T−), h = 5 λ̄, 10 layers, stiff
// but cheap contacts (t_c = 0.1 σ sqrt(m/T−), 10 steps per contact): the identities tested hold
// for any t_c, so the test buys speed with softness it does not depend on.
cases::Case short_couette(const Run& r = {}) {
  cases::Case c = testkit::make_case("lammps_unit_couette", {.T_ratio = 1.0, .dU = 3.0, .h = 5.0},
                                     {.layers = 10,
                                      .blocks = r.blocks,
                                      .warmup_min = r.warmup_min,
                                      .warmup_max = r.warmup_max,
                                      .block_time = r.block_time});
  c.lammps.N = r.N;
  c.lammps.contact_time = 0.1 * 6.0 * std::numbers::sqrt2 * c.physics.solid_fraction;
  c.lammps.steps_per_contact = 10.0;
  return c;
}

// The short Couette case for disks (d = 2): the same t_c in units of the disk diameter.
cases::Case short_couette_2d() {
  cases::Case c = short_couette();
  c.name = "lammps_unit_couette_2d";
  c.physics.d = 2;
  c.lammps.contact_time = 0.1 * sigma_for_solid_fraction(2, c.physics.solid_fraction);
  return c;
}

void check_wall_shear_stress(const cases::Case& c) {
  // Steady Couette flow has ∂_y P_xy = 0 (SPEC §2), so the x momentum the walls inject per unit
  // area and time must equal the bulk flux: x momentum balance of the gas above a plane gives
  // px_hi = −P_xy, below it px_lo = +P_xy. (layer_profiles.hpp's WallFlux comment states the
  // opposite signs; the balance and this run agree on these.) The wall value must equal the
  // sampled bulk P_xy (kinetic + collisional virial) in every layer. Compared over the block
  // means with 4 combined standard errors of 6 blocks (statistical).
  const LayerProfiles p = make_lammps()->run(c, quiet(11));
  ASSERT_EQ(p.meta.d, c.physics.d);
  ASSERT_EQ(p.n_blocks, 6);
  ASSERT_EQ(p.wall_lo.size(), 6u);
  const int B = p.n_blocks, K = p.n_layers;
  std::vector<double> wall(B), bulk(B);
  for (int b = 0; b < B; ++b) {
    wall[b] = 0.5 * (p.wall_lo[b].px - p.wall_hi[b].px);
    double s = 0;
    for (int k = 0; k < K; ++k) s += p.at(Field::Pxy, b, k);
    bulk[b] = s / K;
  }
  const auto [mw, sw] = stat(wall);
  const auto [mb, sb] = stat(bulk);
  // Shear flow with U+ > U−: momentum flows down the gradient, P_xy < 0, clearly resolved.
  EXPECT_LT(mw, -5.0 * sw);
  EXPECT_NEAR(mb, mw, 4.0 * std::hypot(sw, sb));
  // Momentum balance of the walls themselves: what one injects the other removes.
  // (Block means of the sum, 4 standard errors.)
  std::vector<double> net(B);
  for (int b = 0; b < B; ++b) net[b] = p.wall_lo[b].px + p.wall_hi[b].px;
  const auto [mn, sn] = stat(net);
  EXPECT_NEAR(mn, 0.0, 4.0 * sn);
  // The sampler saw every particle: mean density over the slab is n̄.
  double n = 0;
  for (int k = 0; k < K; ++k) n += p.mean(Field::n, k) / K;
  EXPECT_NEAR(n / p.meta.n_mean, 1.0, 1e-12);
}

TEST(LammpsDriver, WallShearStressEqualsBulkPxy) {
  check_wall_shear_stress(short_couette());
}

TEST(LammpsDriver, WallShearStressEqualsBulkPxy2D) {
  check_wall_shear_stress(short_couette_2d());
}

// Mean over blocks and layers of P_ii/(d n T) − 1 in homogeneous cooling (α = 0.9, φ = 0.007,
// t_c = 0.05 σ sqrt(m/T)), with its standard error from the block means.
testkit::Stat collisional_pressure(int d) {
  cases::Case c = testkit::homogeneous_cooling(
      "lammps_unit_hcs", d, 0.9, 15.0,
      {.layers = 5, .blocks = 4, .warmup_min = 0.5, .block_time = 1.0});
  c.lammps.N = 2000;
  c.lammps.contact_time = 0.05 * sigma_for_solid_fraction(d, c.physics.solid_fraction);
  const LayerProfiles p = make_lammps()->run(c, quiet(5));
  std::vector<double> r(p.n_blocks, 0.0);
  for (int b = 0; b < p.n_blocks; ++b) {
    for (int k = 0; k < p.n_layers; ++k) {
      const double P = p.at(Field::Pxx, b, k) + p.at(Field::Pyy, b, k) + p.at(Field::Pzz, b, k);
      r[b] += (P / (d * p.at(Field::n, b, k) * p.at(Field::T, b, k)) - 1.0) / p.n_layers;
    }
  }
  return stat(r);
}

TEST(LammpsDriver, CollisionalPressureMatchesEnskog) {
  // The per-atom virial path (compute stress/atom → sampler) must give the collisional part of
  // the pressure with the right sign and size: for hard spheres in homogeneous cooling,
  // p/(nT) − 1 = 2(1+α) φ χ(φ) with χ = (1 − φ/2)/(1 − φ)³ (Enskog; = 0.0271 at α = 0.9,
  // φ = 0.007). Tolerance: 4 standard errors of the block means, but at least 10% of the
  // collisional part, which covers the soft-sphere shortfall at this t_c (≈ 0.6 t_c sqrt(T/m)/σ
  // = 3%, README.md) and O(φ²) and Sonine terms left out of the formula.
  const auto [m, se] = collisional_pressure(3);
  const double phi = cases::Physics{}.solid_fraction;
  const double chi = (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3);
  const double enskog = 2.0 * (1.0 + 0.9) * phi * chi;
  EXPECT_NEAR(m, enskog, std::max(4.0 * se, 0.1 * enskog));
}

TEST(LammpsDriver, CollisionalPressureMatchesEnskog2D) {
  // The same for disks (dimension 2): p/(nT) − 1 = (1+α) φ χ(φ), χ = (1 − 7φ/16)/(1 − φ)²
  // (Henderson; = 0.01345 at α = 0.9, φ = 0.007, φ the area fraction). Same tolerance; the
  // soft-disk shortfall is not measured separately (assumed of the spheres' size, 3%).
  const auto [m, se] = collisional_pressure(2);
  const double phi = cases::Physics{}.solid_fraction;
  const double chi = (1.0 - 7.0 * phi / 16.0) / std::pow(1.0 - phi, 2);
  const double enskog = (1.0 + 0.9) * phi * chi;
  std::printf("disks: P/(2nT) - 1 = %.5f +- %.5f, Enskog %.5f\n", m, se, enskog);
  EXPECT_NEAR(m, enskog, std::max(4.0 * se, 0.1 * enskog));
}

TEST(LammpsDriver, SameSeedGivesIdenticalProfiles) {
  // DESIGN: the same seed and settings give bit-identical output on the same build (serial
  // LAMMPS, one RNG for the start, one for the walls), and another seed gives another run.
  const cases::Case c =
      short_couette({.blocks = 2, .warmup_min = 1.0, .block_time = 1.0, .N = 200});
  const LayerProfiles a = make_lammps()->run(c, quiet(3)), b = make_lammps()->run(c, quiet(3));
  const LayerProfiles d = make_lammps()->run(c, quiet(4));
  testkit::expect_identical(a, b);
  EXPECT_NE(a.data, d.data);
}

// From the linear start with no warm-up, test blocks of 2 until steady, one block.
constexpr Run kHeatUp{
    .blocks = 1, .warmup_min = 0.0, .warmup_max = 200.0, .block_time = 2.0, .N = 200};

TEST(LammpsDriver, SteadyStateDetectedAfterHeatUp) {
  // The shared detector (steady_state.hpp) runs after warmup_min: the start (T = 1 everywhere,
  // linear u_x) is far from the sheared steady state, whose viscous heating raises the bulk
  // temperature by ≈ 2× within a few mean free times, so with warmup_min = 0 the first
  // comparison (test blocks 1 and 2) must fail and steady state come later; sampling then
  // starts at the end of a test block, and meta.steady_state records the verdict.
  const cases::Case c = short_couette(kHeatUp);
  const LayerProfiles p = make_lammps()->run(c, quiet(2));
  const std::string& s = p.meta.steady_state;
  std::printf("%s\n", s.c_str());
  ASSERT_EQ(s.rfind("steady at t = ", 0), 0u) << s;
  int tests = 0;
  ASSERT_EQ(std::sscanf(s.c_str() + s.find(" after ") + 7, "%d", &tests), 1) << s;
  EXPECT_GT(tests, 2) << s;
  // Test blocks are whole census periods (block_time to within one), back to back from t = 0;
  // the run is the test blocks plus the one sampling block, in whole steps of dt.
  double t_test = 0;
  ASSERT_EQ(std::sscanf(s.c_str() + s.find("test blocks of ") + 15, "%lf", &t_test), 1) << s;
  EXPECT_NEAR(t_test, c.sampling.block_time, 0.01);
  EXPECT_NEAR(p.meta.warmup_time, tests * t_test, 1e-5 * p.meta.warmup_time);  // %.6g in text
  const double dt = c.lammps.contact_time / c.lammps.steps_per_contact;
  EXPECT_EQ(p.meta.cost.particle_moves,
            c.lammps.N * std::llround((p.meta.warmup_time + p.meta.block_time) / dt));
}

TEST(LammpsDriver, NoSteadyStateByWarmupMaxIsAnError) {
  // As DSMC and EDMD: test blocks until steady, an error naming the time at warmup_max.
  const cases::Case c =
      short_couette({.warmup_min = 1.0, .warmup_max = 1.5, .block_time = 1.0, .N = 200});
  try {
    make_lammps()->run(c, quiet(1));
    FAIL() << "expected no steady state";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no steady state by t = 2"), std::string::npos)
        << e.what();
  }
}

TEST(LammpsDriver, CollisionCountIncludesWarmup) {
  // cost.collisions (and the progress line's coll/particle, the same estimate) comes from the
  // contact census in every phase, not only while sampling. In an elastic equilibrium gas
  // (α = 1, equal walls at rest, started at equilibrium) the collision rate is the same in
  // every phase, so the whole-run count must equal the sampled blocks' rate × N/2 × the whole
  // run time; here sampling is at most 40% of the run, so a count from the sampled blocks only
  // would come out ≥ 2.5× low. Tolerance: 5 standard errors of the block-mean rate (≈ 2% each,
  // statistical), which also covers the counting noise of the unsampled part (≈ 1.6%).
  cases::Case c = short_couette({.blocks = 4, .warmup_min = 8.0, .block_time = 2.0});
  c.physics.alpha = 1.0;
  c.physics.dU = 0.0;
  const LayerProfiles p = make_lammps()->run(c, quiet(8));
  const int B = p.n_blocks;
  // Collisions per particle per unit time, per block.
  const auto [m, se] = stat(particle_mean_per_block(p, Field::coll_rate));
  const double t_total = p.meta.warmup_time + B * p.meta.block_time;
  ASSERT_LE(B * p.meta.block_time, 0.41 * t_total);
  const double expect = 0.5 * static_cast<double>(p.meta.particles) * m * t_total;
  EXPECT_NEAR(static_cast<double>(p.meta.cost.collisions) / expect, 1.0, 5.0 * se / m);
}

TEST(LammpsDriver, CollisionRateIndependentOfCensusGrid) {
  // The census runs every s_n = 4 round(t_c/2dt) steps, which is 2 t_c only when t_c/dt is
  // even; each counted contact is weighted by s_n dt/(2 t_c). At t_c/dt = 9 the census period
  // is 20 dt = 2.22 t_c, so unweighted the rate would come out 10% low against t_c/dt = 10
  // (period exactly 2 t_c). Elastic periodic gas (constant rate), 40 time units each: the two
  // rates must agree within 4 combined standard errors of the block means (≈ 1% each).
  cases::Case c = short_couette({.blocks = 8, .warmup_min = 0.5, .block_time = 5.0});
  c.physics.alpha = 1.0;
  c.physics.walls = false;
  c.physics.dU = 0.0;
  auto rate = [&](double spc) {
    c.lammps.steps_per_contact = spc;
    return stat(particle_mean_per_block(make_lammps()->run(c, quiet(9)), Field::coll_rate));
  };
  const auto [r9, e9] = rate(9.0);
  const auto [r10, e10] = rate(10.0);
  std::printf("collision rate: t_c/dt = 9: %.4f ± %.4f, 10: %.4f ± %.4f\n", r9, e9, r10, e10);
  EXPECT_NEAR(r9, r10, 4.0 * std::hypot(e9, e10));
}

// Checkpoint/resume through the run driver: a run stopped after block 1 and resumed must give
// the uninterrupted run bit for bit (every block, the steady-state record, the step and census
// counts). The method makes this so at every boundary: atoms wrapped into the periodic box,
// LAMMPS's full set-up before the next segment, atom sorting off (lammps_sim.cpp); before that
// the resumed run drifted from the uninterrupted one by round-off growing ×10 per 0.25 time
// units (README.md).
void check_resume(const cases::Case& c, std::uint64_t seed, const std::string& tag) {
  const std::string ck = testkit::tmp_path("lammps_resume_" + tag + ".ck.h5", true);
  const LayerProfiles full = make_lammps()->run(c, quiet(seed));
  RunOptions stop = quiet(seed);
  stop.checkpoint_path = ck;
  stop.stop_after_blocks = 1;
  const LayerProfiles part = make_lammps()->run(c, stop);
  ASSERT_EQ(part.n_blocks, 1);
  EXPECT_NE(part.meta.steady_state.find("stopped after 1 blocks"), std::string::npos);
  ASSERT_TRUE(std::filesystem::exists(ck));
  RunOptions res = quiet(seed);
  res.checkpoint_path = ck;
  res.resume = true;
  const LayerProfiles r = make_lammps()->run(c, res);
  SCOPED_TRACE(tag);
  testkit::expect_identical(r, full);
  // A checkpoint of another run is refused.
  cases::Case other = c;
  other.physics.alpha = 0.8;
  EXPECT_THROW(make_lammps()->run(other, res), std::runtime_error);
}

TEST(LammpsDriver, ResumeContinuesTheRun) {
  // Sheared, between walls: the wall fix's random stream and the steady-state record carry over
  // (blocks of 2: the detector passes after a few tests, see SteadyStateDetectedAfterHeatUp).
  cases::Case c = short_couette({.blocks = 3, .warmup_min = 1.0, .block_time = 2.0, .N = 200});
  check_resume(c, 6, "couette");
  // Periodic (no walls): atoms are wrapped into the box at every boundary, which the layers
  // must not notice (y_of in the method).
  c.physics.walls = false;
  c.physics.dU = 0.0;
  check_resume(c, 7, "periodic");
}

TEST(LammpsDriver, ResumeDuringSteadyStateTests) {
  // A checkpoint written during the steady-state test phase carries the phase, the test count
  // and the previous test block. The uninterrupted run (SteadyStateDetectedAfterHeatUp's) is
  // steady at t = 7.98 after 4 test blocks of 2; a run that gives up at warmup_max = 5.9 leaves
  // its checkpoint after test 3 at t = 5.99 (the end of a run, failed or not, is checkpointed),
  // and resumed with warmup_max = 200 it must give the uninterrupted run bit for bit. Without
  // the previous test block it could not compare before test 5; re-running tests 1–3 would
  // change the step count.
  const cases::Case c = short_couette(kHeatUp);
  const std::string ck = testkit::tmp_path("lammps_resume_tests.ck.h5", true);
  const LayerProfiles full = make_lammps()->run(c, quiet(2));
  cases::Case early = c;
  early.sampling.warmup_max = 5.9;
  RunOptions ckopt = quiet(2);
  ckopt.checkpoint_path = ck;
  ckopt.checkpoint_every_s = 1e9;  // only the end of the run writes one
  EXPECT_THROW(make_lammps()->run(early, ckopt), std::runtime_error);
  ASSERT_TRUE(std::filesystem::exists(ck));
  ckopt.resume = true;
  const LayerProfiles r = make_lammps()->run(c, ckopt);
  const auto verdict_time = [](const std::string& t) { return t.substr(0, t.find(':')); };
  EXPECT_EQ(verdict_time(full.meta.steady_state),
            "steady at t = 7.98295 after 4 test blocks of 1.99574");
  testkit::expect_identical(r, full);
}

TEST(LammpsDriver, DenseGasInANarrowGapStartsFromTheDensestLattice) {
  // h = 5 λ̄ at φ = 0.2 is 2.95 σ: the first lattice guess (cells of the mean spacing, rounded
  // up) is too fine across the gap, and the start falls back to the most cells wider than
  // 1.05 σ (2 across h). The loader's limit (cases::lattice_cells_across) admits this case;
  // one short block runs, and the atoms start in the channel, no two closer than σ.
  cases::Case c = short_couette({.blocks = 2, .warmup_min = 0.0, .block_time = 0.05, .N = 200});
  c.physics.solid_fraction = 0.2;
  c.lammps.contact_time = 0.1 * 6.0 * std::numbers::sqrt2 * c.physics.solid_fraction;
  c.methods = {cases::Method::lammps};
  ASSERT_NO_THROW(cases::check_case(c));
  const LayerProfiles p = make_lammps()->run(c, quiet(5));
  EXPECT_EQ(p.n_blocks, 2);
  c.physics.solid_fraction = 0.45;  // 1 × 12 × 12 = 144 cells for 200: refused at load
  try {
    cases::check_case(c);
    FAIL() << "accepted";
  } catch (const cases::CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("holds lammps.N = 200 atoms (144 cells"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace granval::sim::lammps
