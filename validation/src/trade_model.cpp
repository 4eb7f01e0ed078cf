// Trade models (trade_model.hpp).
#include "granval/validation/trade_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <toml++/toml.h>

#include "granval/sim/geometry.hpp"
#include "granval/sim/initial_state.hpp"

namespace granval::validation {

namespace {
constexpr double kTypicalWarmup = 250.0;  // expected_sim_time
}

std::optional<TradeModel> load_trade_model(const std::string& dir, cases::Method method) {
  const std::string path = dir + "/" + std::string(cases::name(method)) + ".toml";
  if (!std::filesystem::exists(path)) return std::nullopt;
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(path + ": " + std::string(e.description()));
  }
  TradeModel m;
  m.source = path;
  m.method = t["method"].value_or(std::string());
  m.commit = t["commit"].value_or(std::string());
  m.date = t["date"].value_or(std::string());
  m.cost_rate = t["cost_rate"].value_or(0.0);
  m.collision_rate = t["collision_rate"].value_or(0.0);
  if (m.method != cases::name(method) || !(m.cost_rate > 0) || !std::isfinite(m.cost_rate))
    throw std::runtime_error(path + ": expected method = \"" + std::string(cases::name(method)) +
                             "\" and cost_rate > 0");
  if (const toml::array* knobs = t["knobs"].as_array())
    for (const toml::node& n : *knobs) {
      const toml::table* k = n.as_table();
      if (!k) throw std::runtime_error(path + ": [[knobs]] entries must be tables");
      TradeModel::Knob kn{(*k)["key"].value_or(std::string()), (*k)["ref"].value_or(1.0),
                          (*k)["cost_power"].value_or(0.0), (*k)["inverse"].value_or(false)};
      if (kn.key.empty() || !(kn.ref > 0))
        throw std::runtime_error(path + ": a knob needs key and ref > 0");
      m.knobs.push_back(kn);
    }
  if (const toml::array* qs = t["quantities"].as_array())
    for (const toml::node& n : *qs) {
      const toml::table* q = n.as_table();
      if (!q) throw std::runtime_error(path + ": [[quantities]] entries must be tables");
      TradeModel::Quantity mq{(*q)["name"].value_or(std::string()), (*q)["noise"].value_or(0.0),
                              (*q)["extrapolated"].value_or(0.0), {}};
      if (const toml::array* bias = (*q)["bias"].as_array())
        for (const toml::node& b : *bias)
          if (const toml::table* bt = b.as_table())
            mq.bias.push_back({(*bt)["knob"].value_or(std::string()),
                               (*bt)["power"].value_or(1.0), (*bt)["c"].value_or(0.0),
                               (*bt)["err"].value_or(0.0)});
      m.quantities.push_back(mq);
    }
  return m;
}

const TradeModel::Term* TradeModel::Quantity::term(std::string_view suffix) const {
  for (const Term& t : bias)
    if (t.knob.size() >= suffix.size() &&
        t.knob.compare(t.knob.size() - suffix.size(), suffix.size(), suffix) == 0)
      return &t;
  return nullptr;
}

std::vector<Bias> model_bias(const TradeModel& m, const cases::Case& c) {
  std::vector<Bias> out;
  for (const TradeModel::Quantity& q : m.quantities) {
    Bias b{q.name};
    double var = 0;
    for (const TradeModel::Term& t : q.bias) {
      const auto k = std::find_if(m.knobs.begin(), m.knobs.end(),
                                  [&](const TradeModel::Knob& kn) { return kn.key == t.knob; });
      const double v = knob_value(c, t.knob);
      if (k == m.knobs.end() || !std::isfinite(v) || !(v > 0)) continue;
      const double xp = std::pow(k->inverse ? 1.0 / v : v, t.power);
      b.value += t.c * xp;
      var += t.err * t.err * xp * xp;
    }
    b.err = std::sqrt(var);
    out.push_back(b);
  }
  return out;
}

const TradeModel::Quantity* TradeModel::quantity(std::string_view name) const {
  for (const Quantity& q : quantities)
    if (q.name == name) return &q;
  return nullptr;
}

double knob_value(const cases::Case& c, const std::string& key) {
  if (key == "dsmc.dt_per_tcoll") return c.dsmc.dt_per_tcoll;
  if (key == "dsmc.cells_per_mfp") return c.dsmc.cells_per_mfp;
  if (key == "dsmc.N") return static_cast<double>(c.dsmc.N);
  if (key == "edmd.N") return static_cast<double>(c.edmd.N);
  if (key == "lammps.N") return static_cast<double>(c.lammps.N);
  if (key == "physics.solid_fraction") return c.physics.solid_fraction;
  if (key == "lammps.contact_time") return sim::lammps_contact_time(c);
  return std::numeric_limits<double>::quiet_NaN();
}

double collision_rate(const cases::Case& c) {
  // The steady state as the theory start has it (whatever the case's own start), on a grid.
  const sim::Geometry g = sim::make_geometry(c.physics, 1.0);
  const sim::InitialState st(g, cases::Sampling::Start::theory);
  double nu = 0;
  for (int i = 0; i <= 256; ++i) {
    const double y = g.y_lo + g.h * i / 256.0;
    nu = std::max(nu, sim::mean_speed(c.physics.d, st.T(y)) * st.n(y));
  }
  return nu;
}

double rate_ratio(const TradeModel& m, const cases::Case& c) {
  return m.collision_rate > 0 ? collision_rate(c) / m.collision_rate : 1.0;
}

double expected_sim_time(const cases::Case& c) {
  const cases::Sampling& s = c.sampling;
  return std::min(std::max(s.warmup_min, kTypicalWarmup), s.warmup_max) + s.blocks * s.block_time;
}

double estimate_cpu(const TradeModel& m, const cases::Case& c, cases::Method method) {
  const double N = static_cast<double>(cases::particles(c, method));
  double f = 1.0;
  for (const TradeModel::Knob& k : m.knobs) {
    const double v = knob_value(c, k.key);
    if (std::isfinite(v) && v > 0) f *= std::pow(v / k.ref, k.cost_power);
  }
  // DSMC's steps and EDMD's events per unit time grow with the collision rate; LAMMPS's steps
  // are set by its contact time (a knob).
  if (method != cases::Method::lammps) f *= rate_ratio(m, c);
  return m.cost_rate * N * expected_sim_time(c) * f;
}

double parse_duration(const std::string& text) {
  std::size_t used = 0;
  double v = std::numeric_limits<double>::quiet_NaN();
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  const std::string unit = text.substr(std::min(used, text.size()));
  const double scale = unit.empty() || unit == "s" ? 1.0
                       : unit == "m"               ? 60.0
                       : unit == "h"               ? 3600.0
                                                   : std::numeric_limits<double>::quiet_NaN();
  if (used == 0 || !std::isfinite(v) || !(v > 0) || !std::isfinite(scale))
    throw std::invalid_argument("'" + text + "', expected a duration > 0: 90, 90s, 20m or 1.5h");
  return v * scale;
}

}  // namespace granval::validation
