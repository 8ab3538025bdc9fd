// Locating lines between the cells of a map by sampling along the edges they may cross. A map
// sees a grazing line only where its cells straddle it; a line whose grazing side is narrower
// than a cell (the valve's strip along y20 = 0.001, the fine windings of the spirals) shows as a
// jump between two non-zero cells, or not at all. Every edge with a jump is bisected: the
// midpoint of each of its intervals that still jumps is integrated, level by level, and the
// strongest straddle of the samples is where the line crosses the edge (to 2^-depth of a cell).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "src/analysis/jump_lines.hpp"
#include "src/atlas/field_grid.hpp"

namespace odeatlas {

struct EdgeSamplingSettings {
  int depth = 6;               ///< bisection levels: crossings to 1/64 of a cell
  long long budget = 1 << 21;  ///< at most this many problems integrated (levels past it are not done)
};

/// Integrates the problems at coordinates (x[i], y[i]) of the map's axes and returns the map's
/// value for each (NaN where there is none).
using PointSampler = std::function<std::vector<double>(const std::vector<double>& x, const std::vector<double>& y)>;

struct SampledCrossings {
  std::vector<EdgeCrossing> crossings;
  std::size_t edges = 0;        ///< edges sampled (a jump between their cells on the map)
  std::size_t hidden = 0;       ///< crossings on edges whose cells alone straddle no line
  std::size_t dismissed = 0;    ///< straddles of the map that the samples showed to be none
  int depth = 0;                ///< bisection levels done (less than asked where the budget ran out)
  long long problems = 0;       ///< integrated
};

/// The crossings of the map's lines on its edges, from the map and samples along its jump edges.
SampledCrossings sample_crossings(const FieldGrid& grid, const JumpCriteria& criteria, const EdgeSamplingSettings& settings,
                                  const PointSampler& sample);

}  // namespace odeatlas
