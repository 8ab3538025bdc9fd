#!/bin/bash
# The demo: traces of the bouncing ball (events and an impact law, down to chatter), the Lorenz
# system (adaptive steps) and a chaotic Duffing section, written as CSV and drawn into one figure.
# usage: deploy/demo.sh PATH/TO/odeatlas OUTDIR
set -euo pipefail
bin=${1:?usage: demo.sh ODEATLAS OUTDIR}
out=${2:?usage: demo.sh ODEATLAS OUTDIR}
mkdir -p "$out"
"$bin" trace bouncing_ball --y0 1,0 --set r=0.8 --t-end 5 --steps --method rk4 --dt 0.005 >"$out/bouncing_ball.csv"
"$bin" trace lorenz --y0 1,1,1 --t-end 40 --steps --method rkck45 --rtol 1e-10 --atol 1e-10 >"$out/lorenz.csv"
"$bin" trace duffing --y0 0,0 --set k=0.05 --set a=7.5 --section-period 6.283185307179586 --transient 50 \
  --samples 200 --rtol 1e-10 --atol 1e-10 >"$out/duffing_section.csv"
/usr/bin/python3 "$(dirname "$0")/plot_traces.py" "$out"
echo "demo: wrote $out/bouncing_ball.csv, $out/lorenz.csv, $out/duffing_section.csv and $out/demo.png"
