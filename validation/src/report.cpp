// The validation harness (report.hpp): harness-level rules, baselines, sweeps, theory checks,
// the table, results.h5 and report.md. Rule semantics are documented in cases/README.md.
#include "granval/validation/report.hpp"

#include <fmt/core.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "granval/theory/classify.hpp"
#include "granval/theory/coefficients.hpp"

namespace granval::validation {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double sq(double x) {
  return x * x;
}
double or0(double x) {
  return std::isfinite(x) ? x : 0.0;
}

std::string num(double x) {
  if (!std::isfinite(x)) return "n/a";
  return fmt::format("{:.4g}", x);
}
std::string pm(const Value& v) {
  if (!std::isfinite(v.value)) return "n/a";
  if (!std::isfinite(v.err)) return num(v.value);
  return num(v.value) + " ± " + fmt::format("{:.2g}", v.err);
}

bool applies(const cases::Rule& r, const std::string& method) {
  return r.methods.empty() ||
         std::find(r.methods.begin(), r.methods.end(), method) != r.methods.end();
}

Verdict skeleton(const cases::Rule& r) {
  Verdict v;
  v.rule_id = r.id;
  v.quantity = r.quantity;
  v.reference = r.reference;
  v.kind = r.kind;
  v.source = r.source;
  v.measured = v.measured_err = v.expected = v.expected_err = v.diff = v.allowed = kNaN;
  return v;
}

// Lambda of SPEC §2: Λ_d = ((d+2)/8) Γ(d/2) π^{−(d−1)/2}.
double Lambda_d(int d) {
  return (d + 2) / 8.0 * std::tgamma(d / 2.0) * std::pow(std::numbers::pi, -(d - 1) / 2.0);
}

// Weighted (w = 1) least-squares line y = c0 + c1 x; returns c1.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= x.size();
  my /= y.size();
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += sq(x[i] - mx);
  return sxy / sxx;
}

// Mean and standard error of the mean of per-block values.
Value block_stat(const std::vector<double>& b) {
  Value v;
  double m = 0;
  for (double x : b) m += x;
  m /= b.size();
  double s2 = 0;
  for (double x : b) s2 += sq(x - m);
  v.value = m;
  v.err = b.size() > 1 ? std::sqrt(s2 / (b.size() - 1) / b.size()) : kNaN;
  return v;
}

double layer_p(const sim::LayerProfiles& p, int b, int l) {
  const int d = p.meta.d;
  double tr = p.at(sim::Field::Pxx, b, l) + p.at(sim::Field::Pyy, b, l);
  if (d == 3) tr += p.at(sim::Field::Pzz, b, l);
  return tr / d;
}

// Haff's law fit (SPEC §3): the block average of T = T0/(1 + c t)² over [t1, t2] is exactly
// T0/((1 + c t1)(1 + c t2)); least squares in ln T over c (golden section), ln T0 closed form.
struct HaffFit {
  double c = kNaN, T0 = kNaN;
};
HaffFit haff_fit(const std::vector<double>& t1, const std::vector<double>& t2,
                 const std::vector<double>& T) {
  const auto lnT0 = [&](double c) {
    double s = 0;
    for (std::size_t i = 0; i < T.size(); ++i)
      s += std::log(T[i]) + std::log1p(c * t1[i]) + std::log1p(c * t2[i]);
    return s / T.size();
  };
  const auto cost = [&](double c) {
    const double l0 = lnT0(c);
    double s = 0;
    for (std::size_t i = 0; i < T.size(); ++i)
      s += sq(std::log(T[i]) - l0 + std::log1p(c * t1[i]) + std::log1p(c * t2[i]));
    return s;
  };
  // Initial bracket from the end points: T(t)^{-1/2} ≈ linear.
  const double tm0 = 0.5 * (t1.front() + t2.front()), tm1 = 0.5 * (t1.back() + t2.back());
  const double g =
      (std::pow(T.back(), -0.5) / std::pow(T.front(), -0.5) - 1.0) /
      std::max(1e-12, tm1 - tm0 * std::pow(T.back(), -0.5) / std::pow(T.front(), -0.5));
  double lo = 0.0, hi = std::max(1e-6, 10.0 * std::fabs(g));
  const double phi = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
  double f1 = cost(x1), f2 = cost(x2);
  for (int it = 0; it < 200 && hi - lo > 1e-14 * (1 + hi); ++it) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - phi * (hi - lo), f1 = cost(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + phi * (hi - lo), f2 = cost(x2);
    }
  }
  HaffFit f;
  f.c = 0.5 * (lo + hi);
  f.T0 = std::exp(lnT0(f.c));
  return f;
}

}  // namespace

// ---- judging --------------------------------------------------------------------------------

Verdict compare_value(const cases::Rule& r, double m, double me, double e, double ee,
                      const std::string& ref_label) {
  Verdict v = skeleton(r);
  v.measured = m;
  v.measured_err = me;
  v.expected = e;
  v.expected_err = ee;
  const std::string ref = ref_label.empty() ? r.reference : ref_label;
  if (!std::isfinite(m) || !std::isfinite(e)) {
    v.outcome = Outcome::fail;
    v.message = fmt::format("{}: {} {} vs {} {}: not available — {}", r.id, r.quantity, num(m), ref,
                            num(e), r.source);
    return v;
  }
  const double comb = std::sqrt(sq(or0(me)) + sq(or0(ee)));
  v.diff = m - e;
  v.allowed = r.n_sigma * comb + r.tol_abs + r.tol_rel * std::fabs(e);
  const bool ok = std::fabs(v.diff) <= v.allowed;
  v.outcome = ok ? Outcome::pass : (r.known_deviation ? Outcome::known_deviation : Outcome::fail);
  std::string tol = fmt::format("{}σ", num(r.n_sigma));
  if (r.tol_abs > 0) tol += " + " + num(r.tol_abs);
  if (r.tol_rel > 0) tol += " + " + num(100 * r.tol_rel) + "%";
  v.message = fmt::format("{}: {} = {} vs {} {}: diff {}, allowed {} ({}{}) — {}", r.id, r.quantity,
                          pm({m, me}), ref, pm({e, ee}), num(v.diff), num(v.allowed), tol,
                          std::isfinite(me) ? "" : "; no error estimate", r.source);
  return v;
}

