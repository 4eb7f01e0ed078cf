// Tolerance rules (cases::Rule) applied to a Measured result (DESIGN: validation::judge).
//
// Quantities (rule.quantity): numbers a, gamma, Phi, K, dT, dT_K1, p, eta, lambda, theta_x,
// theta_y, phi, p_uniformity (alias p_uniform), h, T_lo, T_hi, n_lo, n_hi, slip_lo, slip_hi
// (the wall values); discrete: class, gamma_sign, Phi_sign (−1, 0, +1 with the significance rule
// of measure()).
// References (rule.reference):
//   grad      theory::grad(α, a_measured, d) for gamma, eta, lambda, theta_x, theta_y, phi,
//             gamma_sign; skipped (with theory's reason) outside Grad's physical range. The
//             reference error is the propagation of a's error, |∂ref/∂a|·σ_a.
//   ns        Navier–Stokes (SPEC §3) for gamma (γ_NS(α, a)), eta, lambda, theta_x = theta_y = 1,
//             phi = 0, gamma_sign. The measured value is first rescaled from Grad's convention
//             to NS's (SPEC §2: a ∝ c_η, γ ∝ c_η², η* ∝ 1/c_η, λ*, φ* ∝ 1/c_λ) and the message
//             says so.
//   expected  the case's expected class: class, gamma_sign, Phi_sign (signs of that class).
//   baseline  ctx.baseline, any quantity, within the combined error of both.
//   exact     rule.value, any numeric quantity.
//   dsmc, edmd, lammps  the same case measured by that method in the same validation
//             (ctx.peers): any numeric quantity within the combined error of both; class and
//             signs are compared only where both runs' signs are significant (a 0 sign, or for
//             class any 0 sign, in either run skips the rule). Skipped when that run is absent.
// Outcome: pass if |diff| <= allowed = n_sigma·sqrt(σ_m² + σ_ref²) + tol_abs + tol_rel·|ref|
// (discrete quantities: pass if equal); a miss is fail, or known-deviation when
// rule.known_deviation; skipped when the rule does not apply (method not listed, no expected
// class or baseline, Grad unphysical). A measured NaN is a miss. An unknown quantity or
// reference, or a combination with no reference value (e.g. "K" vs "grad", "exact" without a
// value), throws std::invalid_argument naming the rule.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/validation/measure.hpp"

namespace granval::validation {

enum class Outcome { pass, fail, known_deviation, skipped };
std::string_view outcome_name(Outcome o);  // "pass", "fail", "known-deviation", "skipped"

struct Verdict {
  std::string rule_id, quantity, reference, kind, source;
  Outcome outcome = Outcome::skipped;
  double measured = 0, measured_err = 0, expected = 0, expected_err = 0;
  double diff = 0, allowed = 0;
  std::string message;  // one line: quantity, measured ± err, reference, diff, tolerance, source
};

struct JudgeContext {
  std::optional<std::string> expected_class;  // from the case
  std::optional<Measured> baseline;           // committed release result, if any
  std::map<std::string, Measured> peers;      // same case by other methods, by method name
};

std::vector<Verdict> judge(const Measured& m, const std::vector<cases::Rule>& rules,
                           const JudgeContext& ctx);

// The quantity and reference names judge() understands (for loaders and error messages).
const std::vector<std::string>& judge_quantities();
const std::vector<std::string>& judge_references();

}  // namespace granval::validation
