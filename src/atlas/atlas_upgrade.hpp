// Converting an atlas of the first layout (odeatlas-atlas-1: coordinates in /coords, values of
// problems not computed yet unspecified, provenance as fixed-length strings, none of which the
// netCDF library reads) into the current one, its results and its identity kept.
#pragma once

#include <atomic>
#include <string>

namespace odeatlas {

struct UpgradeReport {
  bool already_current = false;  ///< nothing was done: `source` is in the current layout
  long long tiles = 0, tiles_kept = 0;  ///< tiles, and the done ones whose results were copied
  std::string job_source;               ///< the job file that began it (for the hint to resume)
};

/// Converts the atlas at `source` into the current layout at `target` (the same path: in
/// place). The new atlas is made as a new scan of its job would be, with the identity of the run
/// that began the old one (job, build, resolved settings and problem, creation time; `history`
/// says what happened), its progress tables and every done tile's fields; the tiles not done
/// hold the fill values. It is written beside `target` and renamed into place when complete,
/// so a failed or stopped conversion leaves both paths as they were (CreationStopped when
/// `cancel` was set). InputError for a file that is not an atlas of the first layout, or is
/// damaged. The caller holds the atlases' locks.
UpgradeReport upgrade_atlas(const std::string& source, const std::string& target, const std::atomic<bool>* cancel);

}  // namespace odeatlas
