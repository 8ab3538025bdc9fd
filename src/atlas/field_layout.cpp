// How each field is laid out in the atlas (see field_layout.hpp).
#include "src/atlas/field_layout.hpp"

#include <algorithm>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace odeatlas {

int kept_section_points(const Job& job) { return std::min(job.section_points, job.protocol.recorded_periods); }

namespace {

/// The HDF5 file and memory types of an element type.
std::pair<hid_t, hid_t> hdf5_types(Element e) {
  switch (e) {
    case Element::i8: return {H5T_STD_I8LE, H5T_NATIVE_SCHAR};
    case Element::i32: return {H5T_STD_I32LE, H5T_NATIVE_INT};
    case Element::i64: return {H5T_STD_I64LE, H5T_NATIVE_LLONG};
    case Element::f64: return {H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE};
  }
  throw std::logic_error("unknown element type");
}

}  // namespace

std::vector<FieldLayout> field_layouts(const Job& job, const ModelInfo& model) {
  const hsize_t nc = job.components.size();
  const hsize_t ns = static_cast<hsize_t>(kept_section_points(job));
  const hsize_t ne = model.events.size();
  std::vector<FieldLayout> out;
  for (Field f : job.fields) {
    const FieldSpec& spec = field_spec(f);
    FieldLayout l{f, 0, 0, {}, {}, spec.per_grid_point};
    std::tie(l.file_type, l.mem_type) = hdf5_types(spec.element);
    l.trailing_dims = trailing_dimensions(spec.trailing);
    for (const std::string& d : l.trailing_dims)
      l.trailing.push_back(d == "component"      ? nc
                           : d == "section_time" ? ns
                           : d == "event"        ? ne
                           : d == "collapse_value" ? hsize_t{2}
                                                 : static_cast<hsize_t>(job.ensemble.count));  // attractor_index
    out.push_back(l);
  }
  return out;
}

double field_entry_bytes(const FieldLayout& f) {
  double n = static_cast<double>(H5Tget_size(f.file_type));
  for (hsize_t t : f.trailing) n *= static_cast<double>(t);
  return n;
}

}  // namespace odeatlas
