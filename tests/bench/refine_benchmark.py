#!/usr/bin/python3
"""Adaptive scans against uniform ones (issue 31; numbers for docs/performance.md): each pair
of jobs in jobs/bench/ run on this machine's CPU, its problem counts and wall times printed,
and the refined atlas's composite compared with the uniform scan of its finest lattice.

- valve: prv_grazing_k2_refined (256^2 + 3 levels) against prv_grazing_k2_fine (2041^2): the
  grazing lines `odeatlas grazing` extracts from each (the map's own lines, --line-depth 0), as
  the Hausdorff distance between the two sets of line points in cells of the fine lattice, and
  both focal points from both.
- km: km_dual_4_3_refined (64^2 + 3 levels) against km_dual_4_3_fine (505^2): where the
  composite's periods agree with the uniform map's.

Usage: refine_benchmark.py PATH/TO/odeatlas OUTDIR [valve] [km] [--reuse-uniform]
(--reuse-uniform: keep a complete uniform atlas already in OUTDIR, its wall time from its run log)"""
import json
import os
import subprocess
import sys
import time

import h5py
import numpy as np

BIN, OUT = sys.argv[1], sys.argv[2]
REUSE = "--reuse-uniform" in sys.argv
PARTS = [a for a in sys.argv[3:] if a != "--reuse-uniform"] or ["valve", "km"]
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def run(*args):
    t = time.time()
    p = subprocess.run([BIN, *args], capture_output=True, text=True, env=ENV)
    if p.returncode != 0:
        sys.exit(f"odeatlas {' '.join(args)}: exit {p.returncode}\n{p.stderr}")
    return time.time() - t, p.stderr


def scan(job, reuse=False):
    atlas = os.path.join(OUT, os.path.basename(job).replace(".toml", ".h5"))
    if reuse and os.path.exists(atlas) and os.path.exists(atlas + ".times"):
        with open(atlas + ".times") as f:
            seconds = float(f.read())
        with h5py.File(atlas) as f:
            return atlas, seconds, [int(f.attrs["problem_count"])]
    for f in (atlas, atlas + ".runlog", atlas + ".times"):
        if os.path.exists(f):
            os.remove(f)
    seconds, _ = run("run", os.path.join(ROOT, "jobs", "bench", job), "--out", atlas, "--progress-interval", "0", "--backend", "cpu")
    with h5py.File(atlas) as f:
        problems = [int(f.attrs["problem_count"])]  # per level, over its batches
        batches = sorted(f["levels"], key=int) if "levels" in f else []
        for k in batches:
            level = int(f[f"levels/{k}"].attrs["level"])
            problems += [0] * (level + 1 - len(problems))
            problems[level] += int(f[f"levels/{k}"].attrs["problem_count"])
    with open(atlas + ".times", "w") as f:
        f.write(f"{seconds}\n")
    return atlas, seconds, problems


def composite(atlas, field, component=None):
    """The refined atlas's field on its finest lattice (NaN where no level computed the point),
    and which lattice points a level computed."""
    with h5py.File(atlas) as f:
        pick = (lambda d: d[..., 0]) if component is not None else (lambda d: d)
        root = pick(f[field][()])
        levels = sorted(f["levels"], key=int)  # the batches
        scale = max(int(f[f"levels/{k}"].attrs["scale"]) for k in levels)
        n = [(s - 1) * scale + 1 for s in root.shape]
        fine = np.full(n, np.nan)
        fine[::scale, ::scale] = root
        for k in levels:
            g = f[f"levels/{k}"]
            s = scale // int(g.attrs["scale"])
            fine[g["lattice_i"][()] * s, g["lattice_j"][()] * s] = pick(g[field][()])
    return fine


def report(name, uniform, refined):
    (ua, us, up), (ra, rs, rp) = uniform, refined
    with h5py.File(ra) as f:
        batches = len(f["levels"]) if "levels" in f else 0
    print(f"{name}: uniform {up[0]} problems in {us:.1f} s; refined {sum(rp)} problems ({' + '.join(map(str, rp))} by level, "
          f"{batches} batches) in {rs:.1f} s")
    print(f"{name}: problems {100 * sum(rp) / up[0]:.1f} % of the uniform scan's, wall time {100 * rs / us:.1f} %")


def points(lines_json):
    with open(lines_json) as f:
        j = json.load(f)
    pts = np.array([p for line in j["lines"] for p in line["points"]])
    return pts, j["focal_points"], j


def hausdorff(a, b):
    from scipy.spatial import cKDTree
    return max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max()), np.percentile(cKDTree(b).query(a)[0], 99)


