"""Python client against real daemons: a sweep of three short jobs over two returns three
summaries; frames() yields every frame once, also across a dropped connection; the token file
authenticates; set_path takes the CLI's paths and raises typed errors.

Run by ctest with /usr/bin/python3 (Debian's python3-grpcio, python3-protobuf); PYTHONPATH is
the build's python/ directory and $METACHROND the daemon binary."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import grpc

import metachron


def tiny_spec(seed, duration_s=0.02):
    return {
        "name": f"py-tiny-{seed}",
        "geometry": {"single_cilium": {"length_m": 0.004, "diameter_m": 0.0008, "mesh_size_m": 0.0004}},
        "magnetization": {"magnitude_a_per_m": 40000, "uniform_angle_deg": 0},
        "field": {"magnitude_t": 0.04, "rotation_rate_deg_per_s": 3600},
        "gravity": {"enabled": True},
        "solver": {"duration_s": duration_s, "drag_time_s": 0.001, "temperature_j": 1e-9, "seed": seed},
        "output": {"frame_interval_s": 0.001},
    }


class Daemon:
    """metachrond on 127.0.0.1 with a port of its own choosing (--port-file)."""

    def __init__(self, root, name, extra=()):
        self.data = os.path.join(root, name)
        port_file = self.data + ".port"
        self.log = open(self.data + ".log", "wb")
        self.proc = subprocess.Popen([os.environ["METACHROND"], "--listen", "127.0.0.1:0", "--port-file", port_file,
                                      "--data-dir", self.data, *extra], stdout=subprocess.DEVNULL, stderr=self.log)
        deadline = time.monotonic() + 30
        while not os.path.exists(port_file):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"metachrond did not start: see {self.data}.log")
            time.sleep(0.02)
        with open(port_file, encoding="ascii") as f:
            self.address = f"127.0.0.1:{int(f.read())}"

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


class TokenFileTest(unittest.TestCase):
    """$METACHRON_TOKEN_FILE, as the CLI reads it, against a daemon that requires the token."""

    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="metachron-py-token-")
        self.token_file = os.path.join(self.root, "token")
        with open(self.token_file, "w", encoding="ascii") as f:
            f.write("s3cret-token-for-the-test\n")
        self.daemon = Daemon(self.root, "t", ["--token-file", self.token_file])
        self.env = {k: os.environ.get(k) for k in ("METACHRON_TOKEN_FILE", "METACHRON_TOKEN")}
        for k in self.env:
            os.environ.pop(k, None)

    def tearDown(self):
        for k, v in self.env.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        self.daemon.stop()
        shutil.rmtree(self.root, ignore_errors=True)

    def test_the_token_file_authenticates(self):
        with metachron.Client(self.daemon.address) as c:
            with self.assertRaises(grpc.RpcError) as e:
                list(c.list())
            self.assertEqual(e.exception.code(), grpc.StatusCode.UNAUTHENTICATED)
        os.environ["METACHRON_TOKEN_FILE"] = self.token_file
        with metachron.Client(self.daemon.address) as c:
            self.assertEqual(list(c.list()), [])
            name = c.submit(tiny_spec(4))
            self.assertEqual(metachron.summary(c.wait(name, timeout=60, check=True))["frames"], 21)

    def test_a_missing_or_empty_token_file_is_a_clear_error(self):
        os.environ["METACHRON_TOKEN_FILE"] = os.path.join(self.root, "absent")
        with self.assertRaisesRegex(ValueError, "METACHRON_TOKEN_FILE: cannot read"):
            metachron.Client(self.daemon.address)
        empty = os.path.join(self.root, "empty")
        open(empty, "w").close()
        os.environ["METACHRON_TOKEN_FILE"] = empty
        with self.assertRaisesRegex(ValueError, "is empty"):
            metachron.Client(self.daemon.address)


class SpecPathTest(unittest.TestCase):
    """metachron.set_path: the CLI's --set paths, indices included, and typed errors."""

    def test_indices_set_and_append_items(self):
        s = metachron.load_spec(tiny_spec(1))
        metachron.set_path(s, "magnetization.per_cilium_deg", [90, 60, 30])
        metachron.set_path(s, "magnetization.per_cilium_deg[1]", 45)
        metachron.set_path(s, "magnetization.per_cilium_deg[3]", 0)  # the length: appends
        self.assertEqual(list(s.magnetization.per_cilium_deg), [90, 45, 30, 0])
        metachron.set_path(s, "constraints.clamped[0].max_m.z", 0.001)  # creates item 0
        metachron.set_path(s, "constraints.clamped[0].min_m.z", -1)
        self.assertEqual(len(s.constraints.clamped), 1)
        self.assertEqual(s.constraints.clamped[0].max_m.z, 0.001)
        with self.assertRaisesRegex(metachron.SpecError, r"constraints.clamped: index 5 is past the end"):
            metachron.set_path(s, "constraints.clamped[5].max_m.z", 0)
        with self.assertRaisesRegex(metachron.SpecError, r"is a list of messages; address an item"):
            metachron.set_path(s, "constraints.clamped.max_m.z", 0)
        with self.assertRaisesRegex(metachron.SpecError, r"field.magnitude_t: is not a list"):
            metachron.set_path(s, "field.magnitude_t[0]", 1)

    def test_unknown_names_are_typed_errors(self):
        s = metachron.load_spec(tiny_spec(1))
        metachron.set_path(s, "solver.method", "IMPLICIT")
        with self.assertRaises(metachron.UnknownEnumValue) as e:
            metachron.set_path(s, "solver.method", "RK4")
        self.assertEqual(e.exception.path, "solver.method")
        self.assertIn("IMPLICIT", e.exception.allowed)
        self.assertIsInstance(e.exception, ValueError)
        with self.assertRaisesRegex(metachron.SpecError, r"field.magnitud_t: unknown field"):
            metachron.set_path(s, "field.magnitud_t", 1)
        with self.assertRaisesRegex(metachron.SpecError, r"field.magnitude_t: 'strong' does not fit"):
            metachron.set_path(s, "field.magnitude_t", "strong")


class SweepTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="metachron-py-")
        cls.daemons = [Daemon(cls.root, "a"), Daemon(cls.root, "b")]

    @classmethod
    def tearDownClass(cls):
        for d in cls.daemons:
            d.stop()
        shutil.rmtree(cls.root, ignore_errors=True)

    def test_job_handles_complete_as_they_end_with_their_frames_as_arrays(self):
        with metachron.Client(self.daemons[0].address) as c:
            jobs = [c.start(tiny_spec(5, duration_s=0.04)), c.start(tiny_spec(6, duration_s=0.01))]
            self.assertIsInstance(jobs[0], metachron.Job)
            done = list(metachron.as_completed(jobs, timeout=90))
            self.assertEqual(sorted(j.name for j in done), sorted(j.name for j in jobs))
            self.assertEqual(len(done), 2, "each job once")
            a = done[0].arrays()
            frames = done[0].summary()["frames"]
            self.assertEqual(a["tips_m"].shape, (frames, 1, 3))
            self.assertEqual(a["centroid_m"].shape, (frames, 3))
            self.assertEqual(a["contact_nodes"].shape, (frames, 1))
            self.assertEqual(a["time_s"].shape, (frames,))
            self.assertAlmostEqual(a["tips_m"][-1, 0, 0], done[0].summary()["cilia_results"][0]["tip_end_m"][0], places=9)
            cancelled = c.start(tiny_spec(7, duration_s=30))
            cancelled.cancel()
            with self.assertRaises(metachron.JobFailed):
                cancelled.wait(timeout=60)
            self.assertTrue(cancelled.done())

    def test_the_wave_sweep_example_prints_a_speed_per_wave_vector(self):
        example = os.path.join(os.path.dirname(__file__), "..", "..", "clients", "python", "examples", "wave_sweep.py")
        out = subprocess.run([sys.executable, example, "--servers", ",".join(d.address for d in self.daemons),
                              "--cilia", "2", "--period-s", "0.02", "--wavelengths=-6,6", "--seeds", "1,2",
                              "--set", "geometry.carpet.mesh_size_m=0.0008", "--set", "field.start_time_s=0.005"],
                             capture_output=True, text=True, timeout=300)
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        table = out.stdout.split("wavelength", 1)[1].splitlines()[1:]
        rows = [line.split() for line in table if line.strip()]
        self.assertEqual([r[0] for r in rows], ["-6", "+6"], out.stdout)
        for r in rows:
            float(r[3]), float(r[5]), self.assertEqual(r[-1], "2")

    def test_sweep_of_three_jobs_over_two_daemons(self):
        addresses = [d.address for d in self.daemons]
        # Dicts and JobSpec messages alike; one --set-style override.
        specs = [tiny_spec(1), tiny_spec(2), metachron.load_spec(tiny_spec(3))]
        results = metachron.sweep(specs, addresses, overrides=[{}, {"field.magnitude_t": 0.02}, {}], timeout=90)
        self.assertEqual(len(results), 3)
        self.assertEqual([r.address for r in results], [addresses[0], addresses[1], addresses[0]])
        for r in results:
            self.assertEqual(r.state, "SUCCEEDED", r.error)
            self.assertEqual(r.summary["frames"], 21)
            self.assertEqual(r.summary["cilia"], 1)
            self.assertGreater(r.summary["cilia_results"][0]["tip_excursion_m"], 0)
        # Different seeds and fields: different results.
        self.assertNotEqual(results[0].summary["centroid_end_m"], results[1].summary["centroid_end_m"])

    def test_frames_resume_across_a_dropped_stream(self):
        with metachron.Client(self.daemons[1].address) as c:
            name = c.submit(tiny_spec(9, duration_s=0.05))
            first = []
            for f in c.frames(name):
                first.append(f)
                if len(first) == 10:
                    break  # the generator closes its stream: a disconnect
            rest = list(c.frames(name, from_frame=first[-1].index + 1, omit_positions=True))
            indices = [f.index for f in first + rest]
            self.assertEqual(indices, list(range(51)))
            job = c.wait(name, check=True)
            self.assertEqual(job.progress.frames, 51)
            self.assertIn(name, [j.name for j in c.list(states=["SUCCEEDED"])])

    def test_a_spec_with_three_mistakes_raises_one_spec_error_naming_all_three(self):
        bad = tiny_spec(4)
        bad["field"]["magnitude_t"] = -1
        bad["solver"]["drag_time_s"] = -2
        bad.setdefault("output", {})["frame_interval_s"] = -0.5
        with metachron.Client(self.daemons[0].address) as c:
            stored = len(list(c.list()))
            with self.assertRaises(metachron.SpecError) as err:
                c.submit(bad)
            paths = [p for p, _ in err.exception.violations]
            self.assertEqual(err.exception.status, "INVALID_ARGUMENT")
            for path in ("field.magnitude_t", "solver.drag_time_s", "output.frame_interval_s"):
                self.assertIn(path, paths, str(err.exception))
            self.assertIn("field.magnitude_t", str(err.exception))
            self.assertEqual([p for p, _ in c.validate(bad)], paths)
            self.assertEqual(c.validate(tiny_spec(4)), [])
            self.assertEqual(len(list(c.list())), stored, "validate and a refused submit store nothing")
            self.assertEqual(c.preset("crawl-anti-6d").preset, "crawl-anti-6d")
            with self.assertRaises(ValueError) as unknown:
                c.preset("crawl-anti-7d")
            self.assertIn("crawl-anti-6d", str(unknown.exception))
            with self.assertRaises(ValueError) as no_decks:
                c.preset("crawl-anti-6d", decks=True)
            self.assertIn("--decks", str(no_decks.exception))


