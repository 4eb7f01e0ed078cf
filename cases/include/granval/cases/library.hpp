// The case library around the single-case loader (schema in cases/README.md): presets that
// scale the resolution and select cases, sweeps (series of cases judged together) and file
// discovery. Everything here is plain data parsed strictly, like load_case. The rule vocabulary
// is vocabulary.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/cases/load.hpp"

namespace granval::cases {

// A preset (cases/presets.toml): which cases run and at what resolution. Resolution is scaled,
// never set per case: N → max(N_min, round(N · N_scale)) for every method, blocks replaced when
// given, block_time and warm-up times multiplied by their scales.
struct Preset {
  std::string name;
  std::string description;
  std::vector<std::string> cases;   // glob patterns on case names ("system_*")
  std::vector<std::string> sweeps;  // glob patterns on sweep names
  std::vector<Method> methods;      // methods run (intersected with each case's); empty = all
  // Globs on "<case>.<method>": runs added although their method is not in `methods`
  // (the ci preset's MD and LAMMPS cross-checks).
  std::vector<std::string> extra_runs;
  double N_scale = 1.0;
  std::int64_t N_min = 0;
  std::optional<int> blocks;
  double block_time_scale = 1.0;
  double warmup_scale = 1.0;
  double budget_min = 0.0;  // documented wall-clock budget on 2 cores (minutes), not enforced
  // accuracy = "rules" (issue 12): each run's accuracy is derived from the rules that read it
  // (validation/needs.hpp): N is the cheapest of the preset's N and its fractions whose bias
  // is small beside the rules' bands, `blocks` is the least number of sampling blocks, and a
  // run samples until its rules' needs are met. "fixed" (default): N and blocks as given.
  bool accuracy_from_rules = false;
  // extrapolate = true (issue 12, item 4): rules against theory compare it with the measured
  // values less the bias the method's trade model gives at the run's settings (Δt, Δx → 0,
  // N → ∞ for DSMC), the bias's error inside the band (validation/judge.hpp).
  bool extrapolate = false;
};

std::vector<Preset> load_presets(const std::string& path);  // throws CaseError
Preset find_preset(const std::vector<Preset>& presets, const std::string& name);
// The case at the preset's resolution; the result is range-checked again (check_case).
Case apply_preset(const Case& c, const Preset& p);

// A sweep (cases/sweeps/*.toml): cases judged together by rules that need several of them,
// e.g. where γ changes sign along increasing a. Members are either named case files or a grid
// over a base case (one member per combination of alpha × T_ratio × dU).
struct Sweep {
  std::string name, source, description;
  std::vector<std::string> members;    // case names (named form) — empty for a grid
  std::vector<Case> grid_cases;        // expanded grid members (grid form)
  std::vector<std::string> rule_sets;  // cases/rules/<name>.toml
  std::vector<Rule> rules;             // quantities of Scope::sweep only
};

Sweep load_sweep(const std::string& path);  // throws CaseError

// Case files and sweep files of a library directory (cases/): *.toml directly under it except
// presets.toml, and sweeps/*.toml. Sorted by name.
std::vector<std::string> case_files(const std::string& dir);
std::vector<std::string> sweep_files(const std::string& dir);
// Shell-style glob on a whole name: *, ?, [a-z] and [!…] classes (fnmatch(3)).
bool glob_match(const std::string& pattern, const std::string& name);

}  // namespace granval::cases
