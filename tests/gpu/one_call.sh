#!/bin/bash
# Everything the GPU-speed work measures, in one device call (machines are scarce: one start,
# each part under its own time limit, results packed into $OUT/results.tgz after every part):
# the CUDA-vs-CPU suite, early stop at the paper's 2048-period transient and the fixed protocol
# on the campaign sample (2 members), the benchmark table, FP64 pipe utilisation of workload 2
# (ncu), a PRV run with phase timings, and --workers 1 against 2 (atlases identical).
# usage: tests/gpu/one_call.sh BUNDLE.tar.xz   (a bundle of build-cuda/odeatlas and test_gpu)
set -u
B=$1
final=${OUT:-/tmp/out}
R=$final/r
mkdir -p "$R"
here=$(dirname "$0")
timed() {
  local s=$(date +%s.%N)
  "$@"
  local rc=$?
  echo "wall $(python3 -c "print(round($(date +%s.%N) - $s, 3))") s, exit $rc: ${*: -6}"
}
part() {  # name, then the command: timed, logged in times.txt, results packed
  local name=$1 s=$(date +%s)
  shift
  "$@"
  echo "$name: exit $?, $(($(date +%s) - s)) s" >>"$R/times.txt"
  rm -f "$R"/*.tmp
  tar czf "$final/results.tgz" -C "$final" r
}
(nvidia-smi; lscpu | head -20) >"$R/machine.txt" 2>&1
. "$here/bundle_env.sh" "$B"
export OUT=$R
part test_gpu bash -c "cd /tmp && GTEST_COLOR=no timeout 60 test_gpu >'$R/test_gpu.txt' 2>&1"
part early env RUNS=early timeout 120 bash "$here/early_stop_runs.sh" "$B" 2048 32 --set ensemble.count=2 >"$R/early_log.txt" 2>&1
part fixed env RUNS=fixed timeout 40 bash "$here/early_stop_runs.sh" "$B" 256 32 --set ensemble.count=2 >>"$R/early_log.txt" 2>&1
part bench env CHECK=8 timeout 150 bash "$here/bench_run.sh" "$B" >"$R/bench_log.txt" 2>&1
part ncu timeout 60 bash "$here/ncu_fp64.sh" "$B" odeatlas jobs/bench/km_dual_4_3.toml \
  --set protocol.transient_periods=8 --set protocol.recorded_periods=4 >/dev/null 2>&1
part prv timed timeout 20 odeatlas run jobs/bench/prv_grazing_k1.toml --out /tmp/prv.h5 --backend cuda \
  --progress-interval 0 --log-level debug >>"$R/prv_debug.txt" 2>&1
workers() {
  for w in 1 2; do
    timed timeout 20 odeatlas run jobs/km_dual_4_3_demo.toml --out /tmp/w$w.h5 --backend cuda --workers $w --progress-interval 0
  done
  python3 tests/deploy/atlas_same.py /tmp/w1.h5 /tmp/w2.h5
}
part workers workers >>"$R/workers.txt" 2>&1
