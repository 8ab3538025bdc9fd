// One problem of a batch: load it from structure-of-arrays storage, integrate, store results.
// The CPU backend calls this from a loop over problems, the CUDA kernel from one thread each.
#pragma once

#include <math.h>

#include <type_traits>

#include "kernels/batch_view.hpp"
#include "kernels/early_stop.hpp"
#include "kernels/integrator.hpp"

#include "kernels/observers.hpp"
#include "kernels/periodicity.hpp"
#include "kernels/slowest_passage.hpp"
#include "kernels/tangent.hpp"

namespace odeatlas {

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
using BatchObservers = Observers<SectionWriter<Model::dimension>, RunningExtrema<Model::dimension, system_dimension<Model>()>,
                                 LastEvent<Model::dimension>, MaximumThenMinimum<Model::dimension>,
                                 LyapunovObserver<Model>, SlowestPassage<Model>, TurnCounter<Model::dimension>>;

/// What a thread keeps of its problem beside the time loop's own variables: its observers and
/// the loop's scratch (integrator.hpp). The caller places it: on the GPU in shared memory,
/// where the state of observers a job does not use, and the loop's state for the few turns
/// that pass a tangent vector again, cost no registers (the time loop's registers are the
/// kernel's scarcest resource).
template <class Model>
struct ProblemWorkspace {
  BatchObservers<Model> observers;
  LoopScratch<Model> loop;
};

/// Problem i of the batch, whose transient ends as T says (with_transient), in the workspace
/// `w`, whose observers are fresh (value-initialised).
template <class Method, class Model, Transient T>
ODEATLAS_HD void solve_problem(long long i, const BatchView& v, const Protocol& p,
                               const SolverSettings<Model::dimension>& cfg, ProblemWorkspace<Model>& w) {
  BatchObservers<Model>& obs = w.observers;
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

  Protocol protocol = p;
  if (v.section_periods) {
    protocol.section_period = v.section_periods[i];
    protocol.t_end = protocol.section_time(protocol.transient_periods + protocol.recorded_periods);
  }
  obs.start(v, i, protocol);
  ProblemState<Model> s;
  start_problem<Method>(model, s, protocol, cfg, y0);
  if (s.status == Status::running) {
    if constexpr (T == Transient::early_stop) {
      const ConvergenceRing<Model> ring{v.convergence, n, i, protocol.early_stop.window};
      const EarlyStopRun run = integrate_with_early_stop<Method>(model, s, protocol, cfg, obs, ring, v.sample_capacity,
                                                                 v.get<Output::period>() != nullptr, w.loop);
      protocol = run.protocol;
      if (is_finite(run.exponent) && s.status == Status::completed) observer<LyapunovObserver<Model>>(obs).exponent = run.exponent;
    } else {
      integrate<Method>(model, s, protocol, cfg, obs, w.loop);
    }
  }
  obs.store(v, i, s, protocol);
  if (int* transient = v.get<Output::transient_length>()) transient[i] = protocol.transient_periods;
  if (double* t = v.get<Output::final_time>()) t[i] = s.t;
  if (double* y = v.get<Output::final_state>()) {
    ODEATLAS_UNROLL
    for (int c = 0; c < N; ++c) y[c * n + i] = s.y[c];
  }
  if (int* status = v.get<Output::status>()) status[i] = static_cast<int>(s.status);
  if (long long* accepted = v.get<Output::accepted>()) accepted[i] = s.accepted;
  if (long long* rejected = v.get<Output::rejected>()) rejected[i] = s.rejected;
  if (long long* evaluations = v.get<Output::rhs_evaluations>()) evaluations[i] = s.rhs_evaluations;
  if constexpr (NE > 0) {
    if (long long* counts = v.get<Output::event_counts>()) {
      ODEATLAS_UNROLL
      for (int e = 0; e < NE; ++e) counts[e * n + i] = s.event_count[e];
    }
  }
}

/// Problem i of the batch with its workspace on the stack (the CPU backend).
template <class Method, class Model, Transient T>
ODEATLAS_HD void solve_problem(long long i, const BatchView& v, const Protocol& p,
                               const SolverSettings<Model::dimension>& cfg) {
  ProblemWorkspace<Model> w{};
  solve_problem<Method, Model, T>(i, v, p, cfg, w);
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
