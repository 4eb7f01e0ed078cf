// Placeholder until this command is built; replaced by its owner.
#include "commands.hpp"
namespace granval::cli {
Command add_validate(CLI::App& app) {
  auto* sub = app.add_subcommand("validate", "(not built yet)");
  return {sub, []() -> int { throw UsageError("granval validate: not built yet"); }};
}
Command add_baseline(CLI::App& app) {
  auto* sub = app.add_subcommand("baseline", "(not built yet)");
  return {sub, []() -> int { throw UsageError("granval baseline: not built yet"); }};
}
}  // namespace granval::cli
