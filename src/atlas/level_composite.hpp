// The composite of an adaptive scan's levels (docs/atlas.md, "Refined levels"): a field over the
// two refined axes on the finest lattice, each point from the finest level that covers it.
#pragma once

#include <hdf5.h>

#include <functional>
#include <vector>

#include "src/atlas/field_grid.hpp"

namespace odeatlas {

/// A batch's values per point (its field reduced as level 0's was), by batch (>= 1).
using LevelValues = std::function<std::vector<double>(int batch)>;

/// Replaces `grid` (level 0's field over two dimensions) by the composite of levels up to
/// q.finest_level (-1: all; else the batches before the first finer one, the atlas as a run of
/// that many levels made it) where the atlas has levels and the grid's dimensions are the
/// refined axes; leaves it as it is otherwise. A lattice point a batch computed keeps its value;
/// any other point takes the value of the nearest corner of the finest level's cell around it.
void compose_levels(hid_t file, const FieldQuery& q, FieldGrid& grid, const LevelValues& level_values);

}  // namespace odeatlas
