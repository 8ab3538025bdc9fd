#!/usr/bin/python3
"""Models given as equations in a job's [model] table: parsed and checked (errors with the job
file, line and column, before anything compiles), written as a model header, compiled and run
through the same kernels as the built-in models.
Usage: test_model_equations.py PATH/TO/odeatlas"""
import atexit
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

BIN = sys.argv.pop(1) if len(sys.argv) > 1 else "odeatlas"
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# One cache for the tests that do not test the cache itself: each model compiles once.
SHARED_CACHE = tempfile.mkdtemp(prefix="odeatlas-equations-cache-")
atexit.register(shutil.rmtree, SHARED_CACHE, True)
SHARED_ENV = dict(os.environ, ODEATLAS_CACHE_DIR=SHARED_CACHE)


def odeatlas(*args, env=None, check=True):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=900, env=env)
    if check and p.returncode != 0:
        raise AssertionError(f"odeatlas {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return p


def with_equations(job_path, model, out_path, rename=None, extra_top=""):
    """The job with its `model = ...` line replaced by tests/cli/equations/MODEL.toml's [model]
    table (TOML tables come after the top-level keys: the table goes last)."""
    with open(job_path) as f:
        text = f.read()
    text, n = re.subn(r'(?m)^model = "[a-z_]+"$', extra_top, text)
    assert n == 1, job_path
    with open(os.path.join(HERE, "equations", f"{model}.toml")) as f:
        table = f.read()
    for old, new in (rename or {}).items():
        text = re.sub(rf"\b{old}\b", new, text)
    with open(out_path, "w") as f:
        f.write(text + "\n" + table)


def datasets(path):
    import h5py
    with h5py.File(path, "r") as f:
        return {k: f[k][()] for k in f.keys() if isinstance(f[k], h5py.Dataset) and k != "progress"}


class Equations(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-equations-")
        cls.env = SHARED_ENV

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def pair(self, job, model, sets=(), rename=None, equations_job=None):
        """The job with the built-in model and with its equations (tests/cli/equations/MODEL.toml
        put in, or a job of its own): both atlases' fields."""
        args = ["--progress-interval", "0"]
        for s in sets:
            args += ["--set", s]
        built_in = os.path.join(self.dir, f"{model}_built_in.h5")
        odeatlas("run", os.path.join(ROOT, "jobs", *job.split("/")), "--out", built_in, *args, env=self.env)
        if equations_job:
            job_file = os.path.join(ROOT, "jobs", *equations_job.split("/"))
        else:
            job_file = os.path.join(self.dir, f"{model}.toml")
            with_equations(os.path.join(ROOT, "jobs", *job.split("/")), model, job_file, rename)
        ours = os.path.join(self.dir, f"{model}_equations.h5")
        p = odeatlas("run", job_file, "--out", ours, *args, env=self.env)
        return datasets(built_in), datasets(ours), job_file, p

    def assert_same_fields(self, a, b):
        import numpy as np
        self.assertEqual(sorted(a), sorted(b))
        for k in a:
            self.assertTrue(np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f"), k)

    def test_harmonic(self):
        a, b, _, _ = self.pair("demo_harmonic.toml", "harmonic")
        self.assert_same_fields(a, b)

    def test_duffing_with_time_in_the_forcing(self):
        a, b, _, _ = self.pair("demo_duffing.toml", "duffing", rename={"y1": "x", "y2": "v"})
        self.assert_same_fields(a, b)

    def test_lorenz_an_ensemble_and_a_lyapunov_field(self):
        a, b, job_file, p = self.pair("demo_lorenz.toml", "lorenz")
        self.assertIn("lyapunov", a)
        self.assert_same_fields(a, b)
        self.assertIn("compiled in", p.stderr)
        # The header odeatlas wrote, and the model's description with its state names.
        header = odeatlas("models", "--job", job_file, "--source", env=self.env).stdout
        self.assertIn("struct EqLorenz", header)
        self.assertIn("dy[0] = (p_sigma * (y[1] - y[0]));", header)
        described = odeatlas("models", "--job", job_file, env=self.env).stdout
        self.assertIn("eq_lorenz", described)
        self.assertIn("x, y, z", described)
        self.assertIn("[model] of", described)

    def test_bouncing_ball_impacts_and_a_stop_event(self):
        a, b, _, _ = self.pair("demo_bouncing_ball.toml", "bouncing_ball")
        self.assertIn("event_counts", a)
        self.assert_same_fields(a, b)

    SMALL_PRV = ("axes.0.linspace=[7.5, 10.0, 24]", "axes.1.linspace=[0.0, 1.0, 24]")
    SMALL_KM = ("axes.0.logspace=[-1.2293641268503577, 0.4696058774856612, 64]", "protocol.transient_periods=16",
                "protocol.recorded_periods=4")

    def test_the_valve_two_events_one_with_an_affect(self):
        a, b, _, _ = self.pair("bench/prv_grazing_k1.toml", "prv", sets=self.SMALL_PRV,
                               equations_job="bench/prv_grazing_k1_equations.toml")
        self.assertIn("event_state", a)
        self.assert_same_fields(a, b)

    def test_keller_miksis_coefficients_on_the_host(self):
        a, b, job_file, _ = self.pair("bench/km_single_frequency.toml", "km", sets=self.SMALL_KM,
                                      equations_job="bench/km_single_frequency_equations.toml")
        self.assert_same_fields(a, b)
        header = odeatlas("models", "--job", job_file, "--source", env=self.env).stdout
        # The coefficients the right-hand side reads are per-problem values; the steps to them are not.
        self.assertIn("static void coefficients(const double* p, double* c)", header)
        self.assertIn("double c_C0;", header)
        self.assertNotIn("double c_w0;", header)

    def test_specialised_the_same_fields(self):
        # Fixed parameters compiled in: the valve's all five; Keller-Miksis's all but omega_r1, its
        # pa2 = 0 folding the second forcing term away (0 * x is 0: the same value the built-in adds).
        for job, sets, needle in (("bench/prv_grazing_k1_equations.toml", self.SMALL_PRV, "((-1.25) * y[1])"),
                                  ("bench/km_single_frequency_equations.toml", self.SMALL_KM, "c_C5")):
            path = os.path.join(ROOT, "jobs", *job.split("/"))
            args = ["--progress-interval", "0"] + [x for s in sets for x in ("--set", s)]
            plain, special = (os.path.join(self.dir, f"special_{n}.h5") for n in ("plain", "special"))
            odeatlas("run", path, "--out", plain, *args, env=self.env)
            odeatlas("run", path, "--out", special, *args, "--set", "specialize=true", env=self.env)
            self.assert_same_fields(datasets(plain), datasets(special))
            header = odeatlas("models", "--job", path, "--source", "--set", "specialize=true", env=self.env).stdout
            self.assertIn("specialised", header)
            self.assertIn(needle, header)
            if "km" in job:
                self.assertNotIn("C6", header.split("void rhs")[1])
                self.assertIn("c_C5", header.split("void rhs")[1])
            for n in (plain, special):
                os.remove(n)

    def test_the_examples(self):
        import h5py
        # Unforced van der Pol at mu = 1: the limit cycle's amplitude 2.00861986 (e.g. Strogatz,
        # Nonlinear Dynamics and Chaos, ex. 7.5; computed to many digits by Rand's series).
        out = os.path.join(self.dir, "vdp.h5")
        odeatlas("run", os.path.join(ROOT, "jobs", "examples", "van_der_pol.toml"), "--out", out, "--progress-interval", "0",
                 "--set", "axes.0.linspace=[0, 0, 1]", "--set", "axes.1.linspace=[1, 1, 1]", "--set", "parameters.mu=1",
                 "--set", "solver.rtol=1e-12", "--set", "solver.atol=1e-12", env=self.env)
        with h5py.File(out, "r") as f:
            self.assertAlmostEqual(float(f["max"][()].ravel()[0]), 2.00861986087484, delta=1e-7)
            self.assertLess(abs(float(f["lyapunov"][()].ravel()[0])), 0.02)  # a limit cycle: 0
        # The pendulum with a stop against scipy's event-located integration at tight tolerance.
        out = os.path.join(self.dir, "pendulum.h5")
        odeatlas("run", os.path.join(ROOT, "jobs", "examples", "pendulum_stop.toml"), "--out", out, "--progress-interval", "0",
                 "--set", "axes.0.linspace=[12, 12, 1]", "--set", "axes.1.linspace=[7.5, 7.5, 1]",
                 "--set", "protocol.transient_periods=4", "--set", "protocol.recorded_periods=4",
                 "--set", "solver.rtol=1e-12", "--set", "solver.atol=1e-12",
                 "--set", 'output.fields=["status", "y_end", "event_counts"]', env=self.env)
        with h5py.File(out, "r") as f:
            y_end, impacts = f["y_end"][()].reshape(-1), int(f["event_counts"][()].ravel()[0])
        ref_y, ref_impacts = pendulum_reference(a=12.0, w0=7.5, c=0.5, stop=0.5, r=0.8, t_end=8.0)
        self.assertGreaterEqual(impacts, 3)
        self.assertEqual(impacts, ref_impacts)
        for got, want in zip(y_end, ref_y):
            self.assertAlmostEqual(got, want, delta=1e-6 * max(1.0, abs(want)))


class CudaKernels(unittest.TestCase):
    """The shipped example models' CUDA kernels compiled with NVRTC, which needs no GPU (a build
    with CUDA only: a CPU-only build says it has none)."""

    def test_the_examples_compile_for_the_gpu(self):
        d = tempfile.mkdtemp(prefix="odeatlas-nvrtc-")
        env = dict(os.environ, ODEATLAS_CACHE_DIR=os.path.join(d, "cache"))
        # Equations (the van der Pol example) and a model file with host functions (Keller-Miksis);
        # the pendulum's kernels (events, no variational equation) in the next test.
        jobs = [("examples/van_der_pol.toml", True), ("bench/km_single_frequency_model_file.toml", True)]
        for job, variational in jobs:
            p = odeatlas("models", "--job", os.path.join(ROOT, "jobs", *job.split("/")), "--cuda-arch", "90", env=env,
                         check=False)
            if p.returncode == 2 and "built without CUDA" in p.stderr:
                shutil.rmtree(d)
                self.skipTest("a build without CUDA")
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("for sm_90 (NVRTC", p.stdout)
            self.assertIn("compiled in", p.stdout)
            kernels = [line for line in p.stdout.split("\n") if line.startswith("  ")]
            # Every method's batch kernels (both transients, both register budgets and the
            # tile-ring form), plain and variational where the model has a variational equation,
            # and its trace kernel.
            self.assertEqual(len(kernels), 3 * (12 if variational else 6) + 3, p.stdout)
            self.assertEqual(sum(line.startswith("  ring<") for line in kernels), 3 * (4 if variational else 2), p.stdout)
            for line in kernels:
                self.assertRegex(line, r"\d+ registers, \d+ bytes stack frame", line)
            self.assertEqual("Tangent" in p.stdout, variational)
            again = odeatlas("models", "--job", os.path.join(ROOT, "jobs", *job.split("/")), "--cuda-arch", "90", env=env)
            self.assertIn("from the cache", again.stdout)
        shutil.rmtree(d)

    def test_two_processes_at_once_compile_the_kernels_once(self):
        d = tempfile.mkdtemp(prefix="odeatlas-nvrtc-two-")
        env = dict(os.environ, ODEATLAS_CACHE_DIR=os.path.join(d, "cache"))
        job = os.path.join(ROOT, "jobs", "examples", "pendulum_stop.toml")
        odeatlas("models", "--job", job, env=env, check=False)  # the CPU object first: this test is about the kernels
        both = [subprocess.Popen([BIN, "models", "--job", job, "--cuda-arch", "90"], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True, env=env) for _ in range(2)]
        outs = [p.communicate(timeout=900) for p in both]
        if any(p.returncode == 2 and "built without CUDA" in err for p, (_, err) in zip(both, outs)):
            shutil.rmtree(d)
            self.skipTest("a build without CUDA")
        self.assertEqual([p.returncode for p in both], [0, 0], outs)
        said = [out.split("\n")[0] for out, _ in outs]
        self.assertEqual(sum("compiled in" in s for s in said), 1, said)
        self.assertEqual(sum("from the cache" in s for s in said), 1, said)
        kernels = [line for line in outs[0][0].split("\n") if line.startswith("  ")]
        self.assertEqual(len(kernels), 3 * 6 + 3, outs[0][0])  # no variational kernels: a model with events
        self.assertNotIn("Tangent", outs[0][0])
        shutil.rmtree(d)


class Blowups(unittest.TestCase):
    def test_a_right_hand_side_that_gives_nan_is_a_status_not_a_crash(self):
        # x' = -1 from x = x0: log(x) in v' is NaN once x < 0, which happens before t_end = 2
        # for x0 < 2 (and never for the others).
        import h5py
        import numpy as np
        d = tempfile.mkdtemp(prefix="odeatlas-equations-nan-")
        job = os.path.join(d, "nan.toml")
        with open(job, "w") as f:
            f.write('[initial_state]\nx = 1.0\n[[axes]]\nname = "x"\nlinspace = [0.5, 3.5, 7]\n'
                    '[protocol]\nt_end = 2.0\n[output]\nfields = ["status", "y_end"]\n'
                    '[model]\nname = "falls"\nstates = ["x", "v"]\nrhs = { x = "-1", v = "log(x)" }\n')
        out = os.path.join(d, "nan.h5")
        env = SHARED_ENV
        odeatlas("run", job, "--out", out, "--progress-interval", "0", env=env)
        with h5py.File(out, "r") as f:
            status = f["status"][()]
        x0 = np.linspace(0.5, 3.5, 7)
        self.assertTrue(np.all(status[x0 < 2] == 4), status)   # non_finite
        self.assertTrue(np.all(status[x0 > 2] == 0), status)   # completed
        shutil.rmtree(d)


class OnTheGpu(unittest.TestCase):
    """Where a GPU is present: the examples' CUDA kernels (NVRTC) against the CPU."""

    def test_the_examples_on_the_gpu_against_the_cpu(self):
        import h5py
        import numpy as np
        probe = odeatlas("run", os.path.join(ROOT, "jobs", "demo_harmonic.toml"), "--backend", "cuda", "--out",
                         os.path.join(SHARED_CACHE, "probe.h5"), "--progress-interval", "0", check=False)
        if probe.returncode != 0:
            self.skipTest("no GPU here: " + probe.stderr.strip().split("\n")[-1])
        d = tempfile.mkdtemp(prefix="odeatlas-equations-gpu-")
        env = SHARED_ENV
        for job in ("van_der_pol.toml", "pendulum_stop.toml", "rossler.toml"):
            path = os.path.join(ROOT, "jobs", "examples", job)
            small = ["--set", "axes.0.linspace=" + ("[0, 6, 8]" if "van" in job else "[5, 60, 8]" if "pend" in job else
                                                   "[2, 10, 8]"), "--progress-interval", "0"]
            gpu, cpu = os.path.join(d, "gpu.h5"), os.path.join(d, "cpu.h5")
            p = odeatlas("run", path, "--out", gpu, "--backend", "cuda", *small, env=env, check=False)
            if p.returncode == 2 and ("--backend cuda:" in p.stderr or "no CUDA kernels" in p.stderr):
                shutil.rmtree(d)
                self.skipTest("no GPU here")
            self.assertEqual(p.returncode, 0, p.stderr)
            odeatlas("run", path, "--out", cpu, "--backend", "cpu", *small, env=env)
            with h5py.File(gpu, "r") as a, h5py.File(cpu, "r") as b:
                self.assertTrue(np.array_equal(a["status"][()], b["status"][()]), job)
                for k in ("max", "period", "lyapunov"):
                    if k in b and k != "period":
                        x, y = a[k][()], b[k][()]
                        # Chaotic problems part ways; most of a map agrees to the tolerances.
                        close = np.abs(x - y) <= 1e-5 * np.maximum(1, np.abs(y))
                        self.assertGreater(np.mean(close), 0.5, (job, k))
            os.remove(gpu)
            os.remove(cpu)
        shutil.rmtree(d)


VDP = os.path.join(ROOT, "jobs", "examples", "van_der_pol.toml")


class BadEquations(unittest.TestCase):
    """Each mistake: exit 2 before anything compiles, the job file, line (and column) and key
    named, no atlas written or changed."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-bad-equations-")
        # An empty cache that must stay empty: nothing is compiled for a job that is wrong.
        cls.env = dict(os.environ, ODEATLAS_CACHE_DIR=os.path.join(cls.dir, "cache"))
        with open(VDP) as f:
            cls.text = f.read()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def refused(self, text, *needles):
        job = os.path.join(self.dir, "bad.toml")
        with open(job, "w") as f:
            f.write(text)
        out = os.path.join(self.dir, "bad.h5")
        p = odeatlas("run", job, "--out", out, env=self.env, check=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        for n in needles:
            self.assertIn(n, p.stderr)
        self.assertFalse(os.path.exists(out))
        self.assertFalse(os.path.exists(os.path.join(self.dir, "cache", "models")), "compiled before the job was checked")
        return p.stderr

    def edited(self, old, new):
        self.assertIn(old, self.text)
        return self.text.replace(old, new)

    def line_col(self, text, needle, offset):
        """'bad.toml:L:C' of the character `offset` into the string holding `needle`."""
        for i, line in enumerate(text.split("\n")):
            if needle in line:
                return f"bad.toml:{i + 1}:{line.index(needle) + offset + 1}"
        raise AssertionError(needle)

    RHS = 'v = "mu*(1 - x^2)*v - x + a*cos(omega*t)"'

    def test_syntax_errors_with_line_and_column(self):
        for rhs, offset, message in (("mu*(1 - x^2)*v - x + a*cos(omega*t", 34, "expected ',' or ')'"),
                                     ("mu*(1 - x^2)*v - 2x", 18, "a name cannot start right after a number"),
                                     ("mu*(1 - x^2)*v - x)", 18, "')' without a matching '('"),
                                     ("mu*(1 - x^2)*v - x $ 2", 19, "unexpected character '$'"),
                                     ("mu*(1 - x^2)*v -", 16, "ends too soon"),
                                     ("", 0, "the expression is empty")):
            text = self.edited(self.RHS, f'v = "{rhs}"')
            where = self.line_col(text, f'v = "{rhs}"', 5 + offset)
            self.refused(text, where, "model.rhs.v", message)

    def test_unknown_names_functions_and_arities(self):
        for rhs, offset, message in (("mu*(1 - x^2)*v - q", 17, "unknown name 'q'"),
                                     ("mu*(1 - x^2)*v - foo(x)", 17, "unknown function 'foo'"),
                                     ("mu*(1 - x^2)*v - atan2(x)", 17, "atan2 takes 2 arguments, given 1"),
                                     ("mu*(1 - x^2)*v - sin(x, v)", 17, "sin takes 1 argument, given 2"),
                                     ("mu*(1 - x^2)*v - max(x)", 17, "two or more arguments"),
                                     ("mu*(1 - x^2)*v - sin", 17, "is a function")):
            text = self.edited(self.RHS, f'v = "{rhs}"')
            self.refused(text, self.line_col(text, f'v = "{rhs}"', 5 + offset), message)

    def test_names_given_twice_or_clashing(self):
        self.refused(self.edited('mu = { default', 'mu = 2.0\nmu = { default'), "mu: is given twice")
        self.refused(self.edited('states = ["x", "v"]', 'states = ["x", "mu"]'), "model.parameters.mu", "already the state mu")
        self.refused(self.edited('states = ["x", "v"]', 'states = ["x", "x"]'), "model.states[1]", "already the state x")
        self.refused(self.edited('states = ["x", "v"]', 'states = ["x", "exp"]'), "already the function exp")
        self.refused(self.edited('states = ["x", "v"]', 'states = ["t", "v"]'), "already the time t")
        self.refused(self.edited('name = "van_der_pol"', 'name = "lorenz"'), "model.name", "built-in model")
        self.refused(self.edited('[model.rhs]', '[model.intermediates]\nmu = "2"\n[model.rhs]'),
                     "model.intermediates.mu", "already the parameter mu")

    def test_states_and_right_hand_sides(self):
        self.refused(self.edited('x = 2.0', 'y3 = 2.0'), "initial_state.y3", "it has 2 (y1..y2, or x, v)")
        self.refused(self.edited('x = "v"\n', ''), "model.rhs.x", "is missing")
        self.refused(self.edited('x = "v"\n', 'x = "v"\nw = "x"\n'), "model.rhs.w", "is not a state")
        self.refused(self.edited('states = ["x", "v"]', 'states = ["v", "x"]\nwrong = 1'), "model.wrong", "unknown key")
        self.refused(self.edited('states = ["x", "v"]', 'states = []'), "model.states", "is empty")
        self.refused(self.edited('states = ["x", "v"]', 'states = ["y2", "v"]'), "would be component y1")

    def test_intermediates_in_a_circle(self):
        self.refused(self.edited('[model.rhs]', '[model.intermediates]\nk = "m + 1"\nm = "2*k"\n[model.rhs]'),
                     "model.intermediates", "k, m depend on each other in a circle")

    def test_events(self):
        event = '\n[[model.events]]\nsurface = "x"\n'
        text = self.text + event + 'affect = "mu = 0"\n'
        self.refused(text, self.line_col(text, 'affect = "mu = 0"', 10), "model.events[0].affect",
                     "assigns 'mu', which is not a state")
        self.refused(self.text + event + 'affect = ["v = -v", "v = 0"]\n', "assigns 'v' a second time")
        self.refused(self.text + event + 'affect = "v = -w"\n', "unknown name 'w'")
        self.refused(self.text + event + 'affect = "v -v"\n', "expected '=' after 'v'")
        self.refused(self.text + event + 'direction = "up"\n', "model.events[0].direction", "'up' is not a direction")
        self.refused(self.text + '\n[[model.events]]\naffect = "v = 0"\n', "model.events[0].surface", "is required")
        self.refused(self.text + event + 'name = "hit"\n[[model.events]]\nsurface = "v"\nname = "hit"\n',
                     "model.events[1].name", "already named 'hit'")

    def test_parameters(self):
        self.refused(self.edited('range = [0, inf], description = "nonlinear', 'range = [0, 0.5], description = "nonlinear'),
                     "model.parameters.mu.default", "outside its range")
        self.refused(self.edited('range = "(0, inf)"', 'range = "(0, inf"'), "model.parameters.omega.range", "is not an interval")
        self.refused(self.edited('mu = { default = 1.0,', 'mu = { value = 1.0,'), "model.parameters.mu.value", "unknown key")
        self.refused(self.edited('title =', 'specialize = 1\ntitle ='), "specialize", "expected true or false")
        self.refused(self.edited('mu = 4.0', 'mu = 4.0\nnu = 1.0'), "parameters.nu")

    def test_specialize_needs_equations(self):
        job = os.path.join(ROOT, "jobs", "demo_lorenz.toml")
        p = odeatlas("run", job, "--out", os.path.join(self.dir, "l.h5"), "--set", "specialize=true", env=self.env, check=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("specialize: needs a [model] table", p.stderr)


class Provenance(unittest.TestCase):
    def test_resume_refuses_a_changed_model_and_the_atlas_keeps_it(self):
        import h5py
        d = tempfile.mkdtemp(prefix="odeatlas-equations-resume-")
        env = SHARED_ENV
        out = os.path.join(d, "vdp.h5")
        small = ["--set", "axes.0.linspace=[0, 6, 4]", "--set", "axes.1.linspace=[0.5, 3, 4]", "--progress-interval", "0"]
        odeatlas("run", VDP, "--out", out, *small, env=env)
        with h5py.File(out, "r") as f:
            text = f.attrs["job_text"]
            text = text.decode() if isinstance(text, bytes) else text
        self.assertIn("mu*(1 - x^2)*v", text)
        self.assertIn("van_der_pol (from the equations of the job's [model] table", odeatlas("status", out, env=env).stdout)
        with open(out, "rb") as f:
            before = f.read()
        p = odeatlas("run", VDP, "--out", out, *small, "--set", "model.rhs.v=mu*(1 - x^2)*v - x", env=env, check=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("model.rhs.v", p.stderr)
        with open(out, "rb") as f:
            self.assertEqual(f.read(), before)
        shutil.rmtree(d)


def pendulum_reference(a, w0, c, stop, r, t_end):
    """scipy's DOP853 from impact to impact (each located as a terminal event), rtol 1e-13."""
    import numpy as np
    from scipy.integrate import solve_ivp

    def f(t, y):
        return [y[1], -c * y[1] - w0 * w0 * np.sin(y[0]) + a * np.cos(2 * np.pi * t)]

    def hit(t, y):
        return y[0] - stop
    hit.terminal, hit.direction = True, 1
    t, y, impacts = 0.0, [0.0, 0.0], 0
    while t < t_end:
        s = solve_ivp(f, (t, t_end), y, method="DOP853", rtol=1e-13, atol=1e-13, events=hit)
        if s.status == 1:
            impacts += 1
            t, y = s.t_events[0][0], [stop, -r * s.y_events[0][0][1]]
        else:
            t, y = t_end, list(s.y[:, -1])
    return y, impacts

if __name__ == "__main__":
    unittest.main()
