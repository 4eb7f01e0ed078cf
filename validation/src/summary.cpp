#include "granval/validation/summary.hpp"

#include <fmt/format.h>

namespace granval::validation {

std::string summary_line(const Measured& m) {
  auto v = [](const Value& x) { return fmt::format("{:.4g} ± {:.2g}", x.value, x.err); };
  return fmt::format(
      "{} {} seed {}: a = {}, γ = {}, Φ = {}, K = {}, δT* = {}, η* = {}, λ* = {}, φ* = {}, "
      "θx = {}, θy = {}; class {} (confidence {:.3f}); {} bins; cpu {:.1f} s [{}]",
      m.case_name, m.method, m.seed, v(m.a), v(m.gamma), v(m.Phi), v(m.K), v(m.dT), v(m.eta),
      v(m.lambda), v(m.phi), v(m.theta_x), v(m.theta_y), theory::class_name(m.classification.cls),
      m.classification.confidence, m.bins, m.cost.cpu_s, m.convention);
}

}  // namespace granval::validation
