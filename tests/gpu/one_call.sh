#!/bin/bash
# Everything the GPU-speed work measures, in one device call (machines are scarce: one start,
# each part under its own time limit, results packed into $OUT/results.tgz after every part),
# most wanted first (issue 41's remaining items):
#   ring_test many tiles in one kernel (--kernel-tiles) against one kernel a tile (test_gpu)
#   ring_costs what kernel tiles cost short work: the valve's whole process and the (4, 3)
#             slice at 4 + 4 periods in tiles of 4,096 and 65,536, --kernel-tiles 0 against 32
#   early_short km_campaign_sample with early stop at 256 + 1024 periods, one pair a tile: 32
#             tiles in one kernel (EARLY_TILE_PATH=1: against one kernel a tile on 2 workers;
#             the atlases come back)
#   crash_hunt the (4, 3) slice through kernel tiles CRASH_RUNS times (30), the whole output of any run that fails
#   early_ring the same at the paper's 2048 + 8192 periods, 32 tiles in one kernel
#   prv       the valve's kernel (bench) at the defaults and with each of the 2026-12-22 changes
#             set back (the step factor's power in double, every event watched, both), at 1
#             and 3 event probes (the default 0 here since 2026-12-22), and the variants' builds (VARIANTS: bin/odeatlas_mb*, e.g.
#             odeatlas_mb6_* with 6 blocks/SM); its whole process (3 runs)
#   test_gpu  the CUDA-vs-CPU suite
#   tangent   the variational kernels: km_dual_4_3 and km_campaign_sample (bench, kernel
#             times) at the defaults, with the step factor in double, and the variants whose
#             name holds "var" (another variational register budget); TANGENT_RUNS for others
#   ncu       FP64 pipe utilisation of km_single_frequency_filled and of km_dual_4_3's tangent kernel
#   bench     the benchmark table without FP64 counters (bench_run.sh), the valve, single
#             frequency, the model as equations and as a model file, CPU check of 8
#   campaign  the paper campaign's (4, 3) slice, shortened to 4 + 4 periods, in tiles of 4,096
#             against 65,536 (the job as written since 2026-12-22)
#   early     early stop at the paper's 2048-period transient on the demo campaign's problems
#             at the campaign's tolerance (sized to finish in a minute; the CPU's atlas of the
#             same job is in docs/validation.md's numbers)
#   then      models compiled at run time (runtime_models.sh), --workers 1 against 2, two ranks
#             sharing the GPU with one killed (ranks_one_gpu.sh), Nsight Compute's sections of
#             the valve's kernel, the warp model's check (warps).
# Every part writes its output as it goes (line-buffered filters, unbuffered Python), so a part
# cut by its limit, or a call cut by the device's, still leaves what it printed.
# usage: [PARTS="tangent bench ..."] [TANGENT_RUNS=...] tests/gpu/one_call.sh BUNDLE.tar.xz [VARIANTS.tar.xz]
#   (PARTS: only the parts named, in this script's order; TANGENT_RUNS: lines "EXE|--set K=V ..."
#   the tangent part runs instead of its own list, e.g. a variant at another tolerance)
#   (BUNDLE: bundle-runtime of build-cuda/odeatlas and test_gpu; VARIANTS: its folder's
#   bin/odeatlas_mb*, e.g. odeatlas_mbK built with -DODEATLAS_CUDA_MIN_BLOCKS=K)
set -u
B=$1
final=${OUT:-/tmp/out}
R=/tmp/one_call/r  # packed into $final/results.tgz: a call brings back at most 8 files
mkdir -p "$R" "$final"
here=$(dirname "$0")
export PYTHONUNBUFFERED=1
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
  echo "$name: started $(date +%T)" >>"$R/times.txt"
  "$@"
  echo "$name: exit $?, $(($(date +%s) - s)) s" >>"$R/times.txt"
  rm -f "$R"/*.tmp
  tar czf "$final/results.tgz" -C /tmp/one_call r
}
(nvidia-smi; lscpu | head -20) >"$R/machine.txt" 2>&1
. "$here/bundle_env.sh" "$B"
[ -z "${2:-}" ] || tar -xJf "$2" -C /tmp/odeatlas-bundle
export OUT=$R R
bench_rows() {  # exe, then bench arguments: the table's rows and the projection, as they come (FP64
  # counters: off by default since d79270a; d500e6d has none)
  local exe=$1
  shift
  "$exe" bench --backend cuda --check 0 --no-end-to-end "$@" 2>&1 | grep --line-buffered -v pmix |
    grep --line-buffered -E "^(km|prv)|projection|at the kernel|error"
}
tangent() {
  local jobs=(jobs/bench/km_dual_4_3.toml jobs/bench/km_campaign_sample.toml)
  if [ -n "${TANGENT_RUNS:-}" ]; then  # lines "EXE|--set K=V ...": those runs alone, one job a run
    while IFS='|' read -r exe sets; do
      [ -n "$exe" ] || continue
      for job in "${jobs[@]}"; do
        echo "== $exe $job $sets"
        bench_rows "$exe" "$job" $sets
      done
    done <<<"$TANGENT_RUNS"
    return
  fi
  echo "== HEAD, defaults"; bench_rows odeatlas "${jobs[@]}"
  echo "== HEAD, solver.double_precision_step_factor=1 (the step factor before 2026-12-22's afternoon)"
  bench_rows odeatlas "${jobs[@]}" --set solver.double_precision_step_factor=1
  for exe in $(cd "$(dirname "$(command -v odeatlas)")" && ls odeatlas_mb*var* 2>/dev/null); do
    for job in "${jobs[@]}"; do  # one job a run: an older build may refuse a newer job file
      echo "== $exe $job"; bench_rows "$exe" "$job"
    done
  done
}
export -f timed bench_rows tangent
# km_campaign_sample at the paper's 2048 + 8192 periods with early stop, in one tile (one tail):
# the scan's time x 153,110,610 / 281,088 problems / 8 GPUs is the campaign's with early stop.
# About 140 s of bulk expected (2026-12-22: 17 % of problems run all 10,240 periods) plus the
# slowest problem's serial run; the tile's debug line and the progress lines come as they happen.
ring_test() {  # many tiles in one kernel (--kernel-tiles) against one kernel a tile, bit for bit
  cd /tmp && GTEST_COLOR=no timeout 120 test_gpu --gtest_filter='CudaTileRing.*'
}
export -f ring_test
part ring_test bash -c ring_test >"$R/ring_test.txt" 2>&1
slice_4_3() {  # tile size, then run's arguments: the paper campaign's (4, 3) slice shortened to 4 + 4 periods
  local tile=$1
  shift
  echo "== the campaign's (4, 3) slice, 4 + 4 periods, tiles of $tile $*"
  timed timeout 60 odeatlas run jobs/km_paper_campaign.toml --out /tmp/campaign_$tile.h5 --backend cuda --progress-interval 0 \
    --set 'axes.0.values=[[4, 3]]' --set protocol.transient_periods=4 --set protocol.recorded_periods=4 \
    --set output.tile_size=$tile "$@" 2>&1 | grep --line-buffered -E "scan complete|wall|error"
  rm -f /tmp/campaign_$tile.h5*
}
export -f slice_4_3
ring_costs() {  # what kernel tiles cost short work: the valve's one tile, the (4, 3) slice at 4 + 4 periods
  for kt in 0 32; do
    for i in 1 2; do
      echo "== valve, --kernel-tiles $kt"
      timed odeatlas run jobs/bench/prv_grazing_k1.toml --out /tmp/prv_kt$kt.$i.h5 --backend cuda --progress-interval 0 \
        --kernel-tiles $kt --log-level debug 2>&1 | grep --line-buffered -E "computed in|wall|scan complete|error"
    done
    for tile in 4096 65536; do slice_4_3 $tile --kernel-tiles $kt; done
  done
}
export -f ring_costs
part ring_costs timeout 200 bash -c ring_costs >"$R/ring_costs.txt" 2>&1
early_sample() {  # label, then run's arguments: km_campaign_sample with early stop, one pair a tile
  local label=$1
  shift
  echo "== $label"
  timed odeatlas run jobs/bench/km_campaign_sample.toml --out "$R/early_$label.h5" --backend cuda --log-level debug \
    --progress-interval 30 --set protocol.early_stop=true --set output.tile_size=4608 \
    --set 'output.fields=["status","period","transient_length","accepted_steps","lyapunov"]' "$@" 2>&1 |
    grep --line-buffered -E "computed in|scan complete|progress|wall|error|warn"
}
export -f early_sample
early_short() {  # 256 + 1024 periods, 32 tiles in one kernel; EARLY_TILE_PATH=1: then one kernel a tile
  # (2 workers) too (2026-12-22: 4.4x slower, cut at 200 s)
  local short="--set protocol.transient_periods=256 --set protocol.recorded_periods=1024"
  timeout 200 bash -c "early_sample ring32_short --kernel-tiles 32 $short"
  [ "${EARLY_TILE_PATH:-0}" = 1 ] && timeout 200 bash -c "early_sample tile_short --kernel-tiles 0 $short"
  return 0
}
export -f early_short
part early_short bash -c early_short >"$R/early_short.txt" 2>&1
crash_hunt() {  # 2026-12-24: 2 of some 60 kernel-tile runs ended in a segfault (Open MPI's handler); keep their whole output
  local job=$(pwd)/jobs/km_paper_campaign.toml n rc
  for n in $(seq 1 ${CRASH_RUNS:-30}); do
    timeout 60 odeatlas run "$job" --out /tmp/crash.h5 --backend cuda --progress-interval 0 --set 'axes.0.values=[[4, 3]]' \
      --set protocol.transient_periods=4 --set protocol.recorded_periods=4 --set output.tile_size=$((n % 2 ? 4096 : 1024)) \
      --kernel-tiles $((32 << (n % 3))) >/tmp/crash_out.txt 2>&1
    rc=$?
    echo "run $n: exit $rc"
    [ $rc -eq 0 ] || cp /tmp/crash_out.txt "$R/crash_$n.txt"
    rm -f /tmp/crash.h5*
  done
}
export -f crash_hunt
part crash_hunt timeout 240 bash -c crash_hunt >"$R/crash_hunt.txt" 2>&1
early_ring() {  # the paper's 2048 + 8192 periods, 61 tiles (one pair each) in one kernel of 32
  early_sample ring32_paper --kernel-tiles 32 --set protocol.transient_periods=2048 --set protocol.recorded_periods=8192
}
export -f early_ring
part early_ring timeout 420 bash -c early_ring >"$R/early_ring.txt" 2>&1
prv() {
  local job=jobs/bench/prv_grazing_k1.toml
  echo "== HEAD, defaults (step factor in single, turn not watched, no probe: both events affine)"; bench_rows odeatlas $job
  echo "== solver.double_precision_step_factor=1"; bench_rows odeatlas $job --set solver.double_precision_step_factor=1
  echo "== solver.watch_all_events=1"; bench_rows odeatlas $job --set solver.watch_all_events=1
  echo "== both (the valve's path before 2026-12-22's afternoon)"
  bench_rows odeatlas $job --set solver.double_precision_step_factor=1 --set solver.watch_all_events=1
  for n in 1 3; do
    echo "== event_probes $n (default 0 here)"; bench_rows odeatlas $job --set solver.event_probes=$n
  done
  for exe in $(cd "$(dirname "$(command -v odeatlas)")" && ls odeatlas_mb* 2>/dev/null | grep -v var); do
    echo "== $exe defaults, then event_probes 0"; bench_rows "$exe" $job; bench_rows "$exe" $job --set solver.event_probes=0
  done
  echo "== HEAD again"; bench_rows odeatlas $job
  for i in 1 2 3; do
    timed odeatlas run $job --out /tmp/prv$i.h5 --backend cuda --progress-interval 0 \
      --log-level debug 2>&1 | grep --line-buffered -E "kernel|wall|scan complete|error"
  done
}
export -f prv
part prv timeout 90 bash -c prv >"$R/prv.txt" 2>&1
part test_gpu bash -c "cd /tmp && GTEST_COLOR=no timeout 60 test_gpu >'$R/test_gpu.txt' 2>&1"
part tangent timeout 200 bash -c tangent >"$R/tangent.txt" 2>&1
ncu_parts() {
  bash "$here/ncu_fp64.sh" "$B" odeatlas jobs/bench/km_single_frequency_filled.toml \
    --set protocol.transient_periods=16 --set protocol.recorded_periods=8
  local exe
  for exe in odeatlas ${NCU_VARIANTS:-}; do  # NCU_VARIANTS: variants' tangent kernels too (e.g. odeatlas_mb4_var4)
    bash "$here/ncu_fp64.sh" "$B" "$exe" jobs/bench/km_dual_4_3.toml \
      --set protocol.transient_periods=8 --set protocol.recorded_periods=4
  done
}
export -f ncu_parts
export here B
part ncu timeout 90 bash -c ncu_parts >/dev/null 2>&1
part bench env CHECK=8 timeout 100 bash "$here/bench_run.sh" "$B" jobs/bench/prv_grazing_k1.toml \
  jobs/bench/km_single_frequency_filled.toml jobs/bench/km_single_frequency.toml \
  jobs/bench/km_single_frequency_equations.toml jobs/bench/km_single_frequency_model_file.toml >"$R/bench_log.txt" 2>&1
campaign() {
  for tile in 4096 65536; do slice_4_3 $tile; done
}
export -f campaign
part campaign timeout 120 bash -c campaign >"$R/campaign.txt" 2>&1
early() {
  timed odeatlas run jobs/km_paper_campaign_small.toml --out "$R/early_2048.h5" --backend cuda --progress-interval 0 \
    --set solver.rtol=1e-10 --set solver.atol=1e-10 --set protocol.transient_periods=2048 \
    --set protocol.recorded_periods=32 --set protocol.early_stop=true \
    --set 'output.fields=["status","period","transient_length","accepted_steps","lyapunov"]' 2>&1 |
    grep --line-buffered -E "scan complete|wall|error"
}
export -f early
part early timeout 75 bash -c early >"$R/early.txt" 2>&1
part runtime timeout 120 bash "$here/runtime_models.sh" "$B" >"$R/runtime_models.txt" 2>&1
workers() {
  for w in 1 2; do
    timed timeout 20 odeatlas run jobs/km_dual_4_3_demo.toml --out /tmp/w$w.h5 --backend cuda --workers $w --kernel-tiles 0 --progress-interval 0
  done
  cp /tmp/w1.h5 /tmp/w2.h5 "$R/"  # compared here by tests/deploy/atlas_same.py (no h5py there)
}
part workers workers >>"$R/workers.txt" 2>&1
part ranks env OUT="$final" timeout 60 bash "$here/ranks_one_gpu.sh" "$B" >/dev/null 2>&1
part ncu_prv env KERNEL=PressureReliefValve DETAIL=1 timeout 40 bash "$here/ncu_fp64.sh" "$B" odeatlas \
  jobs/bench/prv_grazing_k1.toml >/dev/null 2>&1
# The warp model's check (issue 32): the shortened campaign sample with its step counts; the
# atlas comes back for tests/bench/warp_model.py, its run log for the tiles' measured times.
warps() {
  timed timeout 40 odeatlas run jobs/bench/km_campaign_warps.toml --out "$R/warps.h5" --backend cuda --progress-interval 0
  cp "$R/warps.h5.runlog" "$R/warps_runlog.txt"
}
part warps warps >>"$R/warps.txt" 2>&1
