// granval plan, granval run-planned, granval collect (issue 16): a validation as independent
// runs (plan.json, run_plan.hpp) for schedulers that start processes (Slurm job arrays, GNU
// parallel), and the collect step that judges them and writes the report as validate does.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "granval/validation/measurement.hpp"
#include "granval/validation/run_plan.hpp"
#include "granval/version.hpp"
#include "validate_cli.hpp"

namespace granval::cli {
namespace {

namespace fs = std::filesystem;
namespace gv = granval::validation;

// A plan file and the harness that re-makes its runs (replan), the runs stored beside it.
struct Planned {
  std::string path, dir;
  gv::PlanFile file;
  gv::HarnessOptions options;
};

Planned open_plan(const char* cmd, const std::string& path) {
  check_input_file(cmd, path, "plan file (DIR/plan.json of granval plan)");
  Planned p;
  p.path = path;
  p.dir = fs::path(path).parent_path().string();
  if (p.dir.empty()) p.dir = ".";
  try {
    p.file = gv::read_plan_file(path);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(cmd) + ": " + e.what());
  }
  if (p.file.commit != granval::git_commit())
    std::fprintf(stderr, "granval %s: note: %s was made by granval %s, this is %s\n", cmd,
                 path.c_str(), p.file.commit.c_str(), granval::git_commit());
  p.options = gv::harness_options(p.file, (fs::path(p.dir) / "runs").string());
  return p;
}

gv::Plan replan(const char* cmd, const Planned& p, const gv::Harness& h) {
  try {
    return gv::replan(p.file, h);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(cmd) + ": " + p.path + ": " + e.what());
  }
}

gv::RunRecord& run_of(gv::Plan& plan, const gv::PlannedRun& p) {
  for (auto& r : plan.runs)
    if (r.key() == p.id) return r;
  throw std::logic_error("replan lost run " + p.id);  // replan checked every entry
}

