// granval validate, granval baseline update, granval list-tests: argument parsing and printing
// around validation::Harness (harness.hpp), which does the work.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "granval/validation/baselines.hpp"
#include "granval/validation/ctest_plan.hpp"
#include "granval/validation/harness.hpp"
#include "granval/validation/report_text.hpp"
#include "granval/validation/results_h5.hpp"
#include "granval/validation/theory_checks.hpp"
#include "granval/validation/trade_model.hpp"
#include "granval/version.hpp"
#include "mpi_sweep.hpp"
#include "validate_cli.hpp"

namespace granval::cli {

namespace fs = std::filesystem;
namespace gv = granval::validation;

std::string find_library(const std::string& given) {
  if (!given.empty()) {
    if (!fs::exists(fs::path(given) / "presets.toml"))
      throw UsageError("--library " + given +
                       ": no presets.toml there (expected the cases/ directory)");
    return given;
  }
  std::vector<fs::path> starts = {fs::current_path()};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) starts.push_back(exe.parent_path());
  for (fs::path p : starts)
    for (; !p.empty(); p = p.parent_path()) {
      if (fs::exists(p / "cases" / "presets.toml")) return (p / "cases").string();
      if (p == p.parent_path()) break;
    }
  throw UsageError("cannot find the case library (cases/presets.toml); pass --library DIR");
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

gv::HarnessOptions harness_options(const Options& o, const std::string& out) {
  gv::HarnessOptions h;
  h.library = find_library(o.library);
  h.preset = o.preset;
  h.cases_glob = o.cases_glob;
  std::stringstream list(o.method);
  for (std::string name; std::getline(list, name, ',');) {
    const auto m = cases::method_from_name(name);
    if (!m)
      throw UsageError("--method " + o.method + ": unknown method '" + name +
                       "', expected a comma-separated list of: " +
                       fmt::format("{}", fmt::join(cases::method_names(), ", ")));
    h.methods.push_back(*m);
  }
  h.runs_dir = o.runs.empty() ? (fs::path(out) / "runs").string() : o.runs;
  h.baselines_dir = o.baselines.empty()
                        ? (fs::path(h.library).parent_path() / "validation" / "baselines").string()
                        : o.baselines;
  h.mode = o.reuse_only ? gv::RunMode::reuse_only
                        : (o.reuse ? gv::RunMode::reuse : gv::RunMode::simulate);
  h.rules = o.rules;
  h.seed = parse_seed("", o.seed);
  h.jobs = o.jobs;
  h.trade_models_dir = (fs::path(h.library).parent_path() / "validation" / "trade_models").string();
  return h;
}

std::string command_line(const char* sub, const Options& o) {
  std::string c = std::string("granval ") + sub + " --preset " + o.preset;
  if (!o.cases_glob.empty()) c += " --cases '" + o.cases_glob + "'";
  if (!o.method.empty()) c += " --method " + o.method;
  if (o.jobs != 1) c += " -j " + std::to_string(o.jobs);
  if (o.seed != "1") c += " --seed " + o.seed;
  if (!o.rules.empty()) c += " --rules '" + o.rules + "'";
  if (o.reuse) c += " --reuse";
  if (o.reuse_only) c += " --reuse-only";
  if (o.mpi) c += " --mpi";
  return c;
}

void prepare_dir(const std::string& dir, const char* flag) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path probe = fs::path(dir) / ".granval-write-test";
  std::FILE* f = ec ? nullptr : std::fopen(probe.c_str(), "w");
  if (!f) throw UsageError(std::string(flag) + " " + dir + ": cannot write there");
  std::fclose(f);
  fs::remove(probe, ec);
}

bool any_rule_matches(const gv::Plan& plan, const std::string& glob) {
  for (const auto& r : plan.runs)
    for (const auto& rule : r.c.rules)
      if (cases::glob_match(glob, rule.id)) return true;
  for (const auto& s : plan.sweeps)
    for (const auto& rule : s.rules)
      if (cases::glob_match(glob, rule.id)) return true;
  return false;
}

static std::vector<std::string> make_figures(const std::string& lib, const std::string& out) {
  const fs::path script = fs::path(lib).parent_path() / "validation" / "report" / "figures.py";
  if (!fs::exists(script)) return {};
  const std::string py = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = py + " '" + script.string() + "' '" +
                          (fs::path(out) / "results.h5").string() + "' '" +
                          (fs::path(out) / "figures").string() + "' 1>&2";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr,
                 "granval validate: figures skipped (python3 with h5py and matplotlib "
                 "needed); the report has every table\n");
    return {};
  }
  std::vector<std::string> figs;
  if (fs::is_directory(fs::path(out) / "figures"))
    for (const auto& e : fs::directory_iterator(fs::path(out) / "figures"))
      if (e.path().extension() == ".png") figs.push_back("figures/" + e.path().filename().string());
  std::sort(figs.begin(), figs.end());
  return figs;
}

