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
import collections
import csv
import os
import statistics


Loads = collections.namedtuple("Loads", "absolute signed touching cilia nodes robot_excess")


def per_node_loads(run, from_s):
    """Loads: the mean |F_z| and F_z per contact node (mN) over the cilium-frames where a cilium
    touches (touching: their count), and per frame the cilia on the floor, their contact nodes
    and the robot's excess (the cilia's |F_z| less their F_z, summed; mN)."""
    touching, frames = [], set()  # (F_z in mN, contact nodes) of each touching cilium-frame
    with open(os.path.join(run, "friction.csv")) as f:
        for r in csv.DictReader(f):
            if float(r["time_s"]) < from_s or r["cilium"] == "0":  # cilium 0: the body
                continue
            frames.add(r["frame"])
            if int(r["contact_nodes"]) > 0:
                touching.append((float(r["fz_n"]) * 1e3, int(r["contact_nodes"])))
    if not touching:
        raise SystemExit(f"{run}: no cilium touches the floor after {from_s} s")
    n = len(frames)
    return Loads(statistics.mean(abs(fz) / k for fz, k in touching), statistics.mean(fz / k for fz, k in touching),
                 len(touching), len(touching) / n, sum(k for _, k in touching) / n,
                 sum(abs(fz) - fz for fz, _ in touching) / n)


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
        x = per_node_loads(run, args.from_s)
        excess.append(x.absolute - x.signed)
        print(f"| {os.path.basename(os.path.normpath(run))} | {x.absolute:.3f} | {x.signed:.3f} | {excess[-1]:.3f} "
              f"| {x.touching} | {x.cilia:.1f} | {x.nodes:.1f} | {x.robot_excess:.2f} |")
    if len(excess) > 1:
        print(f"\nexcess over {len(excess)} runs: mean {statistics.mean(excess):.3f} mN, "
              f"range {min(excess):.3f} .. {max(excess):.3f}")


if __name__ == "__main__":
    main()
