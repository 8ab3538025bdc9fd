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

}  // namespace odeatlas
