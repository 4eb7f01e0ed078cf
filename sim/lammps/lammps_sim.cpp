// The LAMMPS cross-check driver (sim/lammps/README.md): builds a LAMMPS model of a Case (box,
// atoms on a jittered lattice with random velocities, pair gran/hooke from α and t_c,
// nve/sphere, fix wall/thermal, sampling hook), runs it through liblammps in this process, and
// fills LayerProfiles through the shared LayerSampler.
//
// This file includes LAMMPS headers: compile it only inside sim/lammps/ (DESIGN pitfall). The
// project headers it includes (simulator, geometry, sampler, progress, thermal wall) include no
// fmt.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "atom.h"
#include "compute.h"
#include "fix_wall_thermal.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/lammps.hpp"
#include "granval/sim/progress.hpp"
#include "granval/sim/sampler.hpp"
#include "input.h"
#include "lammps.h"
#include "lammps_internal.hpp"
#include "library.h"
#include "modify.h"
#include "update.h"

namespace granval::sim::lammps {

using LAMMPS_NS::LAMMPS;

Contact hooke_contact(double alpha, double t_c, double m) {
  if (!(alpha > 0.0 && alpha <= 1.0)) throw std::invalid_argument("lammps: need 0 < alpha <= 1");
  if (!(t_c > 0.0)) throw std::invalid_argument("lammps: need contact time t_c > 0");
  const double m_eff = 0.5 * m;
  const double la = std::log(alpha);
  return {m_eff * (std::numbers::pi * std::numbers::pi + la * la) / (t_c * t_c), -2.0 * la / t_c};
}

namespace {

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// One serial LAMMPS instance in this process, with the granval styles registered. LAMMPS is
// opened without MPI arguments (lammps_open_no_mpi initialises MPI once if needed).
class Instance {
 public:
  Instance() {
    const char* args[] = {"granval", "-log", "none", "-screen", "none", "-nocite"};
    int argc = static_cast<int>(std::size(args));
    void* h = lammps_open_no_mpi(argc, const_cast<char**>(args), nullptr);
    if (h == nullptr) throw std::runtime_error("lammps: could not create a LAMMPS instance");
    lmp_ = static_cast<LAMMPS*>(h);
    register_styles(lmp_);
  }
  ~Instance() { lammps_close(lmp_); }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  // Runs one input line; LAMMPS errors become std::runtime_error naming the command.
  void cmd(const std::string& line) {
    lammps_command(lmp_, line.c_str());
    if (lammps_has_error(lmp_)) {
      char msg[1024];
      lammps_get_last_error_message(lmp_, msg, sizeof msg);
      throw std::runtime_error("lammps: '" + line + "' failed: " + msg);
    }
  }
  LAMMPS* operator->() const { return lmp_; }
  LAMMPS* get() const { return lmp_; }

  template <class T>
  T* fix(const std::string& id) const {
    const int i = lmp_->modify->find_fix(id);
    return i < 0 ? nullptr : dynamic_cast<T*>(lmp_->modify->fix[i]);
  }

