// Unit tests of the validation harness (report.hpp): the tolerance comparator, the
// profile-level rules, sweep rules, baselines, the table and the exit status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "granval/cases/load.hpp"
#include "granval/sim/h5io.hpp"
#include "granval/theory/coefficients.hpp"
#include "granval/validation/report.hpp"

namespace gv = granval::validation;
namespace gc = granval::cases;
namespace gs = granval::sim;
namespace fs = std::filesystem;

namespace {

gc::Rule rule(const std::string& id, const std::string& q, const std::string& ref, double n_sigma,
              double tol_abs = 0, double tol_rel = 0, bool known = false) {
  gc::Rule r;
  r.id = id;
  r.quantity = q;
  r.reference = ref;
  r.kind = "statistical";
  r.n_sigma = n_sigma;
  r.tol_abs = tol_abs;
  r.tol_rel = tol_rel;
  r.known_deviation = known;
  r.source = "test";
  return r;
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
      const double T = 1.0 + noise * N(g);
      const double P = (1.0 + p_slope * y) * (1.0 + noise * N(g));
      p.at(gs::Field::n, b, l) = 1.0;
      p.at(gs::Field::T, b, l) = T;
      p.at(gs::Field::ux, b, l) = noise * N(g);
      p.at(gs::Field::Pxx, b, l) = P;
      p.at(gs::Field::Pyy, b, l) = P;
      p.at(gs::Field::Pzz, b, l) = P;
      p.at(gs::Field::n_particles, b, l) = 400;
    }
  return p;
}

gv::Measured fake_measured(double gamma, double gamma_err) {
  gv::Measured m;
  m.case_name = "fake";
  m.method = "dsmc";
  m.a = {0.3, 0.01};
  m.gamma = {gamma, gamma_err};
  m.Phi = {-0.05, 0.005};
  m.eta = {1.1, 0.02};
  m.classification.cls = granval::theory::FlowClass::CTu_XTy;
  m.convention = gv::kConvention;
  return m;
}

}  // namespace

