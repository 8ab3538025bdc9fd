#!/bin/bash
# The CPU backend on a GPU machine's cores: per-core rate against Boost.odeint's Cash-Karp 5(4)
# (tests/bench/boost_odeint_km.cpp, in the bundle as bench_boost_odeint) and the scaling of
# `odeatlas bench --backend cpu` over 1, 4 and 16 threads on a sample of workload 1.
# usage: tests/gpu/cpu_scaling.sh BUNDLE.tar.xz [PROBLEMS]
set -u
. "$(dirname "$0")/bundle_env.sh"
n=${2:-1024}
cores=$(nproc)
bench_boost_odeint 64 40 3 2>&1 | tee "$out/boost.txt"
for t in 1 4 16; do
  [ "$t" -le "$cores" ] || break
  echo "== $t threads" | tee -a "$out/cpu_scaling.txt"
  OMP_NUM_THREADS=$t odeatlas bench jobs/bench/km_single_frequency.toml --backend cpu --no-end-to-end \
    --set "axes.0.logspace=[-1.2293641268503577,0.4696058774856612,$n]" --set protocol.transient_periods=32 \
    --set protocol.recorded_periods=8 2>&1 | grep -E "^km" | tee -a "$out/cpu_scaling.txt"
done