int plan_cmd(const Options& o) {
  prepare_dir(o.out, "--out");
  gv::HarnessOptions ho = harness_options(o, o.out);
  ho.runs_dir = (fs::path(o.out) / "runs").string();  // always DIR/runs: run-planned writes there
  const gv::Harness harness(ho);
  gv::Plan plan = harness.plan();
  if (!o.rules.empty() && !any_rule_matches(plan, o.rules))
    throw UsageError("--rules " + o.rules + ": no rule of the selected runs matches");
  if (check_plan(harness, plan, o, "granval plan") != 0) return 2;
  gv::PlanFile f = gv::plan_file(plan, ho);
  f.command = command_line("plan", o) + " --out " + o.out;
  f.commit = granval::git_commit();
  f.date = now_utc();
  // Runs stored in DIR/runs by an earlier plan are reused by run-planned and collect: they must
  // be this plan's runs.
  for (const gv::PlannedRun& p : f.runs) {
    const fs::path js = fs::path(ho.runs_dir) / (p.id + ".measured.json");
    if (!fs::exists(js)) continue;
    std::string why;
    try {
      why = gv::stored_run_mismatch(p, gv::read_measurement(js.string()));
    } catch (const std::exception& e) {
      why = e.what();
    }
    if (!why.empty())
      throw UsageError("plan: --out " + o.out + ": " + js.string() + " is a run of another plan (" +
                       why + "); choose another --out or remove " + ho.runs_dir);
  }
  const std::string path = (fs::path(o.out) / "plan.json").string();
  gv::write_file_atomic(path, gv::plan_file_text(f));
  std::fprintf(stderr,
               "granval plan: wrote %s: %zu runs, estimated %.0f CPU-s = %.2f CPU-hours%s; run "
               "each with granval run-planned %s --index I (I = 0 … %zu, the largest first), "
               "then granval collect %s\n",
               path.c_str(), f.runs.size(), f.cpu_s, f.cpu_s / 3600,
               f.unknown ? fmt::format(" ({} runs without an estimate)", f.unknown).c_str() : "",
               path.c_str(), f.runs.size() - 1, o.out.c_str());
  nlohmann::json j = {{"plan", path},
                      {"runs", f.runs.size()},
                      {"estimated_cpu_s", f.cpu_s},
                      {"estimated_cpu_hours", f.cpu_s / 3600},
                      {"runs_without_estimate", f.unknown}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

int run_planned(const std::string& path, int index, bool quiet) {
  const Planned p = open_plan("run-planned", path);
  const int n = static_cast<int>(p.file.runs.size());
  if (index < 0 || index >= n)
    throw UsageError(
        fmt::format("run-planned: --index {}: {} has {} runs, expected 0 <= index <= {}", index,
                    path, n, n - 1));
  const gv::PlannedRun& entry = p.file.runs[static_cast<std::size_t>(index)];
  gv::HarnessOptions ho = p.options;
  ho.mode = gv::RunMode::reuse;  // a run stored already is not run again
  ho.progress = !quiet;
  const gv::Harness h(ho);
  gv::Plan plan = replan("run-planned", p, h);
  gv::RunRecord& r = run_of(plan, entry);
  if (fs::exists(h.stored_profiles(r)) && fs::exists(h.stored_measurement(r))) {
    std::fprintf(stderr, "granval run-planned: [%d] %s: stored already (%s), not run again\n",
                 index, entry.id.c_str(), h.stored_profiles(r).c_str());
    return 0;
  }
  prepare_dir(ho.runs_dir, "runs directory");
  std::fprintf(stderr, "granval run-planned: [%d of 0…%d] %s: start (estimated %.0f CPU-s)\n",
               index, n - 1, entry.id.c_str(), entry.estimate_cpu_s);
  h.execute_one(r);
  if (!r.error.empty()) {
    std::fprintf(stderr, "granval run-planned: [%d of 0…%d] %s: failed: %s\n", index, n - 1,
                 entry.id.c_str(), r.error.c_str());
    return 1;
  }
  std::fprintf(stderr, "granval run-planned: [%d of 0…%d] %s: ok (%.0f s), stored as %s\n", index,
               n - 1, entry.id.c_str(), r.wall_s, h.stored_profiles(r).c_str());
  return 0;
}

// Exit status of collect when runs of the plan are missing (validation/README.md).
constexpr int kMissingRuns = 3;

int collect(const std::string& dir, Options o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Planned p = open_plan("collect", (fs::path(dir) / "plan.json").string());
  const std::string out = o.out.empty() ? dir : o.out;
  if (!o.no_report) prepare_dir(out, "--out");
  gv::HarnessOptions ho = p.options;
  ho.mode = gv::RunMode::reuse_only;
  ho.keep_profiles = !o.no_report;
  const gv::Harness h(ho);
  gv::Plan plan = replan("collect", p, h);
  h.execute(plan);  // reads every stored run; a missing one gets an error
  std::vector<const gv::PlannedRun*> missing, foreign;
  for (const gv::PlannedRun& e : p.file.runs) {
    gv::RunRecord& r = run_of(plan, e);
    if (!fs::exists(h.stored_profiles(r))) {
      missing.push_back(&e);
      r.error = fmt::format("not run (granval run-planned {} --index {})", p.path, e.index);
    } else if (r.measurement) {
      if (const std::string why = gv::stored_run_mismatch(e, *r.measurement); !why.empty()) {
        foreign.push_back(&e);
        r.error = "the stored run is not this plan's (" + why + ")";
        r.measurement.reset(), r.profiles.reset();
      }
    }
  }
  gv::ValidationReport rep = h.judge(plan);
  rep.command = p.file.command + "; granval collect " + dir;
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.rules = p.file.rules;  // the plan's selection decides the theory checks, as in validate
  int status = finish_report(o, rep, out, p.file.library, "granval collect");
  if (missing.empty() && foreign.empty()) return status;
  std::fprintf(stderr,
               "granval collect: %zu of %zu runs of %s missing, %zu not this plan's; "
               "their rules fail as not run:\n",
               missing.size(), p.file.runs.size(), p.path.c_str(), foreign.size());
  for (const auto* e : missing)
    std::fprintf(stderr, "  missing  --index %d  %s\n", e->index, e->id.c_str());
  for (const auto* e : foreign)
    std::fprintf(stderr, "  foreign  --index %d  %s (remove runs/%s.* and run it)\n", e->index,
                 e->id.c_str(), e->id.c_str());
  std::fprintf(stderr, "granval collect: exit %d (runs missing)\n", kMissingRuns);
  return kMissingRuns;
}

}  // namespace

Command add_plan(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "plan",
      "Write the runs of a validation to DIR/plan.json, one per line (case, method, seed, N, "
      "blocks, accuracy plan, estimated CPU), each runnable on its own with run-planned; print "
      "the plan's estimated CPU-hours");
  add_common(sub, *o);
  sub->add_option("--out", o->out, "the plan's directory: DIR/plan.json, runs in DIR/runs")
      ->required();
  sub->add_option("--rules", o->rules, "glob on rule ids to judge (default all)");
  sub->add_option("--budget", o->budget,
                  "wall-clock budget on -j jobs, as validate --budget (a preset with accuracy = "
                  "\"rules\" cuts the runs' sampling to fit; the cuts are stored in the plan)");
  sub->add_flag("--force", o->force, "with --budget: plan the whole sampling anyway");
  return {sub, [o]() {
            if (!o->runs.empty() || o->reuse)
              throw UsageError("plan: the runs are stored in --out's runs/ (no --runs, --reuse)");
            return plan_cmd(*o);
          }};
}

Command add_run_planned(CLI::App& app) {
  struct Args {
    std::string path;
    int index = -1;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "run-planned",
      "Run entry --index of a plan.json (a Slurm array task, a GNU parallel job): simulate and "
      "measure it, stored as DIR/runs/<id>.h5 and .measured.json (temporary name + rename); a "
      "run stored already is not run again");
  sub->add_option("plan", a->path, "DIR/plan.json of granval plan")->required();
  sub->add_option("--index", a->index, "the entry to run, 0 … n-1")->required();
  sub->add_flag("--quiet", a->quiet, "no progress lines of the simulation");
  return {sub, [a]() { return run_planned(a->path, a->index, a->quiet); }};
}

Command add_collect(CLI::App& app) {
  struct Args {
    std::string dir;
    Options o;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand(
      "collect",
      "Judge the runs of DIR/plan.json stored in DIR/runs and write results.h5 and report.md "
      "as validate does; missing runs are listed and fail their rules (exit 3)");
  sub->add_option("dir", a->dir, "the directory of plan.json")->required();
  sub->add_option("--out", a->o.out, "where results.h5 and report.md go (default DIR)");
  sub->add_flag("--json", a->o.json, "one JSON summary on stdout (table goes to stderr)");
  sub->add_flag("--no-figures", a->o.no_figures, "do not run the figure script");
  sub->add_flag("--check-power", a->o.check_power,
                "exit 1 if a rule cannot fail: its band reaches half the spread of its quantity");
  return {sub, [a]() { return collect(a->dir, a->o); }};
}

}  // namespace granval::cli
