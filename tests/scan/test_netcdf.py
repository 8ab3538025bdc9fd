#!/usr/bin/python3
"""The atlas as netCDF-4 readers see it: xarray with both of its engines (h5netcdf and the netCDF
library's netCDF4) and ncdump, on the demo atlas, a Keller-Miksis atlas with an ensemble and
sections and a valve atlas with events. Every field keeps its named dimensions, each with the
coordinate values odeatlas computed; what reads as missing is exactly what has no value; status
decodes to names through its flags; problems not computed yet read as missing in every field;
and an atlas of the first layout converts (`odeatlas upgrade`), its results kept.
Usage: test_netcdf.py ODEATLAS"""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import h5py
import numpy as np
import xarray as xr

BIN = sys.argv.pop(1)
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
JOBS = os.path.join(ROOT, "jobs")
FIXTURE = os.path.join(ROOT, "tests", "data", "atlas1_duffing.h5")
FIXTURE_JOB = os.path.join(ROOT, "tests", "data", "atlas1_duffing.toml")
ENGINES = ("h5netcdf", "netcdf4")
INT_FILL = {np.dtype("int8"): -1, np.dtype("int32"): -2147483647, np.dtype("int64"): -9223372036854775806}
STATUS_NAMES = ["completed", "event_limit", "max_steps", "step_underflow", "non_finite", "chatter", "time_limit"]


def odeatlas(*args, expect=0):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=600)
    if expect is not None and p.returncode != expect:
        raise AssertionError(f"odeatlas {' '.join(args)}: exit {p.returncode} (wanted {expect}): {p.stderr[-1500:]}")
    return p


def scan(job, out, *sets):
    args = ["run", job, "--out", out, "--backend", "cpu", "--progress-interval", "0"]
    for s in sets:
        args += ["--set", s]
    odeatlas(*args)


def raw_fields(path):
    """Every field as h5py reads it (the datasets with a `dimensions` attribute), its values raw."""
    with h5py.File(path, "r") as f:
        return {k: (f[k][()], [d.decode() if isinstance(d, bytes) else d for d in f[k].attrs["dimensions"]])
                for k in f if isinstance(f[k], h5py.Dataset) and "dimensions" in f[k].attrs}


def no_value(raw):
    """Entries that hold the fill value: NaN, or the documented integer sentinel."""
    return np.isnan(raw) if raw.dtype.kind == "f" else raw == INT_FILL[raw.dtype]


