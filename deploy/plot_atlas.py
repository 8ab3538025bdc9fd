#!/usr/bin/python3
"""Draws the demo atlas (jobs/demo_duffing.toml) into a PNG with xarray: the maximum of y1 over
the recorded part on the (omega, a) plane, and what each problem cost (accepted steps). The
atlas is a netCDF-4 file: xarray finds the coordinates, units and names by itself.
Usage: plot_atlas.py ATLAS.h5 OUT.png"""
import sys

import matplotlib
import xarray as xr

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

atlas, png = sys.argv[1], sys.argv[2]
ds = xr.open_dataset(atlas, engine="h5netcdf")
fig, ax = plt.subplots(1, 2, figsize=(12, 4.8))
ds["max"].sel(component="y1").plot(ax=ax[0], x="omega", xscale="log")
ds["accepted_steps"].plot(ax=ax[1], x="omega", xscale="log", norm=matplotlib.colors.LogNorm())
ax[0].set_title("max y1 over the recorded part")
ax[1].set_title("accepted steps per problem")
fig.suptitle(ds.attrs["title"])
fig.tight_layout()
fig.savefig(png, dpi=110)
