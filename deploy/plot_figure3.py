#!/usr/bin/python3
"""The founding paper's Fig. 3 from `odeatlas trace`: y1(t) of the pressure relief valve from
y10 = 0, y20 = 0.4 and y30 = 8.66 / 8.58, up to the 3rd impact, with transversal impacts and
grazings (a minimum of y1 within 0.01 of the seat, or an impact at |y2| < 0.1) marked.
Usage: plot_figure3.py ODEATLAS OUT.png"""
import csv
import io
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

odeatlas, png = sys.argv[1], sys.argv[2]
fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
for ax, y30 in zip(axes, ("8.66", "8.58")):
    p = subprocess.run([odeatlas, "trace", "pressure_relief_valve", "--y0", f"0,0.4,{y30}", "--max-events", "impact=3",
                        "--method", "dopri5", "--rtol", "1e-12", "--atol", "1e-12", "--steps"],
                       capture_output=True, text=True, check=True)
    rows = [(r[0], [float(x) for x in r[1:]]) for r in list(csv.reader(io.StringIO(p.stdout)))[1:]]
    steps = [y for k, y in rows if k in ("step", "end")]
    ax.plot([y[0] for y in steps], [y[1] for y in steps], "k-", lw=1)
    transversal, grazing, order = [], [], 0
    for k, y in rows:
        if k == "impact" and abs(y[2]) >= 0.1:
            transversal.append(y)
            order += 1
        elif (k == "impact" and abs(y[2]) < 0.1) or (k == "turn" and y[1] < 0.01):
            grazing.append((y, order))
    ax.plot([y[0] for y in transversal], [y[1] for y in transversal], "bs", ms=5, label="transversal impact")
    ax.plot([y[0] for y, _ in grazing], [y[1] for y, _ in grazing], "ro", ms=7, label="grazing")
    for y, o in grazing[:1]:
        ax.annotate(f"$G^{o}$", (y[0], y[1]), textcoords="offset points", xytext=(6, 10), color="r", fontsize=13)
    ax.axhline(0, color="grey", lw=0.5)
    ax.set(ylabel="y1", title=f"y10 = 0, y20 = 0.4, y30 = {y30}")
    ax.legend(loc="upper right")
axes[-1].set_xlabel("t")
fig.tight_layout()
fig.savefig(png, dpi=100)
