// The problem index space of a job: the grid of axes (outermost first) times the ensemble
// members, its tiles (boxes of whole atlas chunks), and each problem's parameters and state.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "src/backends/backend.hpp"
#include "src/job/job.hpp"
#include "src/refine/refinement_levels.hpp"

namespace odeatlas {

/// The plane of a batch of a refined level (src/refine/refinement_levels.hpp): its new points of the two
/// refined axes, which take those axes' place as one dimension, `point`.
struct LevelPlane {
  int level = 1;               ///< the lattice level of the points
  int batch = 1;               ///< which batch of the atlas's refinement they are (its group /levels/BATCH)
  int axis_a = 0, axis_b = 1;  ///< Job::axes indices, axis_a < axis_b
  long long scale = 1;         ///< factor^level: lattice index i lies at i / scale of the axis's values
  std::vector<refine::LatticeIndex> points;
};

/// The value of target `target` of `axis` at lattice index `index` of a level of `scale`:
/// the axis's own value where the index falls on it; else, on a linspace axis, the value a
/// linspace over the level's whole lattice has there (bit for bit: a refined point is the same
/// problem as in a uniform scan of that lattice), and between its neighbours in the axis's
/// spacing otherwise (logarithmic for a logspace axis, linear for a list of values).
double lattice_value(const Axis& axis, std::size_t target, long long index, long long scale);

/// A box of the problem grid: start and count per dimension.
struct Box {
  std::vector<long long> start, count;
  long long size() const;
};

class ScanSpace {
 public:
  /// Level 0 (the job's own grid), or the refined level `plane`: the axes other than the
  /// refined ones, then `point`, then the member.
  explicit ScanSpace(const Job& job, std::optional<LevelPlane> plane = std::nullopt);
  /// The refined level's plane; nullptr for level 0.
  const LevelPlane* plane() const { return plane_ ? &*plane_ : nullptr; }

  /// Dimensions of the problem grid: one per axis, then the ensemble member when there is an
  /// ensemble; a single dimension of size 1 for a job with neither.
  const std::vector<long long>& dims() const { return dims_; }
  const std::vector<std::string>& dim_names() const { return dim_names_; }
  long long problem_count() const { return problems_; }

  /// Tiles are the chunks of the atlas: a box of at most tile_size problems, filled from the
  /// innermost dimension outwards, so a tile is written by one rank into whole chunks.
  const std::vector<long long>& tile_shape() const { return tile_shape_; }
  long long tile_count() const { return tiles_; }
  Box tile_box(long long tile) const;
  /// Flat (row-major) problem indices of a tile's box, in the box's own row-major order.
  std::vector<long long> tile_problems(long long tile) const;

  /// The sum over every problem of its section period in units of the first forcing period (its
  /// global period on a global section, else 1): (transient + recorded periods) times this is
  /// the forcing periods the whole job integrates.
  double section_period_sum() const;

  /// Fills a batch with the given problems' parameters and initial states (structure of arrays).
  void fill(const std::vector<long long>& problems, BatchRequest& batch) const;

 private:
  const Job& job_;
  std::optional<LevelPlane> plane_;
  std::vector<long long> dims_, tile_shape_, tiles_per_dim_;
  std::vector<std::string> dim_names_;
  long long problems_ = 1, tiles_ = 1;
};

}  // namespace odeatlas
