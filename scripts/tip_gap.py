#!/usr/bin/env python3
"""How far two runs of one robot are apart: the tips' RMS and worst distance over the frames both
have from the field's start, and the centroids' displacements (issue 34's two-solver criterion:
tips within 5 % of the cilium RMS, the crawl within 5 %); then the contact events' statistics
from the two summaries (lift-offs, contact nodes and mean x friction, in all and per cilium),
which is what two runs of a gait whose single events are not reproducible can still share.

    scripts/tip_gap.py RUN_A RUN_B [--from-s 0.3] [--cilium-mm 4]
"""
import argparse
import csv
import json
import math
import os


def tips(run):
    with open(os.path.join(run, "tips.csv")) as f:
        return {(round(float(r["time_s"]), 6), int(r["cilium"])): (float(r["x_m"]), float(r["y_m"]), float(r["z_m"]))
                for r in csv.DictReader(f)}


def centroid_x(run):
    with open(os.path.join(run, "centroid.csv")) as f:
        return {round(float(r["time_s"]), 6): float(r["x_m"]) for r in csv.DictReader(f)}


def events(a, b):
    """The summaries' contact statistics side by side: totals, and each per-cilium figure's RMS
    difference over the cilia."""
    sa, sb = (json.load(open(os.path.join(run, "summary.json"))) for run in (a, b))
    ca, cb = sa["cilia_results"], sb["cilia_results"]
    if len(ca) != len(cb):
        raise SystemExit(f"tip_gap.py: {len(ca)} cilia against {len(cb)}: not the same robot")

    def rms(key, scale=1.0, index=None):
        pick = (lambda c: c[key]) if index is None else (lambda c: c[key][index])  # noqa: E731
        return math.sqrt(sum((scale * (pick(x) - pick(y))) ** 2 for x, y in zip(ca, cb)) / len(ca))
    fa, fb = (sum(c["mean_friction_n"][0] for c in cs) * 1e6 for cs in (ca, cb))
    la, lb = sa["contact"]["liftoffs"], sb["contact"]["liftoffs"]
    na, nb = sa["contact"]["mean_contact_nodes"], sb["contact"]["mean_contact_nodes"]
    print(f"events: lift-offs {la} (a) and {lb} (b), {100 * (lb - la) / la if la else math.nan:+.1f} %, per cilium "
          f"{rms('liftoffs'):.2f} RMS apart; contact nodes {na:.2f} and {nb:.2f}, "
          f"{100 * (nb - na) / na if na else math.nan:+.1f} %, per cilium {rms('mean_contact_nodes'):.3f} RMS apart; "
          f"x friction on the floor {fa:+.2f} and {fb:+.2f} uN in all, per cilium "
          f"{rms('mean_friction_n', 1e6, 0):.3f} uN RMS apart")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--from-s", type=float, default=0.3)
    ap.add_argument("--cilium-mm", type=float, default=4.0)
    args = ap.parse_args()
    ta, tb = tips(args.a), tips(args.b)
    keys = sorted(k for k in ta if k in tb and k[0] >= args.from_s - 1e-9)
    if not keys:
        raise SystemExit("tip_gap.py: the runs share no frame from --from-s on")
    d2 = [sum((p - q) ** 2 for p, q in zip(ta[k], tb[k])) for k in keys]
    rms, worst = math.sqrt(sum(d2) / len(d2)) * 1e3, math.sqrt(max(d2)) * 1e3
    ca, cb = centroid_x(args.a), centroid_x(args.b)
    t0 = min(t for t in ca if t in cb and t >= args.from_s - 1e-9)
    t1 = max(t for t in ca if t in cb)
    da, db = (ca[t1] - ca[t0]) * 1e3, (cb[t1] - cb[t0]) * 1e3
    print(f"{len({k[0] for k in keys})} frames, {t0:g}-{t1:g} s: tips {rms:.4f} mm RMS "
          f"({100 * rms / args.cilium_mm:.2f} % of the {args.cilium_mm:g}-mm cilium), worst {worst:.4f} mm; "
          f"centroid x {da:+.4f} mm (a) and {db:+.4f} mm (b), {100 * (db - da) / da if da else math.nan:+.2f} %")
    events(args.a, args.b)


if __name__ == "__main__":
    main()
