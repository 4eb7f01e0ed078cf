// The EDMD event engine (see edmd.hpp for the scheme and sim/edmd/README.md for the physics):
// construction, the event loop and its handlers, prediction, the calendar. Initial states,
// the checkpoint state and diagnostics are in edmd_state.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "granval/sim/edmd.hpp"

namespace granval::sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

EdmdSystem::EdmdSystem(const EdmdConfig& cfg, std::vector<Vec3> r, std::vector<Vec3> v, Rng* rng)
    : cfg_(cfg), rng_(rng) {
  if (r.size() != v.size()) throw std::invalid_argument("edmd: positions and velocities differ");
  const std::size_t N = r.size();
  init_grid(N, &v, nullptr);
  for (std::size_t i = 0; i < N; ++i) {
    Particle& q = p_[i];
    q.r = r[i];
    q.v = v[i];
    if (cfg.d == 2) q.r.z = q.v.z = 0.0;
    double* x = &q.r.x;
    for (int a = 0; a < cfg.d; ++a) {
      const bool periodic = a != 1 || !cfg.walls;
      if (periodic) {
        x[a] -= L_[a] * std::floor((x[a] - lo_[a]) / L_[a]);
      } else if (x[a] < lo_[a] || x[a] > lo_[a] + L_[a]) {
        throw std::invalid_argument("edmd: particle " + std::to_string(i) + " outside the walls");
      }
      cold_[i].c[a] =
          std::clamp(static_cast<int>(std::floor((x[a] - lo_[a]) / w_[a])), 0, nc_[a] - 1);
    }
    cell_insert(static_cast<int>(i));
  }
  relabel();  // first, so that the overlap check reads neighbours close in memory
  if (max_overlap() > 1e-12 * cfg.sigma)
    throw std::invalid_argument("edmd: initial configuration has overlapping particles");
  predict_all();
}

EdmdSystem::EdmdSystem(const EdmdConfig& cfg, const EdmdState& st, Rng* rng)
    : cfg_(cfg), rng_(rng) {
  const std::size_t N = st.r.size();
  if (st.v.size() != N || st.count.size() != N || st.cell.size() != 3 * N || st.t_last.size() != N)
    throw std::invalid_argument("edmd: inconsistent state arrays");
  init_grid(N, nullptr, st.grid.data());
  now_ = st.now;
  for (std::size_t i = 0; i < N; ++i) {
    p_[i].r = st.r[i];
    p_[i].v = st.v[i];
    p_[i].t = now_;
    p_[i].count = static_cast<std::uint32_t>(st.count[i]);
    for (int a = 0; a < 3; ++a) {
      const auto c = st.cell[3 * i + a];
      if (c < 0 || c >= nc_[a]) throw std::invalid_argument("edmd: state has a cell off the grid");
      cold_[i].c[a] = static_cast<int>(c);
    }
    cold_[i].t_last = st.t_last[i];
    cell_insert(static_cast<int>(i));
  }
  // Epochs completed: those that ended before now_ (as run_until counts them).
  if (lees_edwards()) {
    le_epoch_ = std::max<std::int64_t>(
        0, static_cast<std::int64_t>(now_ * std::abs(cfg_.shear) / w_[0]) - 1);
    while (le_time(le_epoch_ + 1) < now_) ++le_epoch_;
  }
  sort_particles();
  cnt_ = st.counters;
}

