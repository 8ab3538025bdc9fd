// Everything that steers one integration: tolerances, step control, event handling, budgets.
#pragma once

#include "kernels/step_control.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

/// How events are found and when their recurrence counts as chatter.
struct EventControl {
  /// Events are located to this width in time (relative to max(1, |t|)).
  double time_tolerance = 1e-12;
  /// |g| at or below this counts as "on the surface" (at the start, and after an affect).
  double surface_tolerance = 1e-12;
  /// The continuous extension is checked at this many interior points per step, besides the
  /// dip test's points (events.hpp), so that a surface crossed twice within one step (a
  /// grazing approach) is still seen; one guards events that are not affine in the state.
  int probes = 1;
  /// Occurrences of one event closer together than this (relative to max(1, |t|)) ...
  double chatter_interval = 1e-9;
  /// ... this many times in a row end the problem with status chatter.
  int chatter_count = 3;
  /// Bit e set: event e is looked for. An event not watched is never found, so never fires
  /// (resolved for a batch by watched_events, src/backends/batch_setup.hpp).
  unsigned watched = ~0u;
  ODEATLAS_HD bool watches(int e) const { return (watched >> e) & 1u; }
};

template <int N>
struct SolverSettings {
  Tolerances<N> tolerances;
  StepControl control;
  EventControl events;
  /// A positive value makes every method take fixed steps of this size (no error control);
  /// the classic RK4 always does (with control.initial_step when this is 0).
  double fixed_step = 0.0;
  /// Attempted steps (accepted + rejected + event landings) before status max_steps.
  long long max_steps = 100000000;
};

/// The opt-in early end of a section protocol's transient (kernels/early_stop.hpp): once the
/// last `window` transient section points repeat with a period p <= max_period to `tolerance`
/// (relative, as period detection measures it), the transient ends there and only
/// `recorded` periods (rounded up to the phase of the fixed protocol's end) are recorded.
struct EarlyStop {
  int window = 0;            ///< 0: off; else transient section points compared (>= 2 max_period)
  int max_period = 6;
  double tolerance = 1e-8;
  int recorded = 32;         ///< recorded periods after convergence, before rounding up
  double lyapunov_tolerance = 1e-3;  ///< variational runs: spread allowed of the per-period exponents
};

/// What to integrate over: the time span, the stroboscopic section, the stopping event.
struct Protocol {
  double t0 = 0.0;
  double t_end = 1.0;  ///< may be +infinity when a stopping event ends the problem
  double section_period = 0.0;  ///< > 0: a sample lands exactly at t0 + k * period
  int transient_periods = 0;    ///< the first samples are not recorded
  int recorded_periods = 0;     ///< samples recorded after the transient
  int stop_event = -1;          ///< >= 0: stop after the stop_count-th occurrence of this event
  long long stop_count = 0;
  EarlyStop early_stop;

  /// The time of the k-th section sample; t_end of a section protocol is section_time(N + M).
  ODEATLAS_HD double section_time(long long k) const { return t0 + double(k) * section_period; }
};

}  // namespace odeatlas
