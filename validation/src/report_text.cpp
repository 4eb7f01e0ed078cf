// The console table and report.md (report_text.hpp).
#include "granval/validation/report_text.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "granval/theory/classify.hpp"

namespace granval::validation {

namespace {

std::string pm(const Value& v) {
  return format_value(v);
}

// The console's outcome column: a failure stands out.
std::string short_outcome(Outcome o) {
  static constexpr std::string_view kShort[] = {"pass", "FAIL", "known-dev", "skip"};
  static_assert(std::size(kShort) == static_cast<std::size_t>(Outcome::count_));
  return std::string(kShort[static_cast<int>(o)]);
}

std::string class_of(const RunRecord& c) {
  if (!c.measurement) return c.error.empty() ? "-" : "error";
  if (!c.measurement->measured) return "-";
  return std::string(theory::class_name(c.measurement->measured->classification.cls));
}

const Measured* measured_of(const RunRecord& c) {
  return c.measurement && c.measurement->measured ? &*c.measurement->measured : nullptr;
}

struct Counts {
  int pass = 0, fail = 0, known = 0, skip = 0;
  void add(const std::vector<Verdict>& v) {
    for (const auto& x : v) {
      if (x.outcome == Outcome::pass) ++pass;
      if (x.outcome == Outcome::fail) ++fail;
      if (x.outcome == Outcome::known_deviation) ++known;
      if (x.outcome == Outcome::skipped) ++skip;
    }
  }
};

// Every verdict of the report with where it was judged.
template <class F>
void each_verdict(const ValidationReport& r, F&& f) {
  for (const auto& c : r.runs)
    for (const auto& v : c.verdicts) f(c.key(), v);
  for (const auto& s : r.sweeps)
    for (const auto& v : s.verdicts) f(s.sweep + "." + std::string(cases::name(s.method)), v);
  for (const auto& v : r.theory) f(std::string("theory"), v);
}

// Source number (1-based) of each source text.
std::map<std::string, int> numbering(const std::vector<std::string>& sources) {
  std::map<std::string, int> n;
  for (std::size_t i = 0; i < sources.size(); ++i) n[sources[i]] = static_cast<int>(i) + 1;
  return n;
}

}  // namespace

std::vector<std::string> legend(const ValidationReport& r) {
  std::vector<std::string> out;
  each_verdict(r, [&](const std::string&, const Verdict& v) {
    if (!v.source.empty() && std::find(out.begin(), out.end(), v.source) == out.end())
      out.push_back(v.source);
  });
  return out;
}

std::string format_table(const ValidationReport& r) {
  std::ostringstream o;
  o << fmt::format("granval validate: preset {}, commit {}, {}; convention: {}\n", r.preset,
                   r.commit, r.date, r.convention);
  if (!r.theory.empty()) {
    Counts t;
    t.add(r.theory);
    o << fmt::format("theory checks: {} pass, {} fail\n", t.pass, t.fail);
  }
  o << fmt::format("{:<22} {:<7} {:<8} {:<8} {:<20} {:<22} {:<22} {:>6}\n", "case", "method",
                   "expected", "measured", "a", "gamma", "Phi", "time");
  for (const auto& c : r.runs) {
    const Measured* m = measured_of(c);
    o << fmt::format("{:<22} {:<7} {:<8} {:<8} {:<20} {:<22} {:<22} {:>5.0f}s{}\n", c.c.name,
                     cases::name(c.method), c.c.expected_class.value_or("-"), class_of(c),
                     m ? pm(m->a) : "-", m ? pm(m->gamma) : "-", m ? pm(m->Phi) : "-", c.wall_s,
                     c.peer_only ? "  (cross-check reference)" : "");
  }
  // The console's legend: the sources of the verdicts it prints (theory passes are counted).
  std::vector<std::string> sources;
  each_verdict(r, [&](const std::string& where, const Verdict& v) {
    if (where == "theory" && v.outcome != Outcome::fail) return;
    if (!v.source.empty() && std::find(sources.begin(), sources.end(), v.source) == sources.end())
      sources.push_back(v.source);
  });
  const auto number = numbering(sources);
  Counts all;
  all.add(r.theory);
  for (const auto& c : r.runs) all.add(c.verdicts);
  for (const auto& s : r.sweeps) all.add(s.verdicts);
  bool header = false;
  each_verdict(r, [&](const std::string& where, const Verdict& v) {
    if (where == "theory" && v.outcome != Outcome::fail) return;  // counted above
    if (!header) o << "verdicts (source numbers: see the legend below):\n", header = true;
    const auto it = number.find(v.source);
    o << fmt::format("  {:<22} {:<9} {} [{}]\n", where, short_outcome(v.outcome), v.message,
                     it == number.end() ? 0 : it->second);
  });
  for (const auto& c : r.runs) {
    if (!c.error.empty()) o << fmt::format("  ERROR {}: {}\n", c.key(), c.error);
    if (c.measurement && !c.measurement->measure_error.empty())
      o << fmt::format("  note {}: measure failed ({}); only profile-level rules judged\n", c.key(),
                       c.measurement->measure_error);
  }
  for (const auto& p : r.power)
    if (p.status == RulePower::Status::vacuous)
      o << fmt::format("  VACUOUS rule {} ({} vs {}): {}\n", p.rule_id, p.quantity, p.reference,
                       p.why);
  if (!sources.empty()) {
    o << "sources:\n";
    for (std::size_t i = 0; i < sources.size(); ++i)
      o << fmt::format("  [{}] {}\n", i + 1, sources[i]);
  }
  const int status = exit_status(r);
  o << fmt::format("{} rules: {} pass, {} fail, {} known deviations, {} skipped; {:.0f} s; {}\n",
                   all.pass + all.fail + all.known + all.skip, all.pass, all.fail, all.known,
                   all.skip, r.wall_s,
                   status == 0 ? "OK" : (status == 77 ? "NOTHING JUDGED (all skipped)" : "FAILED"));
  return o.str();
}

std::string markdown_report(const ValidationReport& r, const std::vector<std::string>& figures) {
  std::ostringstream o;
  const int status = exit_status(r);
  o << "# granval validation report\n\n";
  o << fmt::format(
      "- preset: `{}`\n- command: `{}`\n- commit: `{}`\n- date: {}\n- convention: {}\n"
      "- wall time: {:.0f} s\n- status: **{}**\n\n",
      r.preset, r.command, r.commit, r.date, r.convention, r.wall_s,
      status == 0 ? "OK (no rule failed)" : (status == 77 ? "nothing judged" : "FAILED"));
  o << "## Cases\n\n| case | method | N | blocks | class expected | class measured | a | γ | Φ | "
       "δT* | K | cpu (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.runs) {
    const Measured* m = measured_of(c);
    o << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0f} |\n",
                     c.c.name, cases::name(c.method), cases::particles(c.c, c.method),
                     m ? m->blocks : c.c.sampling.blocks, c.c.expected_class.value_or("–"),
                     class_of(c),
                     m ? pm(m->a) : "–", m ? pm(m->gamma) : "–", m ? pm(m->Phi) : "–",
                     m ? pm(m->dT) : "–", m ? pm(m->K) : "–",
                     c.measurement ? c.measurement->cost.cpu_s : 0.0);
  }
  if (std::any_of(r.runs.begin(), r.runs.end(), [](const RunRecord& c) { return c.accuracy; })) {
    o << "\n## Accuracy from the rules\n\nEach run's particle number and sampling, from the "
         "rules that read it (validation/README.md, \"Accuracy from the rules\"), why its "
         "sampling ended, and its CPU: planned (the estimate before the run, its source) and "
         "spent.\n\n| case | method | plan | sampling ended | CPU-s planned | CPU-s spent "
         "|\n|---|---|---|---|---|---|\n";
    double planned = 0, spent = 0;
    for (const auto& c : r.runs)
      if (c.accuracy) {
        const Measured* m = measured_of(c);
        const double cpu = c.measurement ? c.measurement->cost.cpu_s : NAN;
        o << fmt::format("| {} | {} | {} | {} | {:.0f} ({}) | {:.0f} |\n", c.c.name,
                         cases::name(c.method), c.accuracy->summary(),
                         m ? m->stop : (c.error.empty() ? "–" : c.error), c.estimate_cpu_s,
                         c.estimate_from, cpu);
        if (std::isfinite(c.estimate_cpu_s) && std::isfinite(cpu))
          planned += c.estimate_cpu_s, spent += cpu;
      }
    o << fmt::format("\nPlanned {:.0f} CPU-s, spent {:.0f} (the runs with both).\n", planned,
                     spent);
  }
  o << "\n## Transport coefficients (Grad convention)\n\n| case | method | η* | λ* | φ* | θ_x | "
       "θ_y |\n|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.runs)
    if (const Measured* m = measured_of(c))
      o << fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", c.c.name, cases::name(c.method),
                       pm(m->eta), pm(m->lambda), pm(m->phi), pm(m->theta_x), pm(m->theta_y));
  const auto esc = [](std::string s) {
    for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2)
      s.replace(i, 1, "\\|");
    return s;
  };
  const std::vector<std::string> sources = legend(r);
  const auto number = numbering(sources);
  o << "\n## Rules\n\n| where | rule | kind | verdict | measured | reference | diff | allowed | "
       "source | message |\n|---|---|---|---|---|---|---|---|---|---|\n";
  each_verdict(r, [&](const std::string& where, const Verdict& v) {
    const auto it = number.find(v.source);
    o << fmt::format("| {} | {} | {} | {} | {} | {} | {:.3g} | {:.3g} | [{}] | {} |\n", where,
                     v.rule_id, v.kind, outcome_name(v.outcome), pm({v.measured, v.measured_err}),
                     pm({v.expected, v.expected_err}), v.diff, v.allowed,
                     it == number.end() ? 0 : it->second, esc(v.message));
  });
  o << "\n## Sources\n\n";
  for (std::size_t i = 0; i < sources.size(); ++i)
    o << fmt::format("{}. {}\n", i + 1, esc(sources[i]));
  o << "\n## Rule power (can each rule fail?)\n\nA rule whose band reaches half the spread of "
       "its quantity over the cases where it is judged could not tell them apart "
       "(validation/README.md).\n\n| rule | quantity | reference | judged | band | spread | "
       "status | why |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : r.power)
    o << fmt::format("| {} | {} | {} | {} | {:.3g} – {:.3g} | {:.3g} ({} runs) | {} | {} |\n",
                     p.rule_id, p.quantity, p.reference, p.judged, p.band_min, p.band_max, p.spread,
                     p.spread_runs, status_name(p.status), esc(p.why));
  bool any_err = false;
  for (const auto& c : r.runs) any_err = any_err || !c.error.empty();
  if (any_err) {
    o << "\n## Errors\n\n";
    for (const auto& c : r.runs)
      if (!c.error.empty()) o << "- `" << c.key() << "`: " << esc(c.error) << "\n";
  }
  o << "\n## Figures\n\n";
  if (figures.empty())
    o << "No figures (python3 with h5py and matplotlib not available, or --no-figures); the "
         "tables above are the complete result. Data: `results.h5`.\n";
  for (const auto& f : figures) o << "![" << f << "](" << f << ")\n\n";
  return o.str();
}

}  // namespace granval::validation
