// The CUDA backend's entry points for one built-in model: its batch kernels (each method, plain
// and variational, fixed or early-stop transient, two register budgets) and trace kernels
// (cuda_kernels.cuh), launched by cuda_launch.hpp. Included by the model's generated CUDA unit
// only, so each model's kernels are compiled in a unit of their own.
#pragma once

#include "src/backends/cuda_kernels.cuh"
#include "src/backends/cuda_launch.hpp"
#include "src/backends/entry_tables.hpp"

namespace odeatlas {

/// The kernels nvcc compiled for a built-in model.
template <class Method, class Model>
struct CompiledKernels {
  BatchKernels batch(Transient t, int) const {
    if (t == Transient::early_stop)
      return {reinterpret_cast<const void*>(&batch_kernel<Method, Model, 1, Transient::early_stop>),
              reinterpret_cast<const void*>(&batch_kernel<Method, Model, occupancy_min_blocks, Transient::early_stop>)};
    return {reinterpret_cast<const void*>(&batch_kernel<Method, Model, 1, Transient::fixed>),
            reinterpret_cast<const void*>(&batch_kernel<Method, Model, occupancy_min_blocks, Transient::fixed>)};
  }
  const void* trace(int) const { return reinterpret_cast<const void*>(&trace_kernel<Method, Model>); }
};

template <class Method, class Model>
void cuda_batch(const BatchRequest& rq, BatchResult& r, CudaContext& ctx) {
  cuda_batch_with<Method, Model>(CompiledKernels<Method, Model>{}, rq, r, ctx);
}

template <class Method, class Model>
void cuda_trace(const TraceRequest& rq, TraceResult& out, CudaContext& ctx) {
  cuda_trace_with<Method, Model>(CompiledKernels<Method, Model>{}, rq, out, ctx);
}

/// The model's CUDA entries (entry_tables.hpp).
template <class Model>
void add_cuda_entries(ModelEntry& e) {
  fill_entries<Model>(
      e.cuda_batch, e.cuda_trace,
      [](auto method, auto model) { return &cuda_batch<typename decltype(method)::type, typename decltype(model)::type>; },
      [](auto method, auto model) { return &cuda_trace<typename decltype(method)::type, typename decltype(model)::type>; });
}

}  // namespace odeatlas
