// The LAMMPS method of the shared run driver (run_driver.hpp; sim/lammps/README.md): builds a
// LAMMPS model of a Case (box, atoms on a jittered lattice with random velocities, pair
// gran/hooke from α and t_c, nve/sphere, fix wall/thermal, sampling hook), advances it through
// liblammps in this process segment by segment (`run n`), and samples it into the driver's
// LayerSampler: kinetic snapshots, the per-atom virial, the contact census.
//
// This file includes LAMMPS headers: compile it only inside sim/lammps/ (DESIGN pitfall). The
// project headers it includes (simulator, run driver, geometry, sampler, thermal wall,
// checkpoint) include no fmt.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "atom.h"
#include "compute.h"
#include "domain.h"
#include "granval/sim/checkpoint.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/lammps.hpp"
#include "granval/sim/run_driver.hpp"
#include "granval/sim/sampler.hpp"
#include "lammps_instance.hpp"
#include "lammps_internal.hpp"
#include "update.h"

namespace granval::sim::lammps {
namespace {

using LAMMPS_NS::LAMMPS;

// Adds a per-atom virial W (force·length, xx yy zz xy xz yz) and its lab-frame energy-flux
// partner J = W·v, integrated over time weight w, to the sampler's collisional slots. The
// sampler's interface takes one transfer dp ⊗ r12 at a time, so the symmetric tensor is passed
// as three outer products with r12 along x, y (length eps, so it stays in the atom's layer)
// and z; each sets exactly the components noted (sampler.hpp: P_xy = dp_x r_y, P_yz = dp_z r_y,
// P_xz = ½(dp_x r_z + dp_z r_x)).
void add_virial(LayerSampler& s, double y, const double W[6], const Vec3& J, double w) {
  constexpr double eps = 1e-9;
  // r = x̂: Cxx = W_xx, Cxz = ½ dp_z = W_xz, q_x = J_x.
  s.add_collisional(y, {1.0, 0.0, 0.0}, {W[0] * w, 0.0, 2.0 * W[4] * w}, J.x * w);
  // r = eps ŷ: Cxy = dp_x eps = W_xy, Cyy = W_yy, Cyz = dp_z eps = W_yz, q_y = J_y.
  s.add_collisional(y, {0.0, eps, 0.0}, {W[3] * w / eps, W[1] * w / eps, W[5] * w / eps},
                    J.y * w / eps);
  // r = ẑ: Czz = W_zz, q_z = J_z.
  s.add_collisional(y, {0.0, 0.0, 1.0}, {0.0, 0.0, W[2] * w}, J.z * w);
}

// The LAMMPS model is advanced in segments (`run n pre no post no`), each a whole number of
// contact censuses long, so segment ends fall on the census grid. At a boundary the atoms are
// wrapped into the periodic box and the next segment starts with LAMMPS's full set-up (`run 0`:
// neighbour lists and forces from the positions alone); atom sorting is off, so the atoms stay
// in ID order. A run resumed from the atoms saved there is then bit-identical.
class Method final : public RunMethod {
 public:
  // c: the case with RunOptions::N applied (with_particles).
  Method(const cases::Case& c, std::uint64_t seed) : c_(c), seed_(seed), N_(c.lammps.N) {
    const cases::Physics& ph = c.physics;
    if (!ph.walls && ph.dU != 0)
      throw std::invalid_argument("lammps: Lees–Edwards shear (walls = false, dU ≠ 0) is DSMC only");
    if (N_ > std::numeric_limits<int>::max())
      throw std::runtime_error("lammps: N = " + std::to_string(N_) +
                               " exceeds LAMMPS's int atom count");
    sigma_ = sigma_for_solid_fraction(ph.d, ph.solid_fraction);
    setup_ = method_setup("lammps", c, sigma_, N_);
    // Cross-section (Lx = Lz for d = 3, Lx for d = 2) such that N particles give n̄ in the slab;
    // `area` is the wall's area (its length for d = 2).
    L_ = ph.d == 3 ? std::sqrt(setup_.area) : setup_.area;
    // Default contact time: a fixed fraction of σ/sqrt(T_max/m), the crossing time of a thermal
    // particle at the hotter wall, since the soft-sphere error grows as t_c sqrt(T/m)/σ.
    t_c_ = lammps_contact_time(c);
    dt_ = t_c_ / c.lammps.steps_per_contact;
    // Schedules (steps): virial every s_c (≈ t_c/2, so each contact is seen about twice) while
    // sampling, contact census every s_n = 4 s_c (≈ 2 t_c, see census_weight_) in every phase,
    // kinetic snapshots every s_k (the case's sample_interval, else s_n).
    s_c_ = std::max<std::int64_t>(1, std::llround(0.5 * c.lammps.steps_per_contact));
    s_n_ = 4 * s_c_;
    s_k_ = c.sampling.sample_interval > 0.0
               ? std::max<std::int64_t>(1, std::llround(c.sampling.sample_interval / dt_))
               : s_n_;
    // A contact lasts t_c, so an atom collides at rate r if it is in contact a fraction r t_c
    // of the time; counting each contacting atom once per census, every s_n dt, counts
    // N r t_c / (s_n dt) atoms per census, which is N r/2 (pair collisions per unit time)
    // × 2 t_c/(s_n dt). Each counted atom therefore stands for s_n dt/(2 t_c) pair collisions
    // (1 when t_c/dt is even, as at the default 20): its weight in the sampler.
    census_weight_ = static_cast<double>(s_n_) * dt_ / (2.0 * t_c_);
  }

