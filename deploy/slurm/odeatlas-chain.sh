#!/bin/bash
# A campaign bigger than one allocation: a chain of LINKS batch jobs over one atlas, each
# starting when the one before has ended (however it ended) and resuming the atlas; links that
# find it complete end at once. JOB, ATLAS and SETS (e.g. "--set axes.0.values=[[4,3]]") come
# from the environment, sbatch options after LINKS apply to every link.
#
#   JOB=jobs/km_paper_campaign.toml ATLAS=/scratch/$USER/km.h5 \
#     deploy/slurm/odeatlas-chain.sh 10 --nodes=8 --ntasks-per-node=4 --gpus-per-node=4 --time=24:00:00
#
# Prints the job ids, one per line.
set -euo pipefail
links=${1:?usage: odeatlas-chain.sh LINKS [sbatch options...]}
shift
[[ $links =~ ^[1-9][0-9]*$ ]] || { echo "odeatlas-chain.sh: LINKS must be a positive integer, not '$links'" >&2; exit 2; }
: "${JOB:?set JOB}" "${ATLAS:?set ATLAS}"
here=$(cd "$(dirname "$0")" && pwd)
previous=
for _ in $(seq 1 "$links"); do
  dependency=()
  [ -n "$previous" ] && dependency=(--dependency=afterany:"$previous")
  # Each link stops at its warning and leaves the rest to the next one (REQUEUE=0).
  previous=$(sbatch --parsable ${dependency[@]+"${dependency[@]}"} --export=ALL,REQUEUE=0 "$@" "$here/odeatlas-scan.sbatch" | cut -d';' -f1)
  echo "$previous"
done
