// Strict TOML case loader (schema in cases/README.md). Unknown keys, wrong types and
// out-of-range values are errors that name the file, line, key, the value and what was allowed:
//   cases/system_A.toml:7: physics.alpha = 1.3, expected 0 < alpha <= 1
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "granval/cases/case.hpp"

namespace granval::cases {

// Bad case input; the CLI prints what() on one line and exits with status 2.
struct CaseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The case library of a case file is its directory: rule_sets name files in <library>/rules/.
// settings: "table.key=value" (a TOML value: dsmc.dt_per_tcoll=0.1, sampling.start="linear"),
// each replacing or adding one key of the file before it is read and checked — what
// `granval run --set` and `granval tradeoff` vary. A bad setting is a CaseError naming it.
Case load_case(const std::string& path, const std::vector<std::string>& settings = {});
Case parse_case(const std::string& toml_text, const std::string& source_name,
                const std::string& library = "", const std::vector<std::string>& settings = {});
void check_case(const Case& c);  // range checks; throws CaseError

}  // namespace granval::cases
