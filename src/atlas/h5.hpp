// Thin RAII over the HDF5 C API: every handle closes itself; every failure throws with context.
#pragma once

#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace odeatlas::h5 {

/// Owns one HDF5 identifier (file, group, dataset, space, type, property list, attribute).
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, const std::string& what) : id_(id) {
    if (id < 0) throw std::runtime_error("HDF5: " + what + " failed");
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = -1;
    }
    return *this;
  }
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset();

 private:
  hid_t id_ = -1;
};

void check(herr_t status, const std::string& what);

/// Silences HDF5's own error stack printing (errors become exceptions with our messages).
void quiet_errors();

Handle simple_space(const std::vector<hsize_t>& dims);
Handle string_type();
/// One character: the element of a netCDF character array (NC_CHAR), strings of fixed width
/// along its last dimension (parallel writes take no variable-length data).
Handle char_type();
/// A netCDF dimension without a coordinate variable (the netCDF library's own convention: a
/// dimension scale, never written, whose NAME says so), in `group`.
Handle netcdf_dimension(hid_t group, const std::string& name, hsize_t size);

void write_attribute(hid_t obj, const std::string& name, const std::string& value);
void write_attribute(hid_t obj, const std::string& name, double value);
void write_attribute(hid_t obj, const std::string& name, long long value);
void write_attribute(hid_t obj, const std::string& name, const std::vector<double>& values);
void write_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values);
void write_attribute(hid_t obj, const std::string& name, const std::vector<long long>& values);
/// An attribute of any type: `dims` empty for a scalar (replaces one of that name).
void write_raw_attribute(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                         const void* data);

/// A 1-D dataset holding `values`, written whole (coordinates).
Handle write_dataset(hid_t group, const std::string& name, const std::vector<double>& values);
Handle write_dataset(hid_t group, const std::string& name, const std::vector<long long>& values);
Handle write_dataset(hid_t group, const std::string& name, const std::vector<std::string>& values);
/// An N-D dataset of `dims` holding `values` (row-major), written whole.
Handle write_dataset(hid_t group, const std::string& name, const std::vector<long long>& values, const std::vector<hsize_t>& dims);

bool has_attribute(hid_t obj, const std::string& name);
std::string read_string_attribute(hid_t obj, const std::string& name);
long long read_long_attribute(hid_t obj, const std::string& name);
/// A 1-D attribute of variable-length strings.
std::vector<std::string> read_string_list_attribute(hid_t obj, const std::string& name);

/// Reads a whole 1-D or N-D dataset of the given native type into a flat vector.
template <class T>
std::vector<T> read_all(hid_t file, const std::string& path, hid_t mem_type);

}  // namespace odeatlas::h5
