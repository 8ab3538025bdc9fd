#!/bin/bash
# protocol.early_stop on the campaign sample (jobs/bench/km_campaign_sample.toml, 281,088
# problems over the 61 frequency pairs) on a GPU machine: the fixed protocol and early stop at
# TRANSIENT + RECORDED global periods, timed (RUNS="fixed early" by default; RUNS=early for
# early stop alone, e.g. at the paper's 2048-period transient on a smaller sample through
# extra --set arguments). Small atlases (status, period, transient_length, steps, lyapunov)
# and the scan summaries go to $OUT; tests/gpu/early_stop_summary.py compares them.
# usage: [RUNS=...] tests/gpu/early_stop_runs.sh BUNDLE.tar.xz [TRANSIENT RECORDED [--set K=V ...]]
set -u
. "$(dirname "$0")/bundle_env.sh"
T=${2:-256}
R=${3:-32}
shift $(($# < 3 ? $# : 3))
fields='output.fields=["status","period","transient_length","accepted_steps","lyapunov"]'
run() {  # name, extra --set arguments
  local name=$1
  shift
  odeatlas run jobs/bench/km_campaign_sample.toml --out "$out/$name.h5" --backend cuda --progress-interval 0 --restart \
    --set "$fields" --set protocol.transient_periods=$T --set protocol.recorded_periods=$R "$@" 2>&1 |
    grep -E "scan (complete|FAILED|interrupted)|error" | sed "s/^/$name: /" | tee -a "$out/early_stop.txt"
}
for kind in ${RUNS:-fixed early}; do
  case $kind in
    fixed) run fixed_${T}_${R} "$@" ;;
    early) run early_${T}_${R} --set protocol.early_stop=true "$@" ;;
  esac
done
