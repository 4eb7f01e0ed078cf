// plan.json (issue 16): the runs of a validation written down, so that each can run on its own —
// `granval plan` writes it, `granval run-planned DIR/plan.json --index I` runs one entry (a Slurm
// array task, a GNU parallel job), `granval collect DIR` judges what has finished. The file
// holds the harness's choices of every run (case, method, seed, N, blocks, the accuracy plan of
// accuracy = "rules", a --budget's CPU allowance, the estimate) and the fingerprints of the case
// files and trade models they were made from. A run is re-made from the case files through the
// same Harness::plan() and checked against its entry before it runs (replan), so every path
// runs the same RunRecord through Harness::execute_one. Format: validation/README.md, "plan.json".
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "granval/validation/harness.hpp"

namespace granval::validation {

inline constexpr const char* kPlanSchema = "granval-plan/1";

struct PlannedRun {
  int index = 0;   // its place in the file (run-planned --index)
  std::string id;  // <case>.<method>: the run is stored as runs/<id>.h5 and runs/<id>.measured.json
  std::string case_name;
  cases::Method method = cases::Method::dsmc;
  std::uint64_t seed = 1;
  bool peer_only = false;
  std::int64_t N = 0;  // particles (cases::particles at the planned resolution)
  int blocks = 0;      // sampling.blocks (the least blocks with an accuracy plan)
  double block_time = 0.0;
  std::optional<AccuracyPlan> accuracy;
  double cpu_allowance_s = 0.0;  // validate --budget's cut (0: none)
  double estimate_cpu_s = 0.0;   // NaN: unknown
  std::string estimate_from;
};

struct PlanFile {
  std::string command, commit, date;  // how and when it was made
  // What re-makes the plan (HarnessOptions).
  std::string library, preset, cases_glob, rules, baselines_dir, trade_models_dir;
  std::vector<cases::Method> methods;
  bool with_peers = true;
  std::uint64_t seed = 1;
  // FNV-1a (64 bit) of every *.toml under the library, and of every file of the trade models,
  // with their relative paths: a plan of other case files is refused.
  std::string library_fingerprint, models_fingerprint;
  // The runs' estimated CPU seconds (those with an estimate; a run cut by --budget at its
  // allowance): what an allocation must hold.
  double cpu_s = 0.0;
  int unknown = 0;     // runs without an estimate
  std::vector<PlannedRun> runs;
};

// The plan file of an estimated plan made with options `o`: one entry per run, the largest
// estimated CPU first (unknown estimates count as 0), so that schedulers that start the entries
// in order start the longest first.
PlanFile plan_file(const Plan& plan, const HarnessOptions& o);
// Its JSON text: one object with the header's keys and "runs", an array with one run per line.
std::string plan_file_text(const PlanFile& f);
// Reads a plan file; throws std::invalid_argument "<path>: <what is wrong>".
PlanFile read_plan_file(const std::string& path);
// The fingerprint of the files under dir whose names end with `ext` ("" = every file).
std::string fingerprint(const std::string& dir, const std::string& ext);

// The harness options that re-make the file's plan, runs stored in runs_dir.
HarnessOptions harness_options(const PlanFile& f, const std::string& runs_dir);
// The plan re-made by h (harness_options(f, …)) and checked against the file: the same
// fingerprints and, for every entry, a run with its id and the same choices; the runs take the
// file's CPU allowance and estimate. Throws std::invalid_argument naming the first difference
// ("… make a new plan with granval plan").
Plan replan(const PlanFile& f, const Harness& h);
// Why a stored measurement is not the run of entry p (another seed or particle number), "" if
// it is.
std::string stored_run_mismatch(const PlannedRun& p, const Measurement& m);

}  // namespace granval::validation
