# odeatlas: brute-force maps of nonlinear ODE dynamics, one problem per GPU thread or CPU work item.
cmake_minimum_required(VERSION 3.25)
project(odeatlas VERSION 0.1.0 LANGUAGES C CXX)

set(ODEATLAS_CUDA "AUTO" CACHE STRING "Build the CUDA backend: AUTO (when nvcc is found), ON or OFF")
set_property(CACHE ODEATLAS_CUDA PROPERTY STRINGS AUTO ON OFF)
option(ODEATLAS_TESTS "Build the tests" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# --- CUDA --------------------------------------------------------------------------------------
set(ODEATLAS_WITH_CUDA OFF)
if(ODEATLAS_CUDA STREQUAL "AUTO")
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    set(ODEATLAS_WITH_CUDA ON)
  else()
    message(STATUS "odeatlas: nvcc not found, building the CPU backend only")
  endif()
elseif(ODEATLAS_CUDA)
  set(ODEATLAS_WITH_CUDA ON)
endif()
if(ODEATLAS_WITH_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 90)  # must precede enable_language; Hopper (H100/H200)
  endif()
  # The shared runtime: models compiled at run time (src/runtime) call it from their shared
  # objects, which must reach the same one (a static runtime's symbols are not exported).
  set(CMAKE_CUDA_RUNTIME_LIBRARY Shared)
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  find_package(CUDAToolkit REQUIRED)
  # CUPTI's range profiler (CUDA 12.6 and later) counts the FP64 work of bench's kernels. The
  # driver library is not linked with it: its one driver call goes through cudart's entry
  # point, so that odeatlas still starts on machines without an NVIDIA driver.
  set(ODEATLAS_WITH_CUPTI OFF)
  if(TARGET CUDA::cupti AND EXISTS "${CUDAToolkit_CUPTI_INCLUDE_DIR}/cupti_range_profiler.h")
    set(ODEATLAS_WITH_CUPTI ON)
  else()
    message(STATUS "odeatlas: no CUPTI range profiler in CUDA ${CUDAToolkit_VERSION}: bench counts no FP64 operations")
  endif()
  set(ODEATLAS_CUDA_DESCRIPTION "yes (CUDA ${CUDAToolkit_VERSION}, architectures ${CMAKE_CUDA_ARCHITECTURES})")
else()
  set(ODEATLAS_CUDA_DESCRIPTION "no")
endif()

# --- Dependencies ------------------------------------------------------------------------------
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS C CXX)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C HL)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "odeatlas needs parallel HDF5, but the HDF5 found (${HDF5_VERSION}) is serial. "
                      "On Debian: apt-get install libhdf5-openmpi-dev (and remove libhdf5-dev if it shadows it).")
endif()
find_package(spdlog REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(tomlplusplus REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)

# --- Version -----------------------------------------------------------------------------------
# The commit goes into every binary and atlas, so it is taken at every build, not at configure.
find_package(Git QUIET)
set(ODEATLAS_VERSION_ARGS -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CMAKE_BINARY_DIR}/generated/version.cpp
                          -DPROJECT_VERSION=${PROJECT_VERSION} -DGIT_EXECUTABLE=${GIT_EXECUTABLE})
add_custom_target(odeatlas_version
  COMMAND ${CMAKE_COMMAND} ${ODEATLAS_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.cpp VERBATIM)
configure_file(src/util/build_info.cpp.in ${CMAKE_BINARY_DIR}/generated/build_info.cpp @ONLY)

# The sources that decide a problem's numbers (models, kernels) and the compiler flags: hashed at
# every build into each atlas's identity (docs/atlas.md, "What makes an atlas the same job").
string(TOUPPER "${CMAKE_BUILD_TYPE}" _odeatlas_build_type)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_odeatlas_build_type}}" _odeatlas_flags)
string(REGEX REPLACE " +" "_" _odeatlas_flags "${_odeatlas_flags}")
set(ODEATLAS_FP_BUILD "${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}:${_odeatlas_flags}")
# Models compiled at run time get the same compiler and flags as the built-in ones
# (src/runtime/toolchain.hpp), and OpenMP's.
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_odeatlas_build_type}} ${OpenMP_CXX_FLAGS}" ODEATLAS_RUNTIME_FLAGS)
# And what keeps each model's object to itself (src/runtime/toolchain.cpp.in says why).
set(ODEATLAS_RUNTIME_OBJECT_FLAGS "-Wl,-Bsymbolic")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  string(APPEND ODEATLAS_RUNTIME_OBJECT_FLAGS " -fno-gnu-unique")
endif()
# With CUDA, their CUDA entries too, against the toolkit's headers, and their kernels with NVRTC.
set(ODEATLAS_CUDA_INCLUDE_DIR "")
if(ODEATLAS_WITH_CUDA)
  list(GET CUDAToolkit_INCLUDE_DIRS 0 ODEATLAS_CUDA_INCLUDE_DIR)
