// Unit tests of the EDMD engine and simulator (label unit; a few seconds in total).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <vector>

#include "granval/sim/edmd.hpp"
#include "granval/sim/geometry.hpp"
#include "sim_expect.hpp"
#include "sim_testing.hpp"

namespace granval::sim {
namespace {

using testkit::stat;

// Periodic cube of N spheres at solid fraction phi with λ̄ = 1 (SPEC §1 units).
EdmdConfig periodic_cube(std::int64_t N, double phi, double alpha) {
  EdmdConfig cfg;
  cfg.d = 3;
  cfg.sigma = sigma_for_solid_fraction(3, phi);
  cfg.alpha = alpha;
  cfg.walls = false;
  const double n = n_sigma_for_unit_mfp(3) / (cfg.sigma * cfg.sigma);
  cfg.Lx = cfg.Ly = cfg.Lz = std::cbrt(static_cast<double>(N) / n);
  return cfg;
}

// Carnahan–Starling contact value g(σ) = (1 − φ/2)/(1 − φ)³.
double g_cs(double phi) {
  return (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3);
}

double temperature(const EdmdSystem& s) {
  Vec3 u = s.momentum() * (1.0 / static_cast<double>(s.size()));
  return (2.0 * s.kinetic_energy() / static_cast<double>(s.size()) - norm2(u)) / 3.0;
}

// Unit spheres (σ = 1) in a periodic cube of side L with restitution alpha.
EdmdConfig unit_box(double L, double alpha) {
  EdmdConfig cfg;
  cfg.sigma = 1.0;
  cfg.alpha = alpha;
  cfg.walls = false;
  cfg.Lx = cfg.Ly = cfg.Lz = L;
  return cfg;
}

// Runs a two-body system to just before its contact time tc (no collision yet), then to just
// after it (exactly one).
void run_across_contact(EdmdSystem& s, double tc) {
  s.run_until(tc * (1.0 - 1e-9));
  EXPECT_EQ(s.counters().collisions, 0);
  s.run_until(tc * (1.0 + 1e-9));
  ASSERT_EQ(s.counters().collisions, 1);
}

// One sampling block of a sampler with `layers` layers: snapshots at t0 + k dt, k = 1..snaps,
// with the collisional transfer of the collisions in between.
LayerProfiles sample_block(EdmdSystem& s, LayerSampler& sampler, double t0, int snaps, double dt,
                           int layers = 1) {
  s.set_sampler(&sampler);
  for (int k = 1; k <= snaps; ++k) {
    s.run_until(t0 + k * dt);
    for (std::size_t i = 0; i < s.size(); ++i) sampler.add(s.position(i).y, s.velocity(i));
    sampler.end_snapshot();
  }
  s.set_sampler(nullptr);
  LayerProfiles out;
  out.resize(1, layers);
  sampler.end_block(snaps * dt, 0, out);
  return out;
}

TEST(EdmdCollision, TwoBodyExactPostVelocities) {
  // Checks one off-centre collision against the SPEC §1 rule computed by hand: the contact
  // time from |r12(t)| = σ, and v1' = v1 − ½(1+α)(σ̂·g)σ̂, v2' = v2 + ½(1+α)(σ̂·g)σ̂.
  // Tolerances: a few ulps of the O(1) quantities involved (round-off only).
  const EdmdConfig cfg = unit_box(10.0, 0.8);
  std::vector<Vec3> r{{3.0, 0.0, 5.0}, {6.0, 0.5, 5.0}};
  std::vector<Vec3> v{{1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}};
  EdmdSystem s(cfg, r, v, nullptr);
  const double dx = std::sqrt(0.75);
  const double tc = (3.0 - dx) / 2.0;  // closing speed 2
  run_across_contact(s, tc);
  const Vec3 n{dx, 0.5, 0.0};  // σ̂ at contact
  const double gn = 2.0 * dx;  // σ̂·g with g = (2, 0, 0)
  const double k = 0.5 * (1.0 + cfg.alpha) * gn;
  EXPECT_NEAR(s.velocity(0).x, 1.0 - k * n.x, 1e-14);
  EXPECT_NEAR(s.velocity(0).y, -k * n.y, 1e-14);
  EXPECT_NEAR(s.velocity(1).x, -1.0 + k * n.x, 1e-14);
  EXPECT_NEAR(s.velocity(1).y, k * n.y, 1e-14);
  EXPECT_EQ(s.velocity(0).z, 0.0);
  // Positions at the contact instant plus free flight since then: distance exactly σ at tc.
  const Vec3 r12 = (s.position(1) - s.velocity(1) * (s.time() - tc)) -
                   (s.position(0) - s.velocity(0) * (s.time() - tc));
  EXPECT_NEAR(norm(r12), 1.0, 1e-12);
  // Energy loss of the pair: (1 − α²)/4 (σ̂·g)² (m = 1).
  EXPECT_NEAR(1.0 - s.kinetic_energy(), 0.25 * (1.0 - cfg.alpha * cfg.alpha) * gn * gn, 1e-13);
}

TEST(EdmdCollision, HeadOnAcrossPeriodicBoundary) {
  // Checks the minimum image: two spheres approaching through the x boundary collide at the
  // time the unwrapped geometry gives and exchange velocities (α = 1, equal masses).
  std::vector<Vec3> r{{0.5, 3.0, 3.0}, {5.0, 3.0, 3.0}};  // gap across x = 0: 1.5 − σ
  std::vector<Vec3> v{{-0.5, 0.0, 0.0}, {0.5, 0.0, 0.0}};
  EdmdSystem s(unit_box(6.0, 1.0), r, v, nullptr);
  run_across_contact(s, 0.5);  // gap 0.5 closed at speed 1
  EXPECT_NEAR(s.velocity(0).x, 0.5, 1e-15);
  EXPECT_NEAR(s.velocity(1).x, -0.5, 1e-15);
}

TEST(EdmdConservation, ElasticEnergyAndMomentumToRoundOff) {
  // Checks that with α = 1 and no walls the event loop conserves energy and momentum to
  // round-off over ~10⁵ collisions. Tolerance: each collision changes E by a few ulps,
  // accumulating as a random walk: 10⁵ collisions × 1e−16 relative ≪ 1e−11.
  const EdmdConfig cfg = periodic_cube(3000, 0.02, 1.0);
  Rng rng(7);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, 3000, 1.0, 0.0, 0.0, rng, r, v);
  EdmdSystem s(cfg, r, v, &rng);
  const double E0 = s.kinetic_energy();
  const Vec3 P0 = s.momentum();
  s.run_until(25.0);
  EXPECT_GT(s.counters().collisions, 50000);
  EXPECT_NEAR(s.kinetic_energy() / E0 - 1.0, 0.0, 1e-11);
  EXPECT_NEAR(norm(s.momentum() - P0), 0.0, 1e-9);  // |P| sums are O(sqrt(N)) ~ 50
  EXPECT_LE(s.max_overlap(), 1e-10 * cfg.sigma);
}

TEST(EdmdCalendar, CrowdedBucketStillTakesEventsInTimeOrder) {
  // Checks the calendar when hundreds of events share its current bucket (the bench workloads
  // have at most 14 there, and a longer one is searched by bisection): 90% of the particles
  // nearly at rest put the bucket width far above the fast particles' event spacing. Events
  // taken out of time order let spheres pass into each other; a reversed order comparison
  // gave overlaps of 0.3 σ here. Tolerances as in EdmdConservation (round-off only).
  const EdmdConfig cfg = periodic_cube(2000, 0.05, 1.0);
  Rng rng(3);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, 2000, 1.0, 0.0, 0.0, rng, r, v);
  for (int i = 0; i < 1800; ++i) v[i] = v[i] * 1e-4;
  EdmdSystem s(cfg, r, v, &rng);
  const double E0 = s.kinetic_energy();
  s.run_until(2.0);
  EXPECT_GT(s.counters().collisions, 500);
  EXPECT_NEAR(s.kinetic_energy() / E0 - 1.0, 0.0, 1e-12);
  EXPECT_LE(s.max_overlap(), 1e-10 * cfg.sigma);
}

