// The CPU backend's entry points for one model: its batches (each method, plain and variational)
// and traces, spread over all cores with OpenMP. Included by the model's generated CPU unit only.
#pragma once

#include <omp.h>

#include <atomic>
#include <chrono>

#include "src/backends/batch_setup.hpp"
#include "src/backends/entry_tables.hpp"
#include "src/backends/model_entry.hpp"
#include "src/model_description.hpp"
#include "src/util/clock.hpp"

namespace odeatlas {

template <class Method, class Model>
void cpu_batch(const BatchRequest& rq, BatchResult& r, int threads) {
  const auto settings = batch_settings<Model>(rq);
  std::vector<double> y0_storage, coefficient_storage;
  const std::vector<double>& y0 = initial_states<Model>(rq, y0_storage);
  std::vector<double> work;
  BatchView v = layout_batch<Model>(
      rq, r,
      [](auto& vec, long long size) {
        assign_in_huge_pages(vec, static_cast<std::size_t>(size));
        return vec.data();
      },
      [&](long long size) {
        assign_in_huge_pages(work, static_cast<std::size_t>(size));
        return work.data();
      });
  const std::vector<double>& coefficients = coefficient_rows<Model>(rq.params, rq.count, coefficient_storage);
  v.y0 = y0.data();
  v.params = coefficients.data();
  v.section_periods = rq.section_periods.empty() ? nullptr : rq.section_periods.data();
  const Protocol protocol = rq.protocol;
  const std::atomic<bool>* cancel = rq.cancel;
  // Dynamic scheduling: chaotic problems cost many times more than periodic ones.
  const auto start = std::chrono::steady_clock::now();
  with_transient(v, [&](auto transient) {
    constexpr Transient T = decltype(transient)::value;
#pragma omp parallel for schedule(dynamic, 8) num_threads(threads)
    for (long long i = 0; i < v.count; ++i)
      if (!cancel || !cancel->load(std::memory_order_relaxed)) solve_problem<Method, Model, T>(i, v, protocol, settings);
  });
  r.kernel_seconds = seconds_since(start);
}

template <class Method, class Model>
void cpu_trace(const TraceRequest& rq, TraceResult& out) {
  constexpr int N = Model::dimension;
  out.kinds.assign(static_cast<std::size_t>(rq.max_rows), 0);
  out.rows.assign(static_cast<std::size_t>(rq.max_rows * (N + 1)), 0.0);
  TraceRecorder<N> rec;
  rec.kinds = out.kinds.data();
  rec.rows = out.rows.data();
  rec.capacity = rq.max_rows;
  rec.steps = rq.steps;
  long long counters[3];
  std::vector<double> coefficient_storage;
  const std::vector<double>& coefficients = coefficient_rows<Model>(rq.params, 1, coefficient_storage);
  const Status s = trace_problem<Method, Model>(coefficients.data(), rq.y0.data(), rq.protocol, make_settings<Model>(rq.solver),
                                                rec, counters);
  finish_trace(out, rec.count, N, s, counters);
}

/// The model's metadata and CPU entries (entry_tables.hpp).
template <class Model>
void add_cpu_entries(ModelEntry& e) {
  e.info = describe<Model>();
  fill_entries<Model>(
      e.cpu_batch, e.cpu_trace,
      [](auto method, auto model) { return &cpu_batch<typename decltype(method)::type, typename decltype(model)::type>; },
      [](auto method, auto model) { return &cpu_trace<typename decltype(method)::type, typename decltype(model)::type>; });
}

}  // namespace odeatlas