endif()
configure_file(src/runtime/toolchain.cpp.in ${CMAKE_BINARY_DIR}/generated/runtime_toolchain.cpp @ONLY)
add_custom_target(odeatlas_source_hashes
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${CMAKE_BINARY_DIR}/generated/source_hashes.cpp
          -DODEATLAS_FP_BUILD=${ODEATLAS_FP_BUILD} -P ${CMAKE_SOURCE_DIR}/cmake/source_hashes.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/source_hashes.cpp VERBATIM)

# --- The numerical core (header-only, single source) -------------------------------------------
add_library(odeatlas_kernels INTERFACE)
target_include_directories(odeatlas_kernels INTERFACE ${CMAKE_SOURCE_DIR})

set(ODEATLAS_WARNINGS -Wall -Wextra -Wpedantic)

# --- Host code ---------------------------------------------------------------------------------
# Every model's entry points in units of their own (a CPU one, and a CUDA one with CUDA).
include(models/models.cmake)
include(cmake/model_units.cmake)
odeatlas_model_units(ODEATLAS_MODEL_SOURCES ${ODEATLAS_WITH_CUDA})
add_library(odeatlas_core STATIC
  ${ODEATLAS_MODEL_SOURCES}
  src/analysis/edge_sampling.cpp
  src/analysis/focal_points.cpp
  src/analysis/focal_refinement.cpp
  src/analysis/focal_search.cpp
  src/analysis/job_points.cpp
  src/analysis/jump_lines.cpp
  src/analysis/line_tracing.cpp
  src/atlas/atlas.cpp
  src/atlas/atlas_budget.cpp
  src/atlas/atlas_check.cpp
  src/atlas/atlas_journal.cpp
  src/atlas/atlas_coordinates.cpp
  src/atlas/atlas_lock.cpp
  src/atlas/atlas_upgrade.cpp
  src/atlas/cf_attributes.cpp
  src/atlas/field_grid.cpp
  src/atlas/field_layout.cpp
  src/atlas/field_values.cpp
  src/atlas/h5.cpp
  src/atlas/level_composite.cpp
  src/atlas/rank_load.cpp
  src/atlas/run_log.cpp
  src/atlas/tile_io.cpp
  src/backends/backend_factory.cpp
  src/backends/batch_result.cpp
  src/backends/batch_stream.cpp
  src/backends/model_entry.cpp
  src/backends/cpu_backend.cpp
  src/cli/bench_command.cpp
  src/cli/fields_command.cpp
  src/cli/grazing_command.cpp
  src/cli/level_status.cpp
  src/cli/models_command.cpp
  src/cli/render_command.cpp
  src/cli/status_command.cpp
  src/cli/trace_command.cpp
  src/cli/upgrade_command.cpp
  src/equations/equation_info.cpp
  src/equations/equation_model.cpp
  src/equations/expression.cpp
  src/equations/math_functions.cpp
  src/equations/model_header.cpp
  src/fields/field_table.cpp
  src/job/equation_table.cpp
  src/job/job_difference.cpp
  src/job/job_parser.cpp
  src/job/refine_table.cpp
  src/job/resolved_settings.cpp
  src/model_catalog.cpp
  src/refine/atlas_levels.cpp
  src/refine/refinement_levels.cpp
  src/refine/refinement_marks.cpp
  src/run/level_runs.cpp
  src/run/mpi_start.cpp
  src/run/ranks.cpp
  src/run/run_command.cpp
  src/run/signals.cpp
  src/run/tile_runs.cpp
  src/run/tile_scheduler.cpp
  src/run/tile_writer.cpp
  src/runtime/model_compiler.cpp
  src/runtime/model_source.cpp
  src/runtime/object_cache.cpp
  src/runtime/runtime_models.cpp
  ${CMAKE_BINARY_DIR}/generated/runtime_toolchain.cpp
  src/render/axis_ticks.cpp
  src/render/image.cpp
  src/render/palette.cpp
  src/render/ticks.cpp
  src/render/trace_plot.cpp
  src/scan/attractors.cpp
  src/scan/batch_request.cpp
  src/scan/scan_space.cpp
  src/solver_keys.cpp
  src/util/command_line.cpp
  src/util/disk_space.cpp
  src/util/huge_pages.cpp
  src/util/logging.cpp
  src/util/output_path.cpp
  src/util/parse.cpp
  src/util/rational.cpp
  ${CMAKE_BINARY_DIR}/generated/build_info.cpp
  ${CMAKE_BINARY_DIR}/generated/version.cpp
  ${CMAKE_BINARY_DIR}/generated/source_hashes.cpp)