class DecksTest(unittest.TestCase):
    def test_a_daemon_with_decks_names_their_files(self):
        """metachrond --decks finds the decks like the CLI and CMake (METACHRON_REFERENCE_DIR
        first); GetPreset(decks) names their files and the daemon admits the spec."""
        ref = os.environ.get("METACHRON_REFERENCE_DIR", "")
        if not os.path.isdir(os.path.join(ref, "crawling")):
            if os.environ.get("METACHRON_REQUIRE_REFERENCE") == "1":
                self.fail(f"METACHRON_REQUIRE_REFERENCE=1 but no decks' data at '{ref}'")
            self.skipTest(f"no decks' data at '{ref}' (scripts/fetch-reference.sh)")
        root = tempfile.mkdtemp(prefix="metachron-decks-")
        d = Daemon(root, "decks", extra=("--decks",))
        try:
            c = metachron.Client(d.address)
            spec = c.preset("crawl-anti-6d", decks=True)
            path = spec.geometry.lammps_data.path
            self.assertTrue(path.startswith(os.path.realpath(ref)), path)
            self.assertTrue(os.path.isfile(path), path)
            self.assertEqual(c.validate(spec), [])
            # Decks outside the directory specs may name files under: refused at the start.
            other = subprocess.run([os.environ["METACHROND"], "--decks", "--allowed-data-dir", root,
                                    "--data-dir", os.path.join(root, "other")], capture_output=True, text=True,
                                   timeout=30)
            self.assertNotEqual(other.returncode, 0)
            self.assertIn("is not under --allowed-data-dir", other.stderr)
        finally:
            d.stop()
            shutil.rmtree(root, ignore_errors=True)


class ExamplesTest(unittest.TestCase):
    def test_examples_start(self):
        """The examples import and parse their options (matplotlib is needed only to plot)."""
        examples = os.path.join(os.path.dirname(__file__), "..", "..", "clients", "python", "examples")
        for name in ("wave_sweep.py", "plot_friction.py"):
            out = subprocess.run([sys.executable, os.path.join(examples, name), "--help"], capture_output=True,
                                 text=True, timeout=60)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertIn("usage", out.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
