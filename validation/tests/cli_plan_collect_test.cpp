// granval plan / run-planned / collect (issue 16, item 1 and 3), on a library of three short DSMC
// cases (scaleout_util.hpp):
//  - the round trip (plan, every entry run on its own, collect) judges the same runs as
//    `granval validate` with the same seed: the stored runs are equal value by value and the
//    report's judgement (coefficients, every verdict with its numbers, rule power) is the same
//    text, for a fixed preset and for accuracy = "rules" (the plan carries the accuracy plans);
//  - an interrupted sweep: with one entry not run, collect lists exactly that entry, fails its
//    rules as not run and exits 3; running every entry again runs only the missing one (the
//    stored runs' files keep their times) and collect then passes;
//  - bad input is one line and exit 2: an index out of range, a missing plan, a plan whose case
//    files changed;
//  - the Slurm template, dry-run: the array script's body for each SLURM_ARRAY_TASK_ID, then the
//    collect script, and submit-slurm.sh against a stand-in sbatch that does the same; the GNU
//    parallel script (xargs -P without GNU parallel).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_util.hpp"
#include "scaleout_util.hpp"

namespace fs = std::filesystem;
using cli_test::run_granval;
using namespace scaleout_test;

namespace {

const std::string kGranval = GRANVAL_BINARY_DIR "/bin/granval";
const fs::path kScripts = fs::path(GRANVAL_SOURCE_DIR) / "ci" / "scaleout";

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("plan_collect_" + name);
  fs::remove_all(dir);
  make_library(dir / "cases");
  return dir;
}

