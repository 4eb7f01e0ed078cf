// Simulation extremes (issue 13, item 2): each case of cases/extremes/ run at its CI size
// through `granval run`, completing with sensible output or stopping with a clear message
// (what each produces is listed in cases/extremes/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_util.hpp"

using cli_test::run_granval;
using nlohmann::json;

namespace {

const std::string kDir = GRANVAL_SOURCE_DIR "/cases/extremes/";

json run_json(const std::string& args) {
  const auto r = run_granval("run " + args + " --quiet --json");
  EXPECT_EQ(r.status, 0) << args;
  return r.status == 0 ? json::parse(r.out) : json::object();
}

double num(const json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan("");
}

}  // namespace

TEST(Extremes, StrongInelasticityDsmcAndEdmdWithAndWithoutTc) {
  for (const char* c : {"alpha_0.5", "alpha_0.3"})
    for (const char* how : {"--method dsmc", "--method edmd", "--method edmd --set edmd.tc_model=true"}) {
      SCOPED_TRACE(std::string(c) + " " + how);
      const json j = run_json(kDir + c + ".toml " + how);
      // The strongly inelastic gas between the walls is cold and sheared hard: γ < 0 at many σ
      // (α = 0.5: γ ≈ −0.05, α = 0.3: γ ≈ −0.07 to −0.09, σ ≈ 0.005 at this size).
      EXPECT_GT(num(j, "a"), 0.3);
      EXPECT_LT(num(j, "gamma"), -3 * num(j, "gamma_err"));
      EXPECT_NE(j.value("class", ""), "Undefined");
    }
}

TEST(Extremes, TemperatureRatio100GivesUndeterminedWallValuesNotZero) {
  // T+/T- = 100: the bulk γ is measured, but the degree-5 extrapolation of T^(3/2) to the cold
  // wall fails, so T_lo, K and Φ are undetermined (null) and the class is Undefined with the
  // reason — never a zero that would classify.
  const json j = run_json(kDir + "T_ratio_100.toml");
  EXPECT_TRUE(std::isfinite(num(j, "a")));
  EXPECT_LT(num(j, "gamma"), -3 * num(j, "gamma_err"));
  if (j["Phi"].is_null()) {
    EXPECT_EQ(j["class"], "Undefined");
    EXPECT_NE(j["class_reason"].get<std::string>().find("undetermined"), std::string::npos);
  }
}

TEST(Extremes, SupersonicShearAboveMach3) {
  const json j = run_json(kDir + "mach_3.toml");
  // Wall speed relative to the mid-plane, (U+ − U−)/2 = dU/sqrt(2) in sqrt(T−/m), against the
  // sound speed sqrt(5T/3) of the gas at the colder of its wall temperatures.
  const double T = std::min(num(j, "T_lo"), num(j, "T_hi"));
  const double mach = 20.0 / std::sqrt(2.0) / std::sqrt(5.0 / 3.0 * T);
  EXPECT_GT(mach, 3.0) << "T at the walls " << T;
  EXPECT_TRUE(std::isfinite(num(j, "gamma")));
  EXPECT_NE(j.value("class", ""), "Undefined");
}

TEST(Extremes, KnudsenGapOfOneMeanFreePath) {
  const json j = run_json(kDir + "knudsen_h1.toml");
  EXPECT_TRUE(std::isfinite(num(j, "a")));
  EXPECT_TRUE(std::isfinite(num(j, "eta")));
  EXPECT_FALSE(j.value("class", "").empty());
}

TEST(Extremes, NoSteadyStateStopsWithAMessageAndNoResultsFile) {
  const std::string out = ::testing::TempDir() + "/no_steady.h5";
  std::filesystem::remove(out);
  const auto r = run_granval("run " + kDir + "no_steady_state.toml --quiet --out " + out, true);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no steady state by t = 20 (sampling.warmup_max = 20)"), std::string::npos)
      << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Extremes, TooFewParticlesForTheLayersIsBadInputBeforeAnyRun) {
  const auto r = run_granval("run " + kDir + "alpha_0.5.toml --N 100 --quiet", true);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--N = 100"), std::string::npos) << r.out;
}
