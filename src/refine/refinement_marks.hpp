// Which cells an adaptive scan refines next (issue 31), from the values its batches computed:
// - a cell of any level below the finest is marked when one of the driving fields' rules
//   (refinement_levels.hpp, MarkRule) marks its four corners;
// - following the front (`follow`): across an edge between a marked cell and an unmarked
//   neighbour, the finer points the marked cell's block put on that edge show what the
//   neighbour's corners cannot (a boundary that leaves the cells first marked). When the rule
//   marks them, the neighbour is marked; where the neighbour is not yet a cell (its region is
//   refined less), the cell of the finest level that holds it is, and the front goes on from
//   there as the batches refine it.
// Either marks a cell if any slice of the axes and ensemble members that are not refined does.
// The next batch is the lowest level's marks, so that the cells a coarse batch makes are read
// before the finer levels go on. Read from the values alone, in the cells' order: the same values
// give the same batches, and the batches end when nothing more is marked (the least set of marks
// the rules hold for, whatever the order of the batches).
#pragma once

#include <functional>
#include <optional>
#include <set>
#include <vector>

#include "src/refine/refinement_levels.hpp"

namespace odeatlas::refine {

/// A driving field's value at a point's problem (found with Levels::find) in one slice of the
/// other axes and members (0 .. slices - 1), for rule `rule`.
using FieldValue = std::function<double(std::size_t rule, const PointAt& at, long long slice)>;

/// The batch to compute next: cells of level `level` - 1 and the level of the points they add.
struct NextBatch {
  int level = 1;
  std::vector<LatticeIndex> cells;
};

/// How the rules read the values.
struct MarkRules {
  std::vector<MarkRule> rules;
  long long slices = 1;
  int finest_level = 1;  ///< no batch beyond this level
  bool follow = true;    ///< follow the front past the cells marked by their corners
};

/// The marks so far, kept up to date batch by batch: each cell's corners and each marked cell's
/// edges are read once, when the batch that made them is taken in (a value never changes).
class Marker {
 public:
  explicit Marker(MarkRules rules) : rules_(std::move(rules)) {}

  /// Takes in batch `batch` of `levels` (0: level 0's grid; every batch in turn), whose values
  /// `value` now holds.
  void take(const Levels& levels, int batch, const FieldValue& value);
  /// The next batch of `levels` (every batch taken in), or nothing when no cell is marked.
  std::optional<NextBatch> next(const Levels& levels) const;

 private:
  void take_cell(const Levels& levels, int level, LatticeIndex c, const FieldValue& value);

  MarkRules rules_;
  /// Per level: its unmarked cells whose corners the rules mark; the unmarked neighbours across
  /// an edge of a marked cell whose points the rules mark (not necessarily cells yet).
  std::vector<std::set<LatticeIndex>> by_corners_, by_edges_;
};

/// The next batch of `levels` from scratch: a Marker that takes in every batch.
std::optional<NextBatch> next_batch(const Levels& levels, const MarkRules& rules, const FieldValue& value);

}  // namespace odeatlas::refine