def valve():
    uniform = scan("prv_grazing_k2_fine.toml", REUSE)
    refined = scan("prv_grazing_k2_refined.toml")
    report("valve", uniform, refined)
    fine = composite(refined[0], "event_state", component=0)
    with h5py.File(uniform[0]) as f:
        reference = f["event_state"][()][..., 0]
    computed = ~np.isnan(fine)
    same = np.array_equal(fine[computed], reference[computed])
    print(f"valve: the refined levels' {computed.sum()} points equal the uniform scan's there bit for bit: {same}")
    found = {}
    for label, atlas in (("uniform", uniform[0]), ("refined", refined[0])):
        out = os.path.join(OUT, f"valve_{label}_lines.json")
        seconds, _ = run("grazing", atlas, "--out", out, "--line-depth", "0", "--trace-waves", "0", "--png",
                         os.path.join(OUT, f"valve_{label}.png"))
        found[label] = points(out)
        print(f"valve: grazing on the {label} atlas: {len(found[label][2]['lines'])} lines, {len(found[label][1])} focal points "
              f"in {seconds:.1f} s")
    # In cells of the fine lattice: y2 over [0, 1], y3 over [7, 10], 2040 intervals each.
    cell = np.array([1.0 / 2040, 3.0 / 2040])
    (pu, fu, _), (pr, fr, _) = found["uniform"], found["refined"]
    h, p99 = hausdorff(pu / cell, pr / cell)
    print(f"valve: grazing lines' Hausdorff distance {h:.2f} fine cells (99 % of the refined lines' points within {p99:.2f})")
    for f in fu:
        nearest = min(fr, key=lambda g: abs(g["y2"] - f["y2"]) / cell[0] + abs(g["y3"] - f["y3"]) / cell[1]) if fr else None
        if nearest is None:
            print(f"valve: focal point y2 = {f['y2']:.8f}, y3 = {f['y3']:.8f} (uniform): none from the refined atlas")
            continue
        print(f"valve: focal point uniform y2 = {f['y2']:.8f} +- {f['uncertainty_y2']:.1e}, y3 = {f['y3']:.8f} +- {f['uncertainty_y3']:.1e}; "
              f"refined y2 = {nearest['y2']:.8f} +- {nearest['uncertainty_y2']:.1e}, y3 = {nearest['y3']:.8f} +- {nearest['uncertainty_y3']:.1e}")


def km():
    uniform = scan("km_dual_4_3_fine.toml", REUSE)
    refined = scan("km_dual_4_3_refined.toml")
    report("km", uniform, refined)
    fine = composite(refined[0], "period")
    with h5py.File(uniform[0]) as f:
        reference = f["period"][()].astype(float)
    computed = ~np.isnan(fine)
    print(f"km: the refined levels' {computed.sum()} points equal the uniform scan's there: {np.array_equal(fine[computed], reference[computed])}")
    # The composite everywhere: each point from the nearest corner of the finest level's cell
    # around it (odeatlas render's composite), against the uniform map.
    run("render", refined[0], "--field", "period", "--out", os.path.join(OUT, "km_refined.png"), "--level-boundaries")
    filled = fill_nearest(refined[0], fine)
    both = ~np.isnan(filled) & ~np.isnan(reference)
    agree = (filled[both] == reference[both]).mean()
    print(f"km: the composite's period agrees with the uniform map's at {100 * agree:.2f} % of the {both.sum()} fine points where both have one")


def fill_nearest(atlas, fine):
    """The composite at every lattice point: a point no batch computed takes the nearest corner
    of the finest cell around it (as `odeatlas render` draws it)."""
    with h5py.File(atlas) as f:
        factor = int(f["levels"].attrs["factor"])
        batches = [(int(f[f"levels/{k}"].attrs["level"]), f[f"levels/{k}/refined_cells"][()]) for k in f["levels"]]
    finest = max(level for level, _ in batches)
    top = factor ** finest
    out = fine.copy()
    n = fine.shape
    # Coverage: a refined cell of level k - 1 is a block of level k's cells; finer levels last.
    cover = np.zeros(n, dtype=int)
    for level, cells in sorted(batches, key=lambda b: b[0]):
        s_parent = top // factor ** (level - 1)
        for ci, cj in cells:
            cover[ci * s_parent:(ci + 1) * s_parent + 1, cj * s_parent:(cj + 1) * s_parent + 1] = level
    for k in range(finest + 1):
        s = top // factor ** k
        rows, cols = np.where(np.isnan(out) & (cover == k))
        ri = np.minimum(((rows + s // 2) // s) * s, n[0] - 1)
        rj = np.minimum(((cols + s // 2) // s) * s, n[1] - 1)
        out[rows, cols] = fine[ri, rj]
    return out


os.makedirs(OUT, exist_ok=True)
for part in PARTS:
    {"valve": valve, "km": km}[part]()
