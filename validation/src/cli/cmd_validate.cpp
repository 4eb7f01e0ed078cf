// granval validate: theory checks, then every selected case × method: simulate (or reuse the
// stored profiles), measure, judge; the table on stdout (or JSON with --json), DIR/results.h5,
// DIR/report.md (+ figures), exit 0 only if no rule fails.
// granval baseline update: the only writer of validation/baselines/<case>.<method>.json.
#include <fmt/core.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "commands.hpp"
#include "granval/cases/library.hpp"
#include "granval/cases/load.hpp"
#include "granval/sim/h5io.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/validation/measure.hpp"
#include "granval/validation/report.hpp"
#include "granval/version.hpp"

namespace granval::cli {
namespace {

namespace fs = std::filesystem;
namespace gv = granval::validation;

struct Options {
  std::string preset = "default";
  std::string cases_glob;  // "" = the preset's selection
  std::string method;      // "" = every method of the case (and the preset)
  int jobs = 1;
  std::string out;  // default out/validate-<preset>
  bool json = false;
  std::string library, baselines, runs;
  bool reuse = false, reuse_only = false, simulate_only = false;
  std::string rules;  // glob on rule ids ("" = all)
  bool no_theory = false, theory_only = false, no_figures = false;
  std::uint64_t seed = 1;
};

// The case library: --library, else cases/ found upward from the working directory, else from
// the executable (build/bin/granval → ../../cases).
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

std::string commit() {
  return granval::git_commit();
}

struct Selection {
  std::vector<gv::CaseRun> runs;
  std::vector<cases::Sweep> sweeps;
};

// Cases and sweeps of the preset (or --cases), at the preset's resolution, one run per method.
// With --method, `peers` also selects the runs its cross-check rules compare with.
Selection select(const Options& o, const std::string& lib, const cases::Preset& preset,
                 bool peers) {
  const std::vector<std::string> built = sim::simulator_names();
  if (!o.method.empty()) {
    const auto& known = cases::method_names();
    if (std::find(known.begin(), known.end(), o.method) == known.end()) {
      std::string v;
      for (const auto& m : known) v += (v.empty() ? "" : ", ") + m;
      throw UsageError("--method " + o.method + ": unknown, expected one of: " + v);
    }
  }
  const auto wanted = [&](const std::string& name, const std::vector<std::string>& pats) {
    if (!o.cases_glob.empty()) return cases::glob_match(o.cases_glob, name);
    return std::any_of(pats.begin(), pats.end(),
                       [&](const std::string& p) { return cases::glob_match(p, name); });
  };
  std::map<std::string, cases::Case> all;  // every case file, by name
  for (const auto& f : cases::case_files(lib)) {
    cases::Case c = cases::load_case(f);
    all[c.name] = c;
  }
  Selection s;
  std::set<std::string> chosen;
  std::vector<cases::Case> to_run;
  for (const auto& [name, c] : all)
    if (wanted(name, preset.cases)) chosen.insert(name), to_run.push_back(c);
  for (const auto& f : cases::sweep_files(lib)) {
    cases::Sweep sw = cases::load_sweep(f);
    if (!wanted(sw.name, preset.sweeps)) continue;
    for (const auto& m : sw.members) {
      auto it = all.find(m);
      if (it == all.end()) throw cases::CaseError(f + ": member " + m + " has no case file");
      if (chosen.insert(m).second) to_run.push_back(it->second);
    }
    for (const auto& c : sw.grid_cases)
      if (chosen.insert(c.name).second) to_run.push_back(c);
    s.sweeps.push_back(std::move(sw));
  }
  for (const auto& c0 : to_run) {
    const cases::Case c = cases::apply_preset(c0, preset);
    std::set<std::string> refs;  // methods the --method run's cross-check rules compare with
    for (const auto& r : c.rules)
      if (peers && std::find(r.methods.begin(), r.methods.end(), o.method) != r.methods.end())
        refs.insert(r.reference);
    for (const auto& m : c.methods) {
      if (!o.method.empty() && m != o.method && !refs.count(m)) continue;
      gv::CaseRun r;
      r.c = c;
      r.method = m;
      r.seed = o.seed;
      if (std::find(built.begin(), built.end(), m) == built.end() && !o.reuse_only)
        r.error = "method " + m + " is not built in this binary";
      s.runs.push_back(std::move(r));
    }
  }
  if (s.runs.empty() && !o.theory_only)
    throw UsageError("no case selected (preset " + preset.name +
                     (o.cases_glob.empty() ? "" : ", --cases " + o.cases_glob) +
                     (o.method.empty() ? "" : ", --method " + o.method) + ")");
  return s;
}

// Simulate (or reuse stored profiles), then measure. Never throws: failures go to run.error.
void execute(gv::CaseRun& r, const Options& o, const std::string& runs_dir, bool progress,
             bool do_measure) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string h5 = (fs::path(runs_dir) / (r.key() + ".h5")).string();
  try {
    if (!r.error.empty()) return;
    if ((o.reuse || o.reuse_only) && fs::exists(h5)) {
      r.profiles = sim::read_profiles(h5);
    } else if (o.reuse_only) {
      r.error = "no stored profiles " + h5 + " (run the fixture, or drop --reuse-only)";
      return;
    } else {
      auto sim = sim::make_simulator(r.method);
      sim::RunOptions ro;
      ro.seed = r.seed;
      ro.progress = progress;
      r.profiles = sim->run(r.c, ro);
      fs::create_directories(runs_dir);
      sim::write_profiles(h5, *r.profiles);
    }
    if (do_measure) {
      r.measured = gv::measure(*r.profiles);
      r.measured->case_name = r.c.name;
      r.measured->method = r.method;
    }
  } catch (const std::exception& e) {
    // Cases without shear (equilibrium, cooling) cannot be measured; their rules are harness
    // rules on the profiles, so a measure failure only fails the rules that need Measured.
    if (r.profiles && do_measure)
      r.measured.reset(), r.measure_error = e.what();
    else
      r.error = e.what();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run_all(std::vector<gv::CaseRun>& runs, const Options& o, const std::string& runs_dir,
             bool do_measure) {
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex io;
  const int nthreads = std::max(1, std::min<int>(o.jobs, static_cast<int>(runs.size())));
  const auto worker = [&] {
    for (std::size_t i; (i = next++) < runs.size();) {
      {
        std::lock_guard<std::mutex> l(io);
        std::fprintf(stderr, "[%zu/%zu] %s: start\n", i + 1, runs.size(), runs[i].key().c_str());
      }
      execute(runs[i], o, runs_dir, nthreads == 1, do_measure);
      std::lock_guard<std::mutex> l(io);
      std::fprintf(stderr, "[%zu/%zu done] %s: %s (%.0f s)\n", ++done, runs.size(),
                   runs[i].key().c_str(), runs[i].error.empty() ? "ok" : runs[i].error.c_str(),
                   runs[i].wall_s);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < nthreads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
}

std::string command_line(const char* sub, const Options& o) {
  std::string c = std::string("granval ") + sub + " --preset " + o.preset;
  if (!o.cases_glob.empty()) c += " --cases '" + o.cases_glob + "'";
  if (!o.method.empty()) c += " --method " + o.method;
  if (o.jobs != 1) c += " -j " + std::to_string(o.jobs);
  if (o.seed != 1) c += " --seed " + std::to_string(o.seed);
  if (!o.rules.empty()) c += " --rules '" + o.rules + "'";
  if (o.reuse) c += " --reuse";
  if (o.reuse_only) c += " --reuse-only";
  return c;
}

std::vector<std::string> make_figures(const std::string& lib, const std::string& out) {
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
                  "glob on case and sweep names (replaces the preset's selection)");
  sub->add_option("--method", o.method, "run only this method (dsmc, edmd, lammps)");
  sub->add_option("-j", o.jobs, "cases run in parallel")->check(CLI::Range(1, 64));
  sub->add_option("--library", o.library, "case library directory (default: cases/ found upward)");
  sub->add_option("--baselines", o.baselines,
                  "baseline directory (default: <library>/../validation/baselines)");
  sub->add_option("--runs", o.runs, "where profiles are stored and reused (default: OUT/runs)");
  sub->add_flag("--reuse", o.reuse, "use stored profiles when present instead of simulating");
  sub->add_option("--seed", o.seed, "base random seed")->capture_default_str();
}

}  // namespace

Command add_validate(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "validate",
      "Theory checks, then simulate, measure and judge every selected case; table, "
      "results.h5, report.md; exit 0 only if no rule fails");
  add_common(sub, *o);
  sub->add_option("--out", o->out, "output directory (default out/validate-<preset>)");
  sub->add_flag("--json", o->json, "one JSON summary on stdout (table goes to stderr)");
  sub->add_flag("--reuse-only", o->reuse_only,
                "judge stored profiles only; fail if missing (ctest)");
  sub->add_flag("--simulate-only", o->simulate_only,
                "simulate and store profiles, judge nothing (ctest fixture)");
  sub->add_option("--rules", o->rules, "glob on rule ids to judge (default all)");
  sub->add_flag("--no-theory", o->no_theory, "skip the theory checks");
  sub->add_flag("--theory-only", o->theory_only, "only the theory checks");
  sub->add_flag("--no-figures", o->no_figures, "do not run the figure script");
  return {
      sub, [o]() -> int {
        const auto t0 = std::chrono::steady_clock::now();
        const std::string lib = find_library(o->library);
        const auto presets = cases::load_presets((fs::path(lib) / "presets.toml").string());
        const cases::Preset preset = cases::find_preset(presets, o->preset);
        const std::string out = o->out.empty() ? "out/validate-" + preset.name : o->out;
        const std::string runs_dir = o->runs.empty() ? (fs::path(out) / "runs").string() : o->runs;
        const std::string bdir =
            o->baselines.empty()
                ? (fs::path(lib).parent_path() / "validation" / "baselines").string()
                : o->baselines;
        gv::ValidationReport rep;
        rep.preset = preset.name;
        rep.command = command_line("validate", *o);
        rep.commit = commit();
        rep.date = now_utc();
        rep.convention = gv::kConvention;
        if (!o->no_theory && !o->simulate_only && o->rules.empty())
          rep.theory = gv::theory_checks();
        Selection sel;
        if (!o->theory_only) {
          // A fixture (--simulate-only) stores its own run only; judging needs the peers.
          sel = select(*o, lib, preset, !o->simulate_only);
          run_all(sel.runs, *o, runs_dir, !o->simulate_only);
        }
        if (o->simulate_only) {
          int bad = 0;
          for (const auto& r : sel.runs)
            if (!r.error.empty())
              ++bad, std::fprintf(stderr, "%s: %s\n", r.key().c_str(), r.error.c_str());
          return bad ? 1 : 0;
        }
        std::vector<const gv::CaseRun*> all_runs;
        for (const auto& r : sel.runs) all_runs.push_back(&r);
        for (auto& r : sel.runs) {
          r.verdicts = gv::judge_run(r, gv::read_baseline(bdir, r.c.name, r.method), preset.name,
                                     o->rules, all_runs);
        }
        for (const auto& s : sel.sweeps) {
          std::vector<const gv::CaseRun*> members;
          for (const auto& r : sel.runs) {
            const bool named =
                std::find(s.members.begin(), s.members.end(), r.c.name) != s.members.end();
            const bool grid = std::any_of(s.grid_cases.begin(), s.grid_cases.end(),
                                          [&](const cases::Case& c) { return c.name == r.c.name; });
            if (named || grid) members.push_back(&r);
          }
          for (auto& sr : gv::judge_sweep(s, members, o->rules))
            rep.sweeps.push_back(std::move(sr));
        }
        rep.runs = std::move(sel.runs);
        rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        fs::create_directories(out);
        gv::write_results_h5((fs::path(out) / "results.h5").string(), rep);
        const auto figs = o->no_figures ? std::vector<std::string>{} : make_figures(lib, out);
        gv::write_file_atomic((fs::path(out) / "report.md").string(),
                              gv::markdown_report(rep, figs));
        const std::string table = gv::format_table(rep);
        if (o->json) {
          std::fputs(table.c_str(), stderr);
          nlohmann::json j;
          j["status"] = gv::exit_status(rep) == 0 ? "ok" : "failed";
          j["preset"] = rep.preset;
          j["results"] = (fs::path(out) / "results.h5").string();
          j["report"] = (fs::path(out) / "report.md").string();
          for (const auto& r : rep.runs)
            for (const auto& v : r.verdicts)
              j["rules"][r.key() + "." + v.rule_id] = std::string(gv::outcome_name(v.outcome));
          for (const auto& s : rep.sweeps)
            for (const auto& v : s.verdicts)
              j["rules"][s.sweep + "." + s.method + "." + v.rule_id] =
                  std::string(gv::outcome_name(v.outcome));
          std::printf("%s\n", j.dump().c_str());
        } else {
          std::fputs(table.c_str(), stdout);
        }
        std::fprintf(stderr, "granval validate: wrote %s/results.h5 and %s/report.md\n",
                     out.c_str(), out.c_str());
        return gv::exit_status(rep);
      }};
}

Command add_baseline(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* sub = app.add_subcommand("baseline", "Regression baselines (validation/baselines)");
  auto* upd = sub->add_subcommand(
      "update", "Run the selected cases and rewrite their baselines (the only writer)");
  sub->require_subcommand(1);
  add_common(upd, *o);
  o->preset = "ci";
  return {
      sub, [o]() -> int {
        const std::string lib = find_library(o->library);
        const auto presets = cases::load_presets((fs::path(lib) / "presets.toml").string());
        const cases::Preset preset = cases::find_preset(presets, o->preset);
        const std::string out = "out/baseline-" + preset.name;
        const std::string runs_dir = o->runs.empty() ? (fs::path(out) / "runs").string() : o->runs;
        const std::string bdir =
            o->baselines.empty()
                ? (fs::path(lib).parent_path() / "validation" / "baselines").string()
                : o->baselines;
        Selection sel = select(*o, lib, preset, false);  // baselines need no cross-checks
        run_all(sel.runs, *o, runs_dir, true);
        const std::string cmd = command_line("baseline update", *o);
        int written = 0, failed = 0;
        for (auto& r : sel.runs) {
          const bool has_rule =
              std::any_of(r.c.rules.begin(), r.c.rules.end(),
                          [](const cases::Rule& x) { return x.reference == "baseline"; });
          if (!has_rule) continue;  // nothing would read it
          if (!r.error.empty()) {
            std::fprintf(stderr, "%s: no baseline written: %s\n", r.key().c_str(), r.error.c_str());
            ++failed;
            continue;
          }
          gv::write_baseline(bdir, gv::make_baseline(r, preset.name, cmd, commit(), now_utc()));
          std::printf("wrote %s\n", gv::baseline_path(bdir, r.c.name, r.method).c_str());
          ++written;
        }
        std::printf("%d baselines written to %s, %d not (review with git diff)\n", written,
                    bdir.c_str(), failed);
        return failed ? 1 : 0;
      }};
}

}  // namespace granval::cli
