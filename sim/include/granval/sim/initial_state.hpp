// The gas a run starts from (issue 12, warm start). A walls case with sampling.start = "theory"
// starts from the Couette–Fourier state of theory::couette_state — n(y), T(y), u_x(y) of the
// SPEC §5 profiles with Grad's γ(α, a), meeting the walls' temperatures and velocities and
// holding the gas's mass — as local Maxwellians; with "linear" (or when theory has no state)
// from uniform density with T and u_x linear between the walls. Without walls: uniform, T = 1,
// u = 0. Every method draws its particles from this one description.
#pragma once

#include <string>
#include <vector>

#include "granval/cases/case.hpp"
#include "granval/sim/geometry.hpp"
#include "granval/sim/rng.hpp"

namespace granval::sim {

class InitialState {
 public:
  InitialState(const Geometry& g, cases::Sampling::Start start);
  // A height drawn from n(y) (inverse CDF of the tabulated density).
  double draw_y(Rng& rng) const;
  double T(double y) const;  // temperature (T− = 1)
  double u(double y) const;  // mean velocity u_x
  double n(double y) const;  // density n/n̄ (the gap's mean is 1)
  // "theory: Couette state, a = 0.2407, gamma from grad" or "linear: …" (RunMeta::steady_state).
  const std::string& description() const { return text_; }

 private:
  double interp(const std::vector<double>& f, double y) const;
  Geometry g_;
  std::vector<double> T_, u_, n_, cdf_;  // on kGrid + 1 equally spaced heights across the gap
  std::string text_;
};

}  // namespace granval::sim
