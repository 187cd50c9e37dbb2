#!/usr/bin/env python3
"""Which tips are on the floor, by how they move: a run's cilium-frames (friction.csv beside
tips.csv) binned by the tip's x velocity over the neighbouring frames, backward (below -v0),
still and forward (above +v0). Per bin: the share of the cilium-frames with a contact node, the
contact nodes of a touching cilium, the mean F_z per contact node, the mean F_z per cilium-frame
(the load a tip of the bin carries on average, its frames off the floor counted as 0: what a
noisy floor's brief contacts and a quiet floor's lasting ones can be compared by), the bin's
share of the floor's whole F_z, and the mean F_x of a touching cilium (the floor's force on it;
friction opposes the tip's motion where it is positive for a backward tip). Where friction.csv
has the interval-mean columns (fx_mean_n, fz_mean_n: the floor force averaged over the steps
since the previous frame, docs/results.md), also the bin's mean F_z and F_x per cilium-frame
from them: under the decks' noise the force at a frame's step is mostly that step's kicks, the
interval mean is what the tip feels. Used to compare a noisy run's floor with the design wall's
(docs/validation.md, "The design mode against the faithful mode").

    scripts/floor_by_tip_velocity.py RUN [RUN ...] [--from-s 0.3] [--to-s 12.3] [--v0-mm-per-s 0.5]
"""
import collections
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_window  # noqa: E402

Bin = collections.namedtuple("Bin", "frames touching nodes fz fx fz_mean fx_mean")


def tip_velocities(run):
    """{(cilium, frame): tip x velocity in mm/s} from the central difference of tips.csv."""
    tips = collections.defaultdict(dict)
    with open(os.path.join(run, "tips.csv")) as f:
        for r in csv.DictReader(f):
            tips[r["cilium"]][int(r["frame"])] = (float(r["time_s"]), float(r["x_m"]))
    v = {}
    for c, frames in tips.items():
        for k in frames:
            a, b = frames.get(k - 1), frames.get(k + 1)
            if a and b:
                v[(c, k)] = (b[1] - a[1]) / (b[0] - a[0]) * 1e3
    return v


def bins(run, from_s, to_s, v0):
    """{name: Bin} for the backward, still and forward tips of the run's frames in [from_s, to_s]."""
    v = tip_velocities(run)
    acc = {name: [0, 0, 0, 0.0, 0.0, 0.0, 0.0] for name in ("backward", "still", "forward")}
    with open(os.path.join(run, "friction.csv")) as f:
        rows = csv.DictReader(f)
        means = "fz_mean_n" in (rows.fieldnames or [])
        for r in rows:
            t, key = float(r["time_s"]), (r["cilium"], int(r["frame"]))
            if r["cilium"] == "0" or t < from_s or t > to_s or key not in v:
                continue
            name = "backward" if v[key] < -v0 else "forward" if v[key] > v0 else "still"
            a, nodes = acc[name], int(r["contact_nodes"])
            a[0] += 1
            if means:
                a[5] += float(r["fz_mean_n"]) * 1e3
                a[6] += float(r["fx_mean_n"]) * 1e3
            if nodes > 0:
                a[1] += 1
                a[2] += nodes
                a[3] += float(r["fz_n"]) * 1e3
                a[4] += float(r["fx_n"]) * 1e3
    return {name: Bin(*a[:5], *(a[5:] if means else (None, None))) for name, a in acc.items() if a[0]}


def main():
    ap = run_window.parser(__doc__)
    ap.add_argument("--v0-mm-per-s", type=float, default=0.5)
    args = ap.parse_args()
    print("| run | tips | cilium-frames | on the floor | contact nodes per touching cilium "
          "| F_z per contact node, mN | F_z per cilium-frame, mN | share of the floor's F_z "
          "| F_x of a touching cilium, mN | interval-mean F_z per cilium-frame, mN "
          "| interval-mean F_x per cilium-frame, mN |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for run in args.runs:
        run_bins = bins(run, args.from_s, args.to_s, args.v0_mm_per_s)
        total = sum(b.fz for b in run_bins.values()) or 1.0
        for name, b in run_bins.items():
            t = max(b.touching, 1)
            print(f"| {os.path.basename(os.path.normpath(run))} | {name} | {b.frames} | {100 * b.touching / b.frames:.0f} % "
                  f"| {b.nodes / t:.2f} | {b.fz / max(b.nodes, 1):.3f} | {b.fz / b.frames:.3f} | {100 * b.fz / total:.0f} % "
                  f"| {b.fx / t:+.3f} | {mean(b.fz_mean, b.frames, '.3f')} | {mean(b.fx_mean, b.frames, '+.4f')} |")


def mean(total, frames, fmt):
    return "—" if total is None else format(total / frames, fmt)


if __name__ == "__main__":
    main()
