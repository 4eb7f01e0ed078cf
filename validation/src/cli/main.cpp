// granval: validation and regression harness for granular kinetic theory.
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "granval/cases/load.hpp"

int main(int argc, char** argv) {
  using namespace granval::cli;
  CLI::App app{
      "granval: Navier–Stokes and Grad theory of granular Couette–Fourier flow, "
      "checked against DSMC, event-driven MD and LAMMPS"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("granval ") + GRANVAL_VERSION);

  std::vector<Command> commands;
  for (auto add :
       {add_theory, add_phase, add_run, add_measure, add_validate, add_plan, add_run_planned,
        add_collect, add_baseline, add_list_tests, add_vocabulary, add_tradeoff})
    commands.push_back(add(app));

  // CLI11 reports an unknown command as "A subcommand is required"; name it instead.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const auto& c : commands) {
      known = known || c.sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + c.sub->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "granval: error: unknown command %s, expected one of: %s\n", argv[1],
                   names.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "granval: error: %s (see granval --help)\n", e.what());
    return 2;
  }

  try {
    for (const auto& c : commands)
      if (c.sub->parsed()) return c.run();
    return 2;
  } catch (const granval::cases::CaseError& e) {
    std::fprintf(stderr, "granval: error: %s\n", e.what());
    return 2;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "granval: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granval: error: %s\n", e.what());
    return 1;
  }
}
