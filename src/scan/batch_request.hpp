// The batch request for a job's problems: model, solver, protocol and what its fields need
// recorded (the same for every tile, and for re-integrations of a job's problems).
#pragma once

#include "src/backends/backend.hpp"
#include "src/job/job.hpp"

namespace odeatlas {

/// Without problems (count 0); ScanSpace::fill adds them.
BatchRequest batch_request(const Job& job);

}  // namespace odeatlas
