#!/usr/bin/python3
"""`odeatlas bench` end to end on the CPU backend with the benchmark jobs shrunk by --set: one
row per workload with counts that match the atlas an `odeatlas run` of the same job writes, and
"-" in the FP64 counter columns (hardware counters are read on GPUs only).
Usage: test_bench_cli.py PATH/TO/odeatlas"""
import os
import subprocess
import sys
import tempfile
import unittest

BIN = sys.argv.pop(1) if len(sys.argv) > 1 else "odeatlas"
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PRV = os.path.join(ROOT, "jobs", "bench", "prv_grazing_k1.toml")
SMALL = ["--set", "axes.0.linspace=[7.5,10,16]", "--set", "axes.1.linspace=[0,1,8]"]


class Bench(unittest.TestCase):
    def test_table_row_matches_the_atlas(self):
        import h5py
        p = subprocess.run([BIN, "bench", PRV, *SMALL, "--backend", "cpu"], capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = [line.split() for line in p.stdout.splitlines() if line.startswith("prv_grazing_k1")]
        self.assertEqual(len(rows), 1, p.stdout)
        name, problems, accepted, rhs, kernel, batch, run, steps_per_s, periods, gflops, peak, pipe, check = rows[0]
        self.assertEqual(int(problems), 128)
        self.assertEqual((gflops, peak, pipe), ("-", "-", "-"))  # no FP64 counters on the CPU
        self.assertNotIn("FP64 counts", p.stderr)  # nor a warning about them
        self.assertGreater(float(kernel), 0)
        self.assertGreater(float(run), float(kernel))  # the whole process, atlas written
        self.assertAlmostEqual(float(steps_per_s), int(accepted) / float(kernel), delta=0.01 * float(steps_per_s))
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "a.h5")
            subprocess.run([BIN, "run", PRV, *SMALL, "--out", out, "--backend", "cpu", "--set",
                            'output.fields=["status","accepted_steps","rhs_evaluations"]'], check=True, capture_output=True)
            with h5py.File(out, "r") as f:
                self.assertEqual(int(f["accepted_steps"][()].sum()), int(accepted))
                self.assertEqual(int(f["rhs_evaluations"][()].sum()), int(rhs))

    def test_header_names_the_fp64_columns(self):
        p = subprocess.run([BIN, "bench", PRV, *SMALL, "--backend", "cpu", "--no-end-to-end", "--no-counters"],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)
        header = next(line for line in p.stdout.splitlines() if line.startswith("workload"))
        self.assertRegex(header, r"prob-per/s +FP64 GF/s +% peak +pipe % +vs CPU$")

    def test_bad_job_is_an_error(self):
        p = subprocess.run([BIN, "bench", os.path.join(ROOT, "missing.toml"), "--backend", "cpu"], capture_output=True,
                           text=True)
        self.assertEqual(p.returncode, 2)
        self.assertIn("missing.toml", p.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=2)
