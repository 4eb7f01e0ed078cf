// HDF5 storage of LayerProfiles (schema in sim/README.md; readable by h5py). Files are written
// to a temporary name and renamed, so a killed run leaves no corrupt file.
#pragma once

#include <string>

#include "granval/sim/layer_profiles.hpp"

namespace granval::sim {

void write_profiles(const std::string& path, const LayerProfiles& p);
LayerProfiles read_profiles(const std::string& path);  // throws std::runtime_error

}  // namespace granval::sim
