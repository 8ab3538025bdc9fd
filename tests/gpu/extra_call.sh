#!/bin/bash
# The second call of a GPU session, on the machine one_call.sh left warm: kernel times of every
# register budget in the bundle (bin/odeatlas_mbK, tuning_runs.sh, queue schedule), the PRV
# workload with fewer event probes per step, its whole-process time (three runs), and Nsight
# Compute's sections for the PRV kernel. Results packed into $OUT/results.tgz after every part.
# usage: tests/gpu/extra_call.sh BUNDLE.tar.xz [VARIANTS.tar.xz]   (VARIANTS: the same bundle
# folder's bin/odeatlas_mbK binaries, unpacked over it)
set -u
B=$1
final=${OUT:-/tmp/out}
R=$final/x
mkdir -p "$R"
here=$(dirname "$0")
part() {  # name, then the command: logged in times.txt, results packed
  local name=$1 s=$(date +%s)
  shift
  "$@"
  echo "$name: exit $?, $(($(date +%s) - s)) s" >>"$R/times.txt"
  tar czf "$final/results.tgz" -C "$final" x
}
. "$here/bundle_env.sh" "$B"
[ -z "${2:-}" ] || tar -xJf "$2" -C /tmp/odeatlas-bundle
export OUT=$R
part tuning env SCHEDULES=queue timeout 200 bash "$here/tuning_runs.sh" "$B" >"$R/tuning_log.txt" 2>&1
probes() {
  for n in 3 1 0; do
    echo "== event_probes $n"
    odeatlas bench jobs/bench/prv_grazing_k1.toml --backend cuda --check 8 --no-end-to-end \
      --set solver.event_probes=$n 2>&1 | grep -v pmix
  done
}
part probes timeout 60 probes >"$R/probes.txt" 2>&1
process() {
  local TIMEFORMAT="wall %R s"
  for i in 1 2 3; do
    time odeatlas run jobs/bench/prv_grazing_k1.toml --out /tmp/prv$i.h5 --backend cuda \
      --progress-interval 0 --log-level debug 2>&1 | grep -v pmix
  done
}
part process timeout 30 process >"$R/prv_process.txt" 2>&1
part ncu_prv env KERNEL=PressureReliefValve DETAIL=1 timeout 90 bash "$here/ncu_fp64.sh" "$B" odeatlas \
  jobs/bench/prv_grazing_k1.toml >/dev/null 2>&1
