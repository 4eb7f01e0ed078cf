// The speed–accuracy trade of one method on one case (issue 12, `granval tradeoff`). The study
// varies one accuracy knob at a time around the case's own settings (the reference point),
// runs every point with several seeds, measures each run on the one measurement path, and fits
// every quantity's dependence on every knob as v = v0 + c x^p (x the knob's discretisation
// variable: Δt, Δx = 1/cells_per_mfp, 1/N, φ, t_c), with p the knob's expected order unless the
// other of 1 and 2 fits better by Δχ² > 4. From the fits: the value extrapolated to x → 0 for all knobs at once, each
// point's bias against it, the noise constant s = σ sqrt(N T_sampled), and the cost per
// particle and unit time with its power in each knob. The trade model written from a study
// (validation/trade_models/<method>.toml) is what the harness plans with.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/cases/vocabulary.hpp"
#include "granval/validation/measure.hpp"

namespace granval::validation {

// One accuracy knob: a case key and the values it takes (the reference value among them).
struct TradeKnob {
  std::string key;             // a case key, e.g. "dsmc.dt_per_tcoll"
  std::vector<double> values;  // ascending
  double ref = 0.0;            // the case's own value (the reference point)
  bool inverse = false;        // x = 1/value (cells_per_mfp → Δx, N → 1/N)
  std::string x_name;          // "dt/t_coll", "dx/lambda", "1/N", "phi", "t_c"
  int order = 1;               // expected power of the bias in x (2: DSMC's Δt and Δx)
  double x(double v) const { return inverse ? 1.0 / v : v; }
};

// The method's knobs (issue 12): DSMC dt_per_tcoll, cells_per_mfp, N; EDMD solid_fraction, N;
// LAMMPS contact_time, N. N_ref is the reference particle number.
std::vector<TradeKnob> default_knobs(cases::Method m, const cases::Case& c, std::int64_t N_ref);
// "key=v1,v2,…" (--vary): a knob of the table above with other values, or any numeric case key
// (x = value). Throws std::invalid_argument.
TradeKnob parse_knob(const std::string& spec, cases::Method m, const cases::Case& c,
                     std::int64_t N_ref);

// The quantities a study reports (issue 12): a, γ, Φ, η*, θ_x, θ_y, λ*, φ*.
const std::vector<cases::Quantity>& trade_quantities();

struct TradePoint {
  int varied = -1;                    // index of the knob off its reference (-1: reference)
  std::vector<double> knob;           // each knob's value at this point
  std::vector<std::string> settings;  // the case settings that make it
  int runs = 0;                       // seeds that gave a measurement
  std::string error;                  // the first failed seed's message
  double cpu_s = 0.0;                 // summed over seeds
  double particle_time = 0.0;         // Σ N (warm-up + sampled time) over seeds
  double sampled_particle_time = 0.0; // Σ N × sampled time
  std::map<cases::Quantity, Value> q; // inverse-variance mean over seeds
};

struct BiasFit {
  int power = 0;          // the kept power p of v = v0 + c x^p
  double c = 0, c_err = 0, v0 = 0, v0_err = 0, chi2_dof = 0;
  double chi2_dof_other = 0;  // χ²/dof with the other power
  int points = 0;
};

struct TradeStudy {
  std::string case_name, method, settings_text;
  double alpha = 1.0;
  std::int64_t N_ref = 0;
  int seeds = 0;
  std::vector<TradeKnob> knobs;
  std::vector<TradePoint> points;
  std::map<cases::Quantity, std::vector<BiasFit>> fits;  // per quantity, one per knob
  std::map<cases::Quantity, Value> extrapolated;         // all knobs → 0 (N → ∞)
  std::map<cases::Quantity, double> noise;               // s = σ sqrt(N T_sampled), median
  double cost_rate = 0.0;                                // CPU-s per particle per unit time (ref)
  double collision_rate = 0.0;  // collision_rate() of the case (trade_model.hpp): other cases scale
  std::vector<double> cost_power;                        // cost ∝ value^β per knob
  // The modelled bias of quantity q at point p against the extrapolated value.
  double bias(cases::Quantity q, const TradePoint& p) const;
};

struct TradeOptions {
  std::string case_path;
  cases::Method method = cases::Method::dsmc;
  std::vector<std::string> settings;  // --set, applied to every point
  std::int64_t N_ref = 0;             // 0: the case's N
  std::vector<TradeKnob> knobs;       // empty: default_knobs
  int seeds = 2;
  int jobs = 1;
  bool progress = true;
};

// Runs the points (jobs at a time) and fits them.
TradeStudy run_tradeoff(const TradeOptions& o);
// The fits, extrapolation, noise and cost of a study whose points are measured.
void analyse(TradeStudy& s);

// Outputs: the Markdown report (points for every quantity, fits, extrapolation, the elastic
// literature at α = 1, the Pareto front of `pareto_q`), the points as TSV, the trade model as
// TOML (with provenance), and an SVG of total error of pareto_q against CPU.
std::string trade_report(const TradeStudy& s, cases::Quantity pareto_q);
std::string trade_points_tsv(const TradeStudy& s);
std::string trade_model_toml(const TradeStudy& s, const std::string& command);
std::string trade_svg(const TradeStudy& s, cases::Quantity q);
// Indices of the points on the Pareto front of q: no cheaper point has a smaller total error
// sqrt(err² + bias²).
std::vector<std::size_t> pareto_front(const TradeStudy& s, cases::Quantity q);

}  // namespace granval::validation
