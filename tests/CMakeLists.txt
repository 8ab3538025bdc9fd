# The test suite: gtest binaries mirroring the tree, plus command-line tests against references.
find_package(GTest REQUIRED)
include(GoogleTest)
find_package(Python3 COMPONENTS Interpreter)

add_executable(test_kernels
  kernels/test_convergence.cpp
  kernels/test_continuous_extension.cpp
  kernels/test_fast_math.cpp
  kernels/test_events.cpp
  kernels/test_floquet.cpp
  kernels/test_keller_miksis.cpp
  kernels/test_pressure_relief_valve.cpp
  kernels/test_root_finder.cpp
  kernels/test_sections.cpp
  kernels/test_status.cpp
  kernels/test_step_control.cpp
  kernels/test_tangent.cpp)
target_link_libraries(test_kernels PRIVATE odeatlas_kernels GTest::gtest_main)
target_compile_options(test_kernels PRIVATE -Wall -Wextra)
gtest_discover_tests(test_kernels TEST_PREFIX "kernels.")

add_executable(test_host
  src/test_atlas_guards.cpp
  src/test_atlas_journal.cpp
  src/test_axis_ticks.cpp
  src/test_backends.cpp
  src/test_diagnostics.cpp
  src/test_early_stop.cpp
  src/test_grazing_analysis.cpp
  src/test_huge_pages.cpp
  src/test_equations.cpp
  src/test_jobs.cpp
  src/test_line_sampling.cpp
  src/test_model_source.cpp
  src/test_refinement_levels.cpp
  src/test_mpi_start.cpp
  src/test_options.cpp)
target_link_libraries(test_host PRIVATE odeatlas_core GTest::gtest_main)
target_compile_definitions(test_host PRIVATE ODEATLAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_host TEST_PREFIX "host.")

# The same cases on the CUDA backend, compared with the CPU; every test skips without a GPU.
add_executable(test_gpu gpu/test_cuda_backend.cpp gpu/test_cuda_tile_ring.cpp)
target_link_libraries(test_gpu PRIVATE odeatlas_core GTest::gtest_main)
gtest_discover_tests(test_gpu TEST_PREFIX "gpu." DISCOVERY_MODE PRE_TEST)

# The command line, end to end: references from scipy and the analytic bouncing ball.
add_test(NAME cli.trace
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_trace_cli.py $<TARGET_FILE:odeatlas>)
set_tests_properties(cli.trace PROPERTIES TIMEOUT 300)

# Scans under mpirun: rank counts, tile sizes, kill -9 / SIGTERM / SIGUSR1 and resume, changed
# and malformed jobs, the atlas through h5py. Timing-sensitive (signals mid-run): run alone.
add_test(NAME cli.fields
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_fields_cli.py $<TARGET_FILE:odeatlas>
                 ${PROJECT_SOURCE_DIR}/docs/jobs.md)
add_test(NAME scan.mpi
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scan/test_scans.py $<TARGET_FILE:odeatlas> ${MPIEXEC_EXECUTABLE})
set_tests_properties(scan.mpi PROPERTIES TIMEOUT 1200 RUN_SERIAL TRUE LABELS mpi)

# Nothing corrupts or silently loses an atlas: concurrent writers, stale locks, job limits,
# signals in every phase, full disks (small tmpfs mounts: skipped without root), leftovers,
# damaged atlases, identity, provenance. Real concurrent processes: run alone.
add_test(NAME scan.hardening
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scan/test_hardening.py $<TARGET_FILE:odeatlas>)
set_tests_properties(scan.hardening PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)

# The multi-GPU call's script (tests/gpu/multi_gpu_runs.sh) on two CPU ranks: scaling rows,
# load lines, SIGKILL mid-scan and resume to the same atlas. Kills mid-run: run alone.
add_test(NAME scan.multi_gpu_script
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gpu/test_multi_gpu_runs_on_cpu.sh $<TARGET_FILE:odeatlas>)
set_tests_properties(scan.multi_gpu_script PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS mpi)

# The atlas as a netCDF-4 file: xarray (both engines) and ncdump on four atlases, masks, flags,
# an unfinished atlas, and `odeatlas upgrade` of a first-layout atlas (tests/data).
add_test(NAME scan.netcdf
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scan/test_netcdf.py $<TARGET_FILE:odeatlas>)
set_tests_properties(scan.netcdf PROPERTIES TIMEOUT 600)

# protocol.early_stop against the fixed protocol on the demo campaign.
add_test(NAME scan.early_stop
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scan/test_early_stop.py $<TARGET_FILE:odeatlas>)
set_tests_properties(scan.early_stop PROPERTIES TIMEOUT 900)

# Grazing lines and focal points (against a scipy stable-manifold reference), trace figures.
# Models compiled at run time from model files (the configure-time compiler, a cache per test).
# In parts, so that ctest runs them beside each other.
foreach(part "Equations" "BadEquations Provenance Blowups OnTheGpu" "CudaKernels")
  string(REGEX REPLACE " .*" "" part_name "${part}")
  string(REPLACE " " ";" part_classes "${part}")
  add_test(NAME cli.model_equations.${part_name}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_model_equations.py $<TARGET_FILE:odeatlas> ${part_classes})
  set_tests_properties(cli.model_equations.${part_name} PROPERTIES TIMEOUT 900)
endforeach()
add_test(NAME cli.model_file
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_model_file.py $<TARGET_FILE:odeatlas> ${MPIEXEC_EXECUTABLE})
set_tests_properties(cli.model_file PROPERTIES TIMEOUT 900)
add_test(NAME cli.refine COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_refine.py $<TARGET_FILE:odeatlas>)
set_tests_properties(cli.refine PROPERTIES TIMEOUT 900)
add_test(NAME cli.grazing
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_grazing_cli.py $<TARGET_FILE:odeatlas>)
set_tests_properties(cli.grazing PROPERTIES TIMEOUT 600)

# Deployment: the shipped SLURM batch scripts on a real one-node SLURM cluster (skipped, exit
# 77, where SLURM is not installed); they start and stop daemons and use the node's cores.
add_test(NAME deploy.slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_slurm.sh $<TARGET_FILE:odeatlas>)
set_tests_properties(deploy.slurm PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS deploy)

# Workstation script (Ctrl-C and resume, one process and two CPU ranks) and `cmake --install`.
add_test(NAME deploy.workstation
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_workstation.py $<TARGET_FILE:odeatlas> ${CMAKE_BINARY_DIR})
set_tests_properties(deploy.workstation PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS deploy)

# Several "nodes" as network namespaces, MPI over TCP between them; one node killed mid-scan and
# the scan resumed on the rest (skipped, exit 77, without CAP_NET_ADMIN).
add_test(NAME deploy.netns_nodes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/test_netns_nodes.sh $<TARGET_FILE:odeatlas> ${MPIEXEC_EXECUTABLE})
set_tests_properties(deploy.netns_nodes PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS deploy)

# The benchmark command on shrunk workloads (the numbers themselves: docs/performance.md).
add_test(NAME cli.bench COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bench_cli.py $<TARGET_FILE:odeatlas>)
set_tests_properties(cli.bench PROPERTIES TIMEOUT 300)

# Benchmarks are programs that print numbers, not tests: CPU throughput against Boost.odeint
# (header-only; built only where Boost is installed).
find_package(Boost 1.70 QUIET)
if(Boost_FOUND)
  add_executable(bench_boost_odeint bench/boost_odeint_km.cpp)
  target_link_libraries(bench_boost_odeint PRIVATE odeatlas_core Boost::headers)
endif()