add_dependencies(odeatlas_core odeatlas_version odeatlas_source_hashes)
target_link_libraries(odeatlas_core PUBLIC odeatlas_kernels MPI::MPI_CXX HDF5::HDF5 ${HDF5_HL_LIBRARIES}
                                           spdlog::spdlog fmt::fmt CLI11::CLI11 OpenMP::OpenMP_CXX
                                           tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads PNG::PNG Freetype::Freetype
                                           ${CMAKE_DL_LIBS})
target_compile_options(odeatlas_core PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${ODEATLAS_WARNINGS}>)
if(ODEATLAS_WITH_CUDA)
  target_sources(odeatlas_core PRIVATE src/backends/cuda_backend.cu)
  target_compile_definitions(odeatlas_core PUBLIC ODEATLAS_HAVE_CUDA=1)
  target_compile_options(odeatlas_core PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr -lineinfo>)
  # Occupancy versus registers: each batch kernel is also compiled with room for this many blocks
  # of 128 threads per multiprocessor (__launch_bounds__), used for batches larger than the GPU
  # holds at once (docs/performance.md).
  set(ODEATLAS_CUDA_MIN_BLOCKS "4" CACHE STRING "Blocks of 128 threads per SM of the occupancy variant of the batch kernels")
  set(ODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL "3" CACHE STRING "The same for the variational (Lyapunov) batch kernels")
  # Every unit: the built-in models' kernels and the host side that compiles run-time models'.
  target_compile_definitions(odeatlas_core PRIVATE ODEATLAS_CUDA_MIN_BLOCKS=${ODEATLAS_CUDA_MIN_BLOCKS}
                             ODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL=${ODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL})
  target_link_libraries(odeatlas_core PUBLIC CUDA::cudart)
  # Models compiled at run time: their kernels through NVRTC (loaded when needed, so odeatlas
  # starts where it is not installed) and the runtime API's libraries.
  target_sources(odeatlas_core PRIVATE src/runtime/cuda_kernel_compiler.cpp src/runtime/cuda_kernel_library.cpp
                                       src/runtime/nvrtc_compiler.cpp)
  set_property(SOURCE src/runtime/nvrtc_compiler.cpp APPEND PROPERTY COMPILE_DEFINITIONS
               ODEATLAS_NVRTC_LIBRARY="${CUDAToolkit_LIBRARY_DIR}/libnvrtc.so")
  # FP64 hardware counters of `odeatlas bench`; without CUPTI, a stand-in that says so.
  target_sources(odeatlas_core PRIVATE src/backends/fp64_counters.cpp)
  if(ODEATLAS_WITH_CUPTI)
    set_property(SOURCE src/backends/fp64_counters.cpp APPEND PROPERTY COMPILE_DEFINITIONS ODEATLAS_HAVE_CUPTI=1)
    target_link_libraries(odeatlas_core PRIVATE CUDA::cupti)
  endif()
else()
  target_sources(odeatlas_core PRIVATE src/backends/cuda_backend_unavailable.cpp)
endif()

add_executable(odeatlas src/main.cpp)
target_link_libraries(odeatlas PRIVATE odeatlas_core)
# Models compiled at run time call back into odeatlas (src/runtime/runtime_models.hpp).
set_target_properties(odeatlas PROPERTIES ENABLE_EXPORTS ON)
# An installed binary finds the libraries it was linked with where they were (the CUDA runtime,
# shared since run-time models call it: see enable_language(CUDA) above).
set_target_properties(odeatlas PROPERTIES INSTALL_RPATH_USE_LINK_PATH ON)
target_compile_options(odeatlas PRIVATE ${ODEATLAS_WARNINGS})

include(GNUInstallDirs)
# `cmake --install build --prefix P`: P/bin/odeatlas, the job files in P/share/odeatlas/jobs,
# the SLURM and workstation scripts in P/share/odeatlas/deploy, the documents in P/share/doc/odeatlas.
install(TARGETS odeatlas RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY jobs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/odeatlas/jobs)
install(PROGRAMS deploy/slurm/odeatlas-scan.sbatch deploy/slurm/odeatlas-chain.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/odeatlas/deploy/slurm)
install(PROGRAMS deploy/workstation/odeatlas-local.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/odeatlas/deploy/workstation)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The headers a model compiled at run time needs (src/runtime/toolchain.hpp finds them here).
install(DIRECTORY kernels models DESTINATION ${CMAKE_INSTALL_DATADIR}/odeatlas/include FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY src DESTINATION ${CMAKE_INSTALL_DATADIR}/odeatlas/include FILES_MATCHING PATTERN "*.hpp" PATTERN "*.cuh")
install(DIRECTORY src/runtime/nvrtc_std DESTINATION ${CMAKE_INSTALL_DATADIR}/odeatlas/include/src/runtime)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# --- Tests -------------------------------------------------------------------------------------
if(ODEATLAS_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
