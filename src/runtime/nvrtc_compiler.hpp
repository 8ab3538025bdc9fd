// CUDA C++ compiled at run time with NVRTC, loaded with dlopen when first needed (so odeatlas
// starts, and runs on the CPU, where CUDA's run-time compiler is not installed): libnvrtc from
// ODEATLAS_NVRTC, else the toolkit odeatlas was built with, else the loader's search path.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace odeatlas {

struct NvrtcOutput {
  std::string cubin;                  ///< machine code for the architecture asked for
  std::vector<std::string> lowered;   ///< the mangled name of each name expression, in order
  std::string log;                    ///< NVRTC's messages (ptxas's with -v: registers, spills)
};

/// Compiles `unit` (named `unit_name` in messages) with in-memory `headers` (name, text) for
/// sm_`arch`, keeping the kernels of `expressions`; InputError with NVRTC's messages when it does
/// not compile, or saying how to point odeatlas at libnvrtc when it cannot be loaded.
NvrtcOutput nvrtc_compile(const std::string& unit, const std::string& unit_name,
                          const std::vector<std::pair<std::string, std::string>>& headers, int arch,
                          const std::vector<std::string>& expressions, const std::vector<std::string>& options);

/// NVRTC's version, "13.0" (part of the cache key); InputError as above.
std::string nvrtc_version();

}  // namespace odeatlas
