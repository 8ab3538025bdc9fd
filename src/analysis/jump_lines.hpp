// Lines along which a field on a grid jumps from about zero to a clearly non-zero value: the
// grazing lines of a y2E map (founding paper, Sect. 7: "the zero values always lie at a
// discontinuity"). Pure grid geometry, in index coordinates (x = column, y = row): where the
// lines cross the edges between neighbouring cells (from the map alone, or located more finely
// by sampling along the edges, src/analysis/edge_sampling.hpp), and how the crossings link up.
#pragma once

#include <cstddef>
#include <vector>

namespace odeatlas {

struct GridPoint {
  double x = 0, y = 0;  ///< fractional column and row indices
};
using Polyline = std::vector<GridPoint>;

/// When two neighbouring samples a, b (|a| <= |b|) straddle a line: |a| < zero, |b| - |a| > jump
/// and |a| < ratio * |b|, and the jump is at least the one from a to the sample beyond it. The
/// defaults suit y2E maps of the pressure relief valve: next to a grazing line the grazing
/// side's |y2E| grows like the square root of the distance, so the nearest cell is not exactly
/// 0; jumps with both sides clearly non-zero (the "pale" lower-order lines of the paper) are
/// excluded by the ratio.
struct JumpCriteria {
  double zero = 0.35;
  double jump = 0.25;
  double ratio = 0.4;
  std::size_t min_points = 3;  ///< shorter pieces are dropped as specks
};

/// Of the consecutive pairs (i, i + 1) of `profile` (samples along a line, in order; the first
/// and the last are only the context beyond the pairs, NaN where there is none), the one that
/// straddles a line with the largest jump; -1 when none does.
long long strongest_straddle(const std::vector<double>& profile, const JumpCriteria& criteria);

/// The edge between cell (iy, ix) and its neighbour (iy, ix + 1) (horizontal) or (iy + 1, ix)
/// (vertical).
struct GridEdge {
  std::size_t iy = 0, ix = 0;
  bool vertical = false;
};

/// Where a line crosses an edge: the fraction of the way from cell (iy, ix) to its neighbour.
struct EdgeCrossing {
  GridEdge edge;
  double offset = 0.5;
};

/// Whether |value| changes by more than `jump` from a to b (false where either is NaN).
bool jumps(double a, double b, const JumpCriteria& criteria);

/// An edge with its two cells and the cells beyond them (NaN off the grid), in order along it.
struct EdgeCells {
  GridEdge edge;
  double before_a, a, b, after_b;
};

/// The edges across which |value| jumps between two non-NaN cells: where a line may cross, seen
/// or not on the map.
std::vector<EdgeCells> jump_edges(const std::vector<double>& values, std::size_t nx, std::size_t ny, const JumpCriteria& criteria);

/// The edges whose two cells straddle a line (with the cells beyond them as context), each
/// crossed half-way: the map's own crossings, within half a cell of the line.
std::vector<EdgeCrossing> map_crossings(const std::vector<double>& values, std::size_t nx, std::size_t ny,
                                        const JumpCriteria& criteria);

/// A line as the crossings it passes through, in order; a closed one ends where it begins
/// (without repeating its first crossing).
struct CrossingChain {
  std::vector<EdgeCrossing> crossings;
  bool closed = false;
};

/// The crossings (at most one an edge) linked through each 2 x 2 block of cells like marching
/// squares: every chain, however short.
std::vector<CrossingChain> chain_crossings(const std::vector<EdgeCrossing>& crossings, std::size_t nx, std::size_t ny);

/// A crossing's point in index coordinates.
GridPoint crossing_point(const EdgeCrossing& c);

/// The chains as polylines (a closed one repeats its first point at the end); pieces of fewer
/// than `min_points` points are dropped.
std::vector<Polyline> link_crossings(const std::vector<EdgeCrossing>& crossings, std::size_t nx, std::size_t ny,
                                     std::size_t min_points);

/// The jump lines of `values` (row-major, nx columns, ny rows; NaN cells take part in no
/// line) from the map alone: link_crossings(map_crossings(...)). Each point is within half a
/// cell of the jump.
std::vector<Polyline> extract_jump_lines(const std::vector<double>& values, std::size_t nx, std::size_t ny,
                                         const JumpCriteria& criteria);

}  // namespace odeatlas
