// granval run CASE.toml --method M: simulate one case, store its profiles, measure them
// (validation::measure) and print a one-line summary or one JSON object (run_json.hpp). With
// --target, sample until the named standard errors are reached (exit 3 if they are not, within
// --max-cpu or --max-blocks).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "granval/cases/load.hpp"
#include "granval/sim/checkpoint.hpp"
#include "granval/sim/h5io.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/validation/measure.hpp"
#include "granval/validation/run_json.hpp"
#include "granval/validation/summary.hpp"
#include "granval/validation/targets.hpp"

namespace granval::cli {
namespace {

struct RunArgs {
  std::string case_path, method = "dsmc", out, checkpoint, target;
  std::string seed = "1";
  std::vector<std::string> settings;  // --set table.key=value
  std::optional<std::int64_t> N;
  double max_cpu = 0;
  double checkpoint_every = -1;  // wall seconds between checkpoints (-1: the case's)
  int max_blocks = 1024;
  int threads = 1;
  bool json = false, resume = false, quiet = false;
};

// Exit status of a run whose --target was not met (README, validation/README.md).
constexpr int kTargetNotMet = 3;

// A checkpoint to resume from, read in full before any work: a file that is no checkpoint, or
// one written by another method, is bad input. (Whether it is of this very case is decided by
// the method's own fingerprint, when it loads it.)
void check_checkpoint(const std::string& path, const std::string& method) {
  sim::Checkpoint k;
  try {
    k = sim::read_checkpoint(path);
  } catch (const std::exception& e) {
    throw UsageError(
        fmt::format("granval run: --checkpoint {}: not a checkpoint ({})", path, e.what()));
  }
  if (k.kind.rfind(method + "/", 0) != 0)
    throw UsageError(fmt::format(
        "granval run: --checkpoint {}: a {} checkpoint, expected one written by --method {}", path,
        k.kind, method));
}

int run_case(const RunArgs& a) {
  const char* cmd = "granval run";
  const std::uint64_t seed = parse_seed(cmd, a.seed);
  if (!std::filesystem::exists(a.case_path))
    throw UsageError(fmt::format("granval run: {}: no such file", a.case_path));
  if (a.resume && a.checkpoint.empty())
    throw UsageError("granval run: --resume needs --checkpoint FILE");
  if (a.threads > 1 && a.method != "dsmc")
    throw UsageError(fmt::format("granval run: --threads {}: only dsmc runs one case on several "
                                 "threads ({} runs on one)",
                                 a.threads, a.method));
  if (a.N && *a.N <= 0) throw UsageError(fmt::format("granval run: --N = {}, expected > 0", *a.N));
  std::unique_ptr<sim::Simulator> simulator;
  try {
    simulator = sim::make_simulator(a.method);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("granval run: --method: ") + e.what());
  }
  const cases::Case c = cases::load_case(a.case_path, a.settings);  // CaseError → exit 2
  if (a.N) {
    // --N replaces the method's N; the case's own range check decides (particles per layer,
    // the particle limit), before any work.
    cases::Case with = c;
    switch (*cases::method_from_name(a.method)) {
      case cases::Method::dsmc:
        with.dsmc.N = *a.N;
        break;
      case cases::Method::edmd:
        with.edmd.N = *a.N;
        break;
      case cases::Method::lammps:
        with.lammps.N = *a.N;
        break;
    }
    try {
      cases::check_case(with);
    } catch (const cases::CaseError& e) {
      throw UsageError(fmt::format("granval run: --N = {}: {}", *a.N, e.what()));
    }
  }
  // Outputs are checked before the simulation, not after it (issue 13).
  if (!a.out.empty()) check_output_file(cmd, "--out", a.out);
  if (!a.checkpoint.empty()) {
    if (a.resume && std::filesystem::exists(a.checkpoint))
      check_checkpoint(a.checkpoint, a.method);
    else
      check_output_file(cmd, "--checkpoint", a.checkpoint);
  }
  std::vector<validation::Target> targets;
  if (!a.target.empty()) {
    try {
      targets = validation::parse_targets(a.target);
    } catch (const std::invalid_argument& e) {
      throw UsageError(fmt::format("granval run: --target {}", e.what()));
    }
    if (a.max_blocks < c.sampling.blocks)
      throw UsageError(
          fmt::format("granval run: --max-blocks = {}, expected >= sampling.blocks = {}",
                      a.max_blocks, c.sampling.blocks));
  }
  if (a.checkpoint_every != -1 && (!(a.checkpoint_every >= 0) || !std::isfinite(a.checkpoint_every)))
    throw UsageError(fmt::format("granval run: --checkpoint-every = {}, expected >= 0 seconds",
                                 a.checkpoint_every));
  if (!(a.max_cpu >= 0) || !std::isfinite(a.max_cpu))
    throw UsageError(fmt::format("granval run: --max-cpu = {}, expected >= 0 seconds", a.max_cpu));
  sim::RunOptions opt;
  opt.seed = seed;
  opt.N = a.N;
  opt.checkpoint_path = a.checkpoint;
  opt.checkpoint_every_s =
      a.checkpoint_every >= 0 ? a.checkpoint_every : c.sampling.checkpoint_every;
  opt.resume = a.resume;
  opt.progress = !a.quiet;
  opt.max_cpu_s = a.max_cpu;
  opt.threads = a.threads;
  if (!targets.empty()) {
    opt.check = validation::needs_check(validation::target_needs(targets), a.max_blocks, false);
    opt.max_blocks = a.max_blocks;
  }
  if (a.resume && !std::filesystem::exists(a.checkpoint))
    std::fprintf(stderr, "granval run: no checkpoint %s yet: starting afresh\n",
                 a.checkpoint.c_str());
  sim::LayerProfiles p;
  try {
    p = simulator->run(c, opt);
  } catch (const sim::CheckpointMismatch& e) {
    throw UsageError(fmt::format("granval run: --checkpoint {}", e.what()));
  }
  if (!a.out.empty()) sim::write_profiles(a.out, p);
  const validation::Measured m = validation::measure(p);
  const auto results = validation::target_results(m, targets);
  const bool met = std::all_of(results.begin(), results.end(), [](const auto& r) { return r.met; });
  if (a.json) {
    nlohmann::json j = validation::run_json(m);
    if (!targets.empty()) {
      for (const auto& r : results)
        j["targets"][std::string(cases::name(r.target.quantity))] = {
            {"target", r.target.err},
            {"reached", std::isfinite(r.reached) ? nlohmann::json(r.reached) : nlohmann::json()},
            {"met", r.met}};
      j["targets_met"] = met;
    }
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s\n", validation::summary_line(m).c_str());
    if (!targets.empty())
      std::printf("%s after %d blocks (%s)\n", met ? "targets met" : "target not met", p.n_blocks,
                  p.meta.stop.c_str());
  }
  if (!met)
    std::fprintf(stderr, "granval run: target not met: %s\n",
                 validation::check_needs(p, validation::target_needs(targets)).note.c_str());
  return met ? 0 : kTargetNotMet;
}

}  // namespace

