#!/bin/bash
# Runs the GPU checks on a GPU machine from a bundle made by shared/tools/bundle-runtime
# (--with-mpi, of build-cuda/odeatlas and build-cuda/tests/test_gpu): the CUDA-vs-CPU test
# suite, and `odeatlas run` on the GPU against the CPU. Writes its logs to $OUT.
# usage: tests/gpu/device_check.sh BUNDLE.tar.xz
set -u
. "$(dirname "$0")/bundle_env.sh"
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | tee "$out/gpu.txt"
(cd /tmp && GTEST_COLOR=no test_gpu) >"$out/test_gpu.txt" 2>&1
echo "test_gpu exit $?: $(grep -E 'PASSED|FAILED' "$out/test_gpu.txt" | tr '\n' ' ')"
w=/tmp/runs; mkdir -p $w
# Models compiled at run time (jobs/examples: a model file and [model] equations): their CPU
# object with the machine's C++ compiler against this checkout's headers, their kernels with the
# toolkit's NVRTC, both cached under /tmp.
export ODEATLAS_CACHE_DIR=/tmp/odeatlas-cache ODEATLAS_INCLUDE_DIR=$PWD
[ -d /usr/local/cuda/include ] && export ODEATLAS_CUDA_INCLUDE_DIR=/usr/local/cuda/include
command -v g++ >/dev/null && export ODEATLAS_CXX=$(command -v g++)
for job in jobs/*demo*.toml jobs/*small*.toml jobs/examples/*.toml; do
  n=$(basename "$job" .toml)
  s=$(date +%s.%N); mpirun -np 1 odeatlas run "$job" --out $w/$n.gpu.h5 --backend cuda --progress-interval 0 >>"$out/run.txt" 2>&1; rg=$?; e=$(date +%s.%N)
  odeatlas run "$job" --out $w/$n.cpu.h5 --backend cpu --progress-interval 0 >>"$out/run.txt" 2>&1; rc=$?; f=$(date +%s.%N)
  echo "$n: gpu exit $rg $(python3 -c "print(round($e-$s,2))") s (incl. mpirun start), cpu(16 cores) exit $rc $(python3 -c "print(round($f-$e,2))") s"
  python3 - "$w/$n.cpu.h5" "$w/$n.gpu.h5" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
print("   status equal:", bool(np.array_equal(a["status"][()], b["status"][()])), end="")
for k in ("y_end", "max", "sections", "t_end", "event_state", "period", "lyapunov"):
    if k in a:
        x, y = a[k][()], b[k][()]
        d = np.abs(x - y) / np.maximum(1, np.abs(x))
        print(f"; {k} max rel diff {np.nanmax(d):.2e}, median {np.nanmedian(d):.1e}", end="")
print()
PY
done
mpirun -np 2 odeatlas run jobs/demo_duffing.toml --out $w/two.h5 --backend cuda >"$out/two.txt" 2>&1
echo "2 ranks on 1 GPU with --backend cuda: exit $? ($(grep -m1 error "$out/two.txt"))"
mpirun -np 2 odeatlas run jobs/demo_duffing.toml --out $w/two2.h5 --backend cpu --progress-interval 0 >/dev/null 2>&1
echo "2 CPU ranks on the GPU machine: exit $?"
