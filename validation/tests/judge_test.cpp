// Unit tests of the one comparator and of validation::judge: every reference and every rule
// kind has a case that must fail as well as one that passes (STYLE §6); a NaN never passes;
// a tracked known deviation fails when the deviation changes.
#include "granval/validation/judge.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "granval/theory/coefficients.hpp"

namespace gv = granval::validation;
namespace gc = granval::cases;
namespace th = granval::theory;
using gc::Quantity;
using gc::Reference;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A CTy measurement (γ < 0, Φ > 0, both significant) at α = 0.9, a = 0.3.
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
  return m;
}

gv::Measurement of(const gv::Measured& m) {
  gv::Measurement x;
  x.method = m.method;
  x.d = m.d;
  x.alpha = m.alpha;
  x.measured = m;
  return x;
}

gc::Rule rule(Quantity q, Reference ref, double n_sigma = 2.0) {
  gc::Rule r;
  r.id = std::string(gc::name(q)) + "_vs_" + std::string(gc::name(ref));
  r.quantity = q;
  r.reference = ref;
  r.tol.n_sigma = n_sigma;
  r.tol.source = "unit-test source";
  return r;
}

gv::Verdict one(const gv::Measured& m, const gc::Rule& r, const gv::JudgeContext& ctx = {},
                gc::Method method = gc::Method::dsmc) {
  const auto v = gv::judge(of(m), method, {r}, ctx);
  EXPECT_EQ(v.size(), 1u);
  return v.at(0);
}

}  // namespace

TEST(Compare, AllowedIsNSigmaPlusAbsPlusRel) {
  // allowed = n_sigma·sqrt(σ_m² + σ_r²) + abs + rel·|ref|; each part must matter, a miss is a
  // failure or (known_deviation) a known deviation; the message names the numbers.
  gv::Check c{"x", "gamma", "grad", {gc::ToleranceKind::statistical, 2.0, 0.01, 0.1, "src"}};
  gv::Comparand k;
  k.measured = {11.1, 3};
  k.reference = {1.0, 4};  // errors combine to 5: allowed 2·5 + 0.01 + 0.1 = 10.11
  auto v = gv::compare(c, gv::Mode::band, k);
  EXPECT_DOUBLE_EQ(v.allowed, 10.11);
  EXPECT_EQ(v.outcome, gv::Outcome::pass);
  k.measured.value = 11.2;
  v = gv::compare(c, gv::Mode::band, k);
  EXPECT_EQ(v.outcome, gv::Outcome::fail);
  for (const char* s : {"gamma = 11.2 ± 3", "vs grad 1 ± 4", "diff +10.2", "allowed 10.1", "fail"})
    EXPECT_NE(v.message.find(s), std::string::npos) << s << " not in: " << v.message;
  EXPECT_EQ(v.source, "src") << "the source travels with the verdict, for the legend";
  c.known_deviation = true;
  EXPECT_EQ(gv::compare(c, gv::Mode::band, k).outcome, gv::Outcome::known_deviation);
  c.known_deviation = false;
  c.report_only = true;
  EXPECT_EQ(gv::compare(c, gv::Mode::band, k).outcome, gv::Outcome::known_deviation);
}

TEST(Compare, NonFiniteIsAFailureNeverAPassOrAKnownDeviation) {
  // Issue 11, item 2 (one comparator, one answer): a NaN or Inf value, or a NaN error where the
  // band needs it, is a failure with a message even for a known-deviation rule.
  gv::Check c{"x", "eta", "grad", {gc::ToleranceKind::theory_limitation, 2.0, 0.0, 0.5, "s"}};
  c.known_deviation = true;
  for (const auto& [m, r] : {std::pair<gv::Value, gv::Value>{{kNaN, 0.1}, {1.0, 0.0}},
                             {{1.0, 0.1}, {INFINITY, 0.0}},
                             {{1.0, kNaN}, {1.0, 0.0}}}) {
    gv::Comparand k;
    k.measured = m;
    k.reference = r;
    const auto v = gv::compare(c, gv::Mode::band, k);
    EXPECT_EQ(v.outcome, gv::Outcome::fail) << v.message;
    EXPECT_NE(v.message.find("undetermined"), std::string::npos) << v.message;
  }
  // Without an n_sigma part no error is needed.
  c.tol.n_sigma = 0;
  gv::Comparand k;
  k.measured = {1.2, kNaN};
  k.reference = {1.0, 0.0};
  EXPECT_EQ(gv::compare(c, gv::Mode::band, k).outcome, gv::Outcome::pass);
}

