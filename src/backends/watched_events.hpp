// Which of a model's events a batch looks for (EventControl::watched) and at how many probes
// a step, from its event table: host code, shared by the backends (make_settings) and the
// atlas's resolved settings.
#pragma once

#include <string>

#include "kernels/methods/all_methods.hpp"
#include "kernels/model_traits.hpp"
#include "kernels/outputs.hpp"
#include "kernels/settings.hpp"
#include "src/backends/backend.hpp"

namespace odeatlas {

/// Every event that changes the state (an affect), the stopping event, and all of them when the
/// batch records an output of every event (event_counts; event_time and event_state without a
/// stopping event) or the solver says so (watch_all_events). A pure detection that nothing
/// reads would cost its evaluations and dip test on every step, and its landings, for nothing
/// (the valve's "turn" on the grazing benchmark); leaving it out changes the steps only where
/// its landings split them.
inline unsigned watched_events(const EventSpec* events, int count, const SolverOptions& o, const OutputSet& outputs,
                               const Protocol& p) {
  const bool any_event_recorded =
      p.stop_event < 0 && (outputs.has(Output::event_time) || outputs.has(Output::event_state));
  if (o.watch_all_events || outputs.has(Output::event_counts) || any_event_recorded) return ~0u;
  unsigned mask = 0;
  for (int e = 0; e < count; ++e)
    if (events[e].changes_state || e == p.stop_event) mask |= 1u << e;
  return mask;
}

/// Whether the method's continuous extension is the cubic Hermite interpolant (every method
/// without one of its own).
inline bool hermite_extension(const std::string& method) {
  bool hermite = true;
  AllMethods::visit(method.c_str(), [&](auto m) { hermite = !decltype(m)::type::native_dense_output; });
  return hermite;
}

/// event_probes as set, or by default (negative): none where the dip test alone sees every
/// double crossing of the step's interpolant (every watched event affine in (t, y), the
/// method's extension the cubic Hermite one: docs/solver.md, "Events"), else one (and one for
/// a model without events, where it changes nothing). On the
/// valve's grazing benchmark no probe gave the same impact states and steps as 63 probes in
/// every problem, and an H100 kernel 0.88x the time of one probe's.
inline int resolved_event_probes(const SolverOptions& o, const EventSpec* events, int count, unsigned watched) {
  if (o.events.probes >= 0) return o.events.probes;
  if (count == 0 || !hermite_extension(o.method)) return 1;  // no events: the words of atlases before the choice
  for (int e = 0; e < count; ++e)
    if (((watched >> e) & 1u) && !events[e].affine) return 1;
  return 0;
}

}  // namespace odeatlas
