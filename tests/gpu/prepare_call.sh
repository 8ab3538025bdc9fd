#!/bin/bash
# Builds what tests/gpu/one_call.sh takes, on the build machine (CUDA toolkit, MPI and HDF5
# installed: deploy/setup.sh), so that a session's first GPU call can go out minutes after it
# starts: build-cuda of the checkout as the bundle .bundle/rt.tar.xz (bundle-runtime --with-mpi,
# plus the CUPTI profiler libraries bench's FP64 counters open at run time) and, for each VARIANT
# given as COMMIT:NAME[:BLOCKS[:VARIATIONAL]], that commit built in a git worktree with
# ODEATLAS_CUDA_MIN_BLOCKS=BLOCKS (default 4) and, where given, ODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL
# (builds before 2026-12-22 have one budget for both), packed as bin/odeatlas_mbBLOCKS_NAME
# into .bundle/variants.tar.xz, laid out to unpack over the bundle. Prints the call to make.
# usage: tests/gpu/prepare_call.sh [COMMIT:NAME[:BLOCKS[:VARIATIONAL]] ...]
#   e.g. tests/gpu/prepare_call.sh 6ac30d2:three_divisions HEAD:occupancy:5 HEAD:var4:4:4
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
[ -x /usr/local/cuda/bin/nvcc ] && export PATH=/usr/local/cuda/bin:$PATH
bundler=${BUNDLE_RUNTIME:-$root/../shared/tools/bundle-runtime}
[ -x "$bundler" ] || { echo "prepare_call.sh: no bundle-runtime at $bundler (set BUNDLE_RUNTIME)" >&2; exit 2; }
cuda_lib=$(dirname "$(command -v nvcc)")/../lib64
jobs=$(nproc)
configure() {  # source dir, build dir, blocks[, variational blocks]
  cmake -S "$1" -B "$2" -G Ninja -DCMAKE_BUILD_TYPE=Release -DODEATLAS_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90 \
    -DODEATLAS_CUDA_MIN_BLOCKS="$3" ${4:+-DODEATLAS_CUDA_MIN_BLOCKS_VARIATIONAL="$4"} >/dev/null
}

mkdir -p .bundle
configure . build-cuda 4 3
cmake --build build-cuda -j"$jobs" --target odeatlas test_gpu
rm -rf .bundle/rt .bundle/rt.tar.xz
"$bundler" --with-mpi build-cuda/odeatlas build-cuda/tests/test_gpu /usr/bin/h5diff .bundle/rt  # h5diff: tests/lib/atlas_same.sh
cp "$cuda_lib"/libnvperf_host.so "$cuda_lib"/libnvperf_target.so .bundle/rt/lib/
tar -cJf .bundle/rt.tar.xz -C .bundle rt
rm -rf .bundle/rt
echo "bundle: .bundle/rt.tar.xz ($(build-cuda/odeatlas --version | head -1))"

call="bash tests/gpu/one_call.sh .bundle/rt.tar.xz"
carry='[".bundle/rt.tar.xz"]'
if [ $# -gt 0 ]; then
  staging=$(mktemp -d)
  mkdir -p "$staging/rt/bin"
  for spec in "$@"; do
    IFS=: read -r commit name blocks variational <<<"$spec"
    [ -n "$commit" ] && [ -n "$name" ] || { echo "prepare_call.sh: expected COMMIT:NAME[:BLOCKS[:VARIATIONAL]], got '$spec'" >&2; exit 2; }
    blocks=${blocks:-4}
    tree=/tmp/odeatlas-variant-$name
    [ -d "$tree" ] || git worktree add --detach "$tree" "$commit" >/dev/null
    configure "$tree" "$tree/build-cuda" "$blocks" "$variational"
    cmake --build "$tree/build-cuda" -j"$jobs" --target odeatlas
    cp "$tree/build-cuda/odeatlas" "$staging/rt/bin/odeatlas_mb${blocks}_$name"
    echo "variant odeatlas_mb${blocks}_$name: $("$tree/build-cuda/odeatlas" --version | head -1)"
  done
  tar -cJf .bundle/variants.tar.xz -C "$staging" rt
  rm -rf "$staging"
  call="$call .bundle/variants.tar.xz"
  carry='[".bundle/rt.tar.xz", ".bundle/variants.tar.xz"]'
fi
du -ch .bundle/rt.tar.xz $([ $# -eq 0 ] || echo .bundle/variants.tar.xz) | tail -1
echo "device call: $call; cat /tmp/one_call/r/times.txt   (carry $carry, at most 64 MiB together)"
