"""The floor-analysis scripts on a synthetic run whose floor law is known: cilium-frames whose tips
slip at set speeds under a viscous friction F_x = -a v F_z, written as a run writes them (tips.csv,
friction.csv with its interval-mean columns, spec.json). scripts/floor_friction_law.py must give
back a and the mollified wall's ε_v = 2 μ / a, from the mean columns, and say when a file has
none; scripts/floor_by_tip_velocity.py must report the bins' interval means."""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts")
A = 0.04        # per mm/s: F_x / F_z = -A v
MU = 0.5
DT = 0.1        # s between frames
SPEEDS = (-1.5, -0.8, -0.3, 0.0, 0.4, 0.9, 1.6)  # mm/s, one per cilium


def write_run(root, with_means=True):
    os.makedirs(root)
    with open(os.path.join(root, "spec.json"), "w") as f:
        json.dump({"contact": {"wall": {"friction_coefficient": MU}}}, f)
    header = ["frame", "time_s", "cilium", "fx_n", "fy_n", "fz_n", "contact_nodes"]
    if with_means:
        header += ["fx_mean_n", "fy_mean_n", "fz_mean_n"]
    with open(os.path.join(root, "tips.csv"), "w", newline="") as t, \
            open(os.path.join(root, "friction.csv"), "w", newline="") as fr:
        tips, fric = csv.writer(t), csv.writer(fr)
        tips.writerow(["frame", "time_s", "cilium", "x_m", "y_m", "z_m"])
        fric.writerow(header)
        for k in range(40):
            time = 0.3 + k * DT
            for c, v in enumerate(SPEEDS, start=1):
                tips.writerow([k, time, c, 1e-3 * (5 * c + v * time), 0.004, 0.002])
                fz = 1e-3 * (0.2 + 0.05 * c)  # N
                fx = -A * v * fz
                # at the frame's step: the noise's kicks, 20x the load, zero mean over the frames
                kick = 20 * fz * (1 if (k + c) % 2 else -1)
                row = [k, time, c, fx + kick, 0, fz + kick, 1]
                if with_means:
                    row += [fx, 0, fz]
                fric.writerow(row)
            fric.writerow([k, time, 0, 0, 0, 0, 0] + ([0, 0, 0] if with_means else []))


class FloorScripts(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="metachron-floor-scripts-")

    def tearDown(self):
        shutil.rmtree(self.root, ignore_errors=True)

    def script(self, name, *args):
        p = subprocess.run([sys.executable, os.path.join(SCRIPTS, name), *args], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        return p.stdout

    def test_the_friction_law_is_read_back_from_the_interval_means(self):
        run = os.path.join(self.root, "run")
        write_run(run)
        out = self.script("floor_friction_law.py", run, "--from-s", "0", "--to-s", "100")
        self.assertIn("averaged over each frame interval", out)
        self.assertIn(f"F_x / F_z = -{A:.4f} v", out)
        self.assertIn(f"ε_v = 2 μ / a = {2 * MU / A * 1e-3:.4g} m/s", out)
        # per bin: the ratio is -A v of the bin's speed (one cilium per bin here)
        self.assertIn(f"| [-2, -1) | 39 |", out)
        self.assertIn(f"| {-A * -1.5:+.3f} |", out)

    def test_a_file_without_the_means_is_read_at_the_steps_and_says_so(self):
        run = os.path.join(self.root, "old")
        write_run(run, with_means=False)
        out = self.script("floor_friction_law.py", run, "--from-s", "0", "--to-s", "100")
        self.assertIn("no interval means in this file", out)
        self.assertNotIn(f"F_x / F_z = -{A:.4f} v", out)  # the kicks are not the law

    def test_the_bins_report_the_interval_means(self):
        run = os.path.join(self.root, "bins")
        write_run(run)
        rows = [r for r in self.script("floor_by_tip_velocity.py", run, "--from-s", "0", "--to-s", "100").splitlines()
                if r.startswith("| bins |")]
        self.assertEqual(len(rows), 3)
        cells = {r.split("|")[2].strip(): [x.strip() for x in r.split("|")] for r in rows}
        # the still tip (v 0; |v| <= 0.5: cilia 3, 4, 5): mean F_z of 0.35, 0.40, 0.45 mN
        self.assertEqual(cells["still"][10], "0.400")
        self.assertEqual(cells["still"][11], f"{(-A * (-0.3) * 0.35 - A * 0.4 * 0.45) / 3:+.4f}")


if __name__ == "__main__":
    unittest.main()