int sh(const std::string& cmd) {
  const int st = std::system(("bash -c '" + cmd + "' >/dev/null 2>&1").c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// `granval plan` of fresh(…)'s library with preset tiny into dir/P: its exit status.
int plan_tiny(const fs::path& dir) {
  return run_granval("plan --library " + (dir / "cases").string() + " --preset tiny --out " +
                     (dir / "P").string())
      .status;
}

// The number of runs of a plan (its run lines).
int plan_runs(const fs::path& plan) {
  return static_cast<int>(nlohmann::json::parse(read(plan)).at("runs").size());
}

void round_trip(const std::string& preset) {
  const fs::path dir = fresh(preset);
  const std::string lib = " --library " + (dir / "cases").string() + " --preset " + preset;
  const auto v =
      run_granval("validate" + lib + " --out " + (dir / "V").string() + " --no-figures --json");
  ASSERT_EQ(v.status, 0) << v.out;
  const auto p = run_granval("plan" + lib + " --out " + (dir / "P").string());
  ASSERT_EQ(p.status, 0);
  EXPECT_EQ(nlohmann::json::parse(p.out).at("runs"), 3);
  // One run per line, each line a JSON object of its own starting with its index.
  const std::string text = read(dir / "P" / "plan.json");
  for (int i = 0; i < 3; ++i)
    EXPECT_NE(text.find("\n{\"index\":" + std::to_string(i) + ",\"id\":\"t_"), std::string::npos);
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(run_granval("run-planned " + (dir / "P" / "plan.json").string() + " --index " +
                          std::to_string(i) + " --quiet")
                  .status,
              0)
        << i;
  const auto c = run_granval("collect " + (dir / "P").string() + " --no-figures --json");
  ASSERT_EQ(c.status, 0);
  // The same verdicts, rule by rule …
  EXPECT_EQ(nlohmann::json::parse(c.out).at("rules"), nlohmann::json::parse(v.out).at("rules"));
  EXPECT_EQ(nlohmann::json::parse(c.out).at("rules").size(), 6u);  // 2 rules × 3 runs
  // … the same runs, and the same report from the coefficients on.
  for (const auto& key : kRuns) expect_same_runs(dir / "V" / "runs", dir / "P" / "runs", key);
  const std::string judged = report_judgement(dir / "V" / "report.md");
  EXPECT_NE(judged.find("| t_3.dsmc | gamma |"), std::string::npos);
  EXPECT_EQ(report_judgement(dir / "P" / "report.md"), judged);
  EXPECT_TRUE(fs::exists(dir / "P" / "results.h5"));
}

}  // namespace

TEST(PlanCollect, RoundTripGivesTheReportOfValidate) {
  round_trip("tiny");
}

TEST(PlanCollect, RoundTripWithAccuracyFromTheRules) {
  round_trip("tiny_rules");
  // The plan carries each run's accuracy plan (its N, block range and needs).
  const auto plan = nlohmann::json::parse(
      read(fs::path(::testing::TempDir()) / "plan_collect_tiny_rules" / "P" / "plan.json"));
  for (const auto& r : plan.at("runs")) {
    ASSERT_TRUE(r.at("accuracy").is_object()) << r.dump();
    EXPECT_EQ(r.at("accuracy").at("min_blocks"), 8);
    EXPECT_NE(r.at("accuracy").at("needs").get<std::string>().find("gamma"), std::string::npos);
  }
}

TEST(PlanCollect, InterruptedSweepCompletesOnlyTheMissingRuns) {
  const fs::path dir = fresh("interrupted");
  const fs::path plan = dir / "P" / "plan.json", runs = dir / "P" / "runs";
  ASSERT_EQ(plan_tiny(dir), 0);
  const auto entry = nlohmann::json::parse(read(plan)).at("runs");
  const auto run = [&](int i) {
    return run_granval("run-planned " + plan.string() + " --index " + std::to_string(i) +
                       " --quiet")
        .status;
  };
  ASSERT_EQ(run(0), 0);
  ASSERT_EQ(run(2), 0);  // entry 1 "was killed"
  const std::string missing = entry[1].at("id").get<std::string>();
  const auto c1 = run_granval("collect " + (dir / "P").string() + " --no-figures", true);
  EXPECT_EQ(c1.status, 3) << c1.out;
  EXPECT_NE(c1.out.find("1 of 3 runs of " + plan.string() + " missing"), std::string::npos)
      << c1.out;
  EXPECT_NE(c1.out.find("missing  --index 1  " + missing), std::string::npos) << c1.out;
  EXPECT_EQ(c1.out.find("missing  --index 0"), std::string::npos);
  EXPECT_EQ(c1.out.find("missing  --index 2"), std::string::npos);
  // What finished is judged; the missing run's rules fail as not run.
  const std::string report = read(dir / "P" / "report.md");
  EXPECT_NE(
      report.find("run failed: not run (granval run-planned " + plan.string() + " --index 1)"),
      std::string::npos);
  EXPECT_NE(report.find("| " + entry[0].at("id").get<std::string>() +
                        " | Pyy_uniform | statistical | pass |"),
            std::string::npos)
      << report;
  // Rerun every entry (as a resubmitted array would): only entry 1 runs.
  std::vector<fs::file_time_type> before;
  for (int i : {0, 2})
    for (const char* ext : {".h5", ".measured.json"})
      before.push_back(fs::last_write_time(runs / (entry[i].at("id").get<std::string>() + ext)));
  const auto again = run_granval("run-planned " + plan.string() + " --index 0", true);
  EXPECT_EQ(again.status, 0);
  EXPECT_NE(again.out.find("stored already"), std::string::npos) << again.out;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(run(i), 0) << i;
  std::size_t k = 0;
  for (int i : {0, 2})
    for (const char* ext : {".h5", ".measured.json"})
      EXPECT_EQ(fs::last_write_time(runs / (entry[i].at("id").get<std::string>() + ext)),
                before[k++])
          << "entry " << i << " was run again";
  EXPECT_TRUE(fs::exists(runs / (missing + ".h5")));
  const auto c2 = run_granval("collect " + (dir / "P").string() + " --no-figures", true);
  EXPECT_EQ(c2.status, 0) << c2.out;
  EXPECT_EQ(c2.out.find("missing"), std::string::npos) << c2.out;
  EXPECT_EQ(read(dir / "P" / "report.md").find("not run"), std::string::npos);
}

TEST(PlanCollect, BadInputIsOneLineAndStatus2) {
  const fs::path dir = fresh("bad");
  const fs::path plan = dir / "P" / "plan.json";
  ASSERT_EQ(plan_tiny(dir), 0);
  const auto index = run_granval("run-planned " + plan.string() + " --index 3", true);
  EXPECT_EQ(index.status, 2);
  EXPECT_EQ(index.out, "granval: error: run-planned: --index 3: " + plan.string() +
                           " has 3 runs, expected 0 <= index <= 2\n");
  EXPECT_EQ(run_granval("run-planned " + plan.string() + " --index -1", true).status, 2);
  const auto none = run_granval("run-planned " + (dir / "nope.json").string() + " --index 0", true);
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.out.find("no such file"), std::string::npos) << none.out;
  const auto no_plan = run_granval("collect " + (dir / "cases").string(), true);
  EXPECT_EQ(no_plan.status, 2);
  EXPECT_NE(no_plan.out.find("plan.json: no such file"), std::string::npos) << no_plan.out;
  write(dir / "P" / "junk.json", "{\"schema\": \"other\"}");
  const auto junk =
      run_granval("run-planned " + (dir / "P" / "junk.json").string() + " --index 0", true);
  EXPECT_EQ(junk.status, 2);
  EXPECT_NE(junk.out.find("not a plan file"), std::string::npos) << junk.out;
  // A case file edited after the plan: refused before any run, by run-planned and collect.
  write(dir / "cases" / "t_2.toml", read(dir / "cases" / "t_2.toml") + "# edited\n");
  for (const std::string& cmd :
       {"run-planned " + plan.string() + " --index 0", "collect " + (dir / "P").string()}) {
    const auto changed = run_granval(cmd, true);
    EXPECT_EQ(changed.status, 2) << cmd;
    EXPECT_NE(changed.out.find("changed since the plan was made"), std::string::npos)
        << changed.out;
    EXPECT_NE(changed.out.find("make a new plan with granval plan"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir / "P" / "runs" / "t_1.dsmc.h5"));
}

TEST(PlanCollect, SlurmArrayDryRunThenCollect) {
  const fs::path dir = fresh("slurm");
  const std::string d = (dir / "P").string();
  ASSERT_EQ(plan_tiny(dir), 0);
  const int n = plan_runs(dir / "P" / "plan.json");
  ASSERT_EQ(n, 3);
  // The array script's body for each task, as Slurm would start it.
  for (int i = 0; i < n; ++i)
    EXPECT_EQ(sh("GRANVAL=" + kGranval + " SLURM_ARRAY_TASK_ID=" + std::to_string(i) + " bash " +
                 (kScripts / "run-planned.sbatch").string() + " " + d),
              0)
        << i;
  EXPECT_NE(
      sh("GRANVAL=" + kGranval + " bash " + (kScripts / "run-planned.sbatch").string() + " " + d),
      0)
      << "outside an array task the script must refuse";
  EXPECT_EQ(sh("GRANVAL=" + kGranval + " bash " + (kScripts / "collect.sbatch").string() + " " + d +
               " --no-figures"),
            0);
  EXPECT_NE(read(dir / "P" / "report.md").find("status: **OK"), std::string::npos);
}

TEST(PlanCollect, SubmitScriptAgainstAStandInSbatch) {
  // A stand-in sbatch: an --array job runs the script once per index with SLURM_ARRAY_TASK_ID
  // set, any other job runs it once; it records its arguments and prints a job id.
  const fs::path dir = fresh("submit");
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  write(
      bin / "sbatch",
      "#!/usr/bin/env bash\necho \"$*\" >> \"$(dirname \"$0\")/calls\"\narray=\"\"; args=()\n"
      "for a in \"$@\"; do case $a in --array=*) array=${a#--array=};; --*) ;; *) args+=(\"$a\");; "
      "esac; done\nif [[ -n $array ]]; then for i in $(seq ${array%-*} ${array#*-}); do "
      "SLURM_ARRAY_TASK_ID=$i bash \"${args[@]}\" || exit 1; done; echo 101; else bash "
      "\"${args[@]}\" --no-figures || exit 1; echo 102; fi\n");
  fs::permissions(bin / "sbatch", fs::perms::owner_all);
  const std::string d = (dir / "P").string();
  ASSERT_EQ(sh("PATH=" + bin.string() + ":$PATH GRANVAL=" + kGranval + " bash " +
               (kScripts / "submit-slurm.sh").string() + " " + d + " --library " +
               (dir / "cases").string() + " --preset tiny"),
            0);
  const std::string calls = read(bin / "calls");
  EXPECT_NE(
      calls.find("--parsable --array=0-2 " + (kScripts / "run-planned.sbatch").string() + " " + d),
      std::string::npos)
      << calls;
  EXPECT_NE(calls.find("--parsable --dependency=afterany:101 " +
                       (kScripts / "collect.sbatch").string() + " " + d),
            std::string::npos)
      << calls;
  for (const auto& key : kRuns) EXPECT_TRUE(fs::exists(dir / "P" / "runs" / (key + ".h5"))) << key;
  EXPECT_NE(read(dir / "P" / "report.md").find("status: **OK"), std::string::npos);
}

TEST(PlanCollect, GnuParallelScriptRunsThePlanOnOneMachine) {
  const fs::path dir = fresh("parallel");
  const std::string d = (dir / "P").string();
  ASSERT_EQ(plan_tiny(dir), 0);
  EXPECT_EQ(sh("GRANVAL=" + kGranval + " bash " + (kScripts / "parallel.sh").string() + " " + d +
               " 2 --no-figures"),
            0);
  for (const auto& key : kRuns) EXPECT_TRUE(fs::exists(dir / "P" / "runs" / (key + ".h5"))) << key;
  EXPECT_NE(read(dir / "P" / "report.md").find("status: **OK"), std::string::npos);
}
