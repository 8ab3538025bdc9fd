// What decides a problem's numbers besides the job: the model's equations, the integrator and
// the compiler with its flags. Part of every atlas's identity (docs/atlas.md).
#pragma once

#include <string>

namespace odeatlas {

/// SHA-256 (16 hex digits) of models/MODEL.hpp as built into this binary; "unknown" for none.
std::string model_source_hash(const std::string& model);
/// SHA-256 (16 hex digits) of the numerical core: kernels/ and the ensemble's generator.
std::string numerical_core_hash();
/// SHA-256 (16 hex digits) of the numerical core and the CUDA kernels' headers
/// (src/backends/cuda_*.cuh, cuda_*.hpp): the key of kernels NVRTC compiled and cached.
std::string cuda_kernel_source_hash();
/// The host compiler and the flags the numerical core was compiled with, without spaces
/// ("GNU-12.2.0:-O3_-DNDEBUG").
std::string floating_point_build();

}  // namespace odeatlas
