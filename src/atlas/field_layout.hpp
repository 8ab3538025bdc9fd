// How each field is laid out in the atlas: its HDF5 types, its trailing dimensions and their
// coordinate names; and the bytes it takes.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

#include "src/job/job.hpp"
#include "src/model_catalog.hpp"

namespace odeatlas {

/// The section points an atlas keeps per problem: the last K, at most the recorded periods.
int kept_section_points(const Job& job);

struct FieldLayout {
  Field field;
  hid_t file_type, mem_type;
  std::vector<hsize_t> trailing;
  std::vector<std::string> trailing_dims;  ///< their names (and their coordinate variables')
  bool per_grid_point = false;  ///< one value per grid point: the member dimension is dropped
};

/// The layouts of the job's fields, in the job's order.
std::vector<FieldLayout> field_layouts(const Job& job, const ModelInfo& model);

/// Bytes of one entry (a problem's, or a grid point's) of the field in the file.
double field_entry_bytes(const FieldLayout& f);

}  // namespace odeatlas
