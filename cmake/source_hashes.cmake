# Writes OUTPUT from src/util/source_hashes.cpp.in with the SHA-256 of each model header
# (models/NAME.hpp), of the numerical core (every file under kernels/, and the ensemble's
# counter-based generator) and of the CUDA kernels' headers: part of an atlas's identity, so that a build whose equations or
# integrator differ does not resume an atlas begun by another. Run by every build (target
# odeatlas_source_hashes); configure_file leaves OUTPUT untouched while the text is the same.
# Variables: SOURCE_DIR, OUTPUT.
file(GLOB _models RELATIVE ${SOURCE_DIR}/models ${SOURCE_DIR}/models/*.hpp)
list(SORT _models)
set(ODEATLAS_MODEL_HASHES "")
foreach(_m IN LISTS _models)
  file(SHA256 ${SOURCE_DIR}/models/${_m} _h)
  string(SUBSTRING ${_h} 0 16 _h)
  string(REGEX REPLACE "\\.hpp$" "" _name ${_m})
  string(APPEND ODEATLAS_MODEL_HASHES "      {\"${_name}\", \"${_h}\"},\n")
endforeach()
file(GLOB_RECURSE _core RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/kernels/*)
list(APPEND _core src/scan/counter_rng.hpp)
list(SORT _core)
set(_all "")
foreach(_f IN LISTS _core)
  file(SHA256 ${SOURCE_DIR}/${_f} _h)
  string(APPEND _all "${_f} ${_h}\n")
endforeach()
string(SHA256 ODEATLAS_CORE_HASH "${_all}")
string(SUBSTRING ${ODEATLAS_CORE_HASH} 0 16 ODEATLAS_CORE_HASH)
# The CUDA kernels' own headers besides the core (what NVRTC compiles for a model compiled at
# run time): part of that cache's key, so that a cached kernel of another build is not loaded.
file(GLOB _cuda RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/src/backends/cuda_*.cuh ${SOURCE_DIR}/src/backends/cuda_*.hpp)
list(SORT _cuda)
set(_all_cuda "${ODEATLAS_CORE_HASH}\n")
foreach(_f IN LISTS _cuda)
  file(SHA256 ${SOURCE_DIR}/${_f} _h)
  string(APPEND _all_cuda "${_f} ${_h}\n")
endforeach()
string(SHA256 ODEATLAS_CUDA_KERNEL_HASH "${_all_cuda}")
string(SUBSTRING ${ODEATLAS_CUDA_KERNEL_HASH} 0 16 ODEATLAS_CUDA_KERNEL_HASH)
configure_file(${SOURCE_DIR}/src/util/source_hashes.cpp.in ${OUTPUT} @ONLY)