void add_common(CLI::App* sub, Options& o) {
  sub->add_option("--preset", o.preset, "resolution and case selection (cases/presets.toml)")
      ->capture_default_str();
  sub->add_option("--cases", o.cases_glob,
                  "glob on case and sweep names, fnmatch(3): *, ?, [AE] (replaces the preset's "
                  "selection)");
  sub->add_option("--method", o.method,
                  "run only these methods, comma-separated (dsmc, edmd, lammps)");
  sub->add_option("-j", o.jobs, "cases run in parallel")->check(CLI::Range(1, 64));
  sub->add_option("--library", o.library, "case library directory (default: cases/ found upward)");
  sub->add_option("--baselines", o.baselines,
                  "baseline directory (default: <library>/../validation/baselines)");
  sub->add_option("--runs", o.runs, "where runs are stored and reused (default: OUT/runs)");
  sub->add_flag("--reuse", o.reuse, "use stored runs when present instead of simulating");
  sub->add_option("--seed", o.seed, "base random seed")->capture_default_str();
}

// The plan before any run: each run's estimated CPU and its source, the ETA on -j jobs; with
// --budget, a plan of accuracy = "rules" is fitted to it (gv::fit_budget) when its least blocks
// fit; else the runs (and their rules) that would end after it: status 2 unless --force.
int check_plan(const gv::Harness& harness, gv::Plan& plan, const Options& o, const char* who) {
  double budget_s = 0;
  if (!o.budget.empty()) {
    try {
      budget_s = gv::parse_duration(o.budget);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--budget ") + e.what());
    }
  }
  harness.estimate(plan);
  const gv::Schedule sch = gv::schedule(plan, o.jobs, budget_s);
  std::fprintf(stderr, "plan: %zu runs on %d job(s), estimated %.0f CPU-s, ETA %.1f min%s\n",
               plan.runs.size(), o.jobs, sch.cpu_s, sch.eta_s / 60,
               sch.unknown ? fmt::format(" ({} without an estimate)", sch.unknown).c_str() : "");
  // Each run when there are few; else how many runs each source estimated.
  if (plan.runs.size() <= 30) {
    for (const auto& r : plan.runs) {
      std::fprintf(stderr, "  %-32s %8.0f CPU-s  (%s)\n", r.key().c_str(), r.estimate_cpu_s,
                   r.estimate_from.c_str());
      if (r.accuracy) std::fprintf(stderr, "      %s\n", r.accuracy->summary().c_str());
    }
  } else {
    std::map<std::string, int> plans;  // accuracy plans without the needs
    for (const auto& r : plan.runs)
      if (r.accuracy)
        ++plans[fmt::format("{}: {}; blocks {} … {}", cases::name(r.method), r.accuracy->why,
                            r.accuracy->min_blocks, r.accuracy->max_blocks)];
    for (const auto& [what, n] : plans) std::fprintf(stderr, "  %4d runs: %s\n", n, what.c_str());
    std::map<std::string, std::pair<int, double>> by;
    for (const auto& r : plan.runs) {
      auto& [n, cpu] = by[r.estimate_from];
      ++n, cpu += std::isfinite(r.estimate_cpu_s) ? r.estimate_cpu_s : 0.0;
    }
    for (const auto& [from, v] : by)
      std::fprintf(stderr, "  %4d runs, %8.0f CPU-s: %s\n", v.first, v.second, from.c_str());
  }
  if (!plan.unread.empty())
    std::fprintf(stderr, "  not simulated (no selected rule reads them): %s\n",
                 fmt::format("{}", fmt::join(plan.unread, ", ")).c_str());
  if (sch.over.empty()) return 0;
  // accuracy = "rules": cut the sampling beyond the least blocks to fit (not with --force).
  if (!o.force && plan.preset.accuracy_from_rules) {
    const gv::BudgetFit fit = gv::fit_budget(plan, o.jobs, budget_s);
    if (fit.fits) {
      std::fprintf(
          stderr,
          "%s: --budget %s: the rules' needs take ETA %.1f min; every run "
          "samples its least blocks (ETA %.1f min) and, of the rest its needs ask, at most "
          "%.0f CPU-s: ETA %.1f min, %.0f CPU-s. %zu runs end sampling at a CPU "
          "allowance, needs met or not (report.md, \"Accuracy from the rules\", says "
          "which were not):\n",
          who, o.budget.c_str(), sch.eta_s / 60, fit.least.eta_s / 60, fit.cap_s,
          fit.fitted.eta_s / 60, fit.fitted.cpu_s, fit.cut.size());
      if (fit.cut.size() <= 30)
        for (std::size_t i : fit.cut)
          std::fprintf(stderr, "  %-32s %8.0f of %8.0f CPU-s\n", plan.runs[i].key().c_str(),
                       plan.runs[i].cpu_allowance_s, plan.runs[i].estimate_cpu_s);
      return 0;
    }
    std::fprintf(stderr,
                 "%s: even at their least blocks the runs take ETA %.1f "
                 "min\n",
                 who, fit.least.eta_s / 60);
  }
  std::fprintf(stderr,
               "%s: the plan exceeds --budget %s (ETA %.1f min); %zu runs "
               "would end after it and their rules go unjudged:\n",
               who, o.budget.c_str(), sch.eta_s / 60, sch.over.size());
  for (std::size_t i : sch.over) {
    const auto& r = plan.runs[i];
    std::string ids;
    for (const auto& rule : r.c.rules) ids += (ids.empty() ? "" : ", ") + rule.id;
    std::fprintf(stderr, "  %s: %s\n", r.key().c_str(), ids.c_str());
  }
  if (o.force) {
    std::fprintf(stderr, "%s: --force: running the whole plan anyway\n", who);
    return 0;
  }
  std::fprintf(stderr,
               "%s: exit 2 (pass --force to run anyway, or select less "
               "with --cases/--method, or a smaller --preset)\n",
               who);
  return 2;
}

