// Axis ticks at round numbers (1, 2 or 5 times a power of ten) covering a range.
#pragma once

#include <string>
#include <vector>

namespace odeatlas {

struct Ticks {
  double low, high;            ///< the axis range, widened to whole ticks
  std::vector<double> values;  ///< from low to high
  std::string text(double v) const;
  double step = 1;
};

/// About `count` ticks over [low, high] (a degenerate range is widened by 1).
Ticks nice_ticks(double low, double high, int count = 6);

/// The round ticks inside [low, high]: the least 1-2-5 step that makes at most 5 intervals
/// (matplotlib's MaxNLocator), at most 10 when that leaves fewer than three inside (0.5 .. 2:
/// 1.0, 1.5 becomes 0.6, 0.8, .., 1.8). `values` holds only those inside.
Ticks ticks_within(double low, double high);

}  // namespace odeatlas
