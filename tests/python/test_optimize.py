"""metachron optimize (clients/python/metachron/optimize.py) on a cheap study: a clamped cilium in a
static field along +x, its tip excursion against its magnetization angle (0.2-0.4 s per run,
IMPLICIT). The optimum is first found on a 5-degree grid; the study must come within 3 % of it in 30
trials; a study killed with SIGKILL and resumed ends with its budget of completed trials, none
lost, none twice; bad studies fail before any trial, naming the field; a trial whose spec the
validator refuses is recorded as infeasible with the validator's words."""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

CLI = os.environ["METACHRON"]
KEEP = os.environ.get("METACHRON_KEEP_TMP")

SPEC = {
    "name": "static-tip",
    "geometry": {"single_cilium": {"length_m": 0.004, "diameter_m": 0.0008, "mesh_size_m": 0.0004},
                 "placement_offset_m": {"x": 0.004, "y": 0.004, "z": 0.001}},
    "magnetization": {"magnitude_a_per_m": 40000, "uniform_angle_deg": 90},
    "field": {"magnitude_t": 0.04, "rotation_rate_deg_per_s": 0, "initial_angle_deg": 0},
    "solver": {"method": "IMPLICIT", "duration_s": 0.05, "time_step_s": 0.001, "drag_time_s": 0.001},
}
OBJECTIVE = "cilia_results[0].tip_excursion_m"


def study(**changes):
    doc = {"name": "tip-angle", "base": {"spec": "spec.json"},
           "parameters": [{"path": "magnetization.uniform_angle_deg", "float": [0, 180]}],
           "objective": {"path": OBJECTIVE, "direction": "maximize"},
           "budget": {"trials": 30}, "sampler": {"name": "tpe", "seed": 3}}
    doc.update(changes)
    return doc


def tip_excursion(root, angle):
    out = os.path.join(root, "grid", f"{angle:g}")
    subprocess.run([CLI, "run", os.path.join(root, "spec.json"), "--set", f"magnetization.uniform_angle_deg={angle}",
                    "--out", out, "--quiet"], check=True)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)["cilia_results"][0]["tip_excursion_m"]


def completed(out_dir):
    """(trial number, state) of every trial in the study's storage."""
    import sqlite3

    db = os.path.join(out_dir, "study.db")
    if not os.path.exists(db):
        return []
    try:
        with sqlite3.connect(db, timeout=1) as c:
            return c.execute("SELECT number, state FROM trials ORDER BY number").fetchall()
    except sqlite3.Error:
        return []