int finish_report(const Options& o, gv::ValidationReport& rep, const std::string& out,
                  const std::string& library, const char* who) {
  if (!o.no_theory && o.rules.empty()) rep.theory = gv::theory_checks();
  if (!o.rules.empty()) {
    bool any = false;
    for (const auto& r : rep.runs) any = any || !r.verdicts.empty();
    for (const auto& s : rep.sweeps) any = any || !s.verdicts.empty();
    if (!any) throw UsageError("--rules " + o.rules + ": no rule of the selected runs matches");
  }
  rep.commit = granval::git_commit();
  rep.date = now_utc();
  std::vector<std::string> figs;
  if (!o.no_report) {
    gv::write_results_h5((fs::path(out) / "results.h5").string(), rep);
    if (!o.no_figures) figs = make_figures(library, out);
    gv::write_file_atomic((fs::path(out) / "report.md").string(), gv::markdown_report(rep, figs));
  }
  const std::string table = gv::format_table(rep);
  if (o.json) {
    std::fputs(table.c_str(), stderr);
    nlohmann::json j;
    const int status = gv::exit_status(rep);
    j["status"] = status == 0 ? "ok" : (status == 77 ? "skipped" : "failed");
    j["preset"] = rep.preset;
    if (!o.no_report) {
      j["results"] = (fs::path(out) / "results.h5").string();
      j["report"] = (fs::path(out) / "report.md").string();
    }
    j["rules"] = nlohmann::json::object();
    for (const auto& r : rep.runs)
      for (const auto& v : r.verdicts)
        j["rules"][r.key() + "." + v.rule_id] = std::string(gv::outcome_name(v.outcome));
    for (const auto& s : rep.sweeps)
      for (const auto& v : s.verdicts)
        j["rules"][s.sweep + "." + std::string(cases::name(s.method)) + "." + v.rule_id] =
            std::string(gv::outcome_name(v.outcome));
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::fputs(table.c_str(), stdout);
  }
  if (!o.no_report)
    std::fprintf(stderr, "%s: wrote %s/results.h5 and %s/report.md\n", who, out.c_str(),
                 out.c_str());
  int status = gv::exit_status(rep);
  if (o.check_power) {
    int vacuous = 0;
    for (const auto& p : rep.power) vacuous += p.status == gv::RulePower::Status::vacuous;
    if (vacuous > 0) {
      std::fprintf(stderr, "%s: %d rule(s) cannot fail (see VACUOUS above)\n", who, vacuous);
      status = 1;
    }
  }
  return status;
}