void EdmdSystem::init_grid(std::size_t N, const std::vector<Vec3>* v, const int* nc) {
  const EdmdConfig& cfg = cfg_;
  if (cfg.d != 2 && cfg.d != 3) throw std::invalid_argument("edmd: d must be 2 or 3");
  if (!(cfg.alpha > 0.0 && cfg.alpha <= 1.0))
    throw std::invalid_argument("edmd: alpha = " + std::to_string(cfg.alpha) +
                                ", expected 0 < alpha <= 1");
  if (cfg.walls && rng_ == nullptr) throw std::invalid_argument("edmd: walls need an Rng");
  if (!std::isfinite(cfg.shear) || (cfg.walls && cfg.shear != 0.0))
    throw std::invalid_argument("edmd: a Lees–Edwards shear needs walls = false");
  if (N > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("edmd: N = " + std::to_string(N) +
                                " exceeds the engine's int particle index");
  L_[0] = cfg.Lx;
  L_[1] = cfg.Ly;
  L_[2] = cfg.d == 3 ? cfg.Lz : 1.0;
  lo_[0] = 0.0;
  lo_[1] = -0.5 * cfg.Ly;
  lo_[2] = 0.0;
  // Cell size: aim at `cell_occupancy` particles per cell, never below σ (so that contacts
  // are between neighbouring cells), at least 3 cells along each periodic axis (so that the
  // 3^d neighbour cells are distinct and the minimum image is unique). Shape: widths in
  // proportion to the mean |v_a| of the initial velocities (at most 4:1 to their geometric
  // mean), which minimises the crossings Σ_a ⟨|v_a|⟩/w_a at fixed cell volume; between the
  // walls of a sheared case the cells are longer along the flow.
  double vol = L_[0] * L_[1] * (cfg.d == 3 ? L_[2] : 1.0);
  const double n = N > 0 ? static_cast<double>(N) / vol : 1.0;
  const double w_target =
      std::max(cfg.sigma, std::pow(std::max(cfg.cell_occupancy, 1e-3) / n, 1.0 / cfg.d));
  double shape[3] = {1.0, 1.0, 1.0};
  if (v != nullptr && !v->empty()) {
    double m[3] = {0.0, 0.0, 0.0};
    for (const Vec3& u : *v) {
      m[0] += std::abs(u.x);
      m[1] += std::abs(u.y);
      m[2] += std::abs(u.z);
    }
    double log_mean = 0.0;
    for (int a = 0; a < cfg.d; ++a) log_mean += std::log(std::max(m[a], 1e-300)) / cfg.d;
    for (int a = 0; a < cfg.d; ++a) {
      const double f = m[a] / std::exp(log_mean);
      shape[a] = std::isfinite(f) ? std::clamp(f, 0.25, 4.0) : 1.0;
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (a == 2 && cfg.d == 2) {
      nc_[a] = 1;
      w_[a] = 1.0;
      continue;
    }
    const bool periodic = a != 1 || !cfg.walls;
    const int n_max = static_cast<int>(std::floor(L_[a] / cfg.sigma));
    if (periodic && n_max < 3)
      throw std::invalid_argument("edmd: box side " + std::to_string(L_[a]) +
                                  " is shorter than 3 sigma = " + std::to_string(3 * cfg.sigma));
    int na = 0;
    if (nc != nullptr) {  // the grid of a saved state
      na = nc[a];
      if (na < (periodic ? 3 : 1) || na > std::max(n_max, 1))
        throw std::invalid_argument("edmd: state has an invalid cell grid");
    } else {
      na = std::clamp(static_cast<int>(std::floor(L_[a] / (w_target * shape[a]))), 1,
                      std::max(n_max, 1));
      if (periodic) na = std::max(na, 3);
    }
    nc_[a] = na;
    w_[a] = L_[a] / nc_[a];
  }
  stride_[0] = nc_[1] * nc_[2];
  stride_[1] = nc_[2];
  stride_[2] = 1;
  // One more list than cells: the last stays empty and stands in for a missing neighbour.
  empty_cell_ = nc_[0] * nc_[1] * nc_[2];
  head_.assign(static_cast<std::size_t>(empty_cell_) + 1, -1);
  init_neighbours();
  p_.resize(N);
  cold_.resize(N);
}

void EdmdSystem::sort_particles() {
  relabel();
  predict_all();
}

void EdmdSystem::relabel() {
  const int N = static_cast<int>(p_.size());
  for (int i = 0; i < N; ++i) advance(i, now_);
  std::vector<int> order(N);
  for (int i = 0; i < N; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return cell_of(a) < cell_of(b); });
  std::vector<Particle> p(N);
  std::vector<Cold> cold(N);
  for (int k = 0; k < N; ++k) {
    p[k] = p_[order[k]];
    cold[k] = cold_[order[k]];
  }
  p_.swap(p);
  cold_.swap(cold);
  std::fill(head_.begin(), head_.end(), -1);
  for (int i = N - 1; i >= 0; --i) cell_insert(i);  // lists in increasing index order
}

void EdmdSystem::predict_all() {
  const int N = static_cast<int>(p_.size());
  s_.assign(N, Sched{});
  for (int i = 0; i < N; ++i) {
    scan_full(i);
    face_times(i);
    next_event(i);
  }
  q_reset();
  ++cnt_.sorts;
}

// ---- the event loop -----------------------------------------------------------------------

void EdmdSystem::run_until(double t) {
  for (;;) {
    const int i = q_top();
    const double te = i >= 0 ? s_[i].ev.t : kInf;
    if (lees_edwards() && le_time(le_epoch_ + 1) <= te && le_time(le_epoch_ + 1) < t) {
      on_shift();
      continue;
    }
    if (i < 0 || !(te < t)) break;
    switch (s_[i].ev.kind()) {
      case EdmdEventKind::collision:
        on_collision(i);
        break;
      case EdmdEventKind::cell_crossing:
        on_cell_crossing(i);
        break;
      case EdmdEventKind::wall:
        on_wall(i);
        break;
      case EdmdEventKind::none:
        throw std::logic_error("edmd: event of kind none scheduled");
    }
  }
  now_ = std::max(now_, t);
  for (std::size_t i = 0; i < p_.size(); ++i) advance(static_cast<int>(i), now_);
#ifndef NDEBUG
  // Debug builds: no pair may overlap beyond round-off at any synchronisation instant.
  if (const double ov = max_overlap(); ov > 1e-9 * cfg_.sigma)
    throw std::logic_error("edmd: overlap " + std::to_string(ov / cfg_.sigma) +
                           " sigma at t = " + std::to_string(now_));
#endif
}

void EdmdSystem::on_collision(int i) {
  const Event e = s_[i].ev;
  const int j = e.code;
  now_ = e.t;
  if (p_[j].count != e.partner_count) {  // j has changed course since the prediction
    ++cnt_.stale;
    predict_full(i);
    return;
  }
  advance(i, now_);
  advance(j, now_);
  Particle& a = p_[i];
  Particle& b = p_[j];
  double dvx = 0.0;  // x velocity of the image of j that i meets, relative to j
  const Vec3 r12 = min_image(b.r - a.r, &dvx);
  const Vec3 n = r12 * (1.0 / norm(r12));  // σ̂, from 1 (= i) to 2 (= j)
  const Vec3 vb = b.v + Vec3{dvx, 0.0, 0.0};
  const double gn = dot(n, a.v - vb);  // σ̂·g > 0 for an approaching pair (SPEC §1)
  if (gn > 0.0) {
    double alpha = cfg_.alpha;
    if (cfg_.tc_model && alpha < 1.0 &&
        (now_ - cold_[i].t_last < cfg_.t_c || now_ - cold_[j].t_last < cfg_.t_c)) {
      alpha = 1.0;  // TC model: recently collided partners collide elastically
      ++cnt_.tc_activations;
    }
    // SPEC §1: v1' = v1 − ½(1+α)(σ̂·g)σ̂, v2' = v2 + ½(1+α)(σ̂·g)σ̂.
    const Vec3 dv = n * (0.5 * (1.0 + alpha) * gn);
    const double e1 = norm2(a.v), e2 = norm2(vb);  // both in the frame of i's box
    a.v -= dv;
    b.v += dv;
    cnt_.energy_lost += 0.25 * (1.0 - alpha * alpha) * gn * gn;  // m = 1, SPEC §1 rule
    if (sampler_) {
      // Momentum dp = m Δv2 goes from 1 to 2 across r12; energy (ΔE2 − ΔE1)/2 likewise (the
      // dissipated energy is lost at the midpoint and carries no flux). See sampler.hpp.
      const double dE = 0.25 * ((norm2(vb + dv) - e2) - (norm2(a.v) - e1));
      sampler_->add_collision(a.r.y + 0.5 * r12.y);
      sampler_->add_collisional(a.r.y, r12, dv, dE);
    }
    cold_[i].t_last = cold_[j].t_last = now_;
    ++cnt_.collisions;
  }
  ++a.count;
  ++b.count;
  predict_full(i);
  predict_full(j);
}

void EdmdSystem::on_cell_crossing(int i) {
  const Event e = s_[i].ev;
  now_ = e.t;
  advance(i, now_);
  const int k = -1 - e.code;  // 2·axis + (dir > 0)
  const int axis = k >> 1;
  const int up = k & 1;  // arithmetic, not branches, on the random direction
  const int dir = 2 * up - 1;
  Particle& q = p_[i];
  cell_remove(i);
  int c = cold_[i].c[axis] + dir;
  const bool wrap = c == nc_[axis] || c < 0;
  if (c == nc_[axis]) c = 0;  // periodic wrap
  if (c < 0) c = nc_[axis] - 1;
  cold_[i].c[axis] = c;
  // Put the particle exactly on the face it crossed (removes round-off drift from the cells).
  (&q.r.x)[axis] = lo_[axis] + (c + 1 - up) * w_[axis];
  if (axis == 1 && wrap && lees_edwards()) {
    // Through the Lees–Edwards seam: the particle comes back as the image it has become,
    // displaced along x and moving at ∓shear relative to the one it was (SPEC §1's USF).
    q.r.x -= dir * le_offset();
    q.r.x -= L_[0] * std::floor(q.r.x / L_[0]);
    if (q.r.x >= L_[0]) q.r.x = 0.0;  // round-off
    q.v.x -= dir * cfg_.shear;
    cold_[i].c[0] = std::clamp(static_cast<int>(std::floor(q.r.x / w_[0])), 0, nc_[0] - 1);
    cell_insert(i);
    ++q.count;
    ++cnt_.crossings;
    predict_full(i);
    return;
  }
  // The flight goes on: only the face time along `axis` changes (one cell width later).
  const double face = lo_[axis] + (c + up) * w_[axis];
  s_[i].t_face[axis] = std::max(now_, now_ + (face - (&q.r.x)[axis]) / (&q.v.x)[axis]);
  cell_insert(i);
  ++cnt_.crossings;
  predict_after_crossing(i, axis, dir);
}

void EdmdSystem::on_wall(int i) {
  const Event e = s_[i].ev;
  now_ = e.t;
  advance(i, now_);
  Particle& q = p_[i];
  const bool upper = e.code == wall_code(1);
  q.r.y = upper ? lo_[1] + L_[1] : lo_[1];  // centre on the wall (SPEC §1 walls at ±h/2)
  q.v = upper ? cfg_.wall_hi.reflect(q.v, *rng_, tally_hi_)
              : cfg_.wall_lo.reflect(q.v, *rng_, tally_lo_);
  ++q.count;
  ++cnt_.wall_hits;
  predict_full(i);
}

// ---- prediction ---------------------------------------------------------------------------

Vec3 EdmdSystem::min_image(Vec3 dr, double* dvx) const {
  if (dvx) *dvx = 0.0;
  if (lees_edwards() && std::abs(dr.y) > 0.5 * L_[1]) {
    // j's image across the seam: above (n = +1) when j is far below i, else below.
    const double n = dr.y < 0.0 ? 1.0 : -1.0;
    dr.y += n * L_[1];
    dr.x += n * le_offset();
    dr.x -= L_[0] * std::round(dr.x / L_[0]);
    if (dvx) *dvx = n * cfg_.shear;
  }
  if (dr.x > 0.5 * L_[0])
    dr.x -= L_[0];
  else if (dr.x < -0.5 * L_[0])
    dr.x += L_[0];
  if (!cfg_.walls && !lees_edwards()) {
    if (dr.y > 0.5 * L_[1])
      dr.y -= L_[1];
    else if (dr.y < -0.5 * L_[1])
      dr.y += L_[1];
  }
  if (cfg_.d == 3) {
    if (dr.z > 0.5 * L_[2])
      dr.z -= L_[2];
    else if (dr.z < -0.5 * L_[2])
      dr.z += L_[2];
  }
  return dr;
}

double EdmdSystem::pair_time(const Vec3& ri, const Vec3& vi, int j, const Vec3& s) const {
  const Particle& b = p_[j];
  const Vec3 dv = b.v - vi;
  const Vec3 dr = ((b.r + b.v * (now_ - b.t)) - ri) + s;
  const double bb = dot(dr, dv);
  const double s2 = cfg_.sigma * cfg_.sigma;
  const double dr2 = norm2(dr) - s2;
  const double dv2 = norm2(dv);
  const double disc = bb * bb - dv2 * dr2;
  // Receding (bb ≥ 0) is as likely as not, but a pair that approaches and does not miss
  // (disc ≥ 0) is rare: one branch on both, through min(−bb, disc) ≥ 0, is predicted well
  // where a branch on bb was mispredicted often (callgrind --branch-sim, bench/RESULTS.md).
  // (bb = 0 passes min(−bb, disc) ≥ 0 and is receding: a rare, well-predicted test.)
  if (!(std::min(-bb, disc) >= 0.0) || bb == 0.0) return kInf;  // receding or missing
  if (dr2 <= 0.0) return now_;  // in contact (round-off) and approaching: collide now
  return now_ + dr2 / (-bb + std::sqrt(disc));  // smaller root, cancellation-free form
}

void EdmdSystem::init_neighbours() {
  // The image shift makes r_j + shift − r_i the separation across the periodic boundary: a
  // contact needs adjacent cells (cells ≥ σ), and with ≥ 3 cells per periodic axis the
  // 3^d neighbour cells are distinct, so the cell offset fixes the image. A missing neighbour
  // (beyond a wall; z ± 1 in d = 2) gets kNoCell, which makes the summed index negative.
  for (int a = 0; a < 3; ++a) {
    const bool periodic = a != 1 || !cfg_.walls;
    nbr_[a].assign(static_cast<std::size_t>(nc_[a]), AxisNeighbours{});
    for (int c = 0; c < nc_[a]; ++c) {
      AxisNeighbours& n = nbr_[a][c];
      for (int d = -1; d <= 1; ++d) {
        int cc = c + d;
        double s = 0.0;
        bool missing = a >= cfg_.d && d != 0;
        if (cc < 0) {
          cc += nc_[a];
          s = -L_[a];
          missing = missing || !periodic;
        } else if (cc >= nc_[a]) {
          cc -= nc_[a];
          s = L_[a];
          missing = missing || !periodic;
        }
        n.idx[d + 1] = missing ? kNoCell : cc * stride_[a];
        n.shift[d + 1] = s;
      }
    }
  }
}

void EdmdSystem::scan_cell(int i, int cell, const Vec3& ri, const Vec3& vi, const Vec3& s,
                           Event& best) const {
  if (cell < 0) return;  // no such neighbour
  for (int j = head_[cell]; j >= 0; j = p_[j].next) {
    if (j == i) continue;
    const double t = pair_time(ri, vi, j, s);
    if (t < best.t) best = {t, j, p_[j].count};
  }
}

void EdmdSystem::scan_full(int i) {
  Event best;
  const int* c = cold_[i].c;
  const Vec3 ri = p_[i].r + p_[i].v * (now_ - p_[i].t);
  const Vec3 vi = p_[i].v;
  const AxisNeighbours& nx = nbr_[0][c[0]];
  const AxisNeighbours& ny = nbr_[1][c[1]];
  const AxisNeighbours& nz = nbr_[2][c[2]];
  // Gather the non-empty cells first, then test their particles: whether a cell is empty is
  // a coin toss at the occupancies used (70% empty at 0.35), and a mispredicted branch per
  // cell cost more than the gathering (callgrind --branch-sim, bench/RESULTS.md).
  int first[27];
  std::uint8_t slot[27];  // a | b << 2 | e << 4: which neighbour, for the image shift
  int n = 0;
  const auto test_gathered = [&] {
    for (int k = 0; k < n; ++k) {
      const Vec3 s{nx.shift[slot[k] & 3], ny.shift[(slot[k] >> 2) & 3], nz.shift[slot[k] >> 4]};
      for (int j = first[k]; j >= 0; j = p_[j].next) {
        if (j == i) continue;
        const double t = pair_time(ri, vi, j, s);
        if (t < best.t) best = {t, j, p_[j].count};
      }
    }
    n = 0;
  };
  for (int b = 0; b < 3; ++b) {
    if (ny.shift[b] != 0.0 && lees_edwards()) {  // across the seam: the sliding images
      test_gathered();                           // (keeps the order of the tests)
      scan_seam(i, ny.shift[b] > 0.0 ? 1 : -1, ny.idx[b] / stride_[1], ri, vi, best);
      continue;
    }
    for (int a = 0; a < 3; ++a)
      for (int e = 0; e < 3; ++e) {
        const int h = head_[live_cell(nx.idx[a] + ny.idx[b] + nz.idx[e])];
        first[n] = h;
        slot[n] = static_cast<std::uint8_t>(a | b << 2 | e << 4);
        n += h >= 0;
      }
  }
  test_gathered();
  s_[i].cand = best;
}

// ---- Lees–Edwards -------------------------------------------------------------------------

double EdmdSystem::le_offset() const {
  const double x = cfg_.shear * now_;
  const double d = x - L_[0] * std::floor(x / L_[0]);
  return d < L_[0] ? d : 0.0;
}

void EdmdSystem::scan_seam(int i, int n, int cy, const Vec3& ri, const Vec3& vi,
                           Event& best) const {
  // Image n of the row cy (n = +1: the image above, displaced by +δ = le_offset() along x and
  // moving at +shear; n = −1 below, −δ, −shear). In epoch k the shear has moved the image
  // above by s·[k, k+1) cell widths (s the sign of the shear), so the image of column cj spans
  // columns cj + m k + [0, 2) with m = n s (cj − m k − [1, 0) for m = −1): contact with a
  // particle of column ci (reach ±1 cell, cells ≥ σ) needs cj + m k within ci − 2 … ci + 2.
  const int nx = nc_[0];
  const int ci = cold_[i].c[0];
  const int m = n * (cfg_.shear > 0.0 ? 1 : -1);
  const int shift = static_cast<int>((m * le_epoch_) % nx);
  const double delta = n * le_offset();
  const Vec3 vi_rel{vi.x - n * cfg_.shear, vi.y, vi.z};  // i against the image's motion
  const AxisNeighbours& nz = nbr_[2][cold_[i].c[2]];
  for (int o = -2; o <= 2; ++o) {
    const int cu = ci + o - shift;  // unwrapped column index of the image cell
    const int cj = ((cu % nx) + nx) % nx;
    // The image's x shift: n δ plus the multiple of Lx that puts column cj near ci + o.
    const double sx = delta + L_[0] * std::round(((ci + o - cj) * w_[0] - delta) / L_[0]);
    for (int e = 0; e < 3; ++e)
      scan_cell(i, cj * stride_[0] + cy * stride_[1] + nz.idx[e], ri, vi_rel,
                Vec3{sx, n * L_[1], nz.shift[e]}, best);
  }
}

void EdmdSystem::on_shift() {
  // The images have slid by one more cell width: every seam-row particle looks again.
  now_ = le_time(++le_epoch_);
  for (int cy : {0, nc_[1] - 1})
    for (int cx = 0; cx < nc_[0]; ++cx)
      for (int cz = 0; cz < nc_[2]; ++cz)
        for (int j = head_[cx * stride_[0] + cy * stride_[1] + cz]; j >= 0; j = p_[j].next)
          predict_full(j);
}

void EdmdSystem::scan_layer(int i, int axis, int base, double shift) {
  // The 3×3 layer of cells at cell-index offset `base` along `axis`, across the other axes
  // u < w; non-empty cells gathered first, as in scan_full. The axis is a run-time argument:
  // the axis of the next crossing is random, and a branch on it was mispredicted often.
  const int u = static_cast<int>(axis == 0), w = 2 - static_cast<int>(axis == 2);
  const int* c = cold_[i].c;
  const AxisNeighbours& nu = nbr_[u][c[u]];
  const AxisNeighbours& nw = nbr_[w][c[w]];
  int first[9];
  std::uint8_t slot[9];  // a | b << 2
  int n = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const int h = head_[live_cell(base + nu.idx[a] + nw.idx[b])];
      first[n] = h;
      slot[n] = static_cast<std::uint8_t>(a | b << 2);
      n += h >= 0;
    }
  if (n == 0) return;
  const Vec3 ri = p_[i].r + p_[i].v * (now_ - p_[i].t);
  const Vec3 vi = p_[i].v;
  Event& best = s_[i].cand;
  for (int k = 0; k < n; ++k) {
    Vec3 s;
    (&s.x)[axis] = shift;
    (&s.x)[u] = nu.shift[slot[k] & 3];
    (&s.x)[w] = nw.shift[slot[k] >> 2];
    for (int j = first[k]; j >= 0; j = p_[j].next) {
      const double t = pair_time(ri, vi, j, s);
      if (t < best.t) best = {t, j, p_[j].count};
    }
  }
}

