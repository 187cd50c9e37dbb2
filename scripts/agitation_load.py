#!/usr/bin/env python3
"""The floor load per contact node of a run, from its friction.csv frames (docs/contact.md §4.8):
the mean of |F_z| and of the signed F_z of each cilium over its contact nodes, over the frames
from --from-s (after the landing) where the cilium touches. In a noisy run the two differ by
the thermal agitation of the floor nodes, the design wall's agitation load; in a deterministic
run they are equal. Beside them, per frame: the cilia on the floor, their contact nodes, and the
robot's excess (the cilia's |F_z| less their F_z, summed), which spread over the design wall's
contact nodes gives a per-node agitation load for that wall.

    scripts/agitation_load.py RUN [RUN ...] [--from-s 0.3]
"""
import argparse
import csv
import os
import statistics


def per_node_loads(run, from_s):
    """(mean |F_z|, mean F_z) per contact node in mN, the cilium-frames counted, and per frame
    the mean number of cilia on the floor, of their contact nodes, and the excess of the cilia's
    |F_z| over their F_z summed over the robot (mN)."""
    absolute, signed, frames, nodes_in_all = [], [], set(), 0
    absolute_total, signed_total = [], []  # per cilium-frame, over all its nodes
    with open(os.path.join(run, "friction.csv")) as f:
        for r in csv.DictReader(f):
            if float(r["time_s"]) < from_s or r["cilium"] == "0":  # cilium 0: the body
                continue
            frames.add(r["frame"])
            nodes = int(r["contact_nodes"])
            if nodes == 0:
                continue
            nodes_in_all += nodes
            absolute_total.append(abs(float(r["fz_n"]) * 1e3))
            signed_total.append(float(r["fz_n"]) * 1e3)
            fz = float(r["fz_n"]) * 1e3 / nodes
            absolute.append(abs(fz))
            signed.append(fz)
    if not absolute:
        raise SystemExit(f"{run}: no cilium touches the floor after {from_s} s")
    per_frame = len(frames)
    excess_per_frame = (sum(absolute_total) - sum(signed_total)) / per_frame
    return (statistics.mean(absolute), statistics.mean(signed), len(absolute), len(absolute) / per_frame,
            nodes_in_all / per_frame, excess_per_frame)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--from-s", type=float, default=0.3)
    args = ap.parse_args()
    excess = []
    print("| run | per contact node: mean \\|F_z\\|, mN | mean F_z, mN | excess, mN | cilium-frames "
          "| per frame: cilia on the floor | their contact nodes | the robot's excess, mN |")
    print("|---|---|---|---|---|---|---|---|")
    for run in args.runs:
        a, s, n, cilia, nodes, robot_excess = per_node_loads(run, args.from_s)
        excess.append(a - s)
        print(f"| {os.path.basename(os.path.normpath(run))} | {a:.3f} | {s:.3f} | {a - s:.3f} | {n} | {cilia:.1f} "
              f"| {nodes:.1f} | {robot_excess:.2f} |")
    if len(excess) > 1:
        print(f"\nexcess over {len(excess)} runs: mean {statistics.mean(excess):.3f} mN, "
              f"range {min(excess):.3f} .. {max(excess):.3f}")


if __name__ == "__main__":
    main()
