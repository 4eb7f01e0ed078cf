// Regression baselines (baselines.hpp).
#include "granval/validation/baselines.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace granval::validation {

namespace {
using nlohmann::json;
json num(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}
double from(const json& j, const char* k) {
  return j.contains(k) && !j.at(k).is_null() ? j.at(k).get<double>()
                                             : std::numeric_limits<double>::quiet_NaN();
}
json value_json(const Value& v) {
  return {{"value", num(round_to_error(v.value, v.err))}, {"err", num(round_error(v.err))}};
}
}  // namespace

namespace {
// x rounded to `q` = 10^e: through a decimal string when e < 0, so that the stored number is
// the short decimal (0.0018), not its binary neighbour (0.0018000000000000002); never −0.
double round_to(double x, int e) {
  const double r = e < 0 ? std::stod(fmt::format("{:.{}f}", x, -e))
                         : std::round(x / std::pow(10.0, e)) * std::pow(10.0, e);
  return r == 0.0 ? 0.0 : r;
}
// The exponent of the second significant digit of err.
int second_digit(double err) {
  return static_cast<int>(std::floor(std::log10(err))) - 1;
}
}  // namespace

double round_error(double err) {
  if (!(err > 0) || !std::isfinite(err)) return err;
  return round_to(err, second_digit(err));
}

// Without an error (an estimator systematic) four significant digits of x itself.
double round_to_error(double x, double err) {
  if (!std::isfinite(x)) return x;
  if (!(err > 0) || !std::isfinite(err))
    return x == 0.0 ? x : round_to(x, second_digit(std::fabs(x)) - 2);
  return round_to(x, second_digit(err));
}

std::string baseline_path(const std::string& dir, const std::string& preset,
                          const std::string& case_name, cases::Method method) {
  return (std::filesystem::path(dir) / preset /
          (case_name + "." + std::string(cases::name(method)) + ".json"))
      .string();
}

std::optional<Baseline> read_baseline(const std::string& dir, const std::string& preset,
                                      const std::string& case_name, cases::Method method) {
  const std::string p = baseline_path(dir, preset, case_name, method);
  if (!std::filesystem::exists(p)) return std::nullopt;
  std::ifstream in(p);
  try {
    const json j = json::parse(in);
    Baseline b;
    b.path = p;
    b.case_name = j.at("case").get<std::string>();
    b.method = j.at("method").get<std::string>();
    b.preset = j.at("preset").get<std::string>();
    b.commit = j.at("commit").get<std::string>();
    b.date = j.at("date").get<std::string>();
    b.command = j.at("command").get<std::string>();
    b.seed = j.at("seed").get<std::uint64_t>();
    for (const auto& [k, v] : j.at("result").items()) {
      const auto q = cases::quantity_from_name(k);
      if (!q) throw std::invalid_argument("unknown quantity \"" + k + "\"");
      b.values[*q] = {from(v, "value"), from(v, "err")};
    }
    b.flow_class = j.value("class", std::string());
    if (j.contains("deviations"))
      for (const auto& [k, v] : j.at("deviations").items()) {
        b.deviations[k] = {from(v, "value"), from(v, "err")};
        if (v.contains("shift")) b.shifts[k] = from(v, "shift");
      }
    return b;
  } catch (const std::exception& e) {
    throw std::runtime_error(p + ": unreadable baseline: " + e.what());
  }
}

// The deviation of every judged known-deviation rule, inside its band or not: what a later
// run's deviation is compared with. Keyed by the verdict's id (a sweep's carries its series
// when it has several: "Phi_transition [α 0.9 T+/T− 10]").
namespace {
json deviations(const std::vector<cases::Rule>& rules, const std::vector<Verdict>& verdicts) {
  const auto known = [&](const std::string& id) {
    return std::any_of(rules.begin(), rules.end(), [&](const cases::Rule& r) {
      return r.known_deviation && (id == r.id || id.rfind(r.id + " [", 0) == 0);
    });
  };
  json dev = json::object();
  for (const Verdict& v : verdicts)
    if (v.outcome != Outcome::skipped && std::isfinite(v.diff) && known(v.rule_id)) {
      const double err = std::hypot(v.measured_err, v.expected_err);
      dev[v.rule_id] = value_json({v.diff, err});
      if (v.shift) dev[v.rule_id]["shift"] = num(round_to_error(*v.shift, err));
    }
  return dev;
}

// Schema and provenance: what every baseline starts with.
json header(const std::string& name, cases::Method method, std::uint64_t seed,
            const Provenance& p) {
  json j;
  j["schema"] = "granval.baseline/2";
  j["case"] = name;
  j["method"] = std::string(cases::name(method));
  j["preset"] = p.preset;
  j["commit"] = p.commit;
  j["date"] = p.date;
  j["command"] = p.command;
  j["seed"] = seed;
  j["convention"] = kConvention;
  return j;
}
}  // namespace

json make_baseline(const Measurement& m, const cases::Case& c, cases::Method method,
                   std::uint64_t seed, const std::vector<Verdict>& verdicts, const Provenance& p) {
  json j = header(c.name, method, seed, p);
  j["settings"] = {{"N", cases::particles(c, method)},
                   {"layers", c.sampling.layers},
                   {"blocks", c.sampling.blocks},
                   {"block_time", c.sampling.block_time},
                   {"warmup_min", c.sampling.warmup_min},
                   {"warmup_max", c.sampling.warmup_max},
                   {"alpha", c.physics.alpha},
                   {"T_ratio", c.physics.T_ratio},
                   {"dU", c.physics.dU},
                   {"h", c.physics.h}};
  json res = json::object();
  for (cases::Quantity q : cases::all_quantities()) {
    const auto v = value_of(m, q);
    if (v && std::isfinite(v->value)) res[std::string(cases::name(q))] = value_json(*v);
  }
  j["result"] = res;
  if (m.measured) j["class"] = std::string(theory::class_name(m.measured->classification.cls));
  j["deviations"] = deviations(c.rules, verdicts);
  return j;
}

json make_sweep_baseline(const cases::Sweep& s, cases::Method method,
                         const std::vector<Verdict>& verdicts, const Provenance& p) {
  json j = header(s.name, method, 0, p);
  j["members"] = s.members;
  j["result"] = json::object();
  j["deviations"] = deviations(s.rules, verdicts);
  return j;
}

void write_baseline(const std::string& dir, const json& b) {
  const auto method = cases::method_from_name(b.at("method").get<std::string>());
  const std::string p = baseline_path(dir, b.at("preset").get<std::string>(),
                                      b.at("case").get<std::string>(), *method);
  std::filesystem::create_directories(std::filesystem::path(p).parent_path());
  write_file_atomic(p, b.dump(2) + "\n");
}

}  // namespace granval::validation