void EdmdSystem::predict_after_crossing(int i, int axis, int dir) {
  const Event& best = s_[i].cand;
  if ((best.code >= 0 && p_[best.code].count != best.partner_count) ||
      (lees_edwards() && seam_row(i))) {
    // The cached candidate is stale (the runner-up may be anywhere), or i is in a seam row,
    // whose neighbourhood across the seam is not a layer of the previous one.
    predict_full(i);
    return;
  }
  // Only the layer of cells that just came into the neighbourhood can hold new partners (it
  // cannot hold i itself); beyond a wall there is none.
  const AxisNeighbours& na = nbr_[axis][cold_[i].c[axis]];
  const int base = na.idx[dir + 1];
  if (base >= 0) {
    scan_layer(i, axis, base, na.shift[dir + 1]);
  }
  schedule(i);
}

void EdmdSystem::face_times(int i) {
  const Particle& q = p_[i];
  const double* r = &q.r.x;
  const double* v = &q.v.x;
  const int* c = cold_[i].c;
  double* t_face = s_[i].t_face;
  for (int a = 0; a < 3; ++a) {
    if (a >= cfg_.d || v[a] == 0.0) {
      t_face[a] = kInf;
      continue;
    }
    const int dir = v[a] > 0.0 ? 1 : 0;
    const double face = lo_[a] + (c[a] + dir) * w_[a];
    t_face[a] = std::max(now_, q.t + (face - r[a]) / v[a]);
  }
}

