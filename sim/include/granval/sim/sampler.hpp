// The layer sampler shared by every simulator (SPEC §6): accumulates raw velocity moments of
// the particles in each slab of [−h/2, h/2] at sampling instants, plus collision counts and
// (MD/DEM) collisional momentum and energy transfer, and closes them into one LayerProfiles
// block of n, u, T, P_ij, q_i when a block ends.
#pragma once

#include <cstdint>
#include <vector>

#include "granval/sim/layer_profiles.hpp"
#include "granval/sim/vec.hpp"

namespace granval::sim {

class LayerSampler {
 public:
  // n_mean: mean number density that `particles` simulated particles represent in the slab.
  LayerSampler(int d, double h, int layers, double n_mean, std::int64_t particles, double m = 1.0);

  // Clamped to [0, layers). Inline, without floor (a libm call without SSE4.1) and without a
  // division: this is the hot path of every snapshot and of DSMC's collision sampling.
  int layer_of(double y) const {
    const double x = (y + 0.5 * h_) * per_dy_;
    if (!(x >= 0.0)) return 0;
    return x < static_cast<double>(layers_) ? static_cast<int>(x) : layers_ - 1;
  }
  int layers() const { return layers_; }

  // One snapshot: call add() for every particle, then end_snapshot().
  void add(double y, const Vec3& v) {
    const int k = layer_of(y);
    touch(k);
    add_moments(&slot(k, kCount), v.x, v.y, v.z, norm2(v));
  }
  void end_snapshot() { ++snapshots_; }
  // add() for particles i = 0 … n − 1 given as arrays; with v4, also v4[layer] += |v|⁴ for
  // each (diagnostics). The same sums as n calls of add() up to rounding (the order of
  // summation differs), faster when consecutive particles share a layer: add() then waits for
  // its own previous store to each sum, here four interleaved partial sums break that chain.
  // V: double or float.
  template <class V>
  void add(const double* y, const V* vx, const V* vy, const V* vz, std::int64_t n,
           double* v4 = nullptr);

  // A binary collision at height y (pair midpoint); counts for both partners. weight: how many
  // collisions this one stands for (1 for a counted collision; an estimator that samples
  // collisions, such as LAMMPS's contact census, passes its sampling weight).
  void add_collision(double y, double weight = 1.0) {
    const int k = layer_of(y);
    touch(k);
    slot(k, kColl) += weight;
  }
  // MD/DEM collisional transfer: particle 1 at y1 gives momentum dp and energy dE to particle
  // 2 at y1 + r12.y (r12 = r2 − r1). Adds dp_i r12_i to P_ii, the fluxes through y-planes
  // dp_x r12_y and dp_z r12_y to P_xy and P_yz, ½(dp_x r12_z + dp_z r12_x) to P_xz, and
  // dE r12_j to q_j, shared among the layers the segment crosses in proportion to its length
  // in each.
  // dE is the lab-frame energy carried from 1 to 2, (ΔE2 − ΔE1)/2 for an inelastic pair (the
  // dissipated part is lost at the contact and carries no flux); end_block converts it to the
  // peculiar heat flux by subtracting u_i P^c_ij with the layer's mean velocity.
  // Inline for the common case of both ends in one layer (DSMC books one per collision).
  void add_collisional(double y1, const Vec3& r12, const Vec3& dp, double dE) {
    const int k = layer_of(y1);
    if (k == layer_of(y1 + r12.y))
      add_collisional_to_layer(k, 1.0, r12, dp, dE);
    else
      add_collisional_split(y1, r12, dp, dE);
  }

  // DSMC's booking of one collision, whose partners are displaced along y only: the same
  // sums as add_collision(y1) and add_collisional(y1, {0, dy, 0}, dp, dE), without the terms
  // that vanish and with the layer of y1 computed once.
  void add_collision_along_y(double y1, double dy, const Vec3& dp, double dE) {
    const int k = layer_of(y1);
    touch(k);
    double* a = &slot(k, kCount);
    a[kColl] += 1.0;
    if (k != layer_of(y1 + dy)) {
      add_collisional_split(y1, {0.0, dy, 0.0}, dp, dE);
      return;
    }
    a[kCyy] += dp.y * dy;
    a[kCxy] += dp.x * dy;
    a[kCyz] += dp.z * dy;
    a[kQcy] += dE * dy;
  }