Value measured_quantity(const Measured& m, const std::string& q) {
  if (q == "a") return m.a;
  if (q == "gamma") return m.gamma;
  if (q == "Phi") return m.Phi;
  if (q == "K") return m.K;
  if (q == "dT") return m.dT;
  if (q == "p") return m.p;
  if (q == "eta") return m.eta;
  if (q == "lambda") return m.lambda;
  if (q == "theta_x") return m.theta_x;
  if (q == "theta_y") return m.theta_y;
  if (q == "phi") return m.phi;
  return {};
}

std::vector<int> harness_bulk_layers(const sim::LayerProfiles& p, const MeasureOptions& opt) {
  const bool upper_hot = p.meta.T_hi >= p.meta.T_lo;
  const int lo = upper_hot ? opt.skip_cold : opt.skip_hot;
  const int hi = upper_hot ? opt.skip_hot : opt.skip_cold;
  std::vector<int> out;
  for (int l = lo; l < p.n_layers - hi; ++l) out.push_back(l);
  return out;
}

HarnessValue harness_quantity(const sim::LayerProfiles& p, const std::string& q,
                              const MeasureOptions& opt) {
  HarnessValue h;
  const int B = p.n_blocks;
  if (B < 2) throw std::invalid_argument("harness rules need at least 2 blocks");
  if (q == "haff_zeta") {
    // All layers (no walls), particle-weighted T per block (SPEC §3, cases/README.md).
    std::vector<double> t1(B), t2(B), T(B);
    for (int b = 0; b < B; ++b) {
      double wsum = 0, s = 0;
      for (int l = 0; l < p.n_layers; ++l) {
        const double w = std::max(1e-300, p.at(sim::Field::n_particles, b, l));
        wsum += w;
        s += w * p.at(sim::Field::T, b, l);
      }
      T[b] = s / wsum;
      t1[b] = p.meta.warmup_time + b * p.meta.block_time;
      t2[b] = t1[b] + p.meta.block_time;
      if (!(T[b] > 0)) throw std::invalid_argument("haff_zeta: non-positive block temperature");
    }
    const double nsig = p.meta.n_mean * std::pow(p.meta.sigma, p.meta.d - 1);
    // ζ0 = 2c (T = T0/(1 + ζ0 t/2)²); ν0 = n σ^{d−1} sqrt(T0)/Λ_d (c_η = 1, m = 1, SPEC §2).
    const auto zeta_star = [&](const HaffFit& f) {
      return 2.0 * f.c * Lambda_d(p.meta.d) / (nsig * std::sqrt(f.T0));
    };
    const double z = zeta_star(haff_fit(t1, t2, T));
    // Delete-one jackknife over blocks for the error.
    std::vector<double> jk;
    for (int k = 0; k < B; ++k) {
      std::vector<double> a1, a2, aT;
      for (int b = 0; b < B; ++b)
        if (b != k) a1.push_back(t1[b]), a2.push_back(t2[b]), aT.push_back(T[b]);
      if (aT.size() >= 2) jk.push_back(zeta_star(haff_fit(a1, a2, aT)));
    }
    double m = 0;
    for (double x : jk) m += x;
    m /= jk.size();
    double s2 = 0;
    for (double x : jk) s2 += sq(x - m);
    h.v = {z, std::sqrt((jk.size() - 1.0) / jk.size() * s2)};
    h.expected = theory::zeta_star(p.meta.alpha, p.meta.d);
    h.note = "zeta* of Haff's law, c_eta = 1 (SPEC §2–§3)";
    return h;
  }
  const std::vector<int> bulk = harness_bulk_layers(p, opt);
  if (bulk.size() < 3) throw std::invalid_argument("harness rules need at least 3 bulk layers");
  if (q == "p_uniform" || q == "Pyy_uniform") {
    // slope·h/p̄ of a straight-line fit of p(y) (or P_yy(y)) over the bulk; error from the
    // block slopes. P_yy is exactly uniform (SPEC §2); p = Tr(P)/d only in the bulk hypothesis
    // (i) of SPEC §5.
    const bool yy = q == "Pyy_uniform";
    std::vector<double> y, s;
    for (int l : bulk) y.push_back(p.y_center(l));
    const double hwidth = p.y_edges.back() - p.y_edges.front();
    for (int b = 0; b < B; ++b) {
      std::vector<double> pb;
      double mean = 0;
      for (int l : bulk)
        pb.push_back(yy ? p.at(sim::Field::Pyy, b, l) : layer_p(p, b, l)), mean += pb.back();
      mean /= pb.size();
      s.push_back(slope(y, pb) * hwidth / mean);
    }
    h.v = block_stat(s);
    h.expected = 0.0;
    h.note = yy ? "relative change of P_yy across h, linear fit over the bulk layers"
                : "relative change of p across h, linear fit over the bulk layers";
    return h;
  }
  if (q == "T_uniform" || q == "u_uniform") {
    const sim::Field f = q == "T_uniform" ? sim::Field::T : sim::Field::ux;
    std::vector<double> m;
    for (int b = 0; b < B; ++b) {
      double s = 0;
      for (int l : bulk) s += p.at(f, b, l);
      m.push_back(s / bulk.size());
    }
    h.v = block_stat(m);
    h.expected = q == "T_uniform" ? p.meta.T_lo : 0.5 * (p.meta.U_lo + p.meta.U_hi);
    h.note = "bulk mean";
    return h;
  }
  throw std::invalid_argument("not a harness quantity: " + q);
}

namespace {
std::optional<Value> baseline_value(const nlohmann::json& b, const std::string& q) {
  if (!b.contains("result") || !b["result"].contains(q)) return std::nullopt;
  const auto& v = b["result"][q];
  Value out;
  out.value = v.at("value").is_null() ? kNaN : v.at("value").get<double>();
  out.err = v.at("err").is_null() ? kNaN : v.at("err").get<double>();
  return out;
}
}  // namespace

