#!/bin/bash
# The multi-GPU issue's runs, one rank per GPU on a machine of several: strong scaling over 1, 2,
# 4, 8 GPUs on the km_dual_4_3 benchmark and on the campaign sample, weak scaling on km_dual_4_3
# (512 x 512 amplitudes per GPU), then one rank killed with SIGKILL mid-run and the scan resumed
# on all GPUs, its atlas compared with the uninterrupted run's (tests/lib/atlas_same.sh, h5diff:
# no h5py there). $OUT/scaling.txt: a line per run (GPUs, problems, wall time of the whole
# mpirun, problems/s, per GPU, efficiency against one GPU, the scan's load line: tile compute per
# rank, balance = mean/max); $OUT/multi_gpu_log.txt: every run's summary and `status --ranks`.
# Tiles: TILE/N problems on N GPUs (TILE 65536 by default: 4 tiles a GPU, two a worker, on
# both jobs), so each GPU sees the same tile structure and strong scaling shrinks its fill.
# usage: [BACKEND=cpu] [TILE=N] [RUN_LIMIT=150] [SMALL_DUAL=... SMALL_SAMPLE=... WEAK=512] \
#          tests/gpu/multi_gpu_runs.sh BUNDLE.tar.xz|- [MAX_GPUS]
#   (BUNDLE -: the odeatlas on PATH; BACKEND=cpu, SMALL_* ("--set K=V ..." for each job: fewer
#   problems and periods) and WEAK (amplitudes per GPU): the same sequence on CPU ranks, as
#   tests/gpu/test_multi_gpu_runs_on_cpu.sh runs it in CI (its settings: 20 s on two cores);
#   WORK: the folder for the atlases and run output (default: a new one under /tmp, so that two
#   runs on one machine, e.g. two builds' test suites, never share files)
set -u
here=$(dirname "$0")
if [ "$1" = - ]; then out=${OUT:-/tmp/out}; mkdir -p "$out"; else . "$here/bundle_env.sh"; fi
. "$here/../lib/wait_for_tiles.sh"
work=${WORK:-$(mktemp -d /tmp/multi_gpu_runs.XXXXXX)}
gpus=$(nvidia-smi -L 2>/dev/null | grep -c '^GPU')
max=${2:-$gpus}
backend=${BACKEND:-cuda}
log=$out/multi_gpu_log.txt
table=$out/scaling.txt
counts=()
for n in 1 2 4 8; do [ "$n" -le "$max" ] && counts+=("$n"); done
tile=${TILE:-65536}
limit=${RUN_LIMIT:-150}  # seconds a run may take before it is stopped (a FAILED row)
weak=${WEAK:-512}
read -r -a small_dual <<<"${SMALL_DUAL:-}"
read -r -a small_sample <<<"${SMALL_SAMPLE:-}"
dual=(jobs/bench/km_dual_4_3.toml "${small_dual[@]}")
sample=(jobs/bench/km_campaign_sample.toml "${small_sample[@]}")
printf "%-10s %-6s %4s %10s %9s %12s %12s %6s  %s\n" scaling job gpus problems wall_s problems/s per_gpu eff load >>"$table"