TEST(Compare, TrackedKnownDeviationFailsWhenItChanges) {
  // A known deviation recorded in the baseline (diff −0.08 ± 0.002): the same deviation is a
  // known deviation, one that moved by 5σ is a failure, naming both.
  gv::Check c{
      "eta_vs_grad", "eta", "grad", {gc::ToleranceKind::theory_limitation, 2.0, 0.0, 0.05, "s"}};
  c.known_deviation = true;
  gv::Comparand k;
  k.reference = {1.0, 0.0};
  k.measured = {0.921, 0.002};
  const gv::Value rec{-0.08, 0.002};
  auto v = gv::compare(c, gv::Mode::band, k, rec);
  EXPECT_EQ(v.outcome, gv::Outcome::known_deviation) << v.message;
  EXPECT_NE(v.message.find("matches the recorded"), std::string::npos) << v.message;
  k.measured = {0.934, 0.002};  // diff −0.066: 14e-3 off, band 3·sqrt(2)·0.002 = 8.5e-3
  v = gv::compare(c, gv::Mode::band, k, rec);
  EXPECT_EQ(v.outcome, gv::Outcome::fail) << v.message;
  EXPECT_NE(v.message.find("differs from the recorded"), std::string::npos) << v.message;
  // Inside the theory band the rule passes whatever was recorded.
  k.measured = {0.97, 0.002};
  EXPECT_EQ(gv::compare(c, gv::Mode::band, k, rec).outcome, gv::Outcome::pass);
}

TEST(Compare, NegativeSlopeAndEquality) {
  // Mode::negative passes a slope below −n_sigma·σ; Mode::equal compares codes.
  gv::Check c{"t", "eta_trend", "sign", {gc::ToleranceKind::statistical, 2.0, 0, 0, "s"}};
  gv::Comparand k;
  k.measured = {-0.5, 0.2};
  EXPECT_EQ(gv::compare(c, gv::Mode::negative, k).outcome, gv::Outcome::pass);
  k.measured = {-0.3, 0.2};
  EXPECT_EQ(gv::compare(c, gv::Mode::negative, k).outcome, gv::Outcome::fail);
  k.measured = {1, 0};
  k.reference = {2, 0};
  EXPECT_EQ(gv::compare(c, gv::Mode::equal, k).outcome, gv::Outcome::fail);
  k.reference = {1, 0};
  EXPECT_EQ(gv::compare(c, gv::Mode::equal, k).outcome, gv::Outcome::pass);
}

TEST(Judge, ExactValueAndEveryKindCanFail) {
  // reference "exact" with the rule's value; the kind is carried into the verdict; a miss fails
  // whatever the kind.
  const auto m = sample();
  for (gc::ToleranceKind kind :
       {gc::ToleranceKind::statistical, gc::ToleranceKind::discretization,
        gc::ToleranceKind::regression, gc::ToleranceKind::theory_limitation}) {
    gc::Rule r = rule(Quantity::theta_x, Reference::exact);
    r.tol.kind = kind;
    r.value = 1.2;  // 10σ away
    const auto v = one(m, r);
    EXPECT_EQ(v.outcome, gv::Outcome::fail) << gc::name(kind);
    EXPECT_EQ(v.kind, gc::name(kind));
    r.value = 1.1;
    EXPECT_EQ(one(m, r).outcome, gv::Outcome::pass) << gc::name(kind);
  }
}

TEST(Judge, GradAtMeasuredA) {
  // Reference "grad": theory::grad(α, a_measured, d). A measured γ equal to Grad's passes; 10σ
  // off fails; at a beyond a_Δ (SPEC §4: Grad unphysical) the rule is skipped with the reason.
  auto m = sample();
  const auto g = th::grad(0.9, 0.30, 3);
  ASSERT_TRUE(g.physical);
  m.gamma = {g.sol.gamma, 0.001};
  EXPECT_EQ(one(m, rule(Quantity::gamma, Reference::grad)).outcome, gv::Outcome::pass);
  EXPECT_GT(one(m, rule(Quantity::gamma, Reference::grad)).expected_err, 0.0)
      << "σ_a must propagate";
  m.gamma.value = g.sol.gamma + 0.01;
  EXPECT_EQ(one(m, rule(Quantity::gamma, Reference::grad)).outcome, gv::Outcome::fail);
  m.eta = {g.sol.eta * 1.05, 0.001};
  EXPECT_EQ(one(m, rule(Quantity::eta, Reference::grad)).outcome, gv::Outcome::fail);
  m.a = {1.5, 0.001};
  const auto s = one(m, rule(Quantity::gamma, Reference::grad));
  EXPECT_EQ(s.outcome, gv::Outcome::skipped);
  EXPECT_NE(s.message.find("physical range"), std::string::npos) << s.message;
}

