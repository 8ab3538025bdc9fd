#!/usr/bin/python3
"""`odeatlas run` and `odeatlas status` end to end under mpirun: rank-count and tile-size
independence, kill -9 / SIGTERM / SIGUSR1 and resume to a bit-identical atlas, refusal of a
changed job, malformed jobs, and the atlas as h5py users see it (values against closed forms).
Usage: test_scans.py ODEATLAS MPIEXEC"""
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import h5py
import numpy as np

BIN, MPIEXEC = sys.argv.pop(1), sys.argv.pop(1)
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LONG = os.path.join(HERE, "long_job.toml")
HARMONIC = os.path.join(HERE, "harmonic_job.toml")
BALL = os.path.join(ROOT, "jobs", "demo_bouncing_ball.toml")
for k, v in {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
             "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMP_NUM_THREADS": "1"}.items():
    os.environ.setdefault(k, v)


def cmd(np_, job, out, *extra):
    base = [BIN, "run", job, "--out", out, "--backend", "cpu", "--progress-interval", "0", *extra]
    return base if np_ == 0 else [MPIEXEC, "-n", str(np_), *base]


def run(np_, job, out, *extra, expect=0):
    p = subprocess.run(cmd(np_, job, out, *extra), capture_output=True, text=True, timeout=600)
    if expect is not None and p.returncode != expect:
        raise AssertionError(f"exit {p.returncode} (wanted {expect}): {p.stderr[-2000:]}")
    return p


def file_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def assert_same(tc, a, b, skip=()):
    da, db = datasets(a), datasets(b)
    keys = [k for k in sorted(set(da) | set(db)) if not any(s in k for s in skip)]
    tc.assertTrue(keys)
    for k in keys:
        tc.assertIn(k, da, k)
        tc.assertIn(k, db, k)
        x, y = np.asarray(da[k]), np.asarray(db[k])
        tc.assertEqual(x.shape, y.shape, k)
        if x.dtype.kind == "f":
            tc.assertTrue(np.array_equal(x.view(np.uint8), y.view(np.uint8)), f"{k} differs bitwise")
        else:
            tc.assertTrue(np.array_equal(x, y), f"{k} differs")


