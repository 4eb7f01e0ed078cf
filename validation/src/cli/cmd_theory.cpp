// Placeholder until this command is built; replaced by its owner.
#include "commands.hpp"
namespace granval::cli {
Command add_theory(CLI::App& app) {
  auto* sub = app.add_subcommand("theory", "(not built yet)");
  return {sub, []() -> int { throw UsageError("granval theory: not built yet"); }};
}
Command add_phase(CLI::App& app) {
  auto* sub = app.add_subcommand("phase", "(not built yet)");
  return {sub, []() -> int { throw UsageError("granval phase: not built yet"); }};
}
}  // namespace granval::cli
