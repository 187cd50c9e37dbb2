"""metachron optimize over a pool (issue 35): two daemons share a throwaway PostgreSQL store, the
study's trials run as jobs on them (--server A,B --pool) and the study itself lives in the same
database (--storage), so another process resumes it from there. The trials' values equal the
same specs run locally; without --resume a second study of that name is refused.

Run by ctest with /usr/bin/python3 ($METACHROND, $METACHRON); PostgreSQL from Debian's
postgresql-15, python3-psycopg2 for Optuna's storage: without them the test skips, unless
METACHRON_REQUIRE_POSTGRES is set (CI), where it fails."""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from pg_server import Postgres, pg_bin
from test_optimize import SPEC, OBJECTIVE, study
from test_sweep import Daemon

CLI = os.environ["METACHRON"]


class OptimizeOverAPool(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="metachron-py-optimize-pool-")
        self.pg = Postgres(self.root, BIN)
        self.daemons = [Daemon(self.root, n, ["--store", self.pg.url, "--daemon-name", n]) for n in ("a", "b")]
        with open(os.path.join(self.root, "spec.json"), "w") as f:
            json.dump(SPEC, f)

    def tearDown(self):
        for d in self.daemons:
            d.stop()
        self.pg.stop()
        shutil.rmtree(self.root, ignore_errors=True)

    def optimize(self, doc, *args):
        path = os.path.join(self.root, "study.json")
        with open(path, "w") as f:
            json.dump(doc, f)
        return subprocess.run([CLI, "optimize", path, "--server", ",".join(d.address for d in self.daemons), "--pool",
                               "--storage", self.pg.url, "--out", os.path.join(self.root, "out"), *args],
                              capture_output=True, text=True)

    def rows(self):
        with open(os.path.join(self.root, "out", "trials.csv")) as f:
            return list(csv.DictReader(f))

    def test_trials_run_on_the_pool_and_the_study_lives_in_its_database(self):
        p = self.optimize(study(budget={"trials": 6}, parallel=2))
        self.assertEqual(p.returncode, 0, p.stderr + p.stdout)
        rows = self.rows()
        self.assertEqual([r["state"] for r in rows], ["COMPLETE"] * 6)
        for r in rows:
            self.assertRegex(r["jobs"], r"^jobs/[0-9a-f]+$")  # a job of the pool, not a local run
        self.assertFalse(os.path.exists(os.path.join(self.root, "out", "study.db")))
        # A trial's value is its spec's, run anywhere (deterministic: no noise).
        first = rows[0]
        local = os.path.join(self.root, "local")
        subprocess.run([CLI, "run", os.path.join(self.root, "spec.json"), "--set",
                        f"magnetization.uniform_angle_deg={first['magnetization.uniform_angle_deg']}", "--out", local,
                        "--quiet"], check=True)
        with open(os.path.join(local, "summary.json")) as f:
            self.assertAlmostEqual(json.load(f)["cilia_results"][0]["tip_excursion_m"], float(first["value"]), places=12)
        # The same name again is refused; --resume goes on from the database with a larger budget.
        again = self.optimize(study(budget={"trials": 8}))
        self.assertEqual(again.returncode, 2)
        self.assertIn("--storage", again.stderr)
        more = self.optimize(study(budget={"trials": 8}), "--resume")
        self.assertEqual(more.returncode, 0, more.stderr + more.stdout)
        rows = self.rows()
        self.assertEqual(len(rows), 8)
        self.assertEqual([r["state"] for r in rows], ["COMPLETE"] * 8)
        import optuna

        loaded = optuna.load_study(study_name="tip-angle", storage=self.pg.url)
        self.assertEqual(len(loaded.trials), 8)
        self.assertEqual(OBJECTIVE, "cilia_results[0].tip_excursion_m")


BIN = pg_bin()

if __name__ == "__main__":
    why = None
    if BIN is None:
        why = "PostgreSQL's initdb/pg_ctl not found (Debian package postgresql-15; scripts/setup.sh)"
    else:
        try:
            import psycopg2  # noqa: F401  (Optuna's PostgreSQL driver)
        except ImportError:
            why = "python3-psycopg2 not installed (scripts/setup.sh)"
    if why:
        if os.environ.get("METACHRON_REQUIRE_POSTGRES"):
            sys.exit(f"test_optimize_pool: {why}")
        print(f"test_optimize_pool: skipped: {why}")
        sys.exit(77)
    unittest.main()
