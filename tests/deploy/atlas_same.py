#!/usr/bin/python3
"""Whether two atlases hold the same datasets, bit for bit (values and attributes of every
dataset and group; the file-level attribute `created` and the run log beside the file aside).
Usage: atlas_same.py A.h5 B.h5 -- exit 0 when they are the same, 1 (naming the first
difference) when not."""
import sys

import h5py
import numpy as np


def contents(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            attrs = {k: repr(np.asarray(v).tolist()) for k, v in obj.attrs.items()
                     if k not in ("created", "DIMENSION_LIST", "REFERENCE_LIST")}  # references: file addresses
            data = None
            if isinstance(obj, h5py.Dataset):
                v = obj[()]
                data = repr(np.asarray(v).tolist()) if np.asarray(v).dtype == object else np.asarray(v).tobytes()
            out[name] = (data, attrs)
        f.visititems(visit)
    return out


a, b = contents(sys.argv[1]), contents(sys.argv[2])
if a.keys() != b.keys():
    sys.exit(f"different datasets: {sorted(set(a) ^ set(b))}")
for name in sorted(a):
    if a[name] != b[name]:
        sys.exit(f"{name} differs")
print(f"same: {len(a)} datasets and groups")
