#!/usr/bin/python3
"""How well a GPU's warps would be used by an atlas's problems, from their step counts (issue 32:
the cost-ordering model, evaluated on the CPU before any GPU run).

Each problem costs its attempted steps (accepted_steps + rejected_steps: every attempt is one
step of the method's work). A tile's problems reach the GPU's threads in the tile's row-major
order, 32 to a warp, and a warp runs until its slowest lane ends: its cost is 32 x its largest.
Printed, for the order the atlas has and for others:
- SIMT efficiency: the problems' cost over the warps' (1.0: no lane ever waits);
- the tiles run one after another, each with `--slots` warps resident on the GPU at once (H100:
  132 SMs x the kernel's resident warps per SM) started in order: the time (in steps of one
  warp) against the work spread evenly over the slots (the tail: warps left running on an
  emptying GPU, and the longest warp of a tile that fits in one wave).

The orders: `atlas` (as scanned), `members-outer` (the ensemble member outermost in the tile,
so a warp holds one member of 32 neighbouring points), `outer-longest-first` (the outermost
axis's slices, longest on average first: an order a scan could know beforehand), `sorted` (each
tile by the cost itself, longest first: the best an order within tiles can do, knowable only
afterwards).

`--tile-problems N` regroups the problems, in the atlas's order, into tiles of N (what another
tile_size would give where a tile spans whole trailing dimensions, as the campaign's do).

Usage: warp_model.py ATLAS.h5 [--slots N] [--tile-problems N] (needs accepted_steps and
rejected_steps recorded)"""
import argparse
import itertools

import h5py
import numpy as np

p = argparse.ArgumentParser()
p.add_argument("atlas")
p.add_argument("--slots", type=int, default=132 * 16, help="warps resident at once (default 132 x 16)")
p.add_argument("--warp", type=int, default=32)
p.add_argument("--tile-problems", type=int, default=0, help="tiles of this many problems in the atlas's order")
a = p.parse_args()

with h5py.File(a.atlas) as f:
    for name in ("accepted_steps", "rejected_steps"):
        if name not in f:
            raise SystemExit(f"{a.atlas}: no {name}: record it (output.fields) to model the warps")
    steps = f["accepted_steps"][()].astype(np.int64) + f["rejected_steps"][()].astype(np.int64)
    chunks = f["accepted_steps"].chunks or steps.shape
    dims = [d.label for d in f["accepted_steps"].dims]

W = a.warp


def tiles(cost):
    """The tiles of `cost` (an array shaped as the atlas's field), each as its boxes' values."""
    if a.tile_problems:  # rows of the trailing member axis kept whole, so orders can move it
        width = cost.shape[-1] if "member" in dims else 1
        rows, per = cost.reshape(-1, width), max(1, a.tile_problems // width)
        for s in range(0, len(rows), per):
            yield rows[s:s + per]
        return
    ranges = [range(0, n, c) for n, c in zip(cost.shape, chunks)]
    for start in itertools.product(*ranges):
        yield cost[tuple(slice(s, s + c) for s, c in zip(start, chunks))]


def warps(flat):
    n = -(-len(flat) // W) * W
    padded = np.zeros(n, dtype=np.int64)
    padded[:len(flat)] = flat
    return padded.reshape(-1, W)


def makespan(costs, slots):
    """Warps started in their order (as a grid's blocks are, and as resident threads take
    problems from a queue) onto `slots` resident places: when the last one ends."""
    if len(costs) <= slots:
        return costs.max()
    import heapq
    ends = [0] * slots
    for c in costs:
        heapq.heapreplace(ends, ends[0] + c)
    return max(ends)


def outer_longest_first(cost):
    """The outermost axis's slices (the campaign's frequency pairs) in the order of their mean
    cost, longest first: a stand-in for an order known before the scan (a pair's global period
    in forcing periods), the problems inside each slice as scanned."""
    return cost[np.argsort(-cost.reshape(cost.shape[0], -1).mean(axis=1), kind="stable")]


orders = {"atlas": (lambda c: c, lambda t: t.ravel())}
if "member" in dims:
    orders["members-outer"] = (lambda c: c, lambda t: np.moveaxis(t, t.ndim - 1, 0).ravel())
orders["outer-longest-first"] = (outer_longest_first, lambda t: t.ravel())
orders["sorted"] = (lambda c: c, lambda t: np.sort(t.ravel())[::-1])

print(f"{a.atlas}: {steps.size} problems, {steps.sum()} attempted steps; per problem mean {steps.mean():.1f}, "
      f"median {np.median(steps):.0f}, 99th percentile {np.percentile(steps, 99):.0f}, largest {steps.max()}")
shape = f"{a.tile_problems} problems" if a.tile_problems else " x ".join(map(str, chunks))
print(f"tiles of {shape} ({' x '.join(dims)}); {W} lanes a warp, {a.slots} warps resident")
for name, (scan_order, tile_order) in orders.items():
    work = busy = time = 0
    for t in tiles(scan_order(steps)):
        w = warps(tile_order(t))
        longest = w.max(axis=1)
        work += w.sum()
        busy += W * longest.sum()
        time += makespan(longest, a.slots)
    print(f"  {name:20s} SIMT efficiency {work / busy:.3f}; the tiles one after another {time:.4g} warp steps, "
          f"{time / (work / W / a.slots):.2f} x the work spread evenly over the slots")
