#!/bin/bash
# The demo: a scan of the forced Duffing oscillator into an atlas (jobs/demo_duffing.toml, all
# cores, a few seconds) with a figure drawn from it; then traces of the bouncing ball (events and an
# impact law, down to chatter), the Lorenz system and a Duffing section, as CSV and one figure.
# usage: deploy/demo.sh PATH/TO/odeatlas OUTDIR
set -euo pipefail
bin=${1:?usage: demo.sh ODEATLAS OUTDIR}
out=${2:?usage: demo.sh ODEATLAS OUTDIR}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$bin" run "$here/../jobs/demo_duffing.toml" --out "$out/duffing.h5" --backend cpu --restart
"$bin" status "$out/duffing.h5"
/usr/bin/python3 "$here/plot_atlas.py" "$out/duffing.h5" "$out/duffing_atlas.png"
"$bin" trace bouncing_ball --y0 1,0 --set r=0.8 --t-end 5 --steps --method rk4 --dt 0.005 >"$out/bouncing_ball.csv"
"$bin" trace lorenz --y0 1,1,1 --t-end 40 --steps --method rkck45 --rtol 1e-10 --atol 1e-10 >"$out/lorenz.csv"
"$bin" trace duffing --y0 0,0 --set k=0.05 --set a=7.5 --section-period 6.283185307179586 --transient 50 \
  --samples 200 --rtol 1e-10 --atol 1e-10 >"$out/duffing_section.csv"
/usr/bin/python3 "$here/plot_traces.py" "$out"
cat <<MSG

demo: the atlas is $out/duffing.h5 (figure: $out/duffing_atlas.png); traces in $out/*.csv ($out/demo.png).
Look at the atlas with
  $bin status $out/duffing.h5
  /usr/bin/python3 -c "import xarray as xr; ds = xr.open_dataset('$out/duffing.h5'); print(ds); print(ds['max'].sel(component='y1', a=2.0, method='nearest').values[:5])"
  ncdump -h $out/duffing.h5
Run it again on more cores with: mpirun -np 4 $bin run jobs/demo_duffing.toml --out $out/duffing.h5 --restart
MSG
