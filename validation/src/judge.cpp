// validation::judge: the reference of each rule, then the one comparator (judge.hpp).
#include "granval/validation/judge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "granval/cases/library.hpp"
#include "granval/theory/classify.hpp"
#include "granval/theory/coefficients.hpp"

namespace granval::validation {

namespace {

using cases::Quantity;
using cases::Reference;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string discrete_text(Quantity q, int v) {
  if (q == Quantity::flow_class)
    return std::string(theory::class_name(static_cast<theory::FlowClass>(v)));
  return v > 0 ? "+" : (v < 0 ? "−" : "0");
}

int sign_of(double x) {
  return x > 0 ? 1 : (x < 0 ? -1 : 0);
}

// Where Grad's solution holds q.
double theory::GradSolution::*grad_member(Quantity q) {
  using G = theory::GradSolution;
  using Q = Quantity;
  static constexpr std::pair<Q, double G::*> kAt[] = {
      {Q::gamma, &G::gamma},   {Q::gamma_sign, &G::gamma}, {Q::eta, &G::eta},
      {Q::lambda, &G::lambda}, {Q::theta_x, &G::theta_x},  {Q::theta_y, &G::theta_y},
      {Q::phi, &G::phi}};
  for (const auto& [k, m] : kAt)
    if (k == q) return m;
  throw std::logic_error("no Grad value of " + std::string(cases::name(q)));
}

// Grad's prediction of q at (α, a, d); nullopt (with why) outside its physical range.
std::optional<double> grad_value(Quantity q, double alpha, double a, int d,
                                 std::string* why = nullptr) {
  const theory::GradResult g = theory::grad(alpha, a, d);
  if (!g.physical) {
    if (why) *why = g.why;
    return std::nullopt;
  }
  return g.sol.*grad_member(q);
}

// NS (SPEC §3) in NS's convention at a_NS.
double ns_value(Quantity q, double alpha, double a_ns, int d) {
  const theory::NSCoefficients c = theory::ns_coefficients(alpha, d);
  switch (q) {
    case Quantity::gamma:
    case Quantity::gamma_sign:
      return theory::gamma_ns(alpha, a_ns, d);
    case Quantity::eta:
      return c.eta;
    case Quantity::lambda:
      return c.lambda;
    case Quantity::theta_x:
    case Quantity::theta_y:
      return 1.0;  // NS: isotropic normal stresses
    case Quantity::phi:
      return 0.0;  // Fourier's law has no q_x
    case Quantity::haff_zeta:
      return theory::zeta_star(alpha, d);
    default:
      throw std::logic_error("no NS value of " + std::string(cases::name(q)));
  }
}

// The factor taking q from Grad's convention to NS's (SPEC §2; the vocabulary's powers).
double ns_scale(Quantity q, int d) {
  const theory::Convention c = theory::ns_convention(d);
  const cases::QuantityInfo i = cases::info(q);
  return std::pow(c.c_eta, i.eta_power) * std::pow(c.c_lambda, i.lambda_power);
}

// σ_a propagated into f(a): |f(a+δ) − f(a−δ)|/(2δ)·σ_a (0 where f is not defined).
double propagate(const std::function<std::optional<double>(double)>& f, double a, double a_err) {
  if (!(a_err > 0)) return 0.0;
  const double h = 1e-5 * std::max(1.0, std::abs(a));
  const auto p = f(a + h), q = f(a - h);
  if (!p || !q) return 0.0;
  return std::abs(*p - *q) / (2 * h) * a_err;
}

// A comparison ready for the comparator, or why there is none.
struct Resolved {
  Mode mode = Mode::band;
  Comparand x;
  std::string skip, fail;
};

Resolved discrete(const Measurement& m, const cases::Rule& r, const JudgeContext& ctx) {
  Resolved out;
  out.mode = Mode::equal;
  const Quantity q = r.quantity;
  if (!m.measured) {
    out.fail = "no measurement (measure failed: " + m.measure_error + ")";
    return out;
  }
  const Measured& me = *m.measured;
  const auto classify = [&](const Measured& x) { return classify_measured(x, r.tol.n_sigma); };
  const Classification own = classify(me);
  const int meas = discrete_of(own, q);
  int want = 0;
  switch (r.reference) {
    case Reference::expected: {
      if (!ctx.expected_class) {
        out.skip = "no expected class in the case";
        return out;
      }
      const theory::FlowClass c = theory::class_from_name(*ctx.expected_class);
      const auto [sg, sp] = theory::class_signs(c).value_or(std::pair{2, 2});  // 2: no sign
      want =
          q == Quantity::flow_class ? static_cast<int>(c) : (q == Quantity::gamma_sign ? sg : sp);
      out.x.note = "expected class " + *ctx.expected_class;
      if (sg == 0 || sp == 0) {
        // A sign at 0, which a run does not resolve: a nominal transition state (one sign), or
        // uniform shear flow (both); the measured signs with their significance say where the
        // run lies.
        out.x.note += sg == 0 && sp == 0
                          ? ", both signs at 0 (uniform T); measured " + own.reason
                          : fmt::format(", a nominal transition state ({} = 0); measured {}",
                                        sg == 0 ? "γ" : "Φ", own.reason);
      }
      break;
    }
    case Reference::grad: {
      std::string why;
      const auto g = grad_value(q, me.alpha, me.a.value, me.d, &why);
      if (!g) {
        out.skip =
            fmt::format("Grad outside its physical range at a = {:.4g}: {}", me.a.value, why);
        return out;
      }
      want = sign_of(*g);
      out.x.note = fmt::format("Grad γ = {:.3g} at α = {}, a = {:.4g}", *g, me.alpha, me.a.value);
      break;
    }
    case Reference::ns: {
      if (const auto ns = theory::ns_coefficients(me.alpha, me.d); !ns.physical) {
        out.skip = "Navier–Stokes unphysical here: " + ns.why;
        return out;
      }
      const double g = ns_value(q, me.alpha, theory::ns_convention(me.d).c_eta * me.a.value, me.d);
      want = sign_of(g);
      out.x.note = fmt::format("NS γ = {:.3g}", g);
      break;
    }
    case Reference::baseline: {
      if (!ctx.baseline) {
        out.skip = "no baseline (granval baseline update writes one)";
        return out;
      }
      const Baseline& b = *ctx.baseline;
      if (q == Quantity::flow_class) {
        want = static_cast<int>(theory::class_from_name(b.flow_class));
      } else {
        // The signs of the recorded class (its γ and Φ signs, estimators included).
        const auto signs = theory::class_signs(theory::class_from_name(b.flow_class));
        if (!signs) {
          out.skip = "the baseline records no class (" + b.flow_class + ")";
          return out;
        }
        want = q == Quantity::gamma_sign ? signs->first : signs->second;
      }
      out.x.note = "baseline " + b.commit;
      break;
    }
    case Reference::dsmc:
    case Reference::edmd:
    case Reference::lammps: {
      const auto it = ctx.peers.find(*cases::as_method(r.reference));
      if (it == ctx.peers.end() || !it->second->measured) {
        out.skip = "no measured " + std::string(cases::name(r.reference)) +
                   " run of this case in this validation";
        return out;
      }
      const Classification peer = classify(*it->second->measured);
      const auto significant = [&](const Classification& c) {
        return q == Quantity::flow_class ? c.gamma_sign != 0 && c.Phi_sign != 0
                                         : discrete_of(c, q) != 0;
      };
      if (!significant(own) || !significant(peer)) {
        out.skip = fmt::format("sign not significant in {} ({} | {}: {})",
                               !significant(own) ? m.method : std::string(cases::name(r.reference)),
                               own.reason, cases::name(r.reference), peer.reason);
        return out;
      }
      want = discrete_of(peer, q);
      out.x.note = std::string(cases::name(r.reference)) + " run";
      break;
    }
    case Reference::exact:
    case Reference::sign:
    case Reference::nominal:
    case Reference::count_:
      throw std::logic_error("reference not allowed for a discrete quantity (loader bug)");
  }
  out.x.measured = {static_cast<double>(meas), 0.0};
  out.x.reference = {static_cast<double>(want), 0.0};
  out.x.measured_text = discrete_text(q, meas);
  out.x.reference_text = discrete_text(q, want);
  if (q != Quantity::flow_class) out.x.note += "; " + own.reason;
  return out;
}

Resolved numeric(const Measurement& m, const cases::Rule& r, const JudgeContext& ctx) {
  Resolved out;
  const Quantity q = r.quantity;
  std::string why;
  const auto v = value_of(m, q, &why);
  if (!v) {
    out.fail = "no value: " + why;
    return out;
  }
  out.x.measured = *v;
  const Measured* me0 = m.measured ? &*m.measured : nullptr;
  const auto need_a = [&]() -> bool {
    if (me0) return true;
    out.fail = "no measured a (measure failed: " + m.measure_error + ")";
    return false;
  };
  // Against theory, with JudgeContext::bias: the values extrapolated by the trade model.
  Measured ex;
  const Measured* me = me0;
  std::string extrapolated;
  const auto unbias = [&](Quantity k, Value x) {
    const auto it = ctx.bias.find(k);
    if (it == ctx.bias.end()) return x;
    return Value{x.value - it->second.value, std::hypot(x.err, it->second.err)};
  };
  if (me0 && !ctx.bias.empty() &&
      (r.reference == Reference::grad || r.reference == Reference::ns)) {
    ex = *me0;
    ex.a = unbias(Quantity::a, me0->a);
    me = &ex;
    out.x.measured = unbias(q, *v);
    extrapolated =
        fmt::format("; extrapolated (trade model): {} {:+.3g}, a {:+.3g}", cases::name(q),
                    out.x.measured.value - v->value, ex.a.value - me0->a.value);
  }
  // Comparand::shift: the extrapolated difference less the raw one (the raw value against the
  // reference at the raw a), what a tracked deviation is compared by (judge()).
  const auto set_shift = [&](double raw, std::optional<double> raw_reference) {
    if (me != me0 && raw_reference && std::isfinite(*raw_reference))
      out.x.shift = (out.x.measured.value - out.x.reference.value) - (raw - *raw_reference);
  };
  switch (r.reference) {
    case Reference::grad: {
      if (!need_a()) return out;
      const auto g = grad_value(q, me->alpha, me->a.value, me->d, &why);
      if (!g) {
        out.skip =
            fmt::format("Grad outside its physical range at a = {:.4g}: {}", me->a.value, why);
        return out;
      }
      const double err = propagate([&](double a) { return grad_value(q, me->alpha, a, me->d); },
                                   me->a.value, me->a.err);
      out.x.reference = {*g, err};
      out.x.note = fmt::format("Grad at α = {}, a = {:.4g}, d = {}{}", me->alpha, me->a.value,
                               me->d, extrapolated);
      set_shift(v->value, grad_value(q, me0->alpha, me0->a.value, me0->d));
      break;
    }
    case Reference::ns: {
      if (q == Quantity::haff_zeta) {
        out.x.reference = {ns_value(q, m.alpha, 0.0, m.d), 0.0};
        out.x.note = "ζ*(α) of SPEC §3, c_η = 1";
        set_shift(v->value, out.x.reference.value);
        break;
      }
      if (!need_a()) return out;
      if (const auto ns = theory::ns_coefficients(me->alpha, me->d); !ns.physical) {
        out.skip = "Navier–Stokes unphysical here: " + ns.why;
        return out;
      }
      const double ce = theory::ns_convention(me->d).c_eta;
      const double scale = ns_scale(q, me->d);
      out.x.measured = {out.x.measured.value * scale, std::abs(out.x.measured.err * scale)};
      out.x.reference = {
          ns_value(q, me->alpha, ce * me->a.value, me->d),
          propagate([&](double a) { return std::optional(ns_value(q, me->alpha, ce * a, me->d)); },
                    me->a.value, me->a.err)};
      out.x.note = fmt::format(
          "NS at α = {}, a_NS = c_η·a = {:.4g}, d = {}; measured rescaled to the NS convention "
          "(×{:.5g}, SPEC §2){}",
          me->alpha, ce * me->a.value, me->d, scale, extrapolated);
      set_shift(v->value * scale, ns_value(q, me0->alpha, ce * me0->a.value, me0->d));
      break;
    }
    case Reference::exact: {
      double ref = kNaN;
      if (r.value) {
        ref = *r.value;
      } else if (const auto it = m.profile.find(q); it != m.profile.end()) {
        ref = it->second.exact;
      }
      out.x.reference = {ref, 0.0};
      out.x.note = r.value ? "value of the rule" : "exact: " + std::string(cases::info(q).exact);
      break;
    }
    case Reference::baseline: {
      if (!ctx.baseline) {
        out.skip =
            "no baseline for this case, method and preset (granval baseline update writes one)";
        return out;
      }
      const auto it = ctx.baseline->values.find(q);
      if (it == ctx.baseline->values.end()) {
        out.skip = "the baseline has no " + std::string(cases::name(q));
        return out;
      }
      out.x.reference = it->second;
      out.x.note =
          "baseline " + ctx.baseline->commit + ", seed " + std::to_string(ctx.baseline->seed);
      break;
    }
    case Reference::dsmc:
    case Reference::edmd:
    case Reference::lammps: {
      const auto it = ctx.peers.find(*cases::as_method(r.reference));
      if (it == ctx.peers.end()) {
        out.skip = "no measured " + std::string(cases::name(r.reference)) +
                   " run of this case in this validation";
        return out;
      }
      const auto pv = value_of(*it->second, q, &why);
      if (!pv) {
        out.fail = std::string(cases::name(r.reference)) + " run has no value: " + why;
        return out;
      }
      out.x.reference = *pv;
      out.x.note =
          std::string(cases::name(r.reference)) + " run, seed " + std::to_string(it->second->seed);
      break;
    }
    case Reference::expected:
    case Reference::sign:
    case Reference::nominal:
    case Reference::count_:
      throw std::logic_error("reference not allowed for a numeric quantity (loader bug)");
  }
  return out;
}

}  // namespace

std::vector<Verdict> judge(const Measurement& m, cases::Method method,
                           const std::vector<cases::Rule>& rules, const JudgeContext& ctx,
                           const std::string& only) {
  std::vector<Verdict> out;
  for (const cases::Rule& r : rules) {
    if (!r.methods.empty() &&
        std::find(r.methods.begin(), r.methods.end(), method) == r.methods.end())
      continue;
    if (!only.empty() && !cases::glob_match(only, r.id)) continue;
    const Check c = check_of(r);
    if (!r.presets.empty() &&
        std::find(r.presets.begin(), r.presets.end(), ctx.preset) == r.presets.end()) {
      std::string listed;
      for (const auto& p : r.presets) listed += (listed.empty() ? "" : ", ") + p;
      out.push_back(skipped(c, "judged only in preset(s) " + listed + ", this is " + ctx.preset));
      continue;
    }
    const cases::Scope scope = cases::info(r.quantity).scope;
    if (scope == cases::Scope::sweep) throw std::logic_error("a sweep rule in a case (loader bug)");
    Resolved x = scope == cases::Scope::discrete ? discrete(m, r, ctx) : numeric(m, r, ctx);
    if (!x.skip.empty()) {
      out.push_back(skipped(c, x.skip));
    } else if (!x.fail.empty()) {
      out.push_back(failed(c, x.fail));
    } else {
      std::optional<Value> recorded;
      if (r.known_deviation && ctx.baseline)
        if (const auto it = ctx.baseline->deviations.find(r.id);
            it != ctx.baseline->deviations.end()) {
          recorded = it->second;
          // Recorded with the extrapolation of its day: compared with that replaced by this
          // run's, i.e. raw deviation against raw deviation, so that a re-measured trade model
          // does not move it.
          const auto sh = ctx.baseline->shifts.find(r.id);
          if (sh != ctx.baseline->shifts.end() && x.x.shift) {
            recorded->value += *x.x.shift - sh->second;
            x.x.note += fmt::format(
                "; recorded deviation {:+.4g} re-extrapolated: shift {:+.3g} then, {:+.3g} now",
                it->second.value, sh->second, *x.x.shift);
          }
        }
      out.push_back(compare(c, x.mode, x.x, recorded));
    }
  }
  return out;
}

}  // namespace granval::validation
