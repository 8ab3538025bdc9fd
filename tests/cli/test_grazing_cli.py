#!/usr/bin/python3
"""`odeatlas grazing` and `odeatlas render` of traces, end to end.

The focal points of the pressure relief valve's grazing lines are checked against an
independent reference: initial conditions on the seat whose orbit runs into the saddle-focus
equilibrium, found by integrating its stable manifold backwards in time with scipy's DOP853
(undoing the impact law at each seat crossing) -- a method that shares nothing with the scan.
Usage: test_grazing_cli.py PATH/TO/odeatlas"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

BIN = sys.argv.pop(1) if len(sys.argv) > 1 else "odeatlas"
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
KAPPA, DELTA, BETA, Q, R = 1.25, 10.0, 20.0, 0.3, 0.8


def odeatlas(*args, check=True):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=600)
    if check and p.returncode != 0:
        raise AssertionError(f"odeatlas {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return p


def focal_points_reference():
    """(y20, y30) of the first two seat crossings of the saddle-focus's stable manifold, backwards."""
    import numpy as np
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    def f(t, y):
        return [y[1], -KAPPA * y[1] - (y[0] + DELTA) + y[2], BETA * (Q - y[0] * math.sqrt(max(y[2], 0.0)))]

    y1 = brentq(lambda u: u * math.sqrt(u + DELTA) - Q, 0.0, 1.0)
    eq = np.array([y1, 0.0, y1 + DELTA])
    jac = np.array([[0, 1, 0], [-1, -KAPPA, 1], [-BETA * math.sqrt(eq[2]), 0, -BETA * eq[0] / (2 * math.sqrt(eq[2]))]])
    w, v = np.linalg.eig(jac)
    stable = v[:, np.argmin(w.real)].real
    seat = lambda t, y: y[0]
    seat.terminal, seat.direction = True, -1
    found = []
    for sign in (1, -1):
        y = eq + sign * 1e-8 * stable / np.linalg.norm(stable)
        for _ in range(2):
            s = solve_ivp(lambda t, y: [-d for d in f(t, y)], (0, 60), y, method="DOP853", rtol=1e-12, atol=1e-13,
                          events=seat)
            if s.status != 1:
                break
            crossing = s.y_events[0][0]
            found.append((crossing[1], crossing[2]))
            y = np.array([0.0, -crossing[1] / R, crossing[2]])  # before the impact that left with y2
            y = solve_ivp(lambda t, y: [-d for d in f(t, y)], (0, 1e-9), y, rtol=1e-12, atol=1e-13).y[:, -1]
    return found