TEST(Harness, CompareValuePassesWithinToleranceFailsOutside) {
  // The comparator of cases/README.md: |diff| <= n_sigma·sqrt(e1² + e2²) + tol_abs +
  // tol_rel·|ref|, known deviations reported as such; each part of the tolerance must matter.
  const auto r = rule("x", "gamma", "grad", 2.0, 0.01, 0.1);
  // allowed = 2·5 + 0.01 + 0.1·1 = 10.11 (errors 3 and 4 combine to 5)
  auto v = gv::compare_value(r, 11.1, 3, 1.0, 4);
  EXPECT_DOUBLE_EQ(v.allowed, 10.11);
  EXPECT_EQ(v.outcome, gv::Outcome::pass);
  v = gv::compare_value(r, 11.2, 3, 1.0, 4);
  EXPECT_EQ(v.outcome, gv::Outcome::fail);
  EXPECT_NE(v.message.find("diff 10.2"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("test"), std::string::npos) << "message names the source";
  EXPECT_EQ(gv::compare_value(rule("x", "q", "grad", 0, 0.5), 1.4, 0, 1.0, 0).outcome,
            gv::Outcome::pass);
  EXPECT_EQ(gv::compare_value(rule("x", "q", "grad", 0, 0.5), 1.6, 0, 1.0, 0).outcome,
            gv::Outcome::fail);
  EXPECT_EQ(gv::compare_value(rule("x", "q", "grad", 0, 0, 0.1, true), 1.2, 0, 1.0, 0).outcome,
            gv::Outcome::known_deviation);
  EXPECT_EQ(gv::compare_value(r, NAN, 1, 1.0, 0).outcome, gv::Outcome::fail);
  // Missing error counts as zero and is said.
  v = gv::compare_value(rule("x", "q", "grad", 2.0), 1.0, NAN, 1.0, 0);
  EXPECT_EQ(v.outcome, gv::Outcome::pass);
  EXPECT_NE(v.message.find("no error estimate"), std::string::npos);
}

TEST(Harness, PressureUniformityDetectsGradient) {
  // p_uniform (slope·h/p̄ over the bulk) is 0 within its block error for a uniform gas and
  // picks up a 5% change across the channel. Noise 1e-3 per layer: error ~1e-3/sqrt(16·19).
  const auto flat = gv::harness_quantity(uniform_profiles(1e-3), "p_uniform");
  EXPECT_NEAR(flat.v.value, 0.0, 4 * flat.v.err);
  EXPECT_LT(flat.v.err, 5e-4);
  const auto grad = gv::harness_quantity(uniform_profiles(1e-3, 0.05), "p_uniform");
  // Bulk spans layers 2..20 of 25, the linear fit recovers the full-h slope: 0.05.
  EXPECT_NEAR(grad.v.value, 0.05, 4 * grad.v.err);
  const auto T = gv::harness_quantity(uniform_profiles(1e-3), "T_uniform");
  EXPECT_NEAR(T.v.value, 1.0, 4 * T.v.err);
  EXPECT_EQ(T.expected, 1.0);
}

TEST(Harness, HaffFitRecoversCoolingRate) {
  // For block averages of exact Haff decay T = T0/(1 + ζ0 t/2)², the fit returns
  // ζ* = ζ0/ν0 (c_η = 1) to rounding; ζ0 chosen as the Maxwellian ζ*(0.9) ν0.
  gs::LayerProfiles p = uniform_profiles(0, 0, 10, 5);
  p.meta.alpha = 0.9;
  const double Lambda3 = 5.0 / (16.0 * std::sqrt(M_PI));
  const double nsig = p.meta.n_mean;  // σ = 1
  const double T0 = 2.0, zstar = granval::theory::zeta_star(0.9, 3);
  const double zeta0 = zstar * nsig * std::sqrt(T0) / Lambda3, c = zeta0 / 2;
  p.meta.warmup_time = 3.0;
  for (int b = 0; b < p.n_blocks; ++b) {
    const double t1 = 3.0 + b * p.meta.block_time, t2 = t1 + p.meta.block_time;
    for (int l = 0; l < p.n_layers; ++l)
      p.at(gs::Field::T, b, l) = T0 / ((1 + c * t1) * (1 + c * t2));
  }
  const auto h = gv::harness_quantity(p, "haff_zeta");
  EXPECT_NEAR(h.v.value, zstar, 1e-6 * zstar);
  EXPECT_DOUBLE_EQ(h.expected, zstar);
}

TEST(Baseline, ComparePassesWithinCombinedErrorFailsOutside) {
  // A "baseline" rule compares with the committed result within n_sigma of the combined error
  // (3σ here: sqrt(0.003² + 0.004²) = 0.005 → allowed 0.015); other presets and missing files
  // skip, never fail or rewrite.
  gv::CaseRun run;
  run.c.name = "fake";
  run.method = "dsmc";
  run.c.rules = {rule("gamma_baseline", "gamma", "baseline", 3.0)};
  run.c.rules[0].kind = "regression";
  run.measured = fake_measured(-0.020, 0.003);
  nlohmann::json b = {{"case", "fake"},
                      {"method", "dsmc"},
                      {"preset", "ci"},
                      {"commit", "abc"},
                      {"result", {{"gamma", {{"value", -0.034}, {"err", 0.004}}}}}};
  auto v = gv::judge_run(run, b, "ci");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].outcome, gv::Outcome::pass) << v[0].message;
  EXPECT_DOUBLE_EQ(v[0].allowed, 0.015);
  b["result"]["gamma"]["value"] = -0.036;
  v = gv::judge_run(run, b, "ci");
  EXPECT_EQ(v[0].outcome, gv::Outcome::fail) << v[0].message;
  EXPECT_NE(v[0].message.find("baseline@abc"), std::string::npos) << v[0].message;
  EXPECT_EQ(gv::judge_run(run, b, "release")[0].outcome, gv::Outcome::skipped);
  EXPECT_EQ(gv::judge_run(run, std::nullopt, "ci")[0].outcome, gv::Outcome::skipped);
}

