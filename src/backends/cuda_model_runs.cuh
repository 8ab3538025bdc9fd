// The CUDA backend's entry points for one built-in model: its batch kernels (each method, plain
// and variational, fixed or early-stop transient, two register budgets, and the tile-ring form) and trace kernels
// (cuda_kernels.cuh), launched by cuda_launch.hpp. Included by the model's generated CUDA unit
// only, so each model's kernels are compiled in a unit of their own.
#pragma once

#include "src/backends/cuda_kernels.cuh"
#include "src/backends/cuda_entries.hpp"

namespace odeatlas {

/// The kernels nvcc compiled for a built-in model.
template <class Method, class Model>
struct CompiledKernels {
  static constexpr int occupancy = occupancy_blocks(is_tangent<Model>::value);
  BatchKernels batch(Transient t, int) const {
    if (t == Transient::early_stop)
      return {reinterpret_cast<const void*>(&batch_kernel<Method, Model, 1, Transient::early_stop>),
              reinterpret_cast<const void*>(&batch_kernel<Method, Model, occupancy, Transient::early_stop>)};
    return {reinterpret_cast<const void*>(&batch_kernel<Method, Model, 1, Transient::fixed>),
            reinterpret_cast<const void*>(&batch_kernel<Method, Model, occupancy, Transient::fixed>)};
  }
  const void* ring(Transient t, int) const {
    if (t == Transient::early_stop) return reinterpret_cast<const void*>(&ring_kernel<Method, Model, occupancy, Transient::early_stop>);
    return reinterpret_cast<const void*>(&ring_kernel<Method, Model, occupancy, Transient::fixed>);
  }
  const void* trace(int) const { return reinterpret_cast<const void*>(&trace_kernel<Method, Model>); }
};

/// The model's CUDA entries (entry_tables.hpp).
template <class Model>
void add_cuda_entries(ModelEntry& e) {
  fill_cuda_entries<CompiledKernels, Model>(e);
}

}  // namespace odeatlas
