// The LAMMPS cross-check driver (sim/lammps/README.md): builds a LAMMPS model of a Case (box,
// atoms on a jittered lattice with random velocities, pair gran/hooke from α and t_c,
// nve/sphere, fix wall/thermal, sampling hook), runs it through liblammps in this process, and
// fills LayerProfiles through the shared LayerSampler, with the shared steady-state detector,
// checkpoint format and progress line (as sim/dsmc and sim/edmd).
//
// This file includes LAMMPS headers: compile it only inside sim/lammps/ (DESIGN pitfall). The
// project headers it includes (simulator, geometry, sampler, progress, thermal wall, checkpoint,
// steady state) include no fmt.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "atom.h"
#include "compute.h"
#include "fix_wall_thermal.hpp"
#include "granval/sim/checkpoint.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/lammps.hpp"
#include "granval/sim/progress.hpp"
#include "granval/sim/run_phase.hpp"
#include "granval/sim/sampler.hpp"
#include "granval/sim/steady_state.hpp"
#include "granval/version.hpp"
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

// Common set-up: granular spheres (d = 3) or disks (d = 2, `dimension 2`: z periodic and of
// no physical extent, every z coordinate, velocity and force 0).
void sphere_model(Instance& L, const std::string& boundary, double x0, double x1, double y0,
                  double y1, double z0, double z1, int d = 3) {
  L.cmd("units lj");
  L.cmd("atom_style sphere");
  L.cmd("atom_modify map array");
  L.cmd("dimension " + std::to_string(d));
  L.cmd("boundary " + boundary);
  L.cmd("comm_modify vel yes");
  L.cmd("region box block " + num(x0) + " " + num(x1) + " " + num(y0) + " " + num(y1) + " " +
        num(z0) + " " + num(z1));
  L.cmd("create_box 1 box");
}

