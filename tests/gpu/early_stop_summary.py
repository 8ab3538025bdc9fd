#!/usr/bin/env python3
"""Compares the atlases of tests/gpu/early_stop_runs.sh: fixed_T_R.h5 against early_T_R.h5
(statuses, periods, Lyapunov exponents of the problems that ended early, the steps saved), and
projects early stop's saving on the full campaign protocol (2048 + 8192 global periods) from
the transient lengths of an early-stop atlas.
usage: early_stop_summary.py DIR TRANSIENT RECORDED"""
import os
import sys

import h5py
import numpy as np

FULL_TRANSIENT, FULL_RECORDED = 2048, 8192


def load(path):
    with h5py.File(path, "r") as f:
        return {k: f[k][()] for k in ("status", "period", "transient_length", "accepted_steps", "lyapunov")}


def main():
    d, t, r = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    fixed_path, early_path = f"{d}/fixed_{t}_{r}.h5", f"{d}/early_{t}_{r}.h5"
    early = load(early_path)
    ended = early["transient_length"] < t
    print(f"early stop at {t} + {r}: {early['status'].size} problems, {ended.mean():.3f} ended their transient early, "
          f"median transient of those {np.median(early['transient_length'][ended]) if ended.any() else float('nan'):.0f}")
    if os.path.exists(fixed_path):
        fixed = load(fixed_path)
        print(f"  against the fixed protocol: statuses equal {np.array_equal(fixed['status'], early['status'])}, "
              f"periods equal {np.array_equal(fixed['period'], early['period'])} "
              f"({np.count_nonzero(fixed['period'] != early['period'])} differ), "
              f"accepted steps fixed / early {fixed['accepted_steps'].sum() / early['accepted_steps'].sum():.3f}")
        if ended.any():
            dl = np.abs(fixed["lyapunov"][ended] - early["lyapunov"][ended])
            print(f"  Lyapunov exponents of the problems that ended early: |difference| median {np.nanmedian(dl):.2e}, "
                  f"max {np.nanmax(dl):.2e}")
        same = ~ended
        print(f"  problems that ran the whole transient: steps identical "
              f"{np.array_equal(fixed['accepted_steps'][same], early['accepted_steps'][same])}")
    # Projection: steps per global period of each problem times the periods it would run.
    run = np.where(ended, early["transient_length"] + r, t + r).astype(float)
    per_period = early["accepted_steps"] / run
    recorded_if_ended = r  # early stop records max(recorded, kept, 2p) <= R periods
    full = FULL_TRANSIENT + FULL_RECORDED
    projected_early = np.sum(per_period * np.where(ended, early["transient_length"] + recorded_if_ended, full))
    print(f"  projected on {FULL_TRANSIENT} + {FULL_RECORDED} (a problem that ended here ends there too; the others run in full): "
          f"work fixed / early {np.sum(per_period * full) / projected_early:.2f}")


if __name__ == "__main__":
    main()
