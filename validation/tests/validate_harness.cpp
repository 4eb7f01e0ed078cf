// Unit tests of the validation harness library: profile-level quantities, the stored
// measurement, sweeps, baselines, the power of rules, selection, the table, the exit status,
// results.h5, and that the vocabulary reaches every consumer (issue 11).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "cli_util.hpp"
#include "granval/cases/load.hpp"
#include "granval/sim/h5io.hpp"
#include "granval/theory/coefficients.hpp"
#include "granval/validation/baselines.hpp"
#include "granval/validation/harness.hpp"
#include "granval/validation/judge.hpp"
#include "granval/validation/report_text.hpp"
#include "granval/validation/results_h5.hpp"
#include "granval/validation/run_json.hpp"
#include "granval/validation/sweeps.hpp"
#include "granval/validation/synthetic.hpp"

namespace gv = granval::validation;
namespace gc = granval::cases;
namespace gs = granval::sim;
namespace fs = std::filesystem;
using gc::Quantity;
using gc::Reference;

namespace {

const std::string kLib = std::string(GRANVAL_SOURCE_DIR) + "/cases";

gc::Rule rule(const std::string& id, Quantity q, Reference ref, double n_sigma, double abs = 0,
              double rel = 0, bool known = false) {
  gc::Rule r;
  r.id = id;
  r.quantity = q;
  r.reference = ref;
  r.tol = {gc::ToleranceKind::statistical, n_sigma, abs, rel, "source of " + id};
  r.known_deviation = known;
  return r;
}

// A measured sweep member at restitution alpha with reduced shear rate a (d = 3).
gv::Measured member_at(double alpha, double a) {
  gv::Measured m;
  m.d = 3;
  m.alpha = alpha;
  m.a = {a, 1e-4};
  return m;
}

// Profiles of a uniform gas (n = 1, T = T0, p = n T) with Gaussian noise of relative size
// `noise` per layer and block; `p_slope` adds a relative pressure change across h (in P only).
gs::LayerProfiles uniform_profiles(double noise, double p_slope = 0, int blocks = 16,
                                   int layers = 25, unsigned seed = 7) {
  gs::LayerProfiles p;
  p.resize(blocks, layers);
  p.meta.d = 3;
  p.meta.alpha = 1.0;
  p.meta.h = 15;
  p.meta.T_lo = p.meta.T_hi = 1.0;
  p.meta.n_mean = 1.0 / (std::sqrt(2.0) * M_PI);
  p.meta.sigma = 1.0;
  p.meta.block_time = 10;
  p.y_edges.resize(layers + 1);
  for (int i = 0; i <= layers; ++i) p.y_edges[i] = -7.5 + 15.0 * i / layers;
  std::mt19937_64 g(seed);
  std::normal_distribution<double> N(0, 1);
  for (int b = 0; b < blocks; ++b)
    for (int l = 0; l < layers; ++l) {
      const double y = p.y_center(l) / 15.0;
      const double P = (1.0 + p_slope * y) * (1.0 + noise * N(g));
      p.at(gs::Field::n, b, l) = 1.0;
      p.at(gs::Field::T, b, l) = 1.0 + noise * N(g);
      p.at(gs::Field::ux, b, l) = noise * N(g);
      p.at(gs::Field::Pxx, b, l) = P;
      p.at(gs::Field::Pyy, b, l) = P;
      p.at(gs::Field::Pzz, b, l) = P;
      p.at(gs::Field::n_particles, b, l) = 400;
    }
  return p;
}

// A measurement of a synthetic CTy flow (a, γ, Φ, η*, … with errors) and uniform-gas profile
// values.
gv::Measurement synthetic_measurement(const std::string& name) {
  gs::LayerProfiles p =
      gv::make_synthetic(gv::synthetic_example(granval::theory::FlowClass::CTy, 3));
  p.meta.case_name = name;
  p.meta.method = "dsmc";
  return gv::measure_run(p);
}

gv::RunRecord record(const std::string& name, gv::Measurement m) {
  gv::RunRecord r;
  r.c.name = name;
  r.method = gc::Method::dsmc;
  r.measurement = std::move(m);
  return r;
}

}  // namespace

TEST(ProfileValues, PressureUniformityDetectsGradient) {
  // p_uniform (slope·h/p̄ over the bulk) is 0 within its block error for a uniform gas and
  // picks up a 5% change across the channel. Noise 1e-3 per layer: error ~1e-3/sqrt(16·19).
  const auto flat = gv::profile_value(uniform_profiles(1e-3), Quantity::p_uniform);
  EXPECT_EQ(flat.error, "");
  EXPECT_NEAR(flat.v.value, 0.0, 4 * flat.v.err);
  EXPECT_LT(flat.v.err, 5e-4);
  EXPECT_EQ(flat.exact, 0.0);
  const auto grad = gv::profile_value(uniform_profiles(1e-3, 0.05), Quantity::p_uniform);
  EXPECT_NEAR(grad.v.value, 0.05, 4 * grad.v.err);
  const auto T = gv::profile_value(uniform_profiles(1e-3), Quantity::T_uniform);
  EXPECT_NEAR(T.v.value, 1.0, 4 * T.v.err);
  EXPECT_EQ(T.exact, 1.0);
  // Too few blocks: not evaluated, saying why (never a number without an error).
  const auto one = gv::profile_value(uniform_profiles(1e-3, 0, 1), Quantity::p_uniform);
  EXPECT_NE(one.error.find("at least 2 blocks"), std::string::npos) << one.error;
}

