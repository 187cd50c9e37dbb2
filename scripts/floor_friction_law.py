#!/usr/bin/env python3
"""The floor's friction law as the gait sees it: each cilium-frame's floor force x against its
tip's x velocity over the same interval, per velocity bin, and the viscous slope that fits the
slow slips. From friction.csv's interval-mean columns (fx_mean_n, fz_mean_n: the floor force
averaged over the steps since the previous frame, docs/results.md) and tips.csv; the velocity is
the tip face's backward difference over that interval, so force and velocity are of the same
0.1 s. A run without those columns is read at the frames' steps, which under the decks' noise is
mostly the step's kicks: the table says which.

Only loaded cilium-frames count (mean F_z > --min-load-mn: the floor pushes up on the cilium
over the interval). Two least-squares fits over |v| <= --fit-mm-per-s: F_x / F_z = -a v (through
0), and F_x / F_z = b - a' v, whose b is the friction a tip at rest carries (a law of the slip
velocity alone, as the mollified wall, has b = 0). A mollified Coulomb wall (docs/contact.md
§4.7) has a = 2 μ / ε_v at small slips, so the table gives ε_v = 2 μ / a, the slip speed a design
wall would need to load the same tips the same way (μ from the run's spec). Used to set the design wall's friction against the noisy
runs (docs/validation.md, "The design mode against the faithful mode").

    scripts/floor_friction_law.py RUN [RUN ...] [--from-s 0.3] [--to-s 12.3] [--fit-mm-per-s 2]
        [--min-load-mn 0.02]
"""
import collections
import csv
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_window  # noqa: E402

EDGES = (-4, -2, -1, -0.5, -0.2, 0.2, 0.5, 1, 2, 4)  # mm/s; outer bins open


def tip_x(run):
    """{(cilium, frame): (time s, tip x mm)}."""
    out = {}
    with open(os.path.join(run, "tips.csv")) as f:
        for r in csv.DictReader(f):
            out[(r["cilium"], int(r["frame"]))] = (float(r["time_s"]), 1e3 * float(r["x_m"]))
    return out


def friction_coefficient(run):
    with open(os.path.join(run, "spec.json")) as f:
        spec = json.load(f)
    wall = spec.get("contact", {}).get("wall", {})
    return float(wall.get("friction_coefficient", wall.get("frictionCoefficient", 1)))


def cilium_frames(run, from_s, to_s, min_load):
    """[(v mm/s, F_x mN, F_z mN)] of the loaded cilium-frames, and whether they are interval means."""
    tips = tip_x(run)
    rows = []
    with open(os.path.join(run, "friction.csv")) as f:
        reader = csv.DictReader(f)
        means = "fx_mean_n" in (reader.fieldnames or [])
        fx_key, fz_key = ("fx_mean_n", "fz_mean_n") if means else ("fx_n", "fz_n")
        for r in reader:
            c, k = r["cilium"], int(r["frame"])
            if c == "0" or (c, k) not in tips or (c, k - 1) not in tips:
                continue
            (t1, x1), (t0, x0) = tips[(c, k)], tips[(c, k - 1)]
            if t0 < from_s or t1 > to_s or t1 <= t0:
                continue
            fz = 1e3 * float(r[fz_key])
            if fz > min_load:
                rows.append(((x1 - x0) / (t1 - t0), 1e3 * float(r[fx_key]), fz))
    return rows, means


def bin_of(v):
    for i, e in enumerate(EDGES):
        if v < e:
            return i
    return len(EDGES)


def bin_name(i):
    lo = "-inf" if i == 0 else f"{EDGES[i - 1]:g}"
    hi = "+inf" if i == len(EDGES) else f"{EDGES[i]:g}"
    return f"[{lo}, {hi})"


def main():
    ap = run_window.parser(__doc__)
    ap.add_argument("--fit-mm-per-s", type=float, default=2.0)
    ap.add_argument("--min-load-mn", type=float, default=0.02)
    a = ap.parse_args()
    for run in a.runs:
        rows, means = cilium_frames(run, a.from_s, a.to_s, a.min_load_mn)
        name = os.path.basename(os.path.normpath(run))
        print(f"\n{name}: {len(rows)} loaded cilium-frames, forces "
              f"{'averaged over each frame interval' if means else 'at the frames steps (no interval means in this file)'}")
        print("| tip x velocity, mm/s | loaded cilium-frames | mean F_z, mN | mean F_x, mN | F_x / F_z |")
        print("|---|---|---|---|---|")
        acc = collections.defaultdict(lambda: [0, 0.0, 0.0, 0.0])
        for v, fx, fz in rows:
            b = acc[bin_of(v)]
            b[0] += 1
            b[1] += fz
            b[2] += fx
            b[3] += fx / fz
        for i in sorted(acc):
            n, fz, fx, ratio = acc[i]
            print(f"| {bin_name(i)} | {n} | {fz / n:.3f} | {fx / n:+.4f} | {ratio / n:+.3f} |")
        fit = [(v, fx / fz) for v, fx, fz in rows if abs(v) <= a.fit_mm_per_s]
        svv = sum(v * v for v, _ in fit)
        if len(fit) < 10 or svv == 0:
            print("too few slow slips to fit")
            continue
        slope = -sum(v * r for v, r in fit) / svv  # per mm/s
        mu = friction_coefficient(run)
        eps = 2 * mu / slope * 1e-3 if slope > 0 else float("inf")  # m/s
        print(f"fit over |v| <= {a.fit_mm_per_s:g} mm/s ({len(fit)} cilium-frames): F_x / F_z = -{slope:.4f} v "
              f"(v in mm/s); with μ {mu:g}, the mollified wall's ε_v = 2 μ / a = {eps:.4g} m/s")
        n = len(fit)
        mv, mr = sum(v for v, _ in fit) / n, sum(r for _, r in fit) / n
        cvv = sum((v - mv) ** 2 for v, _ in fit)
        if cvv > 0:
            a1 = -sum((v - mv) * (r - mr) for v, r in fit) / cvv
            b = mr + a1 * mv
            eps1 = 2 * mu / a1 * 1e-3 if a1 > 0 else float("inf")
            print(f"with an intercept: F_x / F_z = {b:+.4f} - {a1:.4f} v: at rest a tip carries {b:+.4f} of its load "
                  f"(ε_v of the slope alone {eps1:.4g} m/s)")


if __name__ == "__main__":
    main()
