#!/usr/bin/python3
"""Whether two atlases hold the same datasets, bit for bit (values and attributes of every
dataset and group; the file-level attributes `created` and `history`, which say when and by
which command it was made, and the run log beside the file aside).
Usage: atlas_same.py [--across-builds] A.h5 B.h5 -- exit 0 when they are the same, 1 (naming
the first difference) when not. --across-builds: atlases of two builds of odeatlas, which
differ only where the atlas names its build (/progress/tile_build and the source hashes in
`resolved_problem`): those aside."""
import re
import sys

import h5py
import numpy as np


across_builds = "--across-builds" in sys.argv
paths = [a for a in sys.argv[1:] if a != "--across-builds"]


def build_free(name, key, text):
    if key == "resolved_problem":
        return re.sub(r"(model_source|numerical_core)=[0-9a-f]+", r"\1=*", text)
    return text


def contents(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            attrs = {k: repr(np.asarray(v).tolist()) for k, v in obj.attrs.items()
                     if k not in ("created", "history", "DIMENSION_LIST", "REFERENCE_LIST")}  # references: file addresses
            if across_builds:
                attrs = {k: build_free(name, k, v) for k, v in attrs.items()}
                if name == "progress/tile_build":
                    return
            data = None
            if isinstance(obj, h5py.Dataset):
                v = obj[()]
                data = repr(np.asarray(v).tolist()) if np.asarray(v).dtype == object else np.asarray(v).tobytes()
            out[name] = (data, attrs)
        f.visititems(visit)
    return out


a, b = contents(paths[0]), contents(paths[1])
if a.keys() != b.keys():
    sys.exit(f"different datasets: {sorted(set(a) ^ set(b))}")
for name in sorted(a):
    if a[name] != b[name]:
        sys.exit(f"{name} differs")
print(f"same: {len(a)} datasets and groups")