TEST(Baseline, RecordHasProvenanceAndRoundTrips) {
  // A baseline file holds the result with errors plus commit, date, command, seed, settings;
  // written through write_baseline and read back identically.
  gv::CaseRun run;
  run.c = gc::load_case(std::string(GRANVAL_SOURCE_DIR) + "/cases/system_C.toml");
  run.method = "dsmc";
  run.seed = 42;
  run.measured = fake_measured(-0.02, 0.003);
  const auto j = gv::make_baseline(run, "ci", "granval baseline update", "c0ffee", "2026-01-01");
  for (const char* k :
       {"case", "method", "preset", "commit", "date", "command", "seed", "settings", "result"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["settings"]["N"], 200000);
  EXPECT_EQ(j["result"]["gamma"]["err"], 0.003);
  EXPECT_EQ(j["result"]["class"], "CTu/XTy");
  const std::string dir = std::string(GRANVAL_BINARY_DIR) + "/test_baselines_rt";
  fs::remove_all(dir);
  gv::write_baseline(dir, j);
  const auto back = gv::read_baseline(dir, "system_C", "dsmc");
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, j);
  EXPECT_FALSE(gv::read_baseline(dir, "system_D", "dsmc"));
  fs::remove_all(dir);
}

TEST(Harness, FailedRunFailsEveryRuleAndSetsExitStatus) {
  // A run that failed to simulate fails each of its rules (named), so the exit status is 1;
  // known deviations and skips alone keep it 0. The table names case, method, classes, a, γ, Φ.
  gv::ValidationReport rep;
  rep.preset = "ci";
  gv::CaseRun ok;
  ok.c.name = "system_C";
  ok.c.expected_class = "CTu/XTy";
  ok.method = "dsmc";
  ok.measured = fake_measured(-0.02, 0.003);
  ok.verdicts = {gv::compare_value(rule("g", "gamma", "grad", 2, 0, 0.1, true), 1.5, 0, 1.0, 0)};
  rep.runs.push_back(ok);
  EXPECT_EQ(gv::exit_status(rep), 0);
  gv::CaseRun bad;
  bad.c.name = "system_D";
  bad.method = "dsmc";
  bad.error = "steady state not reached by t = 1000";
  bad.c.rules = {rule("class", "class", "expected", 2), rule("p", "p_uniform", "exact", 3)};
  bad.verdicts = gv::judge_run(bad, std::nullopt, "ci");
  ASSERT_EQ(bad.verdicts.size(), 2u);
  for (const auto& v : bad.verdicts) {
    EXPECT_EQ(v.outcome, gv::Outcome::fail);
    EXPECT_NE(v.message.find("steady state not reached"), std::string::npos);
  }
  rep.runs.push_back(bad);
  EXPECT_EQ(gv::exit_status(rep), 1);
  const std::string t = gv::format_table(rep);
  EXPECT_NE(t.find("system_C"), std::string::npos);
  EXPECT_NE(t.find("CTu/XTy"), std::string::npos);
  EXPECT_NE(t.find("-0.02 ± 0.003"), std::string::npos) << t;
  EXPECT_NE(t.find("g=known-dev"), std::string::npos) << t;
  EXPECT_NE(t.find("class=FAIL"), std::string::npos) << t;
  EXPECT_NE(t.find("FAILED"), std::string::npos);
  const std::string md = gv::markdown_report(rep, {});
  EXPECT_NE(md.find("| system_D.dsmc | class | statistical | fail |"), std::string::npos) << md;
  EXPECT_NE(md.find("No figures"), std::string::npos);
}

TEST(Harness, RuleMethodsAndFilterSelectRules) {
  // Rules restricted to other methods, and rules not matching --rules, are not judged.
  gv::CaseRun run;
  run.c.name = "x";
  run.method = "dsmc";
  run.profiles = uniform_profiles(1e-3);
  run.c.rules = {rule("p_dsmc", "p_uniform", "exact", 4, 0.001),
                 rule("p_md", "p_uniform", "exact", 4, 0.001)};
  run.c.rules[1].methods = {"edmd"};
  auto v = gv::judge_run(run, std::nullopt, "ci");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].rule_id, "p_dsmc");
  EXPECT_EQ(v[0].outcome, gv::Outcome::pass) << v[0].message;
  EXPECT_TRUE(gv::judge_run(run, std::nullopt, "ci", "class*").empty());
  run.profiles = uniform_profiles(1e-3, 0.05);
  EXPECT_EQ(gv::judge_run(run, std::nullopt, "ci")[0].outcome, gv::Outcome::fail);
}

