#!/bin/bash
# The founding paper's Keller-Miksis validation scan at a resolution a single GPU does in
# seconds, written to $OUT for docs/validation.md: the (4, 3) amplitude plane of Figs. 1 and 2,
# 192 x 192 amplitudes in [0, 5] bar, 4 random members, 1024 transient + 64 recorded global
# periods, with periods (from the last 12 section points, enough for periods up to 6), y2 there,
# attractor counts and winding numbers.
# (The pressure-relief-valve maps of Fig. 4 take 15 s each on a CPU: see docs/validation.md.)
# usage: tests/gpu/validation_runs.sh BUNDLE.tar.xz
set -u
. "$(dirname "$0")/bundle_env.sh"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
s=$(date +%s.%N)
mpirun -np 1 odeatlas run jobs/km_paper_campaign.toml --out "$out/km43.h5" --backend cuda --progress-interval 20 \
  --set 'axes.0.values=[[4,3]]' --set 'axes.1.linspace=[0,5,192]' --set 'axes.2.linspace=[0,5,192]' \
  --set ensemble.count=4 --set protocol.transient_periods=1024 --set protocol.recorded_periods=64 \
  --set output.section_points=12 --set 'output.components=["y2"]' \
  --set 'output.fields=["status","period","sections","attractor_count","winding"]' --set output.tile_size=16384 \
  2>&1 | grep -vE "pcompress|pmix|ignored" | tail -3
echo "km43: $(python3 -c "print(round($(date +%s.%N)-$s,1))") s wall"
ls -la "$out"
