#!/bin/bash
# The GPU-speed benchmarks (jobs/bench) on a GPU machine from a bundle made by
# shared/tools/bundle-runtime --with-mpi (of build-cuda/odeatlas): `odeatlas bench` on the CUDA
# backend with a CPU check of 64 problems per workload; the table goes to $OUT/bench.txt.
# usage: tests/gpu/bench_run.sh BUNDLE.tar.xz [JOB.toml ...]
set -u
. "$(dirname "$0")/bundle_env.sh"
shift
nvidia-smi --query-gpu=name,clocks.max.sm --format=csv,noheader | tee "$out/gpu.txt"
jobs=("$@")
[ ${#jobs[@]} -gt 0 ] || jobs=(jobs/bench/prv_grazing_k1.toml jobs/bench/km_single_frequency_filled.toml
  jobs/bench/km_single_frequency.toml jobs/bench/km_campaign_sample.toml jobs/bench/km_dual_4_3.toml)
odeatlas bench "${jobs[@]}" --backend cuda --check "${CHECK:-64}" 2>&1 | grep --line-buffered -v pmix | tee "$out/bench.txt"
