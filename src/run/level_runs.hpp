// The refined levels of a run (docs/jobs.md, "Adaptive scans"): after level 0 is complete, each
// batch in turn is made from the batches before as the atlas holds them (the lowest level's
// marked cells: src/refine/refinement_marks.hpp), added to the atlas (or, already there,
// verified against the marks and resumed) and computed over all ranks, until no cell is marked.
#pragma once

#include <memory>
#include <vector>

#include "src/backends/backend.hpp"
#include "src/job/job.hpp"
#include "src/run/ranks.hpp"
#include "src/run/run_command.hpp"

namespace odeatlas {

/// Runs the batches of levels 1 .. job.refine.levels of the atlas a.out, whose level 0 is
/// complete (collective; rank 0 holds the atlas's lock). Returns like run_tiles; an InputError
/// (on every rank) where the atlas's batches disagree with the job's [refine] table.
int run_levels(const RunArguments& a, const Ranks& r, const Job& job, std::vector<std::unique_ptr<Backend>>& backends);

}  // namespace odeatlas
