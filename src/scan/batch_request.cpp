// The batch request for a job (see batch_request.hpp).
#include "src/scan/batch_request.hpp"

namespace odeatlas {

BatchRequest batch_request(const Job& job) {
  BatchRequest rq;
  rq.model = job.model;
  rq.solver = job.solver;
  rq.protocol = job.protocol;
  rq.record_final_state = rq.record_rejected = rq.record_event_counts = false;
  for (Field f : job.fields) {
    if (f == Field::t_end || f == Field::y_end) rq.record_final_state = true;
    if (f == Field::rejected_steps) rq.record_rejected = true;
    if (f == Field::event_counts) rq.record_event_counts = true;
    if (f == Field::sections) rq.record_samples = true;
    if (f == Field::period || f == Field::attractor || f == Field::attractor_count || f == Field::basin_share)
      rq.record_period = true;
    if (f == Field::collapse) rq.record_collapse = true;
    if (f == Field::lyapunov) rq.record_lyapunov = true;
    if (f == Field::max || f == Field::min) rq.record_extrema = true;
    if (f == Field::event_time || f == Field::event_state) rq.record_last_event = true;
    if (f == Field::min_speed) rq.record_min_speed = true;
    if (f == Field::winding) rq.record_winding = true;
    if (f == Field::transient_length) rq.record_transient_length = true;
  }
  rq.section_points = job.section_points;
  rq.max_period = job.max_period;
  rq.period_tolerance = job.period_tolerance;
  rq.winding_hysteresis = job.winding_hysteresis;
  return rq;
}

}  // namespace odeatlas
