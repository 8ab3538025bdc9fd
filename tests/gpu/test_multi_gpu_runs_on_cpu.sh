#!/bin/bash
# tests/gpu/multi_gpu_runs.sh on two CPU ranks with small jobs (the sequence a multi-GPU call
# runs, so that it works when such a machine is lent): every scaling run completes, the killed
# run stopped mid-scan, and its resumed atlas equals the uninterrupted one.
# usage: test_multi_gpu_runs_on_cpu.sh ODEATLAS
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
export PATH=$(cd "$(dirname "$1")" && pwd):$PATH
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1
export OUT=$(mktemp -d) WORK=$(mktemp -d) BACKEND=cpu TILE=256 WEAK=32 RUN_LIMIT=120
trap 'rm -rf "$OUT" "$WORK"' EXIT
export SMALL_DUAL="--set protocol.transient_periods=2 --set protocol.recorded_periods=2 --set axes.0.linspace=[0.0,5.0,32] --set axes.1.linspace=[0.0,5.0,64]"
export SMALL_SAMPLE="--set protocol.transient_periods=1 --set protocol.recorded_periods=1 --set ensemble.count=1 --set axes.1.linspace=[0.0,5.0,8] --set axes.2.linspace=[0.0,5.0,8]"
cd "$here/../.."
bash tests/gpu/multi_gpu_runs.sh - 2
table=$OUT/scaling.txt
cat "$table"
fail() { echo "FAIL: $*"; exit 1; }
[ "$(grep -cE '^(strong|weak) ' "$table")" -eq 6 ] || fail "expected 6 scaling rows"
! grep -q FAILED "$table" || fail "a scaling run failed"
for kind in "strong +dual" "strong +sample" "weak +dual"; do
  grep -qE "^$kind +2 .*2 rank\(s\), tile compute per rank min .* \(balance [01]\.[0-9]+ = mean/max\)" "$table" ||
    fail "no load line for $kind on 2 ranks"
done
done_at_kill=$(awk '/^killed one of 2 ranks with/{print $7}' "$table")
[ -n "$done_at_kill" ] && [ "$done_at_kill" -lt 16 ] || fail "the rank was not killed mid-scan ($done_at_kill of 16 tiles done)"
grep -q "^killed and resumed on 2 against uninterrupted: same:" "$table" || fail "the resumed atlas differs"
echo "multi_gpu_runs.sh on CPU ranks: ok"
