// granval tradeoff CASE --method M: the speed–accuracy trade of one method on one case
// (validation/tradeoff.hpp). Prints the Markdown report; with --out DIR also writes
// DIR/report.md, DIR/points.tsv, DIR/model.toml (the trade model) and DIR/pareto.svg.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "granval/cases/load.hpp"
#include "granval/validation/measurement.hpp"
#include "granval/validation/tradeoff.hpp"

namespace granval::cli {
namespace {

struct TradeArgs {
  std::string case_path, method = "dsmc", out, quantity = "gamma";
  std::vector<std::string> settings, vary;
  std::int64_t N = 0;
  int seeds = 2, jobs = 1;
  bool quiet = false;
};

std::string quoted(const std::string& s) {
  std::string o;
  for (char c : s) o += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return o;
}

int run_tradeoff_cmd(const TradeArgs& a, const std::string& command) {
  const char* cmd = "granval tradeoff";
  check_input_file(cmd, a.case_path, "case file");
  const auto m = cases::method_from_name(a.method);
  if (!m) throw UsageError(fmt::format("{}: --method {}: expected dsmc, edmd or lammps", cmd, a.method));
  const auto pq = cases::quantity_from_name(a.quantity);
  const auto& tq = validation::trade_quantities();
  if (!pq || std::find(tq.begin(), tq.end(), *pq) == tq.end())
    throw UsageError(fmt::format("{}: --quantity {}: expected one of a, gamma, Phi, eta, theta_x, "
                                 "theta_y, lambda, phi",
                                 cmd, a.quantity));
  if (a.seeds < 1 || a.seeds > 100)
    throw UsageError(fmt::format("{}: --seeds = {}, expected 1 … 100", cmd, a.seeds));
  if (a.jobs < 1) throw UsageError(fmt::format("{}: -j = {}, expected >= 1", cmd, a.jobs));
  if (a.N < 0) throw UsageError(fmt::format("{}: --N = {}, expected > 0", cmd, a.N));
  validation::TradeOptions o;
  o.case_path = a.case_path;
  o.method = *m;
  o.settings = a.settings;
  o.N_ref = a.N;
  o.seeds = a.seeds;
  o.jobs = a.jobs;
  o.progress = !a.quiet;
  const cases::Case c = cases::load_case(a.case_path, a.settings);
  const std::int64_t N_ref = a.N > 0 ? a.N : cases::particles(c, *m);
  try {
    for (const std::string& v : a.vary) o.knobs.push_back(validation::parse_knob(v, *m, c, N_ref));
  } catch (const std::invalid_argument& e) {
    throw UsageError(fmt::format("{}: {}", cmd, e.what()));
  }
  if (!a.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (ec || !std::filesystem::is_directory(a.out))
      throw UsageError(fmt::format("{}: --out {}: cannot create the directory", cmd, a.out));
  }
  const validation::TradeStudy s = validation::run_tradeoff(o);
  const std::string report = validation::trade_report(s, *pq);
  std::printf("%s", report.c_str());
  if (!a.out.empty()) {
    const std::string d = a.out + "/";
    validation::write_file_atomic(d + "report.md", report);
    validation::write_file_atomic(d + "points.tsv", validation::trade_points_tsv(s));
    validation::write_file_atomic(d + "model.toml",
                                  validation::trade_model_toml(s, quoted(command)));
    validation::write_file_atomic(d + "pareto.svg", validation::trade_svg(s, *pq));
    std::fprintf(stderr, "%s: wrote %sreport.md, points.tsv, model.toml, pareto.svg\n", cmd,
                 d.c_str());
  }
  for (const auto& p : s.points)
    if (p.runs == 0) return 1;  // a point that never ran: the report names its error
  return 0;
}

}  // namespace

Command add_tradeoff(CLI::App& app) {
  auto args = std::make_shared<TradeArgs>();
  auto* sub = app.add_subcommand(
      "tradeoff",
      "Measure the speed–accuracy trade of a method: one knob at a time around the case's "
      "settings (DSMC dt_per_tcoll, cells_per_mfp, N; EDMD solid_fraction, N; LAMMPS "
      "contact_time, N), bias fits, extrapolated values, cost, Pareto front");
  sub->add_option("case", args->case_path, "case file (TOML)")->required();
  sub->add_option("--method", args->method, "simulator: dsmc, edmd or lammps")
      ->capture_default_str();
  sub->add_option("--N", args->N, "reference particle number (default: the case's)");
  sub->add_option("--set", args->settings, "override a case key for every point (as granval run)");
  sub->add_option("--vary", args->vary,
                  "a knob's values instead of the default grid: dsmc.dt_per_tcoll=0.05,0.1,0.2");
  sub->add_option("--seeds", args->seeds, "seeds per point")->capture_default_str();
  sub->add_option("-j,--jobs", args->jobs, "runs at a time")->capture_default_str();
  sub->add_option("--quantity", args->quantity, "quantity of the Pareto front and figure")
      ->capture_default_str();
  sub->add_option("--out", args->out, "write report.md, points.tsv, model.toml, pareto.svg here");
  sub->add_flag("--quiet", args->quiet, "no progress lines on stderr");
  return {sub, [args]() {
            std::string command = "granval tradeoff " + args->case_path + " --method " +
                                  args->method;
            if (args->N) command += " --N " + std::to_string(args->N);
            for (const auto& s : args->settings) command += " --set " + s;
            for (const auto& v : args->vary) command += " --vary " + v;
            command += " --seeds " + std::to_string(args->seeds);
            return run_tradeoff_cmd(*args, command);
          }};
}

}  // namespace granval::cli
