// Unit tests of the accuracy a run's rules need (needs.hpp): which rules set which need, the
// run-to-tolerance check on synthetic profiles of known noise, and the choice of N against the
// trade model's 1/N bias.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "granval/cases/library.hpp"
#include "granval/cases/load.hpp"
#include "granval/theory/coefficients.hpp"
#include "granval/validation/needs.hpp"
#include "granval/validation/synthetic.hpp"

using namespace granval;
using namespace granval::validation;
using cases::Quantity;

namespace {

const std::string kLib = std::string(GRANVAL_SOURCE_DIR) + "/cases";

const Need* find(const std::vector<Need>& v, const std::string& rule, Quantity q) {
  for (const Need& n : v)
    if (n.rule.rfind(rule, 0) == 0 && n.quantity == q) return &n;
  return nullptr;
}

}  // namespace

TEST(Needs, SystemAAtRelease) {
  const cases::Case c = cases::load_case(kLib + "/system_A.toml");
  std::vector<std::string> why;
  const auto needs = needs_of(c, cases::Method::dsmc, "release", {}, "", &why);
  // The seed class (release) and the γ sign against Grad: sign needs on γ and Φ.
  const Need* cls = find(needs, "class", Quantity::Phi);
  ASSERT_TRUE(cls);
  EXPECT_EQ(cls->kind, Need::Kind::sign);
  ASSERT_TRUE(find(needs, "gamma_sign", Quantity::gamma));
  // θ_x against Grad: 3% + 2σ → σ ≤ 0.03·|θ_x|/2.
  const Need* th = find(needs, "theta_x_vs_grad", Quantity::theta_x);
  ASSERT_TRUE(th);
  EXPECT_EQ(th->kind, Need::Kind::error);
  EXPECT_DOUBLE_EQ(th->rel, 0.03);
  EXPECT_DOUBLE_EQ(th->n_sigma, 2.0);
  // Purely statistical bands (known deviations without a margin) need nothing, and say so.
  EXPECT_FALSE(find(needs, "gamma_vs_grad", Quantity::gamma));
  EXPECT_TRUE(std::any_of(why.begin(), why.end(), [](const std::string& s) {
    return s.rfind("gamma_vs_grad: a purely statistical band", 0) == 0;
  }));
  // The EDMD cross-checks read the DSMC run too.
  EXPECT_TRUE(find(needs, "a_vs_dsmc", Quantity::a));
}

TEST(Needs, SweepGammaTransitionBecomesAMemberTarget) {
  const cases::Sweep sw = cases::load_sweep(kLib + "/sweeps/sweep_a09.toml");
  ASSERT_FALSE(sw.grid_cases.empty());
  const cases::Case& c = sw.grid_cases.front();
  const auto needs = needs_of(c, cases::Method::dsmc, "release", {&sw}, "");
  const Need* g = find(needs, "gamma_transition", Quantity::gamma);
  ASSERT_TRUE(g);
  const double a0 = theory::a_LTu(0.9, 3);
  const double slope =
      (theory::grad(0.9, a0 + 1e-3, 3).sol.gamma - theory::grad(0.9, a0 - 1e-3, 3).sol.gamma) /
      2e-3;
  EXPECT_NEAR(g->abs, 0.10 * a0 * slope, 1e-3 * g->abs);
  EXPECT_FALSE(find(needs, "Phi_transition", Quantity::Phi));  // no slope: no target
  // Only the rules of this preset: the release-only class rule is not read at ci.
  const cases::Case b = cases::load_case(kLib + "/system_B.toml");
  EXPECT_TRUE(find(needs_of(b, cases::Method::dsmc, "release", {}, ""), "class", Quantity::gamma));
  EXPECT_FALSE(find(needs_of(b, cases::Method::dsmc, "ci", {}, ""), "class", Quantity::gamma));
}

TEST(Needs, CheckStopsWhenEveryNeedIsMet) {
  SyntheticSpec spec = synthetic_example(theory::FlowClass::CTy);
  spec.noise = 1e-3;
  SyntheticTruth truth{};
  const sim::LayerProfiles p = make_synthetic(spec, &truth);
  // A loose band on θ_x is met, a band far below the noise is not.
  const std::vector<Need> loose = {{Need::Kind::error, Quantity::theta_x, 2, 0, 0.03, "loose"}};
  const std::vector<Need> tight = {{Need::Kind::error, Quantity::theta_x, 2, 1e-9, 0, "tight"}};
  const auto a = check_needs(p, loose), b = check_needs(p, tight);
  EXPECT_TRUE(a.enough) << a.note;
  EXPECT_DOUBLE_EQ(a.fraction, 1.0);
  EXPECT_FALSE(b.enough) << b.note;
  EXPECT_LT(b.fraction, 1e-6);
  EXPECT_NE(b.note.find("σ_theta_x"), std::string::npos);
  // Signs: CTy is well inside its class at this noise, but not at 1e6 σ.
  EXPECT_TRUE(check_needs(p, {{Need::Kind::sign, Quantity::gamma, 2, 0, 0, "s"}}).enough);
  const auto z = check_needs(p, {{Need::Kind::sign, Quantity::gamma, 1e6, 0, 0, "s"}});
  EXPECT_FALSE(z.enough) << z.note;
}

