// Locating a focal point precisely by brute force: integrate ever smaller windows of the
// job's problems around a candidate and follow the minimum of the slowest passage (min_speed).
// At a focal point that minimum is the tip of a cusp, 0 in the limit, and keeps shrinking with
// the window; at an ordinary minimum it levels off once the grid resolves it.
#pragma once

#include <cstddef>
#include <vector>

#include "src/backends/backend.hpp"
#include "src/job/job.hpp"

namespace odeatlas {

struct RefinementSettings {
  int levels = 8;      ///< windows integrated
  int cells = 64;      ///< problems per window side
  double zoom = 4;     ///< each window this much smaller than the one before
};

struct RefinedFocalPoint {
  double x = 0, y = 0;                          ///< coordinates of the job's axes
  /// The larger of the estimate's last two shifts, plus one cell of the last window.
  double uncertainty_x = 0, uncertainty_y = 0;
  std::vector<double> min_speeds;               ///< per level: the least min_speed of the window
  std::vector<double> xs, ys;                   ///< per level: where it is (the estimate after that level)
  bool converges = false;                       ///< it still shrinks with the window at the finest levels (needs >= 3 levels)
};

/// Whether refine_focal_point can re-integrate the job's problems: exactly two axes of one
/// target each and no ensemble.
bool refinable(const Job& job);

/// Refines the candidate (x, y) of the job's axes `x_axis`, `y_axis` (the job must have just
/// these two axes, each of one target, and no ensemble), starting from a window of half widths
/// (half_x, half_y). InputError for jobs it cannot refine.
RefinedFocalPoint refine_focal_point(const Job& job, std::size_t x_axis, std::size_t y_axis, double x, double y, double half_x,
                                     double half_y, const RefinementSettings& settings, Backend& backend);

}  // namespace odeatlas