namespace {

int validate(const Options& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.theory_only && o.no_theory)
    throw UsageError("--theory-only with --no-theory judges nothing");
  const std::string out = o.out.empty() ? "out/validate-" + o.preset : o.out;
  // --mpi: the ranks other than 0 only run what rank 0 hands out (mpi_sweep.hpp).
  std::optional<MpiSweep> mpi;
  if (o.mpi) {
    if (o.jobs != 1)
      throw UsageError(
          "--mpi runs one run at a time per rank: drop -j and start one rank per "
          "core (mpirun -np P)");
    if (o.theory_only) throw UsageError("--mpi with --theory-only: there is nothing to spread");
    mpi.emplace();
    if (mpi->rank() != 0)
      return mpi->serve([&] {
        gv::HarnessOptions ho = harness_options(o, out);
        ho.with_peers = !o.simulate_only;
        ho.progress = false;
        return ho;
      });
  }
  gv::HarnessOptions ho = harness_options(o, out);
  ho.with_peers = !o.simulate_only;  // a fixture stores its own run; judging needs the peers
  ho.keep_profiles = !o.no_report;   // results.h5 carries the profiles for the figures
  if (mpi) ho.progress = false;      // the hand-out prints one line per run and rank
  const gv::Harness harness(ho);
  if (!o.no_report) prepare_dir(out, "--out");
  gv::ValidationReport rep;
  if (!o.theory_only) {
    gv::Plan plan = harness.plan();
    if (!o.rules.empty() && !any_rule_matches(plan, o.rules))  // before any simulation
      throw UsageError("--rules " + o.rules + ": no rule of the selected runs matches");
    if (ho.mode != gv::RunMode::reuse_only) prepare_dir(ho.runs_dir, "--runs");
    Options po = o;  // under --mpi the ETA and a --budget's fit are on the P ranks
    if (mpi) po.jobs = mpi->size();
    if (ho.mode != gv::RunMode::reuse_only && check_plan(harness, plan, po) != 0) return 2;
    if (mpi)
      mpi->execute(harness, plan);
    else
      harness.execute(plan);
    if (o.simulate_only) {
      int bad = 0;
      for (const auto& r : plan.runs)
        if (!r.error.empty())
          ++bad, std::fprintf(stderr, "%s: %s\n", r.key().c_str(), r.error.c_str());
      return bad ? 1 : 0;
    }
    rep = harness.judge(plan);
  } else {
    rep.preset = o.preset;
    rep.convention = gv::kConvention;
  }
  rep.command = command_line("validate", o);
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return finish_report(o, rep, out, ho.library, "granval validate");
}

int baseline_update(const Options& o) {
  const std::string out = "out/baseline-" + o.preset;
  gv::HarnessOptions ho = harness_options(o, out);
  ho.with_peers = false;  // baselines need no cross-checks
  const gv::Harness harness(ho);
  gv::Plan plan = harness.plan();
  prepare_dir(ho.runs_dir, "--runs");
  prepare_dir(ho.baselines_dir, "--baselines");
  harness.execute(plan);
  gv::ValidationReport rep = harness.judge(plan);  // the deviations of known-deviation rules
  const gv::Provenance prov{o.preset, command_line("baseline update", o), granval::git_commit(),
                            now_utc()};
  int written = 0, failed = 0;
  for (const auto& r : rep.runs) {
    const bool read = std::any_of(r.c.rules.begin(), r.c.rules.end(), [](const cases::Rule& x) {
      return x.reference == cases::Reference::baseline || x.known_deviation;
    });
    if (!read) continue;  // nothing would read it
    if (!r.error.empty() || !r.measurement) {
      std::fprintf(stderr, "%s: no baseline written: %s\n", r.key().c_str(), r.error.c_str());
      ++failed;
      continue;
    }
    gv::write_baseline(ho.baselines_dir,
                       gv::make_baseline(*r.measurement, r.c, r.method, r.seed, r.verdicts, prov));
    std::printf("wrote %s\n",
                gv::baseline_path(ho.baselines_dir, o.preset, r.c.name, r.method).c_str());
    ++written;
  }
  for (const auto& sr : rep.sweeps) {
    const auto s = std::find_if(plan.sweeps.begin(), plan.sweeps.end(),
                                [&](const cases::Sweep& x) { return x.name == sr.sweep; });
    if (s == plan.sweeps.end() ||
        std::none_of(s->rules.begin(), s->rules.end(),
                     [](const cases::Rule& x) { return x.known_deviation; }))
      continue;  // nothing would read it
    gv::write_baseline(ho.baselines_dir, gv::make_sweep_baseline(*s, sr.method, sr.verdicts, prov));
    std::printf("wrote %s\n",
                gv::baseline_path(ho.baselines_dir, o.preset, sr.sweep, sr.method).c_str());
    ++written;
  }
  std::printf("%d baselines written to %s/%s, %d not (review with git diff)\n", written,
              ho.baselines_dir.c_str(), o.preset.c_str(), failed);
  return failed ? 1 : 0;
}