class Optimize(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="metachron-optimize-")
        with open(os.path.join(cls.root, "spec.json"), "w") as f:
            json.dump(SPEC, f)

    @classmethod
    def tearDownClass(cls):
        if not KEEP:
            shutil.rmtree(cls.root, ignore_errors=True)

    def write(self, name, doc):
        path = os.path.join(self.root, name)
        with open(path, "w") as f:
            json.dump(doc, f)
        return path

    def optimize(self, study_path, *args, **kw):
        return subprocess.run([CLI, "optimize", study_path, *args], capture_output=True, text=True, **kw)

    def test_it_finds_the_grid_optimum_within_30_trials(self):
        grid = {a: tip_excursion(self.root, a) for a in range(0, 181, 5)}
        best_angle = max(grid, key=grid.get)
        self.assertTrue(30 <= best_angle <= 175, grid)  # an interior optimum: the test tests
        out = os.path.join(self.root, "found")
        # One at a time: the sampler then sees the trials in one order, and the study is repeatable.
        p = self.optimize(self.write("found.json", study()), "--out", out, "--local", "1")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        with open(os.path.join(out, "trials.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 30)
        self.assertEqual(sorted(int(r["trial"]) for r in rows), list(range(30)))
        best = max(float(r["value"]) for r in rows if r["state"] == "COMPLETE")
        self.assertGreaterEqual(best, 0.97 * grid[best_angle], (best, best_angle, grid[best_angle]))
        # The best spec runs and gives the best value again (deterministic: no noise).
        with open(os.path.join(out, "best_spec.json")) as f:
            best_spec = json.load(f)
        check = os.path.join(self.root, "best-run")
        subprocess.run([CLI, "run", os.path.join(out, "best_spec.json"), "--out", check, "--quiet"], check=True)
        with open(os.path.join(check, "summary.json")) as f:
            self.assertAlmostEqual(json.load(f)["cilia_results"][0]["tip_excursion_m"], best, places=12)
        self.assertIn("uniform_angle_deg", json.dumps(best_spec))
        for name in ("history.png", "history.svg", "slices.png", "slices.svg", "importance.png", "importance.svg"):
            self.assertGreater(os.path.getsize(os.path.join(out, name)), 1000, name)
        with open(os.path.join(out, "importance.json")) as f:
            importance = json.load(f)
        self.assertEqual(importance["completed_trials"], 30)
        self.assertAlmostEqual(importance["importance"]["magnetization.uniform_angle_deg"], 1.0)
        self.assertIn("best: trial", p.stdout)

    def test_a_killed_study_resumes_without_losing_or_repeating_trials(self):
        out = os.path.join(self.root, "killed")
        path = self.write("killed.json", study(budget={"trials": 14}))
        proc = subprocess.Popen([CLI, "optimize", path, "--out", out, "--local", "1"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + 120
        while sum(1 for _, s in completed(out) if s == "COMPLETE") < 5 and time.monotonic() < deadline:
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)  # the optimizer and its trial's run, as a crash would
        proc.wait()
        before = completed(out)
        done_before = sum(1 for _, s in before if s == "COMPLETE")
        self.assertGreaterEqual(done_before, 5, before)
        self.assertLess(done_before, 14, "the study ended before it was killed: the test does not test")
        p = self.optimize(path, "--out", out, "--local", "1", "--resume")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        after = completed(out)
        self.assertEqual(sum(1 for _, s in after if s == "COMPLETE"), 14, after)
        numbers = [n for n, _ in after]
        self.assertEqual(len(numbers), len(set(numbers)))
        with open(os.path.join(out, "trials.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([int(r["trial"]) for r in rows], sorted(numbers))
        interrupted = [r for r in rows if r["state"] == "FAIL"]
        self.assertLessEqual(len(interrupted), 1)  # the one in flight, rerun as a new trial
        for r in interrupted:
            self.assertIn("interrupted", r["error"])
        # A second --out without --resume refuses to mix studies.
        again = self.optimize(path, "--out", out, "--local", "1")
        self.assertEqual(again.returncode, 2)
        self.assertIn("--resume", again.stderr)

    def test_bad_studies_fail_before_any_trial_naming_the_field(self):
        cases = [
            (study(parameters=[{"path": "field.magnitud_t", "float": [0, 1]}]), "parameters[0].path"),
            (study(parameters=[{"path": "field.magnitude_t", "float": [0.05, 0.05]}]), "parameters[0].float"),
            (study(parameters=[{"path": "field.magnitude_t", "log": [0, 0.1]}]), "parameters[0].log"),
            (study(budget={"trials": 0}), "budget.trials"),
            (study(objective={"path": "tip_excursion_mm", "direction": "maximize"}), "objective.path"),
            (study(objective={"path": OBJECTIVE, "direction": "up"}), "objective.direction"),
            (study(constraints=[{"path": "rolling.rolls", "equals": False}]), "constraints[0].path"),
            (study(seeds={"count": 3}), "seeds.count"),  # no noise: three seeds are one run
            # the design mode is deterministic whatever the spec's noise
            (study(set={"solver.mode": "DESIGN", "solver.method": "EXPLICIT", "solver.temperature_j": 1e-9},
                   seeds={"count": 3}), "seeds.count"),
            (study(sampler={"name": "annealing"}), "sampler.name"),
            (study(parameters=[{"path": "magnetization.uniform_angle_deg", "float": [0, 180],
                                "also": [{"path": "field.initial_angle_dg"}]}]), "parameters[0].also[0].path"),
            (study(parameters=[{"path": "magnetization.uniform_angle_deg", "float": [0, 180],
                                "also": [{"path": "field.initial_angle_deg", "factor": 2}]}]), "parameters[0].also[0]"),
            (study(parameters=[{"path": "magnetization.uniform_angle_deg", "float": [0, 180],
                                "also": [{"path": "magnetization.uniform_angle_deg"}]}]), "parameters[0].also[0].path"),
        ]
        for i, (doc, field) in enumerate(cases):
            out = os.path.join(self.root, f"bad-{i}")
            p = self.optimize(self.write(f"bad-{i}.json", doc), "--out", out)
            self.assertEqual(p.returncode, 2, (field, p.stdout, p.stderr))
            self.assertIn(field, p.stderr)
            self.assertFalse(os.path.exists(os.path.join(out, "study.db")), field)

    def test_a_parameter_sets_its_also_paths_by_their_affine_map(self):
        # A symmetric design (the paper's two stiff ends) is one parameter setting several paths.
        out = os.path.join(self.root, "also")
        doc = study(parameters=[{"path": "magnetization.uniform_angle_deg", "float": [0, 180],
                                 "also": [{"path": "field.initial_angle_deg", "scale": 0.5, "offset": 10}]}],
                    budget={"trials": 3}, sampler={"name": "random", "seed": 2})
        p = self.optimize(self.write("also.json", doc), "--out", out)
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        with open(os.path.join(out, "trials.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 3)
        for r in rows:
            self.assertEqual(r["state"], "COMPLETE", r)
            angle = float(r["magnetization.uniform_angle_deg"])
            with open(os.path.join(r["jobs"].split()[0], "spec.json")) as f:
                spec = json.load(f)
            self.assertAlmostEqual(spec["magnetization"]["uniform_angle_deg"], angle, places=9)
            self.assertAlmostEqual(spec["field"]["initial_angle_deg"], 0.5 * angle + 10, places=9)
        with open(os.path.join(out, "best_spec.json")) as f:
            best = json.load(f)
        self.assertAlmostEqual(best["field"]["initial_angle_deg"], 0.5 * best["magnetization"]["uniform_angle_deg"] + 10,
                               places=9)

    def test_enqueued_trials_run_first_once_and_bad_ones_are_named(self):
        # A baseline (the unmodified design) as trial 0, the sampler's trials after it; resumed with
        # a larger budget, the study does not run the baseline again.
        out = os.path.join(self.root, "enqueued")
        doc = study(enqueue=[{"magnetization.uniform_angle_deg": 90}], budget={"trials": 2},
                    sampler={"name": "random", "seed": 2})
        path = self.write("enqueued.json", doc)
        p = self.optimize(path, "--out", out, "--local", "1")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        doc["budget"] = {"trials": 3}
        self.write("enqueued.json", doc)
        p = self.optimize(path, "--out", out, "--local", "1", "--resume")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        with open(os.path.join(out, "trials.csv")) as f:
            rows = {int(r["trial"]): r for r in csv.DictReader(f)}
        self.assertEqual(sorted(rows), [0, 1, 2])
        self.assertEqual(float(rows[0]["magnetization.uniform_angle_deg"]), 90.0)
        self.assertAlmostEqual(float(rows[0]["value"]), tip_excursion(self.root, 90), places=12)
        self.assertEqual([float(r["magnetization.uniform_angle_deg"]) for r in rows.values()].count(90.0), 1)
        for i, (bad, field) in enumerate([
                ([{"field.magnitude_t": 0.04}], "enqueue[0].field.magnitude_t"),
                ([{"magnetization.uniform_angle_deg": 200}], "enqueue[0].magnetization.uniform_angle_deg"),
                ({"magnetization.uniform_angle_deg": 90}, "enqueue")]):
            bad_out = os.path.join(self.root, f"bad-enqueue-{i}")
            p = self.optimize(self.write(f"bad-enqueue-{i}.json", study(enqueue=bad)), "--out", bad_out)
            self.assertEqual(p.returncode, 2, (field, p.stdout, p.stderr))
            self.assertIn(field, p.stderr)
            self.assertFalse(os.path.exists(os.path.join(bad_out, "study.db")), field)

    def test_wall_s_stops_starting_trials_and_resume_goes_on(self):
        # A sitting's end: no trial starts after the time; --resume goes on with the budget.
        out = os.path.join(self.root, "walled")
        path = self.write("walled.json", study(budget={"trials": 3}, sampler={"name": "random", "seed": 4}))
        p = self.optimize(path, "--out", out, "--local", "1", "--wall-s", "0.001")
        self.assertEqual(p.returncode, 1, p.stderr + p.stdout)  # the time was up before the first trial
        self.assertIn("no feasible trial finished", p.stderr)
        self.assertEqual(completed(out), [])
        p = self.optimize(path, "--out", out, "--local", "1", "--resume")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        self.assertEqual(completed(out), [(0, "COMPLETE"), (1, "COMPLETE"), (2, "COMPLETE")])
        # A resumed seeded sampler does not ask its start-up parameters again.
        doc = study(budget={"trials": 2}, sampler={"name": "random", "seed": 6})
        again = os.path.join(self.root, "seeded")
        path = self.write("seeded.json", doc)
        self.assertEqual(self.optimize(path, "--out", again, "--local", "1").returncode, 0)
        doc["budget"] = {"trials": 4}
        self.write("seeded.json", doc)
        self.assertEqual(self.optimize(path, "--out", again, "--local", "1", "--resume").returncode, 0)
        with open(os.path.join(again, "trials.csv")) as f:
            angles = [r["magnetization.uniform_angle_deg"] for r in csv.DictReader(f)]
        self.assertEqual(len(angles), 4)
        self.assertEqual(len(set(angles)), 4, angles)
        p = self.optimize(path, "--out", os.path.join(self.root, "walled-0"), "--wall-s", "0")
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        self.assertIn("--wall-s", p.stderr)

    def test_a_resume_of_a_study_defined_otherwise_is_refused_naming_what_changed(self):
        # Trials of two experiments in one ranking would be silently wrong: only the budget may grow.
        out = os.path.join(self.root, "redefined")
        doc = study(budget={"trials": 1}, sampler={"name": "random", "seed": 5})
        path = self.write("redefined.json", doc)
        self.assertEqual(self.optimize(path, "--out", out, "--local", "1").returncode, 0)
        for field, value in (("parameters", [{"path": "magnetization.uniform_angle_deg", "float": [0, 90]}]),
                             ("objective", {"path": OBJECTIVE, "direction": "minimize"})):
            self.write("redefined.json", {**doc, field: value})
            p = self.optimize(path, "--out", out, "--local", "1", "--resume")
            self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
            self.assertIn("--resume", p.stderr)
            self.assertIn(f"{field} changed", p.stderr)
        # The base spec by its content: the same file changed is another study.
        spec = dict(SPEC, field={**SPEC["field"], "magnitude_t": 0.02})
        with open(os.path.join(self.root, "spec-b.json"), "w") as f:
            json.dump(spec, f)
        self.write("redefined.json", {**doc, "base": {"spec": "spec-b.json"}})
        p = self.optimize(path, "--out", out, "--local", "1", "--resume")
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        self.assertIn("base changed", p.stderr)
        self.assertEqual(completed(out), [(0, "COMPLETE")])  # nothing ran, nothing lost
        # A grown budget and more trials in flight go on.
        self.write("redefined.json", {**doc, "budget": {"trials": 2}, "parallel": 2})
        p = self.optimize(path, "--out", out, "--local", "1", "--resume")
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        self.assertEqual(completed(out), [(0, "COMPLETE"), (1, "COMPLETE")])

    def test_a_study_archived_by_study_sh_resumes_on_another_machine(self):
        # scripts/study.sh carries a design study between sittings: the database and the finished
        # trials' runs; restored elsewhere, --resume keeps the trials done and runs the rest.
        study_sh = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "study.sh")
        out = os.path.join(self.root, "carried", "tip-angle")
        doc = study(budget={"trials": 2}, sampler={"name": "random", "seed": 5})
        path = self.write("carried.json", doc)
        p = self.optimize(path, "--out", out, "--local", "1")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        env = dict(os.environ, METACHRON_STUDIES_DIR=os.path.join(self.root, "archives"))
        subprocess.run(["bash", study_sh, "save", out, "tip-angle-carried"], check=True, env=env, capture_output=True)
        elsewhere = os.path.join(self.root, "elsewhere")
        subprocess.run(["bash", study_sh, "restore", "tip-angle-carried", elsewhere], check=True, env=env,
                       capture_output=True)
        moved = os.path.join(elsewhere, "tip-angle")
        self.assertTrue(os.path.isfile(os.path.join(moved, "REVISION")))
        self.assertEqual(len(os.listdir(os.path.join(moved, "runs"))), 2)
        doc["budget"] = {"trials": 3}
        self.write("carried.json", doc)
        p = self.optimize(path, "--out", moved, "--local", "1", "--resume")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        self.assertEqual(completed(moved), [(0, "COMPLETE"), (1, "COMPLETE"), (2, "COMPLETE")])
        with open(os.path.join(out, "trials.csv")) as f:
            before = {r["trial"]: r["value"] for r in csv.DictReader(f)}
        with open(os.path.join(moved, "trials.csv")) as f:
            after = {r["trial"]: r["value"] for r in csv.DictReader(f)}
        self.assertEqual({k: after[k] for k in before}, before)
        p = subprocess.run(["bash", study_sh, "restore", "tip-angle-carried", elsewhere], env=env,
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)  # never over a study
        self.assertIn("already holds", p.stderr)

    def test_a_trial_the_validator_refuses_is_infeasible_not_a_crash(self):
        out = os.path.join(self.root, "infeasible")
        doc = study(parameters=[{"path": "magnetization.uniform_angle_deg", "float": [0, 180]},
                                {"path": "field.magnitude_t", "choice": [-0.01, 0.04]}],
                    budget={"trials": 12}, sampler={"name": "random", "seed": 5})
        p = self.optimize(self.write("infeasible.json", doc), "--out", out, "--local", "2")
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        with open(os.path.join(out, "trials.csv")) as f:
            rows = list(csv.DictReader(f))
        refused = [r for r in rows if r["field.magnitude_t"] == "-0.01"]
        self.assertTrue(refused, rows)
        for r in refused:
            self.assertEqual(r["state"], "FAIL")
            self.assertEqual(r["value"], "")
            self.assertIn("field.magnitude_t", r["error"])
            self.assertIn("must be >= 0", r["error"])
        self.assertTrue(any(r["state"] == "COMPLETE" for r in rows))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1] + sys.argv[1:])
