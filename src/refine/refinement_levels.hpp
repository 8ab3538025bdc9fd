// The levels of an adaptive scan over two of its axes (issue 31): level 0 is the scan's grid of
// na x nb points; each marked cell of level k becomes a factor x factor block of level k + 1
// cells, and the points of level k + 1's lattice inside the marked cells that no level has yet
// are level k + 1's problems. Corners are shared: no point is computed twice, and a point keeps
// the level where it was first computed.
//
// The points are computed in batches: batch 0 is level 0's grid; each later batch is made of
// cells of one level marked together (the level's first marks, or more of them found when the
// front of a boundary is followed past the cells first marked: refinement_marks.hpp). A level
// may so grow over several batches. Everything follows from the batches' marked cells alone, in
// one order (points and cells sorted by their lattice indices), so that the same marks give the
// same problems whatever ranks or tiles computed the batches before.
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
  bool operator!=(const LatticeIndex& o) const { return !(*this == o); }
};

/// Where a point's problem is: the batch that computed it (0: level 0's grid) and its index
/// among that batch's points.
struct PointAt {
  int batch = 0;
  long long index = 0;
};

/// The cells of level `level` - 1 marked together, and the points of level `level` they added.
struct Batch {
  int level = 1;
  std::vector<LatticeIndex> cells;   ///< sorted
  std::vector<LatticeIndex> points;  ///< sorted
};

class Levels {
 public:
  /// Level 0 of na x nb points (na, nb >= 2) and the factor per level (>= 2).
  Levels(long long na, long long nb, int factor);

  int factor() const { return factor_; }
  /// Lattice levels with points so far (1: level 0 alone).
  int count() const { return static_cast<int>(marked_.size()); }
  /// The lattice's points along each axis at `level`: (n - 1) factor^level + 1.
  long long size_a(int level) const;
  long long size_b(int level) const;

  /// Batches after level 0's grid (batch 0).
  int batch_count() const { return static_cast<int>(batches_.size()); }
  /// Batch b >= 1.
  const Batch& batch(int b) const { return batches_.at(static_cast<std::size_t>(b - 1)); }
  /// The lattice level of batch b (0 for b = 0).
  int level_of(int b) const { return b == 0 ? 0 : batch(b).level; }
  /// How many problems (points) batch b computed: batch 0 level 0's whole grid.
  long long point_count(int b) const;
  /// Point k of batch b, on its level's lattice (batch 0: row-major, k = i nb + j).
  LatticeIndex point(int b, long long k) const;
  /// The point (i, j) of `level`'s lattice: the batch that computed it and its index there;
  /// nothing when no batch has.
  std::optional<PointAt> find(int level, LatticeIndex p) const;

  /// Whether c is a cell of `level` (every one of level 0; a later level's: those in the block
  /// of a marked cell of the level before).
  bool is_cell(int level, LatticeIndex c) const;
  /// The cells of `level`, sorted.
  std::vector<LatticeIndex> cells(int level) const;
  /// The cells of the next level in the blocks of these cells, sorted.
  std::vector<LatticeIndex> blocks(const std::vector<LatticeIndex>& cells) const;
  /// The cells of `level` marked so far, sorted (none for a level without cells).
  const std::vector<LatticeIndex>& marked(int level) const;

  /// The points a batch of `level` would compute for these cells of level `level` - 1, sorted.
  std::vector<LatticeIndex> new_points(int level, const std::vector<LatticeIndex>& cells) const;
  long long new_point_count(int level, const std::vector<LatticeIndex>& cells) const {
    return static_cast<long long>(new_points(level, cells).size());
  }
  /// Adds the batch of `level` (1 .. count()) for these unmarked cells of level `level` - 1 (any
  /// order, repeats allowed); returns its number.
  int add(int level, std::vector<LatticeIndex> cells);

 private:
  struct Entry {
    LatticeIndex p;
    PointAt at;
    bool operator<(const Entry& o) const { return p < o.p; }
  };
  long long na_, nb_;
  int factor_;
  std::vector<Batch> batches_;
  std::vector<std::vector<Entry>> points_;         ///< of levels 1, 2, ...: every batch's, sorted
  std::vector<std::vector<LatticeIndex>> marked_;  ///< of levels 0, 1, ...: sorted
};

/// How a field marks a cell from its points' values (a cell's corners; the points along an
/// edge): any difference (a categorical field: period, status, attractor count), or a spread
/// above an absolute threshold, or above a relative one (times the largest magnitude among the
/// values), or values on both sides of the threshold (`side`: the largest Lyapunov exponent's
/// sign, chaos against order, at threshold 0). NaN differs from every number and not from NaN.
struct MarkRule {
  enum class Kind { categorical, absolute, relative, side };
  Kind kind = Kind::categorical;
  double threshold = 0;
};

/// Whether the rule marks a cell whose points hold these n values.
bool marks(const MarkRule& rule, const double* values, std::size_t n);

}  // namespace odeatlas::refine
