// Compiling a model header and its CPU entry points (every method, plain and variational, as
// for a built-in model: src/backends/cpu_model_runs.hpp) into a shared object.
#pragma once

#include <string>

#include "src/runtime/model_source.hpp"
#include "src/runtime/toolchain.hpp"

namespace odeatlas {

/// The C function a compiled model exports: fills a ModelEntry (src/backends/model_entry.hpp).
constexpr const char* runtime_model_symbol = "odeatlas_runtime_model_v1";
/// And, in a build with CUDA, its CUDA entries: fills them, the kernels from a CudaKernelSource.
constexpr const char* runtime_cuda_symbol = "odeatlas_runtime_cuda_v1";

/// Compiles the model of type `type` into the shared object `out`; InputError with the
/// compiler's messages (which name the model's origin and its lines) when it does not compile.
void compile_model(const ModelSource& source, const std::string& type, const Toolchain& toolchain, const std::string& out);

}  // namespace odeatlas
