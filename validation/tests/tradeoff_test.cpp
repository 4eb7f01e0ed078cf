// Unit tests of the trade study's analysis and of the planning it feeds (tradeoff.hpp,
// trade_model.hpp): points built by hand with a known bias law are fitted back exactly; the
// power switches only when the data show the other order; the Pareto front, the schedule
// against a budget, the cost estimate and the duration parser.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "granval/cases/load.hpp"
#include "granval/sim/simulator.hpp"
#include "granval/validation/harness.hpp"
#include "granval/validation/trade_model.hpp"
#include "granval/validation/tradeoff.hpp"

using namespace granval;
using namespace granval::validation;
using cases::Quantity;

namespace {

// Two knobs: dt (x = dt, order 2) and cells (x = 1/cells, order 2); γ = g0 + c_t dt² + c_x Δx²
// exactly, every point with σ = 1e-4, CPU ∝ 1/dt.
TradeStudy synthetic(double g0, double ct, double cx) {
  TradeStudy s;
  s.case_name = "synthetic", s.method = "dsmc", s.N_ref = 1000, s.seeds = 1;
  s.knobs = {{"dsmc.dt_per_tcoll", {0.05, 0.1, 0.2, 0.4}, 0.05, false, "dt/t_coll", 2},
             {"dsmc.cells_per_mfp", {1.5, 3, 6}, 3, true, "dx/lambda", 2}};
  const auto point = [&](int varied, double dt, double cells) {
    TradePoint p;
    p.varied = varied, p.knob = {dt, cells}, p.runs = 1;
    p.cpu_s = 1.0 / dt, p.particle_time = 1000.0 * 100, p.sampled_particle_time = 1000.0 * 50;
    const double dx = 1.0 / cells;
    for (Quantity q : trade_quantities()) p.q[q] = {g0 + ct * dt * dt + cx * dx * dx, 1e-4};
    return p;
  };
  s.points = {point(-1, 0.05, 3), point(0, 0.1, 3), point(0, 0.2, 3), point(0, 0.4, 3),
              point(1, 0.05, 1.5), point(1, 0.05, 6)};
  analyse(s);
  return s;
}

}  // namespace

TEST(TradeStudy, FitsAKnownBiasLawBackAndExtrapolates) {
  const TradeStudy s = synthetic(-0.01, 0.02, -0.003);
  const auto& f = s.fits.at(Quantity::gamma);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].power, 2);
  EXPECT_NEAR(f[0].c, 0.02, 1e-9);
  EXPECT_EQ(f[1].power, 2);
  EXPECT_NEAR(f[1].c, -0.003, 1e-9);
  EXPECT_NEAR(f[0].chi2_dof, 0.0, 1e-9);
  EXPECT_GT(f[0].chi2_dof_other, 1.0);  // a linear law does not fit quadratic data
  EXPECT_NEAR(s.extrapolated.at(Quantity::gamma).value, -0.01, 1e-9);
  // The reference's bias: c_t 0.05² + c_x (1/3)².
  EXPECT_NEAR(s.bias(Quantity::gamma, s.points[0]), 0.02 * 0.0025 - 0.003 / 9, 1e-12);
  // Noise constant σ sqrt(N T_sampled) = 1e-4 sqrt(5e4); cost ∝ dt^-1.
  EXPECT_NEAR(s.noise.at(Quantity::gamma), 1e-4 * std::sqrt(5e4), 1e-12);
  EXPECT_NEAR(s.cost_power[0], -1.0, 1e-9);
  EXPECT_NEAR(s.cost_power[1], 0.0, 1e-9);
}

TEST(TradeStudy, ParetoFrontKeepsOnlyUndominatedPoints) {
  const TradeStudy s = synthetic(0.0, 0.02, -0.003);
  const std::vector<std::size_t> front = pareto_front(s, Quantity::gamma);
  ASSERT_FALSE(front.empty());
  // Along the front CPU rises and total error falls.
  for (std::size_t i = 1; i < front.size(); ++i) {
    EXPECT_GT(s.points[front[i]].cpu_s, s.points[front[i - 1]].cpu_s);
  }
  // dt = 0.4 (the cheapest, bias 0.0032) is on it; no point off the front is both cheaper and
  // more accurate than a point on it.
  EXPECT_EQ(front.front(), 3u);
}

