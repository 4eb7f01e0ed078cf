// Sweep rules (cases::Scope::sweep) over the runs of a sweep's members, per series of equal α
// and T+/T−, ordered by the measured a, or by ΔU for the crossings in ΔU (cases/README.md).
// Decided by the one comparator.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/validation/compare.hpp"
#include "granval/validation/measurement.hpp"

namespace granval::validation {

struct SweepMember {
  std::string case_name;
  double alpha = 0, T_ratio = 0;  // the series it belongs to
  double dU = 0;                  // its input ΔU = (U+ − U−)/sqrt(2T−/m)
  std::optional<std::string> expected_class;  // the seed's class, if the case has one
  const Measurement* m = nullptr;
};

// One verdict per rule and series (a series tag in the message when there are several).
// `recorded`: the deviations of the sweep's baseline (verdict id → deviation), which its
// known-deviation rules are tracked against.
std::vector<Verdict> judge_sweep(const std::vector<cases::Rule>& rules,
                                 const std::vector<SweepMember>& members,
                                 const std::string& only = "",
                                 const std::map<std::string, Value>* recorded = nullptr);

}  // namespace granval::validation
