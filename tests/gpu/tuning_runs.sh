#!/bin/bash
# Kernel tuning on a GPU machine: the benchmark workloads (kernel times only) for every build
# variant in the bundle (bin/odeatlas_mbK: compiled with ODEATLAS_CUDA_MIN_BLOCKS=K) under both
# schedules (ODEATLAS_CUDA_SCHEDULE=grid|queue; SCHEDULES="queue" for one). Tables go to
# $OUT/tuning.txt.
# usage: [SCHEDULES=...] tests/gpu/tuning_runs.sh BUNDLE.tar.xz [JOB.toml ...]
set -u
. "$(dirname "$0")/bundle_env.sh"
shift
nvidia-smi --query-gpu=name,clocks.max.sm --format=csv,noheader | tee "$out/gpu.txt"
jobs=("$@")
[ ${#jobs[@]} -gt 0 ] || jobs=(jobs/bench/prv_grazing_k1.toml jobs/bench/km_single_frequency_filled.toml
  jobs/bench/km_single_frequency.toml jobs/bench/km_dual_4_3.toml)
for exe in $(cd "$(dirname "$(command -v odeatlas)")" && ls odeatlas_mb*); do
  for schedule in ${SCHEDULES:-grid queue}; do
    echo "== $exe $schedule" | tee -a "$out/tuning.txt"
    ODEATLAS_CUDA_SCHEDULE=$schedule "$exe" bench "${jobs[@]}" --backend cuda --check 0 --no-end-to-end 2>&1 |
      grep -v pmix | grep -E "^(km|prv)" | tee -a "$out/tuning.txt"
  done
done
