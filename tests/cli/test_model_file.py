#!/usr/bin/python3
"""Models given at run time: a model header outside the tree (`model_file` in a job,
`--model-file` for `trace` and `models`), compiled with the configure-time compiler and flags,
cached, loaded, and run through the same kernels as the built-in models.
Usage: test_model_file.py PATH/TO/odeatlas [MPIEXEC]"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

BIN = sys.argv.pop(1) if len(sys.argv) > 1 else "odeatlas"
MPIEXEC = sys.argv.pop(1) if len(sys.argv) > 1 else "mpirun"
for k, v in {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
             "OMPI_MCA_rmaps_base_oversubscribe": "1"}.items():
    os.environ.setdefault(k, v)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def odeatlas(*args, env=None, check=True):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=900, env=env)
    if check and p.returncode != 0:
        raise AssertionError(f"odeatlas {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return p


def with_model_file(job_path, model_file, out_path, extra=""):
    """The job with its `model = ...` line replaced by `model_file = ...`."""
    with open(job_path) as f:
        text = f.read()
    text, n = re.subn(r'(?m)^model = "[a-z_]+"$', f'model_file = "{model_file}"', text)
    assert n == 1, job_path
    with open(out_path, "w") as f:
        f.write(text + extra)


def fields_equal(test, a, b):
    import h5py
    import numpy as np
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names = [k for k in fa.keys() if isinstance(fa[k], h5py.Dataset) and k not in ("progress",)]
        test.assertEqual(sorted(names), sorted(k for k in fb.keys() if isinstance(fb[k], h5py.Dataset)))
        for k in names:
            x, y = fa[k][()], fb[k][()]
            if x.dtype.kind == "f":
                test.assertTrue(np.array_equal(x, y, equal_nan=True), k)
            else:
                test.assertTrue(np.array_equal(x, y), k)
        return names


class ModelFile(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="odeatlas-model-file-")
        cls.env = dict(os.environ, ODEATLAS_CACHE_DIR=os.path.join(cls.dir, "cache"))
        for model in ("lorenz", "pressure_relief_valve", "harmonic", "duffing", "bouncing_ball", "keller_miksis"):
            shutil.copy(os.path.join(ROOT, "models", f"{model}.hpp"), os.path.join(cls.dir, f"my_{model}.hpp"))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)

    def run_pair(self, job, model, name, sets=()):
        """The job with the built-in model and with its copy as a model file: the same fields."""
        args = ["--progress-interval", "0"] + [x for s in sets for x in ("--set", s)]
        built_in = os.path.join(self.dir, f"{name}_built_in.h5")
        odeatlas("run", os.path.join(ROOT, "jobs", job), "--out", built_in, *args, env=self.env)
        job_file = os.path.join(self.dir, f"{name}.toml")
        with_model_file(os.path.join(ROOT, "jobs", job), f"my_{model}.hpp", job_file)
        from_file = os.path.join(self.dir, f"{name}_file.h5")
        p = odeatlas("run", job_file, "--out", from_file, *args, env=self.env)
        return built_in, from_file, job_file, p

    def test_every_other_built_in_model_too(self):
        # Harmonic, Duffing (forcing in t), the bouncing ball (impacts, a stop event) and
        # Keller-Miksis (coefficients computed on the host, a global section) copied out of models/.
        for job, model, sets in (("demo_harmonic.toml", "harmonic", ()), ("demo_duffing.toml", "duffing", ()),
                                 ("demo_bouncing_ball.toml", "bouncing_ball", ()),
                                 ("km_dual_4_3_demo.toml", "keller_miksis", ("axes.0.linspace=[0.0, 2.0, 6]",
                                                                            "axes.1.linspace=[0.0, 2.0, 6]",
                                                                            "protocol.transient_periods=32"))):
            a, b, _, _ = self.run_pair(job, model, model, sets)
            fields_equal(self, a, b)

    def test_a_copied_built_in_model_gives_the_same_atlas(self):
        # Lorenz: an ensemble, per-component fields and the variational equation (Lyapunov).
        a, b, job_file, p = self.run_pair("demo_lorenz.toml", "lorenz", "lorenz")
        self.assertIn("compiled in", p.stderr)
        self.assertIn("lyapunov", fields_equal(self, a, b))
        # The atlas keeps the model's text and where it came from.
        import h5py
        with h5py.File(b, "r") as f:
            text = f.attrs["job_text"]
            text = text.decode() if isinstance(text, bytes) else text
        self.assertIn("model_source", text)
        self.assertIn("struct Lorenz", text)
        self.assertIn("my_lorenz.hpp", text)
        # A second run compiles nothing.
        p = odeatlas("run", job_file, "--out", os.path.join(self.dir, "again.h5"), "--progress-interval", "0", env=self.env)
        self.assertNotIn("compiled in", p.stderr)
        self.assertIn("from the cache", p.stderr)
        # Other commands read the model from the atlas.
        s = odeatlas("status", b, env=self.env)
        self.assertIn("lorenz", s.stdout)

    def test_the_shipped_example_against_a_published_exponent(self):
        # jobs/examples/rossler.toml at a = b = 0.2, c = 5.7: the largest Lyapunov exponent is
        # 0.0714 (J.C. Sprott, Chaos and Time-Series Analysis, 2003, table A.5)
        import h5py
        out = os.path.join(self.dir, "rossler.h5")
        odeatlas("run", os.path.join(ROOT, "jobs", "examples", "rossler.toml"), "--out", out, "--progress-interval", "0",
                 "--set", "axes.0.linspace=[5.7, 5.7, 1]", "--set", "axes.1.linspace=[0.2, 0.2, 1]",
                 "--set", "protocol.t_end=5000", env=self.env)
        with h5py.File(out, "r") as f:
            self.assertEqual(f["status"][0, 0], 0)
            self.assertAlmostEqual(f["lyapunov"][0, 0], 0.0714, delta=0.004)
        p = odeatlas("run", os.path.join(ROOT, "jobs", "examples", "rossler.toml"), "--out", os.path.join(self.dir, "r2.h5"),
                     "--backend", "cuda", env=self.env, check=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        # A build without CUDA has no CUDA kernels for it; one with CUDA compiles them (NVRTC),
        # but not on a machine without a GPU.
        self.assertTrue("no CUDA kernels yet" in p.stderr or "--backend cuda:" in p.stderr, p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "r2.h5")))

    def test_events_too(self):
        # The valve: impacts with affects, the stop event, event fields.
        a, b, _, _ = self.run_pair("prv_grazing_demo.toml", "pressure_relief_valve", "prv")
        self.assertIn("event_state", fields_equal(self, a, b))

    def test_trace_and_models_take_a_model_file(self):
        path = os.path.join(self.dir, "my_lorenz.hpp")
        args = ["--y0", "1,1,1", "--t-end", "2", "--method", "dopri5"]
        built_in = odeatlas("trace", "lorenz", *args, env=self.env).stdout
        from_file = odeatlas("trace", "--model-file", path, *args, env=self.env).stdout
        self.assertEqual(built_in, from_file)
        p = odeatlas("trace", "duffing", "--model-file", path, *args, env=self.env, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("is 'lorenz', not 'duffing'", p.stderr)
        m = odeatlas("models", "--model-file", path, env=self.env).stdout
        self.assertIn("lorenz  (dimension 3", m)
        self.assertIn("compiled at run time", m)
        self.assertIn("Prandtl", m)
        # A job's model and its source: the model file's as the job keeps it, or a built-in's header.
        job_file = os.path.join(self.dir, "models_job.toml")
        with_model_file(os.path.join(ROOT, "jobs", "demo_lorenz.toml"), "my_lorenz.hpp", job_file)
        with open(path) as f:
            self.assertEqual(odeatlas("models", "--job", job_file, "--source", env=self.env).stdout, f.read())
        with open(os.path.join(ROOT, "models", "lorenz.hpp")) as f:
            built_in_job = os.path.join(ROOT, "jobs", "demo_lorenz.toml")
            self.assertEqual(odeatlas("models", "--job", built_in_job, "--source", env=self.env).stdout, f.read())
        self.assertIn("the model file of", odeatlas("models", "--job", job_file, env=self.env).stdout)
        p = odeatlas("models", "--source", env=self.env, check=False)
        self.assertEqual(p.returncode, 2)
        self.assertIn("--source needs", p.stderr)

    def test_a_model_that_does_not_compile_names_its_file_and_line(self):
        broken = os.path.join(self.dir, "broken.hpp")
        with open(os.path.join(self.dir, "my_lorenz.hpp")) as f:
            lines = f.read().split("\n")
        at = next(i for i, l in enumerate(lines) if "dy[0] =" in l)
        lines[at] = lines[at].replace("sigma *", "sigma * undefined_name *")
        with open(broken, "w") as f:
            f.write("\n".join(lines))
        job_file = os.path.join(self.dir, "broken.toml")
        with_model_file(os.path.join(ROOT, "jobs", "demo_lorenz.toml"), "broken.hpp", job_file)
        out = os.path.join(self.dir, "broken.h5")
        p = odeatlas("run", job_file, "--out", out, env=self.env, check=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn(f"broken.hpp:{at + 1}:", p.stderr)
        self.assertIn("undefined_name", p.stderr)
        self.assertFalse(os.path.exists(out))
        # No model in the file; a model file that is not there.
        with open(os.path.join(self.dir, "empty.hpp"), "w") as f:
            f.write("// nothing\nstruct NotAModel { int x; };\n")
        for model_file, needle in (("empty.hpp", "no model in it"), ("missing.hpp", "cannot read the model file")):
            with_model_file(os.path.join(ROOT, "jobs", "demo_lorenz.toml"), model_file, job_file)
            p = odeatlas("run", job_file, "--out", out, env=self.env, check=False)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(needle, p.stderr)
            self.assertIn("model_file", p.stderr)
            self.assertFalse(os.path.exists(out))

    def harmonic_variant(self, file_name, factor, namespace="odeatlas::models", name="harmonic", parameter="omega"):
        """models/harmonic.hpp with y2' = -FACTOR omega^2 y1, in another namespace, name and parameter
        name if asked (the struct stays Harmonic), and a job over three values of its parameter."""
        with open(os.path.join(ROOT, "models", "harmonic.hpp")) as f:
            text = f.read()
        for old, new in (("-omega * omega * y[0]", f"-{factor} * omega * omega * y[0]"),
                         ("namespace odeatlas::models {", f"namespace {namespace} {{"),
                         ('name = "harmonic"', f'name = "{name}"'), ('{"omega", 1.0', f'{{"{parameter}", 1.0')):
            self.assertIn(old, text)
            text = text.replace(old, new)
        with open(os.path.join(self.dir, file_name), "w") as f:
            f.write(text)
        job = os.path.join(self.dir, file_name.replace(".hpp", ".toml"))
        with open(job, "w") as f:
            f.write(f'model_file = "{file_name}"\n[initial_state]\ny1 = 1.0\n[[axes]]\nname = "{parameter}"\n'
                    'values = [1.0, 1.5, 2.0]\n[protocol]\nt_end = 3.0\n'
                    '[output]\nfields = ["status", "y_end", "accepted_steps"]\n')
        return job

    def test_a_model_file_that_shares_a_built_in_type_runs_its_own_equations(self):
        # Its type is the built-in's, odeatlas::models::Harmonic, whose code odeatlas exports to
        # the models it loads: the model's own code runs (the built-in at 2 omega, bit for bit:
        # 4 omega^2 rounds as (2 omega)^2 does), not the built-in's at omega.
        import h5py
        import numpy as np
        job = self.harmonic_variant("four_omega_squared.hpp", 4)
        built_in = os.path.join(self.dir, "harmonic_2w.toml")
        with open(job) as f, open(built_in, "w") as g:
            g.write(f.read().replace('model_file = "four_omega_squared.hpp"', 'model = "harmonic"')
                    .replace("[1.0, 1.5, 2.0]", "[2.0, 3.0, 4.0]"))
        ends = []
        for path in (job, built_in):
            out = path.replace(".toml", ".h5")
            odeatlas("run", path, "--out", out, "--progress-interval", "0", env=self.env)
            with h5py.File(out, "r") as f:
                ends.append(f["y_end"][()])
        self.assertTrue(np.array_equal(ends[0], ends[1]), ends)
        self.assertAlmostEqual(ends[0][0][0], np.cos(2 * 3.0), delta=1e-6)  # y1 = cos(2 omega t) at omega = 1

    def test_two_models_of_one_type_in_one_bench_each_its_own(self):
        # A model file copied and edited (another name, its parameter renamed, 9 omega^2), its type
        # kept: `bench` loads both into one process, where each keeps its own tables and code (g++
        # makes static members one per process unless told otherwise: the second job's parameter
        # was then not one of "its" model's, and on a GPU a run-time model's batches launched the
        # last loaded model's kernels). Each row counts what `run` of its job counts.
        import h5py
        jobs = [self.harmonic_variant("osc_a.hpp", 1, "odeatlas::mine", "osc_a", "omega"),
                self.harmonic_variant("osc_b.hpp", 9, "odeatlas::mine", "osc_b", "k")]
        p = odeatlas("bench", *jobs, "--backend", "cpu", "--check", "0", "--no-end-to-end", env=self.env, check=False)
        self.assertEqual(p.returncode, 0, p.stderr)
        accepted = {line.split()[0]: int(line.split()[2]) for line in p.stdout.splitlines() if line.startswith("osc_")}
        for job in jobs:
            out = job.replace(".toml", ".h5")
            odeatlas("run", job, "--out", out, "--progress-interval", "0", env=self.env)
            with h5py.File(out, "r") as f:
                self.assertEqual(accepted[os.path.basename(job)[:-5]], int(f["accepted_steps"][()].sum()), job)
        self.assertGreater(accepted["osc_b"], accepted["osc_a"])  # three times the frequency

    def test_resume_refuses_an_atlas_whose_model_changed(self):
        model = os.path.join(self.dir, "changing.hpp")
        shutil.copy(os.path.join(self.dir, "my_pressure_relief_valve.hpp"), model)
        job_file = os.path.join(self.dir, "changing.toml")
        with_model_file(os.path.join(ROOT, "jobs", "prv_grazing_demo.toml"), "changing.hpp", job_file)
        out = os.path.join(self.dir, "changing.h5")
        odeatlas("run", job_file, "--out", out, "--progress-interval", "0", env=self.env)
        before = open(out, "rb").read()
        with open(model, "a") as f:
            f.write("// an edit\n")
        p = odeatlas("run", job_file, "--out", out, env=self.env, check=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("model_source", p.stderr)
        self.assertEqual(open(out, "rb").read(), before)


class Ranks(unittest.TestCase):
    def test_two_ranks_with_an_empty_cache_compile_once(self):
        d = tempfile.mkdtemp(prefix="odeatlas-model-ranks-")
        env = dict(os.environ, ODEATLAS_CACHE_DIR=os.path.join(d, "cache"))
        shutil.copy(os.path.join(ROOT, "models", "lorenz.hpp"), os.path.join(d, "l.hpp"))
        job_file = os.path.join(d, "l.toml")
        with_model_file(os.path.join(ROOT, "jobs", "demo_lorenz.toml"), "l.hpp", job_file)
        out = os.path.join(d, "l.h5")
        p = subprocess.run([MPIEXEC, "-n", "2", BIN, "run", job_file, "--out", out, "--progress-interval", "0"],
                           capture_output=True, text=True, timeout=900, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        log = p.stdout + p.stderr
        self.assertEqual(log.count("compiled in"), 1, log)
        self.assertEqual(log.count("from the cache"), 1, log)
        shutil.rmtree(d)


if __name__ == "__main__":
    unittest.main()
