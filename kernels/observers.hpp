// Observers: what the integration loop reports to (steps, events, section samples, the end).
#pragma once

#include <math.h>

#include <type_traits>

#include "kernels/batch_view.hpp"
#include "kernels/hd.hpp"
#include "kernels/periodicity.hpp"
#include "kernels/problem_state.hpp"
#include "kernels/sample_ring.hpp"
#include "kernels/settings.hpp"
#include "kernels/status.hpp"
#include "kernels/tangent.hpp"
#include "kernels/vec.hpp"

namespace odeatlas {

// An observer is any type with these four members (all optional through ObserverBase):
//   on_step(t, y, f, recording) after every accepted step, with f = f(t, y) (recording: past
//                               the transient; at an event, the state before its affect)
//   on_event(e, t, y)           at an event occurrence, with the state just before its affect
//   on_sample(index, t, y)      at a recorded section sample (index 0 .. recorded_periods-1)
//   on_end(status, t, y)        once, when the problem ends
// An observer of a batch (BatchObservers) also has
//   start(view, i, protocol)     before problem i starts: what it reads from the batch
//   store(view, i, state, protocol) after it has ended: its outputs into the batch (those
//                               not recorded are null pointers in the view)
// A model-specific accumulator is just another observer type.
struct ObserverBase {
  ODEATLAS_HD void start(const BatchView&, long long, const Protocol&) {}
  template <class Model>
  ODEATLAS_HD void store(const BatchView&, long long, const ProblemState<Model>&, const Protocol&) const {}
  template <int N>
  ODEATLAS_HD void on_step(double, const Vec<N>&, const Vec<N>&, bool) {}
  template <int N>
  ODEATLAS_HD void on_event(int, double, const Vec<N>&) {}
  template <int N>
  ODEATLAS_HD void on_sample(int, double, const Vec<N>&) {}
  template <int N>
  ODEATLAS_HD void on_end(Status, double, const Vec<N>&) {}
};

/// Several observers called in order.
template <class... O>
struct Observers : ObserverBase {};

template <class Head, class... Tail>
struct Observers<Head, Tail...> {
  Head head;
  Observers<Tail...> tail;
  template <int N>
  ODEATLAS_HD void on_step(double t, const Vec<N>& y, const Vec<N>& f, bool rec) {
    head.on_step(t, y, f, rec);
    tail.on_step(t, y, f, rec);
  }
  template <int N>
  ODEATLAS_HD void on_event(int e, double t, const Vec<N>& y) {
    head.on_event(e, t, y);
    tail.on_event(e, t, y);
  }
  template <int N>
  ODEATLAS_HD void on_sample(int i, double t, const Vec<N>& y) {
    head.on_sample(i, t, y);
    tail.on_sample(i, t, y);
  }
  template <int N>
  ODEATLAS_HD void on_end(Status s, double t, const Vec<N>& y) {
    head.on_end(s, t, y);
    tail.on_end(s, t, y);
  }
  ODEATLAS_HD void start(const BatchView& v, long long i, const Protocol& p) {
    head.start(v, i, p);
    tail.start(v, i, p);
  }
  template <class Model>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<Model>& s, const Protocol& p) const {
    head.store(v, i, s, p);
    tail.store(v, i, s, p);
  }
};

/// The observer of type T among `obs` (by type: each appears once).
template <class T, class Head, class... Tail>
ODEATLAS_HD T& observer(Observers<Head, Tail...>& obs) {
  if constexpr (std::is_same<T, Head>::value) return obs.head;
  else return observer<T>(obs.tail);
}

// The observers that work on every step (below, and SlowestPassage) have `enabled`: true when
// used alone, and in a batch whether the job records their output (start). A job's other
// observers then cost their steps nothing but one uniform branch.

