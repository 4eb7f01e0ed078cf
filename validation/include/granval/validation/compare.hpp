// The one comparator (issue 11): every rule of a case, every sweep rule and every theory check
// is decided here, with one message format. What a comparison needs of a rule is a Check (its
// labels and its cases::Tolerance); what it compares is a Comparand (the measured value and
// the reference value, each with a standard error).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "granval/cases/case.hpp"
#include "granval/validation/measure.hpp"

namespace granval::validation {

enum class Outcome { pass, fail, known_deviation, skipped, count_ };
std::string_view outcome_name(Outcome o);  // "pass", "fail", "known-deviation", "skipped"

// What the comparator needs of a rule.
struct Check {
  std::string id;         // the rule id
  std::string quantity;   // name in messages ("eta", "gamma(a_LTu)")
  std::string reference;  // name in messages ("grad", "baseline", …)
  cases::Tolerance tol;
  bool known_deviation = false;
  bool report_only = false;
};
Check check_of(const cases::Rule& r);

// How the measured value is compared with the reference.
enum class Mode {
  band,      // |m − r| <= n_sigma·sqrt(σ_m² + σ_r²) + abs + rel·|r|
  equal,     // discrete (class, signs): m == r
  negative,  // a slope that must be negative: m + n_sigma·σ_m < 0 (reference unused)
};

struct Comparand {
  Value measured;                             // in the reference's convention
  Value reference;                            // for Mode::equal the integer codes of class or sign
  std::string measured_text, reference_text;  // Mode::equal: the names ("CTy", "−")
  std::string note;  // what the reference is, e.g. "Grad at α = 0.9, a = 0.2438, d = 3"
  // What the trade model's extrapolation added to measured − reference (nullopt: none).
  std::optional<double> shift;
};

struct Verdict {
  std::string rule_id, quantity, reference, kind, source;
  Outcome outcome = Outcome::skipped;
  bool report_only = false;
  double measured = 0, measured_err = 0, expected = 0, expected_err = 0;
  double diff = 0, allowed = 0;
  std::optional<Value> recorded;  // the known deviation recorded in the baseline
  std::optional<double> shift;    // Comparand::shift of the difference
  std::string message;  // one line, without the source (the source goes once into a legend)
};

// The comparison. A non-finite measured or reference value, or a missing error where the band
// needs one (n_sigma > 0), is a failure with a message: the result is undetermined, never a
// pass or a known deviation. A miss is a failure, except
//  - report_only: reported as a known deviation, never failed;
//  - known_deviation: a known deviation if no deviation is recorded (untracked, said so) or if
//    the difference matches the recorded one (the baseline's) within
//    track_sigma·sqrt(σ_diff² + σ_recorded²); a changed deviation is a failure.
Verdict compare(const Check& c, Mode mode, const Comparand& x,
                const std::optional<Value>& recorded = std::nullopt);

// A verdict that did not compare: skipped (the rule does not apply) or failed (no value).
Verdict skipped(const Check& c, const std::string& why);
Verdict failed(const Check& c, const std::string& why);

// "0.983 ± 0.0018", "n/a" for a NaN value; the error is omitted when NaN.
std::string format_value(const Value& v);

}  // namespace granval::validation
