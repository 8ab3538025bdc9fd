// The netCDF and CF conventions an atlas follows, so that xarray, the netCDF library and the
// tools built on it (ncdump, MATLAB's ncread, Julia's NCDatasets, ncview, Panoply) label, mask
// and decode it without odeatlas: per field its units, long_name, _FillValue and, for codes,
// flag_values and flag_meanings; per file its title, history, source and Conventions.
#pragma once

#include <hdf5.h>

#include <ctime>
#include <string>

#include "src/atlas/field_layout.hpp"
#include "src/fields/field_table.hpp"
#include "src/job/job.hpp"
#include "src/model_catalog.hpp"

namespace odeatlas {

constexpr const char* cf_conventions = "CF-1.8";

/// What a field holds where it has no value (a problem not computed yet, max/min of a problem
/// that ended before its recorded part, an event field without an event): NaN for floats, -1
/// (not computed) for `status`, and netCDF's default fill values for the other integers
/// (-2147483647 int32, -9223372036854775806 int64). In native layout, for H5Dwrite.
const void* fill_value(Element e);

/// Writes the field's units, long_name, _FillValue and (for fields with codes) flag_values and
/// flag_meanings; `auxiliary` names the auxiliary coordinates of its zipped dimensions (CF
/// `coordinates`; "" for none).
void write_field_attributes(hid_t dataset, const FieldLayout& layout, const std::string& auxiliary);

/// A time as the history writes it, "2026-12-21T04:20:12Z".
std::string utc_timestamp(std::time_t t);
/// One line of an atlas's history, "2026-12-21T04:20:12Z: WHAT (odeatlas VERSION)", now.
std::string history_line(const std::string& what);

/// The file's title (the job's, or one naming the model), `history`, `source` (this build) and
/// `Conventions`.
void write_file_attributes(hid_t file, const Job& job, const std::string& history);

}  // namespace odeatlas
