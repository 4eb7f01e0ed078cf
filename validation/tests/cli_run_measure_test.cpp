// Tests of `granval run` and `granval measure` (validation/src/cli/cmd_run.cpp, cmd_measure.cpp):
// the JSON they print, that measure re-reduces a stored file with the given options, and that
// bad input gives a one-line error with exit status 2 (DESIGN conventions).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "granval/sim/h5io.hpp"
#include "granval/validation/measure.hpp"
#include "granval/validation/run_json.hpp"
#include "granval/validation/synthetic.hpp"

namespace gv = granval::validation;
namespace fs = std::filesystem;
using granval::theory::FlowClass;

#include "cli_util.hpp"

namespace {

using cli_test::CliRun;
using cli_test::run_granval;

std::string tmp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("granval_measure_test_" + name)).string();
}

// A small case of its own (system A physics, SPEC §7; short sampling), so that the test does
// not depend on the library's case files.
std::string small_case() {
  const std::string f =
      (fs::temp_directory_path() / "cli_small.toml").string();  // name = file name
  FILE* o = std::fopen(f.c_str(), "w");
  std::fputs(
      "name = \"cli_small\"\n"
      "description = \"system A physics, short run (cli_run_measure_test)\"\n"
      "[physics]\nd = 3\nalpha = 0.9\nT_ratio = 10.0\ndU = 5.5\n"
      "[sampling]\nblocks = 8\nblock_time = 20.0\nwarmup_min = 100.0\n"
      "[dsmc]\nN = 1000\n",
      o);
  std::fclose(o);
  return f;
}

}  // namespace

TEST(CliMeasure, ReReducesStoredProfiles) {
  // A synthetic CTy profile written with sim::write_profiles and reduced by `granval measure
  // --json` must give exactly what validation::measure gives in-process (same code, same
  // options), and --skip-cold/--degree must reach it.
  const auto P = gv::make_synthetic(gv::synthetic_example(FlowClass::CTy, 3));
  const std::string f = tmp_path("cty.h5");
  granval::sim::write_profiles(f, P);
  const auto r = run_granval("measure " + f + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto m = gv::measure(granval::sim::read_profiles(f));
  EXPECT_EQ(j, gv::run_json(m));
  EXPECT_EQ(j["class"], "CTy");
  gv::MeasureOptions opt;
  opt.skip_cold = 3;
  opt.degree = 4;
  const auto r2 = run_granval("measure " + f + " --json --skip-cold 3 --degree 4");
  ASSERT_EQ(r2.status, 0);
  EXPECT_EQ(nlohmann::json::parse(r2.out), gv::run_json(gv::measure(P, opt)));
  fs::remove(f);
}

TEST(CliMeasure, BadInputExitsWithStatus2) {
  // Missing file, options that leave too few bulk layers and an unknown option: one line on
  // stderr naming the problem, exit status 2.
  const auto r = run_granval("measure /nonexistent/x.h5", true);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("/nonexistent/x.h5: no such file"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  const std::string f = tmp_path("ltu.h5");
  granval::sim::write_profiles(f, gv::make_synthetic(gv::synthetic_example(FlowClass::LTu, 3)));
  const auto r2 = run_granval("measure " + f + " --skip-cold 12 --skip-hot 10", true);
  EXPECT_EQ(r2.status, 2);
  EXPECT_NE(r2.out.find("too few"), std::string::npos) << r2.out;
  EXPECT_EQ(run_granval("measure " + f + " --degre 4", true).status, 2);
  fs::remove(f);
}

TEST(CliRun, BadInputExitsWithStatus2) {
  // Missing case file, unknown method, --resume without --checkpoint: exit 2, one line.
  const auto r = run_granval("run /nonexistent/case.toml", true);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("no such file"), std::string::npos) << r.out;
  const std::string c = small_case();
  const auto r2 = run_granval("run " + c + " --method nosuch", true);
  EXPECT_EQ(r2.status, 2);
  EXPECT_NE(r2.out.find("nosuch"), std::string::npos) << r2.out;
  EXPECT_EQ(run_granval("run " + c + " --resume", true).status, 2);
}

TEST(CliRun, SmallDsmcRunPrintsOneJsonObject) {
  // `granval run` of a system-A case with N = 1000 (about 1 s of DSMC): stdout is one JSON
  // object with exactly the run-JSON keys, for this case and method.
  const std::string c = small_case();
  const auto r = run_granval("run " + c + " --method dsmc --N 1000 --seed 3 --quiet --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.size(), gv::run_json_keys().size());
  for (const auto& k : gv::run_json_keys()) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["case"], "cli_small");
  EXPECT_EQ(j["method"], "dsmc");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["cost"]["particles"], 1000);
}
