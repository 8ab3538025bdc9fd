// One judgement of an atlas's integrity, used by `odeatlas status` and by `odeatlas run` before
// it resumes: the file against the job it stores (shapes, tile tables), and each tile marked
// done against its status counts (and, with read_data, against its status values).
#pragma once

#include <string>
#include <vector>

#include "src/job/job.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas {

struct AtlasCheck {
  /// The first thing wrong that leaves the atlas unusable (a missing dataset, an attribute that
  /// disagrees with the stored job, ...); empty when there is none.
  std::string damage;
  /// Tiles marked done whose results are not all there: their status counts do not sum to the
  /// tile's problems (or, read_data, their status values hold -1 or disagree with the counts).
  /// `odeatlas run` recomputes them.
  std::vector<long long> unfinished_done;
  std::string first_unfinished;  ///< why the first of those is not finished
  long long tiles = 0, tiles_done = 0, problems = 0;  ///< tiles_done: marked done, unfinished ones included
  /// The progress tables as read: the done flags with the unfinished tiles cleared (1 = its
  /// results are all there), and the status counts, tiles x atlas_status_columns.
  std::vector<unsigned char> complete;
  std::vector<long long> counts;
  bool data_read = false;
  Job job;  ///< check_atlas: the atlas's own job (its job_text), when it could be read
};

/// Checks the atlas at `path` (an odeatlas atlas by its format attribute), read-only. With
/// `read_data` it also reads every done tile's status values (the cost of reading /status).
AtlasCheck check_atlas(const std::string& path, bool read_data);

/// Checks batch `space.plane()->batch` of the refined levels of the atlas at `path` (its group) likewise.
AtlasCheck check_level(const std::string& path, const Job& job, const ScanSpace& space, bool read_data);

}  // namespace odeatlas