inline void EdmdSystem::next_event(int i) {
  Sched& sc = s_[i];
  // The earliest face (the first axis on a tie), found by arithmetic on comparisons: which
  // axis comes first, and in which direction, is random, and branches on them were
  // mispredicted often. A collision wins only if earlier.
  const double* tf = sc.t_face;
  const double t01 = std::min(tf[0], tf[1]);  // tf[1] only if earlier
  const int a01 = static_cast<int>(tf[1] < tf[0]);
  const int a2 = static_cast<int>(tf[2] < t01);
  const int a = a01 + a2 * (2 - a01);
  const double t = std::min(t01, tf[2]);
  if (t < sc.cand.t) {
    const int up = static_cast<int>((&p_[i].v.x)[a] > 0.0);
    const bool wall = (a == 1) & cfg_.walls & (cold_[i].c[1] == up * (nc_[1] - 1));
    sc.ev = Event{t, wall ? wall_code(up) : crossing_code(a, up), 0};
  } else {
    sc.ev = sc.cand;
  }
}

inline void EdmdSystem::schedule(int i) {
  q_remove(i);
  next_event(i);
  q_insert(i);
}

// ---- cells --------------------------------------------------------------------------------

void EdmdSystem::cell_insert(int i) {
  const int c = cell_of(i);
  p_[i].next = head_[c];
  head_[c] = i;
}