TEST(EdmdOverlap, NeverAtDenseInelasticWithWalls) {
  // Checks that no pair ever overlaps (beyond round-off) at a denser state (φ = 0.1) with
  // inelastic collisions and thermal walls moving in opposite directions, checked at 40
  // synchronisation instants. Tolerance 1e−9 σ: round-off of contact times and positions.
  EdmdConfig cfg;
  cfg.sigma = sigma_for_solid_fraction(3, 0.1);
  cfg.alpha = 0.7;
  cfg.walls = true;
  cfg.Ly = 6.0;
  cfg.wall_lo = {1.0, -3.0, +1, 3, 1.0};
  cfg.wall_hi = {4.0, 3.0, -1, 3, 1.0};
  const double n = n_sigma_for_unit_mfp(3) / (cfg.sigma * cfg.sigma);
  const std::int64_t N = 2000;
  cfg.Lx = cfg.Lz = std::sqrt(N / (n * cfg.Ly));
  Rng rng(11);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, N, 2.0, -3.0, 3.0, rng, r, v);
  EdmdSystem s(cfg, r, v, &rng);
  double worst = -1.0;
  double ymin = 1e9, ymax = -1e9;
  for (int k = 1; k <= 40; ++k) {
    s.run_until(0.25 * k);
    worst = std::max(worst, s.max_overlap());
    for (std::size_t i = 0; i < s.size(); ++i) {
      ymin = std::min(ymin, s.position(i).y);
      ymax = std::max(ymax, s.position(i).y);
    }
  }
  EXPECT_GT(s.counters().collisions, 10000);
  EXPECT_GT(s.counters().wall_hits, 1000);
  EXPECT_LE(worst, 1e-9 * cfg.sigma);
  EXPECT_GE(ymin, -0.5 * cfg.Ly - 1e-12);  // centres never pass the walls
  EXPECT_LE(ymax, 0.5 * cfg.Ly + 1e-12);
}

