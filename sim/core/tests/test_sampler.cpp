// Unit tests of the shared layer sampler (SPEC §2 moment definitions, §6 coarse-graining):
// n, u, T, P_ij, q_i and collision rates from known particle sets, compared with the same
// quantities computed here directly from central velocities V = v − u (independent of the
// sampler's raw-moment expansion). Exact up to round-off (1e−12).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "granval/sim/rng.hpp"
#include "granval/sim/sampler.hpp"

using namespace granval::sim;

namespace {

struct Direct {
  double n, ux, uy, uz, T, P[3][3], q[3];
};

// SPEC §2 by definition: n T = (m/d) Σ V², P_ij = m n ⟨V_i V_j⟩, q = (m/2) n ⟨V² V⟩.
Direct direct(const std::vector<Vec3>& v, double n, int d, double m) {
  Direct r{};
  r.n = n;
  Vec3 u{};
  for (const auto& x : v) u += x;
  u *= 1.0 / v.size();
  r.ux = u.x, r.uy = u.y, r.uz = u.z;
  double tr = 0;
  for (const auto& x : v) {
    const Vec3 V = x - u;
    const double c[3] = {V.x, V.y, V.z};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) r.P[i][j] += m * n * c[i] * c[j] / v.size();
      r.q[i] += 0.5 * m * n * norm2(V) * c[i] / v.size();
    }
    tr += m * norm2(V) / v.size();
  }
  r.T = tr / d;
  return r;
}

}  // namespace

// Three particles in layer 0 and one in layer 1 of a 2-layer slab, two identical snapshots:
// every field of layer 0 equals its direct definition; n counts the particle weight n̄h/N.
TEST(LayerSampler, MomentsMatchDefinitions) {
  const int d = 3;
  const double m = 2.0, h = 2.0, n_mean = 1.0;
  LayerSampler s(d, h, 2, n_mean, 4, m);
  const std::vector<Vec3> v0 = {{1, 0, 0.5}, {-1, 2, 0}, {0.5, 1, 3}};
  for (int snap = 0; snap < 2; ++snap) {
    for (const auto& v : v0) s.add(-0.5, v);
    s.add(0.5, {7, 7, 7});
    s.end_snapshot();
  }
  LayerProfiles out;
  out.resize(1, 2);
  s.end_block(1.0, 0, out);
  // weight = n̄ h / N = 0.5 per particle, layer width 1: n = 3 · 0.5 = 1.5.
  const Direct e = direct(v0, 1.5, d, m);
  const double tol = 1e-12;
  EXPECT_NEAR(out.at(Field::n, 0, 0), e.n, tol);
  EXPECT_NEAR(out.at(Field::n_particles, 0, 0), 3.0, tol);
  EXPECT_NEAR(out.at(Field::ux, 0, 0), e.ux, tol);
  EXPECT_NEAR(out.at(Field::uy, 0, 0), e.uy, tol);
  EXPECT_NEAR(out.at(Field::uz, 0, 0), e.uz, tol);
  EXPECT_NEAR(out.at(Field::T, 0, 0), e.T, tol);
  EXPECT_NEAR(out.at(Field::Pxx, 0, 0), e.P[0][0], tol);
  EXPECT_NEAR(out.at(Field::Pyy, 0, 0), e.P[1][1], tol);
  EXPECT_NEAR(out.at(Field::Pzz, 0, 0), e.P[2][2], tol);
  EXPECT_NEAR(out.at(Field::Pxy, 0, 0), e.P[0][1], tol);
  EXPECT_NEAR(out.at(Field::Pxz, 0, 0), e.P[0][2], tol);
  EXPECT_NEAR(out.at(Field::Pyz, 0, 0), e.P[1][2], tol);
  EXPECT_NEAR(out.at(Field::qx, 0, 0), e.q[0], tol);
  EXPECT_NEAR(out.at(Field::qy, 0, 0), e.q[1], tol);
  EXPECT_NEAR(out.at(Field::qz, 0, 0), e.q[2], tol);
  // One particle at rest relative to its mean: T = 0, q = 0 in layer 1.
  EXPECT_NEAR(out.at(Field::n, 0, 1), 0.5, tol);
  EXPECT_NEAR(out.at(Field::T, 0, 1), 0.0, tol);
  EXPECT_NEAR(out.at(Field::qy, 0, 1), 0.0, tol);
}

// d = 2: T is the trace over two components (n T = (m/2) Σ V², SPEC §2).
TEST(LayerSampler, TwoDimensionalTemperature) {
  LayerSampler s(2, 1.0, 1, 1.0, 2, 1.0);
  s.add(0.0, {1, 0, 0});
  s.add(0.1, {-1, 2, 0});
  s.end_snapshot();
  LayerProfiles out;
  out.resize(1, 1);
  s.end_block(1.0, 0, out);
  const Direct e = direct({{1, 0, 0}, {-1, 2, 0}}, 1.0, 2, 1.0);
  EXPECT_NEAR(out.at(Field::T, 0, 0), e.T, 1e-12);
  EXPECT_NEAR(out.at(Field::T, 0, 0), 1.0, 1e-12);  // u = (0, 1), V = ±(1, −1): ⟨V²⟩ = 2, /d
}

