// The refined levels an atlas holds (docs/atlas.md, "Refined levels"): how many, each level's
// plane (its points' lattice indices, the cells that made it), the levels rebuilt from those
// cells, and the cells of a completed level that the job's [refine] rules mark, read from the
// atlas's own values (the same bytes whatever ranks or tiles wrote them).
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

#include "src/job/job.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas::refine {

/// The refined levels stored: /levels/1 .. /levels/N (0: none).
int stored_levels(hid_t file);

/// What the atlas says about its refinement: the refined axes' labels and the factor (empty and
/// 0 without levels).
struct StoredRefinement {
  std::vector<std::string> axes;
  int factor = 0;
  std::string rules;  ///< the [refine] table without levels and max_problems
};
StoredRefinement stored_refinement(hid_t file);

/// Level `level`'s plane as stored (its points' lattice indices), for the refined axes and the
/// factor stored.
LevelPlane stored_plane(hid_t file, const Job& job, int level);

/// The cells of level `level` - 1 that made level `level`, as stored.
std::vector<LatticeIndex> stored_refined_cells(hid_t file, int level);

/// The levels 0 .. `count` rebuilt from the stored cells of levels 1 .. `count`.
Levels stored_levels(hid_t file, const Job& job, int count);

/// Level `level`'s plane over the job's refined axes, with these points.
LevelPlane job_plane(const Job& job, int level, std::vector<LatticeIndex> points);

/// The plane of the level `levels` would build next from these marks (levels.count()).
LevelPlane next_plane(const Job& job, const Levels& levels, const std::vector<LatticeIndex>& marked);

/// The cells of the last level of `levels` (complete in the atlas at `file`) that the job's
/// driving fields mark.
std::vector<LatticeIndex> marked_cells_of(hid_t file, const Job& job, const Levels& levels);

}  // namespace odeatlas::refine
