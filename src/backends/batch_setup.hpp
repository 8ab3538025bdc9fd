// What a model's batch entry points share on every backend (cpu_model_runs.hpp,
// cuda_model_runs.cuh): initial states and coefficients in the layout the model runs, the
// compile-time settings, and the batch storage layout.
#pragma once

#include <algorithm>
#include <cmath>

#include "kernels/batch.hpp"
#include "kernels/tangent.hpp"
#include "src/backends/backend.hpp"
#include "src/backends/watched_events.hpp"
#include "src/util/huge_pages.hpp"

namespace odeatlas {

/// The initial states in the layout of the model actually run: for Tangent<Model>, each
/// problem's y, then w = (1, ..., 1)/sqrt(n), then L = 0 (built in `storage`); otherwise the
/// request's own rows, not copied (a million-problem tile's copy costs more than its kernel).
template <class Model>
const std::vector<double>& initial_states(const BatchRequest& rq, std::vector<double>& storage) {
  if constexpr (!is_tangent<Model>::value) {
    return rq.y0;
  } else {
    constexpr int N = Model::inner_dimension;
    const std::size_t n = static_cast<std::size_t>(rq.count);
    static_assert(Model::dimension == 2 * N + 1, "y, w, L");
    clear_with_room_in_huge_pages(storage, static_cast<std::size_t>(Model::dimension) * n);
    storage.insert(storage.end(), rq.y0.begin(), rq.y0.begin() + static_cast<std::ptrdiff_t>(N * n));
    storage.insert(storage.end(), N * n, 1.0 / std::sqrt(double(N)));
    storage.insert(storage.end(), n, 0.0);
    return storage;
  }
}

/// The model constructor's values of every problem, [coefficient][problem], from the request's
/// physical parameters [parameter][problem]: host_coefficients once per problem, on the host,
/// into `storage`; a model whose constructor takes its parameters as they are gets `params`
/// itself, not copied.
template <class Model>
const std::vector<double>& coefficient_rows(const std::vector<double>& params, long long count, std::vector<double>& storage) {
  constexpr int NP = parameter_count_v<Model>, NC = coefficient_count_v<Model>;
  if constexpr (!has_host_coefficients_v<Model>) {
    return params;
  } else {
    const std::size_t n = static_cast<std::size_t>(count);
    assign_in_huge_pages(storage, static_cast<std::size_t>(NC) * n);
    double p[NP], c[NC];
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < NP; ++k) p[k] = params[static_cast<std::size_t>(k) * n + i];
      host_coefficients<Model>(p, c);
      for (int k = 0; k < NC; ++k) storage[static_cast<std::size_t>(k) * n + i] = c[k];
    }
    return storage;
  }
}

/// The compile-time settings of a model from the run-time options, looking for the events in
/// `watched` at the probes resolved_event_probes gives. A variational run's w and L get the
/// tangent tolerance (they take no part in the step-size control: kernels/tangent_substeps.hpp).
template <class Model>
SolverSettings<Model::dimension> make_settings(const SolverOptions& o, unsigned watched = ~0u) {
  constexpr int N = Model::dimension, own = system_dimension<Model>();
  SolverSettings<N> s;
  const double tangent = own < N ? resolved_tangent_tolerance(o, own) : 0.0;
  for (int i = 0; i < N; ++i) {
    s.tolerances.rtol[i] = i < own ? o.rtol[static_cast<std::size_t>(i) % o.rtol.size()] : tangent;
    s.tolerances.atol[i] = i < own ? o.atol[static_cast<std::size_t>(i) % o.atol.size()] : tangent;
  }
  s.control = o.control;
  s.events = o.events;
  s.events.watched = watched;
  if constexpr (event_count_v<Model> > 0)
    s.events.probes = resolved_event_probes(o, Model::events, event_count_v<Model>, watched);
  else
    s.events.probes = std::max(0, o.events.probes);
  s.fixed_step = o.fixed_step;
  s.max_steps = o.max_steps;
  return s;
}

/// A batch's settings: make_settings's, with the events it watches (watched_events.hpp).
template <class Model>
SolverSettings<Model::dimension> batch_settings(const BatchRequest& rq) {
  if constexpr (event_count_v<Model> > 0)
    return make_settings<Model>(rq.solver, watched_events(Model::events, event_count_v<Model>, rq.solver, rq.outputs, rq.protocol));
  else
    return make_settings<Model>(rq.solver);
}

/// Rows of an output per problem, for a dimension-N model of M own components (N > M: a
/// variational run) with NE events and a section ring of `slots`; 0: the output does not exist
/// for this batch (output_table's `exists`).
inline long long output_rows(const OutputSpec& o, int N, int M, int NE, int slots) {
  if (o.exists == Exists::with_events && NE == 0) return 0;
  if (o.exists == Exists::with_sections && slots == 0) return 0;
  switch (o.rows) {
    case Rows::one: return 1;
    case Rows::state: return N;
    case Rows::system: return M;
    case Rows::events: return NE;
    case Rows::pair: return 2;
    case Rows::section_ring: return static_cast<long long>(N) * slots;
  }
  return 0;
}

/// Sizes every output of a batch for a model and points a BatchView at storage allocated by
/// `alloc(vector&, size)` (host vectors directly, or device mirrors of them), and its work space
/// (early stop's ring: not a result) at `scratch(size)`.
template <class Model, class Alloc, class Scratch>
BatchView layout_batch(const BatchRequest& rq, BatchResult& r, Alloc&& alloc, Scratch&& scratch) {
  constexpr int N = Model::dimension;
  constexpr int NE = event_count_v<Model>;
  const long long n = rq.count;
  BatchView v;
  v.count = n;
  r.dimension = N;
  const Protocol& p = rq.protocol;
  if (p.section_period > 0 && p.recorded_periods > 0)
    v.sample_capacity = rq.section_points > 0 ? std::min(rq.section_points, p.recorded_periods) : p.recorded_periods;
  v.max_period = rq.max_period;
  v.period_tolerance = rq.period_tolerance;
  v.winding_hysteresis = rq.winding_hysteresis;
  const OutputSet outputs = OutputSet(rq.outputs).add(always_recorded);
  for (const OutputSpec& o : output_table) {
    const long long rows = output_rows(o, N, system_dimension<Model>(), NE, v.sample_capacity);
    if (!outputs.has(o.output) || rows == 0) continue;
    void*& target = v.out.pointers[static_cast<int>(o.output)];
    switch (o.element) {
      case Element::i8: break;  // no batch output
      case Element::i32: target = alloc(r.buffer<int>(o.output), n * rows); break;
      case Element::i64: target = alloc(r.buffer<long long>(o.output), n * rows); break;
      case Element::f64: target = alloc(r.buffer<double>(o.output), n * rows); break;
    }
  }
  const EarlyStop& early = p.early_stop;
  if (early.window > 0 && p.section_period > 0 && p.transient_periods > 0)
    v.convergence = scratch(n * ring_slots<Model>() * early.window);
  return v;
}

}  // namespace odeatlas