TEST(TradeStudy, ReportAndModelNameEveryKnobAndQuantity) {
  const TradeStudy s = synthetic(-0.01, 0.02, -0.003);
  const std::string report = trade_report(s, Quantity::gamma);
  EXPECT_NE(report.find("dsmc.cells_per_mfp"), std::string::npos);
  EXPECT_NE(report.find("Alexander, Garcia & Alder 1998"), std::string::npos);
  const std::string model = trade_model_toml(s, "granval tradeoff test");
  for (Quantity q : trade_quantities())
    EXPECT_NE(model.find("name = \"" + std::string(cases::name(q)) + "\""), std::string::npos);
  // The model reads back as the harness's trade model with the same cost figures.
  const std::string dir = ::testing::TempDir() + "/trade_models";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/dsmc.toml") << model;
  const auto m = load_trade_model(dir, cases::Method::dsmc);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->cost_rate, s.cost_rate, 1e-3 * s.cost_rate);
  ASSERT_EQ(m->knobs.size(), 2u);
  EXPECT_NEAR(m->knobs[0].cost_power, -1.0, 1e-3);
  EXPECT_FALSE(load_trade_model(dir, cases::Method::edmd));
}

TEST(TradeModel, BiasAtACasesSettings) {
  // Σ c·x^p over the knobs, x = 1/value for inverse knobs, errors in quadrature.
  TradeModel m;
  m.method = "dsmc", m.cost_rate = 1e-6;
  m.knobs = {{"dsmc.dt_per_tcoll", 0.05, 0, false}, {"dsmc.cells_per_mfp", 3, 0, true},
             {"dsmc.N", 2e4, 0, true}};
  m.quantities = {{"eta", 7.7, 0.98,
                   {{"dsmc.dt_per_tcoll", 2, 0.02, 0.008},
                    {"dsmc.cells_per_mfp", 2, 0.05, 0.003},
                    {"dsmc.N", 1, 9.0, 14.0}}}};
  cases::Case c = cases::load_case(std::string(GRANVAL_SOURCE_DIR) + "/cases/system_A.toml");
  c.dsmc.dt_per_tcoll = 0.2, c.dsmc.cells_per_mfp = 2, c.dsmc.N = 10000;
  const auto b = model_bias(m, c);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_NEAR(b[0].value, 0.02 * 0.04 + 0.05 * 0.25 + 9.0 / 1e4, 1e-15);
  EXPECT_NEAR(b[0].err,
              std::sqrt(std::pow(0.008 * 0.04, 2) + std::pow(0.003 * 0.25, 2) +
                        std::pow(14.0 / 1e4, 2)),
              1e-15);
}

TEST(TradeModel, EstimateScalesWithNTimeAndKnobs) {
  TradeModel m;
  m.method = "dsmc", m.cost_rate = 1e-6;
  m.knobs = {{"dsmc.dt_per_tcoll", 0.05, -1.0}};
  cases::Case c = cases::load_case(std::string(GRANVAL_SOURCE_DIR) + "/cases/system_A.toml");
  const double T = expected_sim_time(c);
  EXPECT_EQ(T, 250.0 + 16 * 50.0);  // warmup_min 200 < the typical 250; 16 blocks of 50
  c.dsmc.dt_per_tcoll = 0.05;  // the model's reference
  EXPECT_NEAR(estimate_cpu(m, c, cases::Method::dsmc), 1e-6 * 200000 * T, 1e-6);
  c.dsmc.dt_per_tcoll = 0.1;  // cost ∝ dt^-1
  EXPECT_NEAR(estimate_cpu(m, c, cases::Method::dsmc), 0.5e-6 * 200000 * T, 1e-6);
}

TEST(TradeModel, ScheduleAgainstABudget) {
  Plan plan;
  for (double e : {100.0, 100.0, 50.0, 300.0}) {
    RunRecord r;
    r.estimate_cpu_s = e;
    plan.runs.push_back(r);
  }
  // Largest first on two workers: 300 | 100, then 100 and 50 on the second (250).
  const Schedule s = schedule(plan, 2, 200.0);
  EXPECT_EQ(s.eta_s, 300.0);
  EXPECT_EQ(s.cpu_s, 550.0);
  EXPECT_EQ(s.over, (std::vector<std::size_t>{2, 3}));
  EXPECT_TRUE(schedule(plan, 2, 0.0).over.empty());  // no budget
}

TEST(TradeModel, TheLammpsRunsAreOneTask) {
  // LAMMPS runs one at a time in a process: its runs go in sequence on one worker, so two
  // workers never wait on each other; tasks by estimated CPU, largest first.
  const auto built = sim::simulator_names();
  if (std::find(built.begin(), built.end(), "lammps") == built.end())
    GTEST_SKIP() << "LAMMPS not built";
  Plan plan;
  const std::pair<cases::Method, double> runs[] = {{cases::Method::dsmc, 100},
                                                   {cases::Method::lammps, 80},
                                                   {cases::Method::edmd, 120},
                                                   {cases::Method::lammps, 70}};
  for (const auto& [m, e] : runs) {
    RunRecord r;
    r.method = m, r.estimate_cpu_s = e;
    plan.runs.push_back(r);
  }
  EXPECT_EQ(run_order(plan), (std::vector<std::vector<std::size_t>>{{1, 3}, {2}, {0}}));
  EXPECT_EQ(schedule(plan, 2, 0).eta_s, 220.0);  // 80 + 70 | 120 + 100
}

