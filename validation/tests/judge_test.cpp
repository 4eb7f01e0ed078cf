// Unit tests of validation::judge: every reference (comparator) and every rule kind has a case
// that must fail as well as one that passes (STYLE §6).
#include "granval/validation/judge.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "granval/theory/coefficients.hpp"

namespace gv = granval::validation;
namespace th = granval::theory;
using granval::cases::Rule;
using th::FlowClass;

namespace {

gv::Measured sample() {
  gv::Measured m;
  m.case_name = "unit";
  m.method = "dsmc";
  m.d = 3;
  m.alpha = 0.9;
  m.a = {0.30, 0.001};
  m.gamma = {-0.02, 0.001};
  m.Phi = {0.01, 0.001};
  m.eta = {1.0, 0.01};
  m.lambda = {1.1, 0.01};
  m.theta_x = {1.1, 0.01};
  m.theta_y = {0.9, 0.01};
  m.phi = {1.0, 0.01};
  m.K = {1.0, 0.01};
  m.p_uniformity = {0.002, 0.001};
  m.classification.cls = FlowClass::CTy;
  m.classification.gamma_sign = -1;
  m.classification.Phi_sign = 1;
  m.classification.reason = "γ < 0; Φ > 0";
  return m;
}

Rule rule(std::string q, std::string ref, double n_sigma = 2.0) {
  Rule r;
  r.id = q + "_vs_" + ref;
  r.quantity = std::move(q);
  r.reference = std::move(ref);
  r.kind = "statistical";
  r.n_sigma = n_sigma;
  r.source = "unit-test source";
  return r;
}

gv::Verdict one(const gv::Measured& m, const Rule& r, const gv::JudgeContext& ctx = {}) {
  const auto v = gv::judge(m, {r}, ctx);
  EXPECT_EQ(v.size(), 1u);
  return v.at(0);
}

}  // namespace

TEST(Judge, ExactAllowedIsNSigmaPlusAbsPlusRel) {
  // allowed = n_sigma·σ + tol_abs + tol_rel·|ref| (σ = 0.01 for η here, reference error 0):
  // diff 0.015 passes at 2σ (0.02); diff 0.03 fails, passes with tol_abs 0.02 or tol_rel 0.02
  // (0.02 + 0.0206); a miss with known_deviation is reported as known-deviation.
  const auto m = sample();
  Rule r = rule("eta", "exact");
  r.value = 1.015;
  EXPECT_EQ(one(m, r).outcome, gv::Outcome::pass);
  EXPECT_NEAR(one(m, r).allowed, 0.02, 1e-12);
  r.value = 1.03;
  const auto f = one(m, r);
  EXPECT_EQ(f.outcome, gv::Outcome::fail);
  // The message names quantity, measured ± err, reference, diff, tolerance and source.
  for (const char* s : {"eta", "1 ± 0.01", "exact 1.03", "diff -0.03", "allowed 0.02",
                        "unit-test source", "statistical", "fail"})
    EXPECT_NE(f.message.find(s), std::string::npos) << s << " not in: " << f.message;
  Rule ra = r;
  ra.tol_abs = 0.02;
  EXPECT_EQ(one(m, ra).outcome, gv::Outcome::pass);
  Rule rr = r;
  rr.tol_rel = 0.02;
  EXPECT_EQ(one(m, rr).outcome, gv::Outcome::pass);
  Rule rk = r;
  rk.known_deviation = true;
  EXPECT_EQ(one(m, rk).outcome, gv::Outcome::known_deviation);
  EXPECT_EQ(gv::outcome_name(gv::Outcome::known_deviation), "known-deviation");
}

TEST(Judge, EveryRuleKindCanFail) {
  // The kind is carried into the verdict and its message; a miss fails whatever the kind.
  const auto m = sample();
  for (const char* kind : {"statistical", "discretization", "regression", "theory-limitation"}) {
    Rule r = rule("theta_x", "exact");
    r.kind = kind;
    r.value = 1.2;  // 10σ away
    const auto v = one(m, r);
    EXPECT_EQ(v.outcome, gv::Outcome::fail) << kind;
    EXPECT_EQ(v.kind, kind);
    EXPECT_NE(v.message.find(kind), std::string::npos) << v.message;
    r.value = 1.1;
    EXPECT_EQ(one(m, r).outcome, gv::Outcome::pass) << kind;
  }
}

