// Thin RAII over the HDF5 C API.
#include "src/atlas/h5.hpp"

#include <hdf5_hl.h>

#include <algorithm>
#include <cstdio>

namespace odeatlas::h5 {

void Handle::reset() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    default: break;
  }
  id_ = -1;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: " + what + " failed");
}

void quiet_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

Handle simple_space(const std::vector<hsize_t>& dims) {
  return Handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "create dataspace");
}

Handle string_type() {
  Handle t(H5Tcopy(H5T_C_S1), "string type");
  check(H5Tset_size(t, H5T_VARIABLE), "variable-length string");
  check(H5Tset_cset(t, H5T_CSET_UTF8), "utf-8 string");
  return t;
}

Handle char_type() {
  Handle t(H5Tcopy(H5T_C_S1), "character type");
  check(H5Tset_size(t, 1), "character size");
  check(H5Tset_strpad(t, H5T_STR_NULLTERM), "character padding");
  return t;
}

Handle netcdf_dimension(hid_t group, const std::string& name, hsize_t size) {
  Handle space = simple_space({size});
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), "dcpl");
  check(H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY), "early allocation");  // zeros: comparable by h5diff
  Handle d(H5Dcreate2(group, name.c_str(), H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), "create dimension " + name);
  char label[96];
  std::snprintf(label, sizeof label, "This is a netCDF dimension but not a netCDF variable.%10d", static_cast<int>(size));
  check(H5DSset_scale(d, label), "make dimension " + name);
  return d;
}

void write_raw_attribute(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                         const void* data) {
  if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "replace attribute " + name);
  Handle space = dims.empty() ? Handle(H5Screate(H5S_SCALAR), "scalar space") : simple_space(dims);
  Handle a(H5Acreate2(obj, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), "create attribute " + name);
  bool empty = false;  // an empty list (a model without parameters): the attribute, nothing to write
  for (const hsize_t d : dims) empty = empty || d == 0;
  if (!empty) check(H5Awrite(a, mem_type, data), "write attribute " + name);
}

namespace {
Handle write_whole(hid_t group, const std::string& name, hid_t file_type, hid_t mem_type, std::size_t n, const void* data,
                   std::vector<hsize_t> dims = {}) {
  if (dims.empty()) dims = {n};
  Handle space = simple_space(dims);
  Handle d(H5Dcreate2(group, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create dataset " + name);
  if (n > 0) check(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name);
  return d;
}
}  // namespace

Handle write_dataset(hid_t group, const std::string& name, const std::vector<double>& values) {
  return write_whole(group, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.size(), values.data());
}

Handle write_dataset(hid_t group, const std::string& name, const std::vector<long long>& values) {
  return write_whole(group, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, values.size(), values.data());
}

Handle write_dataset(hid_t group, const std::string& name, const std::vector<long long>& values, const std::vector<hsize_t>& dims) {
  return write_whole(group, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, values.size(), values.data(), dims);
}

void write_attribute(hid_t obj, const std::string& name, const std::vector<long long>& values) {
  write_raw_attribute(obj, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, {values.size()}, values.data());
}

Handle write_dataset(hid_t group, const std::string& name, const std::vector<std::string>& values) {
  Handle t = string_type();
  std::vector<const char*> p;
  for (const std::string& s : values) p.push_back(s.c_str());
  return write_whole(group, name, t, t, values.size(), p.data());
}

void write_attribute(hid_t obj, const std::string& name, const std::string& value) {
  Handle t = string_type();
  const char* p = value.c_str();
  write_raw_attribute(obj, name, t, t, {}, &p);
}

void write_attribute(hid_t obj, const std::string& name, double value) {
  write_raw_attribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &value);
}

void write_attribute(hid_t obj, const std::string& name, long long value) {
  write_raw_attribute(obj, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, {}, &value);
}

void write_attribute(hid_t obj, const std::string& name, const std::vector<double>& values) {
  write_raw_attribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {values.size()}, values.data());
}

void write_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  Handle t = string_type();
  std::vector<const char*> p;
  for (const std::string& s : values) p.push_back(s.c_str());
  write_raw_attribute(obj, name, t, t, {values.size()}, p.data());
}

bool has_attribute(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

std::string read_string_attribute(hid_t obj, const std::string& name) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name);
  Handle t = string_type();
  char* p = nullptr;
  check(H5Aread(a, t, &p), "read attribute " + name);
  std::string s = p ? p : "";
  if (p) H5free_memory(p);
  return s;
}

std::vector<std::string> read_string_list_attribute(hid_t obj, const std::string& name) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name);
  Handle space(H5Aget_space(a), "dataspace of attribute " + name);
  std::vector<char*> p(static_cast<std::size_t>(std::max<hssize_t>(0, H5Sget_simple_extent_npoints(space))), nullptr);
  Handle t = string_type();
  if (!p.empty()) check(H5Aread(a, t, p.data()), "read attribute " + name);
  std::vector<std::string> out;
  for (char* c : p) {
    out.push_back(c ? c : "");
    if (c) H5free_memory(c);
  }
  return out;
}

long long read_long_attribute(hid_t obj, const std::string& name) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name);
  long long v = 0;
  check(H5Aread(a, H5T_NATIVE_LLONG, &v), "read attribute " + name);
  return v;
}

template <class T>
std::vector<T> read_all(hid_t file, const std::string& path, hid_t mem_type) {
  Handle d(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open dataset " + path);
  Handle space(H5Dget_space(d), "dataspace of " + path);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<T> v(static_cast<std::size_t>(n));
  if (n > 0) check(H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "read " + path);
  return v;
}

template std::vector<unsigned char> read_all<unsigned char>(hid_t, const std::string&, hid_t);
template std::vector<double> read_all<double>(hid_t, const std::string&, hid_t);
template std::vector<long long> read_all<long long>(hid_t, const std::string&, hid_t);
template std::vector<signed char> read_all<signed char>(hid_t, const std::string&, hid_t);

}  // namespace odeatlas::h5