  // Closes the block: duration = simulated time the block covered. Writes block `b` of `out`
  // (which must have been resized) and resets the accumulators.
  void end_block(double duration, int b, LayerProfiles& out);

  std::int64_t snapshots() const { return snapshots_; }

  // Adds the sums of `part` (a sampler of the same geometry that collected a share of the
  // particles or collisions, e.g. one collision cell's on another thread) and clears them; its
  // snapshots are not counted (the share belongs to this sampler's current snapshot). Merging
  // the shares in a fixed order gives sums that do not depend on which thread filled which.
  void merge_from(LayerSampler& part);

  // Raw accumulator state, for checkpoints.
  std::vector<double>& raw() { return acc_; }
  std::int64_t& raw_snapshots() { return snapshots_; }

 private:
  enum Slot : int { kCount, kVx, kVy, kVz, kXX, kYY, kZZ, kXY, kXZ, kYZ, kV2X, kV2Y, kV2Z,
                    kColl, kCxx, kCyy, kCzz, kCxy, kCxz, kCyz, kQcx, kQcy, kQcz, kSlots };
  double& slot(int layer, Slot s) { return acc_[static_cast<std::size_t>(layer) * kSlots + s]; }
  // One particle's snapshot sums into a layer's row a (slots kCount … kV2Z); v2 = |v|².
  static void add_moments(double* a, double x, double y, double z, double v2) {
    a[kCount] += 1.0;
    a[kVx] += x;
    a[kVy] += y;
    a[kVz] += z;
    a[kXX] += x * x;
    a[kYY] += y * y;
    a[kZZ] += z * z;
    a[kXY] += x * y;
    a[kXZ] += x * z;
    a[kYZ] += y * z;
    a[kV2X] += v2 * x;
    a[kV2Y] += v2 * y;
    a[kV2Z] += v2 * z;
  }
  void add_collisional_to_layer(int k, double w, const Vec3& r, const Vec3& dp, double dE) {
    touch(k);
    double* a = &slot(k, kCount);
    a[kCxx] += w * dp.x * r.x;
    a[kCyy] += w * dp.y * r.y;
    a[kCzz] += w * dp.z * r.z;
    // P_xy and P_yz are the fluxes through planes y = const of x and z momentum (dp_x r_y,
    // dp_z r_y), what the balance ∂_y P_iy = 0 of planar flow conserves. For MD, dp ∥ r12 and
    // these equal the symmetric forms; DSMC displaces its partners along y only
    // (r12 = (0, Δy, 0)), where symmetrising would halve them. P_xz has no flux to honour:
    // symmetric.
    a[kCxy] += w * dp.x * r.y;
    a[kCxz] += w * 0.5 * (dp.x * r.z + dp.z * r.x);
    a[kCyz] += w * dp.z * r.y;
    a[kQcx] += w * dE * r.x;
    a[kQcy] += w * dE * r.y;
    a[kQcz] += w * dE * r.z;
  }
  void add_collisional_split(double y1, const Vec3& r12, const Vec3& dp, double dE);
  void touch(int k) {
    if (k < lo_) lo_ = k;
    if (k > hi_) hi_ = k;
  }

  int d_;
  double h_;
  int layers_;
  double dy_;
  double per_dy_;  // layers / h
  double n_mean_;
  std::int64_t particles_;
  double m_;
  std::int64_t snapshots_ = 0;
  std::vector<double> acc_;
  int lo_ = 1 << 30, hi_ = -1;  // the layers added to since the last merge_from (as a part)
  std::vector<int> batch_layer_;    // add(arrays): scratch, the layer of each particle
  std::vector<double> batch_sums_;  // … and the interleaved partial sums
};

}  // namespace granval::sim
