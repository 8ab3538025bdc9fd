#!/usr/bin/python3
"""`odeatlas bench` end to end on the CPU backend with the benchmark jobs shrunk by --set: one
row per workload with counts that match the atlas an `odeatlas run` of the same job writes, and
"-" in the FP64 counter columns (hardware counters are read on GPUs only); a sample job's
`[bench] projects` gets the full job's time projected from the sample's rate.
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
        # --counters asks for them (the CPU has none to read), --no-counters (the default) is accepted.
        for counters in ("--counters", "--no-counters"):
            p = subprocess.run([BIN, "bench", PRV, *SMALL, "--backend", "cpu", "--no-end-to-end", counters],
                               capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stderr)
            header = next(line for line in p.stdout.splitlines() if line.startswith("workload"))
            self.assertRegex(header, r"prob-per/s +FP64 GF/s +% peak +pipe % +vs CPU$")
            self.assertIn("read only with --counters", p.stdout)

    def pair_job(self, transient, recorded, members, extra=""):
        """A Keller-Miksis job over the pairs (4, 3) and (1, 1): global periods lcm(1, 4/3) = 4
        and 1 forcing periods."""
        text = f"""model = "keller_miksis"
[[axes]]
names = ["omega_r1", "omega_r2"]
values = [[4, 3], [1, 1]]
[ensemble]
count = {members}
[ensemble.ranges]
y1 = [0.9, 1.1]
[solver]
rtol = 1e-8
atol = 1e-8
[protocol]
section_period = "global"
transient_periods = {transient}
recorded_periods = {recorded}
{extra}"""
        return text

    def test_projection_of_the_full_job(self):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "full.toml"), "w") as f:
                f.write(self.pair_job(2048, 8192, 1000))
            os.mkdir(os.path.join(d, "bench"))
            sample = os.path.join(d, "bench", "sample.toml")
            with open(sample, "w") as f:
                f.write(self.pair_job(2, 2, 2, '[bench]\nprojects = "../full.toml"\n'))
            p = subprocess.run([BIN, "bench", sample, "--backend", "cpu", "--no-end-to-end", "--gpus", "4"],
                               capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stderr)
            row = next(line.split() for line in p.stdout.splitlines() if line.startswith("sample "))
            self.assertEqual(int(row[1]), 4)
            self.assertAlmostEqual(float(row[8]), 2 * 4 * (4 + 1) / float(row[4]), delta=1e-3 * float(row[8]))
            lines = p.stdout.splitlines()
            head = next(i for i, line in enumerate(lines) if line.startswith("projection of "))
            # 2 pairs x 1000 members, (2048 + 8192) x (4 + 1) x 1000 forcing periods
            self.assertIn(f"full.toml from sample: 2000 problems, {10240 * 5 * 1000:.3e} forcing periods", lines[head])
            kernel = lines[head + 1]
            self.assertIn("at the kernel rate", kernel)
            rate = float(kernel.split("(")[1].split()[0])
            self.assertAlmostEqual(rate, float(row[8]), delta=1e-3 * rate)
            one, four = (float(x.split()[0]) for x in kernel.split(": ")[1].split(", ")[:2])
            self.assertAlmostEqual(one, 10240 * 5 * 1000 / rate / 3600, delta=0.1 + 1e-3 * one)
            self.assertAlmostEqual(four, one / 4, delta=0.1)
            self.assertIn("h on 4 (linear scaling)", kernel)

    def test_projection_of_a_missing_job_is_an_error_before_any_run(self):
        with tempfile.TemporaryDirectory() as d:
            sample = os.path.join(d, "sample.toml")
            with open(sample, "w") as f:
                f.write(self.pair_job(2, 2, 2, '[bench]\nprojects = "nowhere.toml"\n'))
            p = subprocess.run([BIN, "bench", sample, "--backend", "cpu"], capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 2)
            self.assertIn("nowhere.toml", p.stderr)
            self.assertNotIn("sample ", p.stdout)  # nothing ran
            with open(sample, "w") as f:
                f.write(self.pair_job(2, 2, 2, '[bench]\nproject = "full.toml"\n'))
            p = subprocess.run([BIN, "bench", sample, "--backend", "cpu"], capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 2)
            self.assertIn("bench.project", p.stderr)

    def test_bad_job_is_an_error(self):
        p = subprocess.run([BIN, "bench", os.path.join(ROOT, "missing.toml"), "--backend", "cpu"], capture_output=True,
                           text=True)
        self.assertEqual(p.returncode, 2)
        self.assertIn("missing.toml", p.stderr)

    def test_a_bad_later_job_stops_the_bench_before_any_run(self):
        with tempfile.TemporaryDirectory() as d:
            bad = os.path.join(d, "bad.toml")
            with open(PRV) as f, open(bad, "w") as g:
                g.write(f.read().replace('method = "rkck45"', 'method = "rk99"'))
            p = subprocess.run([BIN, "bench", PRV, bad, *SMALL, "--backend", "cpu"], capture_output=True, text=True,
                               timeout=300)
            self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
            self.assertIn("bad.toml", p.stderr)
            self.assertIn("rk99", p.stderr)
            self.assertNotIn("prv_grazing_k1", p.stdout)  # the good first job did not run either

    def test_negative_check_count_is_an_error(self):
        p = subprocess.run([BIN, "bench", PRV, *SMALL, "--check", "-3", "--backend", "cpu"], capture_output=True,
                           text=True, timeout=60)
        self.assertNotEqual(p.returncode, 0)
        self.assertIn("--check", p.stderr)
        self.assertNotIn("prv_grazing_k1", p.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