// Diameter sigma and mass 1: for spheres through the density 6/(π σ³); for disks directly
// (the moment of inertia does not matter: smooth particles feel no torque).
void set_spheres(Instance& L, double sigma, int d = 3) {
  L.cmd("set type 1 diameter " + num(sigma));
  if (d == 3)
    L.cmd("set type 1 density " + num(6.0 / (std::numbers::pi * sigma * sigma * sigma)));
  else
    L.cmd("set type 1 mass 1.0");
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

constexpr const char* kCheckpointKind = "lammps/1";

// One run of a Case: warm-up, steady-state test blocks (steady_state.hpp), sampling blocks,
// checkpoints at segment boundaries (checkpoint.hpp) — the same phases as DSMC and EDMD. The
// LAMMPS model is advanced in segments (`run n pre no post no`), each a whole number of contact
// censuses long, so segment boundaries fall on the census grid.
class Runner {
 public:
  Runner(const cases::Case& c, const RunOptions& opt)
      : c_(c), opt_(opt), N_(opt.N.value_or(c.lammps.N)), layers_(c.sampling.layers) {
    const cases::Physics& ph = c.physics;
    validate();
    sigma_ = sigma_for_solid_fraction(ph.d, ph.solid_fraction);
    g_ = make_geometry(ph, sigma_);
    // Cross-section (Lx = Lz for d = 3, Lx for d = 2) such that N particles give n̄ in the slab;
    // `area_` is the wall's area (its length for d = 2).
    area_ = static_cast<double>(N_) / (g_.n_mean * g_.h);
    L_ = ph.d == 3 ? std::sqrt(area_) : area_;
    // Default contact time: a fixed fraction of σ/sqrt(T_max/m), the crossing time of a thermal
    // particle at the hotter wall, since the soft-sphere error grows as t_c sqrt(T/m)/σ.
    t_c_ = c.lammps.contact_time > 0.0
               ? c.lammps.contact_time
               : kDefaultContactTimeSigma * sigma_ / std::sqrt(std::max(g_.T_lo, g_.T_hi));
    dt_ = t_c_ / c.lammps.steps_per_contact;
    // Schedules (steps): virial every s_c (≈ t_c/2, so each contact is seen about twice) while
    // sampling, contact census every s_n = 4 s_c (≈ 2 t_c, see census_weight_) in every phase,
    // kinetic snapshots every s_k (the case's sample_interval, else s_n).
    s_c_ = std::max<std::int64_t>(1, std::llround(0.5 * c.lammps.steps_per_contact));
    s_n_ = 4 * s_c_;
    s_k_ = c.sampling.sample_interval > 0.0
               ? std::max<std::int64_t>(1, std::llround(c.sampling.sample_interval / dt_))
               : s_n_;
    // Segment lengths: whole numbers of census periods.
    const auto censuses = [this](double t) {
      return std::max<std::int64_t>(1, std::llround(t / (static_cast<double>(s_n_) * dt_)));
    };
    n_block_ = s_n_ * censuses(c.sampling.block_time);
    n_sub_ = s_n_ * censuses(c.sampling.block_time / kSubBlocks);
    n_warm_ = s_n_ * static_cast<std::int64_t>(std::ceil(
                         c.sampling.warmup_min / (static_cast<double>(s_n_) * dt_) - 1e-9));
    if (s_k_ > n_sub_)
      bad("sampling.sample_interval = " + format_g(c.sampling.sample_interval) +
          " is longer than a steady-state sub-block (block_time/8 = " +
          format_g(static_cast<double>(n_sub_) * dt_) + ")");
    // A contact lasts t_c, so an atom collides at rate r if it is in contact a fraction r t_c
    // of the time; counting each contacting atom once per census, every s_n dt, counts
    // N r t_c / (s_n dt) atoms per census, which is N r/2 (pair collisions per unit time)
    // × 2 t_c/(s_n dt). Each counted atom therefore stands for s_n dt/(2 t_c) pair collisions
    // (1 when t_c/dt is even, as at the default 20).
    census_weight_ = static_cast<double>(s_n_) * dt_ / (2.0 * t_c_);
    out_.resize(c.sampling.blocks, layers_);
    out_.y_edges.resize(layers_ + 1);
    for (int k = 0; k <= layers_; ++k) out_.y_edges[k] = g_.y_lo + g_.h * k / layers_;
  }

  LayerProfiles run() {
    const double cpu0 = cpu_seconds();
    const auto wall0 = std::chrono::steady_clock::now();
    sampler_ = std::make_unique<LayerSampler>(c_.physics.d, g_.h, layers_, g_.n_mean, N_);
    if (opt_.resume && !opt_.checkpoint_path.empty() &&
        std::filesystem::exists(opt_.checkpoint_path))
      start_from(read_checkpoint(opt_.checkpoint_path));
    else
      start_fresh();
    Progress progress("lammps " + c_.name, opt_.progress);
    prog_ = &progress;
    const SteadyCriterion crit{4.0, 4.0, g_.walls};
    auto last_ck = std::chrono::steady_clock::now();
    bool stopped = false;
    const cases::Sampling& sm = c_.sampling;
    while (phase_ != kDone) {
      const std::int64_t step = Lm_->update->ntimestep;
      if (phase_ == kWarmup) {
        if (step >= n_warm_) {
          phase_ = g_.walls ? kTest : kSampling;
          if (!g_.walls) {
            warmup_time_ = time();
            steady_text_ =
                "not applicable (walls = false: homogeneous cooling); sampling from t = " +
                format_g(warmup_time_);
          }
          continue;
        }
        segment(std::min(n_block_, n_warm_ - step), nullptr, 0, false);
      } else if (phase_ == kTest) {
        if (time() >= sm.warmup_max)
          throw std::runtime_error(
              "lammps: case " + c_.name + ": no steady state by t = " + format_g(time()) +
              " (sampling.warmup_max = " + format_g(sm.warmup_max) + ") after " +
              std::to_string(tests_) + " test blocks; last test: " + last_verdict_);
        LayerProfiles sub;
        sub.resize(kSubBlocks, layers_);
        std::vector<double> diss(kSubBlocks);
        for (int s = 0; s < kSubBlocks; ++s) diss[s] = segment(n_sub_, &sub, s, false);
        const TestBlock tb = summarize(sub, diss);
        ++tests_;
        if (have_prev_) {
          const SteadyVerdict v = compare(prev_, tb, crit);
          last_verdict_ = v.text;
          if (v.steady) {
            phase_ = kSampling;
            warmup_time_ = time();
            steady_text_ = "steady at t = " + format_g(warmup_time_) + " after " +
                           std::to_string(tests_) + " test blocks of " +
                           format_g(static_cast<double>(kSubBlocks * n_sub_) * dt_) + ": " + v.text;
          }
        }
        prev_ = tb;
        have_prev_ = true;
      } else {
        segment(n_block_, &out_, blocks_done_, true);
        ++blocks_done_;
        if (blocks_done_ == sm.blocks) phase_ = kDone;
        if (opt_.stop_after_blocks && blocks_done_ == *opt_.stop_after_blocks && phase_ != kDone)
          stopped = true;
      }
      cpu_s_ += cpu_seconds() - cpu0 - cpu_counted_;
      cpu_counted_ = cpu_seconds() - cpu0;
      const auto now = std::chrono::steady_clock::now();
      wall_s_ += std::chrono::duration<double>(now - wall0).count() - wall_counted_;
      wall_counted_ = std::chrono::duration<double>(now - wall0).count();
      if (!opt_.checkpoint_path.empty() &&
          (stopped ||
           std::chrono::duration<double>(now - last_ck).count() >= opt_.checkpoint_every_s)) {
        save(opt_.checkpoint_path);
        last_ck = now;
      }
      if (stopped) break;
    }
    progress.finish(time(), coll_per_particle());
    prog_ = nullptr;

    LayerProfiles p = out_;
    if (stopped) p.keep_blocks(blocks_done_);  // the blocks completed so far
    fill_meta(p.meta, stopped);
    return p;
  }

 private:
  [[noreturn]] void bad(const std::string& what) const {
    throw std::invalid_argument("lammps: case " + c_.name + ": " + what);
  }

  void validate() const {
    const cases::Physics& ph = c_.physics;
    if (ph.d != 2 && ph.d != 3) bad("physics.d = " + std::to_string(ph.d) + ", expected 2 or 3");
    if (N_ < 2 * layers_)
      bad("lammps.N = " + std::to_string(N_) + ", expected at least 2 per layer");
    if (N_ > (1LL << 31) - 1) bad("lammps.N = " + std::to_string(N_) + " exceeds 2^31 - 1");
    if (!(c_.lammps.steps_per_contact >= 4.0))
      bad("lammps.steps_per_contact = " + format_g(c_.lammps.steps_per_contact) +
          ", expected >= 4");
    if (layers_ < 1) bad("sampling.layers must be >= 1");
    if (c_.sampling.blocks < 1) bad("sampling.blocks must be >= 1");
    if (!(c_.sampling.block_time > 0)) bad("sampling.block_time must be > 0");
    if (opt_.stop_after_blocks && *opt_.stop_after_blocks < 1)
      bad("stop_after_blocks must be >= 1");
  }

  // Height of an atom in the slab. Without walls y is periodic, and LAMMPS wraps atoms back
  // into the box only when it rebuilds neighbour lists, so an atom may sit up to half a skin
  // beyond y_hi (or below y_lo): its periodic image is what the layers must see.
  double y_of(double y) const {
    if (g_.walls || (y >= g_.y_lo && y < g_.y_hi)) return y;
    return y - g_.h * std::floor((y - g_.y_lo) / g_.h);
  }

  double time() const { return static_cast<double>(Lm_->update->ntimestep) * dt_; }
  // Pair collisions so far (warm-up included), from the contact census: an estimate.
  double collisions() const { return static_cast<double>(contacts_) * census_weight_; }
  double coll_per_particle() const { return 2.0 * collisions() / static_cast<double>(N_); }

  double kinetic_energy() const {
    const LAMMPS_NS::Atom* at = Lm_->atom;
    double e = 0.0;
    for (int i = 0; i < at->nlocal; ++i) {
      const double* v = at->v[i];
      e += 0.5 * at->rmass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    return e;
  }

  // Fresh start: atoms on a lattice of at least N cells, N cells drawn at random, each atom
  // jittered inside its cell (never closer than σ to a neighbour), velocities Maxwellian about
  // the linear profile between the walls.
  void start_fresh() {
    Rng rng(opt_.seed);
    const bool d3 = c_.physics.d == 3;
    const double a = d3 ? std::cbrt(area_ * g_.h / static_cast<double>(N_))
                        : std::sqrt(area_ * g_.h / static_cast<double>(N_));
    const int nx = std::max(1, static_cast<int>(std::ceil(L_ / a)));
    const int nz = d3 ? nx : 1;
    int ny = std::max(1, static_cast<int>(std::ceil(g_.h / a)));
    while (static_cast<std::int64_t>(nx) * ny * nz < N_) ++ny;
    const double cx = L_ / nx, cy = g_.h / ny, cz = d3 ? L_ / nz : L_;
    if (std::min({cx, cy, cz}) <= 1.05 * sigma_)
      bad("solid_fraction too large for the lattice start");
    std::vector<std::int64_t> cells(static_cast<std::size_t>(nx) * ny * nz);
    for (std::size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<std::int64_t>(i);
    for (std::size_t i = cells.size() - 1; i > 0; --i) std::swap(cells[i], cells[rng.below(i + 1)]);
    std::vector<double> xs(3 * N_), vs(3 * N_);
    for (std::int64_t i = 0; i < N_; ++i) {
      const std::int64_t k = cells[i];
      const int ix = static_cast<int>(k % nx), iz = static_cast<int>((k / nx) % nz);
      const int iy = static_cast<int>(k / (static_cast<std::int64_t>(nx) * nz));
      const auto jit = [&](double cell) { return (rng.uniform() - 0.5) * (cell - 1.05 * sigma_); };
      const double y = g_.y_lo + (iy + 0.5) * cy + jit(cy);
      xs[3 * i] = (ix + 0.5) * cx + jit(cx);
      xs[3 * i + 1] = y;
      xs[3 * i + 2] = d3 ? (iz + 0.5) * cz + jit(cz) : 0.0;
      const double f = (y - g_.y_lo) / g_.h;
      const double T0 = g_.T_lo + f * (g_.T_hi - g_.T_lo);
      const double u0 = g_.walls ? g_.U_lo + f * (g_.U_hi - g_.U_lo) : 0.0;
      vs[3 * i] = u0 + std::sqrt(T0) * rng.normal();
      vs[3 * i + 1] = std::sqrt(T0) * rng.normal();
      vs[3 * i + 2] = d3 ? std::sqrt(T0) * rng.normal() : 0.0;
    }
    build(xs, vs, nullptr);
    phase_ = kWarmup;
  }

  // Resume: the atoms exactly as stored (by atom ID), the step counter, the wall's random
  // stream and tallies, and the run's accumulators.
  void start_from(const Checkpoint& k) {
    const std::string& path = opt_.checkpoint_path;
    if (k.kind != kCheckpointKind)
      throw std::runtime_error(path + ": checkpoint kind '" + k.kind + "', expected " +
                               kCheckpointKind);
    if (k.text("fingerprint") != fingerprint())
      throw std::runtime_error(path + ": checkpoint is of another run: '" + k.text("fingerprint") +
                               "', this run: '" + fingerprint() + "'");
    const auto& x = k.array("x");
    const auto& v = k.array("v");
    const auto& w = k.array("omega");
    const std::size_t n3 = 3 * static_cast<std::size_t>(N_);
    if (x.size() != n3 || v.size() != n3 || w.size() != n3)
      throw std::runtime_error(path + ": checkpoint particle count differs");
    build(x, v, &k);
    LAMMPS_NS::Atom* at = Lm_->atom;
    for (std::int64_t t = 1; t <= N_; ++t) {
      const int i = at->map(static_cast<LAMMPS_NS::tagint>(t));
      if (i < 0) throw std::runtime_error(path + ": atom " + std::to_string(t) + " not re-created");
      for (int d = 0; d < 3; ++d) at->omega[i][d] = w[3 * (t - 1) + d];
    }
    if (wall_) {
      wall_->rng().set_state(k.get_rng("wall_rng"));
      wall_->tally_lo() = k.get_tally("tally_lo");
      wall_->tally_hi() = k.get_tally("tally_hi");
    }
    k.get_sampler("sampler", *sampler_);
    k.get_profiles(out_);
    prev_ = k.get_test_block("prev");
    phase_ = static_cast<int>(k.get_int("phase"));
    blocks_done_ = static_cast<int>(k.get_int("blocks_done"));
    tests_ = static_cast<int>(k.get_int("tests"));
    have_prev_ = k.get_int("have_prev") != 0;
    contacts_ = k.get_int("contacts");
    warmup_time_ = k.get("warmup_time"), cpu_s_ = k.get("cpu_s"), wall_s_ = k.get("wall_s");
    steady_text_ = k.text("steady_state");
    last_verdict_ = k.text("last_verdict");
  }

  // The LAMMPS model with atoms 1..N at xs, vs (3 per atom, by ID); `k`: the checkpoint to
  // take the step counter from. Ends with `run 0`, LAMMPS's full set-up, so that every
  // segment can run with `pre no`.
  void build(const std::vector<double>& xs, const std::vector<double>& vs, const Checkpoint* k) {
    const int d = c_.physics.d;
    sphere_model(Lm_, g_.walls ? "p f p" : "p p p", 0.0, L_, g_.y_lo, g_.y_hi, d == 3 ? 0.0 : -0.5,
                 d == 3 ? L_ : 0.5, d);
    std::vector<int> types(N_, 1);
    std::vector<LAMMPS_NS::tagint> ids(N_);
    for (std::int64_t i = 0; i < N_; ++i) ids[i] = static_cast<LAMMPS_NS::tagint>(i + 1);
    if (lammps_create_atoms(Lm_.get(), static_cast<int>(N_), ids.data(), types.data(), xs.data(),
                            vs.data(), nullptr, 0) != N_)
      throw std::runtime_error("lammps: create_atoms did not create all atoms");
    if (k != nullptr) Lm_.cmd("reset_timestep " + std::to_string(k->get_int("step")));
    set_spheres(Lm_, sigma_, d);
    hooke_pair(Lm_, g_.alpha, t_c_);
    // Skin of one diameter: few neighbours at this dilution, rare rebuilds.
    Lm_.cmd("neighbor " + num(sigma_) + " bin");
    Lm_.cmd("neigh_modify delay 0 every 1 check yes");
    Lm_.cmd("fix integrate all nve/sphere");
    if (d == 2) Lm_.cmd("fix plane all enforce2d");
    if (g_.walls) {
      Lm_.cmd("fix walls all wall/thermal " + num(g_.y_lo) + " " + num(g_.T_lo) + " " +
              num(g_.U_lo) + " " + num(g_.y_hi) + " " + num(g_.T_hi) + " " + num(g_.U_hi) + " " +
              std::to_string(d) + " " + std::to_string(opt_.seed ^ 0x5DEECE66DULL));
      wall_ = Lm_.fix<FixWallThermal>("walls");
    }
    Lm_.cmd("compute vir all stress/atom NULL pair");
    Lm_.cmd("fix hook all granval/hook");
    auto* hook = Lm_.fix<FixGranvalHook>("hook");
    const int ivir = Lm_->modify->find_compute("vir");
    if (hook == nullptr || ivir < 0 || (g_.walls && wall_ == nullptr))
      throw std::logic_error("lammps: granval styles not found");
    vir_ = Lm_->modify->compute[ivir];
    hook->callback = [this] { on_step(); };
    Lm_.cmd("timestep " + num(dt_));
    Lm_.cmd("thermo 0");
    Lm_.cmd("run 0 post no");
  }

  // Runs `steps` steps. With `out`, samples them into block b of it (kinetic moments, contact
  // census, wall fluxes; with `collisional` also the virial path). Returns the energy lost in
  // collisions per unit wall area and time, from the energy balance of the gas: wall input
  // minus the change of its kinetic energy (smooth spheres: no rotation; the spring energy of
  // the contacts open at the two ends, ~ r t_c of the kinetic energy, is left out).
  double segment(std::int64_t steps, LayerProfiles* out, int b, bool collisional) {
    if (wall_) wall_->tally_lo() = wall_->tally_hi() = WallTally{};
    const double e0 = kinetic_energy();
    seg_start_ = Lm_->update->ntimestep;
    sample_ = out != nullptr;
    collisional_ = sample_ && collisional;
    period_ = collisional_ ? s_c_ : s_n_;
    vir_->addstep(seg_start_ + period_);
    Lm_.cmd("run " + std::to_string(steps) + " pre no post no");
    sample_ = collisional_ = false;
    const double duration = static_cast<double>(steps) * dt_;
    const double e_in = wall_ ? wall_->tally_lo().energy_in + wall_->tally_hi().energy_in : 0.0;
    if (out != nullptr) {
      sampler_->end_block(duration, b, *out);
      for (int k = 0; k < layers_; ++k) out->at(Field::coll_rate, b, k) *= census_weight_;
      if (wall_) {
        out->wall_lo[b] = wall_flux(wall_->tally_lo(), area_, duration);
        out->wall_hi[b] = wall_flux(wall_->tally_hi(), area_, duration);
      }
    }
    return (e_in - (kinetic_energy() - e0)) / (area_ * duration);
  }

  // fix granval/hook: called at the end of every step.
  void on_step() {
    const LAMMPS_NS::bigint step = Lm_->update->ntimestep;
    const std::int64_t k = step - seg_start_;
    LAMMPS_NS::Atom* at = Lm_->atom;
    double** x = at->x;
    double** v = at->v;
    if (sample_ && k % s_k_ == 0) {
      for (int i = 0; i < at->nlocal; ++i)
        sampler_->add(y_of(x[i][1]), {v[i][0], v[i][1], v[i][2]});
      sampler_->end_snapshot();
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
        add_virial(*sampler_, y_of(x[i][1]), W, J, w);
      }
      if (census) {
        ++contacts_;
        if (sample_)
          sampler_->add_collision(y_of(x[i][1]));  // scaled by census_weight_ at block end
      }
    }
    Lm_->modify->addstep_compute(step + period_);
    if (census && prog_ != nullptr) {
      const char* phase = phase_ == kWarmup ? "warm-up" : phase_ == kTest ? "steady?" : "sampling";
      const double total = static_cast<double>(n_warm_ + c_.sampling.blocks * n_block_);
      const double done = phase_ == kSampling
                              ? static_cast<double>(n_warm_ + blocks_done_ * n_block_ + k)
                              : static_cast<double>(std::min<std::int64_t>(step, n_warm_));
      prog_->update(phase, time(), coll_per_particle(), std::min(1.0, done / total));
    }
  }

  std::string fingerprint() const {
    const cases::Physics& ph = c_.physics;
    return "lammps case=" + c_.name + " d=" + std::to_string(ph.d) +
           " alpha=" + format_g(ph.alpha) + " T_ratio=" + format_g(ph.T_ratio) +
           " dU=" + format_g(ph.dU) + " U_mean=" + format_g(ph.U_mean) + " h=" + format_g(ph.h) +
           " walls=" + std::to_string(ph.walls) + " phi=" + format_g(ph.solid_fraction) +
           " N=" + std::to_string(N_) + " t_c=" + num(t_c_) + " dt=" + num(dt_) +
           " layers=" + std::to_string(layers_) + " blocks=" + std::to_string(c_.sampling.blocks) +
           " n_block=" + std::to_string(n_block_) + " n_sub=" + std::to_string(n_sub_) +
           " s_k=" + std::to_string(s_k_) + " seed=" + std::to_string(opt_.seed);
  }

  // The whole state at a segment boundary: atoms by ID (x, v, ω), step, wall stream and
  // tallies, sampler accumulators, the blocks so far and the steady-state test state.
  void save(const std::string& path) {
    Checkpoint k;
    k.kind = kCheckpointKind;
    k.str["fingerprint"] = fingerprint();
    k.str["steady_state"] = steady_text_;
    k.str["last_verdict"] = last_verdict_;
    const LAMMPS_NS::Atom* at = Lm_->atom;
    std::vector<double> x(3 * N_), v(3 * N_), w(3 * N_);
    for (int i = 0; i < at->nlocal; ++i) {
      const std::size_t t = 3 * static_cast<std::size_t>(at->tag[i] - 1);
      for (int d = 0; d < 3; ++d)
        x[t + d] = at->x[i][d], v[t + d] = at->v[i][d], w[t + d] = at->omega[i][d];
    }
    k.f64["x"] = std::move(x), k.f64["v"] = std::move(v), k.f64["omega"] = std::move(w);
    k.put_int("step", Lm_->update->ntimestep);
    k.put_int("phase", phase_), k.put_int("blocks_done", blocks_done_);
    k.put_int("tests", tests_), k.put_int("have_prev", have_prev_ ? 1 : 0);
    k.put_int("contacts", contacts_);
    k.put("warmup_time", warmup_time_), k.put("cpu_s", cpu_s_), k.put("wall_s", wall_s_);
    if (wall_) {
      k.put_rng("wall_rng", wall_->rng().state());
      k.put_tally("tally_lo", wall_->tally_lo()), k.put_tally("tally_hi", wall_->tally_hi());
    }
    k.put_sampler("sampler", *sampler_);
    k.put_profiles(out_);
    k.put_test_block("prev", prev_);
    write_checkpoint(path, k);
  }

  void fill_meta(RunMeta& m, bool stopped) const {
    m.case_name = c_.name;
    m.method = "lammps";
    m.version = std::string(GRANVAL_VERSION) + " (" + granval::git_commit() + "), LAMMPS " +
                std::to_string(Lm_->num_ver);
    m.seed = opt_.seed;
    m.d = c_.physics.d;
    m.alpha = g_.alpha;
    m.h = g_.h;
    m.T_lo = g_.T_lo;
    m.T_hi = g_.T_hi;
    m.U_lo = g_.U_lo;
    m.U_hi = g_.U_hi;
    m.T_ratio = c_.physics.T_ratio;
    m.dU = c_.physics.dU;
    m.n_mean = g_.n_mean;
    m.sigma = sigma_;
    m.particles = N_;
    m.warmup_time = warmup_time_;
    m.block_time = static_cast<double>(n_block_) * dt_;
    m.steady_state = steady_text_ + "; t_c = " + num(t_c_) + ", dt = " + num(dt_);
    if (stopped)
      m.steady_state += "; stopped after " + std::to_string(blocks_done_) +
                        " blocks (stop_after_blocks), checkpoint " + opt_.checkpoint_path;
    m.cost.cpu_s = cpu_s_;
    m.cost.wall_s = wall_s_;
    m.cost.particles = N_;
    // Pair collisions over the whole run from the contact census (an estimate, not a count).
    m.cost.collisions = std::llround(collisions());
    m.cost.particle_moves = N_ * static_cast<std::int64_t>(Lm_->update->ntimestep);
  }

  const cases::Case& c_;
  const RunOptions& opt_;
  std::int64_t N_;
  int layers_;
  double sigma_ = 0, L_ = 0, area_ = 0, t_c_ = 0, dt_ = 0, census_weight_ = 1;
  Geometry g_;
  std::int64_t s_c_ = 1, s_n_ = 4, s_k_ = 4, n_block_ = 4, n_sub_ = 4, n_warm_ = 0;
  Instance Lm_;
  FixWallThermal* wall_ = nullptr;
  LAMMPS_NS::Compute* vir_ = nullptr;
  std::unique_ptr<LayerSampler> sampler_;
  Progress* prog_ = nullptr;
  LayerProfiles out_;
  // The current segment (read by on_step).
  LAMMPS_NS::bigint seg_start_ = 0;
  std::int64_t period_ = 4;
  bool sample_ = false, collisional_ = false;
  // Run state (checkpointed).
  int phase_ = kWarmup, blocks_done_ = 0, tests_ = 0;
  bool have_prev_ = false;
  TestBlock prev_;
  std::int64_t contacts_ = 0;
  double warmup_time_ = 0, cpu_s_ = 0, wall_s_ = 0, cpu_counted_ = 0, wall_counted_ = 0;
  std::string steady_text_, last_verdict_ = "(none yet)";
};

class LammpsSimulator final : public Simulator {
 public:
  std::string_view name() const override { return "lammps"; }
  LayerProfiles run(const cases::Case& c, const RunOptions& opt) override {
    return Runner(c, opt).run();
  }
};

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
