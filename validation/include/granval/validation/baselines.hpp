// Regression baselines (STYLE §5): validation/baselines/<preset>/<case>.<method>.json (and
// <sweep>.<method>.json for a sweep's known deviations), written
// only by `granval baseline update`, reviewed as a diff. A baseline records what one run
// measured (every quantity with its error, rounded to the digits the error supports), the
// deviations of its known-deviation rules (what "tracked known deviation" compares with), and
// its provenance: preset, command, commit, date, seed and settings.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/cases/library.hpp"
#include "granval/validation/compare.hpp"
#include "granval/validation/measurement.hpp"

namespace granval::validation {

struct Baseline {
  std::string path, case_name, method, preset, commit, date, command;
  std::uint64_t seed = 0;
  std::map<cases::Quantity, Value> values;
  std::string flow_class;                   // "" if the run had none
  std::map<std::string, Value> deviations;  // rule id → measured − reference, combined error
  // rule id → what the trade model's extrapolation added to that deviation (Comparand::shift),
  // for the deviations of extrapolated runs (absent in baselines before 2026-12-22)
  std::map<std::string, double> shifts;
};

std::string baseline_path(const std::string& dir, const std::string& preset,
                          const std::string& case_name, cases::Method method);
// nullopt if there is no file; throws std::runtime_error if it is unreadable.
std::optional<Baseline> read_baseline(const std::string& dir, const std::string& preset,
                                      const std::string& case_name, cases::Method method);

// Provenance of a baseline update.
struct Provenance {
  std::string preset, command, commit, date;
};
// The baseline record of a measured run; `verdicts`: its judged rules (the deviations of its
// known-deviation rules are recorded).
nlohmann::json make_baseline(const Measurement& m, const cases::Case& c, cases::Method method,
                             std::uint64_t seed, const std::vector<Verdict>& verdicts,
                             const Provenance& p);
// The baseline of a sweep (<preset>/<sweep>.<method>.json, the same schema: "case" is the
// sweep's name, no result, seed 0): the deviations of its known-deviation rules, per series.
nlohmann::json make_sweep_baseline(const cases::Sweep& s, cases::Method method,
                                   const std::vector<Verdict>& verdicts, const Provenance& p);
void write_baseline(const std::string& dir, const nlohmann::json& b);

// x rounded to the decimal place of the second significant digit of err (to four significant
// digits if err is not a positive finite number); err to two significant digits.
double round_to_error(double x, double err);
double round_error(double err);

}  // namespace granval::validation
