#!/bin/bash
# Kill-and-resume soak: scans jobs/demo_duffing.toml (longer transient, 96-problem tiles) on 1-3
# MPI ranks, interrupts each scan 1-3 times (SIGKILL to one rank / all ranks / mpirun, SIGTERM to
# all), resumes it, and checks the atlas is bit for bit the uninterrupted one, that a second
# writer started meanwhile is refused (exit 2), that no dead run's lock is judged live, and that
# nothing (.creating-*, .lock) is left. Run by hand: tests/soak/kill_resume_soak.sh BIN [TRIALS]
# (env WORK, KEEP=1, SEED); CI does not run it. Its numbers are recorded in docs/atlas.md.
set -u

usage() {
  echo "usage: [WORK=DIR] [KEEP=1] [SEED=N] $0 ODEATLAS_BINARY [TRIALS (default 50)]" >&2
  echo "  WORK: folder for its files (default a new /tmp/odeatlas-soak.XXXXXX, removed at the end unless KEEP=1)" >&2
  echo "  SEED: bash RANDOM seed (default 1): the same seed draws the same ranks, interruptions and delays" >&2
  exit 2
}
[ $# -ge 1 ] && [ $# -le 2 ] || usage
[ -x "$1" ] || { echo "not an executable: $1" >&2; exit 2; }
BIN=$(readlink -f "$1")
TRIALS=${2:-50}
[[ $TRIALS =~ ^[0-9]+$ ]] || usage
SEED=${SEED:-1}
RANDOM=$SEED   # never read $RANDOM inside $(...): bash reseeds it in subshells

SCRIPT_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$SCRIPT_DIR/../.." && pwd)
DEMO=$REPO/jobs/demo_duffing.toml
[ -f "$DEMO" ] || { echo "no $DEMO" >&2; exit 2; }
PY=/usr/bin/python3

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1
export HDF5_USE_FILE_LOCKING=FALSE   # for the comparison's reads of files a killed run had open

MADE_WORK=0
if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK" || exit 2
else
  WORK=$(mktemp -d /tmp/odeatlas-soak.XXXXXX) || exit 2
  MADE_WORK=1
fi
WORK=$(cd "$WORK" && pwd)

# --- cleanup: every process this script started, and their descendants -------------------------
STARTED=()   # launchers (timeout) and every rank seen
kill_tree() {  # PID: SIGKILL it and its descendants, children first
  local c
  for c in $(pgrep -P "$1" 2>/dev/null); do kill_tree "$c"; done
  kill -9 "$1" 2>/dev/null
}
cleanup() {
  local p
  trap - EXIT INT TERM
  for p in "${STARTED[@]}"; do kill_tree "$p"; done
  wait 2>/dev/null
  if [ "$MADE_WORK" = 1 ] && [ "${KEEP:-0}" != 1 ]; then rm -rf "$WORK"; else echo "files kept in $WORK"; fi
}
trap cleanup EXIT
trap 'echo "interrupted" >&2; exit 130' INT TERM

# --- the job --------------------------------------------------------------------------------------
JOB=$WORK/job.toml
sed -e 's/^transient_periods = .*/transient_periods = 300/' -e 's/^tile_size = .*/tile_size = 96/' "$DEMO" >"$JOB"
grep -q '^transient_periods = 300$' "$JOB" && grep -q '^tile_size = 96$' "$JOB" ||
  { echo "could not set transient_periods/tile_size in $JOB" >&2; exit 2; }

# --- the comparison -------------------------------------------------------------------------------
SAME=$WORK/same.py
cat >"$SAME" <<'EOF'
import sys
import h5py
import numpy as np

def datasets(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj) if isinstance(obj, h5py.Dataset) else None)
    return out

