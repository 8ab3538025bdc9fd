#!/bin/bash
# Two MPI ranks sharing one GPU (the multi-GPU issue's code path where a machine of one GPU is
# all that is lent): each rank sees the GPU as its own, as under srun --gpus-per-task=1
# (SLURM_LOCALID with one entry in CUDA_VISIBLE_DEVICES). A reference run on one rank, then
# two ranks of which one is killed (SIGKILL) once some tiles are written, then the resume on
# two ranks; the two atlases go to $OUT/atlases.tgz (tests/deploy/atlas_same.py compares them
# where h5py is), the timings and logs to $OUT/ranks.txt.
# usage: [BACKEND=cpu] tests/gpu/ranks_one_gpu.sh BUNDLE.tar.xz [JOB.toml [--set K=V ...]]
set -u
. "$(dirname "$0")/bundle_env.sh"
. "$(dirname "$0")/../lib/wait_for_tiles.sh"
shift
job=${1:-jobs/bench/km_dual_4_3.toml}
shift $(($# > 0 ? 1 : 0))
[ $# -gt 0 ] || set -- --set protocol.transient_periods=64 --set output.tile_size=16384 \
  --set 'output.fields=["status","period","lyapunov","accepted_steps"]'
log=$out/ranks.txt
backend=${BACKEND:-cuda}  # BACKEND=cpu: the same sequence without a GPU
TIMEFORMAT="wall %R s"
share=(-x SLURM_LOCALID=0 -x CUDA_VISIBLE_DEVICES=0)
rm -f /tmp/ranks1.h5 /tmp/ranks2.h5
{ echo "== one rank: $job $*"; time odeatlas run "$job" --out /tmp/ranks1.h5 --backend "$backend" --progress-interval 0 "$@"; } >>"$log" 2>&1
echo "== two ranks on one GPU, one killed once 3 tiles are done" >>"$log"
mpirun -np 2 "${share[@]}" odeatlas run "$job" --out /tmp/ranks2.h5 --backend "$backend" --progress-interval 0 "$@" >>"$log" 2>&1 &
launcher=$!
wait_for_tiles odeatlas /tmp/ranks2.h5 3 "$launcher" || echo "the run ended (or stalled) before 3 tiles" >>"$log"
victim=$(pgrep -f "^(\S*/)?odeatlas run $job --out /tmp/ranks2.h5" | tail -1)
echo "killing rank process $victim" >>"$log"
kill -9 "$victim"
wait "$launcher"
echo "launcher exit $?" >>"$log"
odeatlas status /tmp/ranks2.h5 >>"$log" 2>&1
{ echo "== resume on two ranks"; time mpirun -np 2 "${share[@]}" odeatlas run "$job" --out /tmp/ranks2.h5 --backend "$backend" --progress-interval 0 "$@"; } >>"$log" 2>&1
odeatlas status /tmp/ranks2.h5 >>"$log" 2>&1
tar czf "$out/atlases.tgz" -C /tmp ranks1.h5 ranks2.h5
