// The accuracy a run needs, from its rules (needs.hpp).
#include "granval/validation/needs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "granval/cases/load.hpp"
#include "granval/theory/coefficients.hpp"
#include "granval/validation/measurement.hpp"

namespace granval::validation {

using cases::Quantity;
using cases::Reference;

namespace {

bool applies(const cases::Rule& r, cases::Method method, const std::string& preset,
             const std::string& only) {
  const auto has = [](const auto& v, const auto& x) {
    return std::find(v.begin(), v.end(), x) != v.end();
  };
  const bool reads = r.methods.empty() || has(r.methods, method) ||
                     cases::as_method(r.reference) == method;  // the reference of a cross-check
  return reads && (r.presets.empty() || has(r.presets, preset)) &&
         (only.empty() || cases::glob_match(only, r.id));
}

// x rounded up to two significant digits (at least 1).
std::int64_t round_up(double x) {
  if (x <= 100) return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(x)));
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - 1);
  return std::llround(std::ceil(x / unit * (1 - 1e-12)) * unit);
}

// |dγ/da| of Grad's solution at a (central difference; the branch is smooth there).
double grad_slope(double alpha, double a, int d) {
  const double h = 1e-4;
  const theory::GradResult lo = theory::grad(alpha, a - h, d), hi = theory::grad(alpha, a + h, d);
  if (!lo.physical || !hi.physical) return std::nan("");
  return std::fabs(hi.sol.gamma - lo.sol.gamma) / (2 * h);
}

}  // namespace

std::vector<Need> needs_of(const cases::Case& c, cases::Method method, const std::string& preset,
                           const std::vector<const cases::Sweep*>& sweeps, const std::string& only,
                           std::vector<std::string>* why) {
  std::vector<Need> out;
  const auto none = [&](const cases::Rule& r, const std::string& reason) {
    if (why) why->push_back(r.id + ": " + reason);
  };
  for (const cases::Rule& r : c.rules) {
    if (!applies(r, method, preset, only)) continue;
    Need n{Need::Kind::error, r.quantity, r.tol.n_sigma, r.tol.abs, r.tol.rel, r.id};
    switch (cases::info(r.quantity).scope) {
      case cases::Scope::discrete:
        n.kind = Need::Kind::sign;
        if (r.quantity == Quantity::flow_class) {
          n.quantity = Quantity::gamma;
          out.push_back(n);
          n.quantity = Quantity::Phi;
        } else {
          n.quantity = r.quantity == Quantity::gamma_sign ? Quantity::gamma : Quantity::Phi;
        }
        out.push_back(n);
        break;
      case cases::Scope::measured:
      case cases::Scope::profile:
        if (r.reference == Reference::sign || r.reference == Reference::baseline) {
          none(r, r.reference == Reference::sign ? "a trend (its sign), judged along a series"
                                                 : "a regression band: any accuracy");
        } else if (!(r.tol.abs > 0 || r.tol.rel > 0)) {
          none(r, "a purely statistical band: valid at any accuracy");
        } else {
          out.push_back(n);
        }
        break;
      default:
        none(r, "not read from one run");
    }
  }
  for (const cases::Sweep* s : sweeps)
    for (const cases::Rule& r : s->rules) {
      if (!only.empty() && !cases::glob_match(only, r.id)) continue;
      if (r.quantity == Quantity::phi_a0) {
        // The line's intercept has about the members' relative error of φ*/a (measured: 0.019
        // from members' 0.022, 0.013, 0.011); half the band for each member's φ* leaves room.
        if (r.tol.rel > 0)
          out.push_back({Need::Kind::error, Quantity::phi, r.tol.n_sigma, 0.0, 0.5 * r.tol.rel,
                         fmt::format("{} (half its relative band per member)", r.id)});
        else
          none(r, "a purely statistical band: valid at any accuracy");
        continue;
      }
      if (r.quantity != Quantity::gamma_transition) {
        if (r.quantity == Quantity::Phi_transition)
          none(r, "no closed-form slope of Phi(a) to convert its band; the gamma target "
                  "fixes the members' sampling");
        if (r.quantity == Quantity::gamma_crossing_dU || r.quantity == Quantity::Phi_crossing_dU)
          none(r, "a crossing in ΔU: the members' sign and gamma targets fix their sampling");
        continue;
      }
      const double a0 = theory::a_LTu(c.physics.alpha, c.physics.d);
      const double slope = grad_slope(c.physics.alpha, a0, c.physics.d);
      if (!std::isfinite(slope) || !(r.tol.rel > 0)) {
        none(r, "no Grad slope at a_LTu");
        continue;
      }
      out.push_back({Need::Kind::error, Quantity::gamma, r.tol.n_sigma,
                     r.tol.rel * a0 * slope, 0.0,
                     fmt::format("{} ({} × a_LTu {:.4g} × Grad's slope dγ/da {:.3g})", r.id,
                                 r.tol.rel, a0, slope)});
    }
  return out;
}