  const MethodSetup& setup() const { return setup_; }

  // Atoms on a lattice of at least N cells, N cells drawn at random, each atom jittered inside
  // its cell (never closer than σ to a neighbour), velocities Maxwellian about the linear
  // profile between the walls.
  void start_fresh() override {
    const Geometry& g = setup_.geometry;
    Rng rng(seed_);  // the start only; the walls have their own stream (fix wall/thermal)
    const bool d3 = c_.physics.d == 3;
    const double a = d3 ? std::cbrt(setup_.area * g.h / static_cast<double>(N_))
                        : std::sqrt(setup_.area * g.h / static_cast<double>(N_));
    std::int64_t nx = std::max(1, static_cast<int>(std::ceil(L_ / a)));
    std::int64_t nz = d3 ? nx : 1;
    std::int64_t ny = std::max(1, static_cast<int>(std::ceil(g.h / a)));
    while (nx * ny * nz < N_) ++ny;
    const double cell = cases::kLatticeCell * sigma_;
    if (std::min({L_ / nx, g.h / ny, d3 ? L_ / nz : L_}) <= cell) {
      // Dense gas in a narrow gap: the most cells wider than 1.05 σ on each side (the loader
      // admits only cases where N atoms fit them, cases::lattice_cells_across).
      nx = cases::lattice_cells_across(L_, sigma_);
      nz = d3 ? nx : 1;
      ny = cases::lattice_cells_across(g.h, sigma_);
      if (nx * ny * nz < N_)
        throw std::runtime_error(
            "lammps: case " + c_.name + ": no lattice start: " + std::to_string(nx * ny * nz) +
            " cells wider than " + format_g(cell) + " for N = " + std::to_string(N_) +
            " (physics.solid_fraction = " + format_g(c_.physics.solid_fraction) + " too large)");
    }
    const double cx = L_ / nx, cy = g.h / ny, cz = d3 ? L_ / nz : L_;
    std::vector<std::int64_t> cells(static_cast<std::size_t>(nx) * ny * nz);
    for (std::size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<std::int64_t>(i);
    for (std::size_t i = cells.size() - 1; i > 0; --i) std::swap(cells[i], cells[rng.below(i + 1)]);
    std::vector<double> xs(3 * N_), vs(3 * N_);
    for (std::int64_t i = 0; i < N_; ++i) {
      const std::int64_t k = cells[i];
      const auto ix = k % nx, iz = (k / nx) % nz, iy = k / (nx * nz);
      const auto jit = [&](double w) { return (rng.uniform() - 0.5) * (w - cell); };
      const double y = g.y_lo + (iy + 0.5) * cy + jit(cy);
      xs[3 * i] = (ix + 0.5) * cx + jit(cx);
      xs[3 * i + 1] = y;
      xs[3 * i + 2] = d3 ? (iz + 0.5) * cz + jit(cz) : 0.0;
      const double f = (y - g.y_lo) / g.h;
      const double T0 = g.T_lo + f * (g.T_hi - g.T_lo);
      const double u0 = g.walls ? g.U_lo + f * (g.U_hi - g.U_lo) : 0.0;
      vs[3 * i] = u0 + std::sqrt(T0) * rng.normal();
      vs[3 * i + 1] = std::sqrt(T0) * rng.normal();
      vs[3 * i + 2] = d3 ? std::sqrt(T0) * rng.normal() : 0.0;
    }
    build(xs, vs, nullptr);
  }

  // The nearest whole number of census periods (at least one): `run n`. With a sampler:
  // kinetic snapshots, m = max(1, ⌊n/s_k⌋) of them s_k steps apart and centred in the segment;
  // the contact census into coll_rate (weight census_weight_); in a sampling block also the
  // per-atom virial. The energy lost in collisions is the balance of the gas: wall input minus
  // the change of its kinetic energy (smooth spheres: no rotation; the spring energy of the
  // contacts open at the two ends, ~ r t_c of the kinetic energy, is left out).
  SegmentResult advance(double duration, Segment kind, LayerSampler* sampler,
                        const Tick& tick) override {
    const double period = static_cast<double>(s_n_) * dt_;
    const std::int64_t steps = s_n_ * std::max<std::int64_t>(1, std::llround(duration / period));
    if (wall_) wall_->tally_lo() = wall_->tally_hi() = WallTally{};
    const double e0 = kinetic_energy();
    seg_start_ = Lm_->update->ntimestep;
    smp_ = sampler;
    collisional_ = sampler != nullptr && kind == Segment::sample;
    period_ = collisional_ ? s_c_ : s_n_;
    snaps_ = sampler ? std::max<std::int64_t>(1, steps / s_k_) : 0;
    next_snap_ = std::max<std::int64_t>(1, (steps - s_k_ * (snaps_ - 1)) / 2);
    tick_ = &tick;
    // LAMMPS's set-up (`run 0`) resets the computes' schedules, so it comes first.
    if (setup_pending_) Lm_.cmd("run 0 post no");
    setup_pending_ = false;
    vir_->addstep(seg_start_ + period_);
    Lm_.cmd("run " + std::to_string(steps) + " pre no post no");
    smp_ = nullptr;
    collisional_ = false;
    tick_ = nullptr;
    SegmentResult r;
    r.duration = static_cast<double>(steps) * dt_;
    double e_in = 0.0;
    if (wall_) {
      r.lo = wall_->tally_lo();
      r.hi = wall_->tally_hi();
      e_in = r.lo.energy_in + r.hi.energy_in;
    }
    r.dissipated = e_in - (kinetic_energy() - e0);
    return r;
  }

  double time() const override { return static_cast<double>(Lm_->update->ntimestep) * dt_; }
  double collisions_per_particle() const override {
    return 2.0 * collisions() / static_cast<double>(N_);
  }

  // The atoms into the periodic box (as LAMMPS's pbc() would at the next re-neighbouring) and a
  // full set-up before the next segment: the future then depends only on x, v, ω, the step and
  // the wall stream, which save() stores.
  void boundary() override {
    LAMMPS_NS::Atom* at = Lm_->atom;
    const LAMMPS_NS::Domain* dom = Lm_->domain;
    for (int i = 0; i < at->nlocal; ++i)
      for (int a = 0; a < 3; ++a) {
        if (!dom->periodicity[a]) continue;
        double& x = at->x[i][a];
        if (x < dom->boxlo[a]) x += dom->prd[a];
        if (x >= dom->boxhi[a]) x = std::max(x - dom->prd[a], dom->boxlo[a]);
      }
    setup_pending_ = true;
  }

  // Atoms by ID (x, v, ω exactly), the step counter, the contact count and the wall's stream.
  void save(Checkpoint& k) override {
    const LAMMPS_NS::Atom* at = Lm_->atom;
    std::vector<double> x(3 * N_), v(3 * N_), w(3 * N_);
    for (int i = 0; i < at->nlocal; ++i) {
      const std::size_t t = 3 * static_cast<std::size_t>(at->tag[i] - 1);
      for (int d = 0; d < 3; ++d)
        x[t + d] = at->x[i][d], v[t + d] = at->v[i][d], w[t + d] = at->omega[i][d];
    }
    k.f64["x"] = std::move(x), k.f64["v"] = std::move(v), k.f64["omega"] = std::move(w);
    k.put_int("step", Lm_->update->ntimestep);
    k.put_int("contacts", contacts_);
    if (wall_) k.put_rng("wall_rng", wall_->rng().state());
  }

  // The model re-created with the atoms exactly as stored (by ID), at the stored step.
  void load(const Checkpoint& k) override {
    const auto& x = k.array("x");
    const auto& v = k.array("v");
    const auto& w = k.array("omega");
    const std::size_t n3 = 3 * static_cast<std::size_t>(N_);
    if (x.size() != n3 || v.size() != n3 || w.size() != n3)
      throw std::runtime_error("lammps: checkpoint particle count differs");
    build(x, v, &k);
    LAMMPS_NS::Atom* at = Lm_->atom;
    for (std::int64_t t = 1; t <= N_; ++t) {
      const int i = at->map(static_cast<LAMMPS_NS::tagint>(t));
      if (i < 0) throw std::runtime_error("lammps: atom " + std::to_string(t) + " not re-created");
      for (int d = 0; d < 3; ++d) at->omega[i][d] = w[3 * (t - 1) + d];
    }
    if (wall_) wall_->rng().set_state(k.get_rng("wall_rng"));
    contacts_ = k.get_int("contacts");
  }

  std::string fingerprint() const override {
    return "phi=" + format_g(c_.physics.solid_fraction) + " t_c=" + num(t_c_) + " dt=" + num(dt_) +
           " s_k=" + std::to_string(s_k_);
  }

  void fill_meta(RunMeta& m) const override {
    m.version += ", LAMMPS " + std::to_string(Lm_->num_ver);
    m.steady_state += "; t_c = " + num(t_c_) + ", dt = " + num(dt_);
    // Pair collisions over the whole run from the contact census (an estimate, not a count).
    m.cost.collisions = std::llround(collisions());
    m.cost.particle_moves = N_ * static_cast<std::int64_t>(Lm_->update->ntimestep);
  }

 private:
  // Height of an atom in the slab. Without walls y is periodic, and LAMMPS wraps atoms back
  // into the box only when it rebuilds neighbour lists, so an atom may sit up to half a skin
  // beyond y_hi (or below y_lo): its periodic image is what the layers must see.
  double y_of(double y) const {
    const Geometry& g = setup_.geometry;
    if (g.walls || (y >= g.y_lo && y < g.y_hi)) return y;
    return y - g.h * std::floor((y - g.y_lo) / g.h);
  }

  // Pair collisions so far (warm-up included), from the contact census: an estimate.
  double collisions() const { return static_cast<double>(contacts_) * census_weight_; }

  double kinetic_energy() const {
    const LAMMPS_NS::Atom* at = Lm_->atom;
    double e = 0.0;
    for (int i = 0; i < at->nlocal; ++i) {
      const double* v = at->v[i];
      e += 0.5 * at->rmass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    return e;
  }

  // The LAMMPS model with atoms 1..N at xs, vs (3 per atom, by ID); `k`: the checkpoint to
  // take the step counter from. The first segment runs LAMMPS's full set-up.
  void build(const std::vector<double>& xs, const std::vector<double>& vs, const Checkpoint* k) {
    const Geometry& g = setup_.geometry;
    const int d = c_.physics.d;
    sphere_model(Lm_, g.walls ? "p f p" : "p p p", 0.0, L_, g.y_lo, g.y_hi, d == 3 ? 0.0 : -0.5,
                 d == 3 ? L_ : 0.5, d);
    Lm_.cmd("atom_modify sort 0 0.0");  // atoms stay in ID order (bit-identical resume)
    std::vector<int> types(N_, 1);
    std::vector<LAMMPS_NS::tagint> ids(N_);
    for (std::int64_t i = 0; i < N_; ++i) ids[i] = static_cast<LAMMPS_NS::tagint>(i + 1);
    if (lammps_create_atoms(Lm_.get(), static_cast<int>(N_), ids.data(), types.data(), xs.data(),
                            vs.data(), nullptr, 0) != N_)
      throw std::runtime_error("lammps: create_atoms did not create all atoms");
    if (k != nullptr) Lm_.cmd("reset_timestep " + std::to_string(k->get_int("step")));
    set_spheres(Lm_, sigma_, d);
    hooke_pair(Lm_, g.alpha, t_c_);
    // Skin of one diameter: few neighbours at this dilution, rare rebuilds.
    Lm_.cmd("neighbor " + num(sigma_) + " bin");
    Lm_.cmd("neigh_modify delay 0 every 1 check yes");
    Lm_.cmd("fix integrate all nve/sphere");
    if (d == 2) Lm_.cmd("fix plane all enforce2d");
    if (g.walls) {
      Lm_.cmd("fix walls all wall/thermal " + num(g.y_lo) + " " + num(g.T_lo) + " " + num(g.U_lo) +
              " " + num(g.y_hi) + " " + num(g.T_hi) + " " + num(g.U_hi) + " " + std::to_string(d) +
              " " + std::to_string(seed_ ^ 0x5DEECE66DULL));
      wall_ = Lm_.fix<FixWallThermal>("walls");
    }
    Lm_.cmd("compute vir all stress/atom NULL pair");
    Lm_.cmd("fix hook all granval/hook");
    auto* hook = Lm_.fix<FixGranvalHook>("hook");
    const int ivir = Lm_->modify->find_compute("vir");
    if (hook == nullptr || ivir < 0 || (g.walls && wall_ == nullptr))
      throw std::logic_error("lammps: granval styles not found");
    vir_ = Lm_->modify->compute[ivir];
    hook->callback = [this] { on_step(); };
    Lm_.cmd("timestep " + num(dt_));
    Lm_.cmd("thermo 0");
    setup_pending_ = true;
  }

  // fix granval/hook: called at the end of every step.
  void on_step() {
    const LAMMPS_NS::bigint step = Lm_->update->ntimestep;
    const std::int64_t k = step - seg_start_;
    LAMMPS_NS::Atom* at = Lm_->atom;
    double** x = at->x;
    double** v = at->v;
    if (snaps_ > 0 && k == next_snap_) {
      for (int i = 0; i < at->nlocal; ++i) smp_->add(y_of(x[i][1]), {v[i][0], v[i][1], v[i][2]});
      smp_->end_snapshot();
      next_snap_ += s_k_;
      --snaps_;
    }
    if (k % period_ != 0) return;
    Lm_->modify->clearstep_compute();
    vir_->compute_peratom();
    double** S = vir_->array_atom;  // stress·volume = −(virial), per atom
    const bool census = k % s_n_ == 0;
    const double w = static_cast<double>(period_) * dt_;
    for (int i = 0; i < at->nlocal; ++i) {
      const double W[6] = {-S[i][0], -S[i][1], -S[i][2], -S[i][3], -S[i][4], -S[i][5]};
      if (W[0] == 0.0 && W[1] == 0.0 && W[2] == 0.0) continue;  // not in contact
      if (collisional_) {
        // LAMMPS heat/flux convention: per-atom collisional energy flux W·v (lab frame).
        const Vec3 J{W[0] * v[i][0] + W[3] * v[i][1] + W[4] * v[i][2],
                     W[3] * v[i][0] + W[1] * v[i][1] + W[5] * v[i][2],
                     W[4] * v[i][0] + W[5] * v[i][1] + W[2] * v[i][2]};
        add_virial(*smp_, y_of(x[i][1]), W, J, w);
      }
      if (census) {
        ++contacts_;
        if (smp_) smp_->add_collision(y_of(x[i][1]), census_weight_);
      }
    }
    Lm_->modify->addstep_compute(step + period_);
    if (census && tick_ != nullptr) (*tick_)();
  }

  const cases::Case& c_;
  std::uint64_t seed_;
  std::int64_t N_;
  MethodSetup setup_;
  double sigma_ = 0, L_ = 0, t_c_ = 0, dt_ = 0, census_weight_ = 1;
  std::int64_t s_c_ = 1, s_n_ = 4, s_k_ = 4;
  Instance Lm_;
  FixWallThermal* wall_ = nullptr;
  LAMMPS_NS::Compute* vir_ = nullptr;
  bool setup_pending_ = true;  // the next segment starts with LAMMPS's set-up (run 0)
  // The current segment (read by on_step).
  LayerSampler* smp_ = nullptr;
  const Tick* tick_ = nullptr;
  LAMMPS_NS::bigint seg_start_ = 0;
  std::int64_t period_ = 4, snaps_ = 0, next_snap_ = 0;
  bool collisional_ = false;
  std::int64_t contacts_ = 0;  // contacting atoms counted by the census, whole run
};

class LammpsSimulator final : public Simulator {
 public:
  std::string_view name() const override { return "lammps"; }
  bool one_run_at_a_time() const override { return true; }
  LayerProfiles run(const cases::Case& c, const RunOptions& opt) override {
    const cases::Case k = with_particles(c, opt, &cases::Case::lammps);
    // One LAMMPS run at a time in a process: lammps_mpi_init initialises MPI on first use
    // (two threads doing it abort the process: "MPI_Init … more than once") and the MPI
    // library is not initialised for concurrent calls. Other methods still run alongside.
    static std::mutex one_at_a_time;
    const std::lock_guard<std::mutex> lock(one_at_a_time);
    Method m(k, opt.seed);
    return run_driver(k, opt, m.setup(), m);
  }
};

}  // namespace
}  // namespace granval::sim::lammps

namespace granval::sim {

std::unique_ptr<Simulator> make_lammps() {
  return std::make_unique<lammps::LammpsSimulator>();
}

}  // namespace granval::sim