class Atlases(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="odeatlas-netcdf-")
        cls.demo = os.path.join(cls.tmp, "duffing.h5")
        scan(os.path.join(JOBS, "demo_duffing.toml"), cls.demo, "protocol.transient_periods=20")
        cls.km = os.path.join(cls.tmp, "km.h5")
        scan(os.path.join(JOBS, "km_dual_4_3_demo.toml"), cls.km, "protocol.transient_periods=128", "protocol.recorded_periods=8",
             "axes.0.linspace=[0.2, 2.0, 6]", "axes.1.linspace=[0.0, 2.0, 5]", "ensemble.count=4", "ensemble.seed=3",
             "ensemble.ranges.y1=[0.8, 1.3]", "output.tile_size=40",
             'output.fields=["status", "sections", "period", "attractor", "attractor_count", "basin_share", "collapse", "max"]')
        cls.valve = os.path.join(cls.tmp, "valve.h5")
        scan(os.path.join(JOBS, "prv_grazing_demo.toml"), cls.valve, "axes.0.linspace=[7.5, 10.0, 12]",
             "axes.1.linspace=[0.0, 1.0, 10]", "protocol.t_end=20.0", "output.tile_size=40",
             'output.fields=["status", "event_time", "event_state", "event_counts", "min_speed", "max", "time_of_max"]')
        cls.ball = os.path.join(cls.tmp, "ball.h5")  # a short time limit: some balls never land
        scan(os.path.join(JOBS, "demo_bouncing_ball.toml"), cls.ball, "protocol.t_end=0.45", "axes.0.linspace=[0.1, 0.9, 5]",
             "ensemble.count=8", "output.tile_size=8",
             'output.fields=["status", "event_time", "event_state", "event_counts", "max", "min_speed"]')
        cls.atlases = (cls.demo, cls.km, cls.valve, cls.ball)
        cls.axes = {  # the job's axis values, computed here
            cls.demo: {"a": np.linspace(0.2, 6.0, 64), "omega": 10 ** np.linspace(-0.3, 0.3, 48)},
            cls.km: {"pa1": np.linspace(0.2, 2.0, 6), "pa2": np.linspace(0.0, 2.0, 5), "member": np.arange(4)},
            cls.valve: {"y3": np.linspace(7.5, 10.0, 12), "y2": np.linspace(0.0, 1.0, 10)},
            cls.ball: {"r": np.linspace(0.1, 0.9, 5), "member": np.arange(8)},
        }

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def each(self):
        """(path, its fields as h5py reads them, the dataset as xarray reads it) for every atlas and engine."""
        out = []
        for path in self.atlases:
            raw = raw_fields(path)
            for engine in ENGINES:
                with xr.open_dataset(path, engine=engine) as ds:
                    out.append((f"{os.path.basename(path)} ({engine})", path, raw, ds.load()))
        return out

    def test_every_field_has_its_dimensions_and_their_coordinates(self):
        for label, path, raw, ds in self.each():
            with self.subTest(label):
                self.assertGreaterEqual(len(raw), 5)
                for name, (values, dims) in raw.items():
                    self.assertIn(name, ds.data_vars)
                    self.assertEqual(ds[name].dims, tuple(dims), name)
                    self.assertEqual(ds[name].shape, values.shape, name)
                    for d in dims:
                        self.assertIn(d, ds.coords, f"{name}: dimension {d} has no coordinate")
                for d, want in self.axes[path].items():
                    np.testing.assert_allclose(ds[d].values, want, rtol=1e-14, atol=1e-15, err_msg=d)
                self.assertEqual(list(ds["component"].values), [f"y{c}" for c in (1, 2)] if path != self.valve else ["y2"])
                if "section_time" in ds.coords:
                    self.assertEqual(ds["section_time"].size, 8)
                if "collapse" in ds:
                    self.assertEqual(list(ds["collapse_value"].values), ["y1_max", "y1_min_after_max"])
                if "event_counts" in ds:
                    self.assertEqual(list(ds["event"].values), ["impact", "turn"] if path == self.valve else ["impact"])

    def test_units_names_and_file_attributes(self):
        for label, path, _, ds in self.each():
            with self.subTest(label):
                for name in ds.data_vars:
                    self.assertIn("long_name", ds[name].attrs, name)
                    if name not in ("status", "attractor"):  # codes and indices have no units
                        self.assertIn("units", ds[name].attrs, name)
                for d in self.axes[path]:
                    self.assertIn("long_name", ds[d].attrs, d)
                for a in ("title", "history", "source", "Conventions"):
                    self.assertIn(a, ds.attrs)
                self.assertTrue(ds.attrs["Conventions"].startswith("CF-"))
                self.assertIn("odeatlas run", ds.attrs["history"])
        with xr.open_dataset(self.demo) as ds:
            self.assertEqual(ds["omega"].attrs["units"], "rad/time")    # the model's parameter units
            self.assertEqual(ds["a"].attrs["long_name"], "forcing amplitude")
            self.assertEqual(ds["max"].attrs["units"], "state")
        with xr.open_dataset(self.valve) as ds:                          # an initial-state axis
            self.assertEqual(ds["y2"].attrs["axis_kind"], "initial_state")
            self.assertTrue(ds["y2"].attrs["long_name"].startswith("y2(0)"))

    def test_missing_is_exactly_what_has_no_value(self):
        for label, path, raw, ds in self.each():
            with self.subTest(label):
                for name, (values, _) in raw.items():
                    np.testing.assert_array_equal(ds[name].isnull().values, no_value(values), err_msg=name)
                status = raw["status"][0]
                self.assertTrue((status >= 0).all())                         # complete atlases
                if path == self.ball:                                        # event fields without an event
                    counts = raw["event_counts"][0][..., 0]
                    self.assertTrue((counts == 0).any() and (counts > 0).any(), "the test needs problems with and without impacts")
                    np.testing.assert_array_equal(ds["event_time"].isnull().values, counts == 0)
                    for c in range(2):
                        np.testing.assert_array_equal(ds["event_state"].isnull().values[..., c], counts == 0)
                    np.testing.assert_array_equal(ds["event_counts"].isnull().values, np.zeros_like(counts[..., None], bool))
                if path == self.km:                                          # basin shares past the attractor count
                    n = raw["attractor_count"][0]
                    slots = np.arange(4)[None, None, :]
                    np.testing.assert_array_equal(ds["basin_share"].isnull().values, slots >= n[..., None])
                    self.assertTrue((n >= 1).any() and (n >= 2).any(), "the test needs grid points with one and more attractors")

    def test_status_decodes_to_names_through_its_flags(self):
        for label, path, raw, ds in self.each():
            with self.subTest(label):
                attrs = ds["status"].attrs
                meanings = dict(zip([int(v) for v in attrs["flag_values"]], attrs["flag_meanings"].split()))
                self.assertEqual(meanings, dict(enumerate(STATUS_NAMES)))
                counts = {}
                with h5py.File(path, "r") as f:
                    totals = f["progress/tile_status_counts"][()].sum(axis=0)
                for v in ds["status"].values.ravel():
                    counts[meanings[int(v)]] = counts.get(meanings[int(v)], 0) + 1
                self.assertEqual(counts, {STATUS_NAMES[s]: int(n) for s, n in enumerate(totals) if n})
        with xr.open_dataset(self.ball) as ds:                           # codes other than 0, by name
            names = ds["status"].attrs["flag_meanings"].split()
            self.assertEqual({names[int(v)] for v in ds["status"].values.ravel()}, {"event_limit", "time_limit"})
        with xr.open_dataset(self.valve, group="progress") as p:
            self.assertEqual(list(p["status_code"].values), STATUS_NAMES)
            self.assertEqual({s.decode() for s in p["tile_backend"].values}, {"cpu"})

    def test_ncdump_reads_every_atlas(self):
        for path in self.atlases:
            head = subprocess.run(["ncdump", "-h", path], capture_output=True, text=True)
            self.assertEqual(head.returncode, 0, head.stderr)
            self.assertIn("group: progress", head.stdout)
            self.assertNotIn("phony", head.stdout)
            whole = subprocess.run(["ncdump", path], capture_output=True, text=True)
            self.assertEqual(whole.returncode, 0, whole.stderr[-500:])


