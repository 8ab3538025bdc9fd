#!/bin/bash
# The founding paper's validation scans at resolutions a single GPU does in a minute, written to
# $OUT for docs/validation.md: the Keller-Miksis (4, 3) amplitude plane (Figs. 1 and 2) and the
# pressure-relief-valve grazing maps for k = 1, 2, 5 (Fig. 4).
# usage: tests/gpu/validation_runs.sh BUNDLE.tar.xz
set -u
. "$(dirname "$0")/bundle_env.sh"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
run() { local name=$1; shift; local s=$(date +%s.%N)
  mpirun -np 1 odeatlas run "$@" --out "$out/$name.h5" --backend cuda --progress-interval 20 2>&1 | grep -vE "pcompress|pmix|ignored" | tail -2
  echo "$name: $(python3 -c "print(round($(date +%s.%N)-$s,1))") s wall"; }
run km43 jobs/km_paper_campaign.toml --set 'axes.0.values=[[4,3]]' --set 'axes.1.linspace=[0,5,96]' \
  --set 'axes.2.linspace=[0,5,96]' --set ensemble.count=2 --set protocol.transient_periods=384 \
  --set protocol.recorded_periods=48 --set output.section_points=16 --set 'output.fields=["status","period","sections"]' \
  --set output.tile_size=18432
for k in 1 2 5; do run prv_k$k jobs/prv_grazing_k$k.toml --set 'output.fields=["status","event_state"]'; done
ls -la "$out"
