// The parts of `granval validate` that plan, run-planned and collect (cmd_plan.cpp) and the MPI
// hand-out (mpi_sweep.cpp) share with it: its options, the harness options they give, the plan
// printed before any run, and the report written after the judging (cmd_validate.cpp).
#pragma once

#include <string>
#include <vector>

#include "commands.hpp"
#include "granval/validation/harness.hpp"

namespace granval::cli {

struct Options {
  std::string preset = "default";
  std::string cases_glob, method, library, baselines, runs, out, rules;
  int jobs = 1;
  bool json = false, reuse = false, reuse_only = false, simulate_only = false;
  bool no_theory = false, theory_only = false, no_figures = false, no_report = false;
  bool check_power = false;
  bool mpi = false;    // validate --mpi (mpi_sweep.hpp)
  std::string budget;  // --budget 20m
  bool force = false;
  std::string seed = "1";
  // list-tests
  std::string granval, label = "validation", output;
};

// The case library: --library, else cases/ found upward from the working directory, else from
// the executable (build/bin/granval → ../../cases).
std::string find_library(const std::string& given);
std::string now_utc();
// The harness options of the command line; `out` is the output directory.
validation::HarnessOptions harness_options(const Options& o, const std::string& out);
// "granval <sub> --preset …": the command recorded in the report.
std::string command_line(const char* sub, const Options& o);
// An output directory that can be written, checked before any work (issue 13).
void prepare_dir(const std::string& dir, const char* flag);
// Whether the glob of --rules names a rule of some planned run or sweep.
bool any_rule_matches(const validation::Plan& plan, const std::string& glob);
// The options shared by validate, plan, baseline update and list-tests.
void add_common(CLI::App* sub, Options& o);
// The plan on stderr before any run (estimates, ETA on o.jobs jobs, --budget); 2 when it
// exceeds the budget and cannot be fitted to it (without --force), else 0.
int check_plan(const validation::Harness& harness, validation::Plan& plan, const Options& o,
               const char* who = "granval validate");
// After the judging: the theory checks (unless --no-theory or --rules), results.h5, the
// figures and report.md in `out` (unless --no-report), the table (or --json) on stdout; returns
// the exit status of validate (exit_status, --check-power).
int finish_report(const Options& o, validation::ValidationReport& rep, const std::string& out,
                  const std::string& library, const char* who = "granval validate");

}  // namespace granval::cli