TEST(Harness, RulePresetsScopeJudging) {
  // A rule scoped to other presets (cases::Rule::presets) is skipped with its reason, and is
  // judged (here: fails) in the preset it names.
  gv::CaseRun run;
  run.c.name = "x";
  run.method = "dsmc";
  run.profiles = uniform_profiles(1e-3, 0.05);
  run.c.rules = {rule("p", "p_uniform", "exact", 4, 0.001)};
  run.c.rules[0].presets = {"release"};
  auto v = gv::judge_run(run, std::nullopt, "ci");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].outcome, gv::Outcome::skipped);
  EXPECT_NE(v[0].message.find("judged only in preset(s) release"), std::string::npos)
      << v[0].message;
  EXPECT_EQ(gv::judge_run(run, std::nullopt, "release")[0].outcome, gv::Outcome::fail);
}

TEST(Sweep, TransitionLocatedAndComparedWithGradALTu) {
  // γ changing sign between two members is located by linear interpolation and compared with
  // Grad's a_LTu(0.9) = 0.3587; members placed so the crossing is exactly at a_LTu (pass) or
  // 20% above it (fail at tol 10%); trend rules need a significant negative slope.
  const double aL = granval::theory::a_LTu(0.9, 3);
  gc::Sweep s;
  s.name = "series";
  gc::SweepRule tr;
  tr.id = "gamma_transition";
  tr.quantity = "gamma_transition";
  tr.reference = "grad";
  tr.kind = "theory-limitation";
  tr.n_sigma = 2;
  tr.tol_rel = 0.1;
  tr.source = "test";
  gc::SweepRule et = tr;
  et.id = "eta_trend";
  et.quantity = "eta_trend";
  et.reference = "sign";
  s.rules = {tr, et};
  const auto make = [&](double shift) {
    std::vector<gv::CaseRun> runs(3);
    const double as[3] = {0.2, aL * shift, 0.6};
    for (int i = 0; i < 3; ++i) {
      runs[i].c.name = "m" + std::to_string(i);
      runs[i].c.physics.alpha = 0.9;
      runs[i].method = "dsmc";
      gv::Measured m = fake_measured(0.1 * (as[i] - aL * shift), 1e-4);
      m.a = {as[i], 1e-4};
      m.eta = {1.3 - 0.5 * as[i], 0.01};
      runs[i].measured = m;
    }
    return runs;
  };
  auto runs = make(1.0);
  std::vector<const gv::CaseRun*> ptr;
  for (const auto& r : runs) ptr.push_back(&r);
  auto out = gv::judge_sweep(s, ptr);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].verdicts.size(), 2u);
  EXPECT_EQ(out[0].verdicts[0].outcome, gv::Outcome::pass) << out[0].verdicts[0].message;
  EXPECT_NEAR(out[0].verdicts[0].measured, aL, 1e-9);
  EXPECT_EQ(out[0].verdicts[1].outcome, gv::Outcome::pass) << out[0].verdicts[1].message;
  runs = make(1.2);
  ptr.clear();
  for (const auto& r : runs) ptr.push_back(&r);
  out = gv::judge_sweep(s, ptr);
  EXPECT_EQ(out[0].verdicts[0].outcome, gv::Outcome::fail) << out[0].verdicts[0].message;
  // No sign change at all: fail, saying so.
  for (auto& r : runs) r.measured->gamma.value = -0.01;
  out = gv::judge_sweep(s, ptr);
  EXPECT_EQ(out[0].verdicts[0].outcome, gv::Outcome::fail);
  EXPECT_NE(out[0].verdicts[0].message.find("no sign change"), std::string::npos);
  // Flat eta: the trend rule fails.
  for (auto& r : runs) r.measured->eta.value = 1.0;
  out = gv::judge_sweep(s, ptr);
  EXPECT_EQ(out[0].verdicts[1].outcome, gv::Outcome::fail) << out[0].verdicts[1].message;
  // A method that ran one member only (a cross-check) is not judged on the sweep.
  s.members = {"m0", "m1", "m2"};
  gv::CaseRun md = runs[1];
  md.method = "edmd";
  ptr.push_back(&md);
  out = gv::judge_sweep(s, ptr);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].method, "dsmc");
}

