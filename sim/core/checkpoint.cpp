// HDF5 layout of a checkpoint: root attribute kind (string); groups /f64, /i64, /u64 with one
// 1-D dataset per key; group /str with one string attribute per key.
#include "granval/sim/checkpoint.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "h5_detail.hpp"

namespace granval::sim {
namespace {

template <class M>
const typename M::mapped_type& find(const M& m, const std::string& key, const char* what) {
  const auto it = m.find(key);
  if (it == m.end())
    throw std::runtime_error(std::string("checkpoint: missing ") + what + " " + key);
  return it->second;
}

void check_key(const std::string& key) {
  if (key.empty() || key.find('/') != std::string::npos || key.find('.') == 0)
    throw std::invalid_argument("checkpoint: bad key '" + key + "'");
}

// The n names of a group's members (links or attributes): get_name(i, buffer, size) is
// H5Lget_name_by_idx or H5Aget_name_by_idx by index i, returning the name's length.
template <class GetName>
std::vector<std::string> names(hsize_t n, GetName get_name) {
  std::vector<std::string> out;
  for (hsize_t i = 0; i < n; ++i) {
    std::string key(static_cast<std::size_t>(get_name(i, nullptr, 0)), '\0');
    get_name(i, key.data(), key.size() + 1);
    out.push_back(std::move(key));
  }
  return out;
}

template <class T>
void read_group(hid_t f, const char* name, const std::string& path,
                std::map<std::string, std::vector<T>>& out) {
  h5::Handle g = h5::open_group(f, name, path);
  H5G_info_t info;
  h5::check(H5Gget_info(g, &info), path + ": H5Gget_info");
  const auto link = [&](hsize_t i, char* buf, std::size_t size) {
    return H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, size, H5P_DEFAULT);
  };
  for (const std::string& key : names(info.nlinks, link))
    out[key] = h5::read_dataset<T>(g, key, path);
}

}  // namespace

namespace {
template <class T>
void require(const std::vector<T>& v, T lo, T hi, const std::string& key, bool finite_only) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    const T x = v[i];
    if (finite_only ? std::isfinite(static_cast<double>(x)) : (x >= lo && x <= hi)) continue;
    std::ostringstream o;
    o.precision(17);
    o << "checkpoint: " << key << "[" << i << "] = " << x << ", expected "
      << (finite_only ? std::string("a finite value") : "a value in [" + std::to_string(lo) +
                                                             ", " + std::to_string(hi) + "]")
      << " (a corrupted or foreign checkpoint: delete it to start afresh)";
    throw CheckpointMismatch(o.str());
  }
}
}  // namespace

void require_in(const std::vector<double>& v, double lo, double hi, const std::string& key) {
  require(v, lo, hi, key, false);
}
void require_in(const std::vector<std::int64_t>& v, std::int64_t lo, std::int64_t hi,
                const std::string& key) {
  require(v, lo, hi, key, false);
}
void require_finite(const std::vector<double>& v, const std::string& key) {
  require(v, 0.0, 0.0, key, true);
}

double Checkpoint::get(const std::string& key) const {
  const auto& v = find(f64, key, "f64");
  if (v.size() != 1) throw std::runtime_error("checkpoint: " + key + " is not a scalar");
  return v[0];
}
std::int64_t Checkpoint::get_int(const std::string& key) const {
  const auto& v = find(i64, key, "i64");
  if (v.size() != 1) throw std::runtime_error("checkpoint: " + key + " is not a scalar");
  return v[0];
}
const std::vector<double>& Checkpoint::array(const std::string& key) const {
  return find(f64, key, "f64");
}
const std::vector<std::int64_t>& Checkpoint::int_array(const std::string& key) const {
  return find(i64, key, "i64");
}
const std::string& Checkpoint::text(const std::string& key) const {
  return find(str, key, "str");
}

void Checkpoint::put_rng(const std::string& key, const Rng::State& s) {
  u64[key] = {s.s[0], s.s[1], s.s[2], s.s[3]};
  f64[key + "_cached"] = {s.cached_normal};
  i64[key + "_has_cached"] = {s.has_cached ? 1 : 0};
}
Rng::State Checkpoint::get_rng(const std::string& key) const {
  const auto& w = find(u64, key, "u64");
  if (w.size() != 4) throw std::runtime_error("checkpoint: bad RNG state " + key);
  Rng::State s;
  for (int i = 0; i < 4; ++i) s.s[i] = w[i];
  s.cached_normal = get(key + "_cached");
  s.has_cached = get_int(key + "_has_cached") != 0;
  return s;
}
void Checkpoint::put_tally(const std::string& key, const WallTally& t) {
  i64[key + "_hits"] = {t.hits};
  f64[key] = {t.momentum_in.x, t.momentum_in.y, t.momentum_in.z, t.energy_in};
}
WallTally Checkpoint::get_tally(const std::string& key) const {
  const auto& v = array(key);
  if (v.size() != 4) throw CheckpointMismatch("checkpoint: bad wall tally " + key);
  require_finite(v, key);
  WallTally t;
  t.hits = get_int(key + "_hits");
  t.momentum_in = {v[0], v[1], v[2]};
  t.energy_in = v[3];
  return t;
}
void Checkpoint::put_sampler(const std::string& key, LayerSampler& s) {
  f64[key] = s.raw();
  i64[key + "_snapshots"] = {s.raw_snapshots()};
}
void Checkpoint::get_sampler(const std::string& key, LayerSampler& s) const {
  const auto& v = array(key);
  if (v.size() != s.raw().size())
    throw CheckpointMismatch("checkpoint: sampler " + key + " has a different layer count");
  require_finite(v, key);
  s.raw() = v;
  s.raw_snapshots() = get_int(key + "_snapshots");
}

