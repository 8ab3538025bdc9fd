#!/bin/bash
# FP64 pipe utilisation and occupancy of the Keller-Miksis kernels (Nsight Compute, clocks left
# alone): the first batch kernel of one bench workload (shortened by --set overrides) whose
# model's name matches KERNEL (default KellerMiksis); DETAIL=1 prints Nsight Compute's sections
# (speed of light, compute workload, scheduler, warp stall reasons, occupancy) instead.
# usage: [KERNEL=...] [DETAIL=1] tests/gpu/ncu_fp64.sh BUNDLE.tar.xz EXE JOB.toml [--set ...]
set -u
. "$(dirname "$0")/bundle_env.sh"
exe=$2
job=$3
shift 3
metrics=sm__pipe_fp64_cycles_active.avg.pct_of_peak_sustained_active,sm__inst_executed_pipe_fp64.avg.pct_of_peak_sustained_active
metrics=$metrics,sm__warps_active.avg.pct_of_peak_sustained_active,launch__registers_per_thread,launch__occupancy_limit_registers
metrics=$metrics,smsp__issue_active.avg.pct_of_peak_sustained_active,sm__throughput.avg.pct_of_peak_sustained_elapsed
metrics=$metrics,smsp__sass_thread_inst_executed_op_dfma_pred_on.sum,smsp__sass_thread_inst_executed_op_dadd_pred_on.sum
metrics=$metrics,smsp__sass_thread_inst_executed_op_dmul_pred_on.sum,gpu__time_duration.sum
what=(--metrics "$metrics")
[ -z "${DETAIL:-}" ] || what=(--section SpeedOfLight --section ComputeWorkloadAnalysis --section SchedulerStats
  --section WarpStateStats --section Occupancy --section LaunchStats --section InstructionStats)
echo "== ncu $job $* (kernel ${KERNEL:-KellerMiksis})" >>"$out/ncu.txt"
ncu --clock-control none --kernel-name-base demangled --kernel-name "regex:${KERNEL:-KellerMiksis}" --launch-count 1 "${what[@]}" \
  "$(command -v "$exe")" bench "$job" --backend cuda --check 0 --no-end-to-end --no-counters "$@" 2>&1 | grep -v pmix | tee -a "$out/ncu.txt"
