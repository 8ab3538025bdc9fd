#!/usr/bin/python3
"""A sample of jobs/km_paper_campaign_adaptive.toml that fits a workstation, against the uniform
fixed-protocol map at its finest lattice (issue 42's evidence): a few frequency pairs, the real
grid ratio (level 0 of N x N amplitudes, two levels of 2: (N - 1) 4 + 1 points an axis at the
finest, as 126 -> 501), a shortened protocol. Prints both runs' problems, accepted steps and
wall time, the adaptive run's batches and their sizes, and the period agreement on the finest
lattice: at the points the adaptive run computed, and on its composite (each fine point from the
finest level whose cell around it has all four corners computed, at that cell's nearest corner,
as `odeatlas render` draws it).

Usage: adaptive_campaign_sample.py ODEATLAS [--n 21] [--pairs "[1, 2]" "[2, 3]" ...] [--members 1]
       [--periods 64 32] [--dir DIR]"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
JOB = os.path.join(HERE, "..", "..", "jobs", "km_paper_campaign_adaptive.toml")
UNIFORM = os.path.join(HERE, "..", "..", "jobs", "km_paper_campaign.toml")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def run(exe, job, out, sets):
    args = [exe, "run", job, "--out", out, "--backend", "cpu", "--progress-interval", "0"]
    for s in sets:
        args += ["--set", s]
    start = time.time()
    p = subprocess.run(args, capture_output=True, text=True, env=ENV)
    if p.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {p.returncode}\n{p.stderr[-2000:]}")
    return time.time() - start, p.stderr


def levels_of(path):
    """Level 0's period [pair, i, j, member] and each batch's (level, scale, i, j, period [pair, point, member])."""
    with h5py.File(path) as f:
        root = f["period"][()]
        batches = []
        for b in sorted(f.get("levels", {}), key=int):
            g = f[f"levels/{b}"]
            batches.append((int(g.attrs["level"]), int(g.attrs["scale"]), g["lattice_i"][()], g["lattice_j"][()], g["period"][()]))
        steps = int(f["accepted_steps"][()].sum()) if "accepted_steps" in f else 0
        steps += sum(int(f[f"levels/{b}/accepted_steps"][()].sum()) for b in f.get("levels", {}) if "accepted_steps" in f[f"levels/{b}"])
    return root, batches, steps


def composite(root, batches, finest):
    """[pair, I, J, member] on the finest lattice, and the mask of the points computed."""
    pairs, n0, _, members = root.shape
    scale = 2 ** finest
    nf = (n0 - 1) * scale + 1
    # The values each level's lattice knows: its own points and the coarser levels' on it.
    known = []
    for level in range(finest + 1):
        nl = (n0 - 1) * 2 ** level + 1
        v = np.full((pairs, nl, nl, members), np.nan)
        has = np.zeros((nl, nl), bool)
        s = 2 ** level
        v[:, ::s, ::s, :] = root
        has[::s, ::s] = True
        for (lv, _, i, j, p) in batches:
            if lv > level:
                continue
            k = 2 ** (level - lv)
            v[:, i * k, j * k, :] = p
            has[i * k, j * k] = True
        known.append((v, has))
    out = np.full((pairs, nf, nf, members), np.nan)
    I, J = np.meshgrid(np.arange(nf), np.arange(nf), indexing="ij")
    for level in range(finest + 1):
        v, has = known[level]
        s = scale // 2 ** level
        nl = v.shape[1]
        ci, cj = np.minimum(I // s, nl - 2), np.minimum(J // s, nl - 2)
        resolved = has[ci, cj] & has[ci + 1, cj] & has[ci, cj + 1] & has[ci + 1, cj + 1]
        ni, nj = np.rint(I / s).astype(int), np.rint(J / s).astype(int)
        out[:, resolved, :] = v[:, ni[resolved], nj[resolved], :]
    return out, known[finest][1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("--n", type=int, default=21)
    ap.add_argument("--pairs", nargs="+", default=["[1, 2]", "[2, 3]", '["1/2", 1]'])
    ap.add_argument("--members", type=int, default=1)
    ap.add_argument("--periods", nargs=2, type=int, default=[64, 32])
    ap.add_argument("--dir", default=None)
    a = ap.parse_args()
    root_dir = tempfile.mkdtemp(prefix="odeatlas-adaptive-sample-", dir=a.dir)
    nf = (a.n - 1) * 4 + 1
    common = [f"axes.0.values=[{', '.join(a.pairs)}]", f"ensemble.count={a.members}",
              f"protocol.transient_periods={a.periods[0]}", f"protocol.recorded_periods={a.periods[1]}",
              'output.fields=["status", "period", "lyapunov", "attractor_count", "accepted_steps"]']
    uniform = os.path.join(root_dir, "uniform.h5")
    adaptive = os.path.join(root_dir, "adaptive.h5")
    t_u, _ = run(a.exe, UNIFORM, uniform, common + [f"axes.1.linspace=[0.0, 5.0, {nf}]", f"axes.2.linspace=[0.0, 5.0, {nf}]"])
    t_a, log = run(a.exe, JOB, adaptive, common + [f"axes.1.linspace=[0.0, 5.0, {a.n}]", f"axes.2.linspace=[0.0, 5.0, {a.n}]"])
    u_root, _, u_steps = levels_of(uniform)
    r_root, batches, a_steps = levels_of(adaptive)
    fine, computed = composite(r_root, batches, 2)
    problems_u = u_root.size
    problems_a = r_root.size + sum(p.size for (_, _, _, _, p) in batches)
    print(f"sample: pairs {' '.join(a.pairs)}, {a.members} member(s), {a.periods[0]} + {a.periods[1]} global periods; "
          f"uniform {nf} x {nf}, adaptive level 0 {a.n} x {a.n}, two levels of 2")
    print(f"uniform, fixed protocol: {problems_u} problems, {u_steps} accepted steps, {t_u:.1f} s")
    print(f"adaptive, early stop:    {problems_a} problems ({problems_a / problems_u:.1%}), {a_steps} accepted steps "
          f"({a_steps / max(u_steps, 1):.1%}), {t_a:.1f} s ({t_a / t_u:.1%})")
    sizes = [p.shape[1] for (_, _, _, _, p) in batches]
    print(f"batches: {len(batches)}, points per batch (all slices: x {r_root.shape[0] * r_root.shape[3]}) {sizes}")
    both = np.isfinite(fine) & np.isfinite(u_root) & (fine > 0) & (u_root > 0)
    at_computed = both & computed[None, :, :, None]
    print(f"period agreement on the finest lattice where both have a period: composite "
          f"{np.mean(fine[both] == u_root[both]):.2%} of {both.sum()} points; at the adaptive run's own points "
          f"{np.mean(fine[at_computed] == u_root[at_computed]):.2%} of {at_computed.sum()}")
    differ = both & (fine != u_root)
    print(f"points that differ: {differ.sum()}, of them at computed points {(differ & computed[None, :, :, None]).sum()} "
          f"(early stop's period against the fixed protocol's), in unrefined cells {(differ & ~computed[None, :, :, None]).sum()}")


if __name__ == "__main__":
    main()
