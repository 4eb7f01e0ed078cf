// Error targets (targets.hpp).
#include "granval/validation/targets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "granval/validation/measurement.hpp"

namespace granval::validation {

std::vector<Target> parse_targets(const std::string& spec) {
  std::vector<Target> out;
  std::stringstream ss(spec);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const auto eq = part.find('=');
    const std::string name = part.substr(0, eq);
    const auto q = cases::quantity_from_name(name);
    if (eq == std::string::npos || !q || cases::info(*q).scope != cases::Scope::measured)
      throw std::invalid_argument(
          fmt::format("\"{}\", expected <quantity>=<standard error> with a measured quantity: {}",
                      part, fmt::join(cases::quantity_names(cases::Scope::measured), ", ")));
    std::size_t used = 0;
    double v = std::nan("");
    try {
      v = std::stod(part.substr(eq + 1), &used);
    } catch (const std::exception&) {
    }
    if (used != part.size() - eq - 1 || !(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(fmt::format("\"{}\", expected {}=<error > 0>", part, name));
    out.push_back({*q, v});
  }
  if (out.empty()) throw std::invalid_argument("no target, expected <quantity>=<error>[,…]");
  return out;
}

std::vector<TargetResult> target_results(const Measured& m, const std::vector<Target>& targets) {
  std::vector<TargetResult> out;
  for (const Target& t : targets) {
    const double e = field(m, t.quantity)->err;
    out.push_back({t, e, std::isfinite(e) && e <= t.err});
  }
  return out;
}

std::vector<Need> target_needs(const std::vector<Target>& targets) {
  std::vector<Need> needs;
  for (const Target& t : targets)
    needs.push_back({Need::Kind::error, t.quantity, 1.0, t.err, 0.0, "--target"});
  return needs;
}

}  // namespace granval::validation
