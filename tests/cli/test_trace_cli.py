#!/usr/bin/python3
"""`odeatlas trace` and `odeatlas models` end to end, against independent references:
scipy's DOP853 at 1e-13 for Lorenz, the closed-form bouncing ball, exact section times.
Usage: test_trace_cli.py PATH/TO/odeatlas"""
import csv
import io
import math
import subprocess
import sys
import unittest

BIN = sys.argv.pop(1) if len(sys.argv) > 1 else "odeatlas"


def trace(*args, check=True):
    p = subprocess.run([BIN, "trace", *args], capture_output=True, text=True, timeout=120)
    if check and p.returncode != 0:
        raise AssertionError(f"exit {p.returncode}: {p.stderr}")
    return p


def rows(out):
    r = list(csv.reader(io.StringIO(out)))
    return r[0], [(row[0], [float(x) for x in row[1:]]) for row in r[1:]]


class Trace(unittest.TestCase):
    def test_lorenz_matches_scipy_dop853(self):
        from scipy.integrate import solve_ivp
        s, r, b = 10.0, 28.0, 8.0 / 3.0
        ref = solve_ivp(lambda t, y: [s * (y[1] - y[0]), y[0] * (r - y[2]) - y[1], y[0] * y[1] - b * y[2]],
                        (0, 2.0), [1.0, 1.0, 1.0], method="DOP853", rtol=1e-13, atol=1e-13).y[:, -1]
        for method in ("dopri5", "rkck45"):
            p = trace("lorenz", "--y0", "1,1,1", "--t-end", "2", "--method", method, "--rtol", "1e-12", "--atol", "1e-12")
            header, data = rows(p.stdout)
            self.assertEqual(header, ["kind", "t", "y1", "y2", "y3"])
            kind, end = data[-1]
            self.assertEqual(kind, "end")
            self.assertEqual(end[0], 2.0)
            err = max(abs(a - c) / max(1, abs(c)) for a, c in zip(end[1:], ref))
            self.assertLess(err, 1e-8, method)
            self.assertIn("status: completed", p.stderr)

    def test_bouncing_ball_impacts_are_analytic(self):
        g, rc = 9.81, 0.7
        p = trace("bouncing_ball", "--y0", "2,0", "--set", f"g={g}", "--set", f"r={rc}", "--max-events", "impact=5",
                  "--rtol", "1e-11", "--atol", "1e-11")
        _, data = rows(p.stdout)
        impacts = [y for k, y in data if k == "impact"]
        self.assertEqual(len(impacts), 5)
        v, t = math.sqrt(2 * g * 2), math.sqrt(2 * 2 / g)
        for row in impacts:
            self.assertAlmostEqual(row[0], t, delta=1e-9)
            self.assertAlmostEqual(row[2], -v, delta=1e-9)  # the state just before the affect
            v *= rc
            t += 2 * v / g
        self.assertIn("status: event_limit", p.stderr)
        self.assertEqual(data[-1][0], "end")

    def test_sections_steps_and_order_of_rows(self):
        T = 2 * math.pi / 1.5
        p = trace("harmonic", "--y0", "1,0", "--set", "omega=1.5", "--section-period", repr(T),
                  "--transient", "2", "--samples", "3", "--steps", "--rtol", "1e-11", "--atol", "1e-11")
        _, data = rows(p.stdout)
        sections = [y for k, y in data if k == "section"]
        self.assertEqual(len(sections), 3)
        for k, row in enumerate(sections):
            self.assertEqual(row[0], (3 + k) * T)
            self.assertAlmostEqual(row[1], 1.0, delta=1e-8)
        steps = [y for k, y in data if k == "step"]
        self.assertGreater(len(steps), 10)
        times = [y[0] for _, y in data]
        self.assertEqual(times, sorted(times))
        self.assertEqual(data[-1][0], "end")

    def test_rk4_fixed_step(self):
        p = trace("harmonic", "--y0", "1,0", "--t-end", "1", "--method", "rk4", "--dt", "0.001")
        _, data = rows(p.stdout)
        self.assertAlmostEqual(data[-1][1][1], math.cos(1.0), delta=1e-12)
        self.assertIn("accepted steps 1000,", p.stderr)

    def test_duffing_against_tighter_run(self):
        args = ["duffing", "--y0", "0.5,0", "--t-end", "30"]
        a = rows(trace(*args, "--method", "rkck45", "--rtol", "1e-10", "--atol", "1e-10").stdout)[1][-1][1]
        b = rows(trace(*args, "--method", "dopri5", "--rtol", "1e-13", "--atol", "1e-13").stdout)[1][-1][1]
        for x, y in zip(a, b):
            self.assertAlmostEqual(x, y, delta=1e-7)

    def test_figure3_g0_and_g2(self):
        # The founding paper's Fig. 3: y30 = 8.66 grazes at its first return to the seat (G^0);
        # y30 = 8.58 grazes after two transversal impacts (G^2).
        def events(y30):
            p = trace("pressure_relief_valve", "--y0", f"0,0.4,{y30}", "--max-events", "impact=3",
                      "--method", "dopri5", "--rtol", "1e-12", "--atol", "1e-12")
            return [(k, y) for k, y in rows(p.stdout)[1] if k in ("impact", "turn")]
        first = events(8.66)
        self.assertEqual(first[0][0], "impact")
        self.assertLess(abs(first[0][1][2]), 0.1)
        second = events(8.58)
        self.assertEqual([k for k, _ in second[:3]], ["impact", "impact", "turn"])
        self.assertLess(second[2][1][1], 0.01)  # y1 at the turn: touching the seat

    def test_chatter_status(self):
        p = trace("bouncing_ball", "--y0", "1,0", "--t-end", "10", "--rtol", "1e-10", "--atol", "1e-10")
        self.assertIn("status: chatter", p.stderr)

    def test_solver_settings(self):
        p = trace("lorenz", "--y0", "1,1,1", "--t-end", "100", "--solver", "max_steps=50")
        self.assertIn("status: max_steps", p.stderr)

    def test_max_rows_cut_is_an_error(self):
        p = trace("harmonic", "--y0", "1,0", "--t-end", "10", "--steps", "--max-rows", "5", check=False)
        self.assertEqual(p.returncode, 1)
        self.assertIn("max-rows", p.stderr)