class Scans(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-scans-")
        cls.clean = os.path.join(cls.dir, "clean.h5")
        t0 = time.time()
        run(1, LONG, cls.clean)
        cls.clean_seconds = time.time() - t0

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def path(self, name):
        p = os.path.join(self.dir, name)
        for f in (p, p + ".runlog"):
            if os.path.exists(f):
                os.remove(f)
        return p

    def test_rank_count_and_tile_size_do_not_change_the_atlas(self):
        for np_ in (0, 2, 3):
            out = self.path(f"np{np_}.h5")
            run(np_, LONG, out)
            assert_same(self, self.clean, out)
        out = self.path("tiles.h5")
        run(2, LONG, out, "--set", "output.tile_size=50")
        assert_same(self, self.clean, out, skip=("progress",))

    def test_load_per_rank_is_logged_and_reported(self):
        out = self.path("load.h5")
        p = run(3, LONG, out)
        self.assertRegex(p.stdout + p.stderr, r"load: 3 rank\(s\), tile compute per rank min [0-9.e+-]+ s, mean .* \(balance [01]\.\d+ = mean/max\)")
        s = subprocess.run([BIN, "status", "--ranks", out], capture_output=True, text=True, check=True).stdout
        self.assertIn("ranks:      3 rank(s)", s)
        lines = s.splitlines()
        head = next(i for i, l in enumerate(lines) if l.split()[:2] == ["rank", "tiles"])
        rows = [l.split() for l in lines[head + 1:head + 4]]
        self.assertEqual([r[0] for r in rows], ["0", "1", "2"])
        self.assertEqual(sum(int(r[1]) for r in rows), 64)      # every tile, once
        self.assertEqual(sum(int(r[2]) for r in rows), 1024)    # every problem, once
        self.assertAlmostEqual(sum(float(r[4].rstrip("%")) for r in rows), 100.0, delta=0.2)
        compute = float(next(l for l in lines if l.startswith("elapsed:")).split("(")[1].split()[0])
        self.assertAlmostEqual(sum(float(r[3]) for r in rows), compute, delta=0.01 * compute + 1e-3)

    def test_atlas_comparison_without_h5py_agrees(self):
        # tests/lib/atlas_same.sh (h5diff, for GPU machines) against the h5py comparison here
        same = os.path.join(ROOT, "tests", "lib", "atlas_same.sh")
        out = self.path("np2_compare.h5")
        run(2, LONG, out)
        p = subprocess.run(["bash", same, self.clean, out], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertIn("same:", p.stdout)
        changed = self.path("changed_compare.h5")
        run(0, LONG, changed, "--set", "solver.rtol=1e-7")
        p = subprocess.run(["bash", same, self.clean, changed], capture_output=True, text=True)
        self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
        self.assertIn("job_hash", p.stdout)
        p = subprocess.run(["bash", same, self.clean, self.path("absent.h5")], capture_output=True, text=True)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)

    def test_worker_threads_do_not_change_the_atlas_and_stop_cleanly(self):
        # --workers N: N tiles in flight per rank (the CUDA default is 2), each on its own backend
        for np_, workers in ((0, 3), (2, 2)):
            out = self.path(f"workers{np_}.h5")
            run(np_, LONG, out, "--workers", str(workers))
            assert_same(self, self.clean, out)
        out = self.path("workers_term.h5")
        p = subprocess.Popen(cmd(0, LONG, out, "--workers", "2"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        time.sleep(0.15 * self.clean_seconds + 0.1)  # two workers: about half the one-rank time
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=300)
        self.assertEqual(p.returncode, 75, err[-1500:])
        run(0, LONG, out, "--workers", "2")
        assert_same(self, self.clean, out)
        run(0, LONG, self.path("bad_workers.h5"), "--workers", "17", expect=2)
        # --kernel-tiles: a GPU's; the CPU computes the same atlas whatever it says
        out = self.path("kernel_tiles.h5")
        run(0, LONG, out, "--kernel-tiles", "4")
        assert_same(self, self.clean, out)
        run(0, LONG, self.path("bad_kernel_tiles.h5"), "--kernel-tiles", "257", expect=2)

    def start_then_signal(self, out, np_, sig, delay, target="ranks"):
        p = subprocess.Popen(cmd(np_, LONG, out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        if target == "launcher" or np_ == 0:
            p.send_signal(sig)
        else:
            kids = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True).stdout.split()
            if target == "one":
                kids = [random.choice(kids)] if kids else []
            for k in kids:
                os.kill(int(k), sig)
        _, err = p.communicate(timeout=300)
        # mpirun can end before its other ranks do (they stop on its SIGTERM within seconds):
        # a resume is refused while one of them still holds the atlas's lock.
        for _ in range(300):
            if subprocess.run(["pgrep", "-f", f"odeatlas run .*--out {out}"], capture_output=True).returncode != 0:
                break
            time.sleep(0.1)
        return p.returncode, err

    def test_kill9_of_one_rank_at_random_moments_resumes_identically(self):
        for seed in (1, 2, 3):
            random.seed(seed)
            out = self.path(f"kill{seed}.h5")
            delay = random.uniform(0.3, max(0.4, 0.5 * self.clean_seconds))  # two ranks: about half the time
            self.start_then_signal(out, 2, signal.SIGKILL, delay, target="one")
            if os.path.exists(out):  # killed after creation: readable, and status works
                with h5py.File(out, "r") as f:
                    self.assertIn("status", f)
                s = subprocess.run([BIN, "status", out], capture_output=True, text=True)
                self.assertEqual(s.returncode, 0, s.stderr)
            run(2, LONG, out)
            assert_same(self, self.clean, out)

    def test_sigterm_to_every_rank_stops_cleanly_and_resumes(self):
        out = self.path("term.h5")
        # Two ranks finish in about half the clean (one-rank) time: signal well before that.
        code, err = self.start_then_signal(out, 2, signal.SIGTERM, 0.3 * self.clean_seconds + 0.2)
        self.assertEqual(code, 75, err[-1500:])
        self.assertIn("interrupted", err)
        s = subprocess.run([BIN, "status", out], capture_output=True, text=True, check=True).stdout
        self.assertIn("incomplete", s)
        p = run(3, LONG, out)
        self.assertIn("resuming", p.stderr)
        assert_same(self, self.clean, out)

    def test_sigusr1_to_the_launcher_and_sigint_to_a_plain_process(self):
        out = self.path("usr1.h5")
        code, err = self.start_then_signal(out, 2, signal.SIGUSR1, 0.3 * self.clean_seconds + 0.2, target="launcher")
        self.assertEqual(code, 75, err[-1500:])
        run(2, LONG, out)
        assert_same(self, self.clean, out)
        out = self.path("int.h5")
        code, err = self.start_then_signal(out, 0, signal.SIGINT, 0.4 * self.clean_seconds + 0.2)
        self.assertEqual(code, 75, err[-1500:])
        run(0, LONG, out)
        assert_same(self, self.clean, out)

    def test_completed_atlas_is_left_alone(self):
        out = self.path("again.h5")
        shutil.copy(self.clean, out)
        p = run(2, LONG, out)
        self.assertIn("complete; nothing to do", p.stderr)
        assert_same(self, self.clean, out)

    def test_a_changed_job_is_refused_unless_restarted(self):
        out = self.path("changed.h5")
        shutil.copy(self.clean, out)
        p = run(2, LONG, out, "--set", "solver.rtol=1e-8", expect=2)
        self.assertIn("different job", p.stderr)
        self.assertIn("--restart", p.stderr)
        assert_same(self, self.clean, out)
        run(2, LONG, out, "--set", "protocol.transient_periods=2", "--restart")
        with h5py.File(out, "r") as f:
            self.assertIn("transient_periods = 2", f.attrs["job_text"])
            self.assertTrue((f["status"][()] == 0).all())

    def test_an_atlas_begun_with_other_defaults_is_refused_unless_restarted(self):
        # A build whose defaults differ resolves the same job text to other settings: the job
        # hash agrees, the stored resolved settings do not. Stand in for such a build by editing
        # what the atlas says it was begun with.
        out = self.path("older_build.h5")
        shutil.copy(self.clean, out)
        with h5py.File(out, "r+") as f:
            settings = f.attrs["resolved_settings"]
            self.assertIn("event_probes=1 ", settings)
            f.attrs["resolved_settings"] = settings.replace("event_probes=1 ", "event_probes=3 ")
        before = file_bytes(out)
        p = run(2, LONG, out, expect=2)
        self.assertIn("event_probes: atlas 3, this build 1", p.stderr)
        self.assertIn("--restart", p.stderr)
        self.assertEqual(before, file_bytes(out))
        # An atlas from before resolved_settings was stored: its `solver` attribute is compared.
        with h5py.File(out, "r+") as f:
            del f.attrs["resolved_settings"]
            f.attrs["solver"] = f.attrs["solver"].replace("event_probes=1 ", "event_probes=3 ")
        before = file_bytes(out)
        p = run(1, LONG, out, expect=2)
        self.assertIn("event_probes: atlas 3, this build 1", p.stderr)
        self.assertEqual(before, file_bytes(out))
        with h5py.File(out, "r+") as f:
            f.attrs["solver"] = f.attrs["solver"].replace("event_probes=3 ", "event_probes=1 ")
        p = run(1, LONG, out)
        self.assertIn("complete; nothing to do", p.stderr)
        run(2, LONG, out, "--restart")
        assert_same(self, self.clean, out)

    def test_malformed_jobs_exit_2_and_touch_nothing(self):
        out = self.path("keep.h5")
        shutil.copy(self.clean, out)
        with open(LONG) as f:
            good = f.read()
        cases = [("this is [not toml\n", "not valid TOML"),
                 (good.replace("k = 0.1", "kk = 0.1"), "parameters.kk"),
                 (good.replace("rtol = 1e-9", "rtol = -1"), "solver.rtol"),
                 (good.replace("linspace = [0.5, 2.0, 32]", "values = []"), "axes[1].values: is empty"),
                 (good.replace("tile_size = 16", "tile_size = -3"), "output.tile_size"),
                 (good.replace('model = "duffing"', 'model = "duff"'), "unknown model")]
        for text, needle in cases:
            job = os.path.join(self.dir, "bad.toml")
            with open(job, "w") as f:
                f.write(text)
            for np_ in (0, 2):
                p = run(np_, job, out, expect=2)
                self.assertIn(needle, p.stderr)
                self.assertEqual(p.stderr.count("odeatlas: error"), 1, p.stderr)  # one line, from rank 0
        p = run(0, LONG, out, "--set", "solver.rtol=-1", expect=2)
        self.assertIn("--set solver.rtol=-1", p.stderr)
        assert_same(self, self.clean, out)
        foreign = self.path("foreign.h5")
        with open(foreign, "w") as f:
            f.write("not an atlas\n")
        p = run(0, LONG, foreign, expect=2)
        self.assertIn("not an HDF5 file", p.stderr)
        with open(foreign) as f:
            self.assertEqual(f.read(), "not an atlas\n")
        # an --out whose folder is missing, not a folder, or read-only: said as bad input, nothing made
        locked = self.path("locked")
        os.mkdir(locked)
        os.chmod(locked, 0o555)
        cases = [(os.path.join(self.path("nowhere"), "a.h5"), "does not exist"), (os.path.join(foreign, "a.h5"), "is not a folder")]
        if os.geteuid() != 0:  # root writes anywhere
            cases.append((os.path.join(locked, "a.h5"), "is not writable"))
        for target, needle in cases:
            p = run(0, LONG, target, expect=2)
            self.assertIn("--out " + target, p.stderr)
            self.assertIn(needle, p.stderr)
        self.assertEqual(os.listdir(locked), [])
        self.assertFalse(os.path.exists(self.path("nowhere")))

    def test_status_reports_and_rejects_foreign_or_damaged_files(self):
        s = subprocess.run([BIN, "status", self.clean], capture_output=True, text=True, check=True).stdout
        self.assertIn("tiles:      64 of 64 done", s)
        self.assertIn("problems:   1024 of 1024 done (32 x 32)", s)
        self.assertIn("statuses:   completed 1024", s)
        version = subprocess.run([BIN, "--version"], capture_output=True, text=True, check=True).stdout.splitlines()[0]
        self.assertIn(f"begun by:   {version}\n", s)
        self.assertIn("problems/s", s)
        damaged = self.path("damaged.h5")
        with open(self.clean, "rb") as f:
            data = f.read()
        with open(damaged, "wb") as f:
            f.write(data[: len(data) // 3])
        for path, needle in ((damaged, "damaged"), (LONG, "not an HDF5 file"), (self.path("none.h5"), "no such file")):
            p = subprocess.run([BIN, "status", path], capture_output=True, text=True)
            self.assertEqual(p.returncode, 2, p.stdout)
            self.assertIn(needle, p.stderr)


    def test_tiles_from_several_backends_are_named(self):
        s = subprocess.run([BIN, "status", self.clean], capture_output=True, text=True, check=True).stdout
        self.assertIn("backends:   cpu 64 tiles\n", s)
        # Stand in for a scan begun on GPUs and resumed on a CPU: the run log says cuda for the
        # first tiles (one logged by an older build, without a backend), the rest are redone.
        out = self.path("mixed.h5")
        shutil.copy(self.clean, out)
        with open(self.clean + ".runlog") as f:
            lines = [l for l in f if int(l.split()[1]) < 40]
        self.assertEqual(len(lines), 40)
        lines = [l.replace("backend cpu", "backend cuda") for l in lines]
        lines[0] = lines[0].split(" backend ")[0] + "\n"
        with open(out + ".runlog", "w") as f:
            f.writelines(lines)
        with h5py.File(out, "r+") as f:
            f["progress/tile_done"][40:] = 0
        p = run(2, LONG, out)
        self.assertIn("cpu 24 tiles, cuda 39 tiles, unrecorded 1 tile", p.stderr)
        self.assertIn("not bit for bit", p.stderr)
        s = subprocess.run([BIN, "status", out], capture_output=True, text=True, check=True).stdout
        self.assertIn("backends:   cpu 24 tiles, cuda 39 tiles, unrecorded 1 tile (mixed", s)
        assert_same(self, self.clean, out)  # the cpu computed every tile after all
        self.assertNotIn("more than one backend", run(1, LONG, self.path("one.h5")).stderr)

class AtlasContent(unittest.TestCase):
    def test_every_shipped_demo_job_runs(self):
        d = tempfile.mkdtemp(prefix="odeatlas-jobs-")
        jobs = sorted(f for f in os.listdir(os.path.join(ROOT, "jobs"))
                      if f.endswith(".toml") and ("demo" in f or "small" in f))
        self.assertGreaterEqual(len(jobs), 7)
        for j in jobs:
            out = os.path.join(d, j + ".h5")
            run(2, os.path.join(ROOT, "jobs", j), out)
            s = subprocess.run([BIN, "status", out], capture_output=True, text=True, check=True).stdout
            self.assertIn("complete", s)
        shutil.rmtree(d)

    def test_harmonic_values_coordinates_and_attributes(self):
        d = tempfile.mkdtemp(prefix="odeatlas-h5-")
        out = os.path.join(d, "h.h5")
        run(2, HARMONIC, out)
        with h5py.File(out, "r") as f:
            omega = f["omega"][()]
            y1 = f["y1"][()]
            self.assertTrue(np.allclose(omega, 10 ** np.linspace(-1, 1, 17), rtol=1e-15))
            self.assertEqual(f["omega"].attrs["units"], "rad/time")
            sec = f["sections"]
            self.assertEqual(sec.shape, (17, 5, 4, 2))
            self.assertEqual(sec.dims[0][0].name, "/omega")   # dimension scales, as h5py sees them
            self.assertEqual(sec.dims[1][0].name, "/y1")
            self.assertEqual(sec.dims[2][0].name, "/section_time")
            self.assertEqual([c.decode() if isinstance(c, bytes) else c for c in sec.dims[3][0][()]], ["y1", "y2"])
            times = f["section_time"][()]
            self.assertTrue(np.array_equal(times, 0.75 * np.arange(3, 7)))
            w = omega[:, None, None]
            x0 = y1[None, :, None]
            t = times[None, None, :]
            exact = x0 * np.cos(w * t) + 0.5 / w * np.sin(w * t)
            self.assertLess(np.max(np.abs(sec[..., 0] - exact)), 1e-8)
            self.assertTrue(np.array_equal(f["y0"][..., 0], np.broadcast_to(y1[None, :], (17, 5))))
            self.assertTrue((f["status"][()] == 0).all())
            self.assertTrue(np.all(f["t_end"][()] == 4.5))
            for attr in ("job_text", "job_hash", "code_version", "solver", "parameter_values", "parameter_names", "model"):
                self.assertIn(attr, f.attrs)
            self.assertIn("dopri5", f.attrs["solver"])
        shutil.rmtree(d)

    def test_render_draws_fields_and_rejects_bad_requests(self):
        import matplotlib.image
        d = tempfile.mkdtemp(prefix="odeatlas-render-")
        out = os.path.join(d, "g.h5")
        run(2, os.path.join(ROOT, "jobs", "prv_grazing_demo.toml"), out, "--set", "axes.0.linspace=[7.5, 10.0, 24]",
            "--set", "axes.1.linspace=[0.0, 1.0, 32]")
        png = os.path.join(d, "g.png")
        subprocess.run([BIN, "render", out, "--field", "event_state", "--select", "component=y2", "--abs",
                        "--low", "0", "--high", "1.5", "--out", png], check=True, capture_output=True)
        img = matplotlib.image.imread(png)
        self.assertGreater(img.shape[0], 300)
        self.assertGreater(img.shape[1], 400)
        with h5py.File(out, "r") as f:
            y2e = np.abs(f["event_state"][:, :, 0])
        # The cell of the largest |y2E| (>= 1.5) is pure red, the smallest nearly white.
        cell = min(600 // 32, 600 // 24)
        iy, ix = np.unravel_index(np.argmax(y2e), y2e.shape)
        px = img[50 + 24 * cell - iy * cell - cell // 2, 90 + ix * cell + cell // 2]
        self.assertGreater(px[0], 0.95)
        self.assertLess(px[1], 0.05 + max(0.0, 1 - y2e.max() / 1.5))
        for args, needle in ((["--field", "nope"], "no field"), (["--field", "status", "--select", "zz=1"], "no dimension"),
                             (["--field", "status", "--palette", "rainbow"], "palette"),
                             (["--field", "status", "--select", "y3=8"], "two dimensions"),
                             (["--field", "status"], "does not exist")):
            target = png if needle != "does not exist" else os.path.join(d, "none", "m.png")
            p = subprocess.run([BIN, "render", out, *args, "--out", target], capture_output=True, text=True)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(needle, p.stderr)
        shutil.rmtree(d)

    def test_grazing_protocol_records_y2e(self):
        d = tempfile.mkdtemp(prefix="odeatlas-h5-")
        out = os.path.join(d, "g.h5")
        run(2, os.path.join(ROOT, "jobs", "prv_grazing_demo.toml"), out, "--set", "axes.0.linspace=[7.5, 10.0, 16]",
            "--set", "axes.1.linspace=[0.0, 1.0, 16]")
        with h5py.File(out, "r") as f:
            y2e = f["event_state"][..., 0]
            self.assertEqual(y2e.shape, (16, 16))
            self.assertTrue((f["status"][()] == 1).all())               # event_limit: the 2nd impact
            self.assertTrue((f["event_counts"][..., 0] == 2).all())
            self.assertTrue((y2e < 0).all())                             # arriving at the seat
            self.assertTrue((f["event_time"][()] > 0).all())
        # The same problem through trace: y2 at its 2nd impact.
        y30, y20 = 7.5 + 2.5 * 5 / 15, 1.0 * 9 / 15
        p = subprocess.run([BIN, "trace", "pressure_relief_valve", "--y0", f"0,{y20!r},{y30!r}", "--max-events",
                            "impact=2", "--rtol", "1e-10", "--atol", "1e-10"], capture_output=True, text=True, check=True)
        impacts = [l.split(",") for l in p.stdout.splitlines() if l.startswith("impact")]
        self.assertAlmostEqual(float(impacts[-1][3]), y2e[5, 9], delta=1e-9)
        shutil.rmtree(d)

    def test_multistability_of_the_lorenz_fixed_points(self):
        # rho = 15 and 20: two stable fixed points C+ and C- (members split by the sign of x);
        # rho = 28: the chaotic attractor, no periodic one.
        d = tempfile.mkdtemp(prefix="odeatlas-ms-")
        job = os.path.join(d, "ms.toml")
        with open(job, "w") as f:
            f.write("""model = "lorenz"
[[axes]]
name = "rho"
values = [15.0, 20.0, 28.0]
[ensemble]
count = 8
seed = 5
[ensemble.ranges]
y1 = [-15.0, 15.0]
y2 = [-15.0, 15.0]
y3 = [0.0, 40.0]
[solver]
method = "dopri5"
rtol = 1e-10
atol = 1e-10
[protocol]
section_period = 0.5
transient_periods = 400
recorded_periods = 16
[output]
fields = ["status", "y_end", "period", "attractor", "attractor_count", "basin_share"]
tile_size = 8
""")
        out = os.path.join(d, "ms.h5")
        run(2, job, out)
        with h5py.File(out, "r") as f:
            count, index, share = f["attractor_count"][()], f["attractor"][()], f["basin_share"][()]
            sign = np.sign(f["y_end"][:, :, 0])
            self.assertEqual(count.shape, (3,))
            self.assertEqual([x.label for x in f["attractor_count"].dims], ["rho"])
            self.assertEqual(list(count), [2, 2, 0])
            for g in (0, 1):
                for k in (0, 1):  # members on one attractor share the sign of x: one fixed point
                    self.assertEqual(len(set(sign[g][index[g] == k])), 1)
                self.assertAlmostEqual(np.nansum(share[g]), 1.0)
            self.assertTrue((index[2] == -1).all())
        shutil.rmtree(d)

    def test_bouncing_ball_ensemble_against_the_analytic_impact_times(self):
        d = tempfile.mkdtemp(prefix="odeatlas-h5-")
        out = os.path.join(d, "b.h5")
        run(3, BALL, out)
        with h5py.File(out, "r") as f:
            r = f["r"][()]
            h = f["y0"][..., 0]
            self.assertEqual(h.shape, (40, 25))
            self.assertTrue(((h >= 0.5) & (h < 2.0)).all())
            self.assertGreater(np.unique(h).size, 900)
            status, t_end, counts = f["status"][()], f["t_end"][()], f["event_counts"][..., 0]
            g = 9.81
            for i in range(40):
                for m in range(25):
                    v, t, k = math.sqrt(2 * g * h[i, m]), math.sqrt(2 * h[i, m] / g), 1
                    while k < 5:
                        v *= r[i]
                        t += 2 * v / g
                        k += 1
                    if t < 10:
                        self.assertEqual(status[i, m], 1)        # event_limit
                        self.assertEqual(counts[i, m], 5)
                        self.assertAlmostEqual(t_end[i, m], t, delta=1e-8)
        shutil.rmtree(d)


if __name__ == "__main__":
    unittest.main(verbosity=2)
