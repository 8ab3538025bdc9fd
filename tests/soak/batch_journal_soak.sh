#!/bin/bash
# Batch-addition soak (issue 42): runs jobs/examples/prv_refined.toml (3 levels, 28 batches) and
# kills it (ODEATLAS_FAULT_KILL_AT, src/atlas/atlas_journal.hpp) at TRIALS durable steps drawn at
# random from all of its batches' additions; after each kill `odeatlas status` must roll the
# unfinished addition back, the atlas must read, and the resumed run must be the uninterrupted
# atlas bit for bit (tile provenance aside). The test suite runs 24 such trials at fixed steps
# (tests/cli/test_refine.py); this draws more. Run by hand: tests/soak/batch_journal_soak.sh BIN
# [TRIALS (default 200)] (env WORK, KEEP=1, SEED).
set -u
[ $# -ge 1 ] && [ $# -le 2 ] || { echo "usage: [WORK=DIR] [KEEP=1] [SEED=N] $0 ODEATLAS_BINARY [TRIALS]" >&2; exit 2; }
[ -x "$1" ] || { echo "not an executable: $1" >&2; exit 2; }
BIN=$(readlink -f "$1")
TRIALS=${2:-200}
RANDOM=${SEED:-1}
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
JOB=$REPO/jobs/examples/prv_refined.toml
WORK=${WORK:-$(mktemp -d /tmp/odeatlas-journal-soak.XXXXXX)}
mkdir -p "$WORK"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run() { "$BIN" run "$JOB" --out "$1" --backend cpu --progress-interval 0 --log-level warn; }

whole=$WORK/whole.h5
rm -f "$whole" "$whole".*
run "$whole" || { echo "the uninterrupted run failed" >&2; exit 1; }
# The run's durable steps: count them with a kill beyond the last (the run then completes).
steps=$("$BIN" run "$JOB" --out "$WORK/count.h5" --backend cpu --progress-interval 0 --log-level debug 2>&1 |
  grep -c "written in place")
echo "uninterrupted: $whole ($steps batches added)"
failed=0 killed=0
for trial in $(seq 1 "$TRIALS"); do
  step=$(( (RANDOM * 32768 + RANDOM) % (steps * 60) + 1 ))  # some 40-60 durable steps a batch: some draws finish
  atlas=$WORK/trial.h5
  rm -f "$atlas" "$atlas".*
  ODEATLAS_FAULT_KILL_AT=$step run "$atlas" 2>/dev/null
  rc=$?
  if [ $rc -eq 137 ]; then
    killed=$((killed + 1))
    "$BIN" status "$atlas" >/dev/null 2>&1 || { echo "trial $trial (step $step): status failed after the kill" >&2; failed=$((failed + 1)); continue; }
    [ -e "$atlas.journal" ] && { echo "trial $trial (step $step): the journal is still there" >&2; failed=$((failed + 1)); continue; }
    run "$atlas" || { echo "trial $trial (step $step): the resume failed" >&2; failed=$((failed + 1)); continue; }
  elif [ $rc -ne 0 ]; then
    echo "trial $trial (step $step): exit $rc" >&2; failed=$((failed + 1)); continue
  fi
  /usr/bin/python3 - "$whole" "$atlas" <<'EOF' || { echo "trial $trial (step $step): the atlas differs" >&2; failed=$((failed + 1)); }
import sys, h5py, numpy as np
def collect(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) and not n.split("/")[-1].startswith(("tile_build", "tile_host", "tile_backend")) else None)
    return out
a, b = (collect(h5py.File(p)) for p in sys.argv[1:3])
sys.exit(0 if sorted(a) == sorted(b) and all(np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f") for k in a) else 1)
EOF
done
echo "$TRIALS trials, $killed killed inside a batch's addition, $failed failed"
[ "${KEEP:-0}" = 1 ] || rm -rf "$WORK"
[ $failed -eq 0 ]