sim::RunOptions::SamplingCheck check_needs(const sim::LayerProfiles& so_far,
                                           const std::vector<Need>& needs, int max_blocks) {
  const double B = so_far.n_blocks;
  sim::RunOptions::SamplingCheck c;
  MeasureOptions opt;
  opt.systematics = false;  // statistical errors only (sampling cannot shrink the systematic)
  const Measurement m = measure_run(so_far, opt);
  c.enough = true;
  double worst = 0;  // the largest (blocks needed / blocks so far), σ ∝ B^{−1/2}
  std::set<std::string> said;
  for (const Need& n : needs) {
    const std::optional<Value> v = value_of(m, n.quantity);
    const std::string q(cases::name(n.quantity));
    double ratio = INFINITY;  // σ over the σ the need allows
    std::string text;
    if (v && std::isfinite(v->value) && std::isfinite(v->err)) {
      if (n.kind == Need::Kind::sign) {
        // σ ∝ B^{-1/2} with the bias fixed: the ratio is σ over the σ the need allows.
        const double room = std::fabs(v->value) - n.bias;
        ratio = room > 0 ? n.n_sigma * v->err / room : INFINITY;
        text = fmt::format("{} at {:.1f}σ (sign needs {}σ{})", q, std::fabs(v->value) / v->err,
                           n.n_sigma,
                           n.bias > 0 ? fmt::format(" + bias bound {:.2g}", n.bias) : "");
      } else {
        const double allowed = (n.abs + n.rel * std::fabs(v->value)) / n.n_sigma;
        ratio = v->err / allowed;
        text = fmt::format("σ_{} {:.2g} {} {:.2g}", q, v->err, ratio <= 1 ? "<=" : ">", allowed);
      }
    } else {
      text = q + " not measurable yet" +
             (!m.measured && cases::info(n.quantity).scope == cases::Scope::measured
                  ? ": " + m.measure_error
                  : "");
    }
    const double projected = B * ratio * ratio;  // blocks the need takes
    if (ratio > 1 && max_blocks > 0 && projected > max_blocks) {
      text += std::isfinite(projected)
                  ? fmt::format(": cannot be met within {} blocks (needs ~{:.0f})", max_blocks,
                                projected)
                  : fmt::format(": cannot be met within {} blocks", max_blocks);
    } else {
      c.enough = c.enough && ratio <= 1;
      worst = std::max(worst, ratio * ratio);
    }
    if (said.insert(text).second) c.note += (c.note.empty() ? "" : ", ") + text;
  }
  c.fraction = std::isfinite(worst) && worst > 0 ? std::min(1.0, 1.0 / worst) : 0.0;
  if (needs.empty()) c.note = "no rule needs more";
  return c;
}

std::function<sim::RunOptions::SamplingCheck(const sim::LayerProfiles&)> needs_check(
    std::vector<Need> needs, int max_blocks, bool project, double cpu_allowance_s) {
  struct State {
    int next = 0;
    sim::RunOptions::SamplingCheck last;
  };
  auto st = std::make_shared<State>();
  return [needs = std::move(needs), max_blocks, project, cpu_allowance_s,
          st](const sim::LayerProfiles& p) {
    const int b = p.n_blocks;
    const bool spent = cpu_allowance_s > 0 && p.meta.cost.cpu_s >= cpu_allowance_s;
    if (b >= st->next || b >= max_blocks || spent) {
      st->last = check_needs(p, needs, project ? max_blocks : 0);
      st->next = std::max(b + 1, static_cast<int>(std::ceil(1.1 * b)));
    }
    if (spent && !st->last.enough) {
      st->last.enough = true;
      st->last.note = fmt::format("CPU allowance of {:.0f} s (--budget) spent: {}",
                                  cpu_allowance_s, st->last.note);
    }
    return st->last;
  };
}

std::string AccuracyPlan::summary() const {
  return fmt::format("{}; blocks {} … {}; needs: {}", why, min_blocks, max_blocks,
                     needs.empty() ? "none (sampling stops at the least blocks)" : needs);
}