TEST(ProfileValues, HaffFitRecoversCoolingRate) {
  // For block averages of exact Haff decay T = T0/(1 + ζ0 t/2)², the fit returns
  // ζ* = ζ0/ν0 (c_η = 1) to rounding; ζ0 chosen as the Maxwellian ζ*(0.9) ν0. The blocks last
  // 10·(1 + 0.1 b): the fit must use their actual times (t_start, t_end), not the nominal
  // warmup_time + b·block_time (the 2.3% "over-dissipation" of issue 12 was that mix-up).
  gs::LayerProfiles p = uniform_profiles(0, 0, 10, 5);
  p.meta.alpha = 0.9;
  const double nsig = p.meta.n_mean;  // σ = 1
  const double T0 = 2.0, zstar = granval::theory::zeta_star(0.9, 3);
  const double zeta0 = zstar * nsig * std::sqrt(T0) / granval::theory::Lambda_d(3), c = zeta0 / 2;
  p.meta.warmup_time = 3.0;
  double t = 3.0;
  for (int b = 0; b < p.n_blocks; ++b) {
    const double t1 = t, t2 = t + p.meta.block_time * (1 + 0.1 * b);
    t = t2;
    p.t_start[b] = t1;
    p.t_end[b] = t2;
    for (int l = 0; l < p.n_layers; ++l)
      p.at(gs::Field::T, b, l) = T0 / ((1 + c * t1) * (1 + c * t2));
  }
  const auto h = gv::profile_value(p, Quantity::haff_zeta);
  EXPECT_NEAR(h.v.value, zstar, 1e-6 * zstar);
  EXPECT_DOUBLE_EQ(h.exact, zstar);
}

TEST(Measurement, StoredFormReadsBackBitForBit) {
  // The measurement stored beside a run's profiles (what every ctest rule test reads) holds
  // every quantity and reads back exactly, NaN as NaN.
  gv::Measurement m = synthetic_measurement("syn");
  m.measured->lambda.err = std::nan("");
  const std::string path = testing::TempDir() + "/m.measured.json";
  gv::write_measurement(path, m);
  const gv::Measurement b = gv::read_measurement(path);
  for (Quantity q : gc::all_quantities()) {
    const auto x = gv::value_of(m, q), y = gv::value_of(b, q);
    ASSERT_EQ(x.has_value(), y.has_value()) << gc::name(q);
    if (!x) continue;
    if (std::isnan(x->value)) {
      EXPECT_TRUE(std::isnan(y->value));
    } else {
      EXPECT_EQ(x->value, y->value) << gc::name(q);
    }
    if (std::isnan(x->err)) {
      EXPECT_TRUE(std::isnan(y->err)) << gc::name(q);
    } else {
      EXPECT_EQ(x->err, y->err) << gc::name(q);
    }
  }
  EXPECT_EQ(b.measured->classification.cls, m.measured->classification.cls);
}

TEST(Sweep, TransitionLocatedAndComparedWithGradALTu) {
  // γ changing sign between two members is located by linear interpolation and compared with
  // Grad's a_LTu(0.9) = 0.3587; members placed so the crossing is exactly at a_LTu (pass) or
  // 20% above it (fail at tol 10%); trend rules need a significant negative slope.
  const double aL = granval::theory::a_LTu(0.9, 3);
  gc::Rule tr = rule("gamma_transition", Quantity::gamma_transition, Reference::grad, 2, 0, 0.1);
  gc::Rule et = rule("eta_trend", Quantity::eta_trend, Reference::sign, 2);
  std::vector<gv::Measurement> ms(3);
  const auto make = [&](double shift) {
    const double as[3] = {0.2, aL * shift, 0.6};
    std::vector<gv::SweepMember> members;
    for (int i = 0; i < 3; ++i) {
      gv::Measured m = member_at(0.9, as[i]);
      m.gamma = {0.1 * (as[i] - aL * shift), 1e-4};
      m.eta = {1.3 - 0.5 * as[i], 0.01};
      ms[i].measured = m;
      members.push_back({std::string("m") + char('0' + i), 0.9, 10.0, 0.0, std::nullopt, &ms[i]});
    }
    return members;
  };
  auto out = gv::judge_sweep({tr, et}, make(1.0));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].outcome, gv::Outcome::pass) << out[0].message;
  EXPECT_NEAR(out[0].measured, aL, 1e-9);
  EXPECT_EQ(out[1].outcome, gv::Outcome::pass) << out[1].message;
  auto members = make(1.2);
  EXPECT_EQ(gv::judge_sweep({tr}, members)[0].outcome, gv::Outcome::fail);
  // No sign change at all: a disagreement with Grad's a_LTu, saying so.
  for (auto& m : ms) m.measured->gamma.value = -0.01;
  const auto none = gv::judge_sweep({tr}, members)[0];
  EXPECT_EQ(none.outcome, gv::Outcome::fail);
  EXPECT_NE(none.message.find("no sign change"), std::string::npos) << none.message;
  // Flat eta: the trend rule fails.
  for (auto& m : ms) m.measured->eta.value = 1.0;
  EXPECT_EQ(gv::judge_sweep({et}, members)[0].outcome, gv::Outcome::fail);
  // A missing member measurement fails the sweep rule, naming it.
  ms[1].measured.reset();
  const auto miss = gv::judge_sweep({et}, members)[0];
  EXPECT_EQ(miss.outcome, gv::Outcome::fail);
  EXPECT_NE(miss.message.find("m1"), std::string::npos) << miss.message;
}

