// Presets, sweeps, rule vocabulary and file discovery of the case library (cases/README.md).
#include "granval/cases/library.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "load_detail.hpp"

namespace granval::cases {

bool glob_match(const std::string& pat, const std::string& s) {
  return ::fnmatch(pat.c_str(), s.c_str(), 0) == 0;
}

namespace {
std::vector<std::string> toml_in(const std::filesystem::path& dir, bool skip_presets) {
  std::vector<std::string> out;
  if (!std::filesystem::is_directory(dir)) return out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".toml") continue;
    if (skip_presets && e.path().filename() == "presets.toml") continue;
    out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

std::vector<std::string> case_files(const std::string& dir) {
  return toml_in(dir, true);
}
std::vector<std::string> sweep_files(const std::string& dir) {
  return toml_in(std::filesystem::path(dir) / "sweeps", false);
}

// ---- presets --------------------------------------------------------------------------------

std::vector<Preset> load_presets(const std::string& path) {
  detail::Reader r{path, {}};
  const toml::table root = detail::parse_toml(detail::read_text(path, "preset file"), path);
  if (root.empty()) throw CaseError(path + ": no presets, expected at least one [<preset>] table");
  const std::vector<std::string> keys = {"description",      "cases",        "sweeps",    "methods",
                                         "extra_runs",       "N_scale",      "N_min",     "blocks",
                                         "block_time_scale", "warmup_scale", "budget_min", "accuracy",
                                         "extrapolate"};
  std::vector<Preset> out;
  for (auto&& [k, v] : root) {
    const std::string name(k.str());
    const toml::table* t = r.table(root, "", name);
    r.check_keys(*t, name, keys);
    Preset p;
    p.name = name;
    r.read(*t, name, "description", p.description);
    r.read(*t, name, "cases", p.cases);
    r.read(*t, name, "sweeps", p.sweeps);
    r.read(*t, name, "methods", p.methods);
    r.read(*t, name, "extra_runs", p.extra_runs);
    r.read(*t, name, "N_scale", p.N_scale);
    r.read(*t, name, "N_min", p.N_min);
    if (r.get(*t, name, "blocks")) {
      int b = 0;
      r.read(*t, name, "blocks", b);
      p.blocks = b;
    }
    r.read(*t, name, "block_time_scale", p.block_time_scale);
    r.read(*t, name, "warmup_scale", p.warmup_scale);
    r.read(*t, name, "budget_min", p.budget_min);
    std::string accuracy = "fixed";
    r.read(*t, name, "accuracy", accuracy);
    p.accuracy_from_rules = accuracy == "rules";
    r.read(*t, name, "extrapolate", p.extrapolate);
    const detail::Checker c{path, &r.lines};
    if (accuracy != "fixed" && accuracy != "rules")
      c.bad(name + ".accuracy", "\"" + accuracy + "\"", "\"fixed\" or \"rules\"");
    if (!(p.N_scale > 0) || !std::isfinite(p.N_scale))
      c.bad(name + ".N_scale", detail::fmt_num(p.N_scale), "N_scale > 0");
    if (p.N_min < 0 || p.N_min > kMaxParticles)
      c.bad(name + ".N_min", std::to_string(p.N_min),
            "0 <= N_min <= " + std::to_string(kMaxParticles) + " (the particle limit)");
    if (p.blocks && (*p.blocks < 2 || *p.blocks > detail::kMaxBlocks))
      c.bad(name + ".blocks", std::to_string(*p.blocks),
            "2 <= blocks <= " + std::to_string(detail::kMaxBlocks));
    if (!(p.block_time_scale > 0) || !std::isfinite(p.block_time_scale))
      c.bad(name + ".block_time_scale", detail::fmt_num(p.block_time_scale),
            "block_time_scale > 0 (finite)");
    if (!(p.warmup_scale > 0) || !std::isfinite(p.warmup_scale))
      c.bad(name + ".warmup_scale", detail::fmt_num(p.warmup_scale), "warmup_scale > 0 (finite)");
    if (!(p.budget_min >= 0) || !std::isfinite(p.budget_min))
      c.bad(name + ".budget_min", detail::fmt_num(p.budget_min), "budget_min >= 0 (finite)");
    for (const auto& e : p.extra_runs)
      if (e.find('.') == std::string::npos)
        c.bad(name + ".extra_runs", "\"" + e + "\"", "patterns of the form <case>.<method>");
    if (p.cases.empty() && p.sweeps.empty())
      c.bad(name + ".cases", "[]", "at least one case or sweep pattern");
    out.push_back(std::move(p));
  }
  return out;
}

Preset find_preset(const std::vector<Preset>& presets, const std::string& name) {
  std::vector<std::string> names;
  for (const auto& p : presets) {
    if (p.name == name) return p;
    names.push_back(p.name);
  }
  throw CaseError("unknown preset \"" + name + "\", expected one of: " + detail::join(names));
}

Case apply_preset(const Case& c, const Preset& p) {
  Case out = c;
  const auto scale = [&](std::int64_t N) {
    return std::max<std::int64_t>(p.N_min, std::llround(static_cast<double>(N) * p.N_scale));
  };
  out.dsmc.N = scale(c.dsmc.N);
  out.edmd.N = scale(c.edmd.N);
  out.lammps.N = scale(c.lammps.N);
  if (p.blocks) out.sampling.blocks = *p.blocks;
  out.sampling.block_time = c.sampling.block_time * p.block_time_scale;
  out.sampling.warmup_min = c.sampling.warmup_min * p.warmup_scale;
  out.sampling.warmup_max = c.sampling.warmup_max * p.warmup_scale;
  if (out.sampling.sample_interval >= out.sampling.block_time) out.sampling.sample_interval = 0;
  if (!p.methods.empty()) {
    const auto runs = [&](const std::vector<Method>& v, Method m) {
      return std::find(v.begin(), v.end(), m) != v.end();
    };
    std::vector<Method> keep;
    for (Method m : c.methods)
      if (runs(p.methods, m) ||
          std::any_of(p.extra_runs.begin(), p.extra_runs.end(), [&](const std::string& pat) {
            return glob_match(pat, c.name + "." + std::string(name(m)));
          }))
        keep.push_back(m);
    out.methods = keep;  // may be empty: the preset does not run this case
    if (keep.empty()) return out;
    // Rules restricted to methods the preset does not run are dropped with them, and so are
    // cross-checks against a method it does not run.
    std::vector<Rule> rules;
    for (auto r : out.rules) {
      if (const auto ref = as_method(r.reference); ref && !runs(keep, *ref)) continue;
      std::vector<Method> rm;
      for (Method m : r.methods)
        if (runs(keep, m)) rm.push_back(m);
      if (!r.methods.empty() && rm.empty()) continue;
      r.methods = rm;
      rules.push_back(std::move(r));
    }
    out.rules = std::move(rules);
  }
  try {
    check_case(out);
  } catch (const CaseError& e) {
    throw CaseError(std::string(e.what()) + " (after preset " + p.name + ": N_scale = " +
                    detail::fmt_num(p.N_scale) + ", N_min = " + std::to_string(p.N_min) +
                    ", block_time_scale = " + detail::fmt_num(p.block_time_scale) +
                    ", warmup_scale = " + detail::fmt_num(p.warmup_scale) + ")");
  }
  return out;
}

// ---- sweeps ---------------------------------------------------------------------------------

Sweep load_sweep(const std::string& path) {
  detail::Reader r{path, {}};
  const toml::table root = detail::parse_toml(detail::read_text(path, "sweep file"), path);
  r.check_keys(root, "", {"name", "description", "members", "base", "grid", "rule_sets", "rules"});
  // The library is the parent of sweeps/ (rule sets in <library>/rules/).
  const std::string library = std::filesystem::path(path).parent_path().parent_path().string();
  Sweep s;
  s.source = path;
  s.name = std::filesystem::path(path).stem().string();
  std::string name = s.name;
  r.read(root, "", "name", name);
  if (name != s.name)
    r.fail(r.line_of("name"), "name = \"" + name + "\", expected \"" + s.name +
                                  "\" (the sweep name is the file name)");
  r.read(root, "", "description", s.description);
  r.read(root, "", "members", s.members);
  {
    std::set<std::string> seen;
    for (const auto& m : s.members)
      if (!seen.insert(m).second)
        detail::Checker{path, &r.lines}.bad("members", "\"" + m + "\"", "each member once");
  }
  const toml::table* base = r.table(root, "", "base");
  const toml::table* grid = r.table(root, "", "grid");
  const detail::Checker top{path, &r.lines};
  if (s.members.empty() == (base == nullptr))
    top.bad("members", s.members.empty() ? "[]" : "[…]",
            "either members = [case names] or a [base] case with a [grid], not both");
  if ((base == nullptr) != (grid == nullptr))
    top.bad(base ? "grid" : "base", "(missing)", "[base] and [grid] together");
  if (base) {
    Case b;
    detail::read_case_body(r, *base, "base", b, {}, library);
    r.check_keys(*grid, "grid", {"alpha", "T_ratio", "dU"});
    std::vector<double> alphas{b.physics.alpha}, ratios{b.physics.T_ratio}, dus{b.physics.dU};
    r.read(*grid, "grid", "alpha", alphas);
    r.read(*grid, "grid", "T_ratio", ratios);
    r.read(*grid, "grid", "dU", dus);
    // An empty axis would make a sweep of no members, judged as if it had passed.
    for (const auto& [axis, v] :
         {std::pair{"alpha", &alphas}, std::pair{"T_ratio", &ratios}, std::pair{"dU", &dus}})
      if (v->empty())
        top.bad(std::string("grid.") + axis, "[]", "at least one value (a sweep with no members)");
    // Range errors of members point at the line that set the value: [grid] or [base].
    std::map<std::string, int> lines;
    for (const auto& [k, l] : r.lines)
      if (k.rfind("base.", 0) == 0) lines[k.substr(5)] = l;
    for (const char* g : {"alpha", "T_ratio", "dU"})
      if (r.line_of(std::string("grid.") + g) > 0)
        lines[std::string("physics.") + g] = r.line_of(std::string("grid.") + g);
    for (double al : alphas)
      for (double tr : ratios)
        for (double du : dus) {
          Case m = b;
          m.physics.alpha = al;
          m.physics.T_ratio = tr;
          m.physics.dU = du;
          m.name = s.name + "-a" + detail::fmt_num(al) + "-T" + detail::fmt_num(tr) + "-dU" +
                   detail::fmt_num(du);
          m.source = path;
          detail::check(m, detail::Checker{path, &lines});
          s.grid_cases.push_back(std::move(m));
        }
  }
  detail::read_case_rules(r, root, "", library, nullptr, s.rule_sets, s.rules);
  return s;
}

}  // namespace granval::cases
