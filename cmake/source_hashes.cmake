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
# OUT: the first 16 hex digits of the SHA-256 of SEED and each of the files (paths relative to
# SOURCE_DIR, sorted) with its own SHA-256.
function(hash_of_files OUT SEED)
  set(_files ${ARGN})
  list(SORT _files)
  set(_all "${SEED}")
  foreach(_f IN LISTS _files)
    file(SHA256 ${SOURCE_DIR}/${_f} _h)
    string(APPEND _all "${_f} ${_h}\n")
  endforeach()
  string(SHA256 _hash "${_all}")
  string(SUBSTRING ${_hash} 0 16 _hash)
  set(${OUT} ${_hash} PARENT_SCOPE)
endfunction()
file(GLOB_RECURSE _core RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/kernels/*)
hash_of_files(ODEATLAS_CORE_HASH "" ${_core} src/scan/counter_rng.hpp)
# The CUDA kernels' own headers besides the core (what NVRTC compiles for a model compiled at
# run time): part of that cache's key, so that a cached kernel of another build is not loaded.
file(GLOB _cuda RELATIVE ${SOURCE_DIR} ${SOURCE_DIR}/src/backends/cuda_*.cuh ${SOURCE_DIR}/src/backends/cuda_*.hpp)
hash_of_files(ODEATLAS_CUDA_KERNEL_HASH "${ODEATLAS_CORE_HASH}\n" ${_cuda})
configure_file(${SOURCE_DIR}/src/util/source_hashes.cpp.in ${OUTPUT} @ONLY)