void EdmdSystem::cell_remove(int i) {
  // Singly linked: cells hold ~1 particle, so finding the predecessor is cheaper than keeping
  // (and updating) a backward link in another particle's record.
  int* link = &head_[cell_of(i)];
  while (*link != i) link = &p_[*link].next;
  *link = p_[i].next;
  p_[i].next = -1;
}

// ---- event calendar -----------------------------------------------------------------------

void EdmdSystem::q_reset() {
  // Bucket width: the window (nb_ buckets, about one per particle) is kWindow times the time
  // by which half of the pending events fall due.
  const int N = static_cast<int>(p_.size());
  scratch_.clear();
  for (int i = 0; i < N; ++i)
    if (s_[i].ev.t < kInf) scratch_.push_back(s_[i].ev.t);
  nb_ = std::max(1, static_cast<int>(kBucketsPerEvent * static_cast<double>(N)));
  inv_bw_ = 1.0;
  if (!scratch_.empty()) {
    const double t_min = *std::min_element(scratch_.begin(), scratch_.end());
    const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    double span = kWindow * (*mid - t_min);
    if (!(span > 0.0)) span = *std::max_element(scratch_.begin(), scratch_.end()) - t_min;
    if (span > 0.0 && std::isfinite(nb_ / span)) inv_bw_ = nb_ / span;
  }
  bucket_.assign(static_cast<std::size_t>(nb_), -1);
  qnext_.assign(static_cast<std::size_t>(N), -1);
  cur_.clear();
  ov_.clear();
  ov_.reserve(static_cast<std::size_t>(N));  // all N are there when a window is exhausted
  for (int i = 0; i < N; ++i) q_push_overflow(i);
  q_new_window();
}