TEST(EdmdEquilibrium, MaxwellianAndEnskogPressure) {
  // Checks an elastic periodic gas at φ = 0.05: equipartition, Gaussian kurtosis
  // ⟨v_x⁴⟩/⟨v_x²⟩² = 3, and the virial pressure of hard spheres,
  //   p/(nT) = 1 + (2π/3) n σ³ g(σ) = 1 + 4φ g(σ)   (d = 3, φ = π n σ³/6),
  // with the Carnahan–Starling g(σ) = (1 − φ/2)/(1 − φ)³ (exact to < 0.1% in p at φ = 0.05).
  // The pressure comes from the shared LayerSampler (kinetic + collisional transfer), so this
  // also tests its collisional convention. Tolerances: 4 standard errors of 8 block means.
  const double phi = 0.05;
  const std::int64_t N = 3000;
  const EdmdConfig cfg = periodic_cube(N, phi, 1.0);
  Rng rng(3);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, N, 1.0, 0.0, 0.0, rng, r, v);
  EdmdSystem s(cfg, r, v, &rng);
  s.run_until(5.0);  // forget the random (uncorrelated) initial positions
  const double n = N / (cfg.Lx * cfg.Ly * cfg.Lz);
  LayerSampler sampler(3, cfg.Ly, 1, n, N);
  s.set_sampler(&sampler);
  const int blocks = 8, snaps = 25;
  const double dt = 0.2;
  std::vector<double> z, kurt, aniso;
  for (int b = 0; b < blocks; ++b) {
    double m2 = 0.0, m4 = 0.0;
    for (int k = 1; k <= snaps; ++k) {
      s.run_until(5.0 + (b * snaps + k) * dt);
      for (std::size_t i = 0; i < s.size(); ++i) {
        sampler.add(s.position(i).y, s.velocity(i));
        const double vx2 = s.velocity(i).x * s.velocity(i).x;
        m2 += vx2;
        m4 += vx2 * vx2;
      }
      sampler.end_snapshot();
    }
    LayerProfiles out;
    out.resize(1, 1);
    sampler.end_block(snaps * dt, 0, out);
    const double nT = out.at(Field::n, 0, 0) * out.at(Field::T, 0, 0);
    const double p =
        (out.at(Field::Pxx, 0, 0) + out.at(Field::Pyy, 0, 0) + out.at(Field::Pzz, 0, 0)) / 3.0;
    z.push_back(p / nT - 1.0);
    const double M = static_cast<double>(N) * snaps;
    kurt.push_back((m4 / M) / std::pow(m2 / M, 2));
    aniso.push_back((out.at(Field::Pxx, 0, 0) - out.at(Field::Pyy, 0, 0)) / p);
  }
  const auto [zm, ze] = stat(z);
  const auto [km, ke] = stat(kurt);
  const auto [am, ae] = stat(aniso);
  const double z_cs = 4.0 * phi * g_cs(phi);
  EXPECT_NEAR(zm, z_cs, 4.0 * ze) << "p/(nT) − 1 = " << zm << " ± " << ze << ", CS " << z_cs;
  EXPECT_NEAR(km, 3.0, 4.0 * ke);
  EXPECT_NEAR(am, 0.0, 4.0 * ae);
  EXPECT_LT(ze, 0.1 * z_cs);  // the test resolves the collisional part
}