/// Running maximum and minimum of the first M components (the system's own: a variational
/// run's tangent vector has no extrema worth keeping) over the recorded part of the run (every
/// accepted step and section sample after the transient), and when each maximum was first
/// reached.
template <int N, int M = N>
struct RunningExtrema : ObserverBase {
  static_assert(M <= N, "extrema of the first M of N components");
  Vec<M> max;
  Vec<M> min;
  Vec<M> time_of_max;
  bool seen = false;
  bool enabled = true;
  ODEATLAS_HD void on_step(double t, const Vec<N>& y, const Vec<N>&, bool recording) {
    if (!enabled || !recording) return;
    ODEATLAS_UNROLL
    for (int i = 0; i < M; ++i) {
      const bool higher = !seen || y[i] > max[i];
      max[i] = higher ? y[i] : max[i];
      time_of_max[i] = higher ? t : time_of_max[i];
      min[i] = (!seen || y[i] < min[i]) ? y[i] : min[i];
    }
    seen = true;
  }
  ODEATLAS_HD void start(const BatchView& v, long long, const Protocol&) {
    enabled = v.get<Output::maxima>() || v.get<Output::minima>() || v.get<Output::time_of_max>();
  }
  template <class Model>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<Model>&, const Protocol&) const {
    const long long n = v.count;
    double* maxima = v.get<Output::maxima>();
    double* minima = v.get<Output::minima>();
    double* times = v.get<Output::time_of_max>();
    ODEATLAS_UNROLL
    for (int c = 0; c < M; ++c) {
      if (maxima) maxima[c * n + i] = seen ? max[c] : NAN;
      if (minima) minima[c * n + i] = seen ? min[c] : NAN;
      if (times) times[c * n + i] = seen ? time_of_max[c] : NAN;
    }
  }
};

/// The time and state (just before its affect) of the latest occurrence of one event (or of
/// any event when `event` < 0): with a stop-after-N protocol, the N-th occurrence (the
/// grazing protocol's y2E).
template <int N>
struct LastEvent : ObserverBase {
  int event = -1;
  bool seen = false;
  double t = 0;
  Vec<N> y;
  ODEATLAS_HD void on_event(int e, double te, const Vec<N>& ye) {
    if (event >= 0 && e != event) return;
    seen = true;
    t = te;
    y = ye;
  }
  ODEATLAS_HD void start(const BatchView&, long long, const Protocol& p) { event = p.stop_event; }
  template <class Model>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<Model>&, const Protocol&) const {
    if (double* time = v.get<Output::event_time>()) time[i] = seen ? t : NAN;
    if (double* state = v.get<Output::event_state>()) {
      ODEATLAS_UNROLL
      for (int c = 0; c < N; ++c) state[c * v.count + i] = seen ? y[c] : NAN;
    }
  }
};

/// Keeps the last `capacity` recorded section samples in a SampleRing of the N components;
/// stores only, no loads; `count` says how many samples were recorded. (The ring's fields are
/// members themselves, not a SampleRing: observers live in shared memory, and the nested
/// struct's padding would cost 8 bytes a thread.)
template <int N>
struct SectionWriter : ObserverBase {
  double* samples = nullptr;
  long long stride = 0;
  long long problem = 0;
  int capacity = 0;
  int count = 0;
  ODEATLAS_HD SampleRing<N> ring() const { return {samples, stride, problem, capacity}; }
  ODEATLAS_HD void on_sample(int index, double, const Vec<N>& y) {
    count = index + 1;
    if (samples == nullptr || capacity <= 0) return;
    const SampleRing<N> r = ring();
    ODEATLAS_UNROLL
    for (int i = 0; i < N; ++i) r.at(index, i) = y[i];
  }
  ODEATLAS_HD void start(const BatchView& v, long long i, const Protocol&) {
    samples = v.get<Output::sections>();
    stride = v.count;
    problem = i;
    capacity = v.sample_capacity;
  }
  /// The period reads back this thread's own section stores, after the time loop.
  template <class Model>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<Model>&, const Protocol&) const {
    if (int* counts = v.get<Output::section_counts>()) counts[i] = count;
    if (int* periods = v.get<Output::period>())
      periods[i] = detect_period<system_dimension<Model>()>(ring(), count, v.max_period, v.period_tolerance);
  }
};