// A baseline written to a fresh directory under the test's TempDir and read back (ci, dsmc).
std::optional<gv::Baseline> write_and_read(const std::string& sub, const nlohmann::json& j,
                                           const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + sub;
  fs::remove_all(dir);
  gv::write_baseline(dir, j);
  return gv::read_baseline(dir, "ci", name, gc::Method::dsmc);
}

TEST(Sweep, CrossingsInDUAgainstTheSeedsBracketAndNominalMember) {
  // Issue 14, item 2: systems A–F with the seed's ΔU and classes. γ = 0.004 (ΔU − x0): the γ
  // crossing is at x0 exactly; the seed's bracket is C (11.3) … E (14), its nominal LTu D (11.85).
  const double dU[6] = {5.5, 10.6, 11.3, 11.85, 14.0, 17.0};
  const char* cls[6] = {"CTy", "LTy", "CTu/XTy", "LTu", "XTu", "XTu"};
  std::vector<gv::Measurement> ms(6);
  const auto make = [&](double x0) {
    std::vector<gv::SweepMember> members;
    for (int i = 0; i < 6; ++i) {
      gv::Measured m = member_at(0.9, 0.2 + 0.01 * dU[i]);
      m.gamma = {0.004 * (dU[i] - x0), 1e-4};
      m.Phi = {-0.01 * (dU[i] - 9.0), 1e-3};  // Φ = 0 at ΔU 9: inside A … C, 1.6 from B
      ms[i].measured = m;
      members.push_back({std::string("system_") + char('A' + i), 0.9, 10.0, dU[i], cls[i],
                         &ms[i]});
    }
    return members;
  };
  gc::Rule in = rule("g_in", Quantity::gamma_crossing_dU, Reference::expected, 2);
  gc::Rule at = rule("g_at", Quantity::gamma_crossing_dU, Reference::nominal, 3);
  at.known_deviation = true;
  gc::Rule phi_in = rule("p_in", Quantity::Phi_crossing_dU, Reference::expected, 2);
  gc::Rule phi_at = rule("p_at", Quantity::Phi_crossing_dU, Reference::nominal, 3);
  const auto v = gv::judge_sweep({in, at, phi_in, phi_at}, make(12.5));
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].outcome, gv::Outcome::pass) << v[0].message;
  EXPECT_NEAR(v[0].measured, 12.5, 1e-9);
  EXPECT_DOUBLE_EQ(v[0].expected, 0.5 * (11.3 + 14.0));
  EXPECT_NEAR(v[0].allowed, 1.35 + 2 * v[0].measured_err, 1e-12);
  EXPECT_NE(v[0].message.find("system_C (ΔU 11.3, CTu/XTy)"), std::string::npos) << v[0].message;
  // 0.65 from D at σ ≈ 0.025: a known deviation (no baseline records it: not tracked).
  EXPECT_EQ(v[1].outcome, gv::Outcome::known_deviation) << v[1].message;
  EXPECT_DOUBLE_EQ(v[1].expected, 11.85);
  EXPECT_NEAR(v[1].diff, 0.65, 1e-9);
  EXPECT_EQ(v[2].outcome, gv::Outcome::pass) << v[2].message;
  EXPECT_NEAR(v[2].measured, 9.0, 1e-9);
  EXPECT_DOUBLE_EQ(v[2].expected, 0.5 * (5.5 + 11.3));
  EXPECT_EQ(v[3].outcome, gv::Outcome::fail) << v[3].message;  // 1.6 from B, not a known dev.
  EXPECT_DOUBLE_EQ(v[3].expected, 10.6);
  // A sweep baseline records the deviation; a later run is tracked against it (regression band
  // 3σ of both): the same distance matches, a crossing moved by 0.45 ΔU fails.
  gc::Sweep sw;
  sw.name = "series";
  sw.rules = {in, at, phi_in, phi_at};
  const auto j = gv::make_sweep_baseline(sw, gc::Method::dsmc, v,
                                         {"ci", "granval baseline update", "c0ffee", "2026-01-01"});
  ASSERT_TRUE(j["deviations"].contains("g_at")) << j.dump();
  EXPECT_FALSE(j["deviations"].contains("g_in")) << "not a known-deviation rule";
  const auto back = write_and_read("sweep_baseline", j, "series");
  ASSERT_TRUE(back);
  const auto tracked = gv::judge_sweep({at}, make(12.5), "", &back->deviations)[0];
  EXPECT_EQ(tracked.outcome, gv::Outcome::known_deviation) << tracked.message;
  EXPECT_NE(tracked.message.find("matches"), std::string::npos) << tracked.message;
  EXPECT_EQ(gv::judge_sweep({at}, make(12.95), "", &back->deviations)[0].outcome,
            gv::Outcome::fail);
  // At D the nominal rule passes; beyond E the bracket fails.
  EXPECT_EQ(gv::judge_sweep({at}, make(11.85))[0].outcome, gv::Outcome::pass);
  EXPECT_EQ(gv::judge_sweep({in}, make(15.0))[0].outcome, gv::Outcome::fail);
  // No γ sign change along the series fails, saying so; without seed classes: skipped.
  auto flat = make(20.0);
  const auto none = gv::judge_sweep({in}, flat)[0];
  EXPECT_EQ(none.outcome, gv::Outcome::fail);
  EXPECT_NE(none.message.find("no sign change"), std::string::npos) << none.message;
  auto anon = make(12.5);
  for (auto& m : anon) m.expected_class.reset();
  EXPECT_EQ(gv::judge_sweep({in}, anon)[0].outcome, gv::Outcome::skipped);
}

