#include "granval/validation/run_json.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace granval::validation {

namespace {

using nlohmann::json;

// The reduced numbers and where they live in Measured.
const std::vector<std::pair<const char*, Value Measured::*>>& numbers() {
  static const std::vector<std::pair<const char*, Value Measured::*>> v = {
      {"a", &Measured::a},
      {"gamma", &Measured::gamma},
      {"Phi", &Measured::Phi},
      {"K", &Measured::K},
      {"dT", &Measured::dT},
      {"eta", &Measured::eta},
      {"lambda", &Measured::lambda},
      {"theta_x", &Measured::theta_x},
      {"theta_y", &Measured::theta_y},
      {"phi", &Measured::phi}};
  return v;
}
const std::vector<std::pair<const char*, Value WallValues::*>>& wall_numbers() {
  static const std::vector<std::pair<const char*, Value WallValues::*>> v = {
      {"T_lo", &WallValues::T_lo},       {"T_hi", &WallValues::T_hi},
      {"n_lo", &WallValues::n_lo},       {"n_hi", &WallValues::n_hi},
      {"slip_lo", &WallValues::slip_lo}, {"slip_hi", &WallValues::slip_hi}};
  return v;
}

json num(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}
double from(const json& j, const std::string& key) {
  if (!j.contains(key)) throw std::invalid_argument("run JSON: missing key \"" + key + "\"");
  const json& v = j.at(key);
  return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
}

}  // namespace

const std::vector<std::string>& run_json_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"case", "method", "seed", "d", "alpha", "T_ratio", "dU"};
    for (const auto& [name, ptr] : numbers()) {
      k.push_back(name);
      k.push_back(std::string(name) + "_err");
    }
    for (const char* s : {"class", "class_confidence", "walls", "cost", "convention"})
      k.push_back(s);
    return k;
  }();
  return keys;
}

json run_json(const Measured& m) {
  json j = json::object();
  j["case"] = m.case_name;
  j["method"] = m.method;
  j["seed"] = m.seed;
  j["d"] = m.d;
  j["alpha"] = num(m.alpha);
  j["T_ratio"] = num(m.T_ratio);
  j["dU"] = num(m.dU);
  for (const auto& [name, ptr] : numbers()) {
    j[name] = num((m.*ptr).value);
    j[std::string(name) + "_err"] = num((m.*ptr).err);
  }
  j["class"] = std::string(theory::class_name(m.classification.cls));
  j["class_confidence"] = num(m.classification.confidence);
  json w = json::object();
  for (const auto& [name, ptr] : wall_numbers()) {
    w[name] = num((m.walls.*ptr).value);
    w[std::string(name) + "_err"] = num((m.walls.*ptr).err);
  }
  j["walls"] = w;
  j["cost"] = {{"cpu_s", m.cost.cpu_s},
               {"wall_s", m.cost.wall_s},
               {"particles", m.cost.particles},
               {"collisions", m.cost.collisions}};
  j["convention"] = m.convention;
  return j;
}

Measured measured_from_json(const json& j) {
  Measured m;
  for (const auto& k : run_json_keys())
    if (!j.contains(k)) throw std::invalid_argument("run JSON: missing key \"" + k + "\"");
  m.case_name = j.at("case").get<std::string>();
  m.method = j.at("method").get<std::string>();
  m.seed = j.at("seed").get<std::uint64_t>();
  m.d = j.at("d").get<int>();
  m.alpha = from(j, "alpha");
  m.T_ratio = from(j, "T_ratio");
  m.dU = from(j, "dU");
  for (const auto& [name, ptr] : numbers())
    m.*ptr = {from(j, name), from(j, std::string(name) + "_err")};
  // Signs and reason from the stored γ, Φ (default significance, 2σ); class and confidence as
  // stored.
  m.classification = classify_measured(m.gamma, m.Phi, MeasureOptions{}.sign_sigmas);
  m.classification.cls = theory::class_from_name(j.at("class").get<std::string>());
  m.classification.confidence = from(j, "class_confidence");
  for (const auto& [name, ptr] : wall_numbers())
    m.walls.*ptr = {from(j["walls"], name), from(j["walls"], std::string(name) + "_err")};
  const json& c = j.at("cost");
  m.cost.cpu_s = from(c, "cpu_s");
  m.cost.wall_s = from(c, "wall_s");
  m.cost.particles = c.at("particles").get<std::int64_t>();
  m.cost.collisions = c.at("collisions").get<std::int64_t>();
  m.convention = j.at("convention").get<std::string>();
  return m;
}

}  // namespace granval::validation