def same(x, y):
    if x.shape != y.shape:
        return "shape %s vs %s" % (x.shape, y.shape)
    a, b = x[()], y[()]
    if isinstance(a, h5py.Empty) or isinstance(b, h5py.Empty):
        return None if repr(a) == repr(b) else "empty vs not"
    a, b = np.asarray(a), np.asarray(b)
    if x.dtype.kind in "fc":
        if a.dtype != b.dtype:
            return "dtype %s vs %s" % (a.dtype, b.dtype)
        ok = np.array_equal(np.ascontiguousarray(a).view(np.uint8), np.ascontiguousarray(b).view(np.uint8))
    elif x.dtype.kind == "O":
        ok = a.tolist() == b.tolist()
    else:
        try:
            ok = np.array_equal(a, b)
        except TypeError:
            ok = np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()
    return None if ok else "values differ"

with h5py.File(sys.argv[1], "r") as fa, h5py.File(sys.argv[2], "r") as fb:
    da, db = datasets(fa), datasets(fb)
    bad = ["only in %s: %s" % (sys.argv[1], n) for n in sorted(set(da) - set(db))]
    bad += ["only in %s: %s" % (sys.argv[2], n) for n in sorted(set(db) - set(da))]
    for n in sorted(set(da) & set(db)):
        why = same(da[n], db[n])
        if why:
            bad.append("%s: %s" % (n, why))
    for line in bad:
        print("  differs: " + line)
    sys.exit(1 if bad else 0)
EOF