TEST(Needs, ParticleNumberFromTheBiasModel) {
  cases::Case c = cases::load_case(kLib + "/system_A.toml");
  c.dsmc.N = 200000;
  TradeModel m;
  m.method = "dsmc", m.cost_rate = 1e-6;
  m.quantities = {{"theta_x", 1.6, 1.07, {{"dsmc.N", 1, 0.3, 3.3}}},
                  {"gamma", 1.1, -0.011, {{"dsmc.N", 1, 2.5, 2.0}}}};
  std::vector<Need> theta = {
      {Need::Kind::error, Quantity::theta_x, 2, 0, 0.03, "theta_x_vs_grad"}};
  // Bias bound 3.6/N against 0.25 × 0.032 needs N >= 450: the floor of 1% of the preset's N.
  const AccuracyPlan p = plan_accuracy(c, cases::Method::dsmc, theta, &m, 0);
  EXPECT_EQ(p.N, 2000);
  EXPECT_EQ(p.min_blocks, c.sampling.blocks);
  EXPECT_EQ(p.max_blocks, static_cast<int>(kMaxSamplingFactor * c.sampling.blocks * 100));
  // A γ band of 2.4e-3: bias bound 4.5/N <= 6e-4 needs N >= 7500; 1.1e-3 needs N >= 16364,
  // rounded up to two digits; 2e-5 would need 9e5, above the preset's N, which is kept.
  std::vector<Need> gam = {{Need::Kind::error, Quantity::gamma, 2, 2.4e-3, 0, "gt"}};
  EXPECT_EQ(plan_accuracy(c, cases::Method::dsmc, gam, &m, 0).N, 7500);
  gam[0].abs = 1.1e-3;
  EXPECT_EQ(plan_accuracy(c, cases::Method::dsmc, gam, &m, 0).N, 17000);
  gam[0].abs = 2e-5;
  const AccuracyPlan kept = plan_accuracy(c, cases::Method::dsmc, gam, &m, 0);
  EXPECT_EQ(kept.N, 200000);
  EXPECT_NE(kept.why.find("needs N >= 9e+05"), std::string::npos) << kept.why;
  // A floor from the preset and a missing model keep N where they must.
  EXPECT_EQ(plan_accuracy(c, cases::Method::dsmc, theta, &m, 50000).N, 50000);
  std::vector<Need> with_sign = theta;
  with_sign.push_back({Need::Kind::sign, Quantity::gamma, 2, 0, 0, "gamma_sign"});
  // A sign need keeps N and records its bias bound there.
  EXPECT_EQ(plan_accuracy(c, cases::Method::dsmc, with_sign, &m, 0).N, 200000);
  EXPECT_DOUBLE_EQ(with_sign.back().bias, 4.5 / 200000);
  EXPECT_EQ(plan_accuracy(c, cases::Method::dsmc, theta, nullptr, 0).N, 200000);
  // The expected blocks follow σ = noise/sqrt(N t): a band needing more than 16 blocks.
  std::vector<Need> fine = {{Need::Kind::error, Quantity::theta_x, 2, 1e-4, 0, "fine"}};
  const AccuracyPlan f = plan_accuracy(c, cases::Method::dsmc, fine, &m, 0);
  const double t = std::pow(1.6 / 5e-5, 2) / static_cast<double>(f.N);
  EXPECT_EQ(f.expected_blocks,
            std::min(f.max_blocks, static_cast<int>(std::ceil(t / c.sampling.block_time))));
}

TEST(Needs, ANeedBeyondTheCapDoesNotHoldTheRun) {
  const sim::LayerProfiles p = make_synthetic(synthetic_example(theory::FlowClass::CTy));
  const std::vector<Need> out_of_reach = {
      {Need::Kind::error, Quantity::theta_x, 2, 1e-9, 0, "tight"},
      {Need::Kind::error, Quantity::theta_y, 2, 0, 0.03, "loose"}};
  // Without a cap the tight need holds the run; with one it cannot be met and is said so.
  EXPECT_FALSE(check_needs(p, out_of_reach).enough);
  const auto c = check_needs(p, out_of_reach, 64);
  EXPECT_TRUE(c.enough) << c.note;
  EXPECT_NE(c.note.find("cannot be met within 64 blocks"), std::string::npos) << c.note;
  // A reachable unmet need still holds it: 16 blocks at 1.5× its σ project to 36 <= 64.
  const auto probe = check_needs(p, {{Need::Kind::error, Quantity::theta_x, 1, 1e-9, 0, "x"}});
  EXPECT_FALSE(probe.enough);
  // The σ reached, read back from the fraction: σ/σ_allowed = fraction^{-1/2}.
  const double sigma = 1e-9 / std::sqrt(probe.fraction);
  const std::vector<Need> near = {{Need::Kind::error, Quantity::theta_x, 1, sigma / 1.5, 0, "n"}};
  EXPECT_FALSE(check_needs(p, near, 64).enough);
  EXPECT_TRUE(check_needs(p, near, 30).enough);  // 36 > 30: out of reach
  // The harness's check answers again only once the block count grew by 10%.
  auto chk = needs_check(near, 64);
  EXPECT_FALSE(chk(p).enough);
}

TEST(Needs, ACpuAllowanceEndsSamplingWithTheNeedsUnmet) {
  // validate --budget (fit_budget): once the run's CPU reaches its allowance, sampling ends,
  // and the note says the allowance was spent and which needs were not met.
  sim::LayerProfiles p = make_synthetic(synthetic_example(theory::FlowClass::CTy));
  p.meta.cost.cpu_s = 10;
  const std::vector<Need> tight = {{Need::Kind::error, Quantity::theta_x, 2, 1e-9, 0, "tight"}};
  // (project = false: the need holds the run however far off it is)
  EXPECT_FALSE(needs_check(tight, 1000000, false, 20)(p).enough);  // 10 s of 20
  const auto spent = needs_check(tight, 1000000, false, 5)(p);
  EXPECT_TRUE(spent.enough);
  EXPECT_EQ(spent.note.rfind("CPU allowance of 5 s (--budget) spent: σ_theta_x ", 0), 0u)
      << spent.note;
  EXPECT_FALSE(needs_check(tight, 1000000, false, 0)(p).enough);  // no allowance
}
