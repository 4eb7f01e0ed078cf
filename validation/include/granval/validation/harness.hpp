// validation::Harness, the library behind `granval validate`, `granval baseline update` and
// `granval list-tests` (issue 11): presets and case selection, the runs (simulated or reused,
// each measured once and stored beside its profiles), cross-check peers, sweeps, judging, and
// the power of every rule. The CLI parses arguments and prints; everything else is here.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/library.hpp"
#include "granval/sim/layer_profiles.hpp"
#include "granval/validation/compare.hpp"
#include "granval/validation/measurement.hpp"
#include "granval/validation/needs.hpp"

namespace granval::validation {

enum class RunMode {
  simulate,    // simulate every run
  reuse,       // use stored runs (profiles, measurement) where present, simulate the rest
  reuse_only,  // use stored runs; a missing one is an error of that run (ctest rule tests)
};

struct HarnessOptions {
  std::string library;  // the case library (cases/)
  std::string preset = "default";
  std::string cases_glob;               // "" = the preset's selection (fnmatch glob)
  std::vector<cases::Method> methods;  // only these methods (empty: all) …
  bool with_peers = true;              // … and the runs their cross-check rules compare with
  std::string runs_dir;                 // where runs are stored: <case>.<method>.h5, .measured.json
  std::string baselines_dir;            // validation/baselines
  RunMode mode = RunMode::simulate;
  std::string rules;  // glob on rule ids ("" = all)
  std::uint64_t seed = 1;
  int jobs = 1;
  std::string trade_models_dir;  // validation/trade_models: cost estimates of unseen runs
  bool keep_profiles = false;  // keep each run's profiles in memory (results.h5 needs them)
  bool progress = true;        // progress lines on stderr
};

// One case × method.
struct RunRecord {
  cases::Case c;  // at the preset's resolution
  cases::Method method = cases::Method::dsmc;
  std::uint64_t seed = 1;
  bool peer_only = false;  // run only as the reference of another method's cross-checks
  std::string error;       // the run failed (simulation, stored files): its rules fail with it
  std::optional<sim::LayerProfiles> profiles;
  std::optional<Measurement> measurement;
  std::vector<Verdict> verdicts;
  double wall_s = 0.0;  // simulate (or read) and measure
  // Harness::estimate: expected CPU seconds (NaN: unknown) and where the figure comes from.
  double estimate_cpu_s = 0.0;
  std::string estimate_from;
  // A preset with accuracy = "rules": what the run's rules need and the plan that follows
  // (needs.hpp); the run samples until the needs are met. Absent: the preset's resolution.
  std::vector<Need> needs;
  std::optional<AccuracyPlan> accuracy;
  // fit_budget: sampling beyond the least blocks ends once the run has spent this much CPU
  // (0: when its needs are met).
  double cpu_allowance_s = 0.0;
  std::string key() const { return c.name + "." + std::string(cases::name(method)); }
};

struct SweepRecord {
  std::string sweep;
  cases::Method method = cases::Method::dsmc;
  std::vector<std::string> members;
  std::vector<Verdict> verdicts;
};

// Whether a rule can fail (issue 11, item 7): its band beside the spread of its quantity.
struct RulePower {
  std::string rule_id, quantity, reference;
  int judged = 0;                     // runs (or series) where it was judged, not skipped
  double band_min = 0, band_max = 0;  // its allowed |diff| over them
  double spread = 0;                  // range of the quantity over `spread_runs` runs
  int spread_runs = 0;
  enum class Status { can_fail, vacuous, report_only, exempt, not_judged, count_ };
  Status status = Status::exempt;
  std::string why;  // for exempt and vacuous rules
};
std::string_view status_name(RulePower::Status s);

struct ValidationReport {
  std::string preset, command, commit, date;
  std::string convention;
  std::vector<Verdict> theory;  // theory self-checks
  std::vector<RunRecord> runs;
  std::vector<SweepRecord> sweeps;
  std::vector<RulePower> power;
  double wall_s = 0.0;
};

// 0: no verdict failed; 1: a verdict failed; 77: nothing was judged but something was skipped
// (ctest's SKIP_RETURN_CODE for a rule test whose one rule is skipped).
int exit_status(const ValidationReport& r);

struct Plan {
  cases::Preset preset;
  std::vector<cases::Preset> presets;  // every preset of the library (names for checks)
  std::vector<RunRecord> runs;
  std::vector<cases::Sweep> sweeps;
  // accuracy = "rules": the runs (<case>.<method>) that no selected rule reads, not simulated.
  std::vector<std::string> unread;
};

class Harness {
 public:
  explicit Harness(HarnessOptions o) : o_(std::move(o)) {}
  const HarnessOptions& options() const { return o_; }

