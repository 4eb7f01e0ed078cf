// validation::Harness (harness.hpp): selection, the worker pool, judging.
#include "granval/validation/harness.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

#include "granval/cases/load.hpp"
#include "granval/sim/h5io.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/validation/baselines.hpp"
#include "granval/validation/judge.hpp"
#include "granval/validation/parallel.hpp"
#include "granval/validation/trade_model.hpp"
#include "granval/validation/sweeps.hpp"

namespace granval::validation {

namespace fs = std::filesystem;
using cases::Method;

namespace {

// Whether a case is a member of a sweep (named or grid member).
bool member_of(const cases::Sweep& s, const std::string& name) {
  return std::find(s.members.begin(), s.members.end(), name) != s.members.end() ||
         std::any_of(s.grid_cases.begin(), s.grid_cases.end(),
                     [&](const cases::Case& c) { return c.name == name; });
}

// The trade model of every method (validation/trade_models), nullopt where there is none.
using Models = std::array<std::optional<TradeModel>, cases::kMethodCount>;
Models load_models(const std::string& dir) {
  Models m;
  if (dir.empty()) return m;
  for (Method k : {Method::dsmc, Method::edmd, Method::lammps})
    m[static_cast<int>(k)] = load_trade_model(dir, k);
  return m;
}

// "dsmc,edmd" (the --method of an error message).
std::string method_list(const std::vector<Method>& v) {
  std::string s;
  for (Method m : v) s += (s.empty() ? "" : ",") + std::string(cases::name(m));
  return s;
}

// The blocks a run is expected to sample: the preset's, or its accuracy plan's expectation.
int planned_blocks(const RunRecord& r) {
  return r.accuracy ? r.accuracy->expected_blocks : r.c.sampling.blocks;
}

}  // namespace

int exit_status(const ValidationReport& r) {
  int judged = 0, skipped = 0;
  bool failed = false;
  const auto scan = [&](const std::vector<Verdict>& vs) {
    for (const Verdict& v : vs) {
      failed = failed || v.outcome == Outcome::fail;
      (v.outcome == Outcome::skipped ? skipped : judged)++;
    }
  };
  scan(r.theory);
  for (const auto& run : r.runs) scan(run.verdicts);
  for (const auto& s : r.sweeps) scan(s.verdicts);
  if (failed) return 1;
  if (judged == 0 && skipped > 0) return 77;
  return 0;
}

Plan Harness::plan() const {
  Plan plan;
  const std::string presets_file = (fs::path(o_.library) / "presets.toml").string();
  plan.presets = cases::load_presets(presets_file);
  plan.preset = cases::find_preset(plan.presets, o_.preset);
  const cases::Preset& preset = plan.preset;
  const auto wanted = [&](const std::string& name, const std::vector<std::string>& pats) {
    if (!o_.cases_glob.empty()) return cases::glob_match(o_.cases_glob, name);
    return std::any_of(pats.begin(), pats.end(),
                       [&](const std::string& p) { return cases::glob_match(p, name); });
  };
  std::vector<std::string> preset_names;
  for (const auto& p : plan.presets) preset_names.push_back(p.name);
  const auto check_presets = [&](const cases::Case& c) {
    for (const auto& r : c.rules)
      for (const auto& p : r.presets)
        if (std::find(preset_names.begin(), preset_names.end(), p) == preset_names.end())
          throw cases::CaseError(c.source + ": rule " + r.id + ": presets entry \"" + p +
                                 "\", expected one of the presets of " + presets_file);
  };

  // Sweeps first (a sweep's name is its file's stem): their named members are needed too.
  // Only the files that can be selected are parsed.
  const auto stem = [](const std::string& f) { return fs::path(f).stem().string(); };
  std::set<std::string> members;
  for (const auto& f : cases::sweep_files(o_.library)) {
    if (!wanted(stem(f), preset.sweeps)) continue;
    cases::Sweep sw = cases::load_sweep(f);
    members.insert(sw.members.begin(), sw.members.end());
    plan.sweeps.push_back(std::move(sw));
  }
  std::map<std::string, cases::Case> all;  // the case files that can be selected, by name
  for (const auto& f : cases::case_files(o_.library)) {
    if (!wanted(stem(f), preset.cases) && !members.count(stem(f))) continue;
    cases::Case c = cases::load_case(f);
    check_presets(c);
    all[c.name] = std::move(c);
  }
  std::set<std::string> chosen;
  std::vector<cases::Case> to_run;
  for (const auto& [name, c] : all)
    if (wanted(name, preset.cases)) chosen.insert(name), to_run.push_back(c);
  for (const cases::Sweep& sw : plan.sweeps) {
    for (const auto& m : sw.members) {
      auto it = all.find(m);
      if (it == all.end())
        throw cases::CaseError(sw.source + ": member " + m + " has no case file");
      if (chosen.insert(m).second) to_run.push_back(it->second);
    }
    for (const auto& c : sw.grid_cases) {
      check_presets(c);
      if (chosen.insert(c.name).second) to_run.push_back(c);
    }
  }

  const std::vector<std::string> built = sim::simulator_names();
  for (const auto& c0 : to_run) {
    const cases::Case c = cases::apply_preset(c0, preset);
    // With --method: the methods its cross-check rules compare with run too (as peers).
    const auto chosen_method = [&](Method m) {
      return o_.methods.empty() ||
             std::find(o_.methods.begin(), o_.methods.end(), m) != o_.methods.end();
    };
    std::set<Method> peers;
    if (!o_.methods.empty() && o_.with_peers)
      for (const auto& r : c.rules)
        if (const auto ref = cases::as_method(r.reference); ref && !chosen_method(*ref))
          for (Method m : r.methods)
            if (chosen_method(m)) peers.insert(*ref);
    for (Method m : c.methods) {
      const bool selected = chosen_method(m);
      if (!selected && !peers.count(m)) continue;
      RunRecord r;
      r.c = c;
      r.method = m;
      r.seed = o_.seed;
      r.peer_only = !selected;
      if (std::find(built.begin(), built.end(), std::string(cases::name(m))) == built.end() &&
          o_.mode != RunMode::reuse_only)
        r.error = "method " + std::string(cases::name(m)) + " is not built in this binary";
      plan.runs.push_back(std::move(r));
    }
  }
  if (preset.accuracy_from_rules) {
    const Models models = load_models(o_.trade_models_dir);
    std::vector<RunRecord> read;
    for (RunRecord& r : plan.runs) {
      std::vector<const cases::Sweep*> in;
      for (const cases::Sweep& sw : plan.sweeps)
        if (member_of(sw, r.c.name)) in.push_back(&sw);
      std::vector<std::string> free;  // rules that read the run but need nothing of it
      r.needs = needs_of(r.c, r.method, preset.name, in, o_.rules, &free);
      if (r.needs.empty() && free.empty()) {
        plan.unread.push_back(r.key());  // no selected rule reads it: not simulated
        continue;
      }
      const auto& model = models[static_cast<int>(r.method)];
      r.accuracy = plan_accuracy(r.c, r.method, r.needs, model ? &*model : nullptr, preset.N_min);
      cases::set_particles(r.c, r.method, r.accuracy->N);
      read.push_back(std::move(r));
    }
    plan.runs = std::move(read);
  }
  if (plan.runs.empty())
    throw cases::CaseError("no case selected (preset " + preset.name +
                           (o_.cases_glob.empty() ? "" : ", --cases " + o_.cases_glob) +
                           (o_.methods.empty() ? "" : ", --method " + method_list(o_.methods)) +
                           ")");
  return plan;
}

std::string Harness::stored_profiles(const RunRecord& r) const {
  return (fs::path(o_.runs_dir) / (r.key() + ".h5")).string();
}
std::string Harness::stored_measurement(const RunRecord& r) const {
  return (fs::path(o_.runs_dir) / (r.key() + ".measured.json")).string();
}

void Harness::execute_one(RunRecord& r) const {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string h5 = stored_profiles(r), js = stored_measurement(r);
  try {
    if (!r.error.empty()) return;
    const bool reuse = o_.mode != RunMode::simulate;
    const bool have_h5 = fs::exists(h5);
    // A stored measurement is used when it is not older than its profiles.
    const bool have_js =
        have_h5 && fs::exists(js) && fs::last_write_time(js) >= fs::last_write_time(h5);
    if (reuse && have_js) {
      r.measurement = read_measurement(js);
      if (o_.keep_profiles) r.profiles = sim::read_profiles(h5);
    } else if (reuse && have_h5) {
      r.profiles = sim::read_profiles(h5);
      r.measurement = measure_run(*r.profiles);
      write_measurement(js, *r.measurement);
    } else if (o_.mode == RunMode::reuse_only) {
      r.error = "no stored run " + h5 + " (run its fixture, or drop --reuse-only)";
    } else {
      sim::RunOptions ro;
      ro.seed = r.seed;
      ro.progress = o_.progress && o_.jobs == 1;
      if (r.accuracy) {
        ro.check = needs_check(r.needs, r.accuracy->max_blocks, true, r.cpu_allowance_s);
        ro.max_blocks = r.accuracy->max_blocks;
      }
      r.profiles = sim::make_simulator(cases::name(r.method))->run(r.c, ro);
      fs::create_directories(o_.runs_dir);
      sim::write_profiles(h5, *r.profiles);
      r.measurement = measure_run(*r.profiles);
      write_measurement(js, *r.measurement);
    }
    if (r.measurement) r.measurement->case_name = r.c.name;
    if (!o_.keep_profiles) r.profiles.reset();
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Harness::estimate(Plan& plan) const {
  const Models models = load_models(o_.trade_models_dir);
  for (RunRecord& r : plan.runs) {
    r.estimate_cpu_s = std::numeric_limits<double>::quiet_NaN();
    r.estimate_from = "no estimate";
    const std::string js = stored_measurement(r);
    const bool stored = fs::exists(js) && fs::exists(stored_profiles(r));
    if (stored && o_.mode != RunMode::simulate) {
      r.estimate_cpu_s = 0.0, r.estimate_from = "stored run (reused)";
      continue;
    }
    if (stored) {
      try {
        const Measurement m = read_measurement(js);
        const double pt = static_cast<double>(m.cost.particles) *
                          (m.measured ? m.measured->warmup_time + m.measured->sampled_time : 0.0);
        if (m.cost.cpu_s > 0 && pt > 0) {
          const double N = static_cast<double>(cases::particles(r.c, r.method));
          const double bt = r.c.sampling.block_time;
          if (r.accuracy && m.measured->sampled_time > 0) {
            // Its needs took this particle-time last time (σ² ∝ 1/(N t)): the blocks they take
            // at this run's N, within the plan's range.
            const double t = static_cast<double>(m.cost.particles) * m.measured->sampled_time / N;
            r.accuracy->expected_blocks = static_cast<int>(
                std::clamp(std::ceil(t / bt - 1e-9), double(r.accuracy->min_blocks),
                           double(r.accuracy->max_blocks)));
          }
          const double T = m.measured->warmup_time + planned_blocks(r) * bt;
          r.estimate_cpu_s = m.cost.cpu_s / pt * N * T;
          r.estimate_from = "previous run";
          continue;
        }
      } catch (const std::exception&) {
        // an unreadable stored run: estimate from the model
      }
    }
    if (const auto& model = models[static_cast<int>(r.method)]) {
      cases::Case planned = r.c;
      planned.sampling.blocks = planned_blocks(r);
      r.estimate_cpu_s = estimate_cpu(*model, planned, r.method);
      r.estimate_from = "trade model " + fs::path(model->source).filename().string();
    }
  }
}

std::vector<std::vector<std::size_t>> run_order(const Plan& plan) {
  const auto cost = [&](std::size_t i) {
    const double e = plan.runs[i].estimate_cpu_s;
    return std::isfinite(e) ? e : 0.0;
  };
  // A method whose simulator runs one run at a time per process gets one task for all its runs
  // (asked once per method).
  std::map<Method, bool> one_at_a_time;
  const auto serial = [&](Method m) {
    if (const auto it = one_at_a_time.find(m); it != one_at_a_time.end()) return it->second;
    bool s = false;
    try {
      s = sim::make_simulator(cases::name(m))->one_run_at_a_time();
    } catch (const std::invalid_argument&) {
      // not built: its runs fail at once
    }
    return one_at_a_time[m] = s;
  };
  std::vector<std::vector<std::size_t>> tasks;
  std::map<Method, std::size_t> chain;  // method → its task
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    const Method m = plan.runs[i].method;
    if (!serial(m)) {
      tasks.push_back({i});
    } else {
      if (!chain.count(m)) chain[m] = tasks.size(), tasks.emplace_back();
      tasks[chain[m]].push_back(i);
    }
  }
  const auto total = [&](const std::vector<std::size_t>& t) {
    double e = 0;
    for (std::size_t i : t) e += cost(i);
    return e;
  };
  std::stable_sort(tasks.begin(), tasks.end(),
                   [&](const auto& a, const auto& b) { return total(a) > total(b); });
  return tasks;
}

namespace {

Schedule schedule_costs(const Plan& plan, const std::vector<double>& cost, int jobs,
                        double budget_s) {
  Schedule s;
  std::vector<double> free_at(std::max(1, jobs), 0.0);
  for (const std::vector<std::size_t>& task : run_order(plan)) {
    auto w = std::min_element(free_at.begin(), free_at.end());
    for (std::size_t i : task) {
      double e = cost[i];
      if (!std::isfinite(e)) ++s.unknown, e = 0.0;
      *w += e;
      s.cpu_s += e;
      if (budget_s > 0 && *w > budget_s) s.over.push_back(i);
    }
  }
  std::sort(s.over.begin(), s.over.end());
  s.eta_s = *std::max_element(free_at.begin(), free_at.end());
  return s;
}

// The expected CPU of a run sampled to its least blocks only, from its estimate at the
// planned blocks (warm-up as expected_sim_time has it).
double least_cpu(const RunRecord& r) {
  if (!r.accuracy || !std::isfinite(r.estimate_cpu_s)) return r.estimate_cpu_s;
  const cases::Sampling& s = r.c.sampling;
  const double warm = expected_sim_time(r.c) - s.blocks * s.block_time;
  return r.estimate_cpu_s * (warm + r.accuracy->min_blocks * s.block_time) /
         (warm + r.accuracy->expected_blocks * s.block_time);
}

}  // namespace

Schedule schedule(const Plan& plan, int jobs, double budget_s) {
  std::vector<double> cost;
  for (const RunRecord& r : plan.runs) cost.push_back(r.estimate_cpu_s);
  return schedule_costs(plan, cost, jobs, budget_s);
}

BudgetFit fit_budget(Plan& plan, int jobs, double budget_s) {
  BudgetFit f;
  std::vector<double> least, full;
  for (const RunRecord& r : plan.runs) least.push_back(least_cpu(r)), full.push_back(r.estimate_cpu_s);
  // Every run keeps at most `cap` CPU-s of the sampling beyond its least blocks.
  const auto at = [&](double cap) {
    std::vector<double> c(full.size());
    for (std::size_t i = 0; i < c.size(); ++i)
      c[i] = std::isfinite(full[i]) ? least[i] + std::min(cap, full[i] - least[i]) : full[i];
    return c;
  };
  if (schedule_costs(plan, full, jobs, budget_s).eta_s <= budget_s) return f;  // fits whole
  f.least = schedule_costs(plan, least, jobs, budget_s);
  if (f.least.eta_s > budget_s) {
    f.fits = false;
    return f;
  }
  double lo = 0, hi = 0;  // the ETA grows with the cap; at the largest extra nothing is cut
  for (std::size_t i = 0; i < full.size(); ++i)
    if (std::isfinite(full[i])) hi = std::max(hi, full[i] - least[i]);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (schedule_costs(plan, at(mid), jobs, budget_s).eta_s <= budget_s ? lo : hi) = mid;
  }
  f.cap_s = lo;
  const std::vector<double> c = at(lo);
  f.fitted = schedule_costs(plan, c, jobs, budget_s);
  for (std::size_t i = 0; i < plan.runs.size(); ++i)
    if (plan.runs[i].accuracy && std::isfinite(full[i]) && c[i] < full[i]) {
      plan.runs[i].cpu_allowance_s = c[i];
      f.cut.push_back(i);
    }
  return f;
}

void Harness::execute(Plan& plan) const {
  std::vector<RunRecord>& runs = plan.runs;
  std::size_t done = 0;
  // Estimated CPU of the runs not finished; a run cut to a CPU allowance (--budget) ends there.
  const auto planned = [](const RunRecord& r) {
    if (!std::isfinite(r.estimate_cpu_s)) return 0.0;
    return r.cpu_allowance_s > 0 ? r.cpu_allowance_s : r.estimate_cpu_s;  // an allowance is less
  };
  double left = 0.0;
  for (const RunRecord& r : runs) left += planned(r);
  std::mutex io;
  const bool talk = o_.progress && o_.mode != RunMode::reuse_only;
  const auto run_task = [&](std::size_t i) {
    if (talk) {
      std::lock_guard<std::mutex> l(io);
      std::fprintf(stderr, "[%zu/%zu] %s: start\n", i + 1, runs.size(), runs[i].key().c_str());
    }
    execute_one(runs[i]);
    std::lock_guard<std::mutex> l(io);
    ++done;
    left -= planned(runs[i]);
    if (talk)
      std::fprintf(stderr, "[%zu/%zu done] %s: %s (%.0f s)%s\n", done, runs.size(),
                   runs[i].key().c_str(), runs[i].error.empty() ? "ok" : runs[i].error.c_str(),
                   runs[i].wall_s,
                   left > 0 && done < runs.size()
                       ? fmt::format(", ETA {:.0f} s", left / std::max(1, o_.jobs)).c_str()
                       : "");
  };
  // One task per run, except the runs of a one-at-a-time method (LAMMPS: two workers would wait
  // on each other), the largest estimated first (run_order).
  const std::vector<std::vector<std::size_t>> tasks = run_order(plan);
  parallel_for(tasks.size(), o_.jobs, [&](std::size_t t) {
    for (std::size_t i : tasks[t]) run_task(i);
  });
}

ValidationReport Harness::judge(Plan& plan) const {
  ValidationReport rep;
  rep.preset = plan.preset.name;
  rep.convention = kConvention;
  const Models models = plan.preset.extrapolate ? load_models(o_.trade_models_dir) : Models{};
  for (RunRecord& r : plan.runs) {
    if (r.peer_only) continue;  // a reference only: its own rules are not selected
    std::vector<Verdict>& out = r.verdicts;
    if (!r.error.empty()) {
      for (const auto& rule : r.c.rules)
        if ((rule.methods.empty() ||
             std::find(rule.methods.begin(), rule.methods.end(), r.method) != rule.methods.end()) &&
            (o_.rules.empty() || cases::glob_match(o_.rules, rule.id)))
          out.push_back(failed(check_of(rule), "run failed: " + r.error));
      continue;
    }
    JudgeContext ctx;
    ctx.preset = plan.preset.name;
    ctx.expected_class = r.c.expected_class;
    const auto baseline = read_baseline(o_.baselines_dir, plan.preset.name, r.c.name, r.method);
    ctx.baseline = baseline ? &*baseline : nullptr;
    for (const RunRecord& p : plan.runs)
      if (&p != &r && p.c.name == r.c.name && p.measurement) ctx.peers[p.method] = &*p.measurement;
    if (const auto& model = models[static_cast<int>(r.method)])
      for (const Bias& b : model_bias(*model, r.c))
        if (const auto q = cases::quantity_from_name(b.quantity)) ctx.bias[*q] = {b.value, b.err};
    out = validation::judge(*r.measurement, r.method, r.c.rules, ctx, o_.rules);
  }
  for (const cases::Sweep& s : plan.sweeps) {
    std::map<Method, std::vector<SweepMember>> by_method;
    for (const RunRecord& r : plan.runs)
      if (member_of(s, r.c.name) && !r.peer_only)
        by_method[r.method].push_back({r.c.name, r.c.physics.alpha, r.c.physics.T_ratio,
                                       r.c.physics.dU, r.c.expected_class,
                                       r.measurement ? &*r.measurement : nullptr});
    const std::size_t n = s.members.empty() ? s.grid_cases.size() : s.members.size();
    for (auto& [method, members] : by_method) {
      // A sweep is judged for the methods that ran all its members, not for a method that ran
      // one of them as a cross-check (system_E with edmd in the ci preset).
      if (members.size() < n) continue;
      SweepRecord sr;
      sr.sweep = s.name;
      sr.method = method;
      for (const auto& m : members) sr.members.push_back(m.case_name);
      const auto baseline = read_baseline(o_.baselines_dir, plan.preset.name, s.name, method);
      sr.verdicts =
          judge_sweep(s.rules, members, o_.rules, baseline ? &baseline->deviations : nullptr);
      rep.sweeps.push_back(std::move(sr));
    }
  }
  rep.runs = std::move(plan.runs);
  rep.power = rule_power(rep);
  return rep;
}

}  // namespace granval::validation
