#include "granval/sim/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace granval::sim {

LayerSampler::LayerSampler(int d, double h, int layers, double n_mean, std::int64_t particles,
                           double m)
    : d_(d),
      h_(h),
      layers_(layers),
      dy_(h / layers),
      per_dy_(layers / h),
      n_mean_(n_mean),
      particles_(particles),
      m_(m),
      acc_(static_cast<std::size_t>(layers) * kSlots, 0.0) {
  if (layers < 1) throw std::invalid_argument("sampler: need at least one layer");
  if (particles < 1) throw std::invalid_argument("sampler: need at least one particle");
}

void LayerSampler::merge_from(LayerSampler& part) {
  if (part.layers_ != layers_ || part.h_ != h_)
    throw std::logic_error("sampler: merge_from a sampler of another geometry");
  for (int k = part.lo_; k <= part.hi_; ++k) {
    double* a = &slot(k, kCount);
    double* b = &part.slot(k, kCount);
    for (int s = 0; s < kSlots; ++s) a[s] += b[s], b[s] = 0.0;
    touch(k);
  }
  part.lo_ = 1 << 30, part.hi_ = -1;
}

template <class V>
void LayerSampler::add(const double* y, const V* vx, const V* vy, const V* vz, std::int64_t n,
                       double* v4) {
  if (n <= 0) return;
  batch_layer_.resize(static_cast<std::size_t>(n));
  int lo = layers_, hi = -1;
  for (std::int64_t i = 0; i < n; ++i) {
    const int k = layer_of(y[i]);
    batch_layer_[i] = k;
    lo = std::min(lo, k), hi = std::max(hi, k);
  }
  // Per lane and layer lo … hi, the 13 snapshot sums and |v|⁴ in a row of 16.
  constexpr std::size_t kLanes = 4, kRow = 16;
  constexpr int kV4 = kV2Z + 1;
  static_assert(kV4 < kRow);
  const auto span = static_cast<std::size_t>(hi - lo + 1);
  batch_sums_.assign(kLanes * span * kRow, 0.0);
  for (std::int64_t i = 0; i < n; ++i) {
    const double x = vx[i], yy = vy[i], z = vz[i];  // (from float: exactly)
    const std::size_t lane = static_cast<std::size_t>(i) % kLanes;
    double* a = &batch_sums_[(lane * span + static_cast<std::size_t>(batch_layer_[i] - lo)) * kRow];
#if defined(__SSE2__)
    // The 14 sums as 7 pairs of adjacent slots (Slot's order makes them pairs), each product
    // and sum the same IEEE operation as add_moments' and in the same order per slot: the
    // same sums bit for bit, with half the loads, adds and stores.
    static_assert(kVx == kCount + 1 && kVz == kVy + 1 && kYY == kXX + 1 && kXY == kZZ + 1 &&
                  kYZ == kXZ + 1 && kV2Y == kV2X + 1 && kV4 == kV2Z + 1);
    const __m128d xy = _mm_set_pd(yy, x);   // [x, y] (low, high)
    const __m128d sq = _mm_mul_pd(xy, xy);  // [x², y²]
    const double v2 = (_mm_cvtsd_f64(sq) + _mm_cvtsd_f64(_mm_unpackhi_pd(sq, sq))) + z * z;
    const __m128d vv = _mm_set1_pd(v2);
    auto acc = [a](int s, __m128d p) { _mm_storeu_pd(a + s, _mm_add_pd(_mm_loadu_pd(a + s), p)); };
    acc(kCount, _mm_set_pd(x, 1.0));                            // 1, x
    acc(kVy, _mm_set_pd(z, yy));                                // y, z
    acc(kXX, sq);                                               // x², y²
    acc(kZZ, _mm_mul_pd(_mm_set_pd(x, z), _mm_set_pd(yy, z)));  // z², xy
    acc(kXZ, _mm_mul_pd(xy, _mm_set1_pd(z)));                   // xz, yz
    acc(kV2X, _mm_mul_pd(vv, xy));                              // v²x, v²y
    acc(kV2Z, _mm_mul_pd(vv, _mm_set_pd(v2, z)));               // v²z, v⁴
#else
    const double v2 = x * x + yy * yy + z * z;
    add_moments(a, x, yy, z, v2);
    a[kV4] += v2 * v2;
#endif
  }
  for (int k = lo; k <= hi; ++k) {
    double* a = &slot(k, kCount);
    for (std::size_t l = 0; l < kLanes; ++l) {
      const double* b = &batch_sums_[(l * span + static_cast<std::size_t>(k - lo)) * kRow];
      for (int s = kCount; s <= kV2Z; ++s) a[s] += b[s];
      if (v4) v4[k] += b[kV4];
    }
  }
  touch(lo), touch(hi);
}
template void LayerSampler::add(const double*, const double*, const double*, const double*,
                                std::int64_t, double*);
template void LayerSampler::add(const double*, const float*, const float*, const float*,
                                std::int64_t, double*);

