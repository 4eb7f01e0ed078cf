// validation::judge: rules against theory, the case's expectation, a baseline or a value
// (semantics in judge.hpp).
#include "granval/validation/judge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "granval/cases/library.hpp"
#include "granval/theory/coefficients.hpp"

namespace granval::validation {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string> kNumeric = {
    "a",   "gamma",  "Phi",     "K",       "dT",   "dT_K1",        "p",
    "eta", "lambda", "theta_x", "theta_y", "phi",  "p_uniformity", "p_uniform",
    "h",   "T_lo",   "T_hi",    "n_lo",    "n_hi", "slip_lo",      "slip_hi"};
const std::vector<std::string> kDiscrete = {"class", "gamma_sign", "Phi_sign"};

bool is_in(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

Value numeric(const Measured& m, const std::string& q) {
  if (q == "a") return m.a;
  if (q == "gamma") return m.gamma;
  if (q == "Phi") return m.Phi;
  if (q == "K") return m.K;
  if (q == "dT") return m.dT;
  if (q == "dT_K1") return m.dT_K1;
  if (q == "p") return m.p;
  if (q == "eta") return m.eta;
  if (q == "lambda") return m.lambda;
  if (q == "theta_x") return m.theta_x;
  if (q == "theta_y") return m.theta_y;
  if (q == "phi") return m.phi;
  if (q == "p_uniformity" || q == "p_uniform") return m.p_uniformity;
  if (q == "h") return m.h;
  if (q == "T_lo") return m.walls.T_lo;
  if (q == "T_hi") return m.walls.T_hi;
  if (q == "n_lo") return m.walls.n_lo;
  if (q == "n_hi") return m.walls.n_hi;
  if (q == "slip_lo") return m.walls.slip_lo;
  if (q == "slip_hi") return m.walls.slip_hi;
  throw std::invalid_argument("judge: unknown quantity " + q);
}

// Discrete quantity as an integer: the class enumerator or a sign.
int discrete(const Measured& m, const std::string& q) {
  if (q == "class") return static_cast<int>(m.classification.cls);
  if (q == "gamma_sign") return m.classification.gamma_sign;
  return m.classification.Phi_sign;
}
std::string discrete_text(const std::string& q, int v) {
  if (q == "class") return std::string(theory::class_name(static_cast<theory::FlowClass>(v)));
  return v > 0 ? "+" : (v < 0 ? "−" : "0");
}

// Signs of γ and Φ of a class (SPEC §5 table).
std::pair<int, int> class_signs(theory::FlowClass c) {
  using theory::FlowClass;
  switch (c) {
    case FlowClass::XTu:
      return {1, -1};
    case FlowClass::LTu:
      return {0, -1};
    case FlowClass::USF:
      return {0, 0};
    case FlowClass::CTu_XTy:
      return {-1, -1};
    case FlowClass::LTy:
      return {-1, 0};
    case FlowClass::CTy:
      return {-1, 1};
    default:
      return {2, 2};  // never equal to a sign
  }
}

int sign_of(double x) {
  return x > 0 ? 1 : (x < 0 ? -1 : 0);
}

// A reference value and its error, or why there is none (skip).
struct Ref {
  double value = kNaN, err = 0.0;
  std::string skip;    // non-empty: the rule does not apply
  std::string note;    // e.g. the convention rescaling applied to the measured value
  double scale = 1.0;  // factor applied to the measured value (NS convention)
};

// Grad's prediction of quantity q at (α, a, d); nullopt outside its physical range.
std::optional<double> grad_value(const std::string& q, double alpha, double a, int d,
                                 std::string* why = nullptr) {
  const theory::GradResult g = theory::grad(alpha, a, d);
  if (!g.physical) {
    if (why) *why = g.why;
    return std::nullopt;
  }
  const auto& s = g.sol;
  if (q == "gamma" || q == "gamma_sign") return s.gamma;
  if (q == "eta") return s.eta;
  if (q == "lambda") return s.lambda;
  if (q == "theta_x") return s.theta_x;
  if (q == "theta_y") return s.theta_y;
  return s.phi;  // "phi"
}

// NS prediction (SPEC §3) in NS's convention at a_NS.
double ns_value(const std::string& q, double alpha, double a_ns, int d) {
  if (q == "gamma" || q == "gamma_sign") return theory::gamma_ns(alpha, a_ns, d);
  const theory::NSCoefficients c = theory::ns_coefficients(alpha, d);
  if (q == "eta") return c.eta;
  if (q == "lambda") return c.lambda;
  if (q == "theta_x" || q == "theta_y") return 1.0;  // NS: isotropic normal stresses
  return 0.0;                                        // "phi": Fourier's law has no q_x
}

// Factor taking a measured quantity from Grad's convention to NS's (SPEC §2).
double ns_scale(const std::string& q, int d) {
  const double ce = c_eta(d), cl = c_lambda(d);
  if (q == "gamma" || q == "Phi") return ce * ce;
  if (q == "a" || q == "dT") return ce;
  if (q == "eta" || q == "K") return 1.0 / ce;
  if (q == "lambda" || q == "phi") return 1.0 / cl;
  return 1.0;  // θ's, signs: convention-free
}

// Propagate σ_a into a reference f(a): |f(a+δ) − f(a−δ)|/(2δ) · σ_a (0 if not computable).
double propagate(const std::function<std::optional<double>(double)>& f, double a, double a_err) {
  if (!(a_err > 0)) return 0.0;
  const double h = 1e-5 * std::max(1.0, std::abs(a));
  const auto p = f(a + h), q = f(a - h);
  if (!p || !q) return 0.0;
  return std::abs(*p - *q) / (2 * h) * a_err;
}

[[noreturn]] void bad_rule(const cases::Rule& r, const std::string& what) {
  throw std::invalid_argument("judge: rule \"" + r.id + "\": " + what);
}

Ref reference_for(const Measured& m, const cases::Rule& r, const JudgeContext& ctx) {
  Ref ref;
  const std::string& q = r.quantity;
  if (r.reference == "grad") {
    static const std::vector<std::string> ok = {"gamma",   "eta", "lambda",    "theta_x",
                                                "theta_y", "phi", "gamma_sign"};
    if (!is_in(ok, q)) bad_rule(r, "no Grad prediction for quantity \"" + q + "\"");
    std::string why;
    const auto v = grad_value(q, m.alpha, m.a.value, m.d, &why);
    if (!v) {
      ref.skip = fmt::format("Grad outside its physical range at a = {:.4g}: {}", m.a.value, why);
      return ref;
    }
    ref.value = *v;
    ref.err =
        propagate([&](double a) { return grad_value(q, m.alpha, a, m.d); }, m.a.value, m.a.err);
    ref.note = fmt::format("Grad at α = {}, a = {:.4g}, d = {}", m.alpha, m.a.value, m.d);
  } else if (r.reference == "ns") {
    static const std::vector<std::string> ok = {"gamma",   "eta", "lambda",    "theta_x",
                                                "theta_y", "phi", "gamma_sign"};
    if (!is_in(ok, q)) bad_rule(r, "no NS prediction for quantity \"" + q + "\"");
    const double ce = c_eta(m.d);
    const double a_ns = ce * m.a.value;  // a ∝ c_η (SPEC §2)
    ref.value = ns_value(q, m.alpha, a_ns, m.d);
    ref.err = propagate([&](double a) { return std::optional(ns_value(q, m.alpha, ce * a, m.d)); },
                        m.a.value, m.a.err);
    ref.scale = ns_scale(q, m.d);
    ref.note = fmt::format(
        "NS at α = {}, a_NS = c_η·a = {:.4g}, d = {}; measured rescaled to the "
        "NS convention (×{:.5g}, SPEC §2)",
        m.alpha, a_ns, m.d, ref.scale);
  } else if (r.reference == "expected") {
    if (!is_in(kDiscrete, q))
      bad_rule(r, "reference \"expected\" needs quantity class, gamma_sign or Phi_sign, not \"" +
                      q + "\"");
    if (!ctx.expected_class) {
      ref.skip = "no expected class in the case";
      return ref;
    }
    const theory::FlowClass c = theory::class_from_name(*ctx.expected_class);
    if (c == theory::FlowClass::Undefined)
      bad_rule(r, "expected class \"" + *ctx.expected_class + "\" is not a class name");
    const auto [sg, sp] = class_signs(c);
    ref.value = q == "class" ? static_cast<int>(c) : (q == "gamma_sign" ? sg : sp);
    ref.note = "expected class " + *ctx.expected_class;
  } else if (r.reference == "baseline") {
    if (!ctx.baseline) {
      ref.skip = "no baseline";
      return ref;
    }
    if (is_in(kDiscrete, q)) {
      ref.value = discrete(*ctx.baseline, q);
    } else {
      const Value b = numeric(*ctx.baseline, q);
      ref.value = b.value;
      ref.err = std::isfinite(b.err) ? b.err : 0.0;
    }
    ref.note = "baseline" +
               (ctx.baseline->seed ? fmt::format(" (seed {})", ctx.baseline->seed) : std::string());
  } else if (is_in(cases::method_names(), r.reference)) {
    const auto it = ctx.peers.find(r.reference);
    if (it == ctx.peers.end()) {
      ref.skip = "no measured " + r.reference + " run of this case in this validation";
      return ref;
    }
    const Measured& p = it->second;
    if (is_in(kDiscrete, q)) {
      const bool own = q == "class"
                           ? m.classification.gamma_sign != 0 && m.classification.Phi_sign != 0
                           : discrete(m, q) != 0;
      const bool peer = q == "class"
                            ? p.classification.gamma_sign != 0 && p.classification.Phi_sign != 0
                            : discrete(p, q) != 0;
      if (!own || !peer) {
        ref.skip =
            fmt::format("sign not significant in {} ({} | {}: {})", !own ? m.method : r.reference,
                        m.classification.reason, r.reference, p.classification.reason);
        return ref;
      }
      ref.value = discrete(p, q);
    } else {
      const Value b = numeric(p, q);
      ref.value = b.value;
      ref.err = std::isfinite(b.err) ? b.err : 0.0;
    }
    ref.note = r.reference + " run" + (p.seed ? fmt::format(" (seed {})", p.seed) : std::string());
  } else if (r.reference == "exact") {
    if (!r.value) bad_rule(r, "reference \"exact\" needs a value");
    ref.value = *r.value;
    ref.note = "exact value";
  } else {
    bad_rule(r, "unknown reference \"" + r.reference +
                    "\" (valid: grad, ns, expected, baseline, exact, dsmc, edmd, lammps)");
  }
  return ref;
}

}  // namespace

std::string_view outcome_name(Outcome o) {
  switch (o) {
    case Outcome::pass:
      return "pass";
    case Outcome::fail:
      return "fail";
    case Outcome::known_deviation:
      return "known-deviation";
    case Outcome::skipped:
      return "skipped";
  }
  return "skipped";
}

const std::vector<std::string>& judge_quantities() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> v = kNumeric;
    v.insert(v.end(), kDiscrete.begin(), kDiscrete.end());
    return v;
  }();
  return all;
}

