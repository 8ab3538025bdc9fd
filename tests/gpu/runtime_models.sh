#!/bin/bash
# Models compiled at run time on a GPU machine (issue 30): the shipped examples (a model file and
# [model] equations) on the GPU and on the CPU, their atlases to $OUT (compared on the build
# machine: tests/deploy/atlas_same.py, or h5py), NVRTC's compile time and the kernels' resources,
# and the Keller-Miksis bench as equations against the built-in model on the GPU.
# usage: tests/gpu/runtime_models.sh BUNDLE.tar.xz   (after bundle_env.sh; $OUT set)
set -u
. "$(dirname "$0")/bundle_env.sh"
export ODEATLAS_CACHE_DIR=/tmp/odeatlas-cache ODEATLAS_INCLUDE_DIR=$PWD
[ -d /usr/local/cuda/include ] && export ODEATLAS_CUDA_INCLUDE_DIR=/usr/local/cuda/include
command -v g++ >/dev/null && export ODEATLAS_CXX=$(command -v g++)
for f in /usr/local/cuda/lib64/libnvrtc.so.13 /usr/local/cuda/lib64/libnvrtc.so; do [ -e $f ] && export ODEATLAS_NVRTC=$f; done
echo "compiler ${ODEATLAS_CXX:-none} ($(${ODEATLAS_CXX:-false} --version 2>&1 | head -1)), NVRTC ${ODEATLAS_NVRTC:-none}"
mkdir -p "$out/runtime"
for job in jobs/examples/*.toml; do
  n=$(basename "$job" .toml)
  for b in cpu cuda; do
    s=$(date +%s.%N)
    odeatlas run "$job" --out "$out/runtime/$n.$b.h5" --backend $b --progress-interval 0 >>"$out/runtime/log.txt" 2>&1
    echo "$n on $b: exit $?, $(python3 -c "print(round($(date +%s.%N) - $s, 2))") s (a first run compiles)"
  done
done
odeatlas models --job jobs/examples/van_der_pol.toml --cuda-arch 90 2>&1 | tail -30
odeatlas bench jobs/bench/km_single_frequency.toml jobs/bench/km_single_frequency_equations.toml --backend cuda --check 8 \
  --no-end-to-end 2>&1 | grep -v "^\[" | head -12