std::vector<Verdict> judge_run(const CaseRun& run, const std::optional<nlohmann::json>& baseline,
                               const std::string& preset, const std::string& only,
                               const std::vector<const CaseRun*>& peers) {
  std::vector<Verdict> out;
  std::vector<cases::Rule> for_judge;
  std::vector<std::size_t> judge_slot;  // where judge()'s verdicts go, to keep file order
  for (const auto& r : run.c.rules) {
    if (!applies(r, run.method)) continue;
    if (!only.empty() && !cases::glob_match(only, r.id)) continue;
    if (!r.presets.empty() &&
        std::find(r.presets.begin(), r.presets.end(), preset) == r.presets.end()) {
      Verdict v = skeleton(r);
      v.outcome = Outcome::skipped;
      std::string listed;
      for (const auto& p : r.presets) listed += (listed.empty() ? "" : ", ") + p;
      v.message =
          r.id + ": skipped: judged only in preset(s) " + listed + ", this run is " + preset;
      out.push_back(v);
      continue;
    }
    if (!run.error.empty()) {
      Verdict v = skeleton(r);
      v.outcome = Outcome::fail;
      v.message = r.id + ": run failed: " + run.error;
      out.push_back(v);
      continue;
    }
    if (r.reference == "baseline") {
      // Regression (STYLE §5): same preset only; a missing baseline is skipped, not failed.
      Verdict v = skeleton(r);
      v.outcome = Outcome::skipped;
      if (!baseline) {
        v.message = r.id + ": skipped: no baseline for " + run.key() +
                    " (granval baseline update writes one)";
      } else if (baseline->value("preset", std::string()) != preset) {
        v.message = r.id + ": skipped: baseline is for preset " +
                    baseline->value("preset", std::string("?")) + ", this run is " + preset;
      } else {
        Value m;
        if (cases::is_harness_quantity(r.quantity) && run.profiles)
          m = harness_quantity(*run.profiles, r.quantity).v;
        else if (run.measured)
          m = measured_quantity(*run.measured, r.quantity);
        const auto bv = baseline_value(*baseline, r.quantity);
        if (!bv)
          v.message = r.id + ": skipped: baseline has no " + r.quantity;
        else
          v = compare_value(r, m.value, m.err, bv->value, bv->err,
                            "baseline@" + baseline->value("commit", std::string("?")));
      }
      out.push_back(v);
      continue;
    }
    if (cases::is_harness_quantity(r.quantity)) {
      if (!run.profiles) {
        Verdict v = skeleton(r);
        v.outcome = Outcome::fail;
        v.message = r.id + ": no profiles to evaluate " + r.quantity;
        out.push_back(v);
        continue;
      }
      try {
        const HarnessValue h = harness_quantity(*run.profiles, r.quantity);
        out.push_back(compare_value(r, h.v.value, h.v.err, h.expected, 0.0));
      } catch (const std::exception& e) {
        Verdict v = skeleton(r);
        v.outcome = Outcome::fail;
        v.message = r.id + ": " + e.what();
        out.push_back(v);
      }
      continue;
    }
    if (!run.measured) {
      Verdict v = skeleton(r);
      v.outcome = Outcome::fail;
      v.message = r.id + ": no measurement" +
                  (run.measure_error.empty() ? "" : " (measure failed: " + run.measure_error + ")");
      out.push_back(v);
      continue;
    }
    for_judge.push_back(r);
    judge_slot.push_back(out.size());
    out.emplace_back();
  }
  if (!for_judge.empty()) {
    JudgeContext ctx;
    ctx.expected_class = run.c.expected_class;
    for (const CaseRun* p : peers)
      if (p && p->measured && p->c.name == run.c.name && p->method != run.method)
        ctx.peers.emplace(p->method, *p->measured);
    const std::vector<Verdict> j = judge(*run.measured, for_judge, ctx);
    for (std::size_t i = 0; i < judge_slot.size(); ++i) {
      if (i < j.size()) {
        out[judge_slot[i]] = j[i];
      } else {
        out[judge_slot[i]] = skeleton(for_judge[i]);
        out[judge_slot[i]].outcome = Outcome::fail;
        out[judge_slot[i]].message = for_judge[i].id + ": judge returned no verdict";
      }
    }
  }
  return out;
}

namespace {

struct Point {
  double a, a_err, y, y_err, dT;
};

// Crossing of y through 0 between consecutive points ordered by a, from `from_sign` to the other
// sign; the error by linear propagation of the four errors (finite differences).
std::optional<Value> crossing(const std::vector<Point>& pts, int from_sign, std::string* why,
                              double* dT_at) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Point &p = pts[i], &q = pts[i + 1];
    if (!(from_sign * p.y > 0 && from_sign * q.y <= 0)) continue;
    const auto f = [](double a1, double y1, double a2, double y2) {
      return a1 + (a2 - a1) * (-y1) / (y2 - y1);
    };
    const double x = f(p.a, p.y, q.a, q.y);
    double var = 0;
    const double h = 1e-6;
    const double args[4] = {p.a, p.y, q.a, q.y};
    const double errs[4] = {or0(p.a_err), or0(p.y_err), or0(q.a_err), or0(q.y_err)};
    for (int k = 0; k < 4; ++k) {
      double a2[4] = {args[0], args[1], args[2], args[3]};
      const double step = h * std::max(1.0, std::fabs(a2[k]));
      a2[k] += step;
      var += sq((f(a2[0], a2[1], a2[2], a2[3]) - x) / step * errs[k]);
    }
    if (dT_at) *dT_at = 0.5 * (p.dT + q.dT);
    return Value{x, std::sqrt(var)};
  }
  if (why) {
    *why = "no sign change";
    if (!pts.empty())
      *why += fmt::format(" (from {} at a = {} to {} at a = {})", num(pts.front().y),
                          num(pts.front().a), num(pts.back().y), num(pts.back().a));
  }
  return std::nullopt;
}

}  // namespace

