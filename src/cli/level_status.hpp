// The refined levels in `odeatlas status`: per level, the cells of the level before that made
// it, its problems and its tiles done.
#pragma once

#include <string>

#include "src/job/job.hpp"

namespace odeatlas {

struct LevelStatus {
  std::string lines;    ///< one per level ("" without levels)
  bool complete = true;  ///< every level's tiles done
};

/// The levels of the atlas at `path` (its job `job`); `verify` reads each done tile's status
/// values too. An InputError names a damaged level.
LevelStatus level_status(const std::string& path, const Job& job, bool verify);

}  // namespace odeatlas
