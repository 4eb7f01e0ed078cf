// The name → factory table of simulators (STYLE §1). A method is listed when its library is
// built (CMake defines GRANVAL_HAVE_<METHOD>).
#include <functional>
#include <stdexcept>
#include <utility>

#include "granval/sim/simulator.hpp"
#if GRANVAL_HAVE_DSMC
#include "granval/sim/dsmc.hpp"
#endif
#if GRANVAL_HAVE_EDMD
#include "granval/sim/edmd.hpp"
#endif
#if GRANVAL_HAVE_LAMMPS
#include "granval/sim/lammps.hpp"
#endif

namespace granval::sim {
namespace {

using Factory = std::unique_ptr<Simulator> (*)();
const std::vector<std::pair<std::string, Factory>>& table() {
  static const std::vector<std::pair<std::string, Factory>> t = {
#if GRANVAL_HAVE_DSMC
      {"dsmc", &make_dsmc},
#endif
#if GRANVAL_HAVE_EDMD
      {"edmd", &make_edmd},
#endif
#if GRANVAL_HAVE_LAMMPS
      {"lammps", &make_lammps},
#endif
  };
  return t;
}

}  // namespace

std::vector<std::string> simulator_names() {
  std::vector<std::string> names;
  for (const auto& [name, f] : table()) names.push_back(name);
  return names;
}

std::unique_ptr<Simulator> make_simulator(std::string_view name) {
  for (const auto& [n, f] : table())
    if (n == name) return f();
  std::string valid;
  for (const auto& [n, f] : table()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown method '" + std::string(name) + "', expected one of: " +
                              (valid.empty() ? "(none built)" : valid));
}

}  // namespace granval::sim