TEST(Harness, ResultsH5ReadableByH5py) {
  // results.h5 is written through a temp name and readable by h5py: runs/<case>.<method>/
  // measured/<q> = [value, err], profiles, verdicts, theory lines. Skipped without h5py.
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") != 0) GTEST_SKIP() << "no h5py";
  gv::ValidationReport rep;
  rep.preset = "ci";
  gv::CaseRun r;
  r.c.name = "system_C";
  r.method = "dsmc";
  r.measured = fake_measured(-0.02, 0.003);
  r.profiles = uniform_profiles(1e-3);
  r.c.rules = {rule("p", "p_uniform", "exact", 4, 0.001)};
  r.verdicts = gv::judge_run(r, std::nullopt, "ci");
  rep.runs.push_back(r);
  const std::string path = std::string(GRANVAL_BINARY_DIR) + "/test_results.h5";
  gv::write_results_h5(path, rep);
  const std::string py =
      "import h5py,sys,math\n"
      "f=h5py.File(sys.argv[1],'r')\n"
      "g=f['runs/system_C.dsmc']\n"
      "assert list(g['measured/gamma'][:])==[-0.02,0.003]\n"
      "assert g['profiles/T'].shape==(16,25)\n"
      "v=g['verdicts/outcome'][:]\n"
      "assert (v[0].decode() if isinstance(v[0],bytes) else v[0])=='pass'\n"
      "t=f['theory/d3_alpha0.9']\n"
      "assert abs(t.attrs['a_LTu']-0.3587)<1e-3\n"
      "assert t['a'].shape==t['gamma_grad'].shape\n"
      "print('ok')\n";
  const std::string script = std::string(GRANVAL_BINARY_DIR) + "/test_results.py";
  std::ofstream(script) << py;
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + path).c_str()), 0);
  fs::remove(path);
  fs::remove(script);
}

TEST(Baseline, OnlyBaselineUpdateWrites) {
  // `granval validate` never writes baselines, even on a passing run; `granval baseline
  // update` does. A library with one case is judged on stored (hand-made) profiles.
  const fs::path bin = fs::path(GRANVAL_BINARY_DIR) / "bin" / "granval";
  if (!fs::exists(bin)) GTEST_SKIP() << "granval binary not built";
  const fs::path root = fs::path(GRANVAL_BINARY_DIR) / "test_baseline_writer";
  fs::remove_all(root);
  fs::create_directories(root / "cases");
  fs::create_directories(root / "runs");
  std::ofstream(root / "cases" / "presets.toml") << "[ci]\ncases = [\"*\"]\nN_scale = 1.0\n";
  std::ofstream(root / "cases" / "flat.toml")
      << "methods = [\"dsmc\"]\n[physics]\nalpha = 1.0\nT_ratio = 1.0\n[dsmc]\nN = 10000\n"
         "[[rules]]\nid = \"p\"\nquantity = \"p_uniform\"\nreference = \"exact\"\nkind = "
         "\"statistical\"\nn_sigma = 4\ntol_abs = 0.001\nsource = \"test\"\n"
         "[[rules]]\nid = \"p_base\"\nquantity = \"p_uniform\"\nreference = \"baseline\"\nkind = "
         "\"regression\"\nn_sigma = 3\nsource = \"test\"\n";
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
  EXPECT_TRUE(fs::exists(root / "bl" / "flat.dsmc.json"));
  const auto b = gv::read_baseline((root / "bl").string(), "flat", "dsmc");
  ASSERT_TRUE(b);
  EXPECT_TRUE((*b)["result"].contains("p_uniform"));
  // Now the baseline rule is judged (not skipped), and validate still leaves the file alone.
  const auto before = fs::last_write_time(root / "bl" / "flat.dsmc.json");
  EXPECT_EQ(std::system(v.c_str()), 0);
  EXPECT_EQ(fs::last_write_time(root / "bl" / "flat.dsmc.json"), before);
  fs::remove_all(root);
}
