#!/usr/bin/python3
"""Workstation use and installation, end to end: deploy/workstation/odeatlas-local.sh with one
process and with several CPU ranks, stopped by Ctrl-C (SIGINT to its process group, as a
terminal sends it) mid-scan, exits 75 and resumes to an atlas identical to an uninterrupted run;
`cmake --install` puts a binary, the job files and the documents in a prefix, and the installed
binary runs an installed job from another directory and reports its build.
Usage: test_workstation.py PATH/TO/odeatlas BUILD_DIR"""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

BIN = os.path.abspath(sys.argv.pop(1)) if len(sys.argv) > 1 else "odeatlas"
BUILD = os.path.abspath(sys.argv.pop(1)) if len(sys.argv) > 1 else "build"
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "deploy", "workstation", "odeatlas-local.sh")
JOB = os.path.join(ROOT, "tests", "scan", "long_job.toml")
SETS = ["--set", "protocol.transient_periods=3000", "--log-level", "warn"]
SAME = os.path.join(ROOT, "tests", "deploy", "atlas_same.py")


def tiles_done(atlas):
    p = subprocess.run([BIN, "status", atlas], capture_output=True, text=True)
    for line in p.stdout.splitlines():
        if line.startswith("tiles:"):
            return int(line.split()[1])
    return 0


class Workstation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-ws-")
        cls.reference = os.path.join(cls.dir, "reference.h5")
        subprocess.run([BIN, "run", JOB, "--out", cls.reference, "--backend", "cpu", *SETS], check=True,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def ctrl_c_then_resume(self, ranks):
        atlas = os.path.join(self.dir, f"ws{ranks}.h5")
        env = dict(os.environ, RANKS=str(ranks), ODEATLAS=BIN, BACKEND="cpu", OMP_NUM_THREADS="1")
        p = subprocess.Popen(["bash", SCRIPT, JOB, atlas, *SETS], env=env, start_new_session=True,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        for _ in range(600):
            if os.path.exists(atlas) and tiles_done(atlas) >= 3:
                break
            time.sleep(0.05)
        os.killpg(p.pid, signal.SIGINT)  # what Ctrl-C in its terminal does
        out, _ = p.communicate(timeout=120)
        self.assertEqual(p.returncode, 75, out)
        self.assertIn("run the same command again to resume", out)
        done = tiles_done(atlas)
        self.assertGreater(done, 0)
        self.assertLess(done, 64, "stopped too late to show a resume")
        again = subprocess.run(["bash", SCRIPT, JOB, atlas, *SETS], env=env, capture_output=True, text=True, timeout=300)
        self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
        self.assertIn("is complete", again.stdout)
        same = subprocess.run(["/usr/bin/python3", SAME, self.reference, atlas], capture_output=True, text=True)
        self.assertEqual(same.returncode, 0, same.stdout + same.stderr)

    def test_ctrl_c_stops_one_process_and_a_rerun_resumes(self):
        self.ctrl_c_then_resume(1)

    def test_ctrl_c_stops_mpi_ranks_and_a_rerun_resumes(self):
        self.ctrl_c_then_resume(2)

    def test_bad_arguments(self):
        p = subprocess.run(["bash", SCRIPT, JOB], capture_output=True, text=True)
        self.assertEqual(p.returncode, 2)
        p = subprocess.run(["bash", SCRIPT, JOB, os.path.join(self.dir, "x.h5")], capture_output=True, text=True,
                           env=dict(os.environ, RANKS="two", ODEATLAS=BIN))
        self.assertEqual(p.returncode, 2)
        self.assertIn("RANKS", p.stderr)


class Install(unittest.TestCase):
    def test_installed_binary_runs_installed_jobs_anywhere(self):
        prefix = tempfile.mkdtemp(prefix="odeatlas-prefix-")
        elsewhere = tempfile.mkdtemp(prefix="odeatlas-cwd-")
        try:
            subprocess.run(["cmake", "--install", BUILD, "--prefix", prefix], check=True, capture_output=True)
            odeatlas = os.path.join(prefix, "bin", "odeatlas")
            for path in ("share/odeatlas/jobs/demo_harmonic.toml", "share/odeatlas/jobs/km_paper_campaign.toml",
                         "share/odeatlas/deploy/slurm/odeatlas-scan.sbatch",
                         "share/odeatlas/deploy/workstation/odeatlas-local.sh", "share/doc/odeatlas/README.md",
                         "share/doc/odeatlas/deploy.md"):
                self.assertTrue(os.path.exists(os.path.join(prefix, path)), path)
            version = subprocess.run([odeatlas, "--version"], capture_output=True, text=True, cwd=elsewhere, check=True).stdout
            for needle in ("odeatlas", "CUDA backend:", "MPI:", "HDF5:"):
                self.assertIn(needle, version)
            job = os.path.join(prefix, "share/odeatlas/jobs/demo_harmonic.toml")
            subprocess.run([odeatlas, "run", job, "--out", "h.h5"], cwd=elsewhere, check=True, capture_output=True)
            import h5py
            with h5py.File(os.path.join(elsewhere, "h.h5"), "r") as f:
                self.assertEqual(f.attrs["code_version"].strip(), version.strip())  # the build, in every atlas
            # A model file compiles against the installed headers, wherever the job is.
            self.assertTrue(os.path.exists(os.path.join(prefix, "share/odeatlas/include/kernels/model_traits.hpp")))
            example = os.path.join(prefix, "share/odeatlas/jobs/examples/rossler.toml")
            p = subprocess.run([odeatlas, "run", example, "--out", "r.h5", "--set", "axes.0.linspace=[5.7, 5.7, 1]",
                                "--set", "axes.1.linspace=[0.2, 0.2, 1]"], cwd=elsewhere, capture_output=True, text=True,
                               env=dict(os.environ, ODEATLAS_CACHE_DIR=os.path.join(elsewhere, "cache")))
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("headers of " + os.path.realpath(os.path.join(prefix, "share/odeatlas/include")), p.stdout + p.stderr)
            # The installed workstation script finds the installed binary by itself.
            env = {k: v for k, v in os.environ.items() if k != "ODEATLAS"}
            env["PATH"] = "/usr/bin:/bin"
            p = subprocess.run(["bash", os.path.join(prefix, "share/odeatlas/deploy/workstation/odeatlas-local.sh"), job,
                                "h2.h5"], cwd=elsewhere, env=env, capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        finally:
            shutil.rmtree(prefix)
            shutil.rmtree(elsewhere)


if __name__ == "__main__":
    unittest.main(verbosity=2)