run() {  # kind, name, ranks, atlas, job and --set arguments: one timed mpirun, a line in the table
  local kind=$1 name=$2 n=$3 atlas=$4 s e
  shift 4
  rm -f "$atlas" "$atlas.runlog"
  s=$(date +%s.%N)
  timeout "$limit" mpirun -np "$n" odeatlas run "$@" --out "$atlas" --backend "$backend" --progress-interval 0 >"$work/mg_run.txt" 2>&1
  e=$(date +%s.%N)
  { echo "== $kind $name on $n: $*"; grep -E "scan (complete|FAILED|interrupted)|load:|error" "$work"/mg_run.txt
    odeatlas status --ranks "$atlas"; } >>"$log" 2>&1
  python3 - "$kind" "$name" "$n" "$s" "$e" "$work"/mg_run.txt "$table" <<'PY'
import re, sys
kind, name, n, s, e, run, table = sys.argv[1:]
n, wall = int(n), float(e) - float(s)
text = open(run).read()
m = re.search(r"\((\d+) problems\)", text)
problems = int(m.group(1)) if m else 0
load = re.search(r"load: (.*)", text)
rate = problems / wall
if problems == 0:  # failed: its log says why
    open(table, "a").write(f"{kind:<10} {name:<6} {n:>4} FAILED (see multi_gpu_log.txt)\n")
    sys.exit()
rows = [l.split() for l in open(table).read().splitlines()[1:]]
base = [r for r in rows if r[0] == kind and r[1] == name and r[2] == "1" and r[3] != "FAILED"]
if not base:
    eff = 1.0
elif kind == "strong":
    eff = rate / (n * float(base[0][5]))
else:  # weak: the same problems per GPU, ideally the same wall time
    eff = float(base[0][4]) / wall
with open(table, "a") as t:
    t.write(f"{kind:<10} {name:<6} {n:>4} {problems:>10} {wall:>9.2f} {rate:>12.4g} {rate / n:>12.4g} {eff:>6.3f}  "
            f"{load.group(1) if load else '-'}\n")
PY
}

tiles() { echo --set output.tile_size=$((tile / $1)); }
for n in "${counts[@]}"; do run strong dual "$n" "$work"/mg_dual_$n.h5 "${dual[@]}" $(tiles "$n"); done
for n in "${counts[@]}"; do run strong sample "$n" "$work"/mg_sample_$n.h5 "${sample[@]}" $(tiles "$n"); done
for n in "${counts[@]}"; do
  run weak dual "$n" "$work"/mg_weak_$n.h5 "${dual[@]}" --set "axes.1.linspace=[0.0, 5.0, $((weak * n))]" \
    --set "axes.0.linspace=[0.0, 5.0, $weak]" --set output.tile_size=$((weak * weak / 4))
done

# SIGKILL of one rank once N of the 4 N tiles are written, then the resume on all N GPUs.
n=${counts[-1]}
atlas="$work"/mg_killed.h5
rm -f "$atlas" "$atlas.runlog"
echo "== $n ranks, one killed once $n tiles are done" >>"$log"
timeout "$limit" mpirun -np "$n" odeatlas run "${dual[@]}" $(tiles "$n") --out "$atlas" --backend "$backend" --progress-interval 0 >>"$log" 2>&1 &
launcher=$!
wait_for_tiles odeatlas "$atlas" "$n" "$launcher" || echo "the run ended (or stalled) before $n tiles" >>"$log"
victim=$(pgrep -f "^(\S*/)?odeatlas run ${dual[0]} .*--out $atlas" | tail -1)
echo "killing rank process $victim" >>"$log"
kill -9 "$victim"
wait "$launcher"
echo "launcher exit $?" >>"$log"
# mpirun can end before its other ranks do (they stop on its SIGTERM, or the stop watchdog ends
# them within seconds): the resume would be refused while one still holds the atlas's lock.
for _ in $(seq 300); do pgrep -f "^(\S*/)?odeatlas run ${dual[0]} .*--out $atlas" >/dev/null || break; sleep 0.1; done
odeatlas status "$atlas" >>"$log" 2>&1
echo "killed one of $n ranks with $(odeatlas status "$atlas" 2>&1 | awk '/^tiles:/{print $2 " of " $4}') tiles done" |
  tee -a "$log" >>"$table"
s=$(date +%s)
timeout "$limit" mpirun -np "$n" odeatlas run "${dual[@]}" $(tiles "$n") --out "$atlas" --backend "$backend" --progress-interval 0 >>"$log" 2>&1
echo "resume on $n: exit $?, $(($(date +%s) - s)) s" >>"$log"
odeatlas status --ranks "$atlas" >>"$log" 2>&1
echo "killed and resumed on $n against uninterrupted: $(bash "$here/../lib/atlas_same.sh" "$atlas" "$work"/mg_dual_$n.h5 2>&1)" |
  tee -a "$log" >>"$table"