TEST(Judge, ExtrapolatedValuesAgainstTheory) {
  // With JudgeContext::bias, theory is compared with the measured value less its bias, at the
  // extrapolated a, the bias's error in the band: an η* 5% above Grad that is all bias passes,
  // the same η* without the bias fails; a baseline comparison is not extrapolated.
  auto m = sample();
  const auto g = th::grad(0.9, 0.29, 3);
  ASSERT_TRUE(g.physical);
  m.eta = {g.sol.eta * 1.05, 0.001};
  gv::JudgeContext ctx;
  ctx.bias[Quantity::eta] = {g.sol.eta * 0.05, 0.002};
  ctx.bias[Quantity::a] = {0.01, 0.0};  // measured a 0.30 → extrapolated 0.29
  const auto v = one(m, rule(Quantity::eta, Reference::grad), ctx);
  EXPECT_EQ(v.outcome, gv::Outcome::pass) << v.message;
  EXPECT_NEAR(v.measured, g.sol.eta, 1e-12);
  EXPECT_NEAR(v.measured_err, std::hypot(0.001, 0.002), 1e-12);
  EXPECT_NE(v.message.find("extrapolated (trade model)"), std::string::npos) << v.message;
  ctx.bias.erase(Quantity::eta);
  EXPECT_EQ(one(m, rule(Quantity::eta, Reference::grad), ctx).outcome, gv::Outcome::fail);
  EXPECT_EQ(one(m, rule(Quantity::eta, Reference::grad)).outcome, gv::Outcome::fail);
}

TEST(Judge, TrackedDeviationComparedBeforeTheExtrapolation) {
  // A known deviation recorded by an extrapolated run keeps what its extrapolation added (the
  // shift). A later run judged with another trade model is compared raw against raw: the same
  // raw η matches although its extrapolated deviation moved by 0.01 (7σ of the 3σ band
  // 3·sqrt(2)·0.001); a raw η moved by 0.01 fails. A baseline without a shift (before
  // 2026-12-22) is compared extrapolated against extrapolated, as before.
  auto m = sample();  // a = 0.30
  const auto g = th::grad(0.9, 0.30, 3);
  ASSERT_TRUE(g.physical);
  m.eta = {g.sol.eta * 0.9, 0.001};  // 10% under Grad: a known deviation
  gc::Rule kd = rule(Quantity::eta, Reference::grad);
  kd.id = "eta_vs_grad";
  kd.known_deviation = true;
  gv::JudgeContext ctx;
  ctx.bias[Quantity::eta] = {0.01, 0.0};
  const auto then = one(m, kd, ctx);
  ASSERT_TRUE(then.shift);
  EXPECT_NEAR(*then.shift, -0.01, 1e-12);
  gv::Baseline b;
  b.deviations[kd.id] = {then.diff, std::hypot(then.measured_err, then.expected_err)};
  b.shifts[kd.id] = *then.shift;
  ctx.baseline = &b;
  ctx.bias[Quantity::eta] = {0.02, 0.0};  // the re-measured model
  const auto now = one(m, kd, ctx);
  EXPECT_EQ(now.outcome, gv::Outcome::known_deviation) << now.message;
  EXPECT_NEAR(now.diff, then.diff - 0.01, 1e-12);
  EXPECT_NE(now.message.find("re-extrapolated"), std::string::npos) << now.message;
  m.eta.value += 0.01;  // the simulation moved
  EXPECT_EQ(one(m, kd, ctx).outcome, gv::Outcome::fail);
  m.eta.value -= 0.01;
  b.shifts.clear();
  EXPECT_EQ(one(m, kd, ctx).outcome, gv::Outcome::fail) << "extrapolated against extrapolated";
  ctx.bias[Quantity::eta] = {0.01, 0.0};
  EXPECT_EQ(one(m, kd, ctx).outcome, gv::Outcome::known_deviation);
}

