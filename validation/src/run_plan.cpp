// plan.json (run_plan.hpp): writing, reading and re-making the plan of a validation.
#include "granval/validation/run_plan.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace granval::validation {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

nlohmann::ordered_json num_or_null(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}
double num_or_nan(const json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

// Keys in the order written (ordered_json): a run's line starts with {"index":.
nlohmann::ordered_json run_json(const PlannedRun& r) {
  nlohmann::ordered_json j;
  j["index"] = r.index;
  j["id"] = r.id;
  j["case"] = r.case_name;
  j["method"] = std::string(cases::name(r.method));
  j["seed"] = r.seed;
  j["peer_only"] = r.peer_only;
  j["N"] = r.N;
  j["blocks"] = r.blocks;
  j["block_time"] = r.block_time;
  if (r.accuracy) {
    const AccuracyPlan& a = *r.accuracy;
    j["accuracy"] = nlohmann::ordered_json{{"N", a.N},
                                           {"min_blocks", a.min_blocks},
                                           {"max_blocks", a.max_blocks},
                                           {"expected_blocks", a.expected_blocks},
                                           {"why", a.why},
                                           {"needs", a.needs}};
  } else {
    j["accuracy"] = nullptr;
  }
  j["cpu_allowance_s"] = r.cpu_allowance_s;
  j["estimate_cpu_s"] = num_or_null(r.estimate_cpu_s);
  j["estimate_from"] = r.estimate_from;
  return j;
}

std::string methods_text(const std::vector<cases::Method>& v) {
  std::vector<std::string_view> names;
  for (cases::Method m : v) names.push_back(cases::name(m));
  return fmt::format("{}", fmt::join(names, ","));
}

// FNV-1a, 64 bit.
void fnv(std::uint64_t& h, const std::string& bytes) {
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
}

}  // namespace

std::string fingerprint(const std::string& dir, const std::string& ext) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file() && (ext.empty() || e.path().string().ends_with(ext)))
        files.push_back(fs::relative(e.path(), dir));
  std::sort(files.begin(), files.end());
  std::uint64_t h = 14695981039346656037ull;
  for (const fs::path& f : files) {
    std::ifstream in(fs::path(dir) / f, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    fnv(h, f.string() + '\0');
    fnv(h, text.str() + '\0');
  }
  return fmt::format("fnv1a64:{:016x} ({} files)", h, files.size());
}

PlanFile plan_file(const Plan& plan, const HarnessOptions& o) {
  PlanFile f;
  f.library = fs::absolute(o.library).lexically_normal().string();
  f.preset = o.preset;
  f.cases_glob = o.cases_glob;
  f.rules = o.rules;
  f.methods = o.methods;
  f.with_peers = o.with_peers;
  f.seed = o.seed;
  f.baselines_dir = fs::absolute(o.baselines_dir).lexically_normal().string();
  f.trade_models_dir = fs::absolute(o.trade_models_dir).lexically_normal().string();
  f.library_fingerprint = fingerprint(f.library, ".toml");
  f.models_fingerprint = fingerprint(f.trade_models_dir, "");
  const auto cost = [&](std::size_t i) {
    const double e = plan.runs[i].estimate_cpu_s;
    return std::isfinite(e) ? e : 0.0;
  };
  std::vector<std::size_t> order(plan.runs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cost(a) > cost(b); });
  for (std::size_t i : order) {
    const RunRecord& r = plan.runs[i];
    PlannedRun p;
    p.index = static_cast<int>(f.runs.size());
    p.id = r.key();
    p.case_name = r.c.name;
    p.method = r.method;
    p.seed = r.seed;
    p.peer_only = r.peer_only;
    p.N = cases::particles(r.c, r.method);
    p.blocks = r.c.sampling.blocks;
    p.block_time = r.c.sampling.block_time;
    p.accuracy = r.accuracy;
    p.cpu_allowance_s = r.cpu_allowance_s;
    p.estimate_cpu_s = r.estimate_cpu_s;
    p.estimate_from = r.estimate_from;
    if (!std::isfinite(r.estimate_cpu_s))
      ++f.unknown;
    else  // a run cut to a CPU allowance (--budget) ends there
      f.cpu_s += r.cpu_allowance_s > 0 ? r.cpu_allowance_s : r.estimate_cpu_s;
    f.runs.push_back(std::move(p));
  }
  return f;
}

