// A committed trade model (validation/trade_models/<method>.toml, written by granval tradeoff;
// schema in validation/README.md) and what the harness plans with it: the CPU cost of a run
// before it starts (granval validate's plan, ETA and --budget).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granval/cases/case.hpp"

namespace granval::validation {

struct TradeModel {
  std::string method, source, commit, date;
  double cost_rate = 0.0;  // CPU-s per particle per unit of simulated time at the reference
  double collision_rate = 0.0;  // collision_rate() of the reference case (0: not recorded)
  struct Knob {
    std::string key;
    double ref = 1.0, cost_power = 0.0;
    bool inverse = false;  // its discretisation variable is 1/value (cells per λ, N)
  };
  std::vector<Knob> knobs;
  // Per quantity: σ = noise / sqrt(N × sampled time × rate_ratio), the extrapolated value, and the bias
  // terms c·x^power ± err·x^power, x the knob's discretisation variable.
  struct Term {
    std::string knob;
    double power = 1, c = 0, err = 0;
  };
  struct Quantity {
    std::string name;
    double noise = 0, extrapolated = 0;
    std::vector<Term> bias;
    const Term* term(std::string_view knob_suffix) const;  // the term of a knob "….N"
  };
  std::vector<Quantity> quantities;
  const Quantity* quantity(std::string_view name) const;
};

// The bias the model gives each of its quantities at a case's settings, Σ c·x^power ± (the
// errors in quadrature; their correlation neglected): the correction to Δt, Δx → 0, N → ∞
// (DSMC), φ → 0, N → ∞ (EDMD), t_c → 0, N → ∞ (LAMMPS). Terms whose knob the case has no
// number for are left out.
struct Bias {
  std::string quantity;
  double value = 0, err = 0;
};
std::vector<Bias> model_bias(const TradeModel& m, const cases::Case& c);

// The model of `method` in dir (dir/<method>.toml); nullopt when there is none. Throws
// std::runtime_error for a malformed file.
std::optional<TradeModel> load_trade_model(const std::string& dir, cases::Method method);

// A knob's value in a case ("dsmc.dt_per_tcoll", "physics.solid_fraction", "lammps.N", …); NaN
// for a key the model may name but the case has no number for.
double knob_value(const cases::Case& c, const std::string& key);

// The largest local mean collision rate across the gap of c's steady state, ν = c̄(T) n/n̄ in
// sqrt(T−/m)/λ̄, as the theory start has it (sim::InitialState; the linear profile where theory
// has no state). DSMC's time step is dt_per_tcoll/ν (its cells follow the measured state), EDMD's
// events grow with it, and the correlation times of every method's block means shrink as 1/ν.
double collision_rate(const cases::Case& c);
// collision_rate(c) against the model's reference case (1 when the model has none): a run's
// cost per particle-time (DSMC, EDMD) grows, and its variance per particle-time shrinks, with it.
double rate_ratio(const TradeModel& m, const cases::Case& c);

// The simulated time a run of c is expected to take: the warm-up, max(warmup_min, 250) capped
// at warmup_max (250: the mean warm-up of A–F from the theory start with the cases' floor,
// bench/RESULTS.md), plus blocks × block_time.
double expected_sim_time(const cases::Case& c);

// CPU seconds of a run of c: cost_rate × N × expected_sim_time × Π (value/ref)^cost_power, × the
// rate_ratio for DSMC and EDMD.
double estimate_cpu(const TradeModel& m, const cases::Case& c, cases::Method method);

// "90", "90s", "20m", "1.5h" → seconds; throws std::invalid_argument.
double parse_duration(const std::string& text);

}  // namespace granval::validation