AccuracyPlan plan_accuracy(const cases::Case& c, cases::Method method, std::vector<Need>& needs,
                           const TradeModel* model, std::int64_t n_min) {
  AccuracyPlan p;
  const std::int64_t N0 = cases::particles(c, method);
  p.N = N0;
  p.min_blocks = c.sampling.blocks;
  std::string why;
  // The 1/N bias bound of a need at N and its allowance (NaN: unconstrained).
  const auto bound = [&](const Need& n, double N) {
    const TradeModel::Quantity* q = model ? model->quantity(cases::name(n.quantity)) : nullptr;
    const TradeModel::Term* t = q ? q->term(".N") : nullptr;
    return t && t->power == 1 ? (std::fabs(t->c) + t->err) / N : 0.0;
  };
  const auto allowance = [&](const Need& n) {
    const TradeModel::Quantity* q = model ? model->quantity(cases::name(n.quantity)) : nullptr;
    return kBiasFraction * (n.abs + n.rel * std::fabs(q ? q->extrapolated : 0.0));
  };
  const bool signs = std::any_of(needs.begin(), needs.end(),
                                 [](const Need& n) { return n.kind == Need::Kind::sign; });
  // The needs whose quantity has no 1/N term in the model: their bias at a smaller N is unknown.
  std::set<std::string> unmodelled;
  for (const Need& n : needs) {
    const TradeModel::Quantity* q = model ? model->quantity(cases::name(n.quantity)) : nullptr;
    if (!q || !q->term(".N")) unmodelled.insert(std::string(cases::name(n.quantity)));
  }
  if (signs) {
    why = "N kept: sign rules";
  } else if (!model) {
    why = "N kept: no trade model";
  } else if (!unmodelled.empty()) {
    why = fmt::format("N kept: no N term in the model for {}", fmt::join(unmodelled, ", "));
  } else {
    // The smallest N whose bounds meet every allowance, at least 1% of N0 and n_min, raised by
    // steps of 25% until the case's limits (particles per layer, box sides) accept it.
    double n_need = std::max(0.01 * static_cast<double>(N0), static_cast<double>(n_min));
    const Need* binding = nullptr;
    for (const Need& n : needs) {
      const double b = bound(n, 1.0), a = allowance(n);
      const double Nn = b <= 0 ? 0.0 : a > 0 ? b / a : std::numeric_limits<double>::infinity();
      if (Nn > n_need) n_need = Nn, binding = &n;
    }
    for (double N = n_need; N < static_cast<double>(N0); N *= 1.25) {
      const std::int64_t n = round_up(N);
      cases::Case trial = c;
      cases::set_particles(trial, method, n);
      try {
        cases::check_case(trial);
      } catch (const cases::CaseError&) {
        continue;
      }
      p.N = n;
      break;
    }
    if (binding && n_need >= static_cast<double>(N0))  // (else a trial at or above N0 was taken)
      why =
          fmt::format("N kept at {}: {} ({}) needs N >= {:.3g} (1/N bias bound {:.2g}/N <= {:.2g})",
                      N0, binding->rule, cases::name(binding->quantity), n_need,
                      bound(*binding, 1.0), allowance(*binding));
    p.N = std::min(p.N, N0);
    std::set<std::string> names;
    for (const Need& n : needs) names.insert(std::string(cases::name(n.quantity)));
    if (p.N < N0)
      why = fmt::format("N {} of {}: 1/N bias bounds <= {} of the allowance for {}", p.N, N0,
                        kBiasFraction, fmt::join(names, ", "));
    else if (why.empty())
      why = "N kept";
  }
  for (Need& n : needs)
    if (n.kind == Need::Kind::sign) n.bias = bound(n, static_cast<double>(p.N));
  p.max_blocks = std::max(
      p.min_blocks,
      static_cast<int>(std::min<double>(
          std::floor(kMaxSamplingFactor * c.sampling.blocks * static_cast<double>(N0) / p.N),
          1e6)));
  double blocks = p.min_blocks;
  const double rate = model ? rate_ratio(*model, c) : 1.0;
  for (const Need& n : needs) {
    const TradeModel::Quantity* q =
        model ? model->quantity(cases::name(n.quantity)) : nullptr;
    if (n.kind != Need::Kind::error || !q || !(q->noise > 0)) continue;
    const double sigma = (n.abs + n.rel * std::fabs(q->extrapolated)) / n.n_sigma;
    const double t = std::pow(q->noise / sigma, 2) / static_cast<double>(p.N) / rate;
    blocks = std::max(blocks, std::ceil(t / c.sampling.block_time));
  }
  p.expected_blocks = static_cast<int>(std::min<double>(blocks, p.max_blocks));
  std::set<std::string> seen;
  std::string list;
  for (const Need& n : needs) {
    const std::string t = n.kind == Need::Kind::sign
                              ? fmt::format("sign of {} ({}σ)", cases::name(n.quantity), n.n_sigma)
                              : fmt::format("σ_{} for {}", cases::name(n.quantity), n.rule);
    if (seen.insert(t).second) list += (list.empty() ? "" : "; ") + t;
  }
  p.why = why;
  p.needs = list;
  return p;
}

}  // namespace granval::validation
