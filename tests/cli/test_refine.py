#!/usr/bin/python3
"""Adaptive scans (docs/jobs.md, "Adaptive scans"): levels refined from the atlas's own values,
the same whatever the ranks, tiles or kills, refinable further, with a ceiling, and checked.

The reference is a uniform scan of the finest lattice: every problem a refined level computes
is the same problem as that scan's at the same lattice point (a linspace axis's values are
written as the fine linspace writes them), so the levels must hold its values bit for bit.
Usage: test_refine.py PATH/TO/odeatlas"""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

BIN = sys.argv.pop(1) if len(sys.argv) > 1 else "odeatlas"
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")

VALVE = """title = "valve, k = 1 impact map, refined"
model = "pressure_relief_valve"
[initial_state]
y1 = 0.0
[[axes]]
name = "y3"
linspace = [7.5, 10.0, {n}]
[[axes]]
name = "y2"
linspace = [0.0, 1.0, {n}]
[solver]
method = "rkck45"
rtol = 1e-10
atol = 1e-10
[protocol]
t_end = 200.0
stop_event = "impact"
stop_count = 2
[output]
fields = ["status", "event_state", "event_counts", "y0"]
components = {components}
tile_size = {tile}
{extra}"""

REFINE = """
[refine]
levels = {levels}
{more}
[[refine.fields]]
field = "event_state"
component = "y2"
rule = "jump"
threshold = 0.2
"""


