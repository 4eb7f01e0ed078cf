// Rules against one run's measurement (DESIGN: validation::judge). Every rule is decided by the
// one comparator (compare.hpp); this file resolves what a rule compares: the measured or
// profile value of its quantity (measurement.hpp) and the value of its reference.
//
// References (cases::Reference; which ones a quantity allows: cases::info):
//   grad      theory::grad(α, a_measured, d); skipped outside Grad's physical range. The
//             reference error propagates a's error, |∂ref/∂a|·σ_a. With JudgeContext::bias,
//             measured value and a are the extrapolated ones.
//   ns        Navier–Stokes (SPEC §3) at a_NS = c_η a; the measured value is first rescaled from
//             Grad's convention to NS's by c_η^eta_power c_λ^lambda_power (SPEC §2, the table).
//             haff_zeta: ζ*(α) of SPEC §3.
//   expected  the case's expected class (class, signs).
//   baseline  the run's baseline (same case, method, preset); skipped when there is none.
//   exact     rule.value, else the quantity's own exact value (profile quantities).
//   dsmc, edmd, lammps  the same case measured by that method in the same validation; class and
//             signs only where both runs' signs are significant (else skipped).
// Class and sign rules classify at the rule's n_sigma (a sign counts where |x| > n_sigma·σ).
// A known-deviation rule is tracked against the deviation its baseline recorded (compare.hpp).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/validation/baselines.hpp"
#include "granval/validation/compare.hpp"
#include "granval/validation/measurement.hpp"

namespace granval::validation {

struct JudgeContext {
  std::string preset;                                 // rules scoped to other presets are skipped
  std::optional<std::string> expected_class;          // from the case
  const Baseline* baseline = nullptr;                 // this run's baseline, if any
  std::map<cases::Method, const Measurement*> peers;  // the same case by other methods
  // Extrapolated values (issue 12, item 4): the trade model's bias at the run's settings
  // (trade_model.hpp: model_bias). Where given, grad and ns rules compare theory with the
  // measured value less its bias, the bias's error added in quadrature to the measured one,
  // and evaluate theory at the extrapolated a. Empty: the measured values.
  std::map<cases::Quantity, Value> bias;
};

// The verdicts of the rules of `rules` that apply to `method` and whose id matches `only`
// (a glob; "" = all), in order.
std::vector<Verdict> judge(const Measurement& m, cases::Method method,
                           const std::vector<cases::Rule>& rules, const JudgeContext& ctx,
                           const std::string& only = "");

}  // namespace granval::validation
