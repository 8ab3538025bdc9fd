#!/usr/bin/python3
"""Draws the demo atlas (jobs/demo_duffing.toml) into a PNG: the maximum of y1 over the
recorded part on the (omega, a) plane, and what each problem cost (accepted steps).
Usage: plot_atlas.py ATLAS.h5 OUT.png"""
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

atlas, png = sys.argv[1], sys.argv[2]
with h5py.File(atlas, "r") as f:
    a, omega = f["coords/a"][()], f["coords/omega"][()]
    ymax = f["max"][:, :, 0]                      # [a, omega, component] -> y1
    steps = f["accepted_steps"][()]               # [a, omega]
    title = f.attrs["job_source"]
fig, ax = plt.subplots(1, 2, figsize=(12, 4.8))
for axis, data, label, norm in ((ax[0], ymax, "max y1 (recorded part)", None),
                                (ax[1], steps, "accepted steps per problem", matplotlib.colors.LogNorm())):
    m = axis.pcolormesh(omega, a, data, shading="nearest", norm=norm)
    axis.set(xscale="log", xlabel="omega", ylabel="a", title=label)
    fig.colorbar(m, ax=axis)
fig.suptitle(f"duffing atlas from {title.split('/')[-1]}")
fig.tight_layout()
fig.savefig(png, dpi=110)
