// Placeholder until this command is built; replaced by its owner.
#include "commands.hpp"
namespace granval::cli {
Command add_measure(CLI::App& app) {
  auto* sub = app.add_subcommand("measure", "(not built yet)");
  return {sub, []() -> int { throw UsageError("granval measure: not built yet"); }};
}
}  // namespace granval::cli