TEST(Sweep, PhiOverAExtrapolatedToZeroShearInASquared) {
  // Issue 14, item 4: members with φ*/a = c0 + c2 a² exactly (c0 = 3.18, c2 = −18.6, σ(φ*)
  // = 1e−3): the intercept is c0, its σ from the weighted line; against the rule's value it
  // passes, against Grad's elastic limit 3.5 (α = 1, d = 3) it fails by 0.32 ≫ its σ.
  const double a[3] = {0.05, 0.10, 0.14};
  std::vector<gv::Measurement> ms(3);
  std::vector<gv::SweepMember> members;
  for (int i = 0; i < 3; ++i) {
    gv::Measured m = member_at(1.0, a[i]);
    m.phi = {a[i] * (3.18 - 18.6 * a[i] * a[i]), 1e-3};
    ms[i].measured = m;
    members.push_back({std::string("ecf") + char('0' + i), 1.0, 2.0, 1.0 + i, std::nullopt, &ms[i]});
  }
  gc::Rule hs = rule("hs", Quantity::phi_a0, Reference::exact, 2, 0, 0.02);
  hs.value = 3.18;
  const gc::Rule grad = rule("grad", Quantity::phi_a0, Reference::grad, 3);
  const auto v = gv::judge_sweep({hs, grad}, members);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].outcome, gv::Outcome::pass) << v[0].message;
  EXPECT_NEAR(v[0].measured, 3.18, 1e-9);
  EXPECT_GT(v[0].measured_err, 0.01);  // σ(φ*)/a = 0.02 at a = 0.05, extrapolated
  EXPECT_LT(v[0].measured_err, 0.05);
  EXPECT_NEAR(v[1].expected, 3.5, 1e-9);
  EXPECT_EQ(v[1].outcome, gv::Outcome::fail) << v[1].message;
  EXPECT_NE(v[1].message.find("slope -18.6"), std::string::npos) << v[1].message;
}

