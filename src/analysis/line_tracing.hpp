// Following grazing lines past where a map loses them. A line that ends inside the map usually
// goes on, thinner than a cell (the tip of a tongue, a winding of a spiral): from each open end,
// the 2 x 2 block of cells it would enter next is sampled on a finer lattice, the lines found
// there are kept, and wherever they leave the block across an edge the map had no crossing on,
// the block beyond is sampled next, wave after wave, until the line ends at the lattice's
// resolution too, meets a line the map has, leaves the map, or the budget is spent.
#pragma once

#include <cstddef>
#include <vector>

#include "src/analysis/edge_sampling.hpp"
#include "src/analysis/jump_lines.hpp"
#include "src/atlas/field_grid.hpp"

namespace odeatlas {

struct LineTracingSettings {
  int lattice = 8;   ///< intervals per region side: (lattice + 1)^2 points a region
  int levels = 3;    ///< lattices within lattices: a line followed to 1 / lattice^levels of a map cell
  int waves = 4096;   ///< at most this many regions followed one after another from an end
};

struct TracedLines {
  std::vector<Polyline> lines;  ///< in the map's index coordinates
  std::size_t ends = 0;         ///< open ends followed
  std::size_t specks = 0;       ///< pieces too short to be lines (or loops around a cell or two), followed all around
  std::size_t regions = 0;      ///< regions sampled
  int waves = 0;                ///< done (fewer than allowed: every trace ended)
  bool budget_spent = false;
  long long problems = 0;
};

/// Follows the open ends of the lines through `crossings` on the map `grid`, integrating at
/// most `budget` problems.
TracedLines trace_line_ends(const FieldGrid& grid, const std::vector<EdgeCrossing>& crossings, const JumpCriteria& criteria,
                            const LineTracingSettings& settings, long long budget, const PointSampler& sample);

}  // namespace odeatlas
