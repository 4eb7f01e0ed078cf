// Tests of the `granval theory` and `granval phase` subcommands
// (validation/src/cli/cmd_theory.cpp): the JSON keys other tools rely on, that the numbers are the
// theory library's, and that bad input gives a one-line error with exit status 2 (DESIGN
// conventions).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "granval/theory/coefficients.hpp"

namespace gt = granval::theory;

#include "cli_util.hpp"

namespace {

using cli_test::CliRun;
using cli_test::run_granval;

}  // namespace

TEST(CliTheory, JsonKeysAndValues) {
  // Every required key is present and the numbers are exactly the library's (JSON round-trips
  // doubles), in Grad's convention with the convention stated.
  const CliRun r = run_granval("theory --alpha 0.9 --a 0.3 --d 3 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"alpha", "d", "a", "zeta", "beta1", "beta2", "ns", "grad", "a_LTu",
                        "gamma0", "dT_LTy_max", "convention"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"eta", "kappa", "mu", "lambda", "gamma"})
    EXPECT_TRUE(j["ns"].contains(k)) << k;
  for (const char* k : {"gamma", "eta", "lambda", "theta_x", "theta_y", "phi"})
    EXPECT_TRUE(j["grad"].contains(k)) << k;
  EXPECT_FALSE(j.contains("grad_error"));
  const gt::GradResult g = gt::grad(0.9, 0.3, 3);
  EXPECT_EQ(j["grad"]["gamma"].get<double>(), g.sol.gamma);
  EXPECT_EQ(j["grad"]["phi"].get<double>(), g.sol.phi);
  EXPECT_EQ(j["ns"]["eta"].get<double>(), gt::ns_coefficients(0.9, 3).eta);
  EXPECT_EQ(j["ns"]["gamma"].get<double>(), gt::gamma_ns(0.9, 0.3, 3));
  EXPECT_EQ(j["a_LTu"].get<double>(), gt::a_LTu(0.9, 3));
  EXPECT_EQ(j["d"].get<int>(), 3);
  EXPECT_EQ(j["convention"]["ns_c_eta"].get<double>(), 1.016);
  // d = 2 uses the disk factors
  const auto j2 = nlohmann::json::parse(run_granval("theory --alpha 0.7 --a 0.1 --d 2 --json").out);
  EXPECT_EQ(j2["grad"]["eta"].get<double>(), gt::grad(0.7, 0.1, 2).sol.eta);
  EXPECT_EQ(j2["convention"]["ns_c_eta"].get<double>(), 1.022);
}

TEST(CliTheory, GradNullOutsidePhysicalRange) {
  // Beyond a_Δ Grad has no state: grad is null, grad_error says why (and "complex" where the
  // roots are complex); the text output says so instead of printing numbers.
  const auto j = nlohmann::json::parse(run_granval("theory --alpha 0.9 --a 1.5 --json").out);
  EXPECT_TRUE(j["grad"].is_null());
  EXPECT_NE(j["grad_error"].get<std::string>().find("a_Delta"), std::string::npos);
  const auto jc = nlohmann::json::parse(run_granval("theory --alpha 0.9 --a 2.5 --json").out);
  EXPECT_NE(jc["grad_error"].get<std::string>().find("complex"), std::string::npos);
  const CliRun t = run_granval("theory --alpha 0.9 --a 1.5");
  EXPECT_EQ(t.status, 0);
  EXPECT_NE(t.out.find("no physical solution"), std::string::npos) << t.out;
}

TEST(CliTheory, TextTableStatesConvention) {
  // The human output is a table with NS and Grad columns and names the convention (SPEC §2).
  const CliRun t = run_granval("theory --alpha 0.9 --a 0.3");
  ASSERT_EQ(t.status, 0);
  for (const char* s : {"quantity", "NS", "Grad", "convention", "c_eta = 1.016", "a_LTu", "eta*"})
    EXPECT_NE(t.out.find(s), std::string::npos) << s;
}

TEST(CliPhase, JsonWithAndWithoutDT) {
  // phase prints a_LTu and dT_LTy_max; with --dT also a_LTy (null when LTy is impossible) and
  // alpha_max_LTy, equal to the library's values.
  const auto j = nlohmann::json::parse(run_granval("phase --alpha 0.9 --json").out);
  EXPECT_EQ(j["a_LTu"].get<double>(), gt::a_LTu(0.9, 3));
  EXPECT_EQ(j["dT_LTy_max"].get<double>(), gt::dT_LTy_max(0.9, 3));
  EXPECT_FALSE(j.contains("a_LTy"));
  EXPECT_TRUE(j.contains("convention"));
  const auto k = nlohmann::json::parse(run_granval("phase --alpha 0.9 --dT 0.15 --json").out);
  EXPECT_EQ(k["a_LTy"].get<double>(), *gt::a_LTy(0.9, 0.15, 3));
  EXPECT_EQ(k["alpha_max_LTy"].get<double>(), *gt::alpha_max_LTy(0.15, 3));
  const auto n = nlohmann::json::parse(run_granval("phase --alpha 0.9 --dT 0.3 --json").out);
  EXPECT_TRUE(n["a_LTy"].is_null());
  const CliRun t = run_granval("phase --alpha 0.9 --dT 0.3");
  EXPECT_NE(t.out.find("LTy impossible"), std::string::npos) << t.out;
}

TEST(CliTheory, BadInputExitsTwoWithOneLine) {
  // α ∉ (0, 1], a < 0, d ∉ {2, 3}, dT < 0, an unknown flag or a missing required option: exit 2
  // and exactly one line on stderr naming the problem.
  const std::pair<const char*, const char*> bad[] = {
      {"theory --alpha 0 --a 0.2", "alpha"},
      {"theory --alpha 1.3 --a 0.2", "alpha"},
      {"theory --alpha 0.9 --a -1", "--a"},
      {"theory --alpha 0.9 --a 0.2 --d 4", "--d"},
      {"theory --alpha 0.9 --a 0.2 --foo", "--foo"},
      {"theory --alpha 0.9", "--a"},
      {"phase --alpha 0.9 --dT -0.1", "--dT"},
      {"phase --alpha 2", "alpha"},
      {"phase --alpha 0.9 --d 1", "--d"},
  };
  for (const auto& [args, what] : bad) {
    const CliRun r = run_granval(args, true);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find(what), std::string::npos) << args << ": " << r.out;
  }
}
