// The C++ compiler and flags that compile a model at run time: the ones this binary's built-in
// models were compiled with (recorded at configure time, so that a built-in model copied out as a
// model file gives the same numbers), and where the headers a model needs are.
#pragma once

#include <string>
#include <vector>

namespace odeatlas {

struct Toolchain {
  std::string compiler;              ///< ODEATLAS_CXX, or the configure-time compiler
  std::vector<std::string> flags;    ///< optimisation, OpenMP, -std, -fPIC -shared, the object's own symbols
  std::string include_dir;           ///< ODEATLAS_INCLUDE_DIR, the install's, or the source tree's
  /// CUDA's headers (ODEATLAS_CUDA_INCLUDE_DIR, else the toolkit this binary was built with);
  /// empty in a build without CUDA. A model's CUDA entries are compiled against them, and its
  /// kernels (NVRTC) against their libcu++.
  std::string cuda_include_dir;
  bool cuda = false;                 ///< whether this binary has the CUDA backend
  std::string description() const;   ///< compiler and flags in one line (part of the cache key)
};

/// The toolchain for run-time models; InputError saying what is missing (the compiler, the
/// headers) and how to point odeatlas at it.
Toolchain runtime_toolchain();

}  // namespace odeatlas