std::string plan_file_text(const PlanFile& f) {
  nlohmann::ordered_json h;
  h["schema"] = kPlanSchema;
  h["command"] = f.command;
  h["commit"] = f.commit;
  h["date"] = f.date;
  h["library"] = f.library;
  h["library_fingerprint"] = f.library_fingerprint;
  h["trade_models"] = f.trade_models_dir;
  h["trade_models_fingerprint"] = f.models_fingerprint;
  h["baselines"] = f.baselines_dir;
  h["preset"] = f.preset;
  h["cases"] = f.cases_glob;
  h["methods"] = methods_text(f.methods);
  h["with_peers"] = f.with_peers;
  h["rules"] = f.rules;
  h["seed"] = f.seed;
  h["n_runs"] = f.runs.size();
  h["estimated_cpu_s"] = f.cpu_s;
  h["estimated_cpu_hours"] = f.cpu_s / 3600.0;
  h["runs_without_estimate"] = f.unknown;
  std::string head = h.dump();
  head.pop_back();  // the closing brace: "runs" follows, one run per line
  std::string text = head + ",\"runs\":[\n";
  for (std::size_t i = 0; i < f.runs.size(); ++i)
    text += run_json(f.runs[i]).dump() + (i + 1 < f.runs.size() ? ",\n" : "\n");
  return text + "]}\n";
}

PlanFile read_plan_file(const std::string& path) {
  const auto bad = [&](const std::string& what) {
    return std::invalid_argument(path + ": " + what);
  };
  std::ifstream in(path);
  if (!in) throw bad("cannot read the plan (expected DIR/plan.json written by granval plan)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw bad(std::string("not a plan file (invalid JSON: ") + e.what() + ")");
  }
  if (!j.is_object() || j.value("schema", "") != kPlanSchema)
    throw bad(std::string("not a plan file (schema \"") + kPlanSchema + "\" expected)");
  PlanFile f;
  try {
    f.command = j.at("command").get<std::string>();
    f.commit = j.at("commit").get<std::string>();
    f.date = j.at("date").get<std::string>();
    f.library = j.at("library").get<std::string>();
    f.library_fingerprint = j.at("library_fingerprint").get<std::string>();
    f.trade_models_dir = j.at("trade_models").get<std::string>();
    f.models_fingerprint = j.at("trade_models_fingerprint").get<std::string>();
    f.baselines_dir = j.at("baselines").get<std::string>();
    f.preset = j.at("preset").get<std::string>();
    f.cases_glob = j.at("cases").get<std::string>();
    std::stringstream list(j.at("methods").get<std::string>());
    for (std::string name; std::getline(list, name, ',');) {
      const auto m = cases::method_from_name(name);
      if (!m) throw bad("methods: unknown method '" + name + "'");
      f.methods.push_back(*m);
    }
    f.with_peers = j.at("with_peers").get<bool>();
    f.rules = j.at("rules").get<std::string>();
    f.seed = j.at("seed").get<std::uint64_t>();
    f.cpu_s = j.at("estimated_cpu_s").get<double>();
    f.unknown = j.at("runs_without_estimate").get<int>();
    for (const json& r : j.at("runs")) {
      PlannedRun p;
      p.index = r.at("index").get<int>();
      if (p.index != static_cast<int>(f.runs.size()))
        throw bad(fmt::format("runs: entry {} has index {}", f.runs.size(), p.index));
      p.id = r.at("id").get<std::string>();
      p.case_name = r.at("case").get<std::string>();
      const auto m = cases::method_from_name(r.at("method").get<std::string>());
      if (!m) throw bad("run " + p.id + ": unknown method");
      p.method = *m;
      p.seed = r.at("seed").get<std::uint64_t>();
      p.peer_only = r.at("peer_only").get<bool>();
      p.N = r.at("N").get<std::int64_t>();
      p.blocks = r.at("blocks").get<int>();
      p.block_time = r.at("block_time").get<double>();
      if (const json& a = r.at("accuracy"); !a.is_null()) {
        AccuracyPlan ap;
        ap.N = a.at("N").get<std::int64_t>();
        ap.min_blocks = a.at("min_blocks").get<int>();
        ap.max_blocks = a.at("max_blocks").get<int>();
        ap.expected_blocks = a.at("expected_blocks").get<int>();
        ap.why = a.at("why").get<std::string>();
        ap.needs = a.at("needs").get<std::string>();
        p.accuracy = ap;
      }
      p.cpu_allowance_s = r.at("cpu_allowance_s").get<double>();
      p.estimate_cpu_s = num_or_nan(r.at("estimate_cpu_s"));
      p.estimate_from = r.at("estimate_from").get<std::string>();
      f.runs.push_back(std::move(p));
    }
  } catch (const json::exception& e) {
    throw bad(std::string("not a plan file (") + e.what() + ")");
  }
  return f;
}