std::vector<SweepRun> judge_sweep(const cases::Sweep& s, const std::vector<const CaseRun*>& runs,
                                  const std::string& only) {
  std::map<std::string, std::vector<const CaseRun*>> by_method;
  for (const CaseRun* r : runs) by_method[r->method].push_back(r);
  std::vector<SweepRun> out;
  const std::size_t n_members = s.members.empty() ? s.grid_cases.size() : s.members.size();
  for (const auto& [method, rs] : by_method) {
    // A sweep is judged for the methods that ran all its members, not for a method that ran
    // one of them as a cross-check (system_E with edmd in the ci preset).
    if (rs.size() < n_members) continue;
    SweepRun sr;
    sr.sweep = s.name;
    sr.method = method;
    // Series: same α and T+/T−; ordered by measured a.
    std::map<std::pair<double, double>, std::vector<const CaseRun*>> series;
    for (const CaseRun* r : rs) {
      sr.members.push_back(r->c.name);
      series[{r->c.physics.alpha, r->c.physics.T_ratio}].push_back(r);
    }
    for (const auto& rule : s.rules) {
      if (!only.empty() && !cases::glob_match(only, rule.id)) continue;
      cases::Rule r;
      r.id = rule.id;
      r.quantity = rule.quantity;
      r.reference = rule.reference;
      r.kind = rule.kind;
      r.n_sigma = rule.n_sigma;
      r.tol_abs = rule.tol_abs;
      r.tol_rel = rule.tol_rel;
      r.known_deviation = rule.known_deviation;
      r.source = rule.source;
      for (const auto& [key, members] : series) {
        const double alpha = key.first;
        const std::string tag =
            series.size() > 1 ? fmt::format(" [alpha {} T+/T- {}]", num(alpha), num(key.second))
                              : "";
        std::vector<Point> pts;
        std::string missing;
        int d = 3;
        for (const CaseRun* m : members) {
          if (!m->measured) {
            missing += (missing.empty() ? "" : ", ") + m->c.name;
            continue;
          }
          const Measured& me = *m->measured;
          d = me.d;
          Value y;
          if (rule.quantity == "gamma_transition") y = me.gamma;
          if (rule.quantity == "Phi_transition") y = me.Phi;
          if (rule.quantity == "eta_trend") y = me.eta;
          if (rule.quantity == "lambda_trend") y = me.lambda;
          if (!std::isfinite(me.a.value) || !std::isfinite(y.value)) {
            missing += (missing.empty() ? "" : ", ") + m->c.name;
            continue;
          }
          pts.push_back({me.a.value, me.a.err, y.value, y.err, me.dT.value});
        }
        std::sort(pts.begin(), pts.end(), [](const Point& p, const Point& q) { return p.a < q.a; });
        Verdict v = skeleton(r);
        if (!missing.empty() || pts.size() < 2) {
          v.outcome = Outcome::fail;
          v.message = r.id + tag + ": needs measured members; missing: " +
                      (missing.empty() ? "(fewer than 2 members)" : missing);
          sr.verdicts.push_back(v);
          continue;
        }
        if (rule.quantity == "gamma_transition" || rule.quantity == "Phi_transition") {
          std::string why;
          double dT = kNaN;
          const bool gam = rule.quantity == "gamma_transition";
          // γ goes − → + with increasing a (LTu); Φ goes + → − (CTy → CTu/XTy, LTy between).
          const auto x = crossing(pts, gam ? -1 : +1, &why, &dT);
          std::optional<double> ref;
          std::string reflabel;
          if (gam) {
            ref = theory::a_LTu(alpha, d);
            reflabel = "grad a_LTu";
          } else if (std::isfinite(dT)) {
            ref = theory::a_LTy(alpha, std::fabs(dT), d);
            reflabel = fmt::format("grad a_LTy(dT* = {})", num(std::fabs(dT)));
          }
          if (!x) {
            v.outcome = r.known_deviation ? Outcome::known_deviation : Outcome::fail;
            v.message = r.id + tag + ": " + why + " — " + r.source;
          } else if (!ref) {
            v.outcome = r.known_deviation ? Outcome::known_deviation : Outcome::fail;
            v.measured = x->value;
            v.measured_err = x->err;
            v.message = fmt::format(
                "{}{}: sign change at a = {}, but Grad has no LTy at dT* = {} "
                "(above 2 sqrt|gamma(alpha,0)|) — {}",
                r.id, tag, pm(*x), num(dT), r.source);
          } else {
            v = compare_value(r, x->value, x->err, *ref, 0.0, reflabel);
            v.message.insert(r.id.size(), tag);
          }
        } else {
          // Weighted least-squares slope of y vs a (w = 1/err², unit weights without errors).
          double sw = 0, sa = 0, sy = 0;
          std::vector<double> w;
          for (const auto& p : pts) {
            const double e = std::isfinite(p.y_err) && p.y_err > 0 ? p.y_err : 1.0;
            w.push_back(1.0 / sq(e));
          }
          for (std::size_t i = 0; i < pts.size(); ++i)
            sw += w[i], sa += w[i] * pts[i].a, sy += w[i] * pts[i].y;
          const double am = sa / sw, ym = sy / sw;
          double sxx = 0, sxy = 0;
          for (std::size_t i = 0; i < pts.size(); ++i)
            sxx += w[i] * sq(pts[i].a - am), sxy += w[i] * (pts[i].a - am) * (pts[i].y - ym);
          const double b = sxy / sxx, be = std::sqrt(1.0 / sxx);
          v.measured = b;
          v.measured_err = be;
          v.expected = 0;
          v.expected_err = 0;
          v.diff = b;
          v.allowed = -r.n_sigma * be;
          const bool ok = b + r.n_sigma * be < 0;
          v.outcome =
              ok ? Outcome::pass : (r.known_deviation ? Outcome::known_deviation : Outcome::fail);
          v.message = fmt::format(
              "{}{}: d{}/da = {} over {} members (a = {} … {}); expected < 0 "
              "at {}σ — {}",
              r.id, tag, rule.quantity == "eta_trend" ? "eta*" : "lambda*", pm({b, be}), pts.size(),
              num(pts.front().a), num(pts.back().a), num(r.n_sigma), r.source);
        }
        sr.verdicts.push_back(v);
      }
    }
    out.push_back(std::move(sr));
  }
  return out;
}

