#!/usr/bin/python3
"""protocol.early_stop against the fixed protocol on the demo campaign
(jobs/km_paper_campaign_small.toml, 216 Keller-Miksis problems over three frequency pairs):
the same statuses and periods everywhere; problems that never converge (chaos, quasi-periodicity)
bit for bit the same; converged ones with the same last section points (to the convergence
tolerance), the same extrema of y1 (as the steps sample them) and less work. docs/jobs.md lists
the differences this allows and docs/validation.md the measured ones.
Usage: test_early_stop.py ODEATLAS"""
import os
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

BIN = sys.argv.pop(1)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
JOB = os.path.join(ROOT, "jobs", "km_paper_campaign_small.toml")
FIELDS = '["status","period","sections","collapse","winding","transient_length","accepted_steps"'
PLAIN = "output.fields=" + FIELDS + "]"
VARIATIONAL = "output.fields=" + FIELDS + ',"lyapunov"]'
os.environ.setdefault("OMP_NUM_THREADS", "2")


def run(out, *sets):
    args = [BIN, "run", JOB, "--out", out, "--backend", "cpu", "--progress-interval", "0"]
    for s in sets:
        args += ["--set", s]
    p = subprocess.run(args, capture_output=True, text=True, timeout=900)
    if p.returncode != 0:
        raise AssertionError(f"exit {p.returncode}: {p.stderr[-2000:]}")
    with h5py.File(out, "r") as f:
        return {k: f[k][()] for k in f if "dimensions" in f[k].attrs}  # the fields (not the coordinates)


class EarlyStopOnTheDemoCampaign(unittest.TestCase):
    """Each check on two pairs of runs: without the Lyapunov exponent, and with it (a variational
    run: the same steps, and a transient ends only once the exponent has settled too)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.pairs = {}
        for name, fields in (("plain", PLAIN), ("variational", VARIATIONAL)):
            fixed = run(os.path.join(cls.tmp.name, name + "_fixed.h5"), fields)
            early = run(os.path.join(cls.tmp.name, name + "_early.h5"), fields, "protocol.early_stop=true")
            cls.pairs[name] = (fixed, early)
        # the exponents' reference: the fixed protocol recording 4096 periods instead of 16 (over
        # 1024 the slope of a few slowly aligning tangents is still off by up to 0.19)
        cls.long = run(os.path.join(cls.tmp.name, "long.h5"), VARIATIONAL, "protocol.recorded_periods=4096")

    def each(self):
        for name, (fixed, early) in self.pairs.items():
            with self.subTest(name):
                yield name, fixed, early, early["transient_length"] < 256

    def test_statuses_and_periods_agree(self):
        for _, fixed, early, _ in self.each():
            np.testing.assert_array_equal(fixed["status"], early["status"])
            np.testing.assert_array_equal(fixed["period"], early["period"])
            self.assertGreater((fixed["period"] > 0).mean(), 0.5)  # mostly periodic: the test has teeth

    def test_transients_end_only_on_periodic_orbits(self):
        for name, fixed, early, converged in self.each():
            np.testing.assert_array_equal(fixed["transient_length"], np.full_like(converged, 256, dtype=np.int32))
            self.assertGreater(converged.mean(), 0.5)
            self.assertTrue(np.all(early["period"][converged] > 0))
        # the Floquet exponent settles with the orbit, complex multipliers included (with the
        # growth test alone, 59 ended); a few fewer than without it: the exponent must settle too
        ended = {name: (early["transient_length"] < 256).sum() for name, (_, early) in self.pairs.items()}
        self.assertGreater(ended["variational"], 0.9 * ended["plain"])
        self.assertLessEqual(ended["variational"], ended["plain"])

    def test_asking_for_the_exponent_changes_no_other_field(self):
        # the tangent takes no part in the step-size control: the fixed protocol's fields are the
        # plain run's bit for bit (early stop may end later: the exponent must settle as well)
        plain, variational = self.pairs["plain"][0], self.pairs["variational"][0]
        for k in plain:
            if k != "progress":
                self.assertTrue(np.array_equal(plain[k], variational[k], equal_nan=True), k)

    def test_unconverged_problems_are_unchanged(self):
        for _, fixed, early, converged in self.each():
            self.assertTrue((~converged).any())
            for k in fixed:
                if k in ("transient_length", "progress"):
                    continue
                a, b = fixed[k][~converged], early[k][~converged]
                self.assertTrue(np.array_equal(a, b, equal_nan=True), k)

    def test_converged_problems_keep_their_section_points(self):
        for _, fixed, early, converged in self.each():
            a, b = fixed["sections"][converged], early["sections"][converged]
            self.assertLess(np.nanmax(np.abs(a - b) / np.maximum(1, np.abs(a))), 1e-5)
            np.testing.assert_array_equal(np.isnan(a), np.isnan(b))

    def test_converged_problems_keep_their_largest_expansion(self):
        for _, fixed, early, converged in self.each():
            a, b = fixed["collapse"][converged][:, 0], early["collapse"][converged][:, 0]
            self.assertLess(np.max(np.abs(a - b)), 1e-3)  # the steps' sampling of the peak

    def test_converged_problems_have_the_long_runs_lyapunov_exponent(self):
        fixed, early = self.pairs["variational"]
        converged = early["transient_length"] < 256
        reference = self.long["lyapunov"][converged]
        d = np.abs(early["lyapunov"][converged] - reference)
        short = np.abs(fixed["lyapunov"][converged] - reference)  # the fixed protocol over 16 periods
        self.assertLess(np.median(d), 1e-4)
        self.assertLess(np.percentile(d, 90), 1e-3)
        self.assertLess(np.median(d) * 20, np.median(short))  # the Floquet exponent beats a 16-period slope
        # and no early estimate is worse than the fixed protocol's own slope (measured: by at
        # most 6.4e-5): where a tangent aligns too slowly for any finite-time estimate (one
        # period-2 orbit, 3.8e-2 off the 4096-period slope in both protocols), early stop is no worse
        self.assertTrue(np.all(d <= short + 1e-4))
        # both members of a pair that reach the same orbit get the same exponent (the orbit's)
        a, b = early["lyapunov"][..., 0], early["lyapunov"][..., 1]  # the Floquet exponent is the orbit's
        same = (early["transient_length"][..., 0] < 256) & (early["transient_length"][..., 1] < 256)
        same &= np.all(np.abs(early["sections"][..., 0, :, :] - early["sections"][..., 1, :, :]) < 1e-6, axis=(-2, -1))
        self.assertGreater(same.sum(), 10)
        self.assertLess(np.median(np.abs(a - b)[same]), 2e-7)  # measured 9e-8 (docs/validation.md)
        # real multipliers: a settled slope, to 1e-3 but for that slowly aligning period-2 pair
        self.assertLessEqual((np.abs(a - b)[same] > 1e-3).sum(), 1)

    def test_less_work(self):
        for _, fixed, early, _ in self.each():
            self.assertLess(early["accepted_steps"].sum() * 1.1, fixed["accepted_steps"].sum())


if __name__ == "__main__":
    unittest.main()