class BadInput(unittest.TestCase):
    CASES = [
        (["lorenz", "--y0", "1,1"], "dimension 3"),
        (["no_such_model", "--y0", "1"], "unknown model"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--set", "mass=2"], "mass"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--set", "omega=abc"], "omega"),
        (["harmonic", "--y0", "1,nan", "--t-end", "1"], "finite"),
        (["harmonic", "--y0", "1,inf", "--t-end", "1"], "finite"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--rtol", "-1e-8"], "rtol"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--atol", "-1"], "atol"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--method", "euler"], "method"),
        (["harmonic", "--y0", "1,0", "--t-end", "-1"], "t-end"),
        (["harmonic", "--y0", "1,0"], "--t-end"),
        (["bouncing_ball", "--y0", "1,0", "--max-events", "bounce=3"], "bounce"),
        (["bouncing_ball", "--y0", "1,0", "--max-events", "impact=0"], "positive"),
        (["harmonic", "--y0", "1,0", "--section-period", "1"], "--samples"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--dt", "0"], "dt"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--solver", "safety=2"], "safety"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--solver", "bogus=2"], "bogus"),
        (["harmonic", "--y0", "1,0", "--t-end", "1", "--bogus-flag"], "bogus"),
        (["pressure_relief_valve", "--y0", "0,0.4,8.6", "--t-end", "1", "--set", "r=1.5"], "r = 1.5 is outside"),
        (["pressure_relief_valve", "--y0", "0,0.4,8.6", "--t-end", "1", "--set", "q=-1"], "q = -1 is outside"),
    ]

    def test_each_gets_one_clear_line_and_exit_2(self):
        for args, needle in self.CASES:
            with self.subTest(args=args):
                p = trace(*args, check=False)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertEqual(p.stdout, "")
                lines = p.stderr.strip().splitlines()
                self.assertEqual(len(lines), 1, p.stderr)
                self.assertIn(needle, lines[0])


class Models(unittest.TestCase):
    def test_lists_models_parameters_units_events(self):
        p = subprocess.run([BIN, "models"], capture_output=True, text=True, check=True)
        for name in ("harmonic", "lorenz", "duffing", "bouncing_ball", "pressure_relief_valve", "kappa", "omega", "sigma", "rho", "beta",
                     "impact", "falling", "m/s^2"):
            self.assertIn(name, p.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
