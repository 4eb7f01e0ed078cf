// Placeholder until this command is built; replaced by its owner.
#include "commands.hpp"
namespace granval::cli {
Command add_run(CLI::App& app) {
  auto* sub = app.add_subcommand("run", "(not built yet)");
  return {sub, []() -> int { throw UsageError("granval run: not built yet"); }};
}
}  // namespace granval::cli