HarnessOptions harness_options(const PlanFile& f, const std::string& runs_dir) {
  HarnessOptions o;
  o.library = f.library;
  o.preset = f.preset;
  o.cases_glob = f.cases_glob;
  o.methods = f.methods;
  o.with_peers = f.with_peers;
  o.runs_dir = runs_dir;
  o.baselines_dir = f.baselines_dir;
  o.rules = f.rules;
  o.seed = f.seed;
  o.trade_models_dir = f.trade_models_dir;
  return o;
}

Plan replan(const PlanFile& f, const Harness& h) {
  const auto changed = [](const std::string& what) {
    return std::invalid_argument(what + "; make a new plan with granval plan");
  };
  if (const std::string now = fingerprint(f.library, ".toml"); now != f.library_fingerprint)
    throw changed("the case files of " + f.library + " changed since the plan was made (" +
                  f.library_fingerprint + ", now " + now + ")");
  if (const std::string now = fingerprint(f.trade_models_dir, ""); now != f.models_fingerprint)
    throw changed("the trade models of " + f.trade_models_dir +
                  " changed since the plan was made (" + f.models_fingerprint + ", now " + now +
                  ")");
  Plan plan = h.plan();
  if (plan.runs.size() != f.runs.size())
    throw changed(fmt::format("the case files give {} runs, the plan has {}", plan.runs.size(),
                              f.runs.size()));
  for (const PlannedRun& p : f.runs) {
    auto it = std::find_if(plan.runs.begin(), plan.runs.end(),
                           [&](const RunRecord& r) { return r.key() == p.id; });
    if (it == plan.runs.end())
      throw changed("run " + p.id + " is no longer in the case files' plan");
    RunRecord& r = *it;
    const auto differs = [&](const std::string& what, const auto& now, const auto& then) {
      if (now != then)
        throw changed(fmt::format("run {}: {} = {} from the case files, {} in the plan", p.id, what,
                                  now, then));
    };
    differs("seed", r.seed, p.seed);
    differs("peer_only", r.peer_only, p.peer_only);
    differs("N", cases::particles(r.c, r.method), p.N);
    differs("sampling.blocks", r.c.sampling.blocks, p.blocks);
    differs("sampling.block_time", r.c.sampling.block_time, p.block_time);
    differs("accuracy plan", r.accuracy.has_value(), p.accuracy.has_value());
    if (r.accuracy) {
      differs("accuracy N", r.accuracy->N, p.accuracy->N);
      differs("accuracy min_blocks", r.accuracy->min_blocks, p.accuracy->min_blocks);
      differs("accuracy max_blocks", r.accuracy->max_blocks, p.accuracy->max_blocks);
      differs("accuracy needs", r.accuracy->needs, p.accuracy->needs);
      // expected_blocks is an estimate (Harness::estimate may refine it): the plan's holds.
      r.accuracy->expected_blocks = p.accuracy->expected_blocks;
    }
    r.cpu_allowance_s = p.cpu_allowance_s;
    r.estimate_cpu_s = p.estimate_cpu_s;
    r.estimate_from = p.estimate_from;
  }
  return plan;
}

std::string stored_run_mismatch(const PlannedRun& p, const Measurement& m) {
  if (m.seed != p.seed) return fmt::format("seed {} stored, {} planned", m.seed, p.seed);
  if (m.cost.particles != p.N)
    return fmt::format("{} particles stored, {} planned", m.cost.particles, p.N);
  return "";
}

}  // namespace granval::validation