TEST(Judge, GradAtMeasuredA) {
  // Reference "grad": theory::grad(α, a_measured, d). A measured γ equal to Grad's passes; 10σ
  // off fails; at a beyond a_Δ (SPEC §4: Grad unphysical) the rule is skipped with the reason.
  auto m = sample();
  const auto g = th::grad(0.9, 0.30, 3);
  ASSERT_TRUE(g.physical);
  m.gamma = {g.sol.gamma, 0.001};
  EXPECT_EQ(one(m, rule("gamma", "grad")).outcome, gv::Outcome::pass);
  EXPECT_GT(one(m, rule("gamma", "grad")).expected_err, 0.0) << "σ_a must propagate";
  m.gamma.value = g.sol.gamma + 0.01;
  EXPECT_EQ(one(m, rule("gamma", "grad")).outcome, gv::Outcome::fail);
  m.eta = {g.sol.eta * 1.05, 0.001};
  EXPECT_EQ(one(m, rule("eta", "grad")).outcome, gv::Outcome::fail);
  m.a = {1.5, 0.001};
  const auto s = one(m, rule("gamma", "grad"));
  EXPECT_EQ(s.outcome, gv::Outcome::skipped);
  EXPECT_NE(s.message.find("physical range"), std::string::npos) << s.message;
}

TEST(Judge, NsConventionRescalingIsApplied) {
  // Reference "ns": the measurement (Grad convention, c_η = 1) is rescaled to NS's (SPEC §2:
  // η* ∝ 1/c_η, γ ∝ c_η², a ∝ c_η) before comparison. A Grad-convention η* = c_η·η*_NS must
  // pass with a tolerance (0.1%) far below the 1.6% convention factor, and the unrescaled
  // η*_NS must fail; likewise γ = γ_NS(α, c_η a)/c_η².
  auto m = sample();
  const double ce = gv::c_eta(3);
  const auto ns = th::ns_coefficients(0.9, 3);
  m.eta = {ns.eta * ce, 0.0};
  Rule r = rule("eta", "ns");
  r.tol_rel = 1e-3;
  const auto v = one(m, r);
  EXPECT_EQ(v.outcome, gv::Outcome::pass) << v.message;
  EXPECT_NE(v.message.find("NS convention"), std::string::npos) << v.message;
  m.eta = {ns.eta, 0.0};
  EXPECT_EQ(one(m, r).outcome, gv::Outcome::fail);
  m.a = {0.3, 0.0};
  m.gamma = {th::gamma_ns(0.9, ce * 0.3, 3) / (ce * ce), 0.0};
  Rule rg = rule("gamma", "ns");
  rg.tol_abs = 1e-6;
  EXPECT_EQ(one(m, rg).outcome, gv::Outcome::pass) << one(m, rg).message;
  m.gamma = {th::gamma_ns(0.9, 0.3, 3), 0.0};
  EXPECT_EQ(one(m, rg).outcome, gv::Outcome::fail);
}

TEST(Judge, ExpectedClassAndSigns) {
  // Reference "expected": the case's class, and the signs of γ, Φ that class implies (SPEC §5).
  const auto m = sample();  // CTy: γ < 0, Φ > 0
  gv::JudgeContext ctx;
  ctx.expected_class = "CTy";
  EXPECT_EQ(one(m, rule("class", "expected"), ctx).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, rule("gamma_sign", "expected"), ctx).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, rule("Phi_sign", "expected"), ctx).outcome, gv::Outcome::pass);
  ctx.expected_class = "LTy";
  const auto f = one(m, rule("class", "expected"), ctx);
  EXPECT_EQ(f.outcome, gv::Outcome::fail);
  EXPECT_NE(f.message.find("CTy vs expected LTy"), std::string::npos) << f.message;
  EXPECT_EQ(one(m, rule("Phi_sign", "expected"), ctx).outcome, gv::Outcome::fail);
  EXPECT_EQ(one(m, rule("gamma_sign", "expected"), ctx).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, rule("class", "expected"), {}).outcome, gv::Outcome::skipped);
  // Sign against theory: Grad's γ(0.9, 0.3) < 0 agrees; at a = 0.5 > a_LTu it is > 0.
  EXPECT_EQ(one(m, rule("gamma_sign", "grad")).outcome, gv::Outcome::pass);
  auto m2 = m;
  m2.a = {0.5, 0.001};
  EXPECT_EQ(one(m2, rule("gamma_sign", "grad")).outcome, gv::Outcome::fail);
}

