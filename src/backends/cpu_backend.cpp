// The CPU backend: the same per-problem kernel code, spread over all cores with OpenMP.
#include <omp.h>

#include <chrono>
#include <stdexcept>

#include "src/backends/backend.hpp"
#include "src/backends/dispatch.hpp"
#include "src/util/clock.hpp"

namespace odeatlas {
namespace {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(int threads) : threads_(threads > 0 ? threads : omp_get_max_threads()) {}
  std::string name() const override { return "cpu"; }

  void run(const BatchRequest& rq, BatchResult& r) override {
    dispatch(rq.model, rq.solver.method, rq.outputs.variational(), [&](auto method_tag, auto model_tag) {
      using Method = typename decltype(method_tag)::type;
      using Model = typename decltype(model_tag)::type;
      const auto settings = make_settings<Model>(rq.solver);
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
#pragma omp parallel for schedule(dynamic, 8) num_threads(threads_)
        for (long long i = 0; i < v.count; ++i)
          if (!cancel || !cancel->load(std::memory_order_relaxed)) solve_problem<Method, Model, T>(i, v, protocol, settings);
      });
      r.kernel_seconds = seconds_since(start);
    });
  }

  TraceResult trace(const TraceRequest& rq) override {
    TraceResult out;
    dispatch(rq.model, rq.solver.method, [&](auto method_tag, auto model_tag) {
      using Method = typename decltype(method_tag)::type;
      using Model = typename decltype(model_tag)::type;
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
      const Status s = trace_problem<Method, Model>(coefficients.data(), rq.y0.data(), rq.protocol,
                                                    make_settings<Model>(rq.solver), rec, counters);
      finish_trace(out, rec.count, N, s, counters);
    });
    return out;
  }

 private:
  int threads_;  ///< fixed at construction: a worker thread does not inherit omp_set_num_threads
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend(int threads) { return std::make_unique<CpuBackend>(threads); }

}  // namespace odeatlas
