// The levels of an adaptive scan over two of its axes (issue 31): level 0 is the scan's grid of
// na x nb points; each marked cell of level k becomes a factor x factor block of level k + 1
// cells, and the points of level k + 1's lattice inside the marked cells that are not on level
// k's lattice are level k + 1's problems. Corners are shared: no point is computed twice, and a
// point keeps the level where it was first computed. Everything follows from the marked cells
// alone, in one order (points and cells sorted by their lattice indices), so that the same marks
// give the same problems whatever ranks or tiles computed the level before.
#pragma once

#include <optional>
#include <utility>
#include <vector>

namespace odeatlas::refine {

/// A point of a level's lattice, or a cell by its corner with the lowest indices.
struct LatticeIndex {
  long long i = 0, j = 0;  ///< along the first and the second refined axis
  bool operator<(const LatticeIndex& o) const { return i != o.i ? i < o.i : j < o.j; }
  bool operator==(const LatticeIndex& o) const { return i == o.i && j == o.j; }
};

/// Where a point's problem is: the level that computed it and its index among that level's points.
struct PointAt {
  int level = 0;
  long long index = 0;
};

class Levels {
 public:
  /// Level 0 of na x nb points (na, nb >= 2) and the factor per level (>= 2).
  Levels(long long na, long long nb, int factor);

  int factor() const { return factor_; }
  /// Levels built so far (1: level 0 alone).
  int count() const { return static_cast<int>(points_.size()) + 1; }
  /// The lattice's points along each axis at `level`: (n - 1) factor^level + 1.
  long long size_a(int level) const;
  long long size_b(int level) const;

  /// How many problems (points) `level` computed: level 0 its whole grid.
  long long point_count(int level) const;
  /// Point k of `level` (level 0: row-major, k = i nb + j; others in sorted order).
  LatticeIndex point(int level, long long k) const;
  /// The point (i, j) of `level`'s lattice: the level that computed it and its index there;
  /// nothing when no level has.
  std::optional<PointAt> find(int level, LatticeIndex p) const;

  /// The cells of `level` (those of level 0 all; a later level's: the blocks of the marked cells
  /// of the level before), sorted.
  std::vector<LatticeIndex> cells(int level) const;
  /// The cells of `level` marked for refinement (after refine), sorted.
  const std::vector<LatticeIndex>& marked(int level) const { return marked_.at(static_cast<std::size_t>(level)); }

  /// The points level count() would compute if these cells of the last level were marked (for a
  /// ceiling on the problems, before refining).
  long long new_point_count(const std::vector<LatticeIndex>& marked) const;
  /// Builds level count() from the marked cells of the last level (any order, repeats allowed).
  void refine(std::vector<LatticeIndex> marked);

 private:
  std::vector<LatticeIndex> new_points(const std::vector<LatticeIndex>& marked) const;

  long long na_, nb_;
  int factor_;
  std::vector<std::vector<LatticeIndex>> points_;  ///< of levels 1, 2, ...: sorted
  std::vector<std::vector<LatticeIndex>> marked_;  ///< of levels 0, 1, ...: sorted
};

/// How a field marks a cell from its corners' values: any difference (a categorical field:
/// period, status, attractor count), or a spread above an absolute threshold, or above a
/// relative one (times the largest magnitude among the corners). NaN differs from every number
/// and not from NaN.
struct MarkRule {
  enum class Kind { categorical, absolute, relative };
  Kind kind = Kind::categorical;
  double threshold = 0;
};

/// Whether the rule marks a cell whose corners hold these values.
bool marks(const MarkRule& rule, const double (&corners)[4]);

}  // namespace odeatlas::refine
