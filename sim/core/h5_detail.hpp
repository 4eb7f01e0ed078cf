// Private helpers over the HDF5 C API shared by h5io.cpp and checkpoint.cpp (not installed, not
// part of the public face of sim/core). RAII handles, attribute and 1-D/2-D dataset I/O with
// errors as std::runtime_error naming the file and object, and the temp-name + rename rule of
// DESIGN ("a killed run leaves no corrupt file").
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace granval::sim::h5 {

// Closes an hid_t with the right H5*close on scope exit.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer c) : id_(id), close_(c) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  ~Handle() {
    if (id_ >= 0 && close_) close_(id_);
  }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }  // NOLINT: implicit by design, for the C API

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// Silences HDF5's automatic error-stack printing while alive (we throw our own messages).
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

inline void check(herr_t rc, const std::string& what) {
  if (rc < 0) throw std::runtime_error(what);
}
inline Handle checked(hid_t id, Handle::Closer c, const std::string& what) {
  if (id < 0) throw std::runtime_error(what);
  return Handle(id, c);
}

inline Handle create_file(const std::string& path) {
  return checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                 path + ": cannot create HDF5 file");
}
inline Handle open_file(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
  return checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                 path + ": not a readable HDF5 file");
}
inline Handle create_group(hid_t parent, const std::string& name) {
  return checked(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                 "cannot create group " + name);
}
inline Handle open_group(hid_t parent, const std::string& name, const std::string& file) {
  return checked(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose,
                 file + ": missing group " + name);
}
inline bool exists(hid_t parent, const std::string& name) {
  return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0;
}

// ---- attributes (scalars and variable-length UTF-8 strings) ----
template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<std::int64_t>() {
  return H5T_NATIVE_INT64;
}
template <>
inline hid_t native_type<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}
template <>
inline hid_t native_type<int>() {
  return H5T_NATIVE_INT;
}

template <class T>
void write_attr(hid_t obj, const std::string& name, T value) {
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Handle a =
      checked(H5Acreate2(obj, name.c_str(), native_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose, "cannot create attribute " + name);
  check(H5Awrite(a, native_type<T>(), &value), "cannot write attribute " + name);
}

inline Handle string_type() {
  Handle t = checked(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check(H5Tset_size(t, H5T_VARIABLE), "H5Tset_size");
  check(H5Tset_cset(t, H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

inline void write_attr_str(hid_t obj, const std::string& name, const std::string& value) {
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Handle t = string_type();
  Handle a = checked(H5Acreate2(obj, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                     "cannot create attribute " + name);
  const char* p = value.c_str();
  check(H5Awrite(a, t, &p), "cannot write attribute " + name);
}

template <class T>
T read_attr(hid_t obj, const std::string& name, const std::string& file) {
  Handle a = checked(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose,
                     file + ": missing attribute " + name);
  T v{};
  check(H5Aread(a, native_type<T>(), &v), file + ": cannot read attribute " + name);
  return v;
}

inline std::string read_attr_str(hid_t obj, const std::string& name, const std::string& file) {
  Handle a = checked(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose,
                     file + ": missing attribute " + name);
  Handle ft = checked(H5Aget_type(a), H5Tclose, "H5Aget_type");
  if (H5Tget_class(ft) != H5T_STRING)
    throw std::runtime_error(file + ": attribute " + name + " is not a string");
  if (H5Tis_variable_str(ft) > 0) {
    Handle t = string_type();
    char* p = nullptr;
    check(H5Aread(a, t, &p), file + ": cannot read attribute " + name);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t n = H5Tget_size(ft);
  std::string s(n, '\0');
  check(H5Aread(a, ft, s.data()), file + ": cannot read attribute " + name);
  s.resize(s.find('\0') == std::string::npos ? n : s.find('\0'));
  return s;
}

// ---- datasets of rank 1 or 2 ----
template <class T>
void write_dataset(hid_t parent, const std::string& name, const std::vector<T>& v,
                   std::vector<hsize_t> dims = {}) {
  if (dims.empty()) dims = {static_cast<hsize_t>(v.size())};
  hsize_t total = 1;
  for (hsize_t x : dims) total *= x;
  if (total != v.size()) throw std::logic_error("write_dataset " + name + ": size mismatch");
  Handle space = checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                         H5Sclose, "H5Screate_simple");
  Handle ds = checked(H5Dcreate2(parent, name.c_str(), native_type<T>(), space, H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT),
                      H5Dclose, "cannot create dataset " + name);
  if (total > 0)
    check(H5Dwrite(ds, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          "cannot write dataset " + name);
}

// Reads a dataset; `dims` receives its shape.
template <class T>
std::vector<T> read_dataset(hid_t parent, const std::string& name, const std::string& file,
                            std::vector<hsize_t>* dims = nullptr) {
  Handle ds = checked(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose,
                      file + ": missing dataset " + name);
  Handle space = checked(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0 || rank > 4) throw std::runtime_error(file + ": bad rank of dataset " + name);
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, d.data(), nullptr);
  hsize_t total = 1;
  for (hsize_t x : d) total *= x;
  std::vector<T> v(total);
  if (total > 0)
    check(H5Dread(ds, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          file + ": cannot read dataset " + name);
  if (dims) *dims = d;
  return v;
}

// Writes through `write(tmp)` to path + ".tmp", then renames onto `path` (DESIGN outputs).
template <class F>
void write_atomically(const std::string& path, F&& write) {
  const std::string tmp = path + ".tmp";
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename from " + tmp + ": " + ec.message());
  }
}

}  // namespace granval::sim::h5