void EdmdSystem::q_push_overflow(int i) {
  s_[i].ov_pos = static_cast<int>(ov_.size());
  ov_.push_back(i);
}

void EdmdSystem::q_new_window() {
  // All pending events are in the overflow: start the window at the earliest one and
  // distribute them (those beyond the new window stay in the overflow). Two sweeps of the
  // array whose reads of the events' times are independent misses, which overlap; the links
  // of the former overflow list made them a chain, 13% of the time at N = 10⁶
  // (bench/RESULTS.md).
  double t_min = kInf;
  for (const int i : ov_) t_min = std::min(t_min, s_[i].ev.t);
  if (!(t_min < kInf)) {  // nothing finite pending: the calendar is empty; a finite event
    t0_ = now_;           // queued later goes to cur_ (slot < nb_ ≤ cur_bucket_) or to
    cur_bucket_ = nb_;    // the overflow, and q_top opens a new window
    return;
  }
  t0_ = t_min;
  cur_bucket_ = 0;
  std::size_t kept = 0;  // compacted in place, in order
  for (std::size_t k = 0; k < ov_.size(); ++k) {
    const int i = ov_[k];
    if (q_slot(s_[i].ev.t) < static_cast<double>(nb_)) {
      q_insert(i);  // into the window: a bucket or cur_, not the overflow
    } else {
      s_[i].ov_pos = static_cast<int>(kept);
      ov_[kept++] = i;
    }
  }
  ov_.resize(kept);
}

