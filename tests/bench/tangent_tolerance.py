#!/usr/bin/python3
"""What the tangent vector's tolerance costs in Lyapunov-exponent accuracy, and what it saves in
work (issue 41, item 1; numbers for docs/performance.md and docs/validation.md). One job run on
this machine's CPU at several `solver.tangent_tolerance` values and once at a reference 1e-13;
the state's steps are the same in every run (w takes no part in the step control), so the
exponents differ by w's integration error alone. For each tolerance it prints the right-hand
side evaluations (and the share spent on w's substeps: the evaluations beyond a run without
the exponent), and
the exponent's difference from the reference: median, 90th percentile and largest over the
problems with a finite exponent, absolute, in the exponent's unit (1/time of the model).
A second reference, the same job recording `--long` periods instead of its own at the
reference tolerance, gives the finite-time estimate's own error for comparison: the tangent's
tolerance matters only where it is not far below that.

Usage: tangent_tolerance.py PATH/TO/odeatlas OUTDIR JOB [--set KEY=VALUE ...]
       [--tolerances 1e-4,1e-6,...] [--reference 1e-13] [--long N]"""
import os
import subprocess
import sys
import time

import h5py
import numpy as np

args = sys.argv[1:]
if len(args) < 3:
    sys.exit(__doc__)
BIN, OUT, JOB = args[0], args[1], args[2]
rest = args[3:]
sets, tolerances, long_periods = [], [1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 0.0], 0
REFERENCE = 1e-13
i = 0
while i < len(rest):
    if rest[i] == "--set":
        sets.append(rest[i + 1])
        i += 2
    elif rest[i] == "--tolerances":
        tolerances = [float(x) for x in rest[i + 1].split(",")]
        i += 2
    elif rest[i] == "--long":
        long_periods = int(rest[i + 1])
        i += 2
    elif rest[i] == "--reference":
        REFERENCE = float(rest[i + 1])
        i += 2
    else:
        sys.exit(f"unknown argument {rest[i]}\n{__doc__}")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
FIELDS = '["status", "period", "lyapunov", "accepted_steps", "rhs_evaluations"]'
os.makedirs(OUT, exist_ok=True)


def run(name, extra):
    atlas = os.path.join(OUT, name + ".h5")
    for f in (atlas, atlas + ".runlog"):
        if os.path.exists(f):
            os.remove(f)
    cmd = [BIN, "run", JOB, "--out", atlas, "--backend", "cpu", "--progress-interval", "0", "--log-level", "warn"]
    for s in sets + extra:
        cmd += ["--set", s]
    t = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, env=ENV)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stderr}")
    seconds = time.time() - t
    with h5py.File(atlas) as f:
        data = {k: f[k][()] for k in ("status", "lyapunov", "accepted_steps", "rhs_evaluations") if k in f}
        if "period" in f:
            data["period"] = f["period"][()]
    return atlas, seconds, data


plain_fields = '["status", "period", "accepted_steps", "rhs_evaluations"]'
_, plain_s, plain = run("plain", [f"output.fields={plain_fields}"])
_, ref_s, ref = run("reference", [f"output.fields={FIELDS}", f"solver.tangent_tolerance={REFERENCE}"])
assert np.array_equal(plain["accepted_steps"], ref["accepted_steps"]), "the state's steps moved with the exponent"
plain_evals = int(plain["rhs_evaluations"].sum())
finite = np.isfinite(ref["lyapunov"]) & (ref["status"] == 0)
print(f"job {os.path.basename(JOB)} {' '.join(sets)}: {ref['status'].size} problems, {int(finite.sum())} with a finite "
      f"exponent; plain run {plain_evals:,} evaluations ({plain_s:.1f} s); reference tangent tolerance {REFERENCE:g} "
      f"{int(ref['rhs_evaluations'].sum()):,} ({ref_s:.1f} s)")
print(f"{'tangent tolerance':>18} {'evaluations':>14} {'substeps %':>10} {'wall s':>7} {'median':>9} {'90th':>9} {'max':>9}")


def row(label, data, seconds):
    evals = int(data["rhs_evaluations"].sum())
    d = np.abs(data["lyapunov"][finite] - ref["lyapunov"][finite])
    print(f"{label:>18} {evals:>14,} {100 * (evals - plain_evals) / evals:>10.2f} {seconds:>7.1f} "
          f"{np.median(d):>9.2e} {np.percentile(d, 90):>9.2e} {d.max():>9.2e}")
    return d


for tol in tolerances:
    label = f"{tol:g}" if tol > 0 else "default"
    extra = [f"output.fields={FIELDS}"] + ([f"solver.tangent_tolerance={tol}"] if tol > 0 else [])
    _, seconds, data = run(f"tol_{label}", extra)
    assert np.array_equal(plain["accepted_steps"], data["accepted_steps"])
    row(label, data, seconds)

if long_periods > 0:
    _, long_s, long = run("long", [f"output.fields={FIELDS}", f"solver.tangent_tolerance={REFERENCE}",
                                   f"protocol.recorded_periods={long_periods}"])
    ok = finite & np.isfinite(long["lyapunov"])
    d = np.abs(ref["lyapunov"][ok] - long["lyapunov"][ok])
    print(f"the job's own recording against {long_periods} recorded periods (the estimate's own error, {long_s:.1f} s): "
          f"median {np.median(d):.2e}, 90th {np.percentile(d, 90):.2e}, max {d.max():.2e} over {int(ok.sum())}")
