// The one comparator (compare.hpp).
#include "granval/validation/compare.hpp"

#include <fmt/format.h>

#include <cmath>

namespace granval::validation {

std::string_view outcome_name(Outcome o) {
  static constexpr std::string_view kNames[] = {"pass", "fail", "known-deviation", "skipped"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(Outcome::count_));
  return kNames[static_cast<int>(o)];
}

Check check_of(const cases::Rule& r) {
  return {r.id,
          std::string(cases::name(r.quantity)),
          std::string(cases::name(r.reference)),
          r.tol,
          r.known_deviation,
          r.report_only};
}

std::string format_value(const Value& v) {
  if (!std::isfinite(v.value)) return "n/a";
  if (!std::isfinite(v.err)) return fmt::format("{:.5g}", v.value);
  return fmt::format("{:.5g} ± {:.2g}", v.value, v.err);
}

namespace {

Verdict base(const Check& c) {
  Verdict v;
  v.rule_id = c.id;
  v.quantity = c.quantity;
  v.reference = c.reference;
  v.kind = std::string(cases::name(c.tol.kind));
  v.source = c.tol.source;
  v.report_only = c.report_only;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  v.measured = v.measured_err = v.expected = v.expected_err = v.diff = v.allowed = nan;
  return v;
}

std::string tolerance_text(const cases::Tolerance& t, double combined) {
  std::string s = fmt::format("{}σ·{:.2g}", t.n_sigma, combined);
  if (t.abs > 0) s += fmt::format(" + {:.3g}", t.abs);
  if (t.rel > 0) s += fmt::format(" + {:.3g}%", 100 * t.rel);
  return s;
}

}  // namespace

Verdict skipped(const Check& c, const std::string& why) {
  Verdict v = base(c);
  v.outcome = Outcome::skipped;
  v.message = fmt::format("{}: {} vs {}: skipped ({})", c.id, c.quantity, c.reference, why);
  return v;
}

Verdict failed(const Check& c, const std::string& why) {
  Verdict v = base(c);
  v.outcome = Outcome::fail;
  v.message = fmt::format("{}: {} vs {}: {}", c.id, c.quantity, c.reference, why);
  return v;
}

Verdict compare(const Check& c, Mode mode, const Comparand& x,
                const std::optional<Value>& recorded) {
  Verdict v = base(c);
  v.measured = x.measured.value;
  v.measured_err = x.measured.err;
  v.expected = x.reference.value;
  v.expected_err = x.reference.err;
  v.shift = x.shift;
  const std::string note = x.note.empty() ? "" : " (" + x.note + ")";
  const std::string head = fmt::format("{}: {}", c.id, c.quantity);
  bool ok = false;
  std::string body;
  if (mode == Mode::equal) {
    ok = x.measured.value == x.reference.value;
    v.diff = ok ? 0 : 1;
    body = fmt::format("{} = {} vs {} {}{}", head, x.measured_text, c.reference, x.reference_text,
                       note);
  } else {
    // Errors: NaN in a band that needs them leaves the verdict undetermined (issue 13).
    const bool needs_err = c.tol.n_sigma > 0;
    const double em = x.measured.err, er = mode == Mode::band ? x.reference.err : 0.0;
    const bool finite = std::isfinite(x.measured.value) &&
                        (mode == Mode::negative || std::isfinite(x.reference.value));
    const bool have_err = !needs_err || (std::isfinite(em) && std::isfinite(er));
    if (!finite || !have_err) {
      v.outcome = Outcome::fail;
      v.message = fmt::format(
          "{} = {} vs {} {}{}: undetermined ({}) → fail", head, format_value(x.measured),
          c.reference, format_value(x.reference), note,
          !finite ? "a value is not finite" : "no finite error estimate for the n_sigma band");
      return v;
    }
    if (mode == Mode::negative) {
      v.diff = x.measured.value;
      v.allowed = -c.tol.n_sigma * (needs_err ? em : 0.0);
      ok = v.diff < v.allowed;
      body = fmt::format("{} = {}; expected < 0 at {}σ{}", head, format_value(x.measured),
                         c.tol.n_sigma, note);
    } else {
      const double comb = needs_err ? std::hypot(em, er) : 0.0;
      v.diff = x.measured.value - x.reference.value;
      v.allowed = c.tol.n_sigma * comb + c.tol.abs + c.tol.rel * std::fabs(x.reference.value);
      ok = std::fabs(v.diff) <= v.allowed;
      body = fmt::format("{} = {} vs {} {}{}: diff {:+.3g}, allowed {:.3g} ({})", head,
                         format_value(x.measured), c.reference, format_value(x.reference), note,
                         v.diff, v.allowed, tolerance_text(c.tol, comb));
      if (!ok && c.known_deviation && recorded && mode == Mode::band) {
        // A tracked known deviation: the difference must stay what the baseline recorded.
        v.recorded = recorded;
        const bool rec_finite = std::isfinite(recorded->value) && std::isfinite(recorded->err);
        const double band = c.tol.track_sigma * std::hypot(comb, rec_finite ? recorded->err : 0.0);
        const bool same = rec_finite && std::fabs(v.diff - recorded->value) <= band;
        v.outcome = same ? Outcome::known_deviation : Outcome::fail;
        v.message = fmt::format("{} → {}: the deviation {:+.3g} {} the recorded {} (within {:.2g})",
                                body, same ? "known-deviation" : "fail", v.diff,
                                same ? "matches" : "differs from", format_value(*recorded), band);
        return v;
      }
    }
  }
  if (ok) {
    v.outcome = Outcome::pass;
  } else if (c.report_only) {
    v.outcome = Outcome::known_deviation;
  } else {
    v.outcome = c.known_deviation ? Outcome::known_deviation : Outcome::fail;
  }
  std::string tail;
  if (!ok && c.report_only)
    tail = " (report-only rule: reported, never failed)";
  else if (!ok && c.known_deviation)
    tail = " (known deviation, not tracked: no recorded deviation)";
  v.message = fmt::format("{} → {}{}", body, outcome_name(v.outcome), tail);
  return v;
}

}  // namespace granval::validation
