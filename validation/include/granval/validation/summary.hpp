// One-line human summary of a Measured result (granval run / granval measure without --json).
#pragma once

#include <string>

#include "granval/validation/measure.hpp"

namespace granval::validation {

std::string summary_line(const Measured& m);

}  // namespace granval::validation