std::vector<Verdict> theory_checks() {
  std::vector<Verdict> out;
  const auto add = [&](const std::string& id, const std::string& what, double got, double want,
                       double tol, const std::string& source) {
    cases::Rule r;
    r.id = id;
    r.quantity = what;
    r.reference = "exact";
    r.kind = "discretization";
    r.n_sigma = 0;
    r.tol_abs = tol;
    r.source = source;
    out.push_back(compare_value(r, got, 0, want, 0));
  };
  const auto guard = [&](const std::string& id, const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      Verdict v;
      v.rule_id = id;
      v.quantity = id;
      v.reference = "exact";
      v.kind = "discretization";
      v.outcome = Outcome::fail;
      v.message = id + ": theory threw: " + e.what();
      out.push_back(v);
    }
  };
  for (int d : {3, 2})
    for (double alpha : {0.9, 0.7}) {
      const std::string tag = fmt::format("_d{}_a{}", d, alpha);
      guard("grad_gamma_zero_at_a_LTu" + tag, [&] {
        const double a = theory::a_LTu(alpha, d);
        const auto g = theory::grad(alpha, a, d);
        add("grad_gamma_zero_at_a_LTu" + tag, "gamma(a_LTu)", g.physical ? g.sol.gamma : kNaN, 0,
            1e-8, "SPEC §4: gamma = 0 at the closed-form a_LTu; root-finder tolerance");
      });
      guard("grad_a0_limit" + tag, [&] {
        const auto g = theory::grad(alpha, 1e-4, d);
        const auto z = theory::grad_a0(alpha, d);
        add("grad_a0_limit_gamma" + tag, "gamma(1e-4) - gamma0", g.physical ? g.sol.gamma : kNaN,
            z.gamma, 1e-6, "SPEC §4 a -> 0 closed forms; O(a^2) = 1e-8 plus rounding");
        add("grad_a0_limit_eta" + tag, "eta(1e-4)", g.physical ? g.sol.eta : kNaN, z.eta, 1e-6,
            "SPEC §4 a -> 0 closed form of eta*; O(a^2)");
        add("grad_a0_limit_phi" + tag, "phi(1e-4)/1e-4", g.physical ? g.sol.phi / 1e-4 : kNaN,
            z.phi, 1e-5, "SPEC §4 a -> 0 closed form of phi*/a; O(a^2)");
      });
      guard("grad_residuals" + tag, [&] {
        double worst = 0;
        for (double f : {0.1, 0.5, 0.9}) {
          const double a = f * theory::a_Delta(alpha, d);
          const auto g = theory::grad(alpha, a, d);
          if (!g.physical) {
            worst = kNaN;
            break;
          }
          const auto r = theory::grad_residuals(alpha, a, d, g.sol);
          for (double x : {r.b4, r.b5, r.b6, r.b7, r.b8, r.g_gamma})
            worst = std::max(worst, std::fabs(x));
        }
        add("grad_residuals" + tag, "max residual [B.4-B.8],[G.gamma]", worst, 0, 1e-9,
            "SPEC §4 equations at 0.1, 0.5, 0.9 a_Delta; double-precision solve");
      });
      guard("ns_gamma_zero" + tag, [&] {
        const auto ns = theory::ns_coefficients(alpha, d);
        const double a0 = std::sqrt(0.5 * d * ns.zeta / ns.eta);
        add("ns_gamma_zero" + tag, "gamma_NS(a: eta a^2 = d zeta/2)",
            theory::gamma_ns(alpha, a0, d), 0, 1e-12,
            "SPEC §3: gamma_NS vanishes where eta*_NS a^2 = (d/2) zeta*");
      });
    }
  guard("spec_values", [&] {
    add("spec_a_LTu_d3_a0.9", "a_LTu(0.9)", theory::a_LTu(0.9, 3), 0.3587, 5e-5,
        "SPEC §4 quotes 0.3587 (4 digits)");
    add("spec_a_Delta_d3_a0.9", "a_Delta(0.9)", theory::a_Delta(0.9, 3), 1.0209, 5e-5,
        "SPEC §4 quotes 1.0209 (4 digits)");
    const auto z = theory::grad_a0(0.9, 3);
    add("spec_eta_a0_d3_a0.9", "eta*(a->0)", z.eta, 1.228645, 5e-7, "SPEC §4 quotes 1.228645");
    add("spec_phi_a0_d3_a0.9", "phi*/a(a->0)", z.phi, 3.242375, 5e-7, "SPEC §4 quotes 3.242375");
  });
  return out;
}

// ---- output ---------------------------------------------------------------------------------

int exit_status(const ValidationReport& r) {
  const auto bad = [](const std::vector<Verdict>& v) {
    return std::any_of(v.begin(), v.end(),
                       [](const Verdict& x) { return x.outcome == Outcome::fail; });
  };
  if (bad(r.theory)) return 1;
  for (const auto& c : r.runs)
    if (bad(c.verdicts)) return 1;
  for (const auto& s : r.sweeps)
    if (bad(s.verdicts)) return 1;
  return 0;
}

namespace {
std::string short_outcome(Outcome o) {
  switch (o) {
    case Outcome::pass:
      return "pass";
    case Outcome::fail:
      return "FAIL";
    case Outcome::known_deviation:
      return "known-dev";
    case Outcome::skipped:
      return "skip";
  }
  return "?";
}
std::string class_of(const CaseRun& c) {
  if (!c.measured) return c.error.empty() && c.measure_error.empty() ? "-" : "error";
  return std::string(theory::class_name(c.measured->classification.cls));
}
struct Counts {
  int pass = 0, fail = 0, known = 0, skip = 0;
  void add(const std::vector<Verdict>& v) {
    for (const auto& x : v) {
      if (x.outcome == Outcome::pass) ++pass;
      if (x.outcome == Outcome::fail) ++fail;
      if (x.outcome == Outcome::known_deviation) ++known;
      if (x.outcome == Outcome::skipped) ++skip;
    }
  }
};
}  // namespace