/// The maximum of y1 over the recorded part and the minimum that follows it (the collapse
/// strength of a bubble: the largest expansion, then how far it collapses after it).
template <int N>
struct MaximumThenMinimum : ObserverBase {
  double max = 0, min_after = 0;
  bool seen = false;
  bool enabled = true;
  ODEATLAS_HD void on_step(double, const Vec<N>& y, const Vec<N>&, bool recording) {
    if (!enabled || !recording) return;
    if (!seen || y[0] > max) {
      max = y[0];
      min_after = y[0];
      seen = true;
    } else if (y[0] < min_after) {
      min_after = y[0];
    }
  }
  ODEATLAS_HD void start(const BatchView& v, long long, const Protocol&) { enabled = v.get<Output::collapse>() != nullptr; }
  template <class Model>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<Model>&, const Protocol&) const {
    if (double* out = v.get<Output::collapse>()) {
      out[i] = seen ? max : NAN;
      out[v.count + i] = seen ? min_after : NAN;
    }
  }
};

/// The turns of an oscillation: maxima of y1 over the recorded part, with hysteresis -- a
/// maximum counts once y1 has risen to it and then fallen `hysteresis` below it, and the next
/// one only after y1 has risen that much above the minimum in between, so rounding noise on a
/// flat trajectory counts nothing and the start of the recording is no maximum. Over accepted steps (an oscillation spans several steps at any
/// sensible tolerance). The winding number is turns per section period (see docs/jobs.md).
template <int N>
struct TurnCounter : ObserverBase {
  double hysteresis = 1e-6;
  long long turns = 0;
  double extreme = 0;
  int direction = 0;  ///< +1 rising, -1 falling, 0 not known yet (a maximum needs a rise first)
  bool seen = false;
  bool enabled = true;
  ODEATLAS_HD void on_step(double, const Vec<N>& y, const Vec<N>&, bool recording) {
    if (!enabled || !recording) return;
    const double v = y[0];
    if (!seen) {
      extreme = v;
      seen = true;
    } else if (direction > 0 ? v > extreme : direction < 0 ? v < extreme : false) {
      extreme = v;
    } else if (direction >= 0 && v < extreme - hysteresis) {
      if (direction > 0) ++turns;
      direction = -1;
      extreme = v;
    } else if (direction <= 0 && v > extreme + hysteresis) {
      direction = 1;
      extreme = v;
    }
  }
  ODEATLAS_HD void start(const BatchView& v, long long, const Protocol&) {
    hysteresis = v.winding_hysteresis;
    enabled = v.get<Output::winding>() != nullptr;
  }
  /// Turns per whole section period recorded (NaN: none recorded).
  template <class Model>
  ODEATLAS_HD void store(const BatchView& v, long long i, const ProblemState<Model>& s, const Protocol& p) const {
    if (double* out = v.get<Output::winding>()) {
      const long long recorded = s.samples - p.transient_periods;
      out[i] = recorded > 0 ? static_cast<double>(turns) / static_cast<double>(recorded) : NAN;
    }
  }
};

/// Row kinds of a trace (events use their index, >= 0).
enum TraceKind : int { trace_step = -1, trace_section = -2, trace_end = -3 };

/// Records every reported point into a row buffer (kinds[r], rows[r * (N + 1) + {t, y...}]),
/// for `odeatlas trace` on any backend; counts rows past the capacity so overflow is visible.
template <int N>
struct TraceRecorder : ObserverBase {
  int* kinds = nullptr;
  double* rows = nullptr;
  long long capacity = 0;
  long long count = 0;
  bool steps = false;
  ODEATLAS_HD void put(int kind, double t, const Vec<N>& y) {
    if (count < capacity) {
      kinds[count] = kind;
      double* r = rows + count * (N + 1);
      r[0] = t;
      ODEATLAS_UNROLL
      for (int i = 0; i < N; ++i) r[1 + i] = y[i];
    }
    ++count;
  }
  ODEATLAS_HD void on_step(double t, const Vec<N>& y, const Vec<N>&, bool) {
    if (steps) put(trace_step, t, y);
  }
  ODEATLAS_HD void on_event(int e, double t, const Vec<N>& y) { put(e, t, y); }
  ODEATLAS_HD void on_sample(int, double t, const Vec<N>& y) { put(trace_section, t, y); }
  ODEATLAS_HD void on_end(Status, double t, const Vec<N>& y) { put(trace_end, t, y); }
};

}  // namespace odeatlas