TEST(Baseline, RecordHasProvenanceRoundedDigitsAndDeviations) {
  // A baseline holds every quantity with its error, the value rounded to the digits its error
  // supports, provenance, and the deviations of the run's known-deviation rules.
  EXPECT_DOUBLE_EQ(gv::round_to_error(-0.0114237, 0.000223), -0.01142);
  EXPECT_DOUBLE_EQ(gv::round_error(0.000223), 0.00022);
  EXPECT_DOUBLE_EQ(gv::round_to_error(1.23456, std::nan("")), 1.235);  // 4 digits without σ
  const gc::Case c = gc::load_case(kLib + "/system_C.toml");
  const gv::Measurement m = synthetic_measurement("system_C");
  gv::JudgeContext ctx;
  const auto verdicts = gv::judge(m, gc::Method::dsmc, c.rules, ctx);
  const auto j = gv::make_baseline(m, c, gc::Method::dsmc, 42, verdicts,
                                   {"ci", "granval baseline update", "c0ffee", "2026-01-01"});
  for (const char* k : {"case", "method", "preset", "commit", "date", "command", "seed", "settings",
                        "result", "deviations"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["settings"]["N"], 200000);
  EXPECT_TRUE(j["deviations"].contains("lambda_vs_grad")) << j["deviations"].dump();
  EXPECT_FALSE(j["deviations"].contains("theta_x_vs_grad")) << "not a known-deviation rule";
  const auto back = write_and_read("baselines_rt", j, "system_C");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->commit, "c0ffee");
  EXPECT_EQ(back->seed, 42u);
  EXPECT_EQ(back->values.at(Quantity::gamma).value,
            gv::round_to_error(m.measured->gamma.value, m.measured->gamma.err));
  EXPECT_TRUE(back->deviations.count("lambda_vs_grad"));
  EXPECT_TRUE(back->shifts.empty()) << "not extrapolated";
  // Extrapolated (λ* less a bias of 0.01): the deviation keeps the shift that added.
  ctx.bias[Quantity::lambda] = {0.01, 0.0};
  const auto ex =
      gv::make_baseline(m, c, gc::Method::dsmc, 42, gv::judge(m, gc::Method::dsmc, c.rules, ctx),
                        {"ci", "granval baseline update", "c0ffee", "2026-01-01"});
  const auto back_ex = write_and_read("baselines_rt_ex", ex, "system_C");
  ASSERT_TRUE(back_ex);
  EXPECT_NEAR(back_ex->shifts.at("lambda_vs_grad"), -0.01, 1e-6) << ex["deviations"].dump();
  EXPECT_NEAR(back_ex->deviations.at("lambda_vs_grad").value,
              back->deviations.at("lambda_vs_grad").value - 0.01, 1e-4);
  EXPECT_FALSE(gv::read_baseline(testing::TempDir() + "/baselines_rt", "default", "system_C",
                                 gc::Method::dsmc))
      << "baselines are per preset";
}

TEST(RulePower, ABandWiderThanHalfTheSpreadCannotFail) {
  // Issue 11, item 7: a rule whose band reaches half the spread of its quantity over the runs
  // where it is judged is vacuous; a narrow one can fail; exact laws and signs are exempt.
  gv::ValidationReport rep;
  const double gammas[4] = {-0.011, -0.002, 0.002, 0.004};
  for (int i = 0; i < 4; ++i) {
    gv::Measurement m = synthetic_measurement("c" + std::to_string(i));
    m.measured->gamma = {gammas[i], 1e-4};
    gv::RunRecord r = record("c" + std::to_string(i), m);
    gc::Rule wide = rule("wide", Quantity::gamma, Reference::exact, 2, 0.01);
    wide.value = 0.0;
    wide.reference = Reference::baseline;  // case-dependent reference
    gv::Comparand k;
    k.measured = m.measured->gamma;
    k.reference = {gammas[i], 1e-4};
    r.verdicts.push_back(gv::compare(gv::check_of(wide), gv::Mode::band, k));
    gc::Rule narrow = wide;
    narrow.id = "narrow";
    narrow.tol.abs = 0.001;
    r.verdicts.push_back(gv::compare(gv::check_of(narrow), gv::Mode::band, k));
    gc::Rule law = rule("law", Quantity::Pyy_uniform, Reference::exact, 3, 0.002);
    r.verdicts.push_back(gv::compare(gv::check_of(law), gv::Mode::band, k));
    rep.runs.push_back(r);
  }
  const auto p = gv::rule_power(rep);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].status, gv::RulePower::Status::vacuous) << p[0].why;
  EXPECT_NEAR(p[0].spread, 0.015, 1e-12);
  EXPECT_EQ(p[1].status, gv::RulePower::Status::can_fail) << p[1].why;
  EXPECT_EQ(p[2].status, gv::RulePower::Status::exempt);
  // The table names a vacuous rule.
  rep.power = p;
  EXPECT_NE(gv::format_table(rep).find("VACUOUS rule wide"), std::string::npos);
}

TEST(Report, OneLinePerVerdictAndEachSourceOnce) {
  // The console shows a line per verdict with a source number, and each source once in the
  // legend; a failed run fails each of its rules and the exit status is 1; all-skipped is 77.
  gv::ValidationReport rep;
  rep.preset = "ci";
  gv::RunRecord ok = record("system_C", synthetic_measurement("system_C"));
  const gc::Rule r1 = rule("r1", Quantity::eta, Reference::exact, 2, 0, 0.1, true);
  gv::Comparand k;
  k.measured = {1.5, 0};
  k.reference = {1.0, 0};
  ok.verdicts = {gv::compare(gv::check_of(r1), gv::Mode::band, k),
                 gv::compare(gv::check_of(r1), gv::Mode::band, k)};
  rep.runs.push_back(ok);
  EXPECT_EQ(gv::exit_status(rep), 0) << "known deviations do not fail";
  const std::string t = gv::format_table(rep);
  std::size_t n = 0;
  for (std::size_t i = 0; (i = t.find("source of r1", i)) != std::string::npos; ++i) ++n;
  EXPECT_EQ(n, 1u) << "a source belongs once, in the legend:\n" << t;
  EXPECT_NE(t.find("known-dev"), std::string::npos) << t;
  EXPECT_NE(t.find("[1]"), std::string::npos) << t;
  rep.runs[0].verdicts = {gv::skipped(gv::check_of(r1), "why")};
  EXPECT_EQ(gv::exit_status(rep), 77);
  rep.runs[0].verdicts.push_back(gv::failed(gv::check_of(r1), "run failed: no steady state"));
  EXPECT_EQ(gv::exit_status(rep), 1);
  const std::string md = gv::markdown_report(rep, {});
  EXPECT_NE(md.find("| system_C.dsmc | r1 | statistical | fail |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Rule power"), std::string::npos);
  EXPECT_NE(md.find("No figures"), std::string::npos);
}

