#!/usr/bin/python3
"""Nothing corrupts or silently loses an atlas: one writer per atlas (concurrent runs, --restart
on a running atlas, stale locks), bounded jobs, signals in every phase, full disks, leftovers,
damaged atlases judged alike by `status` and `run`, the atlas's identity, per-tile provenance and
the smaller rules of the command line. Real concurrent processes throughout; the disk-full cases
mount a small tmpfs and skip (with a message) where that is not allowed.
Usage: test_hardening.py ODEATLAS"""
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

import h5py
import numpy as np

BIN = sys.argv.pop(1)
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DEMO = os.path.join(ROOT, "jobs", "demo_duffing.toml")
os.environ.setdefault("OMP_NUM_THREADS", "2")


def run(job, out, *extra, expect=0, env=None):
    p = subprocess.run([BIN, "run", job, "--out", out, "--backend", "cpu", "--progress-interval", "0", *extra],
                       capture_output=True, text=True, timeout=600, env=env)
    if expect is not None and p.returncode != expect:
        raise AssertionError(f"exit {p.returncode} (wanted {expect}): {p.stderr[-2000:]}")
    return p


def start(job, out, *extra):
    return subprocess.Popen([BIN, "run", job, "--out", out, "--backend", "cpu", "--progress-interval", "0", *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def status(path, *extra):
    return subprocess.run([BIN, "status", path, *extra], capture_output=True, text=True, timeout=120)


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def same_atlas(a, b):
    da, db = datasets(a), datasets(b)
    if set(da) != set(db):
        return f"datasets differ: {sorted(set(da) ^ set(db))}"
    for k in da:
        x, y = np.asarray(da[k]), np.asarray(db[k])
        same = x.tolist() == y.tolist() if x.dtype == object else x.shape == y.shape and x.tobytes() == y.tobytes()
        if not same:
            return f"{k} differs"
    return ""


def wait_for(predicate, timeout=60):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def mount_tmpfs(path, size):
    os.makedirs(path, exist_ok=True)
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", path], capture_output=True, text=True)
    return p.returncode == 0


class Hardening(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-hardening-")
        # A few seconds on two cores: long enough to meet it running, short enough to repeat.
        cls.job = os.path.join(cls.dir, "job.toml")
        with open(DEMO) as f:
            text = f.read().replace("transient_periods = 60", "transient_periods = 300").replace("tile_size = 256", "tile_size = 96")
        with open(cls.job, "w") as f:
            f.write(text)
        cls.reference = os.path.join(cls.dir, "reference.h5")
        t0 = time.time()
        run(cls.job, cls.reference)
        cls.seconds = time.time() - t0

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def path(self, name):
        p = os.path.join(self.dir, name)
        for f in os.listdir(self.dir):
            if f == name or f.startswith(name + "."):
                os.remove(os.path.join(self.dir, f))
        return p

    def assertSameAsReference(self, path):
        self.assertEqual(same_atlas(self.reference, path), "")

    # --- 1. one writer per atlas ---------------------------------------------------------------

    def test_two_runs_started_together_one_is_refused(self):
        for trial in range(3):
            out = self.path(f"together{trial}.h5")
            a, b = start(self.job, out), start(self.job, out)
            ea, eb = a.communicate(timeout=300)[1], b.communicate(timeout=300)[1]
            codes = sorted([a.returncode, b.returncode])
            self.assertEqual(codes, [0, 2], ea + eb)
            self.assertIn("is being written by another run", ea + eb)
            self.assertIn(f"host {socket.gethostname()}, PID ", ea + eb)
            self.assertSameAsReference(out)
            self.assertIn("state:      complete", status(out).stdout)
            self.assertFalse(os.path.exists(out + ".lock"), "the lock outlived its run")

    def test_restart_or_resume_of_a_running_atlas_is_refused(self):
        out = self.path("running.h5")
        a = start(self.job, out)
        self.assertTrue(wait_for(lambda: os.path.exists(out)))
        s = status(out)  # status reads while the run writes, and names the writer
        self.assertEqual(s.returncode, 0, s.stderr)
        self.assertIn(f"writer:     host {socket.gethostname()}, PID {a.pid}", s.stdout)
        for extra in (("--restart",), (), ("--restart", "--set", "solver.rtol=1e-8")):
            p = run(self.job, out, *extra, expect=2)
            self.assertIn(f"PID {a.pid}", p.stderr)
        _, err = a.communicate(timeout=300)
        self.assertEqual(a.returncode, 0, err)
        self.assertSameAsReference(out)

    def test_stale_locks_are_judged_and_replaced(self):
        out = self.path("stale.h5")
        host = socket.gethostname()

        def lock(host_, pid, age=0.0):
            with open(out + ".lock", "w") as f:
                f.write(f"odeatlas-lock-1\nhost={host_}\npid={pid}\nprocess_start=1\njob_id=4242\nstarted={int(time.time())}\n")
            t = time.time() - age
            os.utime(out + ".lock", (t, t))

        dead = subprocess.Popen(["true"])
        dead.wait()
        lock(host, dead.pid)  # this host, a PID that is gone: stale at once
        s = status(out)  # no atlas yet: status says so and does not take a stale lock for a creating run
        self.assertEqual(s.returncode, 2)
        self.assertNotIn("a run is creating it", s.stderr)
        p = run(self.job, out)
        self.assertIn("replaced a stale lock", p.stderr)
        self.assertIn(f"PID {dead.pid}) is gone", p.stderr)
        self.assertFalse(os.path.exists(out + ".lock"))
        lock("node-elsewhere", 12345)  # another host, fresh heartbeat: held
        p = run(self.job, out, "--restart", expect=2)
        self.assertIn("host node-elsewhere, PID 12345, job 4242", p.stderr)
        self.assertIn("writer:     host node-elsewhere, PID 12345, job 4242", status(out).stdout)
        lock("node-elsewhere", 12345, age=3600)  # no heartbeat for an hour: stale
        self.assertIn("stale lock of host node-elsewhere", status(out).stdout)
        p = run(self.job, out)
        self.assertIn("no heartbeat from host node-elsewhere", p.stderr)
        with open(out + ".lock", "w") as f:
            f.write("garbage")  # names no holder: refused while fresh
        p = run(self.job, out, expect=2)
        self.assertIn("names no holder", p.stderr)
        os.remove(out + ".lock")
        self.assertSameAsReference(out)

    def test_a_killed_run_leaves_a_lock_the_next_run_judges_stale(self):
        out = self.path("killed.h5")
        a = start(self.job, out)
        self.assertTrue(wait_for(lambda: os.path.exists(out)))
        time.sleep(0.3 * self.seconds)
        a.send_signal(signal.SIGKILL)
        a.communicate(timeout=60)
        self.assertTrue(os.path.exists(out + ".lock"))
        s = status(out)
        self.assertIn(f"PID {a.pid}) is gone", s.stdout)
        p = run(self.job, out)
        self.assertIn("replaced a stale lock", p.stderr)
        self.assertSameAsReference(out)

    def test_a_lock_taken_over_stops_the_run_that_lost_it(self):
        out = self.path("taken.h5")
        env = dict(os.environ, ODEATLAS_LOCK_HEARTBEAT_SECONDS="0.2")
        a = subprocess.Popen([BIN, "run", self.job, "--out", out, "--backend", "cpu", "--progress-interval", "0"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
        self.assertTrue(wait_for(lambda: os.path.exists(out)))
        os.remove(out + ".lock")  # as a run on another node would after judging it stale
        _, err = a.communicate(timeout=120)
        self.assertIn("taken over by another run", err)
        self.assertEqual(a.returncode, 75, err)
        run(self.job, out)
        self.assertSameAsReference(out)

    # --- 2. bounded jobs -----------------------------------------------------------------------

    def variant(self, name, *replacements):
        with open(DEMO) as f:
            text = f.read()
        for old, new in replacements:
            self.assertIn(old, text)
            text = text.replace(old, new)
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_jobs_beyond_the_limits_are_refused_before_anything_is_made(self):
        cases = [
            (("linspace = [0.2, 6.0, 64]", "linspace = [0.2, 6.0, 1000000]"),
             ("logspace = [-0.3, 0.3, 48]", "logspace = [-0.3, 0.3, 1000000]"), "1e+12 problems (their product); one atlas holds at most 1e+11"),
            (("linspace = [0.2, 6.0, 64]", "linspace = [0.2, 6.0, 1000000000]"), None, "the most values an axis holds"),
            (("logspace = [-0.3, 0.3, 48]", "logspace = [300, 400, 48]"), None, "axes[1].logspace: value 4 of 48 is inf"),
            (("linspace = [0.2, 6.0, 64]", "linspace = [0.2, 6.0, 2.5]"), None, "count must be a whole number >= 1, got 2.5"),
            (("linspace = [0.2, 6.0, 64]", "linspace = [0.2, 6.0, 100000]"),
             ("logspace = [-0.3, 0.3, 48]", "logspace = [-0.3, 0.3, 100000]"), "no space left on"),
        ]
        for i, (r1, r2, needle) in enumerate(cases):
            job = self.variant(f"limit{i}.toml", r1, *([r2] if r2 else []))
            out = self.path(f"limit{i}.h5")
            t0 = time.time()
            p = run(job, out, expect=2)
            self.assertLess(time.time() - t0, 20)
            self.assertIn(needle, p.stderr)
            self.assertEqual([f for f in os.listdir(self.dir) if f.startswith(f"limit{i}.h5")], [], needle)
        out = self.path("capped.h5")
        p = run(self.job, out, "--max-atlas-size", "100k", expect=2)
        self.assertIn("above --max-atlas-size 100 kB", p.stderr)
        self.assertFalse(os.path.exists(out))
        p = run(self.job, out, "--max-atlas-size", "lots", expect=2)
        self.assertIn("expected a size such as 500G", p.stderr)
        p = run(self.job, out, "--max-atlas-size", "10M")
        self.assertIn("the atlas takes about", p.stderr)
        self.assertIn("of memory per rank", p.stderr)

    # --- 3. signals in every phase -------------------------------------------------------------

    def test_sigterm_at_any_moment_stops_within_seconds_and_leaves_no_leftovers(self):
        big = self.variant("big.toml", ("linspace = [0.2, 6.0, 64]", "linspace = [0.2, 6.0, 4000]"),
                           ("logspace = [-0.3, 0.3, 48]", "logspace = [-0.3, 0.3, 5000]"),
                           ('fields = ["status", "y_end", "max", "min", "sections", "accepted_steps"]', 'fields = ["status"]'),
                           ("tile_size = 256", "tile_size = 4096"))
        # From MPI's start (before it the process is still being loaded) through the creation
        # (~0.3 s for these 8000 tiles on two cores) into the scan.
        for delay in (0.1, 0.2, 0.3, 0.45, 1.0):
            out = self.path("big.h5")
            a = start(big, out)
            time.sleep(delay)
            a.send_signal(signal.SIGTERM)
            t0 = time.time()
            _, err = a.communicate(timeout=60)
            self.assertLess(time.time() - t0, 10, err)
            self.assertEqual(a.returncode, 75, err)
            self.assertEqual([f for f in os.listdir(self.dir) if ".creating" in f or f.endswith(".lock")], [], err)
            if os.path.exists(out):
                self.assertEqual(status(out).returncode, 0)

    # --- 4. full disks -------------------------------------------------------------------------

    def test_a_full_disk_is_said_and_leaves_nothing(self):
        where = os.path.join(self.dir, "small")
        if not mount_tmpfs(where, "40k"):
            self.skipTest("cannot mount a tmpfs here (not root?)")
        try:
            out = os.path.join(where, "x.h5")
            p = run(self.job, out, expect=2)
            self.assertIn("no space left on tmpfs (mounted at", p.stderr)
            self.assertIn("the atlas needs about", p.stderr)
            self.assertEqual(os.listdir(where), [])
        finally:
            subprocess.run(["umount", where])

    def test_a_disk_filled_during_the_scan_loses_nothing(self):
        # The atlas's blocks are reserved when it is created: filling the disk afterwards must
        # not fail a single tile write.
        where = os.path.join(self.dir, "room")
        if not mount_tmpfs(where, "3m"):
            self.skipTest("cannot mount a tmpfs here (not root?)")
        try:
            out = os.path.join(where, "x.h5")
            a = start(self.job, out)
            self.assertTrue(wait_for(lambda: os.path.exists(out)))
            subprocess.run(["dd", "if=/dev/zero", f"of={where}/filler", "bs=64k"], capture_output=True)
            _, err = a.communicate(timeout=300)
            self.assertEqual(a.returncode, 0, err)
            self.assertSameAsReference(out)
        finally:
            subprocess.run(["umount", where])

    # --- 5. leftovers --------------------------------------------------------------------------

    def test_leftover_creations_are_reported_and_removed(self):
        out = self.path("left.h5")
        for pid in (99991, 99992):
            with open(f"{out}.creating-{pid}", "wb") as f:
                f.write(b"\0" * 5000)
        s = status(out)
        self.assertEqual(s.returncode, 2)
        self.assertIn("no such file", s.stderr)
        self.assertIn(f"removed:    {out}.creating-99991 (5 kB)", s.stdout)
        with open(f"{out}.creating-99993", "wb") as f:
            f.write(b"x")
        p = run(self.job, out)
        self.assertIn(f"removed {out}.creating-99993", p.stderr)
        self.assertEqual(sorted(f for f in os.listdir(self.dir) if f.startswith("left.h5")), ["left.h5", "left.h5.runlog"])

    # --- 6. damaged atlases: status and run agree ------------------------------------------------

    def damaged(self, name, edit):
        out = self.path(name)
        shutil.copy(self.reference, out)
        with h5py.File(out, "r+") as f:
            edit(f)
        return out

    def test_status_and_run_judge_damaged_atlases_alike(self):
        def drop(f):
            del f["max"]

        def retile(f):
            f.attrs["tile_count"] = 33

        for name, edit, needle in (("nomax.h5", drop, "the field dataset /max is missing"),
                                   ("retiled.h5", retile, "its attribute tile_count is 33, its job makes 32")):
            out = self.damaged(name, edit)
            with open(out, "rb") as f:
                before = f.read()
            s = status(out)
            self.assertEqual(s.returncode, 2, s.stdout)
            self.assertIn(needle, s.stderr)
            p = run(self.job, out, expect=2)
            self.assertIn(needle, p.stderr)
            self.assertIn("--restart", p.stderr)
            with open(out, "rb") as f:
                self.assertEqual(before, f.read(), "a refused run changed the file")
            run(self.job, out, "--restart")
            self.assertSameAsReference(out)

    def test_a_tile_marked_done_without_its_results_is_computed_again(self):
        def forge(f):  # tile 3 flagged done, never computed
            f["progress/tile_status_counts"][3] = 0
            f["status"][6:8, :] = -1

        out = self.damaged("forged.h5", forge)
        s = status(out)
        self.assertEqual(s.returncode, 0, s.stderr)
        self.assertIn("tile 3 is marked done but its status counts sum to 0 of its 96 problems", s.stdout)
        self.assertIn("state:      incomplete", s.stdout)
        p = run(self.job, out)
        self.assertIn("computing them again", p.stderr)
        self.assertSameAsReference(out)
        self.assertIn("state:      complete", status(out).stdout)

        def hide(f):  # counts intact, values lost: only reading the data shows it
            f["status"][0:2, :] = -1

        out = self.damaged("hidden.h5", hide)
        self.assertIn("state:      complete", status(out).stdout)
        s = status(out, "--verify")
        self.assertIn("tile 0 is marked done but 96 of its problems have no status (-1)", s.stdout)
        self.assertIn("verified:   the status values of 32 done tile(s) read in", s.stdout)
        run(self.job, out)  # run reads the status values when it resumes
        self.assertSameAsReference(out)
        self.assertIn("state:      complete", status(out, "--verify").stdout)

    # --- 7. the identity of an atlas -------------------------------------------------------------

    def test_an_atlas_of_another_resolved_problem_is_refused(self):
        with h5py.File(self.reference, "r") as f:
            problem = f.attrs["resolved_problem"]
        for word in ("model_source=", "numerical_core=", "parameter.k=", "initial_state.y1=", "axis.omega=", "fp_build="):
            self.assertIn(word, problem)
        for old_word, new_word, needle in (("parameter.k=0.1 ", "parameter.k=0.2 ", "parameter.k: atlas 0.2, this build 0.1"),
                                           ("model_source=", "model_source=0000", "model_source: atlas 0000")):
            out = self.damaged("other_problem.h5", lambda f: f.attrs.__setitem__("resolved_problem", problem.replace(old_word, new_word)))
            with open(out, "rb") as f:
                before = f.read()
            p = run(self.job, out, expect=2)
            self.assertIn("was begun on another resolved problem", p.stderr)
            self.assertIn(needle, p.stderr)
            with open(out, "rb") as f:
                self.assertEqual(before, f.read())

    # --- 8. durable flags and provenance ----------------------------------------------------------

    def test_each_tile_names_its_backend_build_and_host(self):
        version = subprocess.run([BIN, "--version"], capture_output=True, text=True, check=True).stdout.splitlines()[0]
        with h5py.File(self.reference, "r") as f:
            def text(name):  # netCDF character arrays: tiles x width
                return [b"".join(row).decode() for row in f["progress/" + name][()]]
            self.assertEqual(set(text("tile_backend")), {"cpu"})
            self.assertEqual(set(text("tile_host")), {socket.gethostname()})
            self.assertEqual(set(text("tile_build")), {version})
        out = self.path("synced.h5")
        p = subprocess.run([BIN, "run", self.job, "--out", out, "--backend", "cpu", "--progress-interval", "0", "--log-level", "debug"],
                           capture_output=True, text=True, timeout=300)
        self.assertIn("synced and flagged done", p.stderr)

    # --- 9. smaller things ---------------------------------------------------------------------

    def test_command_line_rules(self):
        with h5py.File(self.reference, "r") as f:
            self.assertIn("rtol=1e-09 atol=1e-09 ", f.attrs["solver"])
        p = subprocess.run([BIN, "frobnicate"], capture_output=True, text=True)
        self.assertEqual(p.returncode, 2)
        self.assertIn("'frobnicate' is not a command (", p.stderr)
        p = run(os.path.join(ROOT, "jobs"), self.path("folder.h5"), expect=2)
        self.assertIn("is a folder, not a job file", p.stderr)
        out = self.path("otherjob.h5")
        shutil.copy(self.reference, out)
        p = run(self.job, out, "--set", "solver.rtol=1e-8", expect=2)
        self.assertIn("solver.rtol: atlas 1e-09, this job 1e-08", p.stderr)
        cuda = subprocess.run([BIN, "--version"], capture_output=True, text=True).stdout
        if "CUDA backend: no\n" in cuda:
            for args in (["run", self.job, "--out", self.path("cuda.h5"), "--backend", "cuda"],
                         ["trace", "lorenz", "--y0", "1,1,1", "--t-end", "1", "--backend", "cuda"]):
                p = subprocess.run([BIN, *args], capture_output=True, text=True)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn("this build of odeatlas has no CUDA backend", p.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
