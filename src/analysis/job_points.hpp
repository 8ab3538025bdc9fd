// Re-integrating a job's problems at arbitrary points of its two axes (not on its grid): the
// samples that locate the grazing lines between a map's cells (src/analysis/edge_sampling.hpp).
#pragma once

#include <cstddef>

#include "src/analysis/edge_sampling.hpp"
#include "src/backends/backend.hpp"
#include "src/job/job.hpp"

namespace odeatlas {

/// A sampler of the job's problems (exactly two single axes and no ensemble: refinable(job)) at
/// points of axes x_axis, y_axis, returning component `component` of the state at the stop
/// event (event_state; NaN where the event did not come). InputError for other jobs.
PointSampler event_state_sampler(const Job& job, std::size_t x_axis, std::size_t y_axis, int component, Backend& backend);

}  // namespace odeatlas
