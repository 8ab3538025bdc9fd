// The refined levels an atlas holds (docs/atlas.md, "Refined levels"), in batches: how many,
// each batch's level and plane (its points' lattice indices, the cells that made it), the
// levels rebuilt from those cells, and the batch the job's [refine] rules make next, read from
// the atlas's own values (the same bytes whatever ranks or tiles wrote them).
#pragma once

#include <hdf5.h>

#include <optional>
#include <string>
#include <vector>

#include "src/job/job.hpp"
#include "src/refine/refinement_marks.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas::refine {

/// The batches stored: /levels/1 .. /levels/N (0: none).
int stored_batches(hid_t file);

/// What the atlas says about its refinement: the refined axes' labels and the factor (empty and
/// 0 without levels).
struct StoredRefinement {
  std::vector<std::string> axes;
  int factor = 0;
  std::string rules;  ///< the [refine] table without levels and max_problems
};
StoredRefinement stored_refinement(hid_t file);

/// The lattice level of stored batch `batch`.
int stored_level(hid_t file, int batch);

/// Batch `batch`'s plane as stored (its points' lattice indices), for the refined axes and the
/// factor stored.
LevelPlane stored_plane(hid_t file, const Job& job, int batch);

/// The cells (of the level before the batch's) that made batch `batch`, as stored.
std::vector<LatticeIndex> stored_refined_cells(hid_t file, int batch);

/// The levels of batches 1 .. `batches` as stored, over a level 0 of na x nb points; only the
/// batches before the first one finer than `finest_level` (the atlas as a run of that many
/// levels made it).
Levels stored_levels(hid_t file, long long na, long long nb, int factor, int batches, int finest_level);
/// The same for the job's level 0 and factor, all `batches`.
Levels stored_levels(hid_t file, const Job& job, int batches);

/// The plane of batch `batch` of level `level` over the job's refined axes, with these points.
LevelPlane job_plane(const Job& job, int level, int batch, std::vector<LatticeIndex> points);

/// The plane of the batch `levels` would add next for `next`.
LevelPlane next_plane(const Job& job, const Levels& levels, const NextBatch& next);

/// The batch the job's driving fields make next from `levels` (every batch complete in the atlas
/// at `file`), or nothing.
std::optional<NextBatch> next_batch_of(hid_t file, const Job& job, const Levels& levels);

}  // namespace odeatlas::refine