void Checkpoint::put_profiles(const LayerProfiles& p) {
  for (int f = 0; f < kFieldCount; ++f)
    f64["prof_" + std::string(field_name(static_cast<Field>(f)))] = p.data[f];
  std::vector<double> wl, wh;
  for (int b = 0; b < p.n_blocks; ++b) {
    const WallFlux &lo = p.wall_lo[b], &hi = p.wall_hi[b];
    wl.insert(wl.end(), {lo.px, lo.py, lo.energy, lo.hits});
    wh.insert(wh.end(), {hi.px, hi.py, hi.energy, hi.hits});
  }
  f64["walls_lo"] = wl, f64["walls_hi"] = wh;
  f64["prof_t_start"] = p.t_start, f64["prof_t_end"] = p.t_end;
}

void Checkpoint::get_profiles(LayerProfiles& p) const {
  const auto sized = [&](const std::string& key, std::size_t n) -> const std::vector<double>& {
    const auto& v = array(key);
    if (v.size() != n)
      throw CheckpointMismatch("checkpoint: " + key + " holds " + std::to_string(v.size()) +
                               " values, expected " + std::to_string(n) +
                               " (a corrupted or foreign checkpoint: delete it to start afresh)");
    return v;
  };
  for (int f = 0; f < kFieldCount; ++f) {
    const std::string key = "prof_" + std::string(field_name(static_cast<Field>(f)));
    p.data[f] = sized(key, p.data[f].size());
  }
  const std::size_t B = static_cast<std::size_t>(p.n_blocks);
  const auto& wl = sized("walls_lo", 4 * B);
  const auto& wh = sized("walls_hi", 4 * B);
  require_finite(wl, "walls_lo"), require_finite(wh, "walls_hi");
  require_finite(sized("prof_t_start", p.t_start.size()), "prof_t_start");
  require_finite(sized("prof_t_end", p.t_end.size()), "prof_t_end");
  for (int b = 0; b < p.n_blocks; ++b) {
    p.wall_lo[b] = {wl[4 * b], wl[4 * b + 1], wl[4 * b + 2], wl[4 * b + 3]};
    p.wall_hi[b] = {wh[4 * b], wh[4 * b + 1], wh[4 * b + 2], wh[4 * b + 3]};
  }
  p.t_start = array("prof_t_start");
  p.t_end = array("prof_t_end");
}

void Checkpoint::put_test_block(const std::string& key, const TestBlock& b) {
  f64[key + "_T"] = b.T, f64[key + "_T_err"] = b.T_err;
  f64[key + "_ux"] = b.ux, f64[key + "_ux_err"] = b.ux_err;
  f64[key + "_bal"] = {b.momentum, b.momentum_err, b.energy, b.energy_err, b.energy_scale};
}

TestBlock Checkpoint::get_test_block(const std::string& key) const {
  TestBlock b;
  b.T = array(key + "_T"), b.T_err = array(key + "_T_err");
  b.ux = array(key + "_ux"), b.ux_err = array(key + "_ux_err");
  const auto& bal = array(key + "_bal");
  b.momentum = bal[0], b.momentum_err = bal[1], b.energy = bal[2];
  b.energy_err = bal[3], b.energy_scale = bal[4];
  return b;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  for (const auto& [k, v] : c.f64) check_key(k);
  for (const auto& [k, v] : c.i64) check_key(k);
  for (const auto& [k, v] : c.u64) check_key(k);
  for (const auto& [k, v] : c.str) check_key(k);
  h5::QuietErrors quiet;
  h5::write_atomically(path, [&](const std::string& tmp) {
    h5::Handle f = h5::create_file(tmp);
    h5::write_attr_str(f, "kind", c.kind);
    h5::Handle gf = h5::create_group(f, "f64"), gi = h5::create_group(f, "i64"),
               gu = h5::create_group(f, "u64"), gs = h5::create_group(f, "str");
    for (const auto& [k, v] : c.f64) h5::write_dataset(gf, k, v);
    for (const auto& [k, v] : c.i64) h5::write_dataset(gi, k, v);
    for (const auto& [k, v] : c.u64) h5::write_dataset(gu, k, v);
    for (const auto& [k, v] : c.str) h5::write_attr_str(gs, k, v);
    h5::check(H5Fflush(f, H5F_SCOPE_GLOBAL), tmp + ": flush failed");
  });
}

Checkpoint read_checkpoint(const std::string& path) {
  h5::QuietErrors quiet;
  h5::Handle f = h5::open_file(path);
  Checkpoint c;
  c.kind = h5::read_attr_str(f, "kind", path);
  read_group(f, "f64", path, c.f64);
  read_group(f, "i64", path, c.i64);
  read_group(f, "u64", path, c.u64);
  h5::Handle gs = h5::open_group(f, "str", path);
  H5O_info_t info;
  h5::check(H5Oget_info(gs, &info), path + ": H5Oget_info");
  const auto attr = [&](hsize_t i, char* buf, std::size_t size) {
    return H5Aget_name_by_idx(gs, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, size, H5P_DEFAULT);
  };
  for (const std::string& key : names(info.num_attrs, attr))
    c.str[key] = h5::read_attr_str(gs, key, path);
  return c;
}

}  // namespace granval::sim
