// The validation harness behind `granval validate` and `granval baseline update` (issue 5):
// harness-level rules evaluated on the profiles (uniformity, Haff's law), regression baselines,
// sweep-level rules, quick theory checks, the printed table, the exit status, results.h5 and
// report.md. validation::judge handles the Measured-level rules against theory; everything here
// is the glue and the rules that need the profiles or several cases.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/cases/library.hpp"
#include "granval/sim/layer_profiles.hpp"
#include "granval/validation/judge.hpp"
#include "granval/validation/measure.hpp"

namespace granval::validation {

// One case × method of a validation run.
struct CaseRun {
  cases::Case c;  // at the preset's resolution
  std::string method;
  std::uint64_t seed = 1;
  std::string error;          // simulation failure ("" if none): every rule fails
  std::string measure_error;  // measure() threw: rules that need Measured fail with it
  std::optional<sim::LayerProfiles> profiles;
  std::optional<Measured> measured;
  std::vector<Verdict> verdicts;
  double wall_s = 0.0;  // simulate + measure + judge
  std::string key() const { return c.name + "." + method; }
};

struct SweepRun {
  std::string sweep, method;
  std::vector<std::string> members;  // case names used
  std::vector<Verdict> verdicts;
};

struct ValidationReport {
  std::string preset, command, commit, date;
  std::string convention;       // the transport-coefficient convention of every comparison
  std::vector<Verdict> theory;  // quick internal-consistency checks of the theory module
  std::vector<CaseRun> runs;
  std::vector<SweepRun> sweeps;
  double wall_s = 0.0;
};

// The convention of every comparison the harness makes (measure's and the theory module's
// Grad convention, SPEC §2); NS lines are converted to it in results.h5.
inline constexpr const char* kConvention = "grad (c_eta = 1, c_lambda/c_eta = 1; SPEC §2)";

// ---- judging --------------------------------------------------------------------------------

// The tolerance rule of cases/README.md: diff = measured − expected; pass iff |diff| <=
// n_sigma·sqrt(err_m² + err_e²) + tol_abs + tol_rel·|expected|; a miss is known-deviation when
// the rule says so, else fail. Missing (NaN) errors count as 0 and the message says so; a NaN
// measured or expected value fails.
Verdict compare_value(const cases::Rule& r, double measured, double measured_err, double expected,
                      double expected_err, const std::string& ref_label = "");

// Measured → a rule quantity ("gamma", "eta", …); NaN Value for unknown names.
Value measured_quantity(const Measured& m, const std::string& quantity);

// Bulk layers the harness uses for profile-level rules: all layers except skip_cold at the cold
// wall and skip_hot at the hot wall (upper wall hot when T_hi >= T_lo), as validation::measure.
std::vector<int> harness_bulk_layers(const sim::LayerProfiles& p, const MeasureOptions& opt = {});
// Profile-level quantities (cases/README.md): p_uniform, T_uniform, u_uniform, haff_zeta.
// Returns {value, err, reference value}; throws std::invalid_argument for other names.
struct HarnessValue {
  Value v;
  double expected = 0;
  std::string note;
};
HarnessValue harness_quantity(const sim::LayerProfiles& p, const std::string& quantity,
                              const MeasureOptions& opt = {});

// Every rule of the run's case that applies to its method: harness quantities and baselines
// here, the rest through validation::judge. `only` (glob, "" = all) selects rules by id.
// `peers`: runs of the same case by other methods, the references of cross-check rules
// (reference = a method name). A failed run (error set) fails every selected rule with the
// error as message.
std::vector<Verdict> judge_run(const CaseRun& run, const std::optional<nlohmann::json>& baseline,
                               const std::string& preset, const std::string& only = "",
                               const std::vector<const CaseRun*>& peers = {});

// Sweep rules over the runs of its members: one SweepRun per method that ran every member.
std::vector<SweepRun> judge_sweep(const cases::Sweep& s, const std::vector<const CaseRun*>& runs,
                                  const std::string& only = "");

// Quick internal-consistency checks of the theory module (SPEC §3–§4 closed forms vs the
// general solution, residuals, the convention factors); milliseconds.
std::vector<Verdict> theory_checks();

// ---- output ---------------------------------------------------------------------------------

// 0 iff no verdict anywhere is a fail (known deviations and skips do not fail a run).
int exit_status(const ValidationReport& r);
// The terminal table: one row per case × method (class expected/measured, a, γ, Φ ± err, the
// verdict of each rule), sweep and theory rows, then one line per fail or known deviation.
std::string format_table(const ValidationReport& r);
// report.md: settings, the table, every rule with its verdict, the figures (relative paths).
std::string markdown_report(const ValidationReport& r, const std::vector<std::string>& figures);
// results.h5 (HDF5 C API; temp name + rename; layout in validation/report/README.md).
void write_results_h5(const std::string& path, const ValidationReport& r);
// Write text to path through a temporary name and rename.
void write_file_atomic(const std::string& path, const std::string& text);

// ---- baselines (validation/baselines/<case>.<method>.json) ----------------------------------

std::string baseline_path(const std::string& dir, const std::string& case_name,
                          const std::string& method);
// The baseline record of a finished run: result with errors, commit, date, command, seed,
// preset and settings. Throws std::invalid_argument if the run has no Measured.
nlohmann::json make_baseline(const CaseRun& run, const std::string& preset,
                             const std::string& command, const std::string& commit,
                             const std::string& date);
// nullopt if the file does not exist; throws std::runtime_error if it is unreadable.
std::optional<nlohmann::json> read_baseline(const std::string& dir, const std::string& case_name,
                                            const std::string& method);
// Only `granval baseline update` calls this (validate never writes baselines).
void write_baseline(const std::string& dir, const nlohmann::json& b);

}  // namespace granval::validation
