// One model as the backends see it: its metadata and, per backend, an entry point per key
// (method x plain/variational for batches, method for traces). A built-in model's entries are
// compiled in translation units of their own, generated per model by CMake
// (cmake/model_units.cmake from models/models.cmake); a model compiled at run time provides the
// same struct. Only what can run is instantiated: no variational entries for a model without a
// variational equation, no variational traces.
#pragma once

#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

#include "src/backends/backend.hpp"
#include "src/model_catalog.hpp"

namespace odeatlas {

struct CudaContext;  // the CUDA backend's state on one GPU (src/backends/cuda_context.hpp)

/// The methods a job or the command line can name, in the order of the entry tables.
constexpr int method_count = 3;
/// Index of the named method (kernels/methods/all_methods.hpp); -1 when there is none.
int method_index(const std::string& method);

struct ModelEntry {
  using CpuBatch = void (*)(const BatchRequest&, BatchResult&, int threads);
  using CpuTrace = void (*)(const TraceRequest&, TraceResult&);
  using CudaBatch = void (*)(const BatchRequest&, BatchResult&, CudaContext&);
  using CudaTrace = void (*)(const TraceRequest&, TraceResult&, CudaContext&);
  /// A stream of batches like `first` (taken from the stream, tag `first_tag`), many tiles in
  /// one kernel (src/backends/cuda_tile_stream.hpp).
  using CudaStream = void (*)(BatchRequest& first, long long first_tag, BatchStream&, CudaContext&);

  ModelInfo info;
  CpuBatch cpu_batch[method_count][2] = {};  ///< [method][variational]; null: not available
  CpuTrace cpu_trace[method_count] = {};
  CudaBatch cuda_batch[method_count][2] = {};  ///< null also in a build without CUDA
  CudaTrace cuda_trace[method_count] = {};
  CudaStream cuda_stream[method_count][2] = {};
};

/// Every built-in model (generated: build/generated/model_entries.cpp).
const std::vector<ModelEntry>& model_entries();
/// The models compiled at run time so far (src/runtime/runtime_models.hpp), in load order.
const std::deque<ModelEntry>& runtime_model_entries();
/// Keeps a run-time model's entry for the life of the process (its name must be new).
const ModelEntry& register_model_entry(ModelEntry entry);
/// The named model's entry, built-in or run-time; std::invalid_argument for an unknown name
/// (the CLI checked it).
const ModelEntry& model_entry(const std::string& name);

/// The entry point of a batch for the request's model, method and kind, from `table`
/// (cpu_batch or cuda_batch); std::invalid_argument naming what is not available.
template <class Fn>
Fn batch_entry(const ModelEntry& e, Fn const (&table)[method_count][2], const BatchRequest& rq) {
  const int m = method_index(rq.solver.method);
  if (m < 0) throw std::invalid_argument("unknown method '" + rq.solver.method + "'");
  const bool variational = rq.outputs.variational();
  if (Fn f = table[m][variational ? 1 : 0]) return f;
  if (variational && !e.info.variational)
    throw std::invalid_argument("Lyapunov exponents of " + e.info.name + " are not available (" + e.info.no_variational_reason + ")");
  throw std::invalid_argument("model " + e.info.name + " has no entry for method " + rq.solver.method + " on this backend");
}

/// The entry point of a trace, likewise.
template <class Fn>
Fn trace_entry(const ModelEntry& e, Fn const (&table)[method_count], const std::string& method) {
  const int m = method_index(method);
  if (m < 0) throw std::invalid_argument("unknown method '" + method + "'");
  if (Fn f = table[m]) return f;
  throw std::invalid_argument("model " + e.info.name + " has no trace entry for method " + method + " on this backend");
}

}  // namespace odeatlas