TEST(Judge, NsConventionRescalingIsApplied) {
  // Reference "ns": the measurement (Grad convention) is rescaled to NS's by the vocabulary's
  // powers (SPEC §2: η* ∝ 1/c_η, γ ∝ c_η², a ∝ c_η). A Grad-convention η* = c_η·η*_NS passes at
  // 0.1%, far below the 1.6% convention factor; the unrescaled η*_NS fails; likewise γ.
  auto m = sample();
  const double ce = th::ns_convention(3).c_eta;
  const auto ns = th::ns_coefficients(0.9, 3);
  m.eta = {ns.eta * ce, 0.0};
  gc::Rule r = rule(Quantity::eta, Reference::ns);
  r.tol.rel = 1e-3;
  r.tol.n_sigma = 0;
  const auto v = one(m, r);
  EXPECT_EQ(v.outcome, gv::Outcome::pass) << v.message;
  EXPECT_NE(v.message.find("NS convention"), std::string::npos) << v.message;
  m.eta = {ns.eta, 0.0};
  EXPECT_EQ(one(m, r).outcome, gv::Outcome::fail);
  m.a = {0.3, 0.0};
  m.gamma = {th::gamma_ns(0.9, ce * 0.3, 3) / (ce * ce), 0.0};
  gc::Rule rg = rule(Quantity::gamma, Reference::ns, 0.0);
  rg.tol.abs = 1e-6;
  EXPECT_EQ(one(m, rg).outcome, gv::Outcome::pass) << one(m, rg).message;
  m.gamma = {th::gamma_ns(0.9, 0.3, 3), 0.0};
  EXPECT_EQ(one(m, rg).outcome, gv::Outcome::fail);
}

TEST(Judge, ExpectedClassAndSignsAtTheRulesSignificance) {
  // Reference "expected": the case's class and the signs it implies (SPEC §5). The rule's
  // n_sigma is the significance a sign needs: Φ = 0.01 ± 0.001 is a sign at 2σ, not at 20σ.
  const auto m = sample();  // CTy
  gv::JudgeContext ctx;
  ctx.expected_class = "CTy";
  EXPECT_EQ(one(m, rule(Quantity::flow_class, Reference::expected), ctx).outcome,
            gv::Outcome::pass);
  EXPECT_EQ(one(m, rule(Quantity::gamma_sign, Reference::expected), ctx).outcome,
            gv::Outcome::pass);
  EXPECT_EQ(one(m, rule(Quantity::Phi_sign, Reference::expected), ctx).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, rule(Quantity::Phi_sign, Reference::expected, 20.0), ctx).outcome,
            gv::Outcome::fail);
  ctx.expected_class = "LTy";
  const auto f = one(m, rule(Quantity::flow_class, Reference::expected), ctx);
  EXPECT_EQ(f.outcome, gv::Outcome::fail);
  EXPECT_NE(f.message.find("CTy vs expected LTy"), std::string::npos) << f.message;
  EXPECT_EQ(one(m, rule(Quantity::flow_class, Reference::expected), {}).outcome,
            gv::Outcome::skipped);
  // Sign against theory: Grad's γ(0.9, 0.3) < 0 agrees; at a = 0.5 > a_LTu it is > 0.
  EXPECT_EQ(one(m, rule(Quantity::gamma_sign, Reference::grad)).outcome, gv::Outcome::pass);
  auto m2 = m;
  m2.a = {0.5, 0.001};
  EXPECT_EQ(one(m2, rule(Quantity::gamma_sign, Reference::grad)).outcome, gv::Outcome::fail);
  // No error estimate: the class is undetermined, never confirmed.
  auto m3 = m;
  m3.gamma.err = kNaN;
  ctx.expected_class = "CTy";
  EXPECT_EQ(one(m3, rule(Quantity::flow_class, Reference::expected), ctx).outcome,
            gv::Outcome::fail);
}

TEST(Judge, BaselineWithinCombinedErrorAndTrackedDeviation) {
  // Reference "baseline": |diff| <= n_sigma·sqrt(σ² + σ_base²); with σ = σ_base = 0.01 the 2σ
  // allowance is 0.0283: diff 0.025 passes, 0.035 fails; another class fails; no baseline
  // skips. A known-deviation rule reads its recorded deviation from the baseline.
  auto m = sample();
  gv::Baseline b;
  b.commit = "abc";
  b.values[Quantity::eta] = {1.0, 0.01};
  b.values[Quantity::gamma] = {0.005, 0.001};
  b.values[Quantity::Phi] = {-0.01, 0.001};
  b.flow_class = "XTu";
  b.deviations["eta_vs_grad"] = {-0.5, 0.01};
  gv::JudgeContext ctx;
  ctx.baseline = &b;
  m.eta = {1.025, 0.01};
  EXPECT_EQ(one(m, rule(Quantity::eta, Reference::baseline), ctx).outcome, gv::Outcome::pass);
  EXPECT_NEAR(one(m, rule(Quantity::eta, Reference::baseline), ctx).allowed,
              2 * std::sqrt(2.0) * 0.01, 1e-12);
  m.eta = {1.035, 0.01};
  EXPECT_EQ(one(m, rule(Quantity::eta, Reference::baseline), ctx).outcome, gv::Outcome::fail);
  EXPECT_EQ(one(m, rule(Quantity::flow_class, Reference::baseline), ctx).outcome,
            gv::Outcome::fail);
  EXPECT_EQ(one(m, rule(Quantity::gamma_sign, Reference::baseline), ctx).outcome,
            gv::Outcome::fail);
  EXPECT_EQ(one(m, rule(Quantity::eta, Reference::baseline)).outcome, gv::Outcome::skipped);
  gc::Rule kd = rule(Quantity::eta, Reference::grad);
  kd.id = "eta_vs_grad";
  kd.known_deviation = true;
  const auto v = one(m, kd, ctx);  // diff ≈ +0.04 against Grad, recorded −0.5: changed
  EXPECT_EQ(v.outcome, gv::Outcome::fail) << v.message;
  ASSERT_TRUE(v.recorded);
  EXPECT_EQ(v.recorded->value, -0.5);
}