# --- helpers --------------------------------------------------------------------------------------
now() { date +%s.%N; }
RAND=0
rand_below() { RAND=$((RANDOM % $1)); }            # sets RAND in this shell
rand_delay() {  # NP: sets DELAY, 0.05 s .. 60 % of what NP ranks on 2 cores need for the whole scan
  DELAY=$(awk -v r="$RANDOM" -v t="$REF" -v n="$1" 'BEGIN { t = 0.6 * t / (n < 2 ? 1 : 2); d = 0.05 + r / 32767.0 * (t - 0.05); printf "%.2f", d < 0.05 ? 0.05 : d }')
}
alive() {  # PID: running (not gone, not a zombie)
  local s
  [ -r "/proc/$1/stat" ] || return 1
  s=$(awk '{ sub(/.*\) /, ""); print $1 }' "/proc/$1/stat" 2>/dev/null)
  [ -n "$s" ] && [ "$s" != Z ]
}
ours() {  # OUT: PIDs of running processes of this binary writing OUT (started by this script)
  local d p
  for d in /proc/[0-9]*; do
    p=${d#/proc/}
    is_bin "$p" && alive "$p" && tr '\0' '\n' <"$d/cmdline" 2>/dev/null | grep -qxF -- "$1" && echo "$p"
  done
}
is_bin() { [ "$(readlink "/proc/$1/exe" 2>/dev/null)" = "$BIN" ]; }

LAUNCH=0    # the backgrounded timeout of the current segment
SEGLOG=""
start_scan() {  # NP OUT LOG: starts one scan segment in the background
  local np=$1 out=$2
  SEGLOG=$3
  if [ "$np" -eq 1 ]; then
    timeout 300 "$BIN" run "$JOB" --out "$out" --backend cpu --progress-interval 0 >"$SEGLOG" 2>&1 &
  else
    timeout 300 mpirun -n "$np" "$BIN" run "$JOB" --out "$out" --backend cpu --progress-interval 0 >"$SEGLOG" 2>&1 &
  fi
  LAUNCH=$!
  STARTED+=("$LAUNCH")
}

MAIN=0      # mpirun, or the binary for np = 1
RANKS=()
find_ranks() {  # NP: fills MAIN and RANKS for the current segment (waits up to 10 s for them); 1 if it ended
  local np=$1 t c
  MAIN=0; RANKS=()
  for ((t = 0; t < 200; t++)); do
    alive "$LAUNCH" || return 1
    if [ "$MAIN" = 0 ]; then
      for c in $(pgrep -P "$LAUNCH"); do MAIN=$c; done
    fi
    if [ "$MAIN" != 0 ]; then
      if [ "$np" -eq 1 ]; then
        is_bin "$MAIN" && { RANKS=("$MAIN"); STARTED+=("$MAIN"); return 0; }
      else
        RANKS=()
        for c in $(pgrep -P "$MAIN"); do is_bin "$c" && RANKS+=("$c"); done
        if [ "${#RANKS[@]}" -ge "$np" ] || { [ "${#RANKS[@]}" -gt 0 ] && [ "$t" -ge 100 ]; }; then
          STARTED+=("${RANKS[@]}")
          return 0
        fi
      fi
    fi
    sleep 0.05
  done
  [ "${#RANKS[@]}" -gt 0 ] && return 0
  alive "$LAUNCH" && return 0   # running, ranks not seen: interrupt what there is
  return 1
}

wait_gone() {  # SECONDS PID...: 0 when all are gone (reaped, not zombies) within the time
  local limit=$1 t p left
  shift
  for ((t = 0; t < limit * 20; t++)); do
    left=0
    for p in "$@"; do [ -e "/proc/$p" ] && left=1; done
    [ "$left" = 0 ] && return 0
    sleep 0.05
  done
  return 1
}

# --- the reference ---------------------------------------------------------------------------------
echo "odeatlas: $BIN"
echo "job:      $JOB (from $DEMO: transient_periods = 300, tile_size = 96)"
echo "work:     $WORK   seed: $SEED   trials: $TRIALS"
t0=$(now)
timeout 300 "$BIN" run "$JOB" --out "$WORK/ref.h5" --backend cpu --progress-interval 0 >"$WORK/ref.log" 2>&1
rc=$?
t1=$(now)
if [ "$rc" -ne 0 ]; then
  echo "the reference run failed (exit $rc):" >&2
  tail -20 "$WORK/ref.log" >&2
  exit 1
fi
REF=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
echo "reference: $REF s (np=1, uninterrupted)"
echo

# --- the trials ------------------------------------------------------------------------------------
N_KILL=0 N_TERM=0 N_EARLY=0 N_SAME=0 N_ATTEMPT=0 N_REFUSED=0 N_NOTATT=0 N_STALE=0 N_LEFT=0 N_FAILRUN=0
FAILED_TRIALS=()
KINDS_MPI=(kill-rank kill-all kill-mpirun term-all)
KINDS_ONE=(kill-rank term-all)

for ((i = 1; i <= TRIALS; i++)); do
  out=$WORK/t$i.h5
  rand_below 3; np=$((RAND + 1))
  rand_below 3; nint=$((RAND + 1))
  restart_flag=""
  ((i % 2 == 0)) && restart_flag="--restart"
  notes=()
  events=()
  seg=1
  start_scan "$np" "$out" "$WORK/t$i.seg$seg.log"

  # the concurrent writer: once the atlas or its lock exists (up to 5 s), while the scan runs
  for ((t = 0; t < 100; t++)); do
    { [ -e "$out" ] || [ -e "$out.lock" ] || ! alive "$LAUNCH"; } && break
    sleep 0.05
  done
  if alive "$LAUNCH"; then
    [ -e "$out" ] || [ -e "$out.lock" ] || notes+=("no atlas or lock after 5 s")
    timeout 300 "$BIN" run "$JOB" --out "$out" --backend cpu --progress-interval 0 $restart_flag >"$WORK/t$i.second.log" 2>&1
    crc=$?
    N_ATTEMPT=$((N_ATTEMPT + 1))
    if [ "$crc" -eq 2 ]; then
      concurrent="refused${restart_flag:+ ($restart_flag)}"
      N_REFUSED=$((N_REFUSED + 1))
    else
      first_alive=yes; alive "$LAUNCH" || first_alive=no
      concurrent="NOT REFUSED${restart_flag:+ ($restart_flag)}: exit $crc, first scan still running: $first_alive"
      FAILED_TRIALS+=("$i")
      notes+=("second writer: $(tail -3 "$WORK/t$i.second.log" | tr '\n' ' ')")
    fi
  else
    concurrent="not attempted (scan ended first)"
    N_NOTATT=$((N_NOTATT + 1))
  fi

  # interruptions, resumes, and the last run to the end
  done_int=0 n_done=-1 refusals=0 final_rc=""
  while :; do
    if ((done_int < nint)); then
      rand_delay "$np"
      sleep "$DELAY"
      if find_ranks "$np"; then
        if [ "$np" -eq 1 ]; then rand_below ${#KINDS_ONE[@]}; kind=${KINDS_ONE[$RAND]}
        else rand_below ${#KINDS_MPI[@]}; kind=${KINDS_MPI[$RAND]}; fi
        if [ "${#RANKS[@]}" -eq 0 ]; then   # no rank seen in 10 s: kill what runs
          kind=kill-mpirun
          [ "$MAIN" = 0 ] && MAIN=$LAUNCH
          notes+=("no rank seen after 10 s: killed PID $MAIN instead")
        fi
        case $kind in
          kill-rank) rand_below ${#RANKS[@]}; kill -9 "${RANKS[$RAND]}" 2>/dev/null; N_KILL=$((N_KILL + 1)) ;;
          kill-all) kill -9 "${RANKS[@]}" 2>/dev/null; N_KILL=$((N_KILL + 1)) ;;
          kill-mpirun) kill -9 "$MAIN" 2>/dev/null; N_KILL=$((N_KILL + 1)) ;;
          term-all) kill -TERM "${RANKS[@]}" 2>/dev/null; N_TERM=$((N_TERM + 1)) ;;
        esac
        done_int=$((done_int + 1))
        wait "$LAUNCH" 2>/dev/null   # (no "Killed" job notice)
        irc=$?
        ev="$kind@${DELAY}s(exit $irc)"
        if [ "$kind" = kill-mpirun ]; then   # its ranks are orphans now: kill them by their PIDs
          sleep 0.2
          RANKS+=($(ours "$out"))               # any rank that was spawned after they were listed
          [ "${#RANKS[@]}" -gt 0 ] && kill -9 "${RANKS[@]}" 2>/dev/null
        fi
        RANKS+=($(ours "$out"))
        if ! wait_gone 10 "${RANKS[@]}"; then
          kill -9 "${RANKS[@]}" 2>/dev/null
          wait_gone 10 "${RANKS[@]}" || notes+=("after $kind, ranks ${RANKS[*]} still present (zombies?)")
        fi
        [ "$kind" = term-all ] && [ "$irc" -ne 75 ] && ev+="[expected 75]"
        events+=("$ev")
        seg=$((seg + 1))
        start_scan "$np" "$out" "$WORK/t$i.seg$seg.log"
        continue
      fi
      events+=("ended-before-interruption@${DELAY}s")
      N_EARLY=$((N_EARLY + 1))
      n_done=$done_int
      done_int=$nint
    fi
    wait "$LAUNCH" 2>/dev/null   # (no "Killed" job notice)
    rc=$?
    [ "$rc" -eq 0 ] && { final_rc=0; break; }
    if [ "$rc" -eq 2 ] && grep -q "being written by another run\|which names no holder" "$SEGLOG"; then
      N_STALE=$((N_STALE + 1))
      refusals=$((refusals + 1))
      events+=("STALE-LOCK-REFUSED(seg $seg)")
      notes+=("segment $seg refused: $(grep -m1 "being written by another run\|which names no holder" "$SEGLOG")")
      if [ -e "$out.lock" ]; then
        holder=$(sed -n 's/^pid=//p' "$out.lock")
        state=gone; [ -n "$holder" ] && [ -e "/proc/$holder" ] && state=$(awk '{ sub(/.*\) /, ""); print $1 }' "/proc/$holder/stat" 2>/dev/null)
        notes+=("lock content: $(tr '\n' ' ' <"$out.lock"); holder PID $holder state: $state")
        rm -f "$out.lock"   # so that the trial can go on to the comparison
      fi
      FAILED_TRIALS+=("$i")
    else
      events+=("exit $rc(seg $seg)")
      notes+=("segment $seg exit $rc: $(tail -3 "$SEGLOG" | tr '\n' ' ')")
      N_FAILRUN=$((N_FAILRUN + 1))
      FAILED_TRIALS+=("$i")
    fi
    if ((seg >= nint + 5)); then final_rc=$rc; break; fi
    seg=$((seg + 1))
    start_scan "$np" "$out" "$WORK/t$i.seg$seg.log"
  done

  # the checks
  identical=no
  if [ "$final_rc" = 0 ] && [ -f "$out" ]; then
    if cmp_out=$("$PY" "$SAME" "$WORK/ref.h5" "$out" 2>&1); then
      identical=yes; N_SAME=$((N_SAME + 1))
    else
      notes+=("comparison: $(echo "$cmp_out" | head -5 | tr '\n' ' ')")
    fi
  fi
  [ "$identical" = yes ] || FAILED_TRIALS+=("$i")
  status_out=$("$BIN" status "$out" 2>&1)
  if ! grep -qF "state:      complete" <<<"$status_out"; then
    notes+=("status: $(grep -m1 '^state:' <<<"$status_out" || echo "$status_out" | tail -1)")
    FAILED_TRIALS+=("$i")
  fi
  left=()
  for f in "$out".creating-* "$out.lock" "$out".lock.stale.*; do [ -e "$f" ] && left+=("$(basename "$f")"); done
  if [ "${#left[@]}" -gt 0 ]; then
    N_LEFT=$((N_LEFT + ${#left[@]}))
    notes+=("left: ${left[*]}")
    FAILED_TRIALS+=("$i")
  fi

  [ "$n_done" -lt 0 ] && n_done=$done_int
  printf 'trial %3d  np=%d  interruptions=%d [%s]  concurrent: %s  identical: %s\n' \
    "$i" "$np" "$n_done" "${events[*]}" "$concurrent" "$identical"
  for n in "${notes[@]}"; do echo "           note: $n"; done
  [ "${KEEP:-0}" = 1 ] || rm -f "$out" "$out.runlog" "$WORK"/t$i.seg*.log "$WORK/t$i.second.log"
done

# --- the table -------------------------------------------------------------------------------------
failed=$(printf '%s\n' "${FAILED_TRIALS[@]}" | sort -nu | tr '\n' ' ')
echo
echo "| reference time (np=1) | $REF s |"
echo "|---|---|"
echo "| trials | $TRIALS |"
echo "| interruptions | $((N_KILL + N_TERM)) ($N_KILL SIGKILL, $N_TERM SIGTERM; $N_EARLY more planned after the scan had ended) |"
echo "| identical atlases | $N_SAME / $TRIALS |"
echo "| concurrent-writer attempts | $N_ATTEMPT ($N_NOTATT not attempted: the scan had ended) |"
echo "| refused (exit 2) | $N_REFUSED / $N_ATTEMPT |"
echo "| stale-lock refusals | $N_STALE |"
echo "| leftovers found | $N_LEFT |"
echo "| other failed runs | $N_FAILRUN |"
if [ "$N_SAME" -eq "$TRIALS" ] && [ "$N_REFUSED" -eq "$N_ATTEMPT" ] && [ "$N_STALE" -eq 0 ] && [ "$N_LEFT" -eq 0 ] &&
  [ "$N_FAILRUN" -eq 0 ] && [ -z "${failed// /}" ]; then
  echo "PASS"
  exit 0
fi
echo "FAIL (trials: ${failed:-none})"
exit 1
