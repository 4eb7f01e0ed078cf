// Tolerance rules (cases::Rule) applied to a Measured result (DESIGN: validation::judge).
#pragma once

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
};

std::vector<Verdict> judge(const Measured& m, const std::vector<cases::Rule>& rules,
                           const JudgeContext& ctx);

}  // namespace granval::validation