// Collision rate per particle per unit time: each collision counts for both partners, over
// the mean particle number in the layer: 2 · 5 collisions / (duration 2 · 3 particles).
// Accumulators are reset by end_block (the next block starts from zero).
TEST(LayerSampler, CollisionRateAndReset) {
  LayerSampler s(3, 2.0, 2, 1.0, 4, 1.0);
  for (int snap = 0; snap < 3; ++snap) {
    for (int i = 0; i < 3; ++i) s.add(-0.5, {double(i), 0, 0});
    s.add(0.5, {0, 0, 0});
    s.end_snapshot();
  }
  for (int i = 0; i < 5; ++i) s.add_collision(-0.2);
  LayerProfiles out;
  out.resize(2, 2);
  s.end_block(2.0, 0, out);
  EXPECT_NEAR(out.at(Field::coll_rate, 0, 0), 2.0 * 5 / (2.0 * 3), 1e-12);
  EXPECT_EQ(out.at(Field::coll_rate, 0, 1), 0.0);
  EXPECT_EQ(s.snapshots(), 0);
  EXPECT_THROW(s.end_block(1.0, 1, out), std::logic_error);  // no snapshot in the new block
  s.add(0.5, {1, 0, 0});
  s.end_snapshot();
  s.end_block(1.0, 1, out);
  EXPECT_EQ(out.at(Field::n_particles, 1, 0), 0.0);
  EXPECT_EQ(out.at(Field::n_particles, 1, 1), 1.0);
}

// Collisional transfer: a pair whose segment spans two layers equally gives half of dp_x r_y to
// each; per unit volume and time with the particle weight n̄h/N. A DSMC-like transfer (r12
// along y, dp along x) carries its whole dp_x r_y through the y-planes: P_xy is that flux, not
// the symmetrised ½(dp_x r_y + dp_y r_x), and the peculiar q_y loses u_x P^c_xy in full.
TEST(LayerSampler, CollisionalTransferSharedByLength) {
  LayerSampler s(3, 2.0, 2, 1.0, 2, 1.0);
  s.add(-0.5, {0, 0, 0});
  s.add(0.5, {0, 0, 0});
  s.end_snapshot();
  s.add_collisional(-0.5, {0, 1.0, 0}, {2.0, 0, 0}, 0.0);
  LayerProfiles out;
  out.resize(1, 2);
  s.end_block(1.0, 0, out);
  // weight 1 (n̄ h / N = 1), layer width 1, duration 1: Pxy = (dp_x r_y) · ½ per layer.
  EXPECT_NEAR(out.at(Field::Pxy, 0, 0), 1.0, 1e-12);
  EXPECT_NEAR(out.at(Field::Pxy, 0, 1), 1.0, 1e-12);
  // In a layer moving at u_x = 3 the lab-frame energy 3·dp_x of the transfer is convected
  // momentum, not heat: q_y = 3·2·1 − u_x P^c_xy = 0.
  LayerSampler t(3, 2.0, 1, 1.0, 1, 1.0);
  t.add(0.0, {3, 0, 0});
  t.end_snapshot();
  t.add_collisional(-0.25, {0, 0.5, 0}, {2.0, 0, 0}, 3.0 * 2.0);
  out.resize(1, 1);
  t.end_block(1.0, 0, out);
  EXPECT_NEAR(out.at(Field::Pxy, 0, 0), 1.0, 1e-12);  // weight n̄h/N = 2, layer width 2
  EXPECT_NEAR(out.at(Field::qy, 0, 0), 0.0, 1e-12);
}

// DSMC's one-call booking (partners displaced along y) adds exactly the sums of add_collision
// and add_collisional with r12 = (0, dy, 0): within a layer, across layers, beyond a wall.
TEST(LayerSampler, CollisionAlongYEqualsCountAndTransfer) {
  LayerSampler two(3, 3.0, 3, 1.0, 4, 1.0), one(3, 3.0, 3, 1.0, 4, 1.0);
  const double pairs[][2] = {{-1.2, 0.3}, {-1.2, 2.1}, {0.1, 0.4}, {1.4, -1.6}, {0.7, -0.2}};
  for (const auto& [y, dy] : pairs) {
    const Vec3 dp{0.3 - y, 1.1 * dy, -0.7};
    const double dE = 0.25 + y * dy;
    two.add_collision(y);
    two.add_collisional(y, {0.0, dy, 0.0}, dp, dE);
    one.add_collision_along_y(y, dy, dp, dE);
  }
  EXPECT_EQ(one.raw(), two.raw());
  EXPECT_NE(one.raw(), std::vector<double>(one.raw().size(), 0.0));
}

