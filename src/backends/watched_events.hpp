// Which of a model's events a batch looks for (EventControl::watched), from its event table:
// host code, shared by the backends (batch_settings) and the atlas's resolved settings.
#pragma once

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

}  // namespace odeatlas
