// Checkpoints of a simulator's whole state in one HDF5 file (C API), so that a resumed run
// reproduces the uninterrupted run bit for bit (DESIGN: "stopped and resumed without losing
// samples"). Generic: a simulator puts named arrays of float64 / int64 / uint64 and strings;
// doubles are stored as IEEE binary, so values round-trip exactly. Written to a temporary name
// and renamed, so a kill during writing leaves the previous checkpoint intact.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "granval/sim/rng.hpp"
#include "granval/sim/steady_state.hpp"
#include "granval/sim/sampler.hpp"
#include "granval/sim/thermal_wall.hpp"

namespace granval::sim {

// A checkpoint that is not of this run (another method, layout or case): bad input, not a
// failure of the simulation (the CLI exits 2).
struct CheckpointMismatch : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Checkpoint {
  std::string kind;  // what wrote it and its layout version, e.g. "dsmc/2"
  std::map<std::string, std::vector<double>> f64;
  std::map<std::string, std::vector<std::int64_t>> i64;
  std::map<std::string, std::vector<std::uint64_t>> u64;
  std::map<std::string, std::string> str;

  // Scalars and composite core types (keys must not contain '/').
  void put(const std::string& key, double v) { f64[key] = {v}; }
  void put_int(const std::string& key, std::int64_t v) { i64[key] = {v}; }
  double get(const std::string& key) const;            // throws std::runtime_error if missing
  std::int64_t get_int(const std::string& key) const;  // idem
  const std::vector<double>& array(const std::string& key) const;
  const std::vector<std::int64_t>& int_array(const std::string& key) const;
  const std::string& text(const std::string& key) const;

  void put_rng(const std::string& key, const Rng::State& s);
  Rng::State get_rng(const std::string& key) const;
  void put_tally(const std::string& key, const WallTally& t);
  WallTally get_tally(const std::string& key) const;
  void put_sampler(const std::string& key, LayerSampler& s);  // raw accumulators
  void get_sampler(const std::string& key, LayerSampler& s) const;
  // The blocks written so far (fields, wall fluxes, block times; `p` must already be resized).
  void put_profiles(const LayerProfiles& p);
  void get_profiles(LayerProfiles& p) const;
  // The previous steady-state test block (steady_state.hpp).
  void put_test_block(const std::string& key, const TestBlock& b);
  TestBlock get_test_block(const std::string& key) const;
};

// Checks of restored state (issue 13): an array out of range is refused with a
// CheckpointMismatch naming the key, the index and the value, never used.
void require_in(const std::vector<double>& v, double lo, double hi, const std::string& key);
void require_in(const std::vector<std::int64_t>& v, std::int64_t lo, std::int64_t hi,
                const std::string& key);
// Every value finite.
void require_finite(const std::vector<double>& v, const std::string& key);

void write_checkpoint(const std::string& path, const Checkpoint& c);  // throws runtime_error
Checkpoint read_checkpoint(const std::string& path);                  // throws runtime_error

}  // namespace granval::sim