TEST(Judge, BaselineWithinCombinedError) {
  // Reference "baseline": |diff| <= n_sigma·sqrt(σ² + σ_base²): with σ = σ_base = 0.01 the 2σ
  // allowance is 0.0283; diff 0.025 passes, 0.035 fails; a different class fails; no
  // baseline skips.
  auto m = sample();
  gv::JudgeContext ctx;
  ctx.baseline = sample();
  m.eta = {1.025, 0.01};
  EXPECT_EQ(one(m, rule("eta", "baseline"), ctx).outcome, gv::Outcome::pass);
  EXPECT_NEAR(one(m, rule("eta", "baseline"), ctx).allowed, 2 * std::sqrt(2.0) * 0.01, 1e-12);
  m.eta = {1.035, 0.01};
  EXPECT_EQ(one(m, rule("eta", "baseline"), ctx).outcome, gv::Outcome::fail);
  m.classification.cls = FlowClass::LTy;
  EXPECT_EQ(one(m, rule("class", "baseline"), ctx).outcome, gv::Outcome::fail);
  EXPECT_EQ(one(m, rule("eta", "baseline")).outcome, gv::Outcome::skipped);
}

TEST(Judge, CrossCheckAgainstAnotherMethod) {
  // Reference "dsmc" (a method): the same case measured by that method in this validation
  // (ctx.peers), numbers within the combined error of both, like a baseline. Signs and class
  // are compared only where both runs' signs are significant; an absent peer skips.
  auto m = sample();
  m.method = "edmd";
  gv::JudgeContext ctx;
  ctx.peers.emplace("dsmc", sample());
  Rule r = rule("a", "dsmc");
  r.methods = {"edmd"};
  m.a = {0.3035, 0.001};  // allowed 2·sqrt(2)·0.001 = 0.00283
  EXPECT_EQ(one(m, r, ctx).outcome, gv::Outcome::fail);
  r.tol_rel = 0.02;  // + 0.02·0.30 = 0.006
  EXPECT_EQ(one(m, r, ctx).outcome, gv::Outcome::pass);
  EXPECT_NEAR(one(m, r, ctx).allowed, 2 * std::sqrt(2.0) * 0.001 + 0.006, 1e-12);
  EXPECT_EQ(one(m, r).outcome, gv::Outcome::skipped) << "no dsmc run";

  Rule g = rule("gamma_sign", "dsmc");
  g.methods = {"edmd"};
  Rule c = rule("class", "dsmc");
  c.methods = {"edmd"};
  EXPECT_EQ(one(m, g, ctx).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, c, ctx).outcome, gv::Outcome::pass);
  m.classification.gamma_sign = 1;
  m.classification.cls = FlowClass::XTu;
  m.classification.Phi_sign = -1;
  EXPECT_EQ(one(m, g, ctx).outcome, gv::Outcome::fail);
  EXPECT_EQ(one(m, c, ctx).outcome, gv::Outcome::fail);
  m.classification.gamma_sign = 0;  // γ not significant in edmd: nothing to compare
  m.classification.cls = FlowClass::LTu;
  EXPECT_EQ(one(m, g, ctx).outcome, gv::Outcome::skipped);
  EXPECT_EQ(one(m, c, ctx).outcome, gv::Outcome::skipped);
  m.classification.gamma_sign = -1;  // γ agrees, Φ differs but is not significant in dsmc
  m.classification.cls = FlowClass::CTu_XTy;
  ctx.peers["dsmc"].classification.Phi_sign = 0;
  EXPECT_EQ(one(m, g, ctx).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, c, ctx).outcome, gv::Outcome::skipped);
}

TEST(Judge, MethodFilterAndNaN) {
  // A rule restricted to other methods is skipped; a NaN measurement is a miss, not a pass.
  auto m = sample();
  Rule r = rule("eta", "exact");
  r.value = 1.0;
  r.methods = {"edmd"};
  EXPECT_EQ(one(m, r).outcome, gv::Outcome::skipped);
  r.methods = {"dsmc"};
  EXPECT_EQ(one(m, r).outcome, gv::Outcome::pass);
  m.eta = {std::numeric_limits<double>::quiet_NaN(), 0.01};
  EXPECT_EQ(one(m, r).outcome, gv::Outcome::fail);
}

TEST(Judge, BadRuleThrowsNamingRule) {
  // Unknown quantity or reference, a quantity without that reference and "exact" without a
  // value are errors naming the rule (tested by message).
  const auto m = sample();
  auto msg = [&](const Rule& r) {
    try {
      gv::judge(m, {r}, {});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg(rule("etaa", "grad")).find("unknown quantity \"etaa\""), std::string::npos);
  EXPECT_NE(msg(rule("eta", "seed")).find("unknown reference \"seed\""), std::string::npos);
  EXPECT_NE(msg(rule("K", "grad")).find("no Grad prediction for quantity \"K\""),
            std::string::npos);
  EXPECT_NE(
      msg(rule("eta", "exact")).find("rule \"eta_vs_exact\": reference \"exact\" needs a value"),
      std::string::npos)
      << msg(rule("eta", "exact"));
}
