// The settings a job resolves to once the build's defaults are filled in, as "key=value" words.
// The job hash covers only what the job file says; an atlas also stores these, so that a resume
// by a build whose defaults differ (say event_probes 3 -> 1) is refused instead of mixing tiles
// computed two ways in one atlas.
#pragma once

#include <string>

#include "src/job/job.hpp"

namespace odeatlas {

/// The solver settings (method, tolerances, step control, events, budgets), for the atlas's
/// human-readable `solver` attribute.
/// The tolerances are exact; `six_decimals` writes them as atlases before 2026-12-20 did
/// (rtol=0.000000), to compare such an atlas's `solver` attribute.
std::string solver_description(const SolverOptions& o, bool six_decimals = false);

/// The job's solver options with what the build chooses filled in (event_probes' default,
/// src/backends/watched_events.hpp): what its batches run and its atlas says.
SolverOptions resolved_solver(const Job& job);

/// Every resolved setting that changes what a problem's results are: the solver's (at full
/// precision), the protocol's (early stop included) and the analysis settings (sections,
/// periods, winding). Deterministic, one "key=value" word per setting.
std::string resolved_settings(const Job& job);

/// The fully resolved problem beyond the settings, as "key=value" words: the model and the hash
/// of its source, the numerical core's hash, the compiler and flags, every parameter value and
/// initial state (defaults filled in), a hash of every axis's values and of the ensemble's
/// generated states. An atlas resumes only where this agrees.
std::string resolved_problem(const Job& job);

/// The settings that differ between two descriptions of the kind above, "key: atlas A, this
/// build B" joined by "; " (a key missing on one side reads "(none)"); empty when they agree.
std::string settings_difference(const std::string& atlas, const std::string& current);

}  // namespace odeatlas