TEST(EdmdEquilibrium, DisksConserveEnergyAndGiveHendersonPressure) {
  // Checks d = 2 (disks): elastic periodic gas at area fraction φ = 0.05 conserves energy to
  // round-off and has the virial pressure p/(nT) = 1 + (π/2) n σ² g(σ) = 1 + 2φ g(σ)
  // (φ = π n σ²/4) with Henderson's g(σ) = (1 − 7φ/16)/(1 − φ)² (accurate to < 0.1% in p at
  // this density). Tolerance: 4 standard errors of 8 block means.
  const double phi = 0.05;
  const std::int64_t N = 3000;
  EdmdConfig cfg;
  cfg.d = 2;
  cfg.sigma = sigma_for_solid_fraction(2, phi);
  cfg.walls = false;
  const double n = n_sigma_for_unit_mfp(2) / cfg.sigma;
  cfg.Lx = cfg.Ly = std::sqrt(N / n);
  Rng rng(13);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, N, 1.0, 0.0, 0.0, rng, r, v);
  EdmdSystem s(cfg, r, v, &rng);
  const double E0 = s.kinetic_energy();
  s.run_until(5.0);
  const double area = cfg.Lx * cfg.Ly;
  std::vector<double> z;
  for (int b = 0; b < 8; ++b) {
    // Pressure from the sampler in 2D: slab "height" Ly, unit depth (n̄ per unit area).
    LayerSampler sampler(2, cfg.Ly, 1, N / area, N);
    const LayerProfiles out = sample_block(s, sampler, 5.0 + b * 20 * 0.2, 20, 0.2);
    const double p = 0.5 * (out.at(Field::Pxx, 0, 0) + out.at(Field::Pyy, 0, 0));
    z.push_back(p / (out.at(Field::n, 0, 0) * out.at(Field::T, 0, 0)) - 1.0);
    EXPECT_EQ(out.at(Field::Pzz, 0, 0), 0.0);
  }
  const auto [m, err] = stat(z);
  const double z_h = 2.0 * phi * (1.0 - 7.0 * phi / 16.0) / std::pow(1.0 - phi, 2);
  EXPECT_NEAR(m, z_h, 4.0 * err) << "p/(nT) − 1 = " << m << " ± " << err << ", Henderson " << z_h;
  EXPECT_LT(err, 0.1 * z_h);
  EXPECT_NEAR(s.kinetic_energy() / E0 - 1.0, 0.0, 1e-11);  // round-off, as in 3D
  EXPECT_LE(s.max_overlap(), 1e-10 * cfg.sigma);
  for (std::size_t i = 0; i < s.size(); ++i) ASSERT_EQ(s.velocity(i).z, 0.0);
}