// layer_of clamps positions on or outside the walls into the edge layers.
TEST(LayerSampler, LayerOfClamps) {
  LayerSampler s(3, 15.0, 25, 1.0, 10, 1.0);
  EXPECT_EQ(s.layer_of(-7.5), 0);
  EXPECT_EQ(s.layer_of(-8.0), 0);
  EXPECT_EQ(s.layer_of(7.5), 24);
  EXPECT_EQ(s.layer_of(0.0), 12);
}

// Shares merged with merge_from give the profiles of the same adds made directly (here exactly:
// each layer's sums are sums of the same terms, integers in binary), clear the share, and count
// no snapshot of their own; a share of another geometry is refused.
TEST(LayerSampler, MergedSharesEqualDirectAdds) {
  LayerSampler direct(3, 3.0, 3, 1.0, 4, 1.0), merged(3, 3.0, 3, 1.0, 4, 1.0);
  LayerSampler a(3, 3.0, 3, 1.0, 4, 1.0), b(3, 3.0, 3, 1.0, 4, 1.0);
  const double y[4] = {-1.2, -0.9, 0.3, 1.4};
  for (int i = 0; i < 4; ++i) {
    const Vec3 v{double(i), 1.0 - i, 2.0};
    direct.add(y[i], v);
    (i < 2 ? a : b).add(y[i], v);
  }
  direct.end_snapshot();
  direct.add_collision(-1.0);
  direct.add_collisional(-1.2, {0, 2.5, 0}, {1.0, 0, 0}, 2.0);
  a.add_collision(-1.0);
  b.add_collisional(-1.2, {0, 2.5, 0}, {1.0, 0, 0}, 2.0);
  merged.merge_from(a);
  merged.merge_from(b);
  merged.end_snapshot();
  LayerProfiles p, q;
  p.resize(1, 3), q.resize(1, 3);
  direct.end_block(1.0, 0, p);
  merged.end_block(1.0, 0, q);
  EXPECT_EQ(p.data, q.data);
  EXPECT_EQ(a.snapshots(), 0);
  LayerSampler again(3, 3.0, 3, 1.0, 4, 1.0);
  again.merge_from(a);  // a was cleared by the merge: nothing to add
  again.add(0.0, {0, 0, 0});
  again.end_snapshot();
  again.end_block(1.0, 0, q);
  EXPECT_EQ(q.at(Field::n_particles, 0, 0), 0.0);
  EXPECT_EQ(q.at(Field::n_particles, 0, 1), 1.0);
  LayerSampler other(3, 3.0, 5, 1.0, 4, 1.0);
  EXPECT_THROW(merged.merge_from(other), std::logic_error);
}

// add() of arrays gives the profiles of one add() per particle (equal up to the rounding of
// a different summation order: 1e-13 relative), v⁴ per layer, and clamps like add(); as a
// share it marks its layers for merge_from.
TEST(LayerSampler, ArrayAddEqualsOneByOne) {
  const int L = 5, n = 1001;
  LayerSampler one(3, 3.0, L, 1.0, n, 1.0), arr(3, 3.0, L, 1.0, n, 1.0), run(3, 3.0, L, 1.0, n);
  Rng rng(7);
  std::vector<double> y(n), vx(n), vy(n), vz(n), v4(L, 0.0), v4_one(L, 0.0);
  for (int i = 0; i < n; ++i) {
    y[i] = 3.4 * rng.uniform() - 1.7;  // a few beyond ±h/2 = ±1.5: clamped
    vx[i] = rng.normal() + 1.0, vy[i] = rng.normal(), vz[i] = rng.normal();
    one.add(y[i], {vx[i], vy[i], vz[i]});
    const double v2 = vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
    v4_one[one.layer_of(y[i])] += v2 * v2;
  }
  arr.add(y.data(), vx.data(), vy.data(), vz.data(), n, v4.data());
  run.merge_from(arr);  // arr is a share: its layers are merged, arr is cleared
  one.end_snapshot(), run.end_snapshot();
  LayerProfiles p, q;
  p.resize(1, L), q.resize(1, L);
  one.end_block(1.0, 0, p);
  run.end_block(1.0, 0, q);
  for (std::size_t f = 0; f < p.data.size(); ++f)
    for (std::size_t i = 0; i < p.data[f].size(); ++i)
      EXPECT_NEAR(q.data[f][i], p.data[f][i], 1e-13 * (1.0 + std::abs(p.data[f][i]))) << f;
  for (int k = 0; k < L; ++k) EXPECT_NEAR(v4[k], v4_one[k], 1e-13 * v4_one[k]) << k;
  EXPECT_GT(p.at(Field::n_particles, 0, 0), 0.0);
  EXPECT_GT(p.at(Field::n_particles, 0, L - 1), 0.0);
}
