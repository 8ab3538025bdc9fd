// Reading and writing one tile's box of an atlas dataset (the problem dimensions' box, then the
// trailing dimensions whole), the only kind of data access the atlas makes.
#pragma once

#include <hdf5.h>

#include <vector>

#include "src/scan/scan_space.hpp"

namespace odeatlas {

/// Writes `data` (row-major over the box, then the trailing dims) into the box of a dataset.
void write_box(hid_t dataset, const Box& box, const std::vector<hsize_t>& trailing, hid_t mem_type, const void* data);
/// Reads the box of a dataset into `data` (sized by the caller), in the layout of write_box.
void read_box(hid_t dataset, const Box& box, const std::vector<hsize_t>& trailing, hid_t mem_type, void* data);
/// The grid points of a box of problems: the member dimension dropped when there is one (tiles
/// always hold whole member sets).
Box grid_points(const Box& problems, bool ensemble);

}  // namespace odeatlas