class UnfinishedAtlas(unittest.TestCase):
    def test_problems_not_computed_yet_read_as_missing_in_every_field(self):
        d = tempfile.mkdtemp(prefix="odeatlas-netcdf-partial-")
        atlas = os.path.join(d, "p.h5")
        p = subprocess.Popen([BIN, "run", os.path.join(JOBS, "prv_grazing_demo.toml"), "--out", atlas, "--backend", "cpu",
                              "--set", "axes.0.linspace=[7.0, 10.0, 384]", "--set", "axes.1.linspace=[0.0, 1.0, 384]",
                              "--set", "output.tile_size=64", "--set", 'output.fields=["status", "event_time", "event_state", '
                              '"event_counts", "min_speed", "accepted_steps"]'],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(600):
            time.sleep(0.02)
            if os.path.exists(atlas):
                line = [l for l in odeatlas("status", atlas, expect=None).stdout.splitlines() if l.startswith("tiles:")]
                if line and int(line[0].split()[1]) >= 8:
                    break
        p.send_signal(signal.SIGINT)
        self.assertEqual(p.wait(timeout=60), 75)
        raw = raw_fields(atlas)
        not_computed = raw["status"][0] == -1
        self.assertTrue(not_computed.any() and (~not_computed).any(), "the run was not cut mid-way")
        for engine in ENGINES:
            with xr.open_dataset(atlas, engine=engine) as ds:
                for name, (values, _) in raw.items():
                    null = ds[name].isnull().values
                    mask = not_computed.reshape(not_computed.shape + (1,) * (null.ndim - 2))
                    self.assertTrue(np.all(null | ~mask), f"{engine}: {name} has values where nothing was computed")
                    np.testing.assert_array_equal(null, no_value(values), err_msg=name)
                np.testing.assert_array_equal(ds["status"].isnull().values, not_computed)
                np.testing.assert_array_equal(ds["accepted_steps"].isnull().values, not_computed)
        shutil.rmtree(d)


class Upgrade(unittest.TestCase):
    """tests/data/atlas1_duffing.h5: an atlas of the first layout (made by cc2913c), tiles 1 and 4
    not done (their values unwritten)."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="odeatlas-upgrade-")
        self.old = os.path.join(self.dir, "old.h5")
        shutil.copy(FIXTURE, self.old)

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_commands_name_the_conversion_and_touch_nothing(self):
        before = open(self.old, "rb").read()
        for args in (["status", self.old], ["run", FIXTURE_JOB, "--out", self.old, "--backend", "cpu"],
                     ["render", self.old, "--field", "period", "--out", os.path.join(self.dir, "x.png")]):
            p = odeatlas(*args, expect=2)
            self.assertIn("odeatlas-atlas-1", p.stderr)
            self.assertIn(f"odeatlas upgrade {self.old}", p.stderr)
        self.assertEqual(open(self.old, "rb").read(), before)
        self.assertEqual(sorted(os.listdir(self.dir)), ["old.h5"])

    def test_conversion_keeps_results_identity_and_progress(self):
        new = os.path.join(self.dir, "new.h5")
        before = open(self.old, "rb").read()
        p = odeatlas("upgrade", self.old, "--out", new)
        self.assertIn("4 of 6 tiles done", p.stderr)
        self.assertEqual(open(self.old, "rb").read(), before)            # --out leaves the old one alone
        with h5py.File(self.old, "r") as a, h5py.File(new, "r") as b:
            self.assertEqual(b.attrs["odeatlas_format"], "odeatlas-atlas-2")
            for k in ("job_text", "job_hash", "job_source", "code_version", "resolved_settings", "resolved_problem", "created"):
                self.assertEqual(a.attrs[k], b.attrs[k], k)
            self.assertIn("converted", b.attrs["history"])
            self.assertIn("begun by odeatlas 0.1.0+cc2913c", b.attrs["history"])
            done = a["progress/tile_done"][()]
            np.testing.assert_array_equal(done, b["progress/tile_done"][()])
            np.testing.assert_array_equal(a["progress/tile_status_counts"][()], b["progress/tile_status_counts"][()])
            for n in ("tile_backend", "tile_build", "tile_host"):
                self.assertEqual(list(a["progress/" + n][()]), [bytes(b"".join(r)) for r in b["progress/" + n][()]], n)
            # tiles are (1 pair) x (2 k) x (3 members): tile t is pair t // 2, k 2 (t % 2) .. + 1
            for name in ("status", "period", "max", "sections", "attractor_count", "y0", "lyapunov"):
                va, vb = a[name][()], b[name][()]
                for t in range(6):
                    box = (t // 2, slice(2 * (t % 2), 2 * (t % 2) + 2))
                    if done[t]:
                        self.assertEqual(va[box].tobytes(), vb[box].tobytes(), f"{name}, tile {t}")
                    else:
                        self.assertTrue(no_value(vb[box]).all(), f"{name}, tile {t}: not done, so missing")
        for engine in ENGINES:
            with xr.open_dataset(new, engine=engine) as ds:
                self.assertEqual(ds["max"].dims, ("a+omega", "k", "member", "component"))
                np.testing.assert_array_equal(ds["a"].values, [0.3, 0.5, 0.7])   # the zipped axis's names
                np.testing.assert_array_equal(ds["omega"].values, [1.0, 1.2, 0.9])
                self.assertEqual(int(ds["status"].isnull().sum()), 12)
        self.assertEqual(subprocess.run(["ncdump", "-h", new], capture_output=True).returncode, 0)
        odeatlas("status", new)
        odeatlas("render", new, "--field", "max", "--out", os.path.join(self.dir, "max.png"))

    def test_in_place_then_resume_to_what_a_fresh_scan_makes(self):
        odeatlas("upgrade", self.old)
        self.assertIn("nothing to do", odeatlas("upgrade", self.old).stderr)
        self.assertEqual(sorted(f for f in os.listdir(self.dir) if not f.endswith(".runlog")), ["old.h5"])
        before = open(self.old, "rb").read()
        p = odeatlas("run", FIXTURE_JOB, "--out", self.old, "--backend", "cpu", "--progress-interval", "0", expect=None)
        if p.returncode == 2:
            # a later build whose numerical core, or whose resolved settings (a default such as
            # the tangent tolerance's), differ from cc2913c's: resuming is refused, as it must be,
            # and the atlas is left as it is
            self.assertRegex(p.stderr, "was begun on another resolved problem|was begun by a build that resolves "
                                       "this job to other settings")
            self.assertEqual(open(self.old, "rb").read(), before)
            return
        self.assertEqual(p.returncode, 0, p.stderr)
        fresh = os.path.join(self.dir, "fresh.h5")
        scan(FIXTURE_JOB, fresh)
        with h5py.File(self.old, "r") as a, h5py.File(fresh, "r") as b:
            names = []
            a.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
            self.assertGreater(len(names), 20)
            for n in names:
                if n != "progress/tile_build":                             # the builds differ
                    va, vb = a[n][()], b[n][()]
                    same = va.tolist() == vb.tolist() if va.dtype == object else va.tobytes() == vb.tobytes()
                    self.assertTrue(same, n)

    def test_damaged_or_foreign_files_are_refused(self):
        with h5py.File(self.old, "r+") as f:
            del f["period"]
        before = open(self.old, "rb").read()
        p = odeatlas("upgrade", self.old, expect=2)
        self.assertIn("damaged", p.stderr)
        self.assertIn("/period", p.stderr)
        self.assertEqual(open(self.old, "rb").read(), before)
        other = os.path.join(self.dir, "other.h5")
        with h5py.File(other, "w") as f:
            f["x"] = 1
        self.assertIn("not an odeatlas atlas", odeatlas("upgrade", other, expect=2).stderr)
        self.assertIn("no such file", odeatlas("upgrade", os.path.join(self.dir, "none.h5"), expect=2).stderr)
        self.assertEqual(sorted(os.listdir(self.dir)), ["old.h5", "other.h5"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