int list_tests(const Options& o) {
  const std::string out = o.out.empty() ? "out/validate-" + o.preset : o.out;
  gv::HarnessOptions ho = harness_options(o, out);
  ho.mode = gv::RunMode::reuse_only;  // planning only: nothing is built or run
  const gv::Plan plan = gv::Harness(ho).plan();
  const std::vector<std::string> common = {"validate",  "--preset",    o.preset,
                                           "--library", ho.library,    "--runs",
                                           ho.runs_dir, "--baselines", ho.baselines_dir};
  const auto entries = gv::ctest_entries(plan, common, out);
  std::string text;
  if (!o.granval.empty()) {
    text = gv::ctest_script(entries, o.granval, o.label);
  } else {
    for (const auto& e : entries) {
      text += e.name;
      if (!e.fixture_setup.empty()) text += "  [fixture " + e.fixture_setup + "]";
      if (!e.fixtures_required.empty())
        text += fmt::format("  [needs {}]", fmt::join(e.fixtures_required, ", "));
      text += "\n";
    }
    text += fmt::format("{} tests\n", entries.size());
  }
  if (o.output.empty()) {
    std::fputs(text.c_str(), stdout);
  } else {
    prepare_dir(fs::path(o.output).parent_path().string(), "--output");
    gv::write_file_atomic(o.output, text);
  }
  return 0;
}

}  // namespace

Command add_validate(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "validate",
      "Theory checks, then simulate, measure and judge every selected case; table, "
      "results.h5, report.md; exit 0 only if no rule fails (77: everything skipped)");
  add_common(sub, *o);
  sub->add_option("--out", o->out, "output directory (default out/validate-<preset>)");
  sub->add_flag("--json", o->json, "one JSON summary on stdout (table goes to stderr)");
  sub->add_flag("--reuse-only", o->reuse_only,
                "judge stored runs only; a missing run fails its rules (ctest)");
  sub->add_flag("--simulate-only", o->simulate_only,
                "simulate, measure and store the runs, judge nothing (ctest fixture)");
  sub->add_option("--rules", o->rules, "glob on rule ids to judge (default all)");
  sub->add_flag("--no-theory", o->no_theory, "skip the theory checks");
  sub->add_flag("--theory-only", o->theory_only, "only the theory checks");
  sub->add_flag("--no-figures", o->no_figures, "do not run the figure script");
  sub->add_flag("--no-report", o->no_report, "write no results.h5 and report.md (ctest)");
  sub->add_option("--budget", o->budget,
                  "wall-clock budget (90s, 20m, 1.5h): estimate every run first; if the plan "
                  "exceeds it, a preset with accuracy = \"rules\" cuts the sampling beyond its "
                  "least blocks to fit; otherwise name the rules that would go unjudged and exit 2");
  sub->add_flag("--force", o->force,
                "with --budget: run a plan that exceeds it anyway, at the rules' full needs");
  sub->add_flag("--mpi", o->mpi,
                "under mpirun: rank 0 hands the runs out, largest estimated CPU first, and runs "
                "some itself; one run at a time per rank; rank 0 judges and writes the report "
                "(the runs directory must be on a file system every rank sees)");
  sub->add_flag("--check-power", o->check_power,
                "exit 1 if a rule cannot fail: its band reaches half the spread of its quantity");
  return {sub, [o]() { return validate(*o); }};
}

Command add_baseline(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("baseline", "Regression baselines (validation/baselines)");
  auto* upd = sub->add_subcommand(
      "update", "Run the selected cases and rewrite their baselines (the only writer)");
  sub->require_subcommand(1);
  add_common(upd, *o);
  o->preset = "ci";
  return {sub, [o]() { return baseline_update(*o); }};
}

Command add_list_tests(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("list-tests",
                                 "The ctest tests of a preset (what cases/tests.cmake registers)");
  add_common(sub, *o);
  o->preset = "ci";
  sub->add_option("--out", o->out, "the tests' output directory (default out/validate-<preset>)");
  sub->add_option("--granval", o->granval,
                  "write a CMake script for ctest that runs this granval executable");
  sub->add_option("--label", o->label, "ctest label of the tests")->capture_default_str();
  sub->add_option("--output", o->output, "write to this file (default: stdout)");
  return {sub, [o]() { return list_tests(*o); }};
}

}  // namespace granval::cli
