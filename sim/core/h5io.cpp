// HDF5 storage of LayerProfiles. Schema (documented for h5py users in sim/README.md):
//   /            attribute schema = "granval.profiles/1"
//   /meta        group; one attribute per RunMeta field (strings UTF-8, numbers native)
//                plus n_layers, n_blocks
//   /y_edges     float64 [n_layers + 1]
//   /profiles/<field_name(f)>   float64 [n_blocks][n_layers], every Field
//   /walls/lo, /walls/hi        compound [n_blocks] {px, py, energy, hits} (float64)
//   /blocks/t_start, /blocks/t_end   float64 [n_blocks] (schema 2; a schema-1 file has none and
//                reads as the nominal warmup_time + b·block_time)
//   /cost        group; attributes cpu_s, wall_s, particles, collisions, particle_moves,
//                bytes_per_particle
#include "granval/sim/h5io.hpp"

#include <algorithm>

#include <cstddef>
#include <stdexcept>

#include "h5_detail.hpp"

namespace granval::sim {
namespace {

constexpr const char* kSchema = "granval.profiles/2";
constexpr const char* kSchemaV1 = "granval.profiles/1";  // read: no /blocks

h5::Handle wall_type() {
  h5::Handle t = h5::checked(H5Tcreate(H5T_COMPOUND, sizeof(WallFlux)), H5Tclose, "H5Tcreate");
  h5::check(H5Tinsert(t, "px", offsetof(WallFlux, px), H5T_NATIVE_DOUBLE), "H5Tinsert");
  h5::check(H5Tinsert(t, "py", offsetof(WallFlux, py), H5T_NATIVE_DOUBLE), "H5Tinsert");
  h5::check(H5Tinsert(t, "energy", offsetof(WallFlux, energy), H5T_NATIVE_DOUBLE), "H5Tinsert");
  h5::check(H5Tinsert(t, "hits", offsetof(WallFlux, hits), H5T_NATIVE_DOUBLE), "H5Tinsert");
  return t;
}

void write_walls(hid_t parent, const char* name, const std::vector<WallFlux>& w) {
  const hsize_t n = w.size();
  h5::Handle space = h5::checked(H5Screate_simple(1, &n, nullptr), H5Sclose, "H5Screate_simple");
  h5::Handle t = wall_type();
  h5::Handle ds =
      h5::checked(H5Dcreate2(parent, name, t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  H5Dclose, std::string("cannot create dataset walls/") + name);
  if (n > 0)
    h5::check(H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, w.data()),
              std::string("cannot write walls/") + name);
}

std::vector<WallFlux> read_walls(hid_t parent, const char* name, const std::string& file,
                                 int n_blocks) {
  h5::Handle ds = h5::checked(H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose,
                              file + ": missing dataset /walls/" + name);
  h5::Handle space = h5::checked(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  hsize_t n = 0;
  if (H5Sget_simple_extent_ndims(space) != 1 || H5Sget_simple_extent_dims(space, &n, nullptr) < 0 ||
      n != static_cast<hsize_t>(n_blocks))
    throw std::runtime_error(file + ": /walls/" + name + " must have n_blocks entries");
  std::vector<WallFlux> w(n);
  h5::Handle t = wall_type();  // members matched by name, so field order in the file is free
  if (n > 0)
    h5::check(H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, w.data()),
              file + ": cannot read /walls/" + name);
  return w;
}

void write_file(const std::string& path, const LayerProfiles& p) {
  h5::Handle f = h5::create_file(path);
  h5::write_attr_str(f, "schema", kSchema);

  const RunMeta& m = p.meta;
  h5::Handle g = h5::create_group(f, "meta");
  h5::write_attr_str(g, "case_name", m.case_name);
  h5::write_attr_str(g, "method", m.method);
  h5::write_attr_str(g, "version", m.version);
  h5::write_attr<std::uint64_t>(g, "seed", m.seed);
  h5::write_attr<int>(g, "d", m.d);
  h5::write_attr(g, "alpha", m.alpha);
  h5::write_attr(g, "h", m.h);
  h5::write_attr(g, "T_lo", m.T_lo);
  h5::write_attr(g, "T_hi", m.T_hi);
  h5::write_attr(g, "U_lo", m.U_lo);
  h5::write_attr(g, "U_hi", m.U_hi);
  h5::write_attr(g, "T_ratio", m.T_ratio);
  h5::write_attr(g, "dU", m.dU);
  h5::write_attr(g, "n_mean", m.n_mean);
  h5::write_attr(g, "sigma", m.sigma);
  h5::write_attr<std::int64_t>(g, "particles", m.particles);
  h5::write_attr(g, "warmup_time", m.warmup_time);
  h5::write_attr(g, "block_time", m.block_time);
  h5::write_attr_str(g, "steady_state", m.steady_state);
  h5::write_attr_str(g, "stop", m.stop);
  h5::write_attr_str(g, "start", m.start);
  h5::write_attr<int>(g, "n_layers", p.n_layers);
  h5::write_attr<int>(g, "n_blocks", p.n_blocks);

  h5::write_dataset(f, "y_edges", p.y_edges);
  h5::Handle prof = h5::create_group(f, "profiles");
  const std::vector<hsize_t> dims = {static_cast<hsize_t>(p.n_blocks),
                                     static_cast<hsize_t>(p.n_layers)};
  for (int i = 0; i < kFieldCount; ++i)
    h5::write_dataset(prof, std::string(field_name(static_cast<Field>(i))), p.data[i], dims);

  h5::Handle walls = h5::create_group(f, "walls");
  write_walls(walls, "lo", p.wall_lo);
  write_walls(walls, "hi", p.wall_hi);
  h5::Handle blocks = h5::create_group(f, "blocks");
  h5::write_dataset(blocks, "t_start", p.t_start);
  h5::write_dataset(blocks, "t_end", p.t_end);

  h5::Handle c = h5::create_group(f, "cost");
  h5::write_attr(c, "cpu_s", m.cost.cpu_s);
  h5::write_attr(c, "wall_s", m.cost.wall_s);
  h5::write_attr<std::int64_t>(c, "particles", m.cost.particles);
  h5::write_attr<std::int64_t>(c, "collisions", m.cost.collisions);
  h5::write_attr<std::int64_t>(c, "particle_moves", m.cost.particle_moves);
  h5::write_attr(c, "bytes_per_particle", m.cost.bytes_per_particle);
  h5::check(H5Fflush(f, H5F_SCOPE_GLOBAL), path + ": flush failed");
}

}  // namespace

void write_profiles(const std::string& path, const LayerProfiles& p) {
  if (p.y_edges.size() != static_cast<std::size_t>(p.n_layers) + 1)
    throw std::invalid_argument(path + ": y_edges must have n_layers + 1 entries");
  for (const auto& v : p.data)
    if (v.size() != static_cast<std::size_t>(p.n_blocks) * p.n_layers)
      throw std::invalid_argument(path + ": profile data not sized n_blocks × n_layers");
  if (p.wall_lo.size() != static_cast<std::size_t>(p.n_blocks) ||
      p.wall_hi.size() != static_cast<std::size_t>(p.n_blocks))
    throw std::invalid_argument(path + ": wall fluxes must have one entry per block");
  if (p.t_start.size() != static_cast<std::size_t>(p.n_blocks) ||
      p.t_end.size() != static_cast<std::size_t>(p.n_blocks))
    throw std::invalid_argument(path + ": block times must have one entry per block");
  h5::QuietErrors quiet;
  h5::write_atomically(path, [&](const std::string& tmp) { write_file(tmp, p); });
}

LayerProfiles read_profiles(const std::string& path) {
  h5::QuietErrors quiet;
  h5::Handle f = h5::open_file(path);
  const std::string schema = H5Aexists(f, "schema") ? h5::read_attr_str(f, "schema", path) : "";
  if (schema != kSchema && schema != kSchemaV1)
    throw std::runtime_error(path + ": not a granval profiles file (schema attribute " +
                             std::string(kSchema) + " or " + kSchemaV1 + " missing)");
  LayerProfiles p;
  RunMeta& m = p.meta;
  h5::Handle g = h5::open_group(f, "meta", path);
  m.case_name = h5::read_attr_str(g, "case_name", path);
  m.method = h5::read_attr_str(g, "method", path);
  m.version = h5::read_attr_str(g, "version", path);
  m.seed = h5::read_attr<std::uint64_t>(g, "seed", path);
  m.d = h5::read_attr<int>(g, "d", path);
  m.alpha = h5::read_attr<double>(g, "alpha", path);
  m.h = h5::read_attr<double>(g, "h", path);
  m.T_lo = h5::read_attr<double>(g, "T_lo", path);
  m.T_hi = h5::read_attr<double>(g, "T_hi", path);
  m.U_lo = h5::read_attr<double>(g, "U_lo", path);
  m.U_hi = h5::read_attr<double>(g, "U_hi", path);
  m.T_ratio = h5::read_attr<double>(g, "T_ratio", path);
  m.dU = h5::read_attr<double>(g, "dU", path);
  m.n_mean = h5::read_attr<double>(g, "n_mean", path);
  m.sigma = h5::read_attr<double>(g, "sigma", path);
  m.particles = h5::read_attr<std::int64_t>(g, "particles", path);
  m.warmup_time = h5::read_attr<double>(g, "warmup_time", path);
  m.block_time = h5::read_attr<double>(g, "block_time", path);
  m.steady_state = h5::read_attr_str(g, "steady_state", path);
  m.stop = H5Aexists(g, "stop") > 0 ? h5::read_attr_str(g, "stop", path) : "";
  m.start = H5Aexists(g, "start") > 0 ? h5::read_attr_str(g, "start", path) : "";
  const int layers = h5::read_attr<int>(g, "n_layers", path);
  const int blocks = h5::read_attr<int>(g, "n_blocks", path);
  // The counts are checked against the file's datasets before anything is sized by them (a
  // corrupt n_layers = 2^30 asked for gigabytes, issue 13).
  if (layers < 1 || blocks < 0 || static_cast<double>(layers) * std::max(blocks, 1) > 1e7)
    throw std::runtime_error(path + ": /meta n_layers = " + std::to_string(layers) +
                             ", n_blocks = " + std::to_string(blocks) +
                             ", expected n_layers >= 1, n_blocks >= 0, n_blocks * n_layers <= 1e7");
  std::vector<double> edges = h5::read_dataset<double>(f, "y_edges", path);
  if (edges.size() != static_cast<std::size_t>(layers) + 1)
    throw std::runtime_error(path + ": /y_edges has " + std::to_string(edges.size()) +
                             " entries, expected n_layers + 1 = " + std::to_string(layers + 1));
  p.resize(blocks, layers);
  p.y_edges = std::move(edges);
  h5::Handle prof = h5::open_group(f, "profiles", path);
  for (int i = 0; i < kFieldCount; ++i) {
    const std::string name(field_name(static_cast<Field>(i)));
    std::vector<hsize_t> dims;
    p.data[i] = h5::read_dataset<double>(prof, name, path, &dims);
    if (dims.size() != 2 || dims[0] != static_cast<hsize_t>(blocks) ||
        dims[1] != static_cast<hsize_t>(layers))
      throw std::runtime_error(path + ": /profiles/" + name + " must be [n_blocks][n_layers]");
  }
  h5::Handle walls = h5::open_group(f, "walls", path);
  p.wall_lo = read_walls(walls, "lo", path, blocks);
  p.wall_hi = read_walls(walls, "hi", path, blocks);
  if (schema == kSchemaV1) {
    // Written before block times were recorded: the nominal times that files claimed then.
    for (int b = 0; b < blocks; ++b) {
      p.t_start[b] = m.warmup_time + b * m.block_time;
      p.t_end[b] = p.t_start[b] + m.block_time;
    }
  } else {
    h5::Handle bt = h5::open_group(f, "blocks", path);
    p.t_start = h5::read_dataset<double>(bt, "t_start", path);
    p.t_end = h5::read_dataset<double>(bt, "t_end", path);
    if (p.t_start.size() != static_cast<std::size_t>(blocks) ||
        p.t_end.size() != static_cast<std::size_t>(blocks))
      throw std::runtime_error(path + ": /blocks/t_start and t_end must have n_blocks entries");
  }

  h5::Handle c = h5::open_group(f, "cost", path);
  m.cost.cpu_s = h5::read_attr<double>(c, "cpu_s", path);
  m.cost.wall_s = h5::read_attr<double>(c, "wall_s", path);
  m.cost.particles = h5::read_attr<std::int64_t>(c, "particles", path);
  m.cost.collisions = h5::read_attr<std::int64_t>(c, "collisions", path);
  m.cost.particle_moves = h5::read_attr<std::int64_t>(c, "particle_moves", path);
  m.cost.bytes_per_particle = h5::read_attr<double>(c, "bytes_per_particle", path);
  return p;
}

}  // namespace granval::sim
