// Set-up and inspection of the EDMD engine (edmd.hpp): random initial states, the checkpoint
// state, and the diagnostics tests and runs read (energy, momentum, overlaps, memory). The
// event loop itself is in edmd_system.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "granval/sim/edmd.hpp"

namespace granval::sim {

std::string_view edmd_event_name(EdmdEventKind k) {
  switch (k) {
    case EdmdEventKind::collision:
      return "collision";
    case EdmdEventKind::cell_crossing:
      return "cell_crossing";
    case EdmdEventKind::wall:
      return "wall";
    case EdmdEventKind::none:
      return "none";
  }
  return "?";
}

EdmdState EdmdSystem::state() const {
  EdmdState st;
  st.now = now_;
  st.grid = {nc_[0], nc_[1], nc_[2]};
  const std::size_t N = p_.size();
  st.r.resize(N);
  st.v.resize(N);
  st.count.resize(N);
  st.cell.resize(3 * N);
  st.t_last.resize(N);
  for (std::size_t i = 0; i < N; ++i) {
    if (p_[i].t != now_) throw std::logic_error("edmd: state() needs synchronised particles");
    st.r[i] = p_[i].r;
    st.v[i] = p_[i].v;
    st.count[i] = p_[i].count;
    for (int a = 0; a < 3; ++a) st.cell[3 * i + a] = cold_[i].c[a];
    st.t_last[i] = cold_[i].t_last;
  }
  st.counters = cnt_;
  return st;
}

namespace {

// Random sequential insertion of N centres with heights from draw_y, velocities Maxwellian at
// T(y) about u_x(y).
template <class DrawY, class TOf, class UOf>
void insert_random(const EdmdConfig& cfg, std::int64_t N, DrawY draw_y, TOf T_of, UOf u_of,
                   Rng& rng, std::vector<Vec3>& r, std::vector<Vec3>& v) {
  // Random sequential insertion with a hash grid of cells at least σ wide, about one centre per
  // cell: σ-sized cells would be ~75 per particle at φ = 0.007. Cheap at the dilute densities
  // this code is for; gives up above ~30% of the random-close-packing fraction.
  const int d = cfg.d;
  const double L[3] = {cfg.Lx, cfg.Ly, d == 3 ? cfg.Lz : 1.0};
  const double spacing = std::pow(
      L[0] * L[1] * (d == 3 ? L[2] : 1.0) / static_cast<double>(std::max<std::int64_t>(N, 1)),
      1.0 / d);
  const double h = std::max(cfg.sigma, spacing);
  int n[3];
  for (int a = 0; a < 3; ++a)
    n[a] = (a == 2 && d == 2) ? 1 : std::max(1, static_cast<int>(std::floor(L[a] / h)));
  std::vector<int> head(static_cast<std::size_t>(n[0]) * n[1] * n[2], -1), next;
  next.reserve(static_cast<std::size_t>(N));
  auto cell = [&](const Vec3& p, int a) {
    const double x = a == 0 ? p.x : a == 1 ? p.y + 0.5 * L[1] : p.z;
    return std::clamp(static_cast<int>(std::floor(x / L[a] * n[a])), 0, n[a] - 1);
  };
  auto image = [&](double x, int a) {
    const bool periodic = a != 1 || !cfg.walls;
    if (!periodic) return x;
    return x - L[a] * std::round(x / L[a]);
  };
  r.clear();
  v.clear();
  r.reserve(static_cast<std::size_t>(N));
  v.reserve(static_cast<std::size_t>(N));
  std::int64_t tries = 0;
  while (static_cast<std::int64_t>(r.size()) < N) {
    if (++tries > 1000 * N + 1000)
      throw std::runtime_error("edmd: could not place the particles without overlap");
    const double x = cfg.Lx * rng.uniform(), y = draw_y(rng);
    Vec3 p{x, y, d == 3 ? cfg.Lz * rng.uniform() : 0.0};
    const int c[3] = {cell(p, 0), cell(p, 1), d == 3 ? cell(p, 2) : 0};
    bool ok = true;
    for (int dx = -1; dx <= 1 && ok; ++dx)
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dz = (d == 3 ? -1 : 0); dz <= (d == 3 ? 1 : 0) && ok; ++dz) {
          int cc[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          bool skip = false;
          for (int a = 0; a < 3; ++a) {
            if (cc[a] < 0 || cc[a] >= n[a]) {
              if (a == 1 && cfg.walls) skip = true;
              cc[a] = (cc[a] + n[a]) % n[a];
            }
          }
          if (skip) continue;
          for (int j = head[(static_cast<std::size_t>(cc[0]) * n[1] + cc[1]) * n[2] + cc[2]];
               j >= 0; j = next[j]) {
            const Vec3 q = r[j];
            const double ddx = image(q.x - p.x, 0), ddy = image(q.y - p.y, 1),
                         ddz = d == 3 ? image(q.z - p.z, 2) : 0.0;
            if (ddx * ddx + ddy * ddy + ddz * ddz < cfg.sigma * cfg.sigma) ok = false;
          }
        }
    if (!ok) continue;
    int& h0 = head[(static_cast<std::size_t>(c[0]) * n[1] + c[1]) * n[2] + c[2]];
    next.push_back(h0);
    h0 = static_cast<int>(r.size());
    r.push_back(p);
  }
  Vec3 mean;
  for (const Vec3& p : r) {
    const double s = std::sqrt(T_of(p.y));
    Vec3 w{u_of(p.y) + s * rng.normal(), s * rng.normal(), d == 3 ? s * rng.normal() : 0.0};
    v.push_back(w);
    mean += w;
  }
  if (!cfg.walls && N > 0) {  // homogeneous state: zero total momentum
    mean *= 1.0 / static_cast<double>(N);
    for (Vec3& w : v) w -= mean;
  }
}

}  // namespace

void EdmdSystem::random_state(const EdmdConfig& cfg, std::int64_t N, const InitialState& start,
                              Rng& rng, std::vector<Vec3>& r, std::vector<Vec3>& v) {
  insert_random(
      cfg, N, [&](Rng& g) { return start.draw_y(g); }, [&](double y) { return start.T(y); },
      [&](double y) { return start.u(y); }, rng, r, v);
}

void EdmdSystem::random_state(const EdmdConfig& cfg, std::int64_t N, double T, double u_lo,
                              double u_hi, Rng& rng, std::vector<Vec3>& r, std::vector<Vec3>& v) {
  insert_random(
      cfg, N, [&](Rng& g) { return cfg.Ly * (g.uniform() - 0.5); }, [&](double) { return T; },
      [&](double y) { return u_lo + (u_hi - u_lo) * (y + 0.5 * cfg.Ly) / cfg.Ly; }, rng, r, v);
}

// ---- diagnostics --------------------------------------------------------------------------

double EdmdSystem::kinetic_energy() const {
  double e = 0.0;
  for (const Particle& q : p_) e += 0.5 * norm2(q.v);
  return e;
}

Vec3 EdmdSystem::momentum() const {
  Vec3 m;
  for (const Particle& q : p_) m += q.v;
  return m;
}

double EdmdSystem::max_overlap() const {
  double worst = -std::numeric_limits<double>::infinity();
  const int zr = cfg_.d == 3 ? 1 : 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const int* c = cold_[i].c;
    for (int dy = -1; dy <= 1; ++dy) {
      // Across a Lees–Edwards seam the image cells slide along x: test every column there.
      const bool seam = lees_edwards() && (c[1] + dy < 0 || c[1] + dy >= nc_[1]);
      const int x_lo = seam ? -c[0] : -1, x_hi = seam ? nc_[0] - 1 - c[0] : 1;
      for (int dx = x_lo; dx <= x_hi; ++dx)
        for (int dz = -zr; dz <= zr; ++dz) {
          int cc[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          bool skip = false;
          for (int a = 0; a < 3; ++a)
            if (cc[a] < 0 || cc[a] >= nc_[a]) {
              if (a == 1 && cfg_.walls) skip = true;
              cc[a] = (cc[a] + nc_[a]) % nc_[a];
            }
          if (skip) continue;
          for (int j = head_[cell_index(cc)]; j >= 0; j = p_[j].next) {
            if (j <= static_cast<int>(i)) continue;
            const Vec3 dr = min_image(p_[j].r - p_[i].r);
            worst = std::max(worst, cfg_.sigma - norm(dr));
          }
        }
    }
  }
  return worst;
}

std::size_t EdmdSystem::bytes() const {
  return p_.size() * (sizeof(Particle) + sizeof(Cold) + sizeof(Sched) + sizeof(double)) +
         (head_.size() + bucket_.size() + qnext_.size() + ov_.capacity()) * sizeof(int) +
         cur_.capacity() * sizeof(Pending);
}

}  // namespace granval::sim
