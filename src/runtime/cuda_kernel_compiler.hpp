// A run-time model's CUDA kernels (the templates of src/backends/cuda_kernels.cuh for its type),
// compiled with NVRTC for one GPU architecture and cached beside its CPU object. Needs no GPU:
// `odeatlas models --cuda-arch` compiles them on a machine without one.
#pragma once

#include <string>
#include <vector>

#include "src/runtime/model_source.hpp"

namespace odeatlas {

struct CudaKernelObject {
  std::string cubin;
  std::vector<std::string> lowered;  ///< each name expression's kernel, in order
  std::string log;                   ///< NVRTC's messages: ptxas's report (registers, stack, spills)
  bool built = false;
  double seconds = 0;
};

/// The kernels of `expressions` (cuda_kernel_source.hpp) for the model whose CPU object has key
/// `model_key`, on sm_`arch`; InputError with NVRTC's messages (mapped to the model's file and
/// lines) when they do not compile.
CudaKernelObject cuda_kernels(const ModelSource& source, const std::string& model_key, int arch,
                              const std::vector<std::string>& expressions);

/// Every kernel a model has (each method, plain and variational where it has a variational
/// equation, both register budgets, both transients, and the traces).
std::vector<std::string> all_kernel_expressions(const std::string& type, bool variational);

/// Per kernel (in the order of `lowered`), ptxas's "N registers, S bytes stack, X/Y bytes spill
/// stores/loads" from the log.
std::vector<std::string> kernel_resources(const CudaKernelObject& k);

}  // namespace odeatlas
