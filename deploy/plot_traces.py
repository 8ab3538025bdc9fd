#!/usr/bin/python3
"""Draws the demo's traces (CSV from `odeatlas trace`) into DIR/demo.png."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return [(r[0], [float(x) for x in r[1:]]) for r in rows[1:]]


d = sys.argv[1]
ball, lorenz, duffing = load(f"{d}/bouncing_ball.csv"), load(f"{d}/lorenz.csv"), load(f"{d}/duffing_section.csv")
fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
steps = [y for k, y in ball if k in ("step", "end")]
ax[0].plot([y[0] for y in steps], [y[1] for y in steps], "-", lw=0.8, label="RK4 steps, dt = 0.005")
impacts = [y for k, y in ball if k == "impact"]
ax[0].plot([y[0] for y in impacts], [y[1] for y in impacts], "rv", label="impacts (located)")
ax[0].set(xlabel="t", ylabel="y1 (height)", title="bouncing_ball, r = 0.8")
ax[0].legend()
pts = [y for k, y in lorenz if k == "step"]
ax[1].plot([y[1] for y in pts], [y[3] for y in pts], lw=0.4)
ax[1].set(xlabel="y1", ylabel="y3", title="lorenz, RKCK45 1e-10")
sec = [y for k, y in duffing if k == "section"]
ax[2].plot([y[1] for y in sec], [y[2] for y in sec], "k.", ms=1.5)
ax[2].set(xlabel="y1", ylabel="y2", title="duffing k=0.05, a=7.5: stroboscopic section (200 periods)")
fig.tight_layout()
fig.savefig(f"{d}/demo.png", dpi=110)
