// Helpers shared by the DSMC tests: small cases and block statistics (mean and standard error
// of block means, the error estimate every tolerance here starts from).
#pragma once

#include <cmath>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/sim/layer_profiles.hpp"

namespace dsmc_test {

using granval::sim::Field;
using granval::sim::LayerProfiles;

struct Stat {
  double mean = 0, err = 0;
};

inline Stat stat(const std::vector<double>& x) {
  Stat s;
  const double n = static_cast<double>(x.size());
  for (double v : x) s.mean += v / n;
  double var = 0;
  for (double v : x) var += (v - s.mean) * (v - s.mean);
  s.err = std::sqrt(var / (n - 1) / n);
  return s;
}

// Block mean and standard error of one field in one layer.
inline Stat layer_stat(const LayerProfiles& p, Field f, int k) {
  std::vector<double> x;
  for (int b = 0; b < p.n_blocks; ++b) x.push_back(p.at(f, b, k));
  return stat(x);
}

// System A physics (SPEC §7): d = 3, α = 0.9, T+/T− = 10, ΔU = 5.5, h = 15, with CI-sized
// sampling.
inline granval::cases::Case system_A(int blocks, double block_time) {
  granval::cases::Case c;
  c.name = "system_A_ci";
  c.physics.d = 3;
  c.physics.alpha = 0.9;
  c.physics.T_ratio = 10.0;
  c.physics.dU = 5.5;
  c.physics.h = 15.0;
  c.sampling.layers = 25;
  c.sampling.blocks = blocks;
  c.sampling.block_time = block_time;
  c.sampling.warmup_min = 150.0;
  c.sampling.warmup_max = 1500.0;
  return c;
}

// Elastic gas between two walls at rest at the same temperature: exact equilibrium.
inline granval::cases::Case equilibrium(int d) {
  granval::cases::Case c;
  c.name = "equilibrium_d" + std::to_string(d);
  c.physics.d = d;
  c.physics.alpha = 1.0;
  c.physics.T_ratio = 1.0;
  c.physics.dU = 0.0;
  c.physics.h = 10.0;
  c.sampling.layers = 5;
  c.sampling.blocks = 16;
  // Blocks must outlast the slow modes (energy exchange with the walls, density diffusion over
  // h) for their means to be independent: at 10 time units the T block means were correlated
  // and a 4.5σ check failed at N = 4000 once the step changed (T = 0.9875 ± 0.0022, layer 1).
  c.sampling.block_time = 40.0;
  c.sampling.warmup_min = 20.0;
  c.sampling.warmup_max = 400.0;
  return c;
}

}  // namespace dsmc_test