TEST(Harness, PlanSelectsByGlobWithClassesAndAddsPeers) {
  // --cases is fnmatch(3): the README's `system_[AE]` selects A and E; --method edmd adds the
  // DSMC runs its cross-checks compare with, as peers; an empty selection is an error.
  gv::HarnessOptions o;
  o.library = kLib;
  o.preset = "ci";
  o.cases_glob = "system_[AE]";
  o.mode = gv::RunMode::reuse_only;
  const gv::Plan p = gv::Harness(o).plan();
  std::set<std::string> keys;
  for (const auto& r : p.runs) keys.insert(r.key());
  EXPECT_EQ(keys, (std::set<std::string>{"system_A.dsmc", "system_E.dsmc", "system_E.edmd"}));
  o.cases_glob = "system_E";
  o.methods = {gc::Method::edmd};
  const gv::Plan q = gv::Harness(o).plan();
  ASSERT_EQ(q.runs.size(), 2u);
  for (const auto& r : q.runs) EXPECT_EQ(r.peer_only, r.method == gc::Method::dsmc) << r.key();
  o.methods = {gc::Method::dsmc, gc::Method::edmd};  // --method dsmc,edmd: both selected
  const gv::Plan both = gv::Harness(o).plan();
  ASSERT_EQ(both.runs.size(), 2u);
  for (const auto& r : both.runs) EXPECT_FALSE(r.peer_only) << r.key();
  o.cases_glob = "system_Q";
  o.methods.clear();
  EXPECT_THROW(gv::Harness(o).plan(), gc::CaseError);
}

TEST(Harness, APreviousRunPlansTheCostAndTheSamplingItsNeedsTook) {
  // With accuracy = "rules", a stored previous run (not reused) sets the estimate: its CPU per
  // particle-time, and the particle-time its needs took, at this run's N, within the plan's
  // block range. Previous: N = 1000, 100 time units of warm-up, 4000 of sampling, 10 CPU-s;
  // now N = 10⁴ (no model: N kept), blocks of 50: 1000 × 4000 / 10⁴ / 50 = 8 blocks (4 … 16).
  const fs::path root = fs::path(testing::TempDir()) / "harness_previous";
  fs::remove_all(root);
  fs::create_directories(root / "cases");
  fs::create_directories(root / "runs");
  std::ofstream(root / "cases" / "presets.toml")
      << "[r]\ncases = [\"*\"]\naccuracy = \"rules\"\nblocks = 4\n";
  std::ofstream(root / "cases" / "flat.toml")
      << "methods = [\"dsmc\"]\n[physics]\nalpha = 1.0\nT_ratio = 1.0\n[dsmc]\nN = 10000\n"
         "[[rules]]\nquantity = \"p_uniform\"\nreference = \"exact\"\nn_sigma = 4\n"
         "tol_abs = 0.001\nsource = \"test\"\n";
  gv::HarnessOptions o;
  o.library = (root / "cases").string();
  o.preset = "r";
  o.runs_dir = (root / "runs").string();
  o.baselines_dir = (root / "bl").string();
  o.trade_models_dir = (root / "no_models").string();
  o.progress = false;
  const gv::Harness h(o);
  gv::Plan plan = h.plan();
  ASSERT_EQ(plan.runs.size(), 1u);
  ASSERT_TRUE(plan.runs[0].accuracy);
  gv::Measurement m;
  m.case_name = "flat", m.method = "dsmc";
  m.cost.particles = 1000, m.cost.cpu_s = 10;
  m.measured.emplace();
  m.measured->warmup_time = 100, m.measured->sampled_time = 4000;
  gv::write_measurement(h.stored_measurement(plan.runs[0]), m);
  std::ofstream(h.stored_profiles(plan.runs[0])) << "";  // present (not read by the estimate)
  h.estimate(plan);
  const gv::RunRecord& r = plan.runs[0];
  EXPECT_EQ(r.estimate_from, "previous run");
  const double N = static_cast<double>(r.c.dsmc.N), bt = r.c.sampling.block_time;
  EXPECT_EQ(N, 10000.0);
  EXPECT_EQ(bt, 50.0);
  EXPECT_EQ(r.accuracy->min_blocks, 4);
  EXPECT_EQ(r.accuracy->max_blocks, 16);
  EXPECT_EQ(r.accuracy->expected_blocks, 8);
  EXPECT_NEAR(r.estimate_cpu_s, 10.0 / (1000.0 * 4100) * N * (100 + 8 * bt), 1e-9);
}