inline void EdmdSystem::q_insert(int i) {
  // The bucket index is non-decreasing in t, so every event in a later bucket is later than
  // every event in cur_, and events of equal time share a bucket.
  const double t = s_[i].ev.t;
  const double x = q_slot(t);
  if (x < static_cast<double>(nb_)) {
    const int b = static_cast<int>(x);
    if (b <= cur_bucket_) {
      cur_push(t, i);
    } else {
      // Singly linked: no write to the record of the particle already there (a cache miss
      // and, whether the bucket was empty, a mispredicted branch, at almost every event).
      qnext_[i] = bucket_[b];
      bucket_[b] = i;
    }
  } else {
    q_push_overflow(i);
  }
}

inline void EdmdSystem::q_remove(int i) {
  Sched& sc = s_[i];
  const double x = q_slot(sc.ev.t);
  const bool listed = !(x < static_cast<double>(nb_));
  const int b = listed ? -1 : static_cast<int>(x);
  if (!listed && b <= cur_bucket_) {  // in the current bucket: almost always its earliest
    auto k = cur_.end() - 1;
    while (k->id != i) --k;
    cur_.erase(k);
    return;
  }
  if (!listed) {
    // A bucket holds about one event, and only the partner of a collision leaves one before
    // its time: finding the predecessor is cheap.
    int* link = &bucket_[b];
    while (*link != i) link = &qnext_[*link];
    *link = qnext_[i];
    return;
  }
  const int last = ov_.back();  // in the overflow: the last entry takes its place
  ov_[sc.ov_pos] = last;
  s_[last].ov_pos = sc.ov_pos;
  ov_.pop_back();
}

