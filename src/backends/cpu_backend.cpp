// The CPU backend: each model's entry points (src/backends/cpu_model_runs.hpp, compiled in the
// model's own unit) run the per-problem kernel code over all cores with OpenMP.
#include <omp.h>

#include "src/backends/backend.hpp"
#include "src/backends/model_entry.hpp"

namespace odeatlas {
namespace {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(int threads) : threads_(threads > 0 ? threads : omp_get_max_threads()) {}
  std::string name() const override { return "cpu"; }

  void run(const BatchRequest& rq, BatchResult& r) override {
    const ModelEntry& e = model_entry(rq.model);
    batch_entry(e, e.cpu_batch, rq)(rq, r, threads_);
  }

  TraceResult trace(const TraceRequest& rq) override {
    const ModelEntry& e = model_entry(rq.model);
    TraceResult out;
    trace_entry(e, e.cpu_trace, rq.solver.method)(rq, out);
    return out;
  }

 private:
  int threads_;  ///< fixed at construction: a worker thread does not inherit omp_set_num_threads
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend(int threads) { return std::make_unique<CpuBackend>(threads); }

}  // namespace odeatlas
