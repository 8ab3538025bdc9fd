// The limits of one job, independent of the machine: what the parser and the atlas budget
// refuse beyond (docs/jobs.md, "Limits"). The machine's own limits (free space, memory) are the
// atlas budget's.
#pragma once

namespace odeatlas {

constexpr double max_problems = 1e11;     ///< problems of one job (the founding paper's campaign: 1.5e8)
constexpr double max_axis_values = 1e8;   ///< values of one axis (every rank keeps them: 0.8 GB)
constexpr double max_tiles = 1e8;         ///< tiles of one job (their tables are held by every rank)

}  // namespace odeatlas
