// One problem of a batch: load it from structure-of-arrays storage, integrate, store results.
// The CPU backend calls this from a loop over problems, the CUDA kernel from one thread each.
#pragma once

#include <math.h>

#include <type_traits>

#include "kernels/early_stop.hpp"
#include "kernels/integrator.hpp"

#include "kernels/observers.hpp"
#include "kernels/periodicity.hpp"
#include "kernels/slowest_passage.hpp"
#include "kernels/tangent.hpp"

namespace odeatlas {

/// Device- or host-resident structure-of-arrays storage of a batch: element (row, problem)
/// of an array lives at [row * count + problem]. Output pointers may be null (not recorded).
struct BatchView {
  long long count = 0;
  const double* y0 = nullptr;      ///< [component][problem]
  const double* params = nullptr;  ///< [coefficient][problem]: the model's constructor values (host_coefficients)
  const double* section_periods = nullptr;  ///< per problem; null: the protocol's
  double* t = nullptr;             ///< final time
  double* y = nullptr;             ///< [component][problem] final state
  int* status = nullptr;
  long long* accepted = nullptr;
  long long* rejected = nullptr;
  long long* rhs_evaluations = nullptr;
  long long* event_counts = nullptr;  ///< [event][problem]
  double* samples = nullptr;          ///< [slot][component][problem]: the last recorded sections
  int sample_capacity = 0;            ///< slots of the ring (recorded sample j is in slot j % capacity)
  int* sample_counts = nullptr;       ///< recorded samples per problem
  int* periods = nullptr;             ///< period of the attractor from the kept samples (0: none)
  int max_period = 6;
  double period_tolerance = 1e-6;
  double* collapse = nullptr;         ///< [2][problem]: max of y1 over the recorded part, the min after it
  double* lyapunov = nullptr;         ///< largest Lyapunov exponent (models run as Tangent<Model>)
  double* maxima = nullptr;           ///< [component][problem] over the recorded part
  double* minima = nullptr;
  double* event_t = nullptr;          ///< time of the last (stopping) event occurrence
  double* event_y = nullptr;          ///< [component][problem] state just before its affect
  double* min_speed = nullptr;        ///< least |f(t, y)| over the recorded steps (SlowestPassage)
  double* winding = nullptr;          ///< maxima of y1 per section period over the recorded part (TurnCounter)
  double winding_hysteresis = 1e-6;
  double* convergence = nullptr;      ///< [slot][component][problem]: transient section points (early stop)
  int* transient_length = nullptr;    ///< section periods of transient run (early stop may end it sooner)
};

/// How a batch's section transient ends: after the protocol's periods, or as soon as it has
/// converged (early_stop.hpp; BatchView::convergence is laid out). A compile-time choice, so
/// the kernel of a fixed protocol carries none of the early-stop code: on the GPU that code's
/// live state and its own inlined time loops cost the fixed kernels registers and spills
/// (docs/performance.md).
enum class Transient { fixed, early_stop };

/// The batch's Transient, as the type std::integral_constant<Transient, T> for f.
template <class F>
void with_transient(const BatchView& v, F&& f) {
  if (v.convergence)
    f(std::integral_constant<Transient, Transient::early_stop>{});
  else
    f(std::integral_constant<Transient, Transient::fixed>{});
}

/// Everything a batch problem's integration records along the way.
template <class Model>
using BatchObservers = Observers<SectionWriter<Model::dimension>, RunningExtrema<Model::dimension>,
                                 LastEvent<Model::dimension>, MaximumThenMinimum<Model::dimension>,
                                 LyapunovObserver<Model>, SlowestPassage<Model>, TurnCounter<Model::dimension>>;

/// Problem i of the batch, whose transient ends as T says (with_transient); `obs` is fresh
/// (value-initialised) storage for its observers, which the caller places: on the GPU in shared
/// memory, where the state of observers a job does not use costs no registers (the time loop's
/// registers are the kernel's scarcest resource).
template <class Method, class Model, Transient T>
ODEATLAS_HD void solve_problem(long long i, const BatchView& v, const Protocol& p,
                               const SolverSettings<Model::dimension>& cfg, BatchObservers<Model>& obs) {
  constexpr int N = Model::dimension;
  constexpr int NP = coefficient_count_v<Model>;
  constexpr int NE = event_count_v<Model>;
  const long long n = v.count;
  double param_values[NP];
  ODEATLAS_UNROLL
  for (int k = 0; k < NP; ++k) param_values[k] = v.params[k * n + i];
  const Model model(param_values);
  Vec<N> y0;
  ODEATLAS_UNROLL
  for (int c = 0; c < N; ++c) y0[c] = v.y0[c * n + i];

  obs.head.samples = v.samples;
  obs.head.stride = n;
  obs.head.problem = i;
  obs.head.capacity = v.sample_capacity;
  obs.tail.tail.head.event = p.stop_event;

  Protocol protocol = p;
  if (v.section_periods) {
    protocol.section_period = v.section_periods[i];
    protocol.t_end = protocol.section_time(protocol.transient_periods + protocol.recorded_periods);
  }
  LyapunovObserver<Model>& lyapunov = obs.tail.tail.tail.tail.head;
  SlowestPassage<Model>& slowest = obs.tail.tail.tail.tail.tail.head;
  slowest.enabled = v.min_speed != nullptr;
  TurnCounter<N>& turns = obs.tail.tail.tail.tail.tail.tail.head;
  turns.hysteresis = v.winding_hysteresis;
  lyapunov.t_start = protocol.t0;  // without sections, from the start (w is a unit vector, L = 0)
  lyapunov.started = !(protocol.section_period > 0);
  ProblemState<Model> s;
  start_problem<Method>(model, s, protocol, cfg, y0);
  if (s.status == Status::running) {
    if constexpr (T == Transient::early_stop) {
      const ConvergenceRing<Model> ring{v.convergence, n, i, protocol.early_stop.window};
      const EarlyStopRun run = integrate_with_early_stop<Method>(model, s, protocol, cfg, obs, ring, v.sample_capacity, v.periods != nullptr);
      protocol = run.protocol;
      if (is_finite(run.exponent) && s.status == Status::completed) lyapunov.exponent = run.exponent;
    } else {
      integrate<Method>(model, s, protocol, cfg, obs);
    }
  }
  if (v.transient_length) v.transient_length[i] = protocol.transient_periods;
  if (v.lyapunov) v.lyapunov[i] = lyapunov.exponent;
  if (v.min_speed) v.min_speed[i] = slowest.speed < INFINITY ? slowest.speed : NAN;
  if (v.winding) {
    const int recorded = s.samples - protocol.transient_periods;  // whole periods recorded
    v.winding[i] = recorded > 0 ? static_cast<double>(turns.turns) / recorded : NAN;
  }

  if (v.t) v.t[i] = s.t;
  if (v.y) {
    ODEATLAS_UNROLL
    for (int c = 0; c < N; ++c) v.y[c * n + i] = s.y[c];
  }
  if (v.status) v.status[i] = static_cast<int>(s.status);
  if (v.accepted) v.accepted[i] = s.accepted;
  if (v.rejected) v.rejected[i] = s.rejected;
  if (v.rhs_evaluations) v.rhs_evaluations[i] = s.rhs_evaluations;
  if constexpr (NE > 0) {
    if (v.event_counts) {
      ODEATLAS_UNROLL
      for (int e = 0; e < NE; ++e) v.event_counts[e * n + i] = s.event_count[e];
    }
  }
  const RunningExtrema<N>& ext = obs.tail.head;
  const LastEvent<N>& last = obs.tail.tail.head;
  const MaximumThenMinimum<N>& collapse = obs.tail.tail.tail.head;
  const SectionWriter<N>& sections = obs.head;
  if (v.sample_counts) v.sample_counts[i] = sections.count;
  if (v.periods)  // reads back this thread's own section stores, after the time loop
    v.periods[i] = detect_period<system_dimension<Model>()>(sections.ring(), sections.count, v.max_period, v.period_tolerance);
  if (v.collapse) {
    v.collapse[i] = collapse.seen ? collapse.max : NAN;
    v.collapse[n + i] = collapse.seen ? collapse.min_after : NAN;
  }
  const double nan = NAN;
  ODEATLAS_UNROLL
  for (int c = 0; c < N; ++c) {
    if (v.maxima) v.maxima[c * n + i] = ext.seen ? ext.max[c] : nan;
    if (v.minima) v.minima[c * n + i] = ext.seen ? ext.min[c] : nan;
    if (v.event_y) v.event_y[c * n + i] = last.seen ? last.y[c] : nan;
  }
  if (v.event_t) v.event_t[i] = last.seen ? last.t : nan;
}

/// Problem i of the batch with its observers on the stack (the CPU backend).
template <class Method, class Model, Transient T>
ODEATLAS_HD void solve_problem(long long i, const BatchView& v, const Protocol& p,
                               const SolverSettings<Model::dimension>& cfg) {
  BatchObservers<Model> obs{};
  solve_problem<Method, Model, T>(i, v, p, cfg, obs);
}

/// One trajectory recorded row by row (odeatlas trace), on any backend; `param_values` are the
/// model constructor's values (host_coefficients).
template <class Method, class Model>
ODEATLAS_HD Status trace_problem(const double* param_values, const double* y0_values, const Protocol& p,
                                 const SolverSettings<Model::dimension>& cfg, TraceRecorder<Model::dimension>& rec,
                                 long long* counters) {
  constexpr int N = Model::dimension;
  const Model model(param_values);
  Vec<N> y0;
  ODEATLAS_UNROLL
  for (int c = 0; c < N; ++c) y0[c] = y0_values[c];
  ProblemState<Model> s;
  start_problem<Method>(model, s, p, cfg, y0);
  if (s.status == Status::running) integrate<Method>(model, s, p, cfg, rec);
  else rec.on_end(s.status, s.t, s.y);
  counters[0] = s.accepted;
  counters[1] = s.rejected;
  counters[2] = s.rhs_evaluations;
  return s.status;
}

}  // namespace odeatlas
