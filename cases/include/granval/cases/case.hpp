// A validation case: the physics of one Couette–Fourier flow (SPEC §1, §7), how each method
// resolves it, and the rules that judge the result. Plain data: parsed once from TOML by
// cases::load_case() and passed down; simulators read physics/sampling/<method>, validation
// reads rules and expected_class.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/vocabulary.hpp"

namespace granval::cases {

// Physics in the case file's units (SPEC §7): velocities in sqrt(2 T-/m), h in the mean free
// path λ̄ at the mean density, temperatures relative to the cold wall T- (T- = 1).
struct Physics {
  int d = 3;                     // 2 (disks) or 3 (spheres)
  double alpha = 0.9;            // coefficient of normal restitution, 0 < α <= 1
  double T_ratio = 10.0;         // T+/T-, > 0 (T+ is the wall at y = +h/2)
  double dU = 0.0;               // (U+ - U-)/sqrt(2T-/m)
  double U_mean = 0.0;           // (U+ + U-)/2 in sqrt(2T-/m); 0 = symmetric U± = ±ΔU/2
  double h = 15.0;               // wall separation in λ̄ (mean free paths at mean density)
  bool walls = true;             // false: periodic box, no walls (homogeneous cooling)
  double solid_fraction = 7e-3;  // MD / DEM only: volume (d=3) or area (d=2) fraction
};

// Layer sampling and run length, shared by every simulator (one sampler, SPEC §6).
// Times are in the internal unit λ̄ / sqrt(T-/m).
struct Sampling {
  int layers = 25;               // sampling layers across h
  int blocks = 16;               // independent time blocks (error bars from their spread)
  double warmup_min = 200.0;     // shortest warm-up before steady-state checks start
  double warmup_max = 2000.0;    // give up (error) if not steady by then
  double block_time = 50.0;      // duration of one sampling block
  double sample_interval = 0.0;  // time between snapshots; 0 = method default
  // CPU seconds one run may take (thread CPU time; `granval run --max-cpu` replaces it): 4 h,
  // above every run of the release preset at its rules' needs (bench/RESULTS.md), far below
  // the days an unbounded case would take. Reached while sampling, the run ends with the blocks
  // it has; before, it stops with a message naming the budget.
  double max_cpu = 14400.0;
  // Wall seconds between checkpoints of `granval run --checkpoint` (0: at every block boundary;
  // always one at the end); `--checkpoint-every` replaces it.
  double checkpoint_every = 0.0;
  // The gas a walls case starts from: the Couette–Fourier state of theory::couette_state
  // (SPEC §5 profiles with Grad's γ; a warm start) or uniform density with T and u_x linear
  // between the walls. Without walls the start is uniform either way.
  enum class Start { theory, linear } start = Start::theory;
};

struct DsmcSettings {
  std::int64_t N = 200000;     // simulated particles (seed: 2×10⁵)
  double cells_per_mfp = 3.0;  // collision cells per local mean free path (cell <= λ/3)
  // Time step as a fraction of the shortest local mean collision time. 0.2 (the trade study of
  // system A, bench/RESULTS.md "Trade studies"): against dt = 0.05 it halves the CPU and moves
  // γ by −4e−5 ± 4e−5, η* by +0.09%, θ_x, θ_y by < 1e−4 (fits c dt², 4 seeds). The 2.3% fast
  // homogeneous cooling once seen at 0.2 was block-time bookkeeping (fixed); the scheme's own
  // error in ζ* is −0.66% at 0.2, −0.23% at 0.05 (sim/dsmc/tests/release/
  // test_dsmc_cooling_dt.cpp), so homogeneous_cooling.toml keeps 0.05.
  double dt_per_tcoll = 0.2;
};

struct EdmdSettings {
  std::int64_t N = 20000;  // particles (seed: 10⁴–10⁵)
  double aspect = 1.0;     // Lx/Lz of the periodic cross-section (d=3)
  bool tc_model = false;   // TC model against inelastic collapse (off by default)
  double t_c = 0.0;        // TC time, internal units (0 = method default)
};

struct LammpsSettings {
  std::int64_t N = 2000;            // particles (DEM is expensive: small N)
  double contact_time = 0.0;        // t_c, internal units (0 = method default)
  double steps_per_contact = 20.0;  // t_c / dt
};

// A rule's tolerance (STYLE §4): pass iff |measured − reference| <= n_sigma·(combined standard
// error) + abs + rel·|reference|. For the discrete quantities (class and signs) n_sigma is the
// significance a sign needs (|x| > n_sigma·σ) and abs, rel are unused.
struct Tolerance {
  ToleranceKind kind = ToleranceKind::statistical;
  double n_sigma = 2.0;
  double abs = 0.0;
  double rel = 0.0;
  std::string source;  // where the tolerance comes from: "2σ of 16 block means", ...
  // A tracked known deviation (Rule::known_deviation) must match the deviation recorded in the
  // baseline within track_sigma·(combined error of both runs): a regression band, 3σ like the
  // baseline rules, so that re-recording after an independent run rarely trips it.
  double track_sigma = 3.0;
};

// One validation rule: what is compared, against what, with which tolerance. Written once, in a
// rule set (cases/rules/*.toml) or a case file; validation::judge interprets it.
struct Rule {
  std::string id;  // unique within the case, e.g. "eta_vs_grad"
  Quantity quantity = Quantity::a;
  Reference reference = Reference::exact;
  Tolerance tol;
  // A miss is a known deviation, not a failure, as long as it matches the deviation recorded
  // in the baseline (validation/README.md: tracked known deviations).
  bool known_deviation = false;
  bool report_only = false;     // judged and reported, never fails (exempt from the power check)
  std::vector<Method> methods;  // empty = every method of the case
  std::optional<double> value;  // reference value for reference = exact
  // Presets in which the rule is judged; empty = every preset. For checks that a preset's
  // resolution cannot decide (e.g. a boundary class at CI size): skipped elsewhere.
  std::vector<std::string> presets;
  std::string origin;  // the file that defines it: "rules/grad.toml", "system_A.toml", …
};

struct Case {
  std::string name;                    // e.g. "system_A"
  std::string source;                  // file it was read from ("" if built in code)
  std::vector<std::string> rule_sets;  // the rule sets it uses (cases/rules/<name>.toml)
  std::string description;
  Physics physics;
  Sampling sampling;
  DsmcSettings dsmc;
  EdmdSettings edmd;
  LammpsSettings lammps;
  std::optional<std::string> expected_class;  // seed's class, e.g. "CTy" (SPEC §7)
  std::vector<Method> methods{Method::dsmc};  // methods this case runs with
  std::vector<Rule> rules;
};

// Particles per method, at most (cases/README.md): beyond it a run cannot fit this project's
// machines (2 cores, 24 GiB; DSMC holds about 70 bytes per particle, EDMD and LAMMPS more).
inline constexpr std::int64_t kMaxParticles = 100000000;

// LAMMPS's lattice start: cells wider than kLatticeCell diameters, so the most cells across a
// side of length `side` is ceil(side / (kLatticeCell σ)) − 1 (0: none). One definition for the
// simulator's lattice and the loader's check that N atoms fit (cases/README.md, "Limits").
inline constexpr double kLatticeCell = 1.05;
inline std::int64_t lattice_cells_across(double side, double sigma) {
  const double k = std::ceil(side / (kLatticeCell * sigma));
  return k >= 2 && k < 1e12 ? static_cast<std::int64_t>(k) - 1 : 0;
}

// The particle number of a method's settings.
inline std::int64_t particles(const Case& c, Method m) {
  switch (m) {
    case Method::dsmc:
      return c.dsmc.N;
    case Method::edmd:
      return c.edmd.N;
    case Method::lammps:
      return c.lammps.N;
  }
  return 0;
}
inline void set_particles(Case& c, Method m, std::int64_t N) {
  switch (m) {
    case Method::dsmc:
      c.dsmc.N = N;
      break;
    case Method::edmd:
      c.edmd.N = N;
      break;
    case Method::lammps:
      c.lammps.N = N;
      break;
  }
}

}  // namespace granval::cases