TEST(EdmdTcModel, RecentPartnersCollideElastically) {
  // Checks the TC model (Luding & McNamara; README): with t_c longer than the run, every
  // collision after a particle's first one is elastic, so once all particles have collided
  // the energy stays constant (to round-off, as in EdmdConservation), and the activations are
  // counted. Without the model the same gas keeps cooling (control).
  const std::int64_t N = 1000;
  EdmdConfig cfg = periodic_cube(N, 0.02, 0.5);
  cfg.tc_model = true;
  cfg.t_c = 1e9;
  Rng rng(21);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, N, 1.0, 0.0, 0.0, rng, r, v);
  EdmdSystem s(cfg, r, v, &rng);
  s.run_until(15.0);  // ~20 collisions per particle: all have collided (P(none) ~ e^-20)
  const double E1 = s.kinetic_energy();
  const auto a1 = s.counters().tc_activations;
  const auto c1 = s.counters().collisions;
  s.run_until(20.0);
  EXPECT_NEAR(s.kinetic_energy() / E1 - 1.0, 0.0, 1e-12);
  // Every collision in the second interval was made elastic by the model.
  EXPECT_EQ(s.counters().tc_activations - a1, s.counters().collisions - c1);
  EXPECT_GT(s.counters().collisions - c1, 1000);
  cfg.tc_model = false;
  Rng rng2(21);
  EdmdSystem::random_state(cfg, N, 1.0, 0.0, 0.0, rng2, r, v);
  EdmdSystem u(cfg, r, v, &rng2);
  u.run_until(15.0);
  const double F1 = u.kinetic_energy();
  u.run_until(20.0);
  EXPECT_LT(u.kinetic_energy(), 0.9 * F1);
  EXPECT_EQ(u.counters().tc_activations, 0);
}

TEST(EdmdSampler, HeatFluxGalileanInvariant) {
  // Checks the collisional heat flux convention (sampler.hpp: lab-frame dE, peculiar q): an
  // elastic equilibrium gas at φ = 0.05 moving as a whole with u = (5, 0, 0) has q = 0 and
  // P_xy = 0. Before the sampler subtracted u_i P^c_ij, q_x came out as u_x P^c_xx
  // ≈ 5 × 0.23 nT ≈ 1.5 (nT ≈ 1.27). Tolerance: 4 standard errors of 6 block means.
  const std::int64_t N = 2000;
  const EdmdConfig cfg = periodic_cube(N, 0.05, 1.0);
  Rng rng(9);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, N, 1.0, 0.0, 0.0, rng, r, v);
  for (Vec3& w : v) w.x += 5.0;
  EdmdSystem s(cfg, r, v, &rng);
  s.run_until(3.0);
  const double n = N / (cfg.Lx * cfg.Ly * cfg.Lz);
  LayerSampler sampler(3, cfg.Ly, 1, n, N);
  std::vector<double> qx, pxy;
  for (int b = 0; b < 6; ++b) {
    const LayerProfiles out = sample_block(s, sampler, 3.0 + b * 20 * 0.2, 20, 0.2);
    ASSERT_NEAR(out.at(Field::ux, 0, 0), 5.0, 0.1);
    qx.push_back(out.at(Field::qx, 0, 0));
    pxy.push_back(out.at(Field::Pxy, 0, 0));
  }
  for (const auto* x : {&qx, &pxy}) {
    const auto [m, err] = stat(*x);
    EXPECT_NEAR(m, 0.0, 4.0 * err);
    EXPECT_LT(err, 0.1);  // resolves the 1.5 the old convention gave
  }
}

