#!/bin/bash
# The shipped SLURM batch script on a real one-node SLURM cluster (tests/deploy/slurm_cluster.sh):
# a scan cut mid-way by the job's warning signal is requeued by the script, resumes, and ends
# with an atlas identical to an uninterrupted run; a two-link chain over one atlas does the same
# without requeueing. Exit 77 (skipped) where SLURM is not installed.
# usage: test_slurm.sh PATH/TO/odeatlas
set -euo pipefail
bin=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(mktemp -d /tmp/odeatlas-slurm-test.XXXXXX)
cp "$bin" "$work/odeatlas"  # a stable copy: the build tree may change while jobs wait
cleanup() { bash "$here/slurm_cluster.sh" down || true; rm -rf "$work"; }
set +e; bash "$here/slurm_cluster.sh" up; rc=$?; set -e
if [ $rc = 77 ]; then exit 77; fi
[ $rc = 0 ] || { echo "FAIL: could not bring SLURM up"; cleanup; exit 1; }
trap cleanup EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
job=$root/tests/scan/long_job.toml
sets="--set protocol.transient_periods=3000"

"$work/odeatlas" run "$job" --out "$work/reference.h5" $sets --backend cpu --log-level warn

. "$root/tests/lib/wait_for_tiles.sh"
# Waits until ATLAS has some (3) but not all tiles done.
wait_partial() { wait_for_tiles "$work/odeatlas" "$1" 3 || { echo "FAIL: $1 never got partly done"; exit 1; }; }

echo "== requeue: the warning signal mid-scan, then the script requeues and the job resumes"
atlas=$work/requeue.h5
id=$(sbatch --parsable --ntasks-per-node=2 --output="$work/requeue.log" \
  --export=ALL,JOB="$job",ATLAS="$atlas",ODEATLAS="$work/odeatlas",BACKEND=cpu,SETS="$sets" \
  "$root/deploy/slurm/odeatlas-scan.sbatch")
wait_partial "$atlas"
scancel --signal=USR1 --batch "$id"   # what --signal=B:USR1@... delivers before the time limit
state=$(bash "$here/slurm_cluster.sh" wait "$id" 240)
cat "$work/requeue.log"
[ "$state" = COMPLETED ] || { echo "FAIL: job $id ended $state"; exit 1; }
grep -q "requeueing" "$work/requeue.log" || { echo "FAIL: the script did not requeue"; exit 1; }
grep -q "restart 1\] atlas complete" "$work/requeue.log" || { echo "FAIL: the requeued run did not finish the atlas"; exit 1; }
grep -q "resuming" "$work/requeue.log" || { echo "FAIL: the requeued run did not resume"; exit 1; }
/usr/bin/python3 "$here/atlas_same.py" "$work/reference.h5" "$atlas"

echo "== chain: two dependent links over one atlas; the first is stopped, the second finishes"
atlas=$work/chain.h5
ids=$(JOB="$job" ATLAS="$atlas" ODEATLAS="$work/odeatlas" BACKEND=cpu SETS="$sets" \
  "$root/deploy/slurm/odeatlas-chain.sh" 2 --ntasks-per-node=2 --output="$work/chain-%j.log")
first=$(echo "$ids" | head -1); second=$(echo "$ids" | tail -1)
wait_partial "$atlas"
scancel --signal=USR1 --batch "$first"
state1=$(bash "$here/slurm_cluster.sh" wait "$first" 120)
state2=$(bash "$here/slurm_cluster.sh" wait "$second" 240)
cat "$work"/chain-*.log
[ "$state1" = FAILED ] || { echo "FAIL: the stopped first link ended $state1 (expected FAILED: exit 75)"; exit 1; }
[ "$state2" = COMPLETED ] || { echo "FAIL: the second link ended $state2"; exit 1; }
grep -q "requeueing" "$work"/chain-*.log && { echo "FAIL: a chain link requeued itself"; exit 1; }
/usr/bin/python3 "$here/atlas_same.py" "$work/reference.h5" "$atlas"

echo "== bad input: a failed scan is not requeued"
id=$(sbatch --parsable --output="$work/bad.log" \
  --export=ALL,JOB="$work/missing.toml",ATLAS="$work/bad.h5",ODEATLAS="$work/odeatlas",BACKEND=cpu \
  "$root/deploy/slurm/odeatlas-scan.sbatch")
state=$(bash "$here/slurm_cluster.sh" wait "$id" 60)
[ "$state" = FAILED ] || { echo "FAIL: a bad job ended $state"; exit 1; }
grep -q "not requeued" "$work/bad.log" || { echo "FAIL: no 'not requeued' message"; cat "$work/bad.log"; exit 1; }
echo "slurm: ok"