std::string format_table(const ValidationReport& r) {
  std::ostringstream o;
  o << fmt::format("granval validate: preset {}, commit {}, {}; convention: {}\n", r.preset,
                   r.commit, r.date, r.convention);
  if (!r.theory.empty()) {
    Counts t;
    t.add(r.theory);
    o << fmt::format("theory checks: {} pass, {} fail\n", t.pass, t.fail);
  }
  o << fmt::format("{:<22} {:<7} {:<8} {:<8} {:<18} {:<20} {:<20} {:>6}  rules\n", "case", "method",
                   "expected", "measured", "a", "gamma", "Phi", "time");
  for (const auto& c : r.runs) {
    std::string rules;
    for (const auto& v : c.verdicts) rules += v.rule_id + "=" + short_outcome(v.outcome) + " ";
    const Measured* m = c.measured ? &*c.measured : nullptr;
    o << fmt::format("{:<22} {:<7} {:<8} {:<8} {:<18} {:<20} {:<20} {:>5.0f}s  {}\n", c.c.name,
                     c.method, c.c.expected_class.value_or("-"), class_of(c), m ? pm(m->a) : "-",
                     m ? pm(m->gamma) : "-", m ? pm(m->Phi) : "-", c.wall_s, rules);
  }
  for (const auto& s : r.sweeps) {
    std::string rules;
    for (const auto& v : s.verdicts) rules += v.rule_id + "=" + short_outcome(v.outcome) + " ";
    o << fmt::format("{:<22} {:<7} sweep over {} members: {}\n", s.sweep, s.method,
                     s.members.size(), rules);
  }
  Counts all;
  all.add(r.theory);
  for (const auto& c : r.runs) all.add(c.verdicts);
  for (const auto& s : r.sweeps) all.add(s.verdicts);
  const auto details = [&](const std::string& where, const std::vector<Verdict>& vs) {
    for (const auto& v : vs)
      if (v.outcome == Outcome::fail || v.outcome == Outcome::known_deviation)
        o << fmt::format("  {} {}: {}\n", v.outcome == Outcome::fail ? "FAIL" : "known-deviation",
                         where, v.message);
  };
  details("theory", r.theory);
  for (const auto& c : r.runs) {
    if (!c.error.empty()) o << fmt::format("  ERROR {}: {}\n", c.key(), c.error);
    if (!c.measure_error.empty())
      o << fmt::format("  note {}: measure failed ({}); only profile-level rules judged\n", c.key(),
                       c.measure_error);
    details(c.key(), c.verdicts);
  }
  for (const auto& s : r.sweeps) details(s.sweep + "." + s.method, s.verdicts);
  o << fmt::format("{} rules: {} pass, {} fail, {} known deviations, {} skipped; {:.0f} s; {}\n",
                   all.pass + all.fail + all.known + all.skip, all.pass, all.fail, all.known,
                   all.skip, r.wall_s, exit_status(r) == 0 ? "OK" : "FAILED");
  return o.str();
}

std::string markdown_report(const ValidationReport& r, const std::vector<std::string>& figures) {
  std::ostringstream o;
  o << "# granval validation report\n\n";
  o << fmt::format(
      "- preset: `{}`\n- command: `{}`\n- commit: `{}`\n- date: {}\n- convention: {}\n"
      "- wall time: {:.0f} s\n- status: **{}**\n\n",
      r.preset, r.command, r.commit, r.date, r.convention, r.wall_s,
      exit_status(r) == 0 ? "OK (no rule failed)" : "FAILED");
  o << "## Cases\n\n| case | method | N | blocks | class expected | class measured | a | γ | Φ | "
       "δT* | K | time (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.runs) {
    const Measured* m = c.measured ? &*c.measured : nullptr;
    const std::int64_t N = c.method == "dsmc"   ? c.c.dsmc.N
                           : c.method == "edmd" ? c.c.edmd.N
                                                : c.c.lammps.N;
    o << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0f} |\n",
                     c.c.name, c.method, N, c.c.sampling.blocks, c.c.expected_class.value_or("–"),
                     class_of(c), m ? pm(m->a) : "–", m ? pm(m->gamma) : "–", m ? pm(m->Phi) : "–",
                     m ? pm(m->dT) : "–", m ? pm(m->K) : "–", c.wall_s);
  }
  o << "\n## Transport coefficients (Grad convention)\n\n| case | method | η* | λ* | φ* | θ_x | "
       "θ_y "
       "|\n|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.runs) {
    if (!c.measured) continue;
    const Measured& m = *c.measured;
    o << fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", c.c.name, c.method, pm(m.eta),
                     pm(m.lambda), pm(m.phi), pm(m.theta_x), pm(m.theta_y));
  }
  const auto esc = [](std::string s) {
    for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2)
      s.replace(i, 1, "\\|");
    return s;
  };
  o << "\n## Rules\n\n| where | rule | kind | verdict | measured | reference | diff | allowed | "
       "message |\n|---|---|---|---|---|---|---|---|---|\n";
  const auto rows = [&](const std::string& where, const std::vector<Verdict>& vs) {
    for (const auto& v : vs)
      o << fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", where, v.rule_id, v.kind,
                       outcome_name(v.outcome), pm({v.measured, v.measured_err}),
                       pm({v.expected, v.expected_err}), num(v.diff), num(v.allowed),
                       esc(v.message));
  };
  for (const auto& c : r.runs) rows(c.key(), c.verdicts);
  for (const auto& s : r.sweeps) rows(s.sweep + "." + s.method, s.verdicts);
  rows("theory", r.theory);
  bool any_err = false;
  for (const auto& c : r.runs) any_err = any_err || !c.error.empty();
  if (any_err) {
    o << "\n## Errors\n\n";
    for (const auto& c : r.runs)
      if (!c.error.empty()) o << "- `" << c.key() << "`: " << esc(c.error) << "\n";
  }
  o << "\n## Figures\n\n";
  if (figures.empty())
    o << "No figures (python3 with h5py and matplotlib not available, or --no-figures); the "
         "tables above are the complete result. Data: `results.h5`.\n";
  for (const auto& f : figures) o << "![" << f << "](" << f << ")\n\n";
  return o.str();
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

// ---- results.h5 -----------------------------------------------------------------------------