 private:
  LAMMPS* lmp_ = nullptr;
};

// Common set-up: granular spheres of diameter sigma and mass 1 (density 6/(π σ³)).
void sphere_model(Instance& L, const std::string& boundary, double x0, double x1, double y0,
                  double y1, double z0, double z1) {
  L.cmd("units lj");
  L.cmd("atom_style sphere");
  L.cmd("atom_modify map array");
  L.cmd("dimension 3");
  L.cmd("boundary " + boundary);
  L.cmd("comm_modify vel yes");
  L.cmd("region box block " + num(x0) + " " + num(x1) + " " + num(y0) + " " + num(y1) + " " +
        num(z0) + " " + num(z1));
  L.cmd("create_box 1 box");
}

void set_spheres(Instance& L, double sigma) {
  L.cmd("set type 1 diameter " + num(sigma));
  L.cmd("set type 1 density " + num(6.0 / (std::numbers::pi * sigma * sigma * sigma)));
}

void hooke_pair(Instance& L, double alpha, double t_c) {
  // Tangential stiffness, tangential damping and friction off: smooth spheres (SPEC §1);
  // no limit_damping (it biases α).
  const Contact c = hooke_contact(alpha, t_c);
  L.cmd("pair_style gran/hooke " + num(c.k_n) + " 0.0 " + num(c.gamma_n) + " 0.0 0.0 0");
  L.cmd("pair_coeff * *");
}

// Adds a per-atom virial W (force·length, xx yy zz xy xz yz) and its lab-frame energy-flux
// partner J = W·v, integrated over time weight w, to the sampler's collisional slots. The
// sampler's interface takes one transfer dp ⊗ r12 at a time, so the symmetric tensor is passed
// as three outer products with r12 along x, y (length eps, so it stays in the atom's layer)
// and z; each sets exactly the components noted.
void add_virial(LayerSampler& s, double y, const double W[6], const Vec3& J, double w) {
  constexpr double eps = 1e-9;
  // r = x̂: Cxx = W_xx, Cxy = ½ dp_y = W_xy, Cxz = ½ dp_z = W_xz, q_x = J_x.
  s.add_collisional(y, {1.0, 0.0, 0.0}, {W[0] * w, 2.0 * W[3] * w, 2.0 * W[4] * w}, J.x * w);
  // r = eps ŷ: Cyy = W_yy, Cyz = ½ dp_z eps = W_yz, q_y = J_y.
  s.add_collisional(y, {0.0, eps, 0.0}, {0.0, W[1] * w / eps, 2.0 * W[5] * w / eps}, J.y * w / eps);
  // r = ẑ: Czz = W_zz, q_z = J_z.
  s.add_collisional(y, {0.0, 0.0, 1.0}, {0.0, 0.0, W[2] * w}, J.z * w);
}

class LammpsSimulator final : public Simulator {
 public:
  std::string_view name() const override { return "lammps"; }
  LayerProfiles run(const cases::Case& c, const RunOptions& opt) override;
};

LayerProfiles LammpsSimulator::run(const cases::Case& c, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  const cases::Physics& ph = c.physics;
  if (ph.d != 3) throw std::invalid_argument(c.source + ": lammps method supports d = 3 only");
  const std::int64_t N = opt.N.value_or(c.lammps.N);
  if (N < 2 * c.sampling.layers)
    throw std::invalid_argument(c.source + ": lammps.N = " + std::to_string(N) +
                                ", expected at least 2 per layer");
  if (!(c.lammps.steps_per_contact >= 4.0))
    throw std::invalid_argument(c.source + ": lammps.steps_per_contact = " +
                                std::to_string(c.lammps.steps_per_contact) + ", expected >= 4");
  const double sigma = sigma_for_solid_fraction(3, ph.solid_fraction);
  const Geometry g = make_geometry(ph, sigma);
  // Cross-section Lx = Lz such that N particles give n̄ in the slab.
  const double L = std::sqrt(static_cast<double>(N) / (g.n_mean * g.h));
  // Default contact time: a fixed fraction of σ/sqrt(T_max/m), the crossing time of a thermal
  // particle at the hotter wall, since the soft-sphere error grows as t_c sqrt(T/m)/σ.
  const double t_c = c.lammps.contact_time > 0.0
                         ? c.lammps.contact_time
                         : kDefaultContactTimeSigma * sigma / std::sqrt(std::max(g.T_lo, g.T_hi));
  const double spc = c.lammps.steps_per_contact;
  const double dt = t_c / spc;
  const auto steps_of = [dt](double t) { return std::max<std::int64_t>(1, std::llround(t / dt)); };
  const std::int64_t n_warm = steps_of(c.sampling.warmup_min);
  const std::int64_t n_block = steps_of(c.sampling.block_time);
  // Schedules (steps): virial every s_c (≈ t_c/2, so each contact is seen about twice), contact
  // census every s_n = 4 s_c (≈ 2 t_c, see the collision-rate estimator below), kinetic
  // snapshots every s_k (the case's sample_interval, else s_n).
  const std::int64_t s_c = std::max<std::int64_t>(1, std::llround(0.5 * spc));
  const std::int64_t s_n = 4 * s_c;
  const std::int64_t s_k =
      c.sampling.sample_interval > 0.0 ? steps_of(c.sampling.sample_interval) : s_n;

  Instance Lm;
  const bool walls = ph.walls;
  sphere_model(Lm, walls ? "p f p" : "p p p", 0.0, L, g.y_lo, g.y_hi, 0.0, L);

  // Atoms on a lattice of at least N cells, N cells drawn at random, each atom jittered inside
  // its cell (never closer than σ to a neighbour), velocities Maxwellian about a linear profile.
  Rng rng(opt.seed);
  const double a = std::cbrt(L * L * g.h / static_cast<double>(N));
  const int nx = std::max(1, static_cast<int>(std::ceil(L / a)));
  const int nz = nx;
  int ny = std::max(1, static_cast<int>(std::ceil(g.h / a)));
  while (static_cast<std::int64_t>(nx) * ny * nz < N) ++ny;
  const double cx = L / nx, cy = g.h / ny, cz = L / nz;
  if (std::min({cx, cy, cz}) <= 1.05 * sigma)
    throw std::invalid_argument(c.source + ": solid_fraction too large for the lattice start");
  std::vector<std::int64_t> cells(static_cast<std::size_t>(nx) * ny * nz);
  for (std::size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<std::int64_t>(i);
  for (std::size_t i = cells.size() - 1; i > 0; --i) std::swap(cells[i], cells[rng.below(i + 1)]);
  std::vector<double> xs(3 * N), vs(3 * N);
  std::vector<int> types(N, 1);
  for (std::int64_t i = 0; i < N; ++i) {
    const std::int64_t k = cells[i];
    const int ix = static_cast<int>(k % nx), iz = static_cast<int>((k / nx) % nz);
    const int iy = static_cast<int>(k / (static_cast<std::int64_t>(nx) * nz));
    const auto jit = [&](double cell) { return (rng.uniform() - 0.5) * (cell - 1.05 * sigma); };
    const double y = g.y_lo + (iy + 0.5) * cy + jit(cy);
    xs[3 * i] = (ix + 0.5) * cx + jit(cx);
    xs[3 * i + 1] = y;
    xs[3 * i + 2] = (iz + 0.5) * cz + jit(cz);
    const double f = (y - g.y_lo) / g.h;
    const double T0 = g.T_lo + f * (g.T_hi - g.T_lo);
    const double u0 = walls ? g.U_lo + f * (g.U_hi - g.U_lo) : 0.0;
    vs[3 * i] = u0 + std::sqrt(T0) * rng.normal();
    vs[3 * i + 1] = std::sqrt(T0) * rng.normal();
    vs[3 * i + 2] = std::sqrt(T0) * rng.normal();
  }
  if (lammps_create_atoms(Lm.get(), static_cast<int>(N), nullptr, types.data(), xs.data(),
                          vs.data(), nullptr, 0) != N)
    throw std::runtime_error("lammps: create_atoms did not create all atoms");
  set_spheres(Lm, sigma);
  hooke_pair(Lm, g.alpha, t_c);
  // Skin of one diameter: few neighbours at this dilution, rare rebuilds.
  Lm.cmd("neighbor " + num(sigma) + " bin");
  Lm.cmd("neigh_modify delay 0 every 1 check yes");
  Lm.cmd("fix integrate all nve/sphere");
  FixWallThermal* wall = nullptr;
  if (walls) {
    Lm.cmd("fix walls all wall/thermal " + num(g.y_lo) + " " + num(g.T_lo) + " " + num(g.U_lo) +
           " " + num(g.y_hi) + " " + num(g.T_hi) + " " + num(g.U_hi) + " 3 " +
           std::to_string(opt.seed ^ 0x5DEECE66DULL));
    wall = Lm.fix<FixWallThermal>("walls");
  }
  Lm.cmd("compute vir all stress/atom NULL pair");
  Lm.cmd("fix hook all granval/hook");
  auto* hook = Lm.fix<FixGranvalHook>("hook");
  const int ivir = Lm->modify->find_compute("vir");
  if (hook == nullptr || ivir < 0) throw std::logic_error("lammps: granval styles not found");
  LAMMPS_NS::Compute* vir = Lm->modify->compute[ivir];
  Lm.cmd("timestep " + num(dt));
  Lm.cmd("thermo 0");

  LayerProfiles out;
  const int layers = c.sampling.layers, blocks = c.sampling.blocks;
  out.resize(blocks, layers);
  LayerSampler sampler(3, g.h, layers, g.n_mean, N);
  const double area = L * L;

  Progress progress(c.name + " lammps", opt.progress);
  const double total_steps = static_cast<double>(n_warm + blocks * n_block);
  bool sampling = false;
  LAMMPS_NS::bigint block_start = 0;
  std::int64_t contacts_total = 0, census = 0;
  hook->callback = [&] {
    const LAMMPS_NS::bigint step = Lm->update->ntimestep;
    if (step % 20000 == 0)
      progress.update(sampling ? "sampling" : "warm-up", static_cast<double>(step) * dt, 0.0,
                      static_cast<double>(step) / total_steps);
    if (!sampling) return;
    const std::int64_t k = step - block_start;
    LAMMPS_NS::Atom* at = Lm->atom;
    double** x = at->x;
    double** v = at->v;
    if (k % s_k == 0) {
      for (int i = 0; i < at->nlocal; ++i) sampler.add(x[i][1], {v[i][0], v[i][1], v[i][2]});
      sampler.end_snapshot();
    }
    if (k % s_c == 0) {
      Lm->modify->clearstep_compute();
      vir->compute_peratom();
      double** S = vir->array_atom;  // stress·volume = −(virial), per atom
      const bool count = k % s_n == 0;
      const double w = static_cast<double>(s_c) * dt;
      for (int i = 0; i < at->nlocal; ++i) {
        const double W[6] = {-S[i][0], -S[i][1], -S[i][2], -S[i][3], -S[i][4], -S[i][5]};
        if (W[0] == 0.0 && W[1] == 0.0 && W[2] == 0.0) continue;  // not in contact
        // LAMMPS heat/flux convention: per-atom collisional energy flux W·v (lab frame).
        const Vec3 J{W[0] * v[i][0] + W[3] * v[i][1] + W[4] * v[i][2],
                     W[3] * v[i][0] + W[1] * v[i][1] + W[5] * v[i][2],
                     W[4] * v[i][0] + W[5] * v[i][1] + W[2] * v[i][2]};
        add_virial(sampler, x[i][1], W, J, w);
        // Collision rate: a gran/hooke contact lasts exactly t_c, so an atom is in contact a
        // fraction r t_c of the time (r = its collision rate). Counting each contacting atom
        // once per census, every 2 t_c, gives the sampler (which counts each collision for
        // both partners) exactly r.
        if (count) {
          sampler.add_collision(x[i][1]);
          ++contacts_total;
        }
      }
      if (count) ++census;
      Lm->modify->addstep_compute(step + s_c);
    }
  };

  // Warm-up, then blocks; the wall tallies restart with each block.
  Lm.cmd("run " + std::to_string(n_warm));
  for (int b = 0; b < blocks; ++b) {
    if (wall) wall->tally_lo() = wall->tally_hi() = WallTally{};
    block_start = Lm->update->ntimestep;
    sampling = true;
    vir->addstep(block_start + s_c);
    Lm.cmd("run " + std::to_string(n_block) + " pre no post no");
    sampling = false;
    const double duration = static_cast<double>(n_block) * dt;
    sampler.end_block(duration, b, out);
    if (wall) {
      const double norm = 1.0 / (area * duration);
      const auto flux = [norm](const WallTally& t) {
        return WallFlux{t.momentum_in.x * norm, t.momentum_in.y * norm, t.energy_in * norm,
                        static_cast<double>(t.hits) * norm};
      };
      out.wall_lo[b] = flux(wall->tally_lo());
      out.wall_hi[b] = flux(wall->tally_hi());
    }
  }
  const double sim_time = static_cast<double>(Lm->update->ntimestep) * dt;
  progress.finish(sim_time, 0.0);

  out.y_edges.resize(layers + 1);
  for (int k = 0; k <= layers; ++k) out.y_edges[k] = g.y_lo + g.h * k / layers;
  RunMeta& m = out.meta;
  m.case_name = c.name;
  m.method = "lammps";
  m.version = std::string(GRANVAL_VERSION) + " (" + GRANVAL_GIT_COMMIT + "), LAMMPS " +
              std::to_string(Lm->num_ver);
  m.seed = opt.seed;
  m.d = 3;
  m.alpha = g.alpha;
  m.h = g.h;
  m.T_lo = g.T_lo;
  m.T_hi = g.T_hi;
  m.U_lo = g.U_lo;
  m.U_hi = g.U_hi;
  m.T_ratio = ph.T_ratio;
  m.dU = ph.dU;
  m.n_mean = g.n_mean;
  m.sigma = sigma;
  m.particles = N;
  m.warmup_time = static_cast<double>(n_warm) * dt;
  m.block_time = static_cast<double>(n_block) * dt;
  m.steady_state = "fixed warm-up of warmup_min = " + num(m.warmup_time) +
                   " (no steady-state detection in the lammps method); t_c = " + num(t_c) +
                   ", dt = " + num(dt);
  m.cost.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  m.cost.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  m.cost.particles = N;
  // Collisions (pairs) over the whole run, from the census: with N r t_c atoms in contact at a
  // census every 4 s_c steps ≈ 2 t_c, the atoms counted equal the pair collisions of the
  // sampled steps; scaled to all steps (warm-up included). An estimate, not a count.
  const double sampled = static_cast<double>(blocks) * static_cast<double>(n_block);
  m.cost.collisions = census > 0
                          ? std::llround(static_cast<double>(contacts_total) *
                                         static_cast<double>(Lm->update->ntimestep) / sampled)
                          : 0;
  m.cost.particle_moves = N * static_cast<std::int64_t>(Lm->update->ntimestep);
  return out;
}

}  // namespace

double two_body_restitution(double alpha, double t_c, double steps_per_contact, double phase,
                            double g) {
  Instance Lm;
  sphere_model(Lm, "p p p", -10.0, 10.0, -10.0, 10.0, -10.0, 10.0);
  const double dt = t_c / steps_per_contact;
  // Head-on along x, unit diameter and mass; the surfaces touch after (4 + phase) steps.
  const double gap = g * dt * (4.0 + phase);
  const double x0 = 0.5 * (1.0 + gap);
  const double xs[6] = {-x0, 0.0, 0.0, x0, 0.0, 0.0};
  const double vs[6] = {0.5 * g, 0.0, 0.0, -0.5 * g, 0.0, 0.0};
  const int types[2] = {1, 1};
  if (lammps_create_atoms(Lm.get(), 2, nullptr, types, xs, vs, nullptr, 0) != 2)
    throw std::runtime_error("lammps: create_atoms failed in two_body_restitution");
  set_spheres(Lm, 1.0);
  hooke_pair(Lm, alpha, t_c);
  Lm.cmd("neighbor 0.5 bin");
  Lm.cmd("fix integrate all nve/sphere");
  Lm.cmd("timestep " + num(dt));
  Lm.cmd("thermo 0");
  // Approach, contact (t_c) and as long again: separated well before the end.
  const auto steps = static_cast<long long>(std::ceil(6.0 + phase + 2.0 * steps_per_contact));
  Lm.cmd("run " + std::to_string(steps));
  LAMMPS_NS::Atom* at = Lm->atom;
  const int i1 = at->map(1), i2 = at->map(2);
  return (at->v[i2][0] - at->v[i1][0]) / g;
}

double two_body_restitution_mean(double alpha, double t_c, double steps_per_contact, int phases) {
  double sum = 0.0;
  for (int k = 0; k < phases; ++k)
    sum += two_body_restitution(alpha, t_c, steps_per_contact, (k + 0.5) / phases);
  return sum / phases;
}

WallRun wall_emission_run(int n, double h, double T_lo, double U_lo, double T_hi, double U_hi,
                          double dt, std::int64_t steps, std::uint64_t seed) {
  Instance Lm;
  const double Lx = 1.0;
  sphere_model(Lm, "p f p", 0.0, Lx, -0.5 * h, 0.5 * h, 0.0, Lx);
  Rng rng(seed);
  std::vector<double> xs(3 * n), vs(3 * n);
  std::vector<int> types(n, 1);
  for (int i = 0; i < n; ++i) {
    xs[3 * i] = Lx * rng.uniform();
    xs[3 * i + 1] = h * (rng.uniform() - 0.5);
    xs[3 * i + 2] = Lx * rng.uniform();
    for (int k = 0; k < 3; ++k) vs[3 * i + k] = rng.normal();
  }
  lammps_create_atoms(Lm.get(), n, nullptr, types.data(), xs.data(), vs.data(), nullptr, 0);
  set_spheres(Lm, 0.01);
  Lm.cmd("pair_style none");
  Lm.cmd("fix integrate all nve/sphere");
  Lm.cmd("fix walls all wall/thermal " + num(-0.5 * h) + " " + num(T_lo) + " " + num(U_lo) + " " +
         num(0.5 * h) + " " + num(T_hi) + " " + num(U_hi) + " 3 " + std::to_string(seed));
  auto* wall = Lm.fix<FixWallThermal>("walls");
  wall->record = true;
  Lm.cmd("timestep " + num(dt));
  Lm.cmd("thermo 0");
  Lm.cmd("run " + std::to_string(steps));
  WallRun r;
  r.emitted_lo = std::move(wall->emitted_lo);
  r.emitted_hi = std::move(wall->emitted_hi);
  r.lo = wall->tally_lo();
  r.hi = wall->tally_hi();
  r.area = Lx * Lx;
  r.duration = static_cast<double>(steps) * dt;
  return r;
}

}  // namespace granval::sim::lammps

namespace granval::sim {

std::unique_ptr<Simulator> make_lammps() {
  return std::make_unique<lammps::LammpsSimulator>();
}

}  // namespace granval::sim