TEST(EdmdCooling, HaffLawAtEarlyTimes) {
  // Checks homogeneous cooling at α = 0.9, φ = 0.007 against Haff's law (SPEC §3),
  // T(t) = T0/(1 + ζ0 t/2)², with the Enskog cooling rate of a Maxwellian,
  //   ζ0 = ζ*(α) ν g(σ),  ζ* = (5/12)(1 − α²),  ν = (16/5) n σ² sqrt(π T)   (c_η = 1),
  // i.e. ζ0 = (4√π/3) g(σ) n σ² (1 − α²) sqrt(T). Tolerance 1.5% on T(t)/T_Haff: the Sonine
  // correction ζ* → ζ*(1 + 3a2/16) with a2 ≈ −0.015 (SPEC §3) moves T(t = 8) by ≈ 0.2%, and
  // the statistical error of the mean energy of N = 8000 particles after ~3 collisions per
  // particle is below 0.5% (relative variance of v² is 2/3 per particle, 1/sqrt(N) ≈ 1.1%, and
  // the cooling averages it over many collisions); the test fails for a 3% error in ζ0.
  const double alpha = 0.9, phi = 0.007;
  const std::int64_t N = 8000;
  const EdmdConfig cfg = periodic_cube(N, phi, alpha);
  Rng rng(5);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, N, 1.0, 0.0, 0.0, rng, r, v);
  EdmdSystem s(cfg, r, v, &rng);
  const double n = N / (cfg.Lx * cfg.Ly * cfg.Lz);
  const double T0 = temperature(s);
  const double zeta0 = 4.0 * std::sqrt(std::numbers::pi) / 3.0 * g_cs(phi) * n * cfg.sigma *
                       cfg.sigma * (1.0 - alpha * alpha) * std::sqrt(T0);
  for (double t : {2.0, 4.0, 8.0}) {
    s.run_until(t);
    const double haff = T0 / std::pow(1.0 + 0.5 * zeta0 * t, 2);
    EXPECT_NEAR(temperature(s) / haff, 1.0, 0.015) << "t = " << t;
  }
  EXPECT_LT(temperature(s) / T0, 0.75);  // it did cool appreciably
}

TEST(EdmdSimulator, EquilibriumBetweenEqualWalls) {
  // Checks the full simulator (warm-up, steady-state test, sampling) between two resting walls
  // at equal temperature with α = 1: the stationary state is equilibrium, so every layer has
  // T = 1, n = n̄, u_x = 0 and the walls exchange no net energy. Tolerances: the gas energy
  // relaxes through the walls in τ ≈ N/(wall hits per unit time) = n̄h/(n̄ sqrt(T/2π)) ≈ 7.5
  // here, about one block (8), so the 8 block means of T are only weakly correlated (the
  // error of their mean is underestimated by ≈ 1.5 at lag-one correlation e⁻¹): 5 standard
  // errors of the block means (≥ 3.3 true ones). n and u_x are slow diffusive modes and are
  // held to 3 single-snapshot standard deviations of a layer of N_k particles, 1/sqrt(N_k)
  // for n/n̄ and sqrt(T/N_k) for u_x (time averaging can only shrink these).
  const cases::Case c = testkit::equilibrium(
      "edmd_equilibrium", 3, 3.0, {.layers = 3, .blocks = 8, .warmup_min = 5.0, .block_time = 8.0});
  EdmdSimulator sim;
  const LayerProfiles p = sim.run(c, testkit::quiet(42, 2000));
  ASSERT_EQ(p.n_blocks, 8);
  EXPECT_NE(p.meta.steady_state.find("steady at t"), std::string::npos) << p.meta.steady_state;
  for (int k = 0; k < p.n_layers; ++k) {
    const double Nk = p.mean(Field::n_particles, k);
    EXPECT_NEAR(p.mean(Field::n, k) / p.meta.n_mean, 1.0, 3.0 / std::sqrt(Nk)) << "layer " << k;
    EXPECT_NEAR(p.mean(Field::ux, k), 0.0, 3.0 / std::sqrt(Nk)) << "layer " << k;
    const auto [m, err] = testkit::layer_stat(p, Field::T, k);
    EXPECT_NEAR(m, 1.0, 5.0 * err) << "T layer " << k;
    EXPECT_LT(err, 0.02);  // resolves T to better than 2%
  }
  double e_lo = 0, e_hi = 0;
  for (int b = 0; b < p.n_blocks; ++b) {
    e_lo += p.wall_lo[b].energy;
    e_hi += p.wall_hi[b].energy;
    EXPECT_GT(p.wall_lo[b].hits, 0.0);
  }
  // Energy balance of an elastic gas: what one wall puts in the other takes out (the gas
  // energy is statistically stationary); compared with the gross exchange per hit (~T).
  EXPECT_NEAR((e_lo + e_hi) / p.n_blocks, 0.0, 0.05 * p.wall_lo[0].hits);
  EXPECT_GT(p.meta.cost.collisions, 0);
  EXPECT_GT(p.meta.cost.particle_moves, p.meta.cost.collisions);
}

