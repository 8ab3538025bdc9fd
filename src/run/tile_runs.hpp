// One part of a run (level 0, or a refined level): the tiles of its scan space not done yet,
// handed out over the ranks, computed by each rank's workers and written into its group of the
// atlas, with the summary of what was done.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "src/backends/backend.hpp"
#include "src/job/job.hpp"
#include "src/run/ranks.hpp"
#include "src/run/run_command.hpp"
#include "src/scan/scan_space.hpp"

namespace odeatlas {

/// Where a part of the run goes: the atlas's group ("" for level 0), where its tiles are
/// numbered in the run log, and its name in messages ("" or "level 2").
struct ScanPart {
  std::string group;
  long long log_offset = 0;
  std::string name;
  bool resumed = false;  ///< it was begun by an earlier run (says so, with the tiles done)
};

/// Computes the tiles of `space` whose `done` entry is 0 (the same on every rank; collective).
/// Returns 0 when the part is complete, exit_interrupted when a stop cut it short, 1 on failure.
int run_tiles(const RunArguments& a, const Ranks& r, const Job& job, const ScanSpace& space, const std::vector<unsigned char>& done,
              std::vector<std::unique_ptr<Backend>>& backends, const ScanPart& part);

}  // namespace odeatlas
