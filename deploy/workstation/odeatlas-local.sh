#!/bin/bash
# An odeatlas scan on a workstation: one MPI rank per GPU (each rank takes the GPU of its
# node-local rank), or CPU ranks. Ctrl-C stops it cleanly (the ranks finish writing, exit 75);
# the same command again resumes the atlas.
#
#   deploy/workstation/odeatlas-local.sh JOB.toml ATLAS.h5 [odeatlas run options, e.g. --set k=v]
#
# Environment: RANKS (default: the number of GPUs, or 1 without GPUs), BACKEND (default auto:
# GPUs when there are any, else the CPU, whose cores the ranks share), ODEATLAS (default: the
# odeatlas on PATH, else the installed one beside this script, else the source tree's
# build/odeatlas), MPIRUN (default mpirun).
set -uo pipefail
if [ $# -lt 2 ]; then
  echo "usage: odeatlas-local.sh JOB.toml ATLAS.h5 [odeatlas run options]" >&2
  exit 2
fi
job=$1 atlas=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
odeatlas=${ODEATLAS:-}
for candidate in "$(command -v odeatlas || true)" "$here/../../../../bin/odeatlas" "$here/../../build/odeatlas"; do
  [ -z "$odeatlas" ] && [ -n "$candidate" ] && [ -x "$candidate" ] && odeatlas=$candidate  # PATH, installed, source tree
done
[ -x "$odeatlas" ] || { echo "odeatlas-local.sh: no odeatlas binary (set ODEATLAS)" >&2; exit 2; }
gpus=$(nvidia-smi -L 2>/dev/null | grep -c '^GPU' || true)
if [ -n "${CUDA_VISIBLE_DEVICES+set}" ]; then  # the GPUs the ranks will see
  gpus=$(echo "$CUDA_VISIBLE_DEVICES" | tr ',' '\n' | grep -c . || true)
fi
backend=${BACKEND:-auto}
ranks=${RANKS:-$([ "${gpus:-0}" -gt 0 ] && [ "$backend" != cpu ] && echo "$gpus" || echo 1)}
[[ $ranks =~ ^[1-9][0-9]*$ ]] || { echo "odeatlas-local.sh: RANKS must be a positive integer, not '$ranks'" >&2; exit 2; }
mpi_env=()
[ "$(id -u)" = 0 ] && mpi_env=(-x OMPI_ALLOW_RUN_AS_ROOT=1 -x OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

echo "odeatlas-local: $job -> $atlas with $ranks rank(s), backend $backend ($gpus GPU(s) seen); Ctrl-C stops, rerun resumes"
if [ "$ranks" = 1 ]; then
  "$odeatlas" run "$job" --out "$atlas" --backend "$backend" "$@"  # a plain process: no MPI launcher needed
  rc=$?
else
  # mpirun in a session of its own, so that Ctrl-C reaches only this script, which asks the
  # ranks to stop through mpirun (it forwards SIGUSR1): mpirun itself would abort on SIGINT.
  # --oversubscribe: CPU ranks may outnumber cores; --bind-to none: each rank runs its own threads.
  setsid "${MPIRUN:-mpirun}" -np "$ranks" --oversubscribe --bind-to none ${mpi_env[@]+"${mpi_env[@]}"} \
    "$odeatlas" run "$job" --out "$atlas" --backend "$backend" "$@" &
  pid=$!
  stopping=0
  trap 'stopping=1; echo "odeatlas-local: stopping (the ranks finish writing)"; kill -USR1 $pid 2>/dev/null' INT TERM
  while kill -0 "$pid" 2>/dev/null; do  # wait returns early when the trap runs
    wait "$pid"
  done
  wait "$pid"  # mpirun's own exit status, also when it ended while the trap ran
  rc=$?
  # After a stop request mpirun may exit 1 although every rank stopped cleanly (75): judge by
  # the atlas, not by mpirun's code.
  if [ "$stopping" = 1 ] && [ "$rc" -ne 0 ] && [ "$rc" -ne 75 ] && "$odeatlas" status "$atlas" >/dev/null 2>&1; then rc=75; fi
fi
case $rc in
  0) echo "odeatlas-local: $atlas is complete" ;;
  75) echo "odeatlas-local: stopped; run the same command again to resume $atlas" ;;
  *) echo "odeatlas-local: failed (exit $rc)" ;;
esac
exit $rc
