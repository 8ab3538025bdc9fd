// The batch request for a job (see batch_request.hpp).
#include "src/scan/batch_request.hpp"

#include "src/job/resolved_settings.hpp"

namespace odeatlas {

BatchRequest batch_request(const Job& job) {
  BatchRequest rq;
  rq.model = job.model;
  rq.solver = resolved_solver(job);
  rq.protocol = job.protocol;
  rq.outputs = field_outputs(job.fields);
  rq.section_points = job.section_points;
  rq.max_period = job.max_period;
  rq.period_tolerance = job.period_tolerance;
  rq.winding_hysteresis = job.winding_hysteresis;
  return rq;
}

}  // namespace odeatlas
