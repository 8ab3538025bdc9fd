// The CUDA entries of a model compiled at run time, compiled into its shared object (by the C++
// compiler, with the CPU entries; src/runtime/model_compiler.cpp): the same host code as a
// built-in model's (src/backends/cuda_launch.hpp), its kernels compiled by NVRTC and handed over
// by odeatlas (cuda_kernel_source.hpp).
#pragma once

#include <string>

#include "kernels/tangent.hpp"
#include "src/backends/cuda_entries.hpp"
#include "src/runtime/cuda_kernel_source.hpp"

namespace odeatlas {

/// The one model of this shared object: its C++ type's name, and where its kernels come from.
/// Each model's object has its own (src/runtime/toolchain.cpp.in: g++ would otherwise make these
/// one per process, and every run-time model would launch the last loaded one's kernels).
struct RuntimeCudaModel {
  static inline std::string type;
  static inline CudaKernelSource* source = nullptr;
};

template <class Model>
struct KernelTypeName {
  static std::string get() { return RuntimeCudaModel::type; }
};
template <class Inner>
struct KernelTypeName<Tangent<Inner>> {
  static std::string get() { return "odeatlas::Tangent<" + KernelTypeName<Inner>::get() + ">"; }
};

/// The kernels NVRTC compiles for the model, by name.
template <class Method, class Model>
struct LoadedKernels {
  BatchKernels batch(Transient t, int device) const {
    const std::string model = KernelTypeName<Model>::get(), transient = t == Transient::early_stop ? "early_stop" : "fixed";
    const std::vector<const void*> k = RuntimeCudaModel::source->kernels(
        device, {batch_kernel_expression(Method::cxx_type, model, 1, transient),
                 batch_kernel_expression(Method::cxx_type, model, occupancy_blocks(is_tangent<Model>::value), transient)});
    return {k.at(0), k.at(1)};
  }
  const void* ring(Transient t, int device) const {
    return RuntimeCudaModel::source
        ->kernels(device, {ring_kernel_expression(Method::cxx_type, KernelTypeName<Model>::get(),
                                                  occupancy_blocks(is_tangent<Model>::value),
                                                  t == Transient::early_stop ? "early_stop" : "fixed")})
        .at(0);
  }
  const void* trace(int device) const {
    return RuntimeCudaModel::source->kernels(device, {trace_kernel_expression(Method::cxx_type, KernelTypeName<Model>::get())}).at(0);
  }
};

/// The model's CUDA entries, its kernels from `source` (kept by odeatlas for the process's life).
template <class Model>
void add_runtime_cuda_entries(ModelEntry& e, const char* type, CudaKernelSource* source) {
  RuntimeCudaModel::type = type;
  RuntimeCudaModel::source = source;
  fill_cuda_entries<LoadedKernels, Model>(e);
}

}  // namespace odeatlas
