// Which cells of a completed level an adaptive scan refines (issue 31): a cell is marked when one
// of the driving fields' rules marks it (refinement_levels.hpp, MarkRule) in any slice of the
// axes and ensemble members that are not refined. Read from the level's values alone, in the
// cells' order: the same values mark the same cells.
#pragma once

#include <functional>
#include <vector>

#include "src/refine/refinement_levels.hpp"

namespace odeatlas::refine {

/// A driving field's value at a point's problem (found with Levels::find) in one slice of the
/// other axes and members (0 .. slices - 1), for rule `rule`.
using FieldValue = std::function<double(std::size_t rule, const PointAt& at, long long slice)>;

/// The cells of `level` (its last completed one) that the rules mark.
std::vector<LatticeIndex> marked_cells(const Levels& levels, int level, const std::vector<MarkRule>& rules, long long slices,
                                       const FieldValue& value);

}  // namespace odeatlas::refine