namespace {

struct H {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H(hid_t i, herr_t (*c)(hid_t), const std::string& what) : id(i), close(c) {
    if (id < 0) throw std::runtime_error("results.h5: " + what + " failed");
  }
  H(const H&) = delete;
  H& operator=(const H&) = delete;
  ~H() {
    if (id >= 0) close(id);
  }
  operator hid_t() const { return id; }
};

void attr_str(hid_t obj, const char* name, const std::string& s) {
  H type(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  H space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  H a(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
      std::string("attribute ") + name);
  const char* p = s.c_str();
  H5Awrite(a, type, &p);
}
void attr_num(hid_t obj, const char* name, double x) {
  H space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  H a(H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
      std::string("attribute ") + name);
  H5Awrite(a, H5T_NATIVE_DOUBLE, &x);
}
void dset(hid_t parent, const std::string& name, const std::vector<double>& v,
          std::vector<hsize_t> dims = {}) {
  if (dims.empty()) dims = {v.size()};
  H space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
          "H5Screate_simple");
  H d(H5Dcreate2(parent, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT,
                 H5P_DEFAULT),
      H5Dclose, "dataset " + name);
  if (!v.empty()) H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
}
void dset_str(hid_t parent, const std::string& name, const std::vector<std::string>& v) {
  H type(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const hsize_t n = v.size();
  H space(H5Screate_simple(1, &n, nullptr), H5Sclose, "H5Screate_simple");
  H d(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, "dataset " + name);
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  if (!p.empty()) H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data());
}
H group(hid_t parent, const std::string& name) {
  return H(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
           "group " + name);
}

void write_verdicts(hid_t g, const std::vector<Verdict>& vs) {
  std::vector<std::string> id, q, ref, kind, outc, msg, src;
  std::vector<double> m, me, e, ee, diff, allowed;
  for (const auto& v : vs) {
    id.push_back(v.rule_id), q.push_back(v.quantity), ref.push_back(v.reference);
    kind.push_back(v.kind), outc.push_back(std::string(outcome_name(v.outcome)));
    msg.push_back(v.message), src.push_back(v.source);
    m.push_back(v.measured), me.push_back(v.measured_err), e.push_back(v.expected);
    ee.push_back(v.expected_err), diff.push_back(v.diff), allowed.push_back(v.allowed);
  }
  H vg = group(g, "verdicts");
  dset_str(vg, "rule_id", id);
  dset_str(vg, "quantity", q);
  dset_str(vg, "reference", ref);
  dset_str(vg, "kind", kind);
  dset_str(vg, "outcome", outc);
  dset_str(vg, "message", msg);
  dset_str(vg, "source", src);
  dset(vg, "measured", m);
  dset(vg, "measured_err", me);
  dset(vg, "expected", e);
  dset(vg, "expected_err", ee);
  dset(vg, "diff", diff);
  dset(vg, "allowed", allowed);
}

const char* kQuantities[] = {"a",   "gamma",  "Phi",     "K",       "dT", "p",
                             "eta", "lambda", "theta_x", "theta_y", "phi"};

// Theory lines for the figures, Grad convention (NS lines converted, SPEC §2).
void write_theory(hid_t root, const std::set<std::pair<int, double>>& systems) {
  H tg = group(root, "theory");
  attr_str(tg, "convention",
           "grad (c_eta = 1, c_lambda/c_eta = 1); NS lines converted: a_G = a_NS/c_eta, gamma_G = "
           "gamma_NS/c_eta^2, eta_G = c_eta eta_NS, lambda_G = c_lambda lambda_NS (SPEC §2)");
  for (const auto& [d, alpha] : systems) {
    H g = group(tg, fmt::format("d{}_alpha{}", d, alpha));
    attr_num(g, "alpha", alpha);
    attr_num(g, "d", d);
    attr_num(g, "a_LTu", theory::a_LTu(alpha, d));
    attr_num(g, "a_Delta", theory::a_Delta(alpha, d));
    attr_num(g, "dT_LTy_max", theory::dT_LTy_max(alpha, d));
    const double amax = 0.98 * theory::a_Delta(alpha, d);
    const int n = 120;
    std::vector<double> a, gam, eta, lam, tx, ty, phi, gns, etans, lamns, dtlty;
    const auto ns = theory::ns_coefficients(alpha, d);
    const double ce = d == 3 ? 1.016 : 1.022, cl = d == 3 ? 1.025 : 1.029;
    for (int i = 0; i <= n; ++i) {
      const double x = amax * i / n;
      const auto gr = theory::grad(alpha, x, d);
      a.push_back(x);
      gam.push_back(gr.physical ? gr.sol.gamma : kNaN);
      eta.push_back(gr.physical ? gr.sol.eta : kNaN);
      lam.push_back(gr.physical ? gr.sol.lambda : kNaN);
      tx.push_back(gr.physical ? gr.sol.theta_x : kNaN);
      ty.push_back(gr.physical ? gr.sol.theta_y : kNaN);
      phi.push_back(gr.physical ? gr.sol.phi : kNaN);
      gns.push_back(theory::gamma_ns(alpha, x * ce, d) / (ce * ce));
      etans.push_back(ce * ns.eta);
      lamns.push_back(cl * ns.lambda);
      dtlty.push_back(gr.physical && gr.sol.gamma < 0 ? 2 * std::sqrt(-gr.sol.gamma) : kNaN);
    }
    dset(g, "a", a);
    dset(g, "gamma_grad", gam);
    dset(g, "eta_grad", eta);
    dset(g, "lambda_grad", lam);
    dset(g, "theta_x_grad", tx);
    dset(g, "theta_y_grad", ty);
    dset(g, "phi_grad", phi);
    dset(g, "gamma_ns", gns);
    dset(g, "eta_ns", etans);
    dset(g, "lambda_ns", lamns);
    dset(g, "dT_LTy", dtlty);
  }
  // a_LTy² vs α at fixed δT* (SPEC §4 inverse), d = 3.
  H ag = group(tg, "a_LTy_vs_alpha");
  std::vector<double> al;
  for (int i = 0; i <= 100; ++i) al.push_back(0.5 + 0.5 * i / 100.0);
  dset(ag, "alpha", al);
  for (double dT : {0.05, 0.1, 0.15, 0.2}) {
    std::vector<double> v;
    for (double x : al) {
      std::optional<double> r;
      try {
        r = x < 1.0 ? theory::a_LTy(x, dT, 3) : std::nullopt;
      } catch (const std::exception&) {
      }
      v.push_back(r ? *r * *r : kNaN);
    }
    dset(ag, fmt::format("a2_dT{}", dT), v);
  }
}

}  // namespace