inline int EdmdSystem::q_top() {
  while (cur_.empty()) {
    if (cur_bucket_ + 1 >= nb_) {  // window exhausted: every pending event is in the overflow
      q_new_window();
      if (cur_bucket_ >= nb_) return -1;  // no finite event pending
      continue;
    }
    // Move the next bucket into cur_, and prefetch the records of the particles in the one
    // after it: their events come next (~2.4 per bucket), and at N = 10⁶ each handler would
    // start with misses to memory. The walk reads only qnext_ (4 bytes per particle);
    // prefetching also the cells those events read, or the particles in them, bought nothing
    // more (bench/RESULTS.md).
    int j = bucket_[++cur_bucket_];
    bucket_[cur_bucket_] = -1;
    if (cur_bucket_ + 1 < nb_) {
      for (int k = bucket_[cur_bucket_ + 1]; k >= 0; k = qnext_[k]) {
        __builtin_prefetch(&s_[k]);
        __builtin_prefetch(&p_[k]);
        __builtin_prefetch(&cold_[k]);
      }
    }
    while (j >= 0) {
      const int next = qnext_[j];
      cur_push(s_[j].ev.t, j);
      j = next;
    }
  }
  return cur_.back().id;
}

inline void EdmdSystem::cur_push(double t, int i) {
  // The current bucket holds a few events (at most 14 in bench_edmd's workloads), in
  // decreasing time: the earliest is taken from the back without a comparison (the sift-down
  // of a heap after each was mispredicted often). Of equal times the one queued last comes
  // first. A crowded bucket (many distinct times: never in the bench workloads, but see
  // EdmdCalendar.CrowdedBucketStillTakesEventsInTimeOrder) is searched by bisection.
  if (cur_.size() > 32) {
    const auto later = [](double t_new, const Pending& e) { return e.t < t_new; };
    cur_.insert(std::upper_bound(cur_.begin(), cur_.end(), t, later), {t, i});
    return;
  }
  cur_.push_back({t, i});
  auto k = cur_.end() - 1;
  while (k != cur_.begin() && (k - 1)->t < t) {
    *k = *(k - 1);
    --k;
  }
  *k = {t, i};
}

}  // namespace granval::sim