Command add_run(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* sub = app.add_subcommand("run", "Simulate one case, measure it, print a summary or JSON");
  sub->add_option("case", args->case_path, "case file (TOML)")->required();
  sub->add_option("--method", args->method, "simulator: dsmc, edmd or lammps")
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "random seed")->capture_default_str();
  sub->add_option("--N", args->N, "particle number (overrides the case)");
  sub->add_option("--set", args->settings,
                  "override a case key: --set dsmc.dt_per_tcoll=0.1 --set sampling.start='\"linear\"'")
      ->allow_extra_args(false);
  sub->add_option("--out", args->out, "write the layer profiles to this HDF5 file");
  sub->add_flag("--json", args->json, "print one JSON object (validation/README.md)");
  sub->add_option("--checkpoint", args->checkpoint, "checkpoint file");
  sub->add_flag("--resume", args->resume, "continue from --checkpoint if it exists");
  sub->add_option("--checkpoint-every", args->checkpoint_every,
                  "with --checkpoint: at most one checkpoint per this many wall seconds (0: at "
                  "every block boundary; always one at the end); default: the case's "
                  "sampling.checkpoint_every (0 unless set)");
  sub->add_flag("--quiet", args->quiet, "no progress lines on stderr");
  sub->add_option("--target", args->target,
                  "sample until these standard errors are reached: gamma=5e-4[,eta=0.005,…] "
                  "(exit 3 if not)");
  sub->add_option("--max-cpu", args->max_cpu,
                  "CPU budget in seconds (0: the case's sampling.max_cpu, 4 h unless set): sampling "
                  "ends with the blocks it has");
  sub->add_option("--max-blocks", args->max_blocks, "with --target: at most this many blocks")
      ->capture_default_str();
  sub->add_option("--threads", args->threads,
                  "threads of this run (DSMC; results do not depend on it; several runs: use "
                  "validate -j)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  return {sub, [args]() { return run_case(*args); }};
}

}  // namespace granval::cli