void write_results_h5(const std::string& path, const ValidationReport& r) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  {
    H f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, "create " + tmp);
    attr_str(f, "schema", "granval.results/1");
    attr_str(f, "preset", r.preset);
    attr_str(f, "command", r.command);
    attr_str(f, "commit", r.commit);
    attr_str(f, "date", r.date);
    attr_str(f, "convention", r.convention);
    attr_num(f, "status", exit_status(r));
    std::set<std::pair<int, double>> systems = {{3, 0.9}, {3, 0.7}};
    H runs = group(f, "runs");
    for (const auto& c : r.runs) {
      systems.insert({c.c.physics.d, c.c.physics.alpha});
      H g = group(runs, c.key());
      attr_str(g, "case", c.c.name);
      attr_str(g, "method", c.method);
      attr_str(g, "error", c.error);
      attr_str(g, "expected_class", c.c.expected_class.value_or(""));
      attr_num(g, "seed", static_cast<double>(c.seed));
      attr_num(g, "alpha", c.c.physics.alpha);
      attr_num(g, "T_ratio", c.c.physics.T_ratio);
      attr_num(g, "dU", c.c.physics.dU);
      attr_num(g, "d", c.c.physics.d);
      attr_num(g, "wall_s", c.wall_s);
      if (c.measured) {
        const Measured& m = *c.measured;
        H mg = group(g, "measured");
        attr_str(mg, "class", std::string(theory::class_name(m.classification.cls)));
        attr_str(mg, "class_reason", m.classification.reason);
        attr_num(mg, "class_confidence", m.classification.confidence);
        attr_str(mg, "convention", m.convention);
        for (const char* q : kQuantities) {
          const Value v = measured_quantity(m, q);
          dset(mg, q, {v.value, v.err});  // [value, standard error]
        }
        dset(mg, "T_lo", {m.walls.T_lo.value, m.walls.T_lo.err});
        dset(mg, "T_hi", {m.walls.T_hi.value, m.walls.T_hi.err});
      }
      if (c.profiles) {
        const auto& p = *c.profiles;
        H pg = group(g, "profiles");
        dset(pg, "y_edges", p.y_edges);
        for (int k = 0; k < sim::kFieldCount; ++k)
          dset(pg, std::string(sim::field_name(static_cast<sim::Field>(k))), p.data[k],
               {static_cast<hsize_t>(p.n_blocks), static_cast<hsize_t>(p.n_layers)});
        std::vector<double> bulk;
        for (int l : harness_bulk_layers(p)) bulk.push_back(l);
        dset(pg, "bulk_layers", bulk);
      }
      write_verdicts(g, c.verdicts);
    }
    H sw = group(f, "sweeps");
    for (const auto& s : r.sweeps) {
      H g = group(sw, s.sweep + "." + s.method);
      dset_str(g, "members", s.members);
      write_verdicts(g, s.verdicts);
    }
    H th = group(f, "theory_checks");
    write_verdicts(th, r.theory);
    write_theory(f, systems);
    H5Fflush(f, H5F_SCOPE_GLOBAL);
  }
  std::filesystem::rename(tmp, path);
}

// ---- baselines ------------------------------------------------------------------------------

std::string baseline_path(const std::string& dir, const std::string& case_name,
                          const std::string& method) {
  return (std::filesystem::path(dir) / (case_name + "." + method + ".json")).string();
}

nlohmann::json make_baseline(const CaseRun& run, const std::string& preset,
                             const std::string& command, const std::string& commit,
                             const std::string& date) {
  if (!run.measured && !run.profiles)
    throw std::invalid_argument(run.key() + ": no result to record");
  nlohmann::json j;
  j["case"] = run.c.name;
  j["method"] = run.method;
  j["preset"] = preset;
  j["commit"] = commit;
  j["date"] = date;
  j["command"] = command;
  j["seed"] = run.seed;
  j["convention"] = run.measured ? run.measured->convention : std::string(kConvention);
  const std::int64_t N = run.method == "dsmc"   ? run.c.dsmc.N
                         : run.method == "edmd" ? run.c.edmd.N
                                                : run.c.lammps.N;
  j["settings"] = {{"N", N},
                   {"layers", run.c.sampling.layers},
                   {"blocks", run.c.sampling.blocks},
                   {"block_time", run.c.sampling.block_time},
                   {"warmup_min", run.c.sampling.warmup_min},
                   {"warmup_max", run.c.sampling.warmup_max},
                   {"alpha", run.c.physics.alpha},
                   {"T_ratio", run.c.physics.T_ratio},
                   {"dU", run.c.physics.dU},
                   {"h", run.c.physics.h}};
  nlohmann::json res;
  const auto put = [&](const std::string& q, const Value& v) {
    res[q] = {{"value", std::isfinite(v.value) ? nlohmann::json(v.value) : nlohmann::json()},
              {"err", std::isfinite(v.err) ? nlohmann::json(v.err) : nlohmann::json()}};
  };
  if (run.measured)
    for (const char* q : kQuantities) put(q, measured_quantity(*run.measured, q));
  if (run.profiles)
    for (const char* q : {"p_uniform", "Pyy_uniform", "T_uniform", "u_uniform", "haff_zeta"}) {
      bool used = false;
      for (const auto& r : run.c.rules) used = used || r.quantity == q;
      if (!used) continue;
      try {
        put(q, harness_quantity(*run.profiles, q).v);
      } catch (const std::exception&) {
      }
    }
  if (run.measured)
    res["class"] = std::string(theory::class_name(run.measured->classification.cls));
  j["result"] = res;
  return j;
}

std::optional<nlohmann::json> read_baseline(const std::string& dir, const std::string& case_name,
                                            const std::string& method) {
  const std::string p = baseline_path(dir, case_name, method);
  if (!std::filesystem::exists(p)) return std::nullopt;
  std::ifstream in(p);
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(p + ": unreadable baseline: " + e.what());
  }
}

void write_baseline(const std::string& dir, const nlohmann::json& b) {
  std::filesystem::create_directories(dir);
  write_file_atomic(
      baseline_path(dir, b.at("case").get<std::string>(), b.at("method").get<std::string>()),
      b.dump(2) + "\n");
}

}  // namespace granval::validation
