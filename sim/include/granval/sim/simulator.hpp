// The simulator interface and the name → factory table (STYLE §1): `dsmc`, `edmd`, `lammps`.
// A simulator turns a Case into LayerProfiles; it never judges.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/sim/layer_profiles.hpp"

namespace granval::sim {

struct RunOptions {
  std::uint64_t seed = 1;
  // Overrides the case's particle number for this method; the case is then range-checked again
  // (cases::check_case).
  std::optional<std::int64_t> N;
  std::string checkpoint_path;  // "" = no checkpoints
  // Checkpoints are written at the boundaries of the run driver's loop (after every warm-up
  // segment, test block and sampling block) at most this often in wall-clock seconds (0: at
  // every boundary), and always at the end of the run (sim/README.md).
  double checkpoint_every_s = 0.0;
  bool resume = false;   // continue from checkpoint_path if it exists
  bool progress = true;  // progress lines on stderr
  // Threads of this one run (DSMC; the other methods run on one). The results do not depend on
  // it (sim/dsmc/README.md); several runs are better spread over cores by `validate -j`.
  int threads = 1;
  // Testing hook: stop (as if killed) after this many blocks, leaving the checkpoint.
  std::optional<int> stop_after_blocks;

  // Run to a tolerance (issue 12). With `check`, sampling.blocks is the least number of blocks;
  // after each block from there on, check(the blocks so far) says whether they are enough, and
  // sampling goes on up to max_blocks. `fraction` is its estimate of how much of the sampling is
  // done (the progress line's ETA), `note` a short status (e.g. the errors reached).
  struct SamplingCheck {
    bool enough = false;
    double fraction = 0.0;
    std::string note;
  };
  std::function<SamplingCheck(const LayerProfiles&)> check;
  int max_blocks = 0;  // with check: at most this many blocks (>= sampling.blocks)
  // A CPU budget in seconds (0: the case's sampling.max_cpu). Reached while sampling, the run
  // ends with the blocks it has (at least 2; RunMeta::stop says so); reached before, it fails
  // with a clear message.
  double max_cpu_s = 0.0;
};

class Simulator {
 public:
  virtual ~Simulator() = default;
  virtual std::string_view name() const = 0;
  virtual LayerProfiles run(const cases::Case& c, const RunOptions& opt) = 0;
  // True when a process can run only one of this method's runs at a time (LAMMPS): run() then
  // waits for the other, so callers that run several (the harness) put them in sequence.
  virtual bool one_run_at_a_time() const { return false; }
};

// Throws std::invalid_argument naming the valid methods if `name` is unknown.
std::unique_ptr<Simulator> make_simulator(std::string_view name);
std::vector<std::string> simulator_names();

}  // namespace granval::sim
