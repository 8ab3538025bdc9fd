// Where a model compiled at run time gets its CUDA kernels: odeatlas compiles the templates of
// src/backends/cuda_kernels.cuh for the model with NVRTC, for the GPU's architecture, on first
// use (cached like the model's object), and hands them out as the runtime API launches them.
// The model's shared object (src/runtime/cuda_runtime_entries.hpp) asks by name expression.
#pragma once

#include <string>
#include <vector>

namespace odeatlas {

class CudaKernelSource {
 public:
  virtual ~CudaKernelSource() = default;
  /// The kernels of these name expressions ("&odeatlas::batch_kernel<...>") on the device, in
  /// their order, as cudaKernel_t cast to const void*; std::runtime_error when they cannot be
  /// compiled or loaded.
  virtual std::vector<const void*> kernels(int device, const std::vector<std::string>& expressions) = 0;
};

/// The name expressions of a model's kernels (cuda_kernels.cuh): a batch kernel (or its tile-ring
/// form) of a method, model type (the model's, or odeatlas::Tangent<...> of it), register budget
/// and transient ("fixed", "early_stop"), and a trace kernel.
inline std::string batch_kernel_expression(const std::string& method, const std::string& model, int min_blocks,
                                           const std::string& transient) {
  return "&odeatlas::batch_kernel<" + method + ", " + model + ", " + std::to_string(min_blocks) + ", odeatlas::Transient::" +
         transient + ">";
}
inline std::string ring_kernel_expression(const std::string& method, const std::string& model, int min_blocks,
                                          const std::string& transient) {
  return "&odeatlas::ring_kernel<" + method + ", " + model + ", " + std::to_string(min_blocks) + ", odeatlas::Transient::" +
         transient + ">";
}
inline std::string trace_kernel_expression(const std::string& method, const std::string& model) {
  return "&odeatlas::trace_kernel<" + method + ", " + model + ">";
}

}  // namespace odeatlas
