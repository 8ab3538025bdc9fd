#!/bin/bash
# One odeatlas scan as a SLURM batch job: one MPI rank per GPU, warned before the time limit,
# and requeued (resuming the same atlas) until the atlas is complete.
#
#   sbatch --export=ALL,JOB=jobs/km_paper_campaign.toml,ATLAS=/scratch/$USER/km.h5 \
#          --nodes=2 --ntasks-per-node=4 --gpus-per-node=4 --time=12:00:00 \
#          deploy/slurm/odeatlas-scan.sbatch
#
# Everything else is a variable below (environment overrides) or an sbatch option; the body
# needs no edits. docs/deploy.md explains each choice.
#SBATCH --job-name=odeatlas
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=1
#SBATCH --time=01:00:00
#SBATCH --signal=B:USR1@300
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=odeatlas-%x-%j.log

JOB=${JOB:?set JOB to the job file (sbatch --export=ALL,JOB=...,ATLAS=...)}
ATLAS=${ATLAS:?set ATLAS to the atlas path (on a filesystem all nodes share)}
SETS=${SETS:-}                        # extra arguments, e.g. "--set protocol.recorded_periods=64"
BACKEND=${BACKEND:-auto}              # auto: a GPU per rank when there are GPUs, else the CPU
ODEATLAS=${ODEATLAS:-odeatlas}        # the binary (e.g. after `module load odeatlas`)
LAUNCHER=${LAUNCHER:-srun}            # srun (PMIx) or mpirun (Open MPI inside the allocation)
REQUEUE=${REQUEUE:-1}                 # 1: requeue this job when the scan was interrupted
MAX_RESTARTS=${MAX_RESTARTS:-50}      # give up after this many requeues

say() { echo "[odeatlas-scan $(date +%FT%T) job ${SLURM_JOB_ID:-?} restart ${SLURM_RESTART_COUNT:-0}] $*"; }

case $LAUNCHER in
  srun) launch=(srun --mpi=pmix --kill-on-bad-exit=1) ;;
  mpirun) launch=(mpirun) ;;
  *) say "LAUNCHER must be srun or mpirun, not '$LAUNCHER'"; exit 2 ;;
esac

# The warning (--signal=B:USR1@...) reaches only this shell: pass it on to the ranks, which stop
# handing out tiles, finish writing, and exit 75.
warned=0
forward() {
  warned=1
  say "time limit near: asking the ranks to stop"
  if [ "$LAUNCHER" = srun ]; then scancel --signal=USR1 "$SLURM_JOB_ID"  # the job's steps, not this shell
  else kill -USR1 "$pid" 2>/dev/null; fi
}
trap forward USR1 TERM

say "scan $JOB -> $ATLAS on $SLURM_JOB_NUM_NODES node(s), $SLURM_NTASKS rank(s), backend $BACKEND"
set -f  # SETS is split into words but never globbed ([[4,3]] is no pattern)
# shellcheck disable=SC2086 # SETS is a list of arguments
"${launch[@]}" "$ODEATLAS" run "$JOB" --out "$ATLAS" --backend "$BACKEND" $SETS &
pid=$!
set +f
while kill -0 "$pid" 2>/dev/null; do  # wait returns early when a trap runs: wait again
  wait "$pid"
done
wait "$pid"  # the launcher's own exit status, also when it ended while a trap ran
rc=$?
# mpirun signalled with TERM stops the ranks cleanly (75) yet itself exits 1 (Open MPI's
# behaviour): after a stop request, judge by the atlas, not by the launcher's code.
if [ "$warned" = 1 ] && [ "$rc" -ne 0 ] && [ "$rc" -ne 75 ] && "$ODEATLAS" status "$ATLAS" >/dev/null 2>&1; then
  say "the launcher exited $rc after the stop request, and the atlas is consistent: taken as interrupted"
  rc=75
fi

case $rc in
  0)
    say "atlas complete"
    "$ODEATLAS" status "$ATLAS" || true
    exit 0 ;;
  75)
    say "interrupted; the atlas resumes from where it stopped"
    if [ "$REQUEUE" = 1 ] && [ "${SLURM_RESTART_COUNT:-0}" -lt "$MAX_RESTARTS" ]; then
      say "requeueing"
      scontrol requeue "$SLURM_JOB_ID"
      sleep 30  # the requeue ends this run; do not exit first (an exit would end the job)
    fi
    exit 75 ;;
  *)
    [ "$warned" = 1 ] && [ "$rc" -gt 128 ] && say "the ranks were killed before they could stop (exit $rc)"
    say "scan failed (exit $rc); not requeued: see the messages above"
    exit "$rc" ;;
esac