TEST(Harness, EachRunIsMeasuredOnceAndReused) {
  // A stored run (profiles) is measured once; the measurement is stored beside it and the next
  // judging reads it without re-reducing (the stored JSON is what is judged).
  const fs::path root = fs::path(testing::TempDir()) / "harness_reuse";
  fs::remove_all(root);
  fs::create_directories(root / "cases");
  fs::create_directories(root / "runs");
  std::ofstream(root / "cases" / "presets.toml") << "[ci]\ncases = [\"*\"]\n";
  std::ofstream(root / "cases" / "flat.toml")
      << "methods = [\"dsmc\"]\n[physics]\nalpha = 1.0\nT_ratio = 1.0\n[dsmc]\nN = 10000\n"
         "[[rules]]\nquantity = \"p_uniform\"\nreference = \"exact\"\nn_sigma = 4\n"
         "tol_abs = 0.001\nsource = \"test\"\n";
  gs::LayerProfiles prof = uniform_profiles(1e-3);
  prof.meta.case_name = "flat";
  prof.meta.method = "dsmc";
  gs::write_profiles((root / "runs" / "flat.dsmc.h5").string(), prof);
  gv::HarnessOptions o;
  o.library = (root / "cases").string();
  o.preset = "ci";
  o.runs_dir = (root / "runs").string();
  o.baselines_dir = (root / "bl").string();
  o.mode = gv::RunMode::reuse_only;
  o.progress = false;
  const gv::Harness h(o);
  gv::Plan plan = h.plan();
  h.execute(plan);
  ASSERT_TRUE(fs::exists(root / "runs" / "flat.dsmc.measured.json"));
  auto rep = h.judge(plan);
  ASSERT_EQ(rep.runs[0].verdicts.size(), 1u);
  EXPECT_EQ(rep.runs[0].verdicts[0].outcome, gv::Outcome::pass) << rep.runs[0].verdicts[0].message;
  // Change the stored measurement: the next judging reads it (a failing value), not the profiles.
  gv::Measurement m = gv::read_measurement((root / "runs" / "flat.dsmc.measured.json").string());
  m.profile[Quantity::p_uniform].v.value = 0.5;
  gv::write_measurement((root / "runs" / "flat.dsmc.measured.json").string(), m);
  plan = h.plan();
  h.execute(plan);
  rep = h.judge(plan);
  EXPECT_EQ(rep.runs[0].verdicts[0].outcome, gv::Outcome::fail);
  fs::remove_all(root);
}

TEST(Vocabulary, EveryQuantityReachesJudgeResultsBaselineAndJson) {
  // Issue 11, item 1: every quantity of the vocabulary is judged by judge() (each allowed
  // measured and profile reference), written to results.h5 and baselines, and each measured
  // one is a run-JSON key.
  const gv::Measurement m = synthetic_measurement("syn");
  gv::Baseline b;
  b.commit = "x";
  for (Quantity q : gc::all_quantities())
    if (const auto v = gv::value_of(m, q)) b.values[q] = *v;
  b.flow_class = "CTy";
  const gv::Measurement peer = m;
  gv::JudgeContext ctx;
  ctx.expected_class = "CTy";
  ctx.baseline = &b;
  ctx.peers[gc::Method::edmd] = &peer;
  const auto j = gv::run_json(*m.measured);
  const auto base = gv::make_baseline(m, gc::Case{}, gc::Method::dsmc, 1, {}, {"ci", "", "", ""});
  for (Quantity q : gc::all_quantities()) {
    const gc::QuantityInfo i = gc::info(q);
    SCOPED_TRACE(std::string(i.name));
    if (i.scope == gc::Scope::sweep) continue;  // Sweep.TransitionLocatedAndComparedWithGradALTu
    for (Reference r : gc::all_references()) {
      if (!gc::allows(q, r)) continue;
      gc::Rule rl = rule("x", q, r, 2);
      rl.value = 0.0;
      if (gc::as_method(r)) rl.methods = {gc::Method::dsmc};
      const auto v = gv::judge(m, gc::Method::dsmc, {rl}, ctx);
      ASSERT_EQ(v.size(), 1u) << gc::name(r);
      EXPECT_EQ(v[0].quantity, i.name);
    }
    if (i.scope == gc::Scope::measured) {
      ASSERT_NE(gv::field(*m.measured, q), nullptr) << "a measured quantity without its field";
      EXPECT_TRUE(j.contains(std::string(i.name)));
      EXPECT_TRUE(base["result"].contains(std::string(i.name)) ||
                  !std::isfinite(gv::value_of(m, q)->value));
    }
    if (i.scope == gc::Scope::profile && gv::value_of(m, q)) {
      EXPECT_TRUE(base["result"].contains(std::string(i.name)));
    }
  }
}

