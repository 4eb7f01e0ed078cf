// The granval command line: one file per subcommand, each adding itself to the CLI11 app and
// returning the function that runs it once the arguments are parsed.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace granval::cli {

// A subcommand and the function that runs it (returns the process exit status).
struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

// Bad input from the user (arguments, case files, missing files): main prints the one-line
// message and exits with status 2 (DESIGN conventions).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Argument checks (args.cpp); each throws UsageError "<cmd>: <flag> <value>: <what was expected>".
// --seed as typed: a non-negative integer that fits 64 bits (CLI11 would wrap "-1"); cmd ""
// for no prefix.
std::uint64_t parse_seed(const std::string& cmd, const std::string& text);
// An output file that can be created: not a directory, in an existing directory we can write.
void check_output_file(const std::string& cmd, const char* flag, const std::string& path);
// An input file that exists and is a regular file (not a directory, FIFO or device).
void check_input_file(const std::string& cmd, const std::string& path, const char* what);

Command add_theory(CLI::App& app);      // cmd_theory.cpp: granval theory
Command add_phase(CLI::App& app);       // cmd_theory.cpp: granval phase
Command add_run(CLI::App& app);         // cmd_run.cpp: granval run
Command add_measure(CLI::App& app);     // cmd_measure.cpp: granval measure
Command add_validate(CLI::App& app);    // cmd_validate.cpp: granval validate
Command add_plan(CLI::App& app);        // cmd_plan.cpp: granval plan
Command add_run_planned(CLI::App& app);  // cmd_plan.cpp: granval run-planned
Command add_collect(CLI::App& app);      // cmd_plan.cpp: granval collect
Command add_baseline(CLI::App& app);    // cmd_validate.cpp: granval baseline update
Command add_list_tests(CLI::App& app);  // cmd_validate.cpp: granval list-tests
Command add_vocabulary(CLI::App& app);  // cmd_vocabulary.cpp: granval vocabulary
Command add_tradeoff(CLI::App& app);    // cmd_tradeoff.cpp: granval tradeoff

}  // namespace granval::cli