// The segment from y1 to y1 + r12.y crosses layers (sampler.hpp: add_collisional).
void LayerSampler::add_collisional_split(double y1, const Vec3& r12, const Vec3& dp, double dE) {
  const double lo = -0.5 * h_;
  const double ya = std::clamp(std::min(y1, y1 + r12.y), lo, -lo);
  const double yb = std::clamp(std::max(y1, y1 + r12.y), lo, -lo);
  const int ka = layer_of(ya), kb = layer_of(yb);
  if (ka == kb || yb - ya <= 0.0) {
    add_collisional_to_layer(ka, 1.0, r12, dp, dE);
    return;
  }
  // Share among the crossed layers by the length of the segment inside each.
  for (int k = ka; k <= kb; ++k) {
    const double top = std::min(yb, lo + (k + 1) * dy_);
    const double bot = std::max(ya, lo + k * dy_);
    if (top > bot) add_collisional_to_layer(k, (top - bot) / (yb - ya), r12, dp, dE);
  }
}

void LayerSampler::end_block(double duration, int b, LayerProfiles& out) {
  if (snapshots_ < 1) throw std::logic_error("sampler: block closed without snapshots");
  if (duration <= 0.0) throw std::logic_error("sampler: block closed with zero duration");
  const double S = static_cast<double>(snapshots_);
  // One simulated particle stands for n̄ h / N particles per unit cross-section area.
  const double weight = n_mean_ * h_ / static_cast<double>(particles_);
  for (int k = 0; k < layers_; ++k) {
    const double* a = &slot(k, kCount);
    const double C = a[kCount];
    const double n = C / S * weight / dy_;
    out.at(Field::n, b, k) = n;
    out.at(Field::n_particles, b, k) = C / S;
    // Collisional transfer per unit volume and time (zero for DSMC).
    const double cnorm = weight / (dy_ * duration);
    double P[6] = {a[kCxx] * cnorm, a[kCyy] * cnorm, a[kCzz] * cnorm,
                   a[kCxy] * cnorm, a[kCxz] * cnorm, a[kCyz] * cnorm};
    double q[3] = {a[kQcx] * cnorm, a[kQcy] * cnorm, a[kQcz] * cnorm};
    double T = 0.0, ux = 0.0, uy = 0.0, uz = 0.0;
    if (C > 0) {
      ux = a[kVx] / C, uy = a[kVy] / C, uz = a[kVz] / C;
      const double xx = a[kXX] / C, yy = a[kYY] / C, zz = a[kZZ] / C;
      const double xy = a[kXY] / C, xz = a[kXZ] / C, yz = a[kYZ] / C;
      const double kin[6] = {n * m_ * (xx - ux * ux), n * m_ * (yy - uy * uy),
                             n * m_ * (zz - uz * uz), n * m_ * (xy - ux * uy),
                             n * m_ * (xz - ux * uz), n * m_ * (yz - uy * uz)};
      T = (kin[0] + kin[1] + kin[2]) / (d_ * n);
      // Collisional energy is accumulated in the lab frame (sampler.hpp); the peculiar heat
      // flux of SPEC §2 is q_j = (lab flux)_j − u_i P^c_ij, since a transfer of energy X and
      // momentum dp in the lab frame carries X − u·dp relative to the local flow.
      const double Pc[3][3] = {{P[0], P[3], P[4]}, {P[3], P[1], P[5]}, {P[4], P[5], P[2]}};
      for (int j = 0; j < 3; ++j) q[j] -= ux * Pc[0][j] + uy * Pc[1][j] + uz * Pc[2][j];
      for (int i = 0; i < 6; ++i) P[i] += kin[i];
      // SPEC §2: q = (m/2) n ⟨V² V⟩ with V = v − u, expanded in raw moments:
      // ⟨V²V_i⟩ = ⟨v²v_i⟩ − u_i⟨v²⟩ − 2 u_j⟨v_j v_i⟩ + 2 u_i u².
      const double v2 = xx + yy + zz, u2 = ux * ux + uy * uy + uz * uz;
      const double u[3] = {ux, uy, uz};
      const double M[3][3] = {{xx, xy, xz}, {xy, yy, yz}, {xz, yz, zz}};
      const double v2v[3] = {a[kV2X] / C, a[kV2Y] / C, a[kV2Z] / C};
      for (int i = 0; i < 3; ++i) {
        const double uM = u[0] * M[0][i] + u[1] * M[1][i] + u[2] * M[2][i];
        q[i] += 0.5 * m_ * n * (v2v[i] - u[i] * v2 - 2.0 * uM + 2.0 * u[i] * u2);
      }
    }
    out.at(Field::ux, b, k) = ux;
    out.at(Field::uy, b, k) = uy;
    out.at(Field::uz, b, k) = uz;
    out.at(Field::T, b, k) = T;
    out.at(Field::Pxx, b, k) = P[0];
    out.at(Field::Pyy, b, k) = P[1];
    out.at(Field::Pzz, b, k) = P[2];
    out.at(Field::Pxy, b, k) = P[3];
    out.at(Field::Pxz, b, k) = P[4];
    out.at(Field::Pyz, b, k) = P[5];
    out.at(Field::qx, b, k) = q[0];
    out.at(Field::qy, b, k) = q[1];
    out.at(Field::qz, b, k) = q[2];
    // Each collision involves two particles; C/S particles live in the layer on average.
    out.at(Field::coll_rate, b, k) = C > 0 ? 2.0 * a[kColl] / (duration * C / S) : 0.0;
  }
  std::fill(acc_.begin(), acc_.end(), 0.0);
  snapshots_ = 0;
  lo_ = 1 << 30, hi_ = -1;
}

}  // namespace granval::sim
