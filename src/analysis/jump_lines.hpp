// Lines along which a field on a grid jumps from about zero to a clearly non-zero value: the
// grazing lines of a y2E map (founding paper, Sect. 7: "the zero values always lie at a
// discontinuity"). Pure grid geometry, in index coordinates (x = column, y = row).
#pragma once

#include <cstddef>
#include <vector>

namespace odeatlas {

struct GridPoint {
  double x = 0, y = 0;  ///< fractional column and row indices
};
using Polyline = std::vector<GridPoint>;

/// When two neighbouring cells a, b (|a| <= |b|) straddle a line: |a| < zero, |b| - |a| > jump
/// and |a| < ratio * |b|, and the jump is at least the one from a to the cell beyond it. The defaults suit y2E maps of the pressure relief valve at 1024^2:
/// next to a grazing line the grazing side's |y2E| grows like the square root of the distance,
/// so the nearest cell is not exactly 0; jumps with both sides clearly non-zero (the "pale"
/// lower-order lines of the paper) are excluded by the ratio.
struct JumpCriteria {
  double zero = 0.35;
  double jump = 0.25;
  double ratio = 0.4;
  std::size_t min_points = 3;  ///< shorter pieces are dropped as specks
};

/// The jump lines of `values` (row-major, nx columns, ny rows; NaN cells take part in no
/// line), as polylines through the midpoints of the straddled cell pairs, linked through each
/// 2 x 2 block of cells like marching squares. Each point is within half a cell of the jump.
std::vector<Polyline> extract_jump_lines(const std::vector<double>& values, std::size_t nx, std::size_t ny,
                                         const JumpCriteria& criteria);

}  // namespace odeatlas
