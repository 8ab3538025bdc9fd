#!/bin/bash
# protocol.early_stop on the campaign sample (jobs/bench/km_campaign_sample.toml, 281,088
# problems over the 61 frequency pairs) on a GPU machine: the fixed protocol and early stop at
# TRANSIENT + RECORDED global periods, timed; then early stop alone at the paper's 2048-period
# transient, for the projection. Small atlases (status, period, transient_length, steps,
# lyapunov as the campaign records it) and
# the scan summaries go to $OUT.
# usage: tests/gpu/early_stop_runs.sh BUNDLE.tar.xz [TRANSIENT RECORDED]
set -u
. "$(dirname "$0")/bundle_env.sh"
T=${2:-256}
R=${3:-32}
fields='output.fields=["status","period","transient_length","accepted_steps","lyapunov"]'
run() {  # name, extra --set arguments
  local name=$1
  shift
  odeatlas run jobs/bench/km_campaign_sample.toml --out "$out/$name.h5" --backend cuda --progress-interval 0 \
    --set "$fields" "$@" 2>&1 | grep -E "scan (complete|FAILED|interrupted)|error" | sed "s/^/$name: /" | tee -a "$out/early_stop.txt"
}
run fixed_${T}_${R} --set protocol.transient_periods=$T --set protocol.recorded_periods=$R
run early_${T}_${R} --set protocol.transient_periods=$T --set protocol.recorded_periods=$R --set protocol.early_stop=true
run early_2048_${R} --set protocol.transient_periods=2048 --set protocol.recorded_periods=$R --set protocol.early_stop=true
