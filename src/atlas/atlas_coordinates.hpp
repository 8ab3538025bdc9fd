// The coordinate variables of an atlas, as the netCDF-4 data model wants them: one per
// dimension, at the root beside the fields (a field's dimensions are looked up in its own group
// and its ancestors), named after its dimension, an HDF5 dimension scale. A zipped axis's
// dimension has the point's index as its coordinate and one auxiliary coordinate variable per
// name along it (CF `coordinates`), since a netCDF dimension has one coordinate variable.
#pragma once

#include <hdf5.h>

#include <map>
#include <string>
#include <vector>

#include "src/atlas/h5.hpp"
#include "src/job/job.hpp"
#include "src/model_catalog.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas {

struct AtlasCoordinates {
  std::vector<h5::Handle> problem;             ///< per problem dimension, in the order of ScanSpace::dim_names()
  std::map<std::string, h5::Handle> trailing;  ///< per trailing dimension the job's fields have
  std::string auxiliary;                       ///< the zipped axes' names, blank-separated ("" without zipped axes)
};

/// Writes the coordinate variables of the job's dimensions at the root of `file` (values and
/// attributes: units, long_name, and `axis_kind`: parameter or initial_state) and makes them
/// dimension scales; `trailing_dims` are the trailing dimensions the job's fields use.
AtlasCoordinates write_coordinates(hid_t file, const Job& job, const ModelInfo& model, const ScanSpace& space,
                                   const std::vector<std::string>& trailing_dims);

/// Attaches the coordinates to a field: problem dimensions first, then `trailing_dims`.
void attach_coordinates(hid_t field, const AtlasCoordinates& c, std::size_t problem_dims,
                        const std::vector<std::string>& trailing_dims, const std::vector<std::string>& dim_names);

/// The progress group's coordinates: `tile` (0 .. tiles-1) and `status_code` (the names of the
/// status codes counted per tile), dimension scales in /progress.
struct ProgressCoordinates {
  h5::Handle tile, status_code;
};
ProgressCoordinates write_progress_coordinates(hid_t progress, long long tiles, int status_columns);

}  // namespace odeatlas
