// Which keys two effective jobs (canonical TOML) differ in: what a refusal to resume names.
#pragma once

#include <string>

namespace odeatlas {

/// "solver.rtol: atlas 1e-09, this job 1e-08; axes[0].linspace: ..." (the first few
/// differences; a key missing on one side reads "(none)"); "the job texts differ" when they
/// cannot be compared key by key.
std::string job_difference(const std::string& atlas_job, const std::string& this_job);

}  // namespace odeatlas