  // The selected runs and sweeps, at the preset's resolution (with accuracy = "rules", at the
  // particle number and blocks their rules need: needs.hpp). Throws cases::CaseError for bad
  // case files or an empty selection.
  Plan plan() const;
  // The expected CPU of every run before it starts: 0 for one that will be reused; its stored
  // previous run's CPU per particle and unit time × N × (its warm-up + the planned sampling),
  // where with accuracy = "rules" the planned sampling is the particle-time the previous run's
  // needs took (its expected_blocks is set to it, within the plan's range); else the method's
  // trade model (trade_model.hpp); else NaN.
  void estimate(Plan& plan) const;
  // Simulate (or reuse) and measure every run of the plan, `jobs` at a time; a failure is
  // recorded in its run, never thrown. Progress lines carry an ETA from the estimates.
  void execute(Plan& plan) const;
  // The verdicts of the selected rules of every run and sweep, and the rules' power. The runs
  // move into the report.
  ValidationReport judge(Plan& plan) const;

  // One run of a plan, the body of execute(): simulate (or reuse, by the mode) and measure it,
  // storing runs_dir/<key>.h5 and .measured.json (each written to a temporary name and
  // renamed); a failure is recorded in r.error, never thrown. Also the run driver of
  // `granval run-planned` and of the ranks of `validate --mpi` (run_plan.hpp).
  void execute_one(RunRecord& r) const;

  std::string stored_profiles(const RunRecord& r) const;     // runs_dir/<key>.h5
  std::string stored_measurement(const RunRecord& r) const;  // runs_dir/<key>.measured.json

 private:
  HarnessOptions o_;
};

// The order execute() runs a plan in: one task per run, except that the runs of a method whose
// simulator runs one at a time in a process (sim::Simulator::one_run_at_a_time: LAMMPS) form one
// task, in sequence; tasks by their estimated CPU, largest first (unknown estimates count as 0).
// Indices into plan.runs.
std::vector<std::vector<std::size_t>> run_order(const Plan& plan);

// A plan against a wall-clock budget: the tasks of run_order, each to the first free of `jobs`
// workers at their estimated CPU; `eta_s` the makespan, `over` the runs that would end after
// budget_s (none when budget_s <= 0).
struct Schedule {
  double eta_s = 0.0, cpu_s = 0.0;
  int unknown = 0;                // runs without an estimate
  std::vector<std::size_t> over;  // indices into plan.runs
};
Schedule schedule(const Plan& plan, int jobs, double budget_s);

// A plan of accuracy = "rules" fitted to a budget (validate --budget): every run samples its
// least blocks; of the sampling beyond them that its needs ask, every run keeps at most the
// same CPU (cap_s), the largest cap whose schedule ends within budget_s: the runs that ask
// less keep all of it, the most expensive are cut first. The cut runs get their least CPU +
// cap_s as their allowance (RunRecord::cpu_allowance_s) and end sampling there, needs met or
// not (the run's stop note says which were not). fits = false when even the least blocks do
// not fit; cap_s = infinity and no cut when the whole plan fits.
struct BudgetFit {
  bool fits = true;
  double cap_s = std::numeric_limits<double>::infinity();
  Schedule least, fitted;        // at the least blocks; at the cap
  std::vector<std::size_t> cut;  // indices into plan.runs
};
BudgetFit fit_budget(Plan& plan, int jobs, double budget_s);

// The power of every rule of a report (issue 11, item 7). A rule whose reference depends on
// the case (grad, ns, baseline, another method; sweep transitions) is vacuous when its band
// (allowed |diff|) reaches half the range of its quantity over the runs where it is judged
// (over every run of the report where that quantity has a value, when it is judged in fewer
// than 3): a reference in the middle of that range would then accept every case's value.
// Class, sign and trend rules compare a sign and can always fail; rules against an exact law
// have the same reference in every case, so a spread over cases says nothing about them: both
// are exempt (their band is still shown). A report-only rule is listed as such.
std::vector<RulePower> rule_power(const ValidationReport& r);

}  // namespace granval::validation
