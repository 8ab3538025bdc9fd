#!/bin/bash
# Everything the GPU-speed work measures, in one device call (machines are scarce: one start,
# each part under its own time limit, results packed into $OUT/results.tgz after every part),
# most wanted first: the benchmark table (bench_run.sh), PRV runs with phase timings (whole
# process), the CUDA-vs-CPU suite, models compiled at run time on the GPU (runtime_models.sh:
# NVRTC, the examples against the CPU, Keller-Miksis as equations), FP64 pipe utilisation of workload 2 (ncu), early stop at the
# paper's 2048-period transient and the fixed protocol on the campaign sample (2 members), the
# kernel times of the other builds in VARIANTS (bin/odeatlas_mb*, unpacked over the bundle:
# tuning_runs.sh; other register budgets, or a change to measure against the bundle's own
# build), --workers 1 against 2 (atlases identical), two ranks sharing the GPU with one killed and
# resumed (ranks_one_gpu.sh: $OUT/ranks.txt, $OUT/atlases.tgz), PRV with other event probe counts,
# Nsight Compute's sections of the PRV kernel, and the warp model's check (warps: the shortened
# campaign sample with step counts). The call's limit may cut the last parts:
# everything before them is packed.
# usage: [PARTS="bench prv ..."] tests/gpu/one_call.sh BUNDLE.tar.xz [VARIANTS.tar.xz]
#   (PARTS: only the parts named, in this script's order, for a call with little device time,
#   e.g. PARTS="bench prv tuning test_gpu")
#   (BUNDLE: bundle-runtime of build-cuda/odeatlas and test_gpu; VARIANTS: its folder's
#   bin/odeatlas_mb*, e.g. odeatlas_mbK built with -DODEATLAS_CUDA_MIN_BLOCKS=K)
set -u
B=$1
final=${OUT:-/tmp/out}
R=/tmp/one_call/r  # packed into $final/results.tgz: a call brings back at most 8 files
mkdir -p "$R" "$final"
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
  case " ${PARTS:-all} " in *" all "* | *" $name "*) ;; *) return 0 ;; esac
  "$@"
  echo "$name: exit $?, $(($(date +%s) - s)) s" >>"$R/times.txt"
  rm -f "$R"/*.tmp
  tar czf "$final/results.tgz" -C /tmp/one_call r
}
(nvidia-smi; lscpu | head -20) >"$R/machine.txt" 2>&1
. "$here/bundle_env.sh" "$B"
[ -z "${2:-}" ] || tar -xJf "$2" -C /tmp/odeatlas-bundle
export OUT=$R
part bench env CHECK=8 timeout 150 bash "$here/bench_run.sh" "$B" >"$R/bench_log.txt" 2>&1
prv() {
  for i in 1 2 3; do
    timed odeatlas run jobs/bench/prv_grazing_k1.toml --out /tmp/prv$i.h5 --backend cuda --progress-interval 0 \
      --log-level debug
  done
}
export -f timed prv
part prv timeout 25 bash -c prv >>"$R/prv_debug.txt" 2>&1
part test_gpu bash -c "cd /tmp && GTEST_COLOR=no timeout 60 test_gpu >'$R/test_gpu.txt' 2>&1"
part runtime timeout 150 bash "$here/runtime_models.sh" "$B" >"$R/runtime_models.txt" 2>&1
part ncu timeout 50 bash "$here/ncu_fp64.sh" "$B" odeatlas jobs/bench/km_dual_4_3.toml \
  --set protocol.transient_periods=8 --set protocol.recorded_periods=4 >/dev/null 2>&1
part early env RUNS=early timeout 110 bash "$here/early_stop_runs.sh" "$B" 2048 32 --set ensemble.count=2 >"$R/early_log.txt" 2>&1
part fixed env RUNS=fixed timeout 40 bash "$here/early_stop_runs.sh" "$B" 256 32 --set ensemble.count=2 >>"$R/early_log.txt" 2>&1
[ -z "${2:-}" ] || part tuning env SCHEDULES=queue timeout 90 bash "$here/tuning_runs.sh" "$B" >"$R/tuning_log.txt" 2>&1
workers() {
  for w in 1 2; do
    timed timeout 20 odeatlas run jobs/km_dual_4_3_demo.toml --out /tmp/w$w.h5 --backend cuda --workers $w --progress-interval 0
  done
  cp /tmp/w1.h5 /tmp/w2.h5 "$R/"  # compared here by tests/deploy/atlas_same.py (no h5py there)
}
part workers workers >>"$R/workers.txt" 2>&1
part ranks env OUT="$final" timeout 60 bash "$here/ranks_one_gpu.sh" "$B" >/dev/null 2>&1
probes() {
  for n in 0 3; do
    echo "== event_probes $n (default 1: the bench table)"
    odeatlas bench jobs/bench/prv_grazing_k1.toml --backend cuda --check 8 --no-end-to-end --set solver.event_probes=$n
  done
}
export -f probes
part probes timeout 25 bash -c probes >"$R/probes.txt" 2>&1
part ncu_prv env KERNEL=PressureReliefValve DETAIL=1 timeout 40 bash "$here/ncu_fp64.sh" "$B" odeatlas \
  jobs/bench/prv_grazing_k1.toml >/dev/null 2>&1
# The warp model's check (issue 32): the shortened campaign sample with its step counts; the
# atlas comes back for tests/bench/warp_model.py, its run log for the tiles' measured times.
warps() {
  timed timeout 40 odeatlas run jobs/bench/km_campaign_warps.toml --out "$R/warps.h5" --backend cuda --progress-interval 0
  cp "$R/warps.h5.runlog" "$R/warps_runlog.txt"
}
part warps warps >>"$R/warps.txt" 2>&1
