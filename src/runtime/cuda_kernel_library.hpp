// The CudaKernelSource of a run-time model (cuda_kernel_source.hpp) in a build with CUDA: its
// kernels compiled for each GPU's architecture on first use (cuda_kernel_compiler.hpp, cached)
// and loaded with the runtime API's libraries (cudaLibraryLoadData).
#pragma once

#include <string>

#include "src/runtime/cuda_kernel_source.hpp"
#include "src/runtime/model_source.hpp"

namespace odeatlas {

/// The kernel source of the model whose CPU object has key `model_key`, kept for the life of the
/// process.
CudaKernelSource* cuda_kernel_source(const ModelSource& source, const std::string& model_key);

}  // namespace odeatlas
