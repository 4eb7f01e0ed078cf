// Run to a tolerance (issue 12): error targets on measured quantities ("gamma=5e-4,eta=0.005")
// and the check the run driver calls after each sampling block (sim::RunOptions::check): the
// blocks so far are reduced by validation::measure — the same autocorrelation-aware jackknife
// as every measurement — and are enough when every named standard error is at or below its
// target. Its progress estimate uses σ ∝ B^{−1/2}: the blocks needed are B·max_q (σ_q/t_q)².
#pragma once

#include <string>
#include <vector>

#include "granval/cases/vocabulary.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/validation/measure.hpp"
#include "granval/validation/needs.hpp"

namespace granval::validation {

struct Target {
  cases::Quantity quantity;
  double err = 0;  // the standard error to reach
};

// "gamma=5e-4,eta=0.005": measured quantities of the vocabulary with positive finite errors;
// throws std::invalid_argument naming the part that is wrong.
std::vector<Target> parse_targets(const std::string& spec);

struct TargetResult {
  Target target;
  double reached = 0;  // the standard error reached (NaN: not available)
  bool met = false;
};
std::vector<TargetResult> target_results(const Measured& m, const std::vector<Target>& targets);

// The targets as needs (needs.hpp: σ ≤ target), for check_needs and needs_check
// ("σ_gamma 7.1e-4 > 5e-4" in the check's note).
std::vector<Need> target_needs(const std::vector<Target>& targets);

}  // namespace granval::validation
