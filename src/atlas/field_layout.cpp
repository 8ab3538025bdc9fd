// How each field is laid out in the atlas (see field_layout.hpp).
#include "src/atlas/field_layout.hpp"

#include <algorithm>

namespace odeatlas {

int kept_section_points(const Job& job) { return std::min(job.section_points, job.protocol.recorded_periods); }

std::vector<FieldLayout> field_layouts(const Job& job, const ModelInfo& model) {
  const hsize_t nc = job.components.size();
  const hsize_t ns = static_cast<hsize_t>(kept_section_points(job));
  const hsize_t ne = model.events.size();
  std::vector<FieldLayout> out;
  for (Field f : job.fields) {
    switch (f) {
      case Field::status: out.push_back({f, H5T_STD_I8LE, H5T_NATIVE_SCHAR, {}, {}, "how each problem ended (docs/solver.md); -1: not computed"}); break;
      case Field::t_end: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, {}, "time at which the problem ended"}); break;
      case Field::y_end: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nc}, {"component"}, "final state"}); break;
      case Field::y0: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nc}, {"component"}, "initial state"}); break;
      case Field::max: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nc}, {"component"}, "maximum over the recorded part (accepted steps)"}); break;
      case Field::min: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nc}, {"component"}, "minimum over the recorded part (accepted steps)"}); break;
      case Field::sections: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {ns, nc}, {"section_time", "component"}, "the last recorded section points (NaN where a problem recorded fewer)"}); break;
      case Field::period: out.push_back({f, H5T_STD_I32LE, H5T_NATIVE_INT, {}, {}, "period of the attractor on the section (1..max_period; 0: none found)"}); break;
      case Field::attractor: out.push_back({f, H5T_STD_I32LE, H5T_NATIVE_INT, {}, {}, "index of the member's attractor at its grid point (-1: not periodic)"}); break;
      case Field::attractor_count: out.push_back({f, H5T_STD_I32LE, H5T_NATIVE_INT, {}, {}, "distinct periodic attractors among the grid point's members", true}); break;
      case Field::basin_share: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(job.ensemble.count)}, {"attractor_index"}, "share of the members on each attractor (a crude basin size; NaN past the count)", true}); break;
      case Field::lyapunov: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, {}, "largest Lyapunov exponent over the recorded part, per unit of model time"}); break;
      case Field::collapse: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {2}, {"collapse_value"}, "max of y1 over the recorded part, then the min of y1 after it"}); break;
      case Field::event_counts: out.push_back({f, H5T_STD_I64LE, H5T_NATIVE_LLONG, {ne}, {"event"}, "occurrences of each event"}); break;
      case Field::event_time: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, {}, "time of the last occurrence of the stopping event (of any event without one); NaN: none"}); break;
      case Field::event_state: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {nc}, {"component"}, "state just before the affect at that occurrence (y2E of the grazing protocol)"}); break;
      case Field::min_speed: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, {}, "least phase-space speed |f(t, y)| over the recorded steps (0 in the limit: the trajectory runs into an equilibrium)"}); break;
      case Field::winding: out.push_back({f, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, {}, "winding number: maxima of y1 per section period over the recorded part"}); break;
      case Field::transient_length: out.push_back({f, H5T_STD_I32LE, H5T_NATIVE_INT, {}, {}, "section periods of transient run (protocol.early_stop may end it before transient_periods)"}); break;
      case Field::accepted_steps: out.push_back({f, H5T_STD_I64LE, H5T_NATIVE_LLONG, {}, {}, "accepted steps"}); break;
      case Field::rejected_steps: out.push_back({f, H5T_STD_I64LE, H5T_NATIVE_LLONG, {}, {}, "rejected steps"}); break;
      case Field::rhs_evaluations: out.push_back({f, H5T_STD_I64LE, H5T_NATIVE_LLONG, {}, {}, "right-hand-side evaluations"}); break;
    }
  }
  return out;
}

double field_entry_bytes(const FieldLayout& f) {
  double n = static_cast<double>(H5Tget_size(f.file_type));
  for (hsize_t t : f.trailing) n *= static_cast<double>(t);
  return n;
}

}  // namespace odeatlas