def odeatlas(*args, check=True, np=1):
    cmd = [BIN, *args] if np == 1 else ["mpirun", "-np", str(np), BIN, *args]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=ENV)
    if check and p.returncode != 0:
        raise AssertionError(f"odeatlas {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return p


def contents(path):
    """Every dataset of the atlas but the provenance of its tiles (which host, which build)."""
    import h5py
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.split("/")[-1].startswith(("tile_backend", "tile_build", "tile_host")):
                out[name] = obj[()]
        f.visititems(visit)
    return out


class Refine(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-refine-")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def job(self, name, n=33, tile=256, levels=2, more="", refine=True, extra="", components='["y2"]'):
        path = os.path.join(self.dir, name + ".toml")
        with open(path, "w") as f:
            f.write(VALVE.format(n=n, tile=tile, components=components,
                                 extra=extra + (REFINE.format(levels=levels, more=more) if refine else "")))
        return path

    def out(self, name):
        path = os.path.join(self.dir, name + ".h5")
        for p in (path, path + ".runlog"):
            if os.path.exists(p):
                os.remove(p)
        return path

    def assertSameAtlas(self, a, b, progress=True):
        ca, cb = contents(a), contents(b)
        if not progress:
            ca = {k: v for k, v in ca.items() if "progress" not in k}
            cb = {k: v for k, v in cb.items() if "progress" not in k}
        self.assertEqual(sorted(ca), sorted(cb))
        import numpy as np
        differ = [k for k in ca if not np.array_equal(ca[k], cb[k])]
        self.assertEqual(differ, [], f"{a} and {b} differ")

    def test_levels_are_the_uniform_fine_scan(self):
        """Each batch's points hold the uniform 129 x 129 scan's values there, bit for bit, and
        no lattice point is computed twice; the levels follow the jumps of the field. Without
        following the front, each level is one batch of the cells whose corners jump; followed,
        every refined cell holds a jump (on the fine lattice, inside or on its border)."""
        import h5py
        import numpy as np
        fine = self.out("fine")
        odeatlas("run", self.job("fine", n=129, refine=False), "--out", fine)
        with h5py.File(fine) as u:
            reference = u["event_state"][:, :, 0]
            y3, y2 = u["y3"][:], u["y2"][:]
        counts = {}
        for follow in ("false", "true"):
            atlas = self.out("levels_" + follow)
            odeatlas("run", self.job("levels_" + follow, more=f"follow = {follow}"), "--out", atlas)
            with h5py.File(atlas) as a:
                self.assertTrue(np.array_equal(a["event_state"][:, :, 0], reference[::4, ::4]))
                seen = set((i, j) for i in range(0, 129, 4) for j in range(0, 129, 4))
                batches = sorted(a["levels"], key=int)
                levels = [int(a[f"levels/{b}"].attrs["level"]) for b in batches]
                if follow == "false":
                    self.assertEqual(levels, [1, 2])
                else:
                    self.assertGreater(len(levels), 2)
                    self.assertEqual(sorted(set(levels)), [1, 2])
                for batch, level in zip(batches, levels):
                    g = a[f"levels/{batch}"]
                    scale = g.attrs["scale"]
                    self.assertEqual(scale, 2 ** level)
                    i, j = g["lattice_i"][:] * (4 // scale), g["lattice_j"][:] * (4 // scale)
                    self.assertTrue(np.array_equal(g["event_state"][:, 0], reference[i, j]), f"batch {batch}")
                    self.assertTrue(np.array_equal(g["y3"][:], y3[i]))
                    self.assertTrue(np.array_equal(g["y2"][:], y2[j]))
                    points = set(zip(i.tolist(), j.tolist()))
                    self.assertEqual(len(points), len(i))
                    self.assertFalse(points & seen, "a point computed twice")
                    seen |= points
                    cells = g["refined_cells"][:]
                    self.assertGreater(len(cells), 0)
                    coarse = 4 // (scale // 2)
                    for ci, cj in cells[:: max(1, len(cells) // 50)]:
                        if follow == "false":  # corners differing by more than the threshold
                            v = reference[[ci * coarse, ci * coarse, (ci + 1) * coarse, (ci + 1) * coarse],
                                          [cj * coarse, (cj + 1) * coarse, cj * coarse, (cj + 1) * coarse]]
                        else:
                            v = reference[ci * coarse:(ci + 1) * coarse + 1, cj * coarse:(cj + 1) * coarse + 1]
                        self.assertGreater(np.nanmax(v) - np.nanmin(v), 0.2)
                self.assertLess(len(seen), 0.6 * 129 * 129)
                counts[follow] = len(seen)
        self.assertGreater(counts["true"], counts["false"])

    def test_same_atlas_for_any_ranks_and_tiles(self):
        a, b, c = self.out("np1"), self.out("np3"), self.out("tiles")
        odeatlas("run", self.job("np1"), "--out", a)
        odeatlas("run", self.job("np1"), "--out", b, "--progress-interval", "0", np=3)
        self.assertSameAtlas(a, b)
        odeatlas("run", self.job("tiles", tile=37), "--out", c)
        self.assertSameAtlas(a, c, progress=False)

    def test_ensemble_members_keyed_by_point(self):
        """Random initial states of refined points: the same for any -np and tile size, inside
        their range, and not those of level 0's problems."""
        import h5py
        import numpy as np
        extra = "[ensemble]\ncount = 2\nseed = 5\nranges.y1 = [0.0, 0.01]\n"
        a, b = self.out("ens1"), self.out("ens3")
        both = '["y1", "y2"]'
        odeatlas("run", self.job("ens1", n=17, extra=extra, components=both), "--out", a)
        odeatlas("run", self.job("ens3", n=17, tile=6, extra=extra, components=both), "--out", b, "--progress-interval", "0", np=3)
        self.assertSameAtlas(a, b, progress=False)
        with h5py.File(a) as f:
            self.assertEqual([d.label for d in f["levels/1/y0"].dims], ["point", "member", "component"])
            level0 = f["y0"][:, :, :, 0].ravel()
            for batch in f["levels"]:
                y1 = f[f"levels/{batch}/y0"][:, :, 0]
                self.assertTrue(((y1 >= 0) & (y1 < 0.01)).all())
                self.assertFalse(np.array_equal(y1[:, 0], y1[:, 1]))
                self.assertEqual(len(set(y1.ravel()) & set(level0)), 0, "a refined point drew level 0's numbers")
                self.assertEqual(len(set(y1.ravel())), y1.size)

    def test_kill_during_a_level_resumes_to_the_same_atlas(self):
        whole = self.out("whole")
        job = self.job("kill", n=129, tile=64, levels=3)
        with open(job, "r+") as f:  # the 4th impact: long enough a level to be killed in
            text = f.read().replace("stop_count = 2", "stop_count = 4")
            f.seek(0)
            f.write(text)
            f.truncate()
        odeatlas("run", job, "--out", whole)
        killed = self.out("killed")
        with subprocess.Popen([BIN, "run", job, "--out", killed, "--progress-interval", "0"], stderr=subprocess.PIPE, text=True,
                              env=ENV) as p:
            for line in p.stderr:
                if "new points of level 3" in line:
                    time.sleep(0.1)
                    p.send_signal(signal.SIGKILL)
                    break
            p.wait()
        self.assertEqual(p.returncode, -signal.SIGKILL)
        status = odeatlas("status", killed).stdout
        self.assertIn("level 3:", status)
        self.assertIn("incomplete", status)
        r = odeatlas("run", job, "--out", killed)
        self.assertIn("resuming", r.stderr)
        self.assertSameAtlas(whole, killed, progress=False)

    def test_refine_a_finished_atlas_further(self):
        once, twice = self.out("once"), self.out("twice")
        odeatlas("run", self.job("once"), "--out", once)
        odeatlas("run", self.job("twice", levels=1), "--out", twice)
        status = odeatlas("status", twice).stdout
        self.assertIn("level 1:", status)
        self.assertNotIn("level 2:", status)
        r = odeatlas("run", self.job("twice", levels=2), "--out", twice)
        self.assertIn("new points of level 2", r.stderr)
        self.assertNotIn("batch 1 added", r.stderr)
        self.assertSameAtlas(once, twice, progress=False)
        # Another rule over the same atlas: its levels no longer follow from it.
        with open(self.job("rules", levels=3)) as f:
            text = f.read().replace("threshold = 0.2", "threshold = 0.5")
        with open(os.path.join(self.dir, "rules.toml"), "w") as f:
            f.write(text)
        before = contents(twice)
        r = odeatlas("run", os.path.join(self.dir, "rules.toml"), "--out", twice, check=False)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("batch 1", r.stderr)
        self.assertIn("rules", r.stderr)
        after = contents(twice)
        self.assertEqual(sorted(before), sorted(after))
        r = odeatlas("run", self.job("factor", levels=3, more="factor = 3"), "--out", twice, check=False)
        self.assertEqual(r.returncode, 2)
        self.assertIn("refine.factor", r.stderr)
        # Not following the front over levels that followed it: refused too, the atlas unchanged.
        r = odeatlas("run", self.job("nofollow", levels=2, more="follow = false"), "--out", twice, check=False)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("rules", r.stderr)
        after = contents(twice)
        import numpy as np
        self.assertEqual(sorted(before), sorted(after))
        self.assertTrue(all(np.array_equal(before[k], after[k]) for k in before))

    def test_a_disk_without_room_for_the_batch_is_said_before_any_write(self):
        """A batch is written into the atlas in place (through a rollback journal): with room for
        level 0 and the journal's allowance but not for the batch, the run says so before any
        file work and level 0 stays as it was."""
        plain = self.out("size_probe")
        odeatlas("run", self.job("size_probe", refine=False), "--out", plain)
        size = os.path.getsize(plain)
        where = os.path.join(self.dir, "small_disk")
        os.makedirs(where, exist_ok=True)
        m = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={(size + (1 << 20)) // 4096 * 4096 + 8192}", "tmpfs", where],
                           capture_output=True, text=True)
        if m.returncode != 0:
            self.skipTest("cannot mount a tmpfs here (not root?): " + m.stderr.strip())
        try:
            out = os.path.join(where, "refined.h5")
            p = odeatlas("run", self.job("small_disk"), "--out", out, check=False)
            self.assertNotEqual(p.returncode, 0, p.stderr)
            self.assertIn("no space left on tmpfs (mounted at", p.stderr)
            self.assertIn("to add batch 1 to " + out, p.stderr)
            self.assertIn("nothing was written", p.stderr)
            self.assertEqual(sorted(os.listdir(where)), ["refined.h5", "refined.h5.runlog"])
            import h5py
            import numpy as np
            with h5py.File(out) as a, h5py.File(plain) as b:
                self.assertNotIn("levels", a)
                self.assertTrue(np.array_equal(a["event_state"][()], b["event_state"][()]))
        finally:
            subprocess.run(["umount", where])

    def fault_trials(self, name, variable, steps):
        """Runs the refined job with the fault hook `variable` (src/atlas/atlas_journal.hpp) at
        each of `steps` (the durable steps of the batches' additions, counted over the run), then
        resumes: the atlas each fault leaves holds whole batches only (each as the uninterrupted
        run has it, but for the tiles not yet computed), and the resumed one is that run's."""
        import h5py
        whole = self.out(name + "_whole")
        job = self.job(name, n=17, tile=64, levels=3)
        odeatlas("run", job, "--out", whole)
        reference = contents(whole)
        outcomes = []
        for step in steps:
            atlas = self.out(name)
            env = dict(ENV, **{variable: str(step)})
            p = subprocess.run([BIN, "run", job, "--out", atlas, "--progress-interval", "0"], capture_output=True, text=True,
                               timeout=120, env=env)
            outcomes.append(p.returncode)
            if p.returncode == 0:
                continue  # the step lies beyond the run's last
            if variable == "ODEATLAS_FAULT_ENOSPC_AT":
                self.assertNotIn(p.returncode, (0, -signal.SIGKILL), p.stderr)
                self.assertIn("no space left on", p.stderr)
                self.assertIn("the atlas is as it was", p.stderr)
                self.assertFalse(os.path.exists(atlas + ".journal"))
            else:
                self.assertEqual(p.returncode, -signal.SIGKILL, p.stderr)
                self.assertTrue(os.path.exists(atlas + ".journal"), f"step {step}")  # killed inside a batch's addition
                s = odeatlas("status", atlas).stdout
                self.assertIn("rolled back: a batch addition that did not finish", s)
                self.assertFalse(os.path.exists(atlas + ".journal"))
            with h5py.File(atlas) as f:  # whole batches: every dataset of each there, as big as the reference's
                for batch in f.get("levels", {}):
                    group = f"levels/{batch}"
                    names = sorted(k for k in reference if k.startswith(group + "/"))
                    have = []
                    f[group].visititems(lambda n, o: have.append(f"{group}/{n}") if isinstance(o, h5py.Dataset) else None)
                    have = sorted(k for k in have if not k.split("/")[-1].startswith(("tile_backend", "tile_build", "tile_host")))
                    self.assertEqual(have, names, f"step {step}: batch {batch}")
            r = odeatlas("run", job, "--out", atlas)
            self.assertSameAtlas(whole, atlas, progress=False)
        return outcomes

    def test_marks_read_in_blocks_through_a_tiny_cache_are_the_same(self):
        """Rank 0 reads the driving values in blocks through a bounded cache
        (ODEATLAS_MARKING_CACHE_BYTES, ODEATLAS_MARKING_BLOCK_VALUES; 256 MiB and 2^20 values by
        default): blocks of 40 values (level 0's planes cut into pieces, each batch's points too)
        through a cache of three, gives the same batches, an ensemble's members and a component's
        entry included."""
        job = self.job("tiny_cache", n=33, tile=64, levels=3, components='["y1", "y2"]',
                       extra='[ensemble]\ncount = 3\nseed = 5\n[ensemble.ranges]\ny1 = [0.0, 0.001]\n')
        default, tiny = self.out("cache_default"), self.out("cache_tiny")
        odeatlas("run", job, "--out", default)
        env = dict(ENV, ODEATLAS_MARKING_CACHE_BYTES=str(3 * 40 * 8), ODEATLAS_MARKING_BLOCK_VALUES="40")
        p = subprocess.run([BIN, "run", job, "--out", tiny], capture_output=True, text=True, timeout=300, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertSameAtlas(default, tiny, progress=False)

    def test_killed_while_adding_a_batch_the_atlas_is_as_it_was(self):
        """kill -9 at 24 durable steps of the batches' additions (the journal's records, the
        atlas's writes, the commit), spread over the whole run's additions."""
        outcomes = self.fault_trials("journal_kill", "ODEATLAS_FAULT_KILL_AT", [1, 2, 3, 5, 8, 13, 21, 34, 40, 47, 55, 62, 70, 89,
                                                                                  100, 120, 144, 160, 200, 233, 260, 300, 377, 420])
        self.assertGreaterEqual(outcomes.count(-signal.SIGKILL), 20, outcomes)

    def test_a_disk_that_fills_while_adding_a_batch_names_it_and_loses_nothing(self):
        outcomes = self.fault_trials("journal_full", "ODEATLAS_FAULT_ENOSPC_AT", [1, 4, 30, 90])
        self.assertGreaterEqual(len([c for c in outcomes if c != 0]), 3, outcomes)

    def test_ceiling(self):
        import h5py
        atlas = self.out("ceiling")
        r = odeatlas("run", self.job("ceiling", levels=3, more="max_problems = 5000"), "--out", atlas)
        self.assertIn("refine.max_problems = 5000", r.stderr)
        with h5py.File(atlas) as f:
            total = f.attrs["problem_count"] + sum(f[f"levels/{k}"].attrs["problem_count"] for k in f["levels"])
            self.assertLessEqual(total, 5000)
            self.assertIn("1", f["levels"])
            self.assertNotIn(3, [f[f"levels/{k}"].attrs["level"] for k in f["levels"]])

    def test_a_field_that_never_changes_refines_nothing(self):
        import h5py
        atlas = self.out("flat")
        job = self.job("flat", refine=False) + ""
        with open(job, "a") as f:
            f.write('\n[refine]\nlevels = 2\n[[refine.fields]]\nfield = "status"\n')
        r = odeatlas("run", job, "--out", atlas)
        self.assertIn("mark no cell of level 0", r.stderr)
        with h5py.File(atlas) as f:
            self.assertNotIn("levels", f)

    def test_bad_tables(self):
        base = VALVE.format(n=9, tile=64, components='["y2"]', extra="")
        existing = self.out("existing")
        odeatlas("run", self.job("existing", n=9, levels=1), "--out", existing)
        before = contents(existing)
        cases = [
            ('[refine]\nlevels = 2\n[[refine.fields]]\nfield = "speed"\n', "refine.fields[0].field", "unknown field 'speed'"),
            ('[refine]\nlevels = 2\nfactor = 1\n[[refine.fields]]\nfield = "status"\n', "refine.factor", "out of range"),
            ('[refine]\nlevels = 0\n[[refine.fields]]\nfield = "status"\n', "refine.levels", "out of range"),
            ('[refine]\nlevels = 2\n[[refine.fields]]\nfield = "event_state"\ncomponent = "y2"\nrule = "change"\n',
             "refine.fields[0].rule", "continuous"),
            ('[refine]\nlevels = 2\n[[refine.fields]]\nfield = "event_state"\ncomponent = "y2"\nrule = "jump"\n',
             "refine.fields[0].threshold", "required"),
            ('[refine]\nlevels = 2\n[[refine.fields]]\nfield = "event_state"\ncomponent = "y2"\nrule = "jump"\nthreshold = -1\n',
             "refine.fields[0].threshold", "> 0"),
            ('[refine]\nlevels = 2\n[[refine.fields]]\nfield = "max"\ncomponent = "y2"\nrule = "jump"\nthreshold = 1\n',
             "refine.fields[0].field", "output.fields"),
            ('[refine]\nlevels = 2\n[[refine.fields]]\nfield = "event_state"\nrule = "jump"\nthreshold = 1\n',
             "refine.fields[0].component", "required"),
            ('[refine]\nlevels = 2\naxes = ["y3", "mu"]\n[[refine.fields]]\nfield = "status"\n', "refine.axes[1]", "not an axis"),
            ('[refine]\nlevels = 2\ndepth = 3\n[[refine.fields]]\nfield = "status"\n', "refine.depth", "unknown key"),
            ('[refine]\nlevels = 2\nfollow = 1\n[[refine.fields]]\nfield = "status"\n', "refine.follow", "true or false"),
            ('[refine]\nlevels = 2\n', "refine.fields", "required"),
            ('[refine]\nlevels = 2\nmax_problems = 10\n[[refine.fields]]\nfield = "status"\n', "refine.max_problems", "below"),
            ('[refine]\nlevels = 2\n[[refine.fields]]\nfield = "status"\nrule = "steps"\n', "refine.fields[0].rule", "not a rule"),
        ]
        for table, key, words in cases:
            with self.subTest(key=key, words=words):
                path = os.path.join(self.dir, "bad.toml")
                with open(path, "w") as f:
                    f.write(base + table)
                r = odeatlas("run", path, "--out", existing, check=False)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn(key, r.stderr)
                self.assertIn(words, r.stderr)
                self.assertIn("bad.toml:", r.stderr)
        self.assertSameAtlas(existing, existing)
        after = contents(existing)
        import numpy as np
        self.assertEqual(sorted(before), sorted(after))
        self.assertTrue(all(np.array_equal(before[k], after[k]) for k in before))
        r = odeatlas("run", self.job("setlevels", n=9), "--out", self.out("setlevels"), "--set", "refine.levels=0", check=False)
        self.assertEqual(r.returncode, 2)
        self.assertIn("refine.levels", r.stderr)

    def test_render_and_grazing_read_the_composite(self):
        """`render` draws the finest composite (and level 0 alone, and the levels' borders);
        `grazing` finds the uniform fine scan's grazing lines in it: every point of its lines within a
        fine cell of the uniform scan's, and the uniform scan's (but for a few points where the
        coarse level 0 hid a line's end) within a cell of its."""
        import json
        import numpy as np
        from scipy.spatial import cKDTree
        fine, atlas = self.out("gfine"), self.out("grefined")
        odeatlas("run", self.job("gfine", n=129, refine=False), "--out", fine)
        with open(self.job("grefined"), "r+") as f:
            text = f.read().replace("threshold = 0.2", "threshold = 0.1")
            f.seek(0)
            f.write(text)
            f.truncate()
        odeatlas("run", os.path.join(self.dir, "grefined.toml"), "--out", atlas)
        for extra in ([], ["--level", "0"], ["--level-boundaries"]):
            png = os.path.join(self.dir, "composite.png")
            odeatlas("render", atlas, "--field", "event_state", "--abs", "--out", png, *extra)
            self.assertGreater(os.path.getsize(png), 1000)
        found = {}
        for name, path in (("fine", fine), ("refined", atlas)):
            out = os.path.join(self.dir, name + "_lines.json")
            odeatlas("grazing", path, "--out", out, "--line-depth", "0", "--trace-waves", "0", "--refine", "0")
            with open(out) as f:
                j = json.load(f)
            self.assertEqual(j["x"]["size"], 129)
            found[name] = np.array([p for line in j["lines"] for p in line["points"]]) / [1.0 / 128, 2.5 / 128]
        self.assertGreater(len(found["fine"]), 100)
        a, b = found["fine"], found["refined"]
        self.assertLessEqual(cKDTree(a).query(b)[0].max(), 1.0)
        missed = cKDTree(b).query(a)[0]
        self.assertLessEqual(np.percentile(missed, 99), 1.0)
        self.assertLessEqual(missed.max(), 2.0)

    def test_xarray_reads_a_level(self):
        import xarray as xr
        atlas = self.out("xr")
        odeatlas("run", self.job("xr", n=17), "--out", atlas)
        for engine in ("h5netcdf", "netcdf4"):
            with xr.open_dataset(atlas, group="levels/1", engine=engine) as ds:
                self.assertEqual(ds["event_state"].dims, ("point", "component"))
                self.assertIn("y2", ds.coords)
                self.assertIn("y3", ds.coords)
                self.assertEqual(ds["y2"].dims, ("point",))
                self.assertEqual(int(ds.attrs["level"]), 1)


if __name__ == "__main__":
    unittest.main()
