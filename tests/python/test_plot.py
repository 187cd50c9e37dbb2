"""`metachron plot` on a small real run: one field cycle of a reduced crawler (3 cilia, coarse
mesh, implicit solver, 1.2-s period). Every figure is written as a valid PNG and SVG, and the
data each one draws (plots.json) equal the run's CSV files.

Run by ctest with /usr/bin/python3 (python3-matplotlib, python3-numpy); $METACHRON is the CLI."""
import csv
import json
import os
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

CLI = os.environ["METACHRON"]
PERIOD_S = 1.2
START_S = 0.03


def reduced_run(out_dir, preset="crawl-anti-6d", seed=None, tail_s=0.05):
    """One field cycle of the reduced crawler (3 cilia, coarse mesh, implicit), `tail_s` after it."""
    sets = ["field.rotation_rate_deg_per_s=300", "field.start_time_s=%g" % START_S,
            "solver.duration_s=%g" % (START_S + PERIOD_S + tail_s), "solver.temperature_j=0",
            "solver.method=IMPLICIT", "solver.time_step_s=0", "output.frame_interval_s=0.01",
            "geometry.carpet.mesh_size_m=0.0008", "geometry.carpet.cilia_count=3",
            "contact.self.enabled=false"]
    if seed is not None:
        sets.append(f"solver.seed={seed}")
    cmd = [CLI, "run", "--preset", preset, "--out", out_dir, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


class PlotOfARealRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="metachron-plot-")
        cls.run_dir = os.path.join(cls.root, "run")
        reduced_run(cls.run_dir)
        cls.plot_dir = os.path.join(cls.root, "plots")
        out = subprocess.run([CLI, "plot", cls.run_dir, "--out", cls.plot_dir], check=True, capture_output=True,
                             text=True)
        cls.printed = out.stdout.split()
        with open(os.path.join(cls.plot_dir, "plots.json")) as f:
            cls.data = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, ignore_errors=True)

    def test_every_figure_is_a_valid_png_and_svg(self):
        for name in ("tip_paths", "tip_x", "friction"):
            png = os.path.join(self.plot_dir, name + ".png")
            svg = os.path.join(self.plot_dir, name + ".svg")
            self.assertIn(png, self.printed)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", png)
            self.assertGreater(os.path.getsize(png), 10000, png)
            root = ET.parse(svg).getroot()
            self.assertTrue(root.tag.endswith("svg"), svg)
            paths = [e for e in root.iter() if e.tag.endswith("path")]
            self.assertGreater(len(paths), 10, svg)

    def test_tip_x_and_centroid_are_the_csv_values(self):
        tips = read_csv(os.path.join(self.run_dir, "tips.csv"))
        plotted = self.data["tip_x"]["cilia"]
        self.assertEqual(sorted(plotted), ["1", "2", "3"])
        for c in ("1", "2", "3"):
            rows = [r for r in tips if r["cilium"] == c]
            self.assertEqual(plotted[c]["t_s"], [float(r["time_s"]) for r in rows])
            self.assertEqual(plotted[c]["x_mm"], [1e3 * float(r["x_m"]) for r in rows])
        cen = read_csv(os.path.join(self.run_dir, "centroid.csv"))
        self.assertEqual(self.data["tip_x"]["centroid"]["x_mm"], [1e3 * float(r["x_m"]) for r in cen])
        starts = self.data["tip_x"]["cycle_starts_s"]
        self.assertEqual(len(starts), 2)
        self.assertAlmostEqual(starts[0], START_S, places=9)
        self.assertAlmostEqual(starts[1], START_S + PERIOD_S, delta=1e-3)

    def test_tip_paths_are_the_last_whole_cycle(self):
        paths = self.data["tip_paths"]
        self.assertTrue(paths["whole_cycle"])
        self.assertAlmostEqual(paths["t0_s"], START_S, places=9)
        self.assertAlmostEqual(paths["t1_s"], START_S + PERIOD_S, delta=1e-3)
        tips = read_csv(os.path.join(self.run_dir, "tips.csv"))
        for c, xz in paths["cilia"].items():
            rows = [r for r in tips if r["cilium"] == c and
                    paths["t0_s"] - 1e-9 <= float(r["time_s"]) <= paths["t1_s"] + 1e-9]
            self.assertEqual(len(rows), 121)  # frames every 10 ms over the 1.2-s cycle
            self.assertEqual(xz["x_mm"], [1e3 * float(r["x_m"]) for r in rows])
            self.assertEqual(xz["z_mm"], [1e3 * float(r["z_m"]) for r in rows])
        self.assertEqual(len(paths["field_marks_deg"]), 8)

    def test_friction_map_is_the_csv_values(self):
        fr = read_csv(os.path.join(self.run_dir, "friction.csv"))
        m = self.data["friction"]
        self.assertEqual(m["cilia"], [1, 2, 3])
        for row, c in enumerate(m["cilia"]):
            rows = [r for r in fr if r["cilium"] == str(c)]
            # the interval mean (the run is this build's, whose friction.csv has it)
            self.assertTrue(m["interval_mean"])
            self.assertEqual(m["fx_mn"][row], [1e3 * float(r["fx_mean_n"]) for r in rows])
            self.assertEqual(m["contact_nodes"][row], [int(r["contact_nodes"]) for r in rows])
        self.assertGreater(max(max(r) for r in m["contact_nodes"]), 0)  # it did land

    def test_a_run_in_progress_is_drawn_and_said_to_be_partial(self):
        self.assertTrue(self.data["complete"])
        going = os.path.join(self.root, "going")
        shutil.copytree(self.run_dir, going)
        os.remove(os.path.join(going, "summary.json"))  # as while it runs: no summary yet
        for name in ("tips.csv", "friction.csv"):  # and a last line half written
            with open(os.path.join(going, name), "a") as f:
                f.write("999,9.99,1,0.00")
        out = os.path.join(self.root, "going-plots")
        subprocess.run([CLI, "plot", going, "--out", out], check=True, capture_output=True)
        with open(os.path.join(out, "plots.json")) as f:
            data = json.load(f)
        self.assertFalse(data["complete"])
        self.assertEqual(data["tip_x"]["centroid"], self.data["tip_x"]["centroid"])
        svg = open(os.path.join(out, "tip_x.svg"), encoding="utf-8").read()
        self.assertIn("run not complete", svg)

    def test_a_folder_that_is_not_a_run_is_refused(self):
        empty = os.path.join(self.root, "empty")
        os.makedirs(empty)
        bad = subprocess.run([CLI, "plot", empty], capture_output=True, text=True)
        self.assertEqual(bad.returncode, 2)
        self.assertIn("no tips.csv", bad.stderr)