class Grazing(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-grazing-")
        cls.atlas = os.path.join(cls.dir, "k2.h5")
        # A window holding both focal points, coarse enough for seconds on a CPU.
        odeatlas("run", os.path.join(ROOT, "jobs", "prv_grazing_k2.toml"), "--out", cls.atlas, "--set",
                 "axes.0.linspace=[7.1, 8.9, 144]", "--set", "axes.1.linspace=[0.3, 0.9, 96]")
        cls.json = os.path.join(cls.dir, "k2.json")
        cls.png = os.path.join(cls.dir, "k2.png")
        odeatlas("grazing", cls.atlas, "--out", cls.json, "--png", cls.png)
        with open(cls.json) as f:
            cls.result = json.load(f)
        cls.map_json = os.path.join(cls.dir, "k2_map.json")  # the lines of the map alone
        odeatlas("grazing", cls.atlas, "--out", cls.map_json, "--line-depth", "0", "--refine", "0")
        with open(cls.map_json) as f:
            cls.map_result = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def test_both_focal_points_match_the_stable_manifold_reference(self):
        reference = focal_points_reference()
        self.assertEqual(len(reference), 2)  # one branch runs off to infinity backwards
        points = self.result["focal_points"]
        self.assertEqual(len(points), 2, points)
        for y20, y30 in reference:
            p = min(points, key=lambda p: math.hypot(p["y2"] - y20, p["y3"] - y30))
            self.assertTrue(p["refined"])
            # Within the stated uncertainty (and the reference's own ~1e-8), and that is small: the
            # estimates wander by up to ~1e-6 over the finest windows, where the tip's min_speed
            # no longer falls (the integration's accuracy, rtol 1e-10, floors it)
            self.assertLess(abs(p["y2"] - y20), p["uncertainty_y2"] + 2e-8, p)
            self.assertLess(abs(p["y3"] - y30), p["uncertainty_y3"] + 2e-8, p)
            self.assertLess(p["uncertainty_y2"], 5e-6)
            self.assertLess(p["uncertainty_y3"], 5e-6)
            speeds = p["min_speeds"]
            self.assertLess(speeds[-1], 1e-2 * speeds[0])  # the cusp's tip: |f| -> 0

    def test_lines_of_the_map_alone_are_where_y2e_jumps_from_zero(self):
        import h5py
        import numpy as np
        res = self.map_result
        self.assertNotIn("line_sampling", res)
        self.assertEqual(res["order"], 2)
        self.assertEqual((res["x"]["name"], res["y"]["name"]), ("y2", "y3"))
        self.assertGreater(len(res["lines"]), 3)
        with h5py.File(self.atlas, "r") as f:
            y2e = np.abs(f["event_state"][:, :, 0])
            y3, y2 = f["y3"][()], f["y2"][()]
        dx, dy = y2[1] - y2[0], y3[1] - y3[0]
        checked = 0
        for line in res["lines"]:
            for x, y in line["points"]:
                # A point lies between two neighbouring cells, one nearly 0, the other not.
                fx, fy = (x - y2[0]) / dx, (y - y3[0]) / dy
                i, j = int(math.floor(fx + 1e-9)), int(math.floor(fy + 1e-9))
                a, b = (y2e[j, i], y2e[j, i + 1]) if abs(fx - i - 0.5) < 1e-6 else (y2e[j, i], y2e[j + 1, i])
                self.assertLess(min(a, b), 0.35)
                self.assertGreater(max(a, b) - min(a, b), 0.25)
                checked += 1
        self.assertGreater(checked, 100)

    def straddles_near(self, y3_range, y2_range, point, within):
        """Whether a fresh atlas of the job over the given ranges ([low, high, count]) has two
        neighbouring cells that straddle a line (as `grazing` judges them) within `within` (in
        (y2, y3)) of the point: an independent look at a line found between the map's cells."""
        import h5py
        import numpy as np
        atlas = os.path.join(self.dir, "check.h5")
        odeatlas("run", os.path.join(ROOT, "jobs", "prv_grazing_k2.toml"), "--out", atlas, "--restart", "--progress-interval", "0",
                 "--set", f"axes.0.linspace={list(y3_range)}", "--set", f"axes.1.linspace={list(y2_range)}")
        with h5py.File(atlas, "r") as f:
            v = np.abs(f["event_state"][:, :, 0])
            y3, y2 = f["y3"][()], f["y2"][()]
        for axis in (0, 1):
            if v.shape[axis] < 2:
                continue
            a, b = (v[:-1, :], v[1:, :]) if axis == 0 else (v[:, :-1], v[:, 1:])
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            hit = (lo < 0.35) & (hi - lo > 0.25) & (lo < 0.4 * hi)
            for j, i in zip(*np.nonzero(hit)):
                x = (y2[i] + y2[i + 1]) / 2 if axis == 1 else y2[i]
                y = (y3[j] + y3[j + 1]) / 2 if axis == 0 else y3[j]
                if abs(x - point[0]) <= within[0] and abs(y - point[1]) <= within[1]:
                    return True
        return False

    def test_lines_between_the_cells_are_sampled_and_traced(self):
        import h5py
        import numpy as np
        res = self.result
        s, t = res["line_sampling"], res["line_tracing"]
        self.assertEqual(s["depth"], 6)
        self.assertLessEqual(s["problems_integrated"] + t["problems_integrated"], s["budget"])
        self.assertGreater(s["hidden_on_map"], 0)
        self.assertGreater(t["pieces"], 0)
        self.assertGreaterEqual(len(res["lines"]), len(self.map_result["lines"]))
        with h5py.File(self.atlas, "r") as f:
            y2e = np.abs(f["event_state"][:, :, 0])
            y3, y2 = f["y3"][()], f["y2"][()]
        dx, dy = y2[1] - y2[0], y3[1] - y3[0]
        hidden, traced = [], []
        for line in res["lines"]:
            if line["traced"]:
                traced.append(line)
                continue
            for x, y in line["points"]:
                # On an edge between two cells whose |y2E| jumps (sampled there), within 2^-7 of a cell of the line.
                fx, fy = (x - y2[0]) / dx, (y - y3[0]) / dy
                on_row = abs(fy - round(fy)) < 1e-6
                i, j = (math.floor(fx), round(fy)) if on_row else (round(fx), math.floor(fy))
                a, b = (y2e[j, i], y2e[j, i + 1]) if on_row else (y2e[j, i], y2e[j + 1, i])
                self.assertGreater(abs(a - b), 0.25, (x, y))
                if not (min(a, b) < 0.35 and min(a, b) < 0.4 * max(a, b)):
                    hidden.append((x, y, on_row))
        self.assertTrue(hidden)
        # Crossings the map's cells do not show, confirmed by atlases across them at 1/64 of a cell.
        for x, y, on_row in hidden[:: max(1, len(hidden) // 3)][:3]:
            if on_row:
                ok = self.straddles_near([y, y, 1], [x - dx / 8, x + dx / 8, 17], (x, y), (dx / 32, 0))
            else:
                ok = self.straddles_near([y - dy / 8, y + dy / 8, 17], [x, x, 1], (x, y), (0, dy / 32))
            self.assertTrue(ok, f"no line across ({x}, {y}) at 1/64 of a cell")
        # Traced lines: a line within an eighth of a cell of the middle of the three longest.
        for line in sorted(traced, key=lambda l: -l["length"])[:3]:
            x, y = line["points"][len(line["points"]) // 2]
            ok = self.straddles_near([y - dy / 8, y + dy / 8, 33], [x - dx / 8, x + dx / 8, 33], (x, y), (dx / 8, dy / 8))
            self.assertTrue(ok, f"no line near the traced point ({x}, {y})")

    def test_png_marks_lines(self):
        import matplotlib.image
        img = matplotlib.image.imread(self.png)
        blue = (img[..., 2] > 0.6) & (img[..., 0] < 0.3)
        self.assertGreater(blue.sum(), 100)

    def test_bad_requests_are_one_line_errors(self):
        out = os.path.join(self.dir, "x.json")
        for args, needle in ((["--ratio", "1.5"], "--ratio"), (["--field", "nope"], "no field"), (["--refine", "2"], "--refine"),
                             (["--refine", "-1"], "--refine"), (["--select", "component=y9"], "labels"),
                             (["--line-depth", "-1"], "--line-depth"), (["--line-budget", "0"], "--line-budget"),
                             (["--trace-lattice", "1"], "--trace-lattice"), (["--trace-levels", "0"], "--trace-levels")):
            p = odeatlas("grazing", self.atlas, "--out", out, *args, check=False)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(needle, p.stderr)
            self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
        for args, needle in ((["--out", os.path.join(self.dir, "none", "x.json")], "--out"),
                             (["--out", out, "--png", os.path.join(self.dir, "none", "x.png")], "--png")):
            p = odeatlas("grazing", self.atlas, *args, check=False)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(needle + " " + os.path.join(self.dir, "none"), p.stderr)
            self.assertIn("does not exist", p.stderr)
        self.assertFalse(os.path.exists(out))  # refused before anything was written
        p = odeatlas("grazing", os.path.join(self.dir, "missing.h5"), "--out", out, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no such file", p.stderr)
        self.assertFalse(os.path.exists(out))


class AnyGrid(unittest.TestCase):
    """Both focal points, and nothing else, from the k = 2 map of the whole window at grids where
    the map's own minima mislead (at 256 x 256 the cell nearest F1 ranks 44th among them, behind
    a false minimum 10 cells away that used to hide it), square and not."""

    def test_both_focal_points_at_any_grid(self):
        reference = focal_points_reference()
        d = tempfile.mkdtemp(prefix="odeatlas-grids-")
        for ny, nx in ((256, 256), (200, 320)):
            with self.subTest(grid=f"{nx} x {ny}"):
                atlas, out = os.path.join(d, f"{nx}x{ny}.h5"), os.path.join(d, f"{nx}x{ny}.json")
                odeatlas("run", os.path.join(ROOT, "jobs", "prv_grazing_k2.toml"), "--out", atlas, "--progress-interval", "0",
                         "--set", f"axes.0.linspace=[7.0, 10.0, {ny}]", "--set", f"axes.1.linspace=[0.0, 1.0, {nx}]")
                odeatlas("grazing", atlas, "--out", out)
                with open(out) as f:
                    res = json.load(f)
                points = res["focal_points"]
                self.assertEqual(len(points), 2, points)
                for y20, y30 in reference:
                    p = min(points, key=lambda p: math.hypot(p["y2"] - y20, p["y3"] - y30))
                    self.assertLess(abs(p["y2"] - y20), p["uncertainty_y2"] + 2e-8, p)
                    self.assertLess(abs(p["y3"] - y30), p["uncertainty_y3"] + 2e-8, p)
                    self.assertLess(max(p["uncertainty_y2"], p["uncertainty_y3"]), 5e-6, p)
                # what was tried, and why it was not a focal point
                search, rejected = res["focal_search"], res["rejected_candidates"]
                self.assertEqual(search["candidates"], len(rejected) + 2)
                self.assertGreater(len(rejected), 20)
                self.assertTrue(all(r["why"] and r["screened_min_speeds"] for r in rejected))
                self.assertTrue(any("levels off" in r["why"] for r in rejected))
                self.assertLessEqual(search["problems_integrated"], search["candidates"] * (768 + 32768))
        shutil.rmtree(d)


def line_points(result, n):
    """The points of every line, every 0.1 cell along it, in cells of an n x n grid of the window."""
    import numpy as np
    out = []
    for line in result["lines"]:
        p = np.array(line["points"])
        p = np.c_[p[:, 0] * (n - 1), (p[:, 1] - 7.0) / 3.0 * (n - 1)]
        for a, b in zip(p[:-1], p[1:]):
            m = max(1, int(np.ceil(np.hypot(*(b - a)) / 0.1)))
            out.append(a + (b - a) * np.linspace(0, 1, m, endpoint=False)[:, None])
        out.append(p[-1:])
    return np.vstack(out)


class LinesAcrossGrids(unittest.TestCase):
    """The lines of order k from a 256^2 map of the whole window against those from the 512^2
    map, in cells of the 256^2 grid. Every line of the coarse map lies within one of its cells of
    a line of the fine map (nothing false), for k = 1 and 2. For k = 1 also the other way round (the
    symmetric Hausdorff distance): the strip along y20 = 0 that narrows to nothing at y30 = 10,
    thinner than either grid's cells over most of its length, is traced from both. For k = 2 the
    fine map has lines that no sample of the coarse one touches (the spirals' windings within two
    cells of the focal points, an isolated strip 0.06 long; docs/validation.md): 98 % of its
    points are within one cell."""

    def test_lines_agree_within_a_cell(self):
        from scipy.spatial import cKDTree
        import numpy as np
        d = tempfile.mkdtemp(prefix="odeatlas-lines-")
        for k in (1, 2):
            results = {}
            for n in (256, 512):
                atlas, out = os.path.join(d, f"k{k}_{n}.h5"), os.path.join(d, f"k{k}_{n}.json")
                odeatlas("run", os.path.join(ROOT, "jobs", f"prv_grazing_k{k}.toml"), "--out", atlas, "--progress-interval", "0",
                         "--set", f"axes.0.linspace=[7.0, 10.0, {n}]", "--set", f"axes.1.linspace=[0.0, 1.0, {n}]")
                odeatlas("grazing", atlas, "--out", out, "--refine", "0")
                with open(out) as f:
                    results[n] = json.load(f)
            coarse, fine = line_points(results[256], 256), line_points(results[512], 256)
            to_fine, _ = cKDTree(fine).query(coarse)
            to_coarse, _ = cKDTree(coarse).query(fine)
            with self.subTest(k=k):
                self.assertTrue(all(r["line_tracing"]["budget_spent"] is False for r in results.values()))
                self.assertLess(to_fine.max(), 1.0)
                if k == 1:
                    self.assertLess(to_coarse.max(), 1.0)
                    # the strip along y20 = 0, traced to within 0.02 of its tip at y30 = 10 from both grids
                    for r in results.values():
                        top = max(y for l in r["lines"] for x, y in l["points"] if x < 0.002)
                        self.assertGreater(top, 9.98)
                else:
                    self.assertGreater(np.mean(to_coarse <= 1.0), 0.98)
        shutil.rmtree(d)


class UnfinishedAtlas(unittest.TestCase):
    def test_problems_not_computed_yet_take_part_in_nothing(self):
        import signal
        import time
        d = tempfile.mkdtemp(prefix="odeatlas-partial-")
        atlas = os.path.join(d, "p.h5")
        p = subprocess.Popen([BIN, "run", os.path.join(ROOT, "jobs", "prv_grazing_demo.toml"), "--out", atlas, "--set",
                              "axes.0.linspace=[7.0, 10.0, 256]", "--set", "axes.1.linspace=[0.0, 1.0, 256]",
                              "--set", "output.tile_size=256", "--backend", "cpu"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        done = 0
        for _ in range(400):
            time.sleep(0.02)
            if os.path.exists(atlas):
                s = odeatlas("status", atlas, check=False).stdout
                line = [l for l in s.splitlines() if l.startswith("tiles:")]
                done = int(line[0].split()[1]) if line else 0
                if done >= 20:
                    break
        p.send_signal(signal.SIGINT)
        self.assertEqual(p.wait(timeout=60), 75)
        out = os.path.join(d, "p.json")
        odeatlas("grazing", atlas, "--out", out, "--refine", "0")
        with open(out) as f:
            res = json.load(f)
        # Cells not computed yet hold the fill values (NaN); none of them may look like a focal point or a line.
        self.assertTrue(all(fp["map_min_speed"] > 1e-6 for fp in res["focal_points"]), res["focal_points"])
        import h5py
        with h5py.File(atlas, "r") as f:
            status = f["status"][()]
            y3 = f["y3"][()]
        self.assertTrue((status < 0).any() and (status >= 0).any(), "the run was not cut mid-way")
        for line in res["lines"]:
            for _, y in line["points"]:
                fy = (y - y3[0]) / (y3[1] - y3[0])
                for row in {math.floor(fy + 1e-9), math.ceil(fy - 1e-9)}:  # the cells it lies between
                    self.assertTrue((status[row] >= 0).all(), f"a line point at y3 = {y} touches uncomputed cells")
        shutil.rmtree(d)


class TraceFigure(unittest.TestCase):
    def test_figure3_marks_grazings_and_impacts(self):
        import matplotlib.image
        d = tempfile.mkdtemp(prefix="odeatlas-fig3-")
        files = []
        for y30 in ("8.66", "8.58"):
            p = odeatlas("trace", "pressure_relief_valve", "--y0", f"0,0.4,{y30}", "--max-events", "impact=3", "--method",
                         "dopri5", "--rtol", "1e-12", "--atol", "1e-12", "--steps")
            files.append(os.path.join(d, f"{y30}.csv"))
            with open(files[-1], "w") as f:
                f.write(p.stdout)
        png = os.path.join(d, "fig3.png")
        odeatlas("render", *files, "--label", "y30 = 8.66", "--label", "y30 = 8.58", "--out", png)
        img = matplotlib.image.imread(png)
        self.assertEqual(img.shape[0], 600)  # two panels
        red = (img[..., 0] > 0.8) & (img[..., 1] < 0.2) & (img[..., 2] < 0.2)
        blue = (img[..., 2] > 0.8) & (img[..., 0] < 0.2)
        for top in (0, 300):  # every panel has a grazing and transversal impacts
            self.assertGreater(red[top:top + 300].sum(), 20)
            self.assertGreater(blue[top:top + 300].sum(), 20)
        bad = os.path.join(d, "bad.csv")
        with open(bad, "w") as f:
            f.write("kind,t,y1,y2,y3\nstep,0.1,x,0,0\n")
        p = odeatlas("render", bad, "--out", png, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("bad.csv:2", p.stderr)
        p = odeatlas("render", files[0], "--component", "y7", "--out", png, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("no column 'y7'", p.stderr)
        shutil.rmtree(d)


if __name__ == "__main__":
    unittest.main(verbosity=2)