TEST(TradeModel, ABudgetCutsTheSamplingBeyondTheLeastBlocks) {
  // Runs of 1000 CPU-s at 64 planned blocks of 50 after a warm-up of 250: at their least 16
  // blocks 1000 × 1050/3450 = 304.3 each, so 695.7 beyond them. On one worker, a budget of
  // 1000 s keeps the same cap x of that for both: 2 (304.3 + x) = 1000, x = 195.7, allowance 500.
  const auto make_plan = [](std::vector<double> costs) {
    Plan plan;
    for (const double e : costs) {
      RunRecord r;
      r.estimate_cpu_s = e;
      r.accuracy = AccuracyPlan{};
      r.accuracy->min_blocks = 16, r.accuracy->expected_blocks = 64;
      plan.runs.push_back(r);
    }
    return plan;
  };
  const double least = 1050.0 / 3450;  // of a run's estimate
  Plan plan = make_plan({1000, 1000});
  const BudgetFit f = fit_budget(plan, 1, 1000);
  ASSERT_TRUE(f.fits);
  EXPECT_NEAR(f.least.eta_s, 2000.0 * least, 1e-9);
  EXPECT_NEAR(f.cap_s, 500 - 1000 * least, 1e-6);
  EXPECT_LE(f.fitted.eta_s, 1000.0);
  EXPECT_EQ(f.cut, (std::vector<std::size_t>{0, 1}));
  for (const RunRecord& r : plan.runs) EXPECT_NEAR(r.cpu_allowance_s, 500.0, 1e-6);
  // A cheap run beside an expensive one keeps all its needs; the expensive one is cut. One
  // worker, 1000 s: 100 + 304.3 + x = 1000 → x = 595.7, under the 695.7 the big run asks.
  Plan mixed = make_plan({100, 1000});
  const BudgetFit m = fit_budget(mixed, 1, 1000);
  ASSERT_TRUE(m.fits);
  EXPECT_NEAR(m.cap_s, 900 - 1000 * least, 1e-6);
  EXPECT_EQ(m.cut, (std::vector<std::size_t>{1}));
  EXPECT_EQ(mixed.runs[0].cpu_allowance_s, 0.0);
  EXPECT_NEAR(mixed.runs[1].cpu_allowance_s, 900.0, 1e-6);
  Plan small = make_plan({1000, 1000});
  EXPECT_FALSE(fit_budget(small, 1, 500).fits);  // the least blocks take 608.7
  EXPECT_EQ(small.runs[0].cpu_allowance_s, 0.0);
  Plan whole = make_plan({1000, 1000});
  const BudgetFit w = fit_budget(whole, 2, 1000);  // 1000 | 1000: fits uncut
  EXPECT_TRUE(w.fits);
  EXPECT_TRUE(std::isinf(w.cap_s));
  EXPECT_TRUE(w.cut.empty());
}

TEST(TradeModel, ParsesDurations) {
  EXPECT_EQ(parse_duration("90"), 90.0);
  EXPECT_EQ(parse_duration("90s"), 90.0);
  EXPECT_EQ(parse_duration("20m"), 1200.0);
  EXPECT_EQ(parse_duration("1.5h"), 5400.0);
  for (const char* bad : {"", "m", "-5m", "10d", "nan", "0"})
    EXPECT_THROW(parse_duration(bad), std::invalid_argument) << bad;
}

TEST(TradeModel, CollisionRateOfAUniformGasAndOfTheWalls) {
  // Without walls the gas is uniform at T = 1, n = n̄: ν = c̄ = sqrt(8/π) per λ̄ (d = 3),
  // sqrt(π/2) (d = 2).
  cases::Case c =
      cases::load_case(std::string(GRANVAL_SOURCE_DIR) + "/cases/homogeneous_cooling.toml");
  EXPECT_NEAR(collision_rate(c), std::sqrt(8.0 / std::numbers::pi), 1e-9);
  c.physics.d = 2;
  EXPECT_NEAR(collision_rate(c), std::sqrt(std::numbers::pi / 2.0), 1e-9);
  // Between walls the densest, coldest gas sets it: above the uniform value (n/n̄ > 1 at the
  // cold wall), and a model of the same case scales nothing.
  const cases::Case a = cases::load_case(std::string(GRANVAL_SOURCE_DIR) + "/cases/system_A.toml");
  TradeModel m;
  m.collision_rate = collision_rate(a);
  EXPECT_GT(m.collision_rate, std::sqrt(8.0 / std::numbers::pi));
  EXPECT_DOUBLE_EQ(rate_ratio(m, a), 1.0);
  m.collision_rate = 0;  // an older model without the field: no scaling
  EXPECT_EQ(rate_ratio(m, a), 1.0);
}