TEST(EdmdSimulator, ResumeFromCheckpointEqualsUninterruptedRun) {
  // Checks DESIGN's "stopped and resumed without losing samples": a sheared inelastic run
  // stopped after 2 of 4 blocks (checkpoint written) and resumed gives block for block the
  // bit-identical profiles and wall fluxes of the uninterrupted run with the same seed (and
  // the first two blocks of the stopped run equal those of the full run: same seed, same
  // output, DESIGN). Also with a Lees–Edwards shear instead of walls: the epoch count is
  // restored from the clock.
  for (const bool walls : {true, false}) {
    SCOPED_TRACE(walls ? "walls" : "Lees–Edwards");
    const cases::Case c = testkit::make_case(
        "edmd_resume", {.T_ratio = walls ? 2.0 : 1.0, .dU = 2.0, .h = 4.0, .walls = walls},
        {.layers = 4, .blocks = 4, .warmup_min = 2.0, .warmup_max = 200.0, .block_time = 2.0});
    RunOptions opt = testkit::quiet(8, 1500);
    const LayerProfiles full = EdmdSimulator().run(c, opt);
    opt.checkpoint_path = testkit::tmp_path("edmd_resume.ck.h5", true);
    opt.stop_after_blocks = 2;
    const LayerProfiles part = EdmdSimulator().run(c, opt);
    ASSERT_EQ(part.n_blocks, 2);
    ASSERT_TRUE(std::filesystem::exists(opt.checkpoint_path));
    opt.stop_after_blocks.reset();
    opt.resume = true;
    const LayerProfiles rest = EdmdSimulator().run(c, opt);
    testkit::expect_identical(rest, full);
    for (int f = 0; f < kFieldCount; ++f)
      for (int k = 0; k < 2 * 4; ++k) EXPECT_EQ(part.data[f][k], full.data[f][k]);
  }
}

// ---- Lees–Edwards shear (uniform shear flow) ----------------------------------------------

TEST(EdmdLeesEdwards, PairMeetsTheSlidingImageAcrossTheSeam) {
  // Checks the sliding images: sphere A rests below the top of the box, B below A's column
  // but at the bottom, five cells away along x. B's image above is 0.6 higher than A and
  // slides towards it at |shear| = 0.5, so they touch when the image is 0.8 from A along x:
  // after 4.2/0.5 = 8.4, over four epochs (cells of width 1), which the seam rows' fresh
  // predictions at every epoch must catch (a scan of the nearest cells alone misses it). At
  // contact σ̂ = (∓0.8, 0.6, 0) and, with α = 1, the normal part of the relative velocity
  // (A against the image, (∓0.5, 0, 0)) is exchanged.
  for (const double shear : {0.5, -0.5}) {
    SCOPED_TRACE(shear);
    EdmdConfig cfg = unit_box(6.0, 1.0);
    cfg.Lx = 12.0;
    cfg.cell_occupancy = 0.0;  // cells of σ
    cfg.shear = shear;
    const double side = shear > 0 ? -1.0 : 1.0;  // where the image comes from, seen from A
    std::vector<Vec3> r{{6.0, 2.7, 1.5}, {6.0 + side * 5.0, -2.7, 1.5}};
    std::vector<Vec3> v{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
    EdmdSystem s(cfg, r, v, nullptr);
    ASSERT_EQ(s.cells()[0], 12);
    run_across_contact(s, 8.4);
    const Vec3 n{side * 0.8, 0.6, 0.0};                // from A to the image
    const double gn = dot(n, Vec3{-shear, 0.0, 0.0});  // A's velocity against the image's
    EXPECT_NEAR(gn, 0.4, 1e-12);
    const int A = s.position(0).y > 0.0 ? 0 : 1;  // the engine relabels in cell order
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR((&s.velocity(A).x)[a], -gn * (&n.x)[a], 1e-9);
      EXPECT_NEAR((&s.velocity(1 - A).x)[a], gn * (&n.x)[a], 1e-9);
    }
  }
}

