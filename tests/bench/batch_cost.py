#!/usr/bin/python3
"""What adding a batch of refined points costs against the atlas's size (issue 42, "batches
without copies"): the same refined job's (jobs/examples/prv_refined.toml over 129^2) level-2 batches added to its atlas as it is (tens of
MB) and to the same atlas padded to SIZE_GB with one more dataset (its bytes allocated, as a
campaign's fields are). Prints, per build and atlas size, the batches' wall time (from the log's
timestamps: the batch's addition, not its computation) and the bytes the run wrote (from
/proc/PID/io's write_bytes, less the batches' own new bytes). A build that writes each batch
into a copy of the atlas pays the atlas's size per batch; one that writes in place, the batch's.

Usage: batch_cost.py ODEATLAS [OTHER_ODEATLAS ...] [--size-gb 5] [--dir DIR]"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from datetime import datetime

HERE = os.path.dirname(os.path.abspath(__file__))
JOB = os.path.join(HERE, "..", "..", "jobs", "examples", "prv_refined.toml")  # the valve refined, over 129^2 here
GRID = ["--set", "axes.0.linspace=[7.5, 10.0, 129]", "--set", "axes.1.linspace=[0.0, 1.0, 129]"]

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
STAMP = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d+)\]")


def run(exe, levels, out):
    """Runs the job to `levels` levels; returns its log lines and the bytes it wrote (write_bytes of /proc/PID/io)."""
    p = subprocess.Popen([exe, "run", JOB, "--out", out, "--backend", "cpu", "--progress-interval", "0", "--log-level", "debug",
                          *GRID, "--set", f"refine.levels={levels}"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=ENV)
    written = 0
    lines = []
    for line in p.stderr:
        lines.append(line)
        try:
            with open(f"/proc/{p.pid}/io") as f:
                written = max(written, int(next(l for l in f if l.startswith("write_bytes")).split()[1]))
        except (OSError, StopIteration):
            pass
    p.wait()
    if p.returncode != 0:
        sys.exit(f"{exe} run {JOB}: exit {p.returncode}:\n{''.join(lines[-5:])}")
    return lines, written


def batch_seconds(lines):
    """Per batch added: seconds from the line before its addition to its 'batch N added' line."""
    out, last = [], None
    for line in lines:
        m = STAMP.match(line)
        if not m:
            continue
        t = datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").timestamp()
        if re.search(r"batch \d+ added", line) and last is not None:
            out.append(t - last)
        if "complete" in line or "created" in line or "scan complete" in line:
            last = t
    return out


def pad(path, gigabytes):
    import h5py
    import numpy as np
    with h5py.File(path, "r+") as f:  # allocated at once (its bytes on disk, zeros), as a large field is
        d = f.create_dataset("padding", shape=(int(gigabytes * 2**30 / 8),), dtype=np.float64,
                             fillvalue=0.0, track_times=False)
        d[-1] = 1.0
        d[0] = 1.0
    os.sync()  # its bytes on the disk now: the batches' own syncs do not pay for them


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exes", nargs="+")
    ap.add_argument("--size-gb", type=float, default=5.0)
    ap.add_argument("--dir", default=None)
    a = ap.parse_args()
    root = tempfile.mkdtemp(prefix="odeatlas-batch-cost-", dir=a.dir)
    try:
        print(f"{'build':<28} {'atlas':>10} {'batches':>7} {'s/batch (median)':>16} {'s/batch (max)':>13} "
              f"{'MB written':>10} {'new MB':>8}")
        for exe in a.exes:
            name = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.split("\n")[0]
            for padded in (False, True):
                atlas = os.path.join(root, "atlas.h5")
                for p in (atlas, atlas + ".runlog"):
                    if os.path.exists(p):
                        os.remove(p)
                run(exe, 1, atlas)  # level 0 and level 1's batches
                if padded:
                    pad(atlas, a.size_gb)
                before = os.path.getsize(atlas)
                lines, written = run(exe, 2, atlas)  # level 2's batches, added to this atlas
                grown = os.path.getsize(atlas) - before
                secs = sorted(batch_seconds(lines))
                median = secs[len(secs) // 2] if secs else float("nan")
                print(f"{name:<28} {before / 1e6:>8.1f}MB {len(secs):>7} {median:>16.4f} {max(secs, default=float('nan')):>13.4f} "
                      f"{written / 1e6:>10.1f} {grown / 1e6:>8.2f}", flush=True)
    finally:
        shutil.rmtree(root)


if __name__ == "__main__":
    main()