const std::vector<std::string>& judge_references() {
  static const std::vector<std::string> r = {"grad",  "ns",   "expected", "baseline",
                                             "exact", "dsmc", "edmd",     "lammps"};
  return r;
}

std::vector<Verdict> judge(const Measured& m, const std::vector<cases::Rule>& rules,
                           const JudgeContext& ctx) {
  std::vector<Verdict> out;
  for (const cases::Rule& r : rules) {
    if (!is_in(kNumeric, r.quantity) && !is_in(kDiscrete, r.quantity)) {
      std::string valid;
      for (const auto& q : judge_quantities()) valid += (valid.empty() ? "" : ", ") + q;
      bad_rule(r, "unknown quantity \"" + r.quantity + "\" (valid: " + valid + ")");
    }
    Verdict v;
    v.rule_id = r.id;
    v.quantity = r.quantity;
    v.reference = r.reference;
    v.kind = r.kind;
    v.source = r.source;
    const std::string head = fmt::format("{}: {}", r.id, r.quantity);
    if (!r.methods.empty() && !is_in(r.methods, m.method)) {
      v.outcome = Outcome::skipped;
      v.message =
          fmt::format("{} vs {}: skipped (rule not for method {})", head, r.reference, m.method);
      out.push_back(std::move(v));
      continue;
    }
    const Ref ref = reference_for(m, r, ctx);
    if (!ref.skip.empty()) {
      v.outcome = Outcome::skipped;
      v.message = fmt::format("{} vs {}: skipped ({})", head, r.reference, ref.skip);
      out.push_back(std::move(v));
      continue;
    }
    const Outcome miss = r.known_deviation ? Outcome::known_deviation : Outcome::fail;
    v.expected = ref.value;
    v.expected_err = ref.err;
    if (is_in(kDiscrete, r.quantity)) {
      // Signs against theory are taken from its value; everything else compares integers.
      int meas = discrete(m, r.quantity);
      const int want = (r.reference == "grad" || r.reference == "ns") ? sign_of(ref.value)
                                                                      : static_cast<int>(ref.value);
      v.measured = meas;
      v.expected = want;
      v.diff = meas == want ? 0 : 1;
      v.outcome = meas == want ? Outcome::pass : miss;
      v.message =
          fmt::format("{} = {} vs {} {} ({}): {} [{}: {}]", head, discrete_text(r.quantity, meas),
                      r.reference, discrete_text(r.quantity, want), ref.note,
                      v.outcome == Outcome::pass ? "pass" : std::string(outcome_name(v.outcome)),
                      r.kind, r.source);
      if (r.quantity != "class") v.message += " — " + m.classification.reason;
      out.push_back(std::move(v));
      continue;
    }
    const Value mv = numeric(m, r.quantity);
    const double meas = mv.value * ref.scale;
    const double merr = std::isfinite(mv.err) ? std::abs(mv.err * ref.scale) : 0.0;
    v.measured = meas;
    v.measured_err = merr;
    const double comb = std::hypot(merr, ref.err);
    v.allowed = r.n_sigma * comb + r.tol_abs + r.tol_rel * std::abs(ref.value);
    v.diff = meas - ref.value;
    const bool ok = std::isfinite(v.diff) && std::abs(v.diff) <= v.allowed;
    v.outcome = ok ? Outcome::pass : miss;
    v.message = fmt::format(
        "{} = {:.5g} ± {:.2g}{} vs {} {:.5g} ± {:.2g} ({}): diff {:+.3g}, allowed {:.3g} "
        "({}σ·{:.2g} + {} + {}·|ref|) → {} [{}: {}]",
        head, meas, merr, std::isfinite(mv.err) ? "" : " (no error estimate)", r.reference,
        ref.value, ref.err, ref.note, v.diff, v.allowed, r.n_sigma, comb, r.tol_abs, r.tol_rel,
        outcome_name(v.outcome), r.kind, r.source);
    if (!std::isfinite(meas)) v.message += " (measured value is not finite)";
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace granval::validation
