// Model only what a check needs (issue 12, item 5): the accuracy a run needs, derived from the
// rules that read it, and the run-to-tolerance check that stops sampling once it is reached.
//
// What a rule needs of a run (validation/README.md, "Accuracy from the rules"):
//  - a band rule with a tolerance τ = abs + rel·|x| needs its statistical part no wider than τ:
//    n_sigma·σ ≤ τ (σ target τ/n_sigma, with x the run's own value standing in for the
//    reference), and a 1/N bias (trade model, bound |c| + err) at most kBiasFraction·τ;
//  - a purely statistical band (τ = 0: known deviations, the exact-law rules without a margin)
//    is valid at any σ: it needs nothing;
//  - class and sign rules need the signs they read to be significant, |x| ≥ n_sigma·σ; N is not
//    reduced for them (a 1/N bias must be small beside |x|, unknown before the run);
//  - a sweep's γ transition (band tol_rel·a_LTu + n_sigma·σ in a) needs each member's
//    σ_γ ≤ tol_rel·a_LTu·|dγ/da| / n_sigma, the slope Grad's at a_LTu; the Φ transition sets no
//    target (no closed-form slope of Φ(a); the γ target fixes the members' sampling).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/cases/library.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/validation/trade_model.hpp"

namespace granval::validation {

inline constexpr double kBiasFraction = 0.25;  // a need's bias bound, as a fraction of τ
// Sampling never goes beyond this many times the particle-time of the preset's own resolution
// (its N and blocks): the most a run to the rules' needs may cost.
inline constexpr double kMaxSamplingFactor = 4.0;

struct Need {
  enum class Kind { error, sign };
  Kind kind = Kind::error;
  cases::Quantity quantity = cases::Quantity::a;
  double n_sigma = 2.0, abs = 0.0, rel = 0.0;  // error: σ ≤ (abs + rel·|x|)/n_sigma
  std::string rule;                             // the rule it comes from
  // sign: |x| ≥ n_sigma·σ + bias, the trade model's 1/N bias bound at the planned N (0: none).
  double bias = 0.0;
};

// What the selected rules reading a run need: the case's own rules judged in `preset` (and
// matching `only`, a glob on rule ids, "" = all) for `method`, and the rules of the sweeps the
// case is a member of. `why` lists the rules that need nothing, with the reason.
std::vector<Need> needs_of(const cases::Case& c, cases::Method method, const std::string& preset,
                           const std::vector<const cases::Sweep*>& sweeps, const std::string& only,
                           std::vector<std::string>* why = nullptr);

// The run-to-tolerance check of sim::RunOptions: enough when every need is met. With
// max_blocks > 0 a need whose projection (σ ∝ B^{−1/2}: B·(σ/σ allowed)²) exceeds max_blocks
// cannot be met within the cap: it no longer holds the run, and the note says so; a run
// stops when the needs that can be met are.
sim::RunOptions::SamplingCheck check_needs(const sim::LayerProfiles& so_far,
                                           const std::vector<Need>& needs, int max_blocks = 0);
// The check runs use (harness, granval run --target): check_needs at block counts growing by
// 10% or more and at max_blocks (the reduction of B blocks costs O(B²)), the last answer in
// between; with `project`, needs beyond max_blocks no longer hold the run (check_needs). With a
// CPU allowance (validate --budget, fit_budget), sampling also ends once the run has spent that
// much CPU (its meta.cost.cpu_s), needs met or not; the note says so and what was reached.
std::function<sim::RunOptions::SamplingCheck(const sim::LayerProfiles&)> needs_check(
    std::vector<Need> needs, int max_blocks, bool project = true, double cpu_allowance_s = 0);

// The accuracy plan of one run of a preset with accuracy = "rules".
struct AccuracyPlan {
  std::int64_t N = 0;   // chosen particle number (<= the preset's)
  int min_blocks = 0;   // sampling.blocks
  int max_blocks = 0;   // at most
  // The blocks the model's noise (σ = noise/sqrt(N·t)) says the error needs take, within
  // [min_blocks, max_blocks]; sign needs count as min_blocks (|x| is unknown before the run).
  int expected_blocks = 0;
  std::string why;    // why this N
  std::string needs;  // the needs, "; "-separated ("" = none)
  // One line: why, the block range, the needs.
  std::string summary() const;
};
// N: the smallest N, two significant digits, not below n_min nor 1/100 of the preset's N and
// accepted by the case's limits (raised by steps of 25% until they do), whose model bias
// (|c| + err)/N is at most kBiasFraction·τ for every error need (τ at the model's
// extrapolated value), the preset's N where that is not below it; the preset's N with a sign need
// (a 1/N bias must be small beside |x|, unknown before the run), without a model, or with a
// need whose quantity has no N term in the model (its bias at a smaller N is unknown: e.g.
// haff_zeta, T_uniform, fitted by no study). Each sign need records the
// bias bound at the chosen N. `c` is the case at the preset's resolution; the result's blocks:
// `c`'s blocks at least, at most kMaxSamplingFactor × its particle-time.
AccuracyPlan plan_accuracy(const cases::Case& c, cases::Method method, std::vector<Need>& needs,
                           const TradeModel* model, std::int64_t n_min);

}  // namespace granval::validation
