#!/bin/bash
# The GPU-speed measurements that matter most, for a call with little device time left (one_call.sh
# is the full set): the benchmark table without the campaign sample, PRV whole-process runs, the
# PRV kernel (and workload 1b's) for each build in VARIANTS, and the CUDA-vs-CPU suite. Every
# result is written straight under $OUT, so a call cut short still brings back what ran.
# usage: tests/gpu/short_call.sh BUNDLE.tar.xz [VARIANTS.tar.xz]
set -u
here=$(dirname "$0")
. "$here/bundle_env.sh" "$1"
[ -z "${2:-}" ] || tar -xJf "$2" -C /tmp/odeatlas-bundle
nvidia-smi >"$out/gpu.txt" 2>&1
timeout 100 odeatlas bench jobs/bench/prv_grazing_k1.toml jobs/bench/km_single_frequency_filled.toml \
  jobs/bench/km_single_frequency.toml jobs/bench/km_dual_4_3.toml --backend cuda --check 8 >"$out/bench.txt" 2>&1
for i in 1 2 3; do
  { time timeout 20 odeatlas run jobs/bench/prv_grazing_k1.toml --out /tmp/prv$i.h5 --backend cuda \
    --progress-interval 0 --log-level debug; } >>"$out/prv.txt" 2>&1
done
for exe in $(cd "$(dirname "$(command -v odeatlas)")" && ls odeatlas_mb* 2>/dev/null); do
  echo "== $exe" >>"$out/variants.txt"
  timeout 40 "$exe" bench jobs/bench/prv_grazing_k1.toml jobs/bench/km_single_frequency_filled.toml --backend cuda \
    --check 0 --no-end-to-end 2>&1 | grep -E "^(km|prv)" >>"$out/variants.txt"
done
(cd /tmp && GTEST_COLOR=no timeout 60 test_gpu >"$out/test_gpu.txt" 2>&1)