TEST(Vocabulary, ValidationReadmeHoldsTheGeneratedTable) {
  // validation/README.md documents the vocabulary with the table `granval vocabulary` prints
  // from cases::info (regenerate with that command): the docs cannot drift from the code.
  const auto r = cli_test::run_granval("vocabulary");
  ASSERT_EQ(r.status, 0);
  std::ifstream in(std::string(GRANVAL_SOURCE_DIR) + "/validation/README.md");
  const std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(readme.find(r.out), std::string::npos)
      << "validation/README.md lacks the current `granval vocabulary` table:\n"
      << r.out;
}

TEST(Harness, ResultsH5ReadableByH5py) {
  // results.h5 is written through a temp name and readable by h5py: runs/<case>.<method>/
  // measured/<q> = [value, err] for every available quantity, verdicts, rule power, theory
  // lines. Skipped without h5py.
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0) GTEST_SKIP() << "no h5py";
  gv::ValidationReport rep;
  rep.preset = "ci";
  gv::RunRecord r = record("system_C", synthetic_measurement("system_C"));
  r.profiles = uniform_profiles(1e-3);
  const gc::Rule pu = rule("p", Quantity::p_uniform, Reference::exact, 4, 0.001);
  r.verdicts = gv::judge(*r.measurement, gc::Method::dsmc, {pu}, {});
  rep.runs.push_back(r);
  rep.power = gv::rule_power(rep);
  const std::string path = testing::TempDir() + "/test_results.h5";
  gv::write_results_h5(path, rep);
  const std::string py =
      "import h5py,sys\n"
      "f=h5py.File(sys.argv[1],'r')\n"
      "g=f['runs/system_C.dsmc']\n"
      "assert g['measured/gamma'].shape==(2,)\n"
      "assert 'p_uniform' in g['measured'] and 'T_lo' in g['measured']\n"
      "assert g['profiles/T'].shape==(16,25)\n"
      "v=g['verdicts/outcome'][:]\n"
      "assert (v[0].decode() if isinstance(v[0],bytes) else v[0]) in ('pass','fail')\n"
      "assert 'status' in f['rule_power']\n"
      "t=f['theory/d3_alpha0.9']\n"
      "assert abs(t.attrs['a_LTu']-0.3587)<1e-3\n"
      "print('ok')\n";
  const std::string script = testing::TempDir() + "/test_results.py";
  std::ofstream(script) << py;
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + path).c_str()), 0);
}

TEST(Baseline, OnlyBaselineUpdateWrites) {
  // `granval validate` never writes baselines, even on a passing run; `granval baseline
  // update` does, per preset. A library with one case is judged on stored profiles.
  const fs::path bin = fs::path(GRANVAL_BINARY_DIR) / "bin" / "granval";
  if (!fs::exists(bin)) GTEST_SKIP() << "granval binary not built";
  const fs::path root = fs::path(testing::TempDir()) / "test_baseline_writer";
  fs::remove_all(root);
  fs::create_directories(root / "cases");
  fs::create_directories(root / "runs");
  std::ofstream(root / "cases" / "presets.toml") << "[ci]\ncases = [\"*\"]\nN_scale = 1.0\n";
  std::ofstream(root / "cases" / "flat.toml")
      << "methods = [\"dsmc\"]\n[physics]\nalpha = 1.0\nT_ratio = 1.0\n[dsmc]\nN = 10000\n"
         "[[rules]]\nid = \"p\"\nquantity = \"p_uniform\"\nreference = \"exact\"\n"
         "n_sigma = 4\ntol_abs = 0.001\nsource = \"test\"\n"
         "[[rules]]\nid = \"p_base\"\nquantity = \"p_uniform\"\nreference = \"baseline\"\n"
         "kind = \"regression\"\nn_sigma = 3\nsource = \"test\"\n";
  gs::LayerProfiles p = uniform_profiles(1e-3);
  p.meta.case_name = "flat";
  p.meta.method = "dsmc";
  gs::write_profiles((root / "runs" / "flat.dsmc.h5").string(), p);
  const std::string common = " --preset ci --library " + (root / "cases").string() + " --runs " +
                             (root / "runs").string() + " --baselines " + (root / "bl").string();
  const std::string v = bin.string() + " validate --reuse-only --no-figures --no-theory --out " +
                        (root / "out").string() + common + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(v.c_str()), 0);
  EXPECT_FALSE(fs::exists(root / "bl")) << "validate wrote a baseline";
  const std::string u = bin.string() + " baseline update --reuse" + common + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(u.c_str()), 0);
  const fs::path file = root / "bl" / "ci" / "flat.dsmc.json";
  ASSERT_TRUE(fs::exists(file));
  const auto b = gv::read_baseline((root / "bl").string(), "ci", "flat", gc::Method::dsmc);
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->values.count(Quantity::p_uniform));
  const auto before = fs::last_write_time(file);
  EXPECT_EQ(std::system(v.c_str()), 0);
  EXPECT_EQ(fs::last_write_time(file), before);
  fs::remove_all(root);
}