TEST(Judge, CrossCheckAgainstAnotherMethod) {
  // Reference "dsmc" (a method): the same case measured by that method in this validation
  // (ctx.peers), numbers within the combined error of both. Signs and class only where both
  // runs' signs are significant; an absent peer skips.
  auto m = sample();
  m.method = "edmd";
  const gv::Measurement dsmc = of(sample());
  gv::JudgeContext ctx;
  ctx.peers[gc::Method::dsmc] = &dsmc;
  gc::Rule r = rule(Quantity::a, Reference::dsmc);
  r.methods = {gc::Method::edmd};
  m.a = {0.3035, 0.001};  // allowed 2·sqrt(2)·0.001 = 0.00283
  EXPECT_EQ(one(m, r, ctx, gc::Method::edmd).outcome, gv::Outcome::fail);
  r.tol.rel = 0.02;  // + 0.02·0.30 = 0.006
  EXPECT_EQ(one(m, r, ctx, gc::Method::edmd).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, r, {}, gc::Method::edmd).outcome, gv::Outcome::skipped) << "no dsmc run";
  EXPECT_TRUE(gv::judge(of(m), gc::Method::dsmc, {r}, ctx).empty())
      << "a rule for edmd is not a rule of the dsmc run";

  gc::Rule g = rule(Quantity::gamma_sign, Reference::dsmc);
  g.methods = {gc::Method::edmd};
  gc::Rule c = rule(Quantity::flow_class, Reference::dsmc);
  c.methods = {gc::Method::edmd};
  EXPECT_EQ(one(m, g, ctx, gc::Method::edmd).outcome, gv::Outcome::pass);
  EXPECT_EQ(one(m, c, ctx, gc::Method::edmd).outcome, gv::Outcome::pass);
  m.gamma = {0.02, 0.001};  // XTu in edmd against CTy in dsmc
  m.Phi = {-0.01, 0.001};
  EXPECT_EQ(one(m, g, ctx, gc::Method::edmd).outcome, gv::Outcome::fail);
  EXPECT_EQ(one(m, c, ctx, gc::Method::edmd).outcome, gv::Outcome::fail);
  m.gamma = {0.001, 0.001};  // γ not significant in edmd: nothing to compare
  EXPECT_EQ(one(m, g, ctx, gc::Method::edmd).outcome, gv::Outcome::skipped);
  EXPECT_EQ(one(m, c, ctx, gc::Method::edmd).outcome, gv::Outcome::skipped);
}

TEST(Judge, PresetScopeAndMissingMeasurement) {
  // A rule scoped to other presets is skipped naming them; a rule that needs Measured fails
  // when measure() refused the profiles, with measure's message.
  gc::Rule r = rule(Quantity::eta, Reference::exact);
  r.value = 1.0;
  r.presets = {"release"};
  gv::JudgeContext ctx;
  ctx.preset = "ci";
  const auto s = one(sample(), r, ctx);
  EXPECT_EQ(s.outcome, gv::Outcome::skipped);
  EXPECT_NE(s.message.find("release"), std::string::npos) << s.message;
  gv::Measurement none;
  none.measure_error = "too few bulk layers";
  const auto v = gv::judge(none, gc::Method::dsmc, {rule(Quantity::eta, Reference::baseline)}, {});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].outcome, gv::Outcome::fail);
  EXPECT_NE(v[0].message.find("too few bulk layers"), std::string::npos) << v[0].message;
}