TEST(EdmdLeesEdwards, ParticleThroughTheSeamReturnsAsItsImage) {
  // Checks the seam crossing: a particle leaving through the top at time t comes back at the
  // bottom displaced by −shear·t along x (mod Lx) and slower by the shear.
  EdmdConfig cfg = unit_box(6.0, 1.0);
  cfg.shear = 0.7;
  std::vector<Vec3> r{{1.0, 2.5, 3.0}};
  std::vector<Vec3> v{{0.2, 1.0, 0.0}};
  EdmdSystem s(cfg, r, v, nullptr);
  s.run_until(1.0);  // through y = 3 at t = 0.5, x = 1.1: then at x = 1.1 − 0.35, y = −3
  EXPECT_NEAR(s.position(0).y, -3.0 + 0.5, 1e-12);
  EXPECT_NEAR(s.velocity(0).x, 0.2 - 0.7, 1e-15);
  EXPECT_NEAR(s.position(0).x, 1.1 - 0.35 + 0.5 * (0.2 - 0.7), 1e-12);
}

TEST(EdmdUsf, LeesEdwardsShearHasTheImposedGradientAndBalancesEnergy) {
  // The EDMD twin of DsmcUsf: α = 0.9, φ = 0.007, h = 10, N = 4000, shear 4.58 = sqrt(2)·3.24
  // (T stays near 1). Exact checks: the mean velocity has the imposed gradient shear/h, and
  // viscous heating balances the collisional loss in the steady state, −P_xy γ̇ V = dE_lost/dt
  // (P_xy kinetic + collisional). Tolerances: 4 standard errors of 16 block means; the balance
  // is of whole-box block totals (no finite difference).
  const std::int64_t N = 4000;
  EdmdConfig cfg = periodic_cube(N, 0.007, 0.9);
  cfg.Ly = 10.0;
  cfg.Lx = cfg.Lz = std::sqrt(cfg.Lx * cfg.Lx * cfg.Lx / cfg.Ly);
  cfg.shear = std::numbers::sqrt2 * 3.24;
  const double gdot = cfg.shear / cfg.Ly, V = cfg.Lx * cfg.Ly * cfg.Lz;
  Rng rng(11);
  std::vector<Vec3> r, v;
  EdmdSystem::random_state(cfg, N, 1.0, -0.5 * cfg.shear, 0.5 * cfg.shear, rng, r, v);
  EdmdSystem s(cfg, r, v, &rng);
  s.run_until(50.0);
  const int layers = 10, snaps = 40;
  const double dt = 0.25;
  LayerSampler sampler(3, cfg.Ly, layers, static_cast<double>(N) / V, N);
  std::vector<double> slope, balance, pxy;
  for (int b = 0; b < 16; ++b) {
    const double e0 = s.counters().energy_lost;
    const LayerProfiles out = sample_block(s, sampler, s.time(), snaps, dt, layers);
    std::vector<double> y, u;
    double P = 0.0;
    for (int k = 0; k < layers; ++k) {
      y.push_back(-0.5 * cfg.Ly + (k + 0.5) * cfg.Ly / layers);
      u.push_back(out.at(Field::ux, 0, k));
      P += out.at(Field::Pxy, 0, k) / layers;
    }
    slope.push_back(testkit::fit_line(y, u).slope);
    const double D = (s.counters().energy_lost - e0) / (snaps * dt * V);
    balance.push_back(-P * gdot / D - 1.0);
    pxy.push_back(P);
  }
  const auto g = stat(slope), e = stat(balance), P = stat(pxy);
  EXPECT_NEAR(g.mean, gdot, 4 * g.err) << "∂_y u_x = " << g.mean << " ± " << g.err;
  EXPECT_LT(4 * g.err, 0.03 * gdot) << "the gradient is resolved to 3%";
  EXPECT_NEAR(e.mean, 0.0, 4 * e.err) << "−P_xy γ̇/D − 1 = " << e.mean << " ± " << e.err;
  EXPECT_LT(4 * e.err, 0.03) << "the energy balance is resolved to 3%";
  EXPECT_LT(P.mean + 4 * P.err, 0.0) << "momentum flows down the gradient";
  EXPECT_LE(s.max_overlap(), 1e-10 * cfg.sigma);
}

}  // namespace
}  // namespace granval::sim
