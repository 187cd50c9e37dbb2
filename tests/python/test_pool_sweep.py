"""The Python sweep on a pool (issue 20): three daemons share one throwaway PostgreSQL store, a
sweep with pool=True submits six jobs through one round-robin client, every job succeeds once,
the results name the daemons that ran them (more than one), and the frames equal those of the
same specs on a single daemon with its own store.

Run by ctest with /usr/bin/python3; $METACHROND is the daemon. PostgreSQL comes from Debian's
postgresql-15 (initdb, pg_ctl; as root the cluster belongs to the postgres user): without it the
test skips, unless METACHRON_REQUIRE_POSTGRES is set (CI), where it fails."""
import os
import shutil
import sys
import tempfile
import unittest

import metachron
from pg_server import Postgres, pg_bin
from test_sweep import Daemon, tiny_spec


class PoolSweepTest(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="metachron-py-pool-")
        self.pg = Postgres(self.root, BIN)
        self.daemons = [Daemon(self.root, n, ["--store", self.pg.url, "--daemon-name", n, "--lease-s", "2"])
                        for n in ("a", "b", "c")]

    def tearDown(self):
        for d in self.daemons:
            d.stop()
        self.pg.stop()
        shutil.rmtree(self.root, ignore_errors=True)

    def test_sweep_over_a_pool(self):
        specs = [tiny_spec(300 + i, duration_s=0.01) for i in range(6)]
        results = metachron.sweep(specs, [d.address for d in self.daemons], pool=True, timeout=120)
        self.assertEqual([r.state for r in results], ["SUCCEEDED"] * 6, [r.error for r in results])
        self.assertTrue({r.address for r in results} <= {"a", "b", "c"}, [r.address for r in results])
        self.assertGreater(len({r.address for r in results}), 1, "one daemon ran the whole sweep")
        self.assertEqual(len({r.name for r in results}), 6)
        single = Daemon(self.root, "single")
        try:
            with metachron.Client(single.address) as alone, \
                    metachron.Client([d.address for d in self.daemons]) as pool:
                for spec, result in zip(specs, results):
                    name = alone.submit(spec)
                    alone.wait(name, timeout=60, check=True)
                    want = [f.SerializeToString() for f in alone.frames(name)]
                    got = [f.SerializeToString() for f in pool.frames(result.name)]
                    self.assertEqual(len(got), len(want))
                    self.assertTrue(got == want, f"{result.name}: frames differ from a single daemon's")
        finally:
            single.stop()


BIN = pg_bin()

if __name__ == "__main__":
    if BIN is None:
        why = "PostgreSQL's initdb/pg_ctl not found (Debian package postgresql-15; scripts/setup.sh)"
        if os.environ.get("METACHRON_REQUIRE_POSTGRES"):
            sys.exit(f"test_pool_sweep: {why}")
        print(f"test_pool_sweep: skipped: {why}")
        sys.exit(77)
    unittest.main()
