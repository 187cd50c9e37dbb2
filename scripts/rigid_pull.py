#!/usr/bin/env python3
"""Can a block magnet under the floor tow a robot? A rigid-body estimate (docs/fields.md).

    scripts/rigid_pull.py SPEC.json [--size MM ...] [--top-mm Z]

For a spec with one z-magnetized block magnet (the first of field.sources) and a carpet of
uniformly z-magnetized cilia (anti-0d: theta0 90 deg, no wave), the robot is taken as rigid and
undeformed, each cilium a column of 4 point moments, the magnet a 12 x 12 x 6 grid of point
dipoles, and the magnet is slid along x ahead of the robot's centroid. Printed per block size:
the largest ratio of the magnet's x pull to mu times (weight - its z pull), the friction a
rigid robot on a Coulomb floor has to beat, and where along x it is reached. A ratio below 1
means the magnet cannot slide the robot at any position; above 1, only where that ratio holds.
The bending of the cilia, the floor's adhesion and the friction's velocity dependence are left
out: the simulation has them.
"""
import argparse
import json
import math

import numpy as np

MU0 = 4e-7 * math.pi


def dipole_grid(size, centre, remanence, n=(12, 12, 6)):
    axes = [np.linspace(-s / 2 + s / (2 * k), s / 2 - s / (2 * k), k) for s, k in zip(size, n)]
    grid = np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], 1) + centre
    return grid, remanence * np.prod(size) / MU0 / grid.shape[0]


def pull(points, moment, dipoles, m):
    """Force on z moments at points from z dipoles: F = moment * grad(B_z)."""
    total = np.zeros(3)
    for p in points:
        r = p - dipoles
        d = np.linalg.norm(r, axis=1)
        rz = r[:, 2]
        g = -15 * rz[:, None] ** 2 * r / d[:, None] ** 7 + 3 * r / d[:, None] ** 5
        g[:, 2] += 6 * rz / d ** 5
        total += moment * MU0 * m / (4 * math.pi) * g.sum(0)
    return total


def robot(spec):
    c = spec["geometry"]["carpet"]
    n, L, a, pitch = c["cilia_count"], c["cilium_length_m"], c["cilium_diameter_m"], c["pitch_m"]
    mat = spec["materials"]
    span = (n - 1) * pitch + a + 2 * c["substrate_margin_m"]
    mass = (n * L * a * a * mat["cilia"]["density_kg_m3"]
            + span * c["substrate_width_m"] * c["substrate_thickness_m"] * mat["substrate"]["density_kg_m3"])
    weight = mass * abs(spec["gravity"]["g_m_per_s2"])
    floor = spec["contact"]["wall"]["height_m"] + spec["contact"]["node_diameter_m"] / 2
    moment = spec["magnetization"]["magnitude_a_per_m"] * L * a * a / 4
    return n, L, pitch, floor, weight, moment


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("spec")
    ap.add_argument("--size", type=float, nargs="+", default=[10, 20, 30],
                    help="block edges in mm (x = y, z half of it; default 10 20 30)")
    ap.add_argument("--top-mm", type=float, default=None, help="the block's top z (default: the spec's)")
    ap.add_argument("--centroid-x-mm", type=float, default=46.0, help="the robot's centroid x (default 46)")
    a = ap.parse_args()
    spec = json.load(open(a.spec))
    block = spec["field"]["sources"][0]["block_magnet"]
    top = a.top_mm / 1e3 if a.top_mm is not None else block["center_m"]["z"] + block["size_m"]["z"] / 2
    remanence = block["remanence_t"]["z"]
    n, L, pitch, floor, weight, moment = robot(spec)
    mu = spec["contact"]["wall"]["friction_coefficient"]
    x0 = a.centroid_x_mm / 1e3
    xs = x0 + (np.arange(n) - (n - 1) / 2) * pitch
    points = [np.array([x, 0.0, floor + L * (k + 0.5) / 4]) for x in xs for k in range(4)]
    print(f"robot: {n} cilia, weight {weight * 1e3:.2f} mN, mu {mu:g}; block top at z = {top * 1e3:.1f} mm "
          f"(floor at {floor * 1e3:.2f} mm), Br {remanence:g} T")
    print("| block, mm | best x pull / mu (weight - z pull) | magnet centre ahead of the centroid, mm | x pull, mN | z pull, mN |")
    print("|---|---|---|---|---|")
    for edge in a.size:
        size = np.array([edge, edge, edge / 2]) / 1e3
        best = None
        for ahead in np.linspace(0, 0.08, 65):
            dipoles, m = dipole_grid(size, np.array([x0 + ahead, 0.0, top - size[2] / 2]), remanence)
            f = pull(points, moment, dipoles, m)
            held = weight - f[2]
            ratio = f[0] / (mu * held) if held > 0 else math.inf
            if best is None or ratio > best[0]:
                best = (ratio, ahead, f)
        print(f"| {edge:g} × {edge:g} × {edge / 2:g} | {best[0]:.2f} | {best[1] * 1e3:.1f} | "
              f"{best[2][0] * 1e3:.2f} | {best[2][2] * 1e3:+.2f} |")


if __name__ == "__main__":
    main()