class PlotOfAStudy(unittest.TestCase):
    """A study folder (as `paper_checks crawl --out` writes it): four real runs of the reduced
    crawler, two of them the same preset with two seeds, a stopped run and one still going, which
    are left out and listed."""

    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="metachron-study-")
        cls.study = os.path.join(cls.root, "study")
        for preset, seed in (("crawl-anti-6d", 1), ("crawl-anti-6d", 2), ("crawl-sym-6d", 1), ("crawl-anti-0d", 1)):
            reduced_run(os.path.join(cls.study, f"{preset}-seed{seed}"), preset, seed, tail_s=0.01)
        # A run stopped before its end writes a summary that says so (complete: false).
        stopped = os.path.join(cls.study, "crawl-sym-6d-seed2")
        shutil.copytree(os.path.join(cls.study, "crawl-sym-6d-seed1"), stopped)
        with open(os.path.join(stopped, "summary.json")) as f:
            summary = json.load(f)
        summary["complete"] = False
        with open(os.path.join(stopped, "summary.json"), "w") as f:
            json.dump(summary, f)
        # A run still going has no summary.json yet.
        going = os.path.join(cls.study, "crawl-anti-0d-seed2")
        shutil.copytree(os.path.join(cls.study, "crawl-anti-0d-seed1"), going)
        os.remove(os.path.join(going, "summary.json"))
        cls.out = os.path.join(cls.root, "plots")
        printed = subprocess.run([CLI, "plot", cls.study, "--out", cls.out], check=True, capture_output=True,
                                 text=True).stdout.split()
        cls.printed = printed
        with open(os.path.join(cls.out, "plots.json")) as f:
            cls.data = json.load(f)["study_crawl"]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, ignore_errors=True)

    def test_the_figure_is_a_valid_png_and_svg(self):
        png, svg = os.path.join(self.out, "study_crawl.png"), os.path.join(self.out, "study_crawl.svg")
        self.assertIn(png, self.printed)
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertTrue(ET.parse(svg).getroot().tag.endswith("svg"))

    def test_points_are_the_runs_summaries(self):
        def summary(run):
            with open(os.path.join(self.study, run, "summary.json")) as f:
                return json.load(f)["displacement_per_cycle_mm"]

        points = {p["preset"]: p for p in self.data["points"]}
        self.assertEqual(sorted(points), ["crawl-anti-0d", "crawl-anti-6d", "crawl-sym-6d"])
        a6 = points["crawl-anti-6d"]
        self.assertEqual(a6["n"], 2)
        self.assertEqual(sorted(a6["seeds"]), ["1", "2"])
        v = [summary("crawl-anti-6d-seed1"), summary("crawl-anti-6d-seed2")]
        self.assertAlmostEqual(a6["mean_mm"], sum(v) / 2, places=12)
        self.assertIsNotNone(a6["sd_mm"])
        self.assertIsNone(points["crawl-sym-6d"]["sd_mm"])  # one complete run: no scatter
        self.assertEqual(points["crawl-sym-6d"]["mean_mm"], summary("crawl-sym-6d-seed1"))
        self.assertEqual(points["crawl-anti-0d"]["wave_vector_rad_per_m"], 0)
        self.assertLess(a6["wave_vector_rad_per_m"], 0)  # antiplectic: k < 0
        self.assertGreater(points["crawl-sym-6d"]["wave_vector_rad_per_m"], 0)
        for p in points.values():
            self.assertAlmostEqual(p["period_s"], PERIOD_S, places=6)

    def test_runs_that_differ_in_a_parameter_are_not_averaged_as_seeds(self):
        # Two seeds at the preset's field and one at another field magnitude: two points, the
        # other magnitude named in the legend and in the point's parameters.
        study = os.path.join(self.root, "magnitudes")
        for run in ("crawl-anti-6d-seed1", "crawl-anti-6d-seed2"):
            shutil.copytree(os.path.join(self.study, run), os.path.join(study, run))
        strong = os.path.join(study, "crawl-anti-6d-strong")
        shutil.copytree(os.path.join(self.study, "crawl-anti-6d-seed1"), strong)
        with open(os.path.join(strong, "spec.json")) as f:
            spec = json.load(f)
        spec.setdefault("field", {})["magnitude_t"] = 0.123
        spec.setdefault("output", {})["frame_interval_s"] = 0.5  # how it was written: not a parameter
        with open(os.path.join(strong, "spec.json"), "w") as f:
            json.dump(spec, f)
        out = os.path.join(self.root, "magnitudes-plots")
        subprocess.run([CLI, "plot", study, "--out", out], check=True, capture_output=True)
        with open(os.path.join(out, "plots.json")) as f:
            points = json.load(f)["study_crawl"]["points"]
        self.assertEqual(len(points), 2, points)
        by_n = {p["n"]: p for p in points}
        self.assertEqual(sorted(by_n), [1, 2])
        self.assertEqual(by_n[1]["runs"], ["crawl-anti-6d-strong"])
        self.assertEqual(by_n[1]["parameters"], {"field.magnitude_t": 0.123})
        self.assertEqual(by_n[1]["series"], "magnitude_t=0.123")
        self.assertEqual(sorted(by_n[2]["runs"]), ["crawl-anti-6d-seed1", "crawl-anti-6d-seed2"])
        self.assertNotEqual(by_n[2]["parameters"]["field.magnitude_t"], 0.123)
        svg = open(os.path.join(out, "study_crawl.svg"), encoding="utf-8").read()
        self.assertIn("magnitude_t=0.123", svg)

    def test_a_stopped_run_is_left_out_and_listed(self):
        self.assertEqual(self.data["left_out"], [
            {"run": "crawl-anti-0d-seed2", "why": "no summary.json (still running, or stopped early)"},
            {"run": "crawl-sym-6d-seed2", "why": "not complete"}])
        self.assertNotIn("crawl-sym-6d-seed2", [r["run"] for r in self.data["runs"]])


if __name__ == "__main__":
    unittest.main(verbosity=2)
